// Per-node aggregation: quartiles equal a sorted reference, a node's band and
// the wall's band are those of its frames, the outlier rule flags a planted
// slow node and not the normal ones (also on the synthetic 100-node wall,
// whatever the seed), and stays quiet on a uniform wall.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "head/pcp/model.hpp"
#include "head/pcp/node_summary.hpp"
#include "head/pcp/synthetic.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::kInf;
using voltune::pcp::test::kNaN;
using voltune::pcp::test::record;
using Approx = Catch::Detail::Approx;

namespace {

// Type 7 from a sorted copy, written out plainly.
double reference_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  if (i + 1 >= v.size()) return v.back();
  return v[i] * (1.0 - (pos - static_cast<double>(i))) + v[i + 1] * (pos - static_cast<double>(i));
}

}  // namespace

TEST_CASE("quartiles equal a sorted reference and skip non-finite values", "[head.pcp.summary]") {
  CHECK(quartiles({}).count == 0);
  CHECK(std::isnan(quartiles({kNaN, kInf}).median));
  const Quartiles one = quartiles({4.0});
  CHECK(one.q1 == 4.0);
  CHECK(one.median == 4.0);
  CHECK(one.q3 == 4.0);
  const Quartiles q = quartiles({7.0, 1.0, kNaN, 3.0, -kInf, 5.0});
  CHECK(q.count == 4);
  CHECK(q.q1 == Approx(2.5));  // 1 3 5 7: type 7
  CHECK(q.median == Approx(4.0));
  CHECK(q.q3 == Approx(5.5));
  std::mt19937 rng(11);
  std::lognormal_distribution<double> dist(2.0, 0.7);
  for (std::size_t n : {2u, 5u, 20u, 101u, 1000u}) {
    std::vector<double> v(n);
    for (auto& x : v) x = dist(rng);
    const Quartiles r = quartiles(v);
    CHECK(r.count == n);
    CHECK(r.q1 == Approx(reference_quantile(v, 0.25)));
    CHECK(r.median == Approx(reference_quantile(v, 0.5)));
    CHECK(r.q3 == Approx(reference_quantile(v, 0.75)));
  }
}

TEST_CASE("a node's band and the wall's band are the quartiles of their frames", "[head.pcp.summary]") {
  PcpModel m;
  std::vector<double> a_times, all_times;
  for (std::uint64_t f = 1; f <= 20; ++f) {
    for (const char* n : {"a", "b", "c"}) {
      auto r = record(n, f);
      r.time_ms = (n[0] == 'a' ? 10.0 : 5.0) + static_cast<double>((f * 7) % 11);
      if (n[0] == 'a') a_times.push_back(*r.time_ms);
      all_times.push_back(*r.time_ms);
      m.add(r);
    }
  }
  const std::vector<AxisId> axes = {AxisId::TimeMs, AxisId::Psnr};
  const Band a = node_band(m.history(), *m.node_index("a"), axes);
  CHECK(a.rows == 20);
  CHECK(a.axes[index_of(AxisId::TimeMs)].median == Approx(reference_quantile(a_times, 0.5)));
  CHECK(a.axes[index_of(AxisId::TimeMs)].q1 == Approx(reference_quantile(a_times, 0.25)));
  CHECK(a.axes[index_of(AxisId::TimeMs)].q3 == Approx(reference_quantile(a_times, 0.75)));
  CHECK(a.axes[index_of(AxisId::Psnr)].median == 35.0);
  CHECK(a.axes[index_of(AxisId::Samples)].count == 0);  // not asked for
  const Band w = wall_band(m.history(), axes);
  CHECK(w.node == kNoNode);
  CHECK(w.rows == 60);
  CHECK(w.axes[index_of(AxisId::TimeMs)].median == Approx(reference_quantile(all_times, 0.5)));
  CHECK(w.axes[index_of(AxisId::TimeMs)].q3 == Approx(reference_quantile(all_times, 0.75)));
}

