#include "common/preintegration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <glm/common.hpp>

namespace voltune {

namespace {

// Extinction per reference step, -ln(1 - a), with alpha capped at 1 - 1e-9:
// a TF that reaches 1 at a single value has a finite (log-singular) integral
// there, which a sub-step landing on that value must not turn into a wall.
// A reference step at the cap lets 1e-9 through: opaque for every purpose.
double extinction(double a) { return -std::log1p(-std::clamp(a, 0.0, 1.0 - 1e-9)); }

// Front to back over k equal sub-steps of the linear value ramp: `at(v)`
// gives (r, g, b, extinction) at value v. Stops once the opacity reaches
// `enough`. Returns the associated colour and the opacity.
template <class At>
glm::dvec4 composite_substeps(const At& at, double front, double back, double length, std::uint32_t k, double enough) {
  const double h = length / k;
  glm::dvec3 colour(0.0);
  double opacity = 0.0;
  for (std::uint32_t i = 0; i < k && opacity < enough; ++i) {
    const glm::dvec4 c = at(front + (back - front) * ((i + 0.5) / k));
    const double a = -std::expm1(-h * c.w);
    colour += (1.0 - opacity) * a * glm::dvec3(c);
    opacity += (1.0 - opacity) * a;
  }
  return {colour, opacity};
}

}  // namespace

glm::dvec4 preintegrate_segment(const std::function<glm::dvec4(double)>& tf, double front, double back,
                                double length, std::uint32_t substeps) {
  const auto at = [&](double v) {
    const glm::dvec4 c = tf(v);
    return glm::dvec4(glm::dvec3(c), extinction(c.a));
  };
  const glm::dvec4 s = composite_substeps(at, front, back, length, std::max<std::uint32_t>(substeps, 1), 1.0);
  if (s.a > 0.0) return {glm::dvec3(s) / s.a, s.a};
  return {glm::dvec3(tf(0.5 * (front + back))), 0.0};
}

namespace {

// Cells of value per table step: the entries i / (size - 1) fall on cell
// borders, so every segment is a whole run of cells.
constexpr std::uint32_t kCellsPerEntry = 16;

// Each cell's mean extinction per reference step and its extinction-
// weighted mean colour, from 16 sub-samples (once per TF, not per segment
// length): a TF that touches alpha 1 has a log-singular extinction that a
// cell's middle alone over- or underestimates.
struct CellTf {
  static constexpr std::uint32_t kSubsamples = 16;
  std::vector<glm::dvec3> rgb;
  std::vector<double> tau;
  CellTf(const TransferFunction& tf, std::uint32_t cells) : rgb(cells), tau(cells) {
    for (std::uint32_t c = 0; c < cells; ++c) {
      glm::dvec3 weighted(0.0), plain(0.0);
      double sum = 0.0;
      for (std::uint32_t q = 0; q < kSubsamples; ++q) {
        const glm::dvec4 v = tf.evaluate((c + (q + 0.5) / kSubsamples) / cells);
        const double e = extinction(v.a);
        weighted += e * glm::dvec3(v);
        plain += glm::dvec3(v);
        sum += e;
      }
      tau[c] = sum / kSubsamples;
      rgb[c] = sum > 0.0 ? weighted / sum : plain / double{kSubsamples};
    }
  }
};

// Whether the TF has alpha > 0 anywhere between two table values (piecewise
// linear: at an end or at a visible control point strictly inside), in O(1)
// per entry from counts of visible points below each table value.
class Visibility {
 public:
  Visibility(const TransferFunction& tf, std::uint32_t size) : at_(size), below_(size), up_to_(size) {
    for (std::uint32_t i = 0; i < size; ++i) {
      const double v = static_cast<double>(i) / (size - 1);
      at_[i] = tf.evaluate(v).a > 0.0;
      for (const TfPoint& p : tf.points) {
        if (!(p.rgba.a > 0.0)) continue;
        below_[i] += p.value < v;
        up_to_[i] += p.value <= v;
      }
    }
  }
  bool between(std::uint32_t lo, std::uint32_t hi) const {
    return at_[lo] || at_[hi] || (hi > lo && below_[hi] > up_to_[lo]);
  }

 private:
  std::vector<bool> at_;
  std::vector<std::uint32_t> below_, up_to_;  // visible points < and <= each table value
};

// All segments of one length (m table steps, the same cell length) in one
// compositing direction, in O(cells) instead of O(cells) per segment: the
// cells' opacity from a prefix sum of optical depth, the colour as a
// difference of transmittance-weighted prefix sums. The weights are
// relative to a reference cell that moves on once the transmittance from it
// drops below e^-16 (so the difference loses at most ~1e-9 absolutely) and
// stop where they no longer count: e^-18 of the segment's own start, whose
// opacity is then 1 to float precision.
class SegmentRun {
 public:
  explicit SegmentRun(std::uint32_t cells)
      : depth_(cells + 1), weighted_(cells + 1), through_(cells + 1), cells_(cells) {}

