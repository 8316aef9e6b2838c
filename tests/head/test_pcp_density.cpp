// The density mode's counts: each adjacent axis pair's 2D histogram equals a
// brute-force count of the rows through the same bins, bands included; the
// selected counts are exactly the brushed rows; the counts follow axis
// changes, brushes and new records (and only re-bin when they must).
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <numeric>
#include <vector>

#include "head/pcp/density.hpp"
#include "head/pcp/synthetic.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::kInf;
using voltune::pcp::test::kNaN;
using voltune::pcp::test::record;
constexpr AxisId kSampleDistAxis = param_axis("sampleDist");

namespace {

// A small wall's session with varying parameters (sampleDist, imageFactor, toggles).
PcpModel session_model(std::size_t nodes, std::size_t rows, std::uint64_t seed = 7) {
  PcpModel m;
  SyntheticSpec spec;
  spec.nodes = nodes;
  spec.seed = seed;
  m.set_history_frames((rows + nodes - 1) / nodes);
  for_each_session_record(spec, rows, {}, [&](const MetricRecord& r) { m.add(r); });
  return m;
}

// The bin of a line's value on an axis, computed independently of DensityModel.
std::size_t reference_bin(const PcpModel& m, AxisId id, double value, std::size_t bins) {
  const AxisPosition p = m.position(id, std::isnan(value) ? std::nullopt : std::optional<double>(value));
  const double lo = -AxisBands::kBottomExtent, hi = 1.0 + AxisBands::kTopExtent;
  const double u = (p.t - lo) / (hi - lo) * static_cast<double>(bins);
  if (u <= 0.0) return 0;
  return std::min<std::size_t>(bins - 1, static_cast<std::size_t>(std::floor(u)));
}

void check_against_brute_force(const PcpModel& m, const DensityModel& d) {
  const auto axes = m.visible_axes();
  REQUIRE(d.axes() == axes);
  REQUIRE(d.pairs() == axes.size() - 1);
  const auto& lines = m.lines();
  REQUIRE(d.rows() == lines.size());
  const std::size_t b = d.bins();
  for (std::size_t k = 0; k + 1 < axes.size(); ++k) {
    std::map<std::size_t, std::uint32_t> all, sel;
    for (const auto& l : lines) {
      const std::size_t cell = reference_bin(m, axes[k], l.values[index_of(axes[k])], b) * b +
                               reference_bin(m, axes[k + 1], l.values[index_of(axes[k + 1])], b);
      ++all[cell];
      if (m.is_selected(l)) ++sel[cell];
    }
    const PairCounts& pc = d.pair(k);
    std::uint32_t max_all = 0;
    for (std::size_t cell = 0; cell < b * b; ++cell) {
      const std::uint32_t want = all.count(cell) ? all[cell] : 0u;
      const std::uint32_t want_sel = sel.count(cell) ? sel[cell] : 0u;
      if (pc.all[cell] != want || pc.selected[cell] != want_sel) {
        FAIL("pair " << k << " cell " << cell << ": " << pc.all[cell] << "/" << pc.selected[cell] << " vs " << want
                     << "/" << want_sel);
      }
      max_all = std::max(max_all, want);
    }
    CHECK(pc.max_all == max_all);
    CHECK(std::accumulate(pc.all.begin(), pc.all.end(), std::uint64_t{0}) == lines.size());
  }
}

}  // namespace

TEST_CASE("density bins cover the drawn extent, bands included", "[head.pcp.density]") {
  const std::size_t b = 48;
  CHECK(density_bin(-AxisBands::kBottomExtent, b) == 0);
  CHECK(density_bin(1.0 + AxisBands::kTopExtent, b) == b - 1);
  CHECK(density_bin(-100.0, b) == 0);
  CHECK(density_bin(kNaN, b) == 0);
  CHECK(density_bin(100.0, b) == b - 1);
  // Every band centre of a plain axis lands in a bin of its own, apart from [0, 1]'s.
  const std::size_t in_lo = density_bin(0.0, b), in_hi = density_bin(1.0, b);
  for (double t : {AxisBands::above_t(false), AxisBands::pos_infinite_t(false), AxisBands::below_t(false),
                   AxisBands::neg_infinite_t(false), AxisBands::missing_t()}) {
    const std::size_t bin = density_bin(t, b);
    CHECK((bin < in_lo || bin > in_hi));
    CHECK(density_bin_t_lo(bin, b) <= t);
    CHECK(t < density_bin_t_hi(bin, b));
  }
}

TEST_CASE("density counts equal a brute-force count of the rows", "[head.pcp.density]") {
  PcpModel m = session_model(20, 3000);
  (void)m.set_scale(AxisId::Samples, Scale::Log);
  m.set_inverted(AxisId::Psnr, true);
  DensityModel d(32);
  REQUIRE(d.update(m));
  CHECK(d.selected_rows() == 3000);
  check_against_brute_force(m, d);
  CHECK_FALSE(d.update(m));  // nothing changed
}

TEST_CASE("density counts rows in the outlier bands where they are drawn", "[head.pcp.density]") {
  PcpModel m;
  for (std::uint64_t f = 1; f <= 10; ++f) m.add(record("a", f));
  auto r = record("a", 11);
  r.psnr = kInf;
  m.add(r);
  r = record("a", 12);
  r.psnr.reset();
  r.time_ms = 1e6;
  m.add(r);
  REQUIRE(m.set_fixed_range(AxisId::TimeMs, 0.0, 20.0));
  DensityModel d(48);
  d.update(m);
  check_against_brute_force(m, d);
}

TEST_CASE("brushing in density mode selects exactly the rows in range", "[head.pcp.density]") {
  PcpModel m = session_model(10, 2000, 3);
  DensityModel d(40);
  d.update(m);
  const auto bins_before = d.counts_revision();
  m.add_brush(AxisId::TimeMs, {10.0, 40.0});
  m.add_brush(kSampleDistAxis, {0.4, 1.1});
  REQUIRE(d.update(m));
  CHECK(d.counts_revision() != bins_before);
  std::size_t want = 0;
  const auto& lines = m.lines();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double t = lines[i].values[index_of(AxisId::TimeMs)];
    const double s = lines[i].values[index_of(kSampleDistAxis)];
    const bool in = t >= 10.0 && t <= 40.0 && s >= 0.4 && s <= 1.1;
    CHECK(static_cast<bool>(d.selected()[i]) == in);
    want += in ? 1 : 0;
  }
  REQUIRE(want > 0);
  REQUIRE(want < lines.size());
  CHECK(d.selected_rows() == want);
  check_against_brute_force(m, d);
  // A brush on an axis that is then hidden selects nothing any more.
  m.set_visible(kSampleDistAxis, false);
  d.update(m);
  CHECK(d.axes() == m.visible_axes());
  check_against_brute_force(m, d);
  m.clear_brushes();
  d.update(m);
  CHECK(d.selected_rows() == lines.size());
}

TEST_CASE("density follows new records and moved axes", "[head.pcp.density]") {
  PcpModel m = session_model(5, 200);
  DensityModel d(24);
  d.update(m);
  const auto rev = d.counts_revision();
  for (std::size_t n = 0; n < 5; ++n) m.add(record(synthetic_node_id(n), 1000));
  REQUIRE(d.update(m));
  CHECK(d.counts_revision() != rev);
  check_against_brute_force(m, d);
  REQUIRE(m.move_visible_axis(0, 5));
  REQUIRE(d.update(m));
  check_against_brute_force(m, d);
}