TEST_CASE("a planted slow node is flagged and the normal ones are not", "[head.pcp.summary]") {
  PcpModel m;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.6);
  for (std::uint64_t f = 1; f <= 20; ++f) {
    for (int n = 0; n < 12; ++n) {
      auto r = record(synthetic_node_id(static_cast<std::size_t>(n)), f);
      r.time_ms = 20.0 + n * 0.3 + noise(rng) + (n == 7 ? 18.0 : 0.0);  // n7: 1.9x
      if (n == 3 && f % 5 == 0) r.time_ms = 90.0;  // a node with a few hiccups is not slow
      m.add(r);
    }
  }
  const OutlierReport r = find_outliers(m.history());
  CHECK(r.nodes == 12);
  REQUIRE(r.outliers.size() == 1);
  CHECK(r.outliers[0].node == *m.node_index(synthetic_node_id(7)));
  CHECK(r.outliers[0].slow);
  CHECK(r.outliers[0].ratio == Approx(38.0 / 21.6).epsilon(0.05));
  CHECK(r.outliers[0].score > 3.0);
  CHECK(r.is_outlier(*m.node_index(synthetic_node_id(7))));
  CHECK_FALSE(r.is_outlier(*m.node_index(synthetic_node_id(3))));
  // The reference is the median of node medians, which the slow node barely moves.
  CHECK(r.wall_median == Approx(20.0 + 5.5 * 0.3).margin(0.5));
  // Both sides: a node far below is flagged as fast only when asked.
  for (std::uint64_t f = 1; f <= 20; ++f) {
    auto rec = record(synthetic_node_id(0), f);
    rec.time_ms = 4.0;
    m.add(rec);
  }
  CHECK(find_outliers(m.history()).outliers.size() == 1);
  OutlierRule both;
  both.both_sides = true;
  const OutlierReport r2 = find_outliers(m.history(), both);
  REQUIRE(r2.outliers.size() == 2);
  CHECK_FALSE(std::find_if(r2.outliers.begin(), r2.outliers.end(), [](const NodeOutlier& o) { return !o.slow; }) ==
              r2.outliers.end());
}

TEST_CASE("a uniform wall flags nothing and a tiny wall flags nothing", "[head.pcp.summary]") {
  PcpModel m;
  for (std::uint64_t f = 1; f <= 10; ++f)
    for (int n = 0; n < 8; ++n) {
      auto r = record(synthetic_node_id(static_cast<std::size_t>(n)), f);
      r.time_ms = 10.0 + (n == 2 ? 0.5 : 0.0);  // 5 %: under the 10 % floor, MAD = 0
      m.add(r);
    }
  const OutlierReport r = find_outliers(m.history());
  CHECK(r.mad == 0.0);
  CHECK(r.spread == Approx(1.0));
  CHECK(r.outliers.empty());
  PcpModel two;
  for (std::uint64_t f = 1; f <= 5; ++f) {
    auto r1 = record("x", f);
    r1.time_ms = 1.0;
    auto r2 = record("y", f);
    r2.time_ms = 100.0;
    two.add(r1);
    two.add(r2);
  }
  CHECK(find_outliers(two.history()).outliers.empty());
}

TEST_CASE("the synthetic wall's planted slow nodes are exactly the outliers, for any seed", "[head.pcp.summary]") {
  for (std::uint64_t seed : {1u, 2u, 3u, 42u, 1234u}) {
    SyntheticSpec spec;
    spec.nodes = 100;
    spec.seed = seed;
    const SyntheticLayout layout = synthetic_layout(spec);
    PcpModel m;
    for (std::uint64_t f = 1; f <= 20; ++f)
      for (std::size_t n = 0; n < spec.nodes; ++n) m.add(synthetic_record(spec, layout, n, f, {}));
    const auto slow = synthetic_slow_nodes(spec);
    REQUIRE(slow.size() == 3);
    const OutlierReport r = find_outliers(m.history());
    std::vector<std::size_t> flagged;
    for (const auto& o : r.outliers) flagged.push_back(o.node);
    std::sort(flagged.begin(), flagged.end());
    INFO("seed " << seed);
    CHECK(flagged == slow);
  }
}