  // order(k): the TF cell that is the k-th in compositing order.
  // out(t, colour, opacity): the segment over cells [16 t, 16 (t + m)).
  template <class Order, class Out>
  void run(const CellTf& tf, const std::vector<double>& alpha, const std::vector<double>& keep, double h,
           std::uint32_t m, const Order& order, const Out& out) {
    const std::uint32_t width = m * kCellsPerEntry;
    depth_[0] = 0.0;
    for (std::uint32_t k = 0; k < cells_; ++k) depth_[k + 1] = depth_[k] + h * tf.tau[order(k)];
    std::uint32_t filled = 0;  // weights valid from the reference up to here
    weighted_[0] = glm::dvec3(0.0);
    through_[0] = 1.0;
    for (std::uint32_t t = 0; t * kCellsPerEntry + width <= cells_; ++t) {
      const std::uint32_t s = t * kCellsPerEntry, e = s + width;
      if (s > filled || through_[s] < kRebase) {  // a new reference at s
        filled = s;
        weighted_[s] = glm::dvec3(0.0);
        through_[s] = 1.0;
      }
      while (filled < e && through_[filled] > kNegligible) {
        const std::uint32_t c = order(filled);
        weighted_[filled + 1] = weighted_[filled] + through_[filled] * alpha[c] * tf.rgb[c];
        through_[filled + 1] = through_[filled] * keep[c];
        ++filled;
      }
      const glm::dvec3 colour = (weighted_[std::min(e, filled)] - weighted_[s]) / through_[s];
      out(t, colour, -std::expm1(-(depth_[e] - depth_[s])));
    }
  }

 private:
  static constexpr double kRebase = 1.1253517471925912e-7;  // e^-16: the difference keeps ~1e-9
  static constexpr double kNegligible = 1.7139084315420129e-15;  // e^-34: e^-18 of the segment's start
  std::vector<double> depth_;         // optical depth before cell k, from the first cell
  std::vector<glm::dvec3> weighted_;  // sum of T a rgb before cell k, T from the reference
  std::vector<double> through_;       // transmittance from the reference to cell k
  std::uint32_t cells_;
};

}  // namespace

PreintegrationTable build_preintegration_table(const TransferFunction& tf, double length, std::uint32_t size,
                                               unsigned threads) {
  const auto start = std::chrono::steady_clock::now();
  PreintegrationTable t;
  t.size = std::max<std::uint32_t>(size, 2);
  t.length = length;
  t.texels.resize(std::size_t{t.size} * t.size);
  const std::uint32_t cells = (t.size - 1) * kCellsPerEntry;
  const CellTf cell_tf(tf, cells);
  const auto value = [&](std::uint32_t i) { return static_cast<double>(i) / (t.size - 1); };
  const Visibility visibility(tf, t.size);
  // Stores one entry: empty exactly when the TF is 0 all along [front,
  // back] (the cells' middles could miss a sliver at an end, and emptiness
  // decides skipping); alpha never rounded to 0 otherwise.
  const auto store = [&](std::uint32_t front, std::uint32_t back, const glm::dvec3& associated, double opacity) {
    glm::vec4& e = t.texels[std::size_t{back} * t.size + front];
    const double mid = 0.5 * (value(front) + value(back));
    if (!visibility.between(std::min(front, back), std::max(front, back))) {
      e = glm::vec4(glm::vec3(tf.evaluate(mid)), 0.0f);
    } else if (!(opacity > 0.0)) {
      e = glm::vec4(glm::vec3(tf.evaluate(mid)), std::numeric_limits<float>::min());
    } else {
      // The mean colour is a convex mix of TF colours: clamp the rounding of
      // nearly transparent segments into it.
      const glm::dvec3 mean = glm::clamp(associated / opacity, glm::dvec3(0.0), glm::dvec3(1.0));
      e = glm::vec4(glm::vec3(mean), std::max(static_cast<float>(opacity), std::numeric_limits<float>::min()));
    }
  };
  // m = 0: a constant value over the whole length, the per-sample formula.
  for (std::uint32_t i = 0; i < t.size; ++i) {
    const glm::dvec4 c = tf.evaluate(value(i));
    const double opacity = -std::expm1(-length * extinction(c.a));
    store(i, i, glm::dvec3(c) * opacity, opacity);
  }
  const auto diagonals = [&](std::uint32_t first, std::uint32_t stride) {
    SegmentRun run(cells);
    std::vector<double> alpha(cells), keep(cells);
    for (std::uint32_t m = first; m < t.size; m += stride) {
      const double h = length / (m * kCellsPerEntry);  // ray length of one cell
      for (std::uint32_t c = 0; c < cells; ++c) {
        // One exp per cell: alpha's rounding is absolute here (it weighs colour).
        keep[c] = cell_tf.tau[c] > 0.0 ? std::exp(-h * cell_tf.tau[c]) : 1.0;
        alpha[c] = 1.0 - keep[c];
      }
      run.run(cell_tf, alpha, keep, h, m, [](std::uint32_t k) { return k; },
              [&](std::uint32_t i, const glm::dvec3& col, double a) { store(i, i + m, col, a); });
      const std::uint32_t last = t.size - 1;
      run.run(cell_tf, alpha, keep, h, m, [&](std::uint32_t k) { return cells - 1 - k; },
              [&](std::uint32_t j, const glm::dvec3& col, double a) { store(last - j, last - j - m, col, a); });
    }
  };
  unsigned n = threads != 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  n = std::min(n, t.size - 1);
  std::vector<std::thread> pool;
  for (unsigned w = 1; w < n; ++w) pool.emplace_back(diagonals, 1 + w, n);
  diagonals(1, n);
  for (auto& th : pool) th.join();
  t.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return t;
}

}  // namespace voltune
