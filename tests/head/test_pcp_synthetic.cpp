// The synthetic wall: its tiles make a valid wall, its records pass the
// head's wire checks and follow the parameters as the measurements say,
// and everything is a function of the seed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "common/wall_config.hpp"
#include "head/pcp/synthetic.hpp"

using namespace voltune;
using namespace voltune::pcp;
using Approx = Catch::Detail::Approx;

TEST_CASE("synthetic layouts tile the wall exactly", "[head.pcp.synthetic]") {
  for (std::size_t n : {1u, 2u, 3u, 5u, 7u, 10u, 99u, 100u, 101u, 400u}) {
    SyntheticSpec spec;
    spec.nodes = n;
    const SyntheticLayout l = synthetic_layout(spec);
    REQUIRE(l.tiles.size() == n);
    WallConfig w;
    w.name = "synthetic";
    w.wall_width = l.wall_width;
    w.wall_height = l.wall_height;
    w.head.host = w.head.bind = "127.0.0.1";
    for (std::size_t i = 0; i < n; ++i) {
      NodeConfig node;
      node.id = synthetic_node_id(i);
      node.host = node.bind = "127.0.0.1";
      node.tile = l.tiles[i];
      w.nodes.push_back(node);
    }
    INFO(n << " nodes");
    CHECK(validate(w, "synthetic wall"));
  }
}

TEST_CASE("synthetic records pass the wire checks and depend only on seed node frame and params",
          "[head.pcp.synthetic]") {
  SyntheticSpec spec;
  spec.nodes = 30;
  const SyntheticLayout l = synthetic_layout(spec);
  SyntheticScene scene;
  for (double sd : {0.25, 0.5, 2.0}) {
    for (double f : {1.0, 2.0, 4.0}) {
      scene.params.sample_dist = sd;
      scene.params.image_factor = f;
      scene.params.ert = f < 4.0;
      for (std::size_t n : {0u, 13u, 29u}) {
        const MetricRecord r = synthetic_record(spec, l, n, 5, scene);
        INFO("node " << n << " sampleDist " << sd << " imageFactor " << f);
        const Status wire = check_wire_ranges(r);
        CHECK((wire ? std::string() : wire.error().message) == "");
        CHECK(r.node == synthetic_node_id(n));
        CHECK(r.view.tile == l.tiles[n]);
        CHECK(to_json(r) == to_json(synthetic_record(spec, l, n, 5, scene)));
      }
    }
  }
  // Another frame, another draw; another seed, other noise.
  CHECK(synthetic_record(spec, l, 3, 5, scene).time_ms != synthetic_record(spec, l, 3, 6, scene).time_ms);
  SyntheticSpec other = spec;
  other.seed = 9;
  CHECK(synthetic_record(spec, l, 3, 5, scene).time_ms != synthetic_record(other, l, 3, 5, scene).time_ms);
}

TEST_CASE("synthetic cost follows the measured levers", "[head.pcp.synthetic]") {
  SyntheticSpec spec;
  spec.nodes = 9;
  spec.slow_nodes = 0;
  const SyntheticLayout l = synthetic_layout(spec);
  const auto median_time = [&](const RenderParams& p) {
    SyntheticScene s;
    s.params = p;
    std::vector<double> t;
    for (std::uint64_t f = 1; f <= 41; ++f) t.push_back(*synthetic_record(spec, l, 4, f, s).time_ms);
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
  };
  RenderParams p;
  const double base = median_time(p);
  p.sample_dist = 1.0;  // half the samples
  CHECK(median_time(p) == Approx(base / 2).epsilon(0.1));
  p = {};
  p.image_factor = 2.0;  // a quarter of the rays
  CHECK(median_time(p) == Approx(base / 4).epsilon(0.15));
  p = {};
  p.shading = false;
  CHECK(median_time(p) == Approx(base * 12.3 / 17.2).epsilon(0.1));
  // Quality falls with the step.
  SyntheticScene coarse;
  coarse.params.sample_dist = 2.0;
  CHECK(*synthetic_record(spec, l, 4, 1, coarse).psnr < *synthetic_record(spec, l, 4, 1, {}).psnr - 10.0);
}

TEST_CASE("slow nodes: the default count, distinct, reproducible by seed", "[head.pcp.synthetic]") {
  SyntheticSpec spec;
  CHECK(slow_node_count(spec) == 3);
  spec.nodes = 2;
  CHECK(synthetic_slow_nodes(spec).empty());
  spec.nodes = 5;
  CHECK(synthetic_slow_nodes(spec).size() == 1);
  spec.nodes = 100;
  spec.slow_nodes = 7;
  const auto a = synthetic_slow_nodes(spec);
  CHECK(std::set<std::size_t>(a.begin(), a.end()).size() == 7);
  CHECK(a == synthetic_slow_nodes(spec));
  spec.seed = 2;
  CHECK(a != synthetic_slow_nodes(spec));
  std::size_t rows = 0;
  SyntheticSpec s;
  s.nodes = 10;
  for_each_session_record(s, 1234, {}, [&](const MetricRecord& r) {
    CHECK(r.frame_id == rows / 10 + 1);
    ++rows;
  });
  CHECK(rows == 1234);
}
