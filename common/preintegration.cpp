#include "common/preintegration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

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

// The TF on a fine grid as (r, g, b) and its extinction, so a sub-step costs
// one exp and a lerp (sub-steps sit between grid points).
struct FineTf {
  static constexpr std::uint32_t kEntries = 4096;
  std::vector<glm::dvec4> rgb_tau;

  explicit FineTf(const TransferFunction& tf) : rgb_tau(kEntries) {
    for (std::uint32_t i = 0; i < kEntries; ++i) {
      const glm::dvec4 c = tf.evaluate(static_cast<double>(i) / (kEntries - 1));
      rgb_tau[i] = {c.r, c.g, c.b, extinction(c.a)};
    }
  }
  glm::dvec4 operator()(double v) const {
    const double u = std::clamp(v, 0.0, 1.0) * (kEntries - 1);
    const auto i0 = std::min(static_cast<std::uint32_t>(u), kEntries - 2);
    const double w = u - i0;
    const glm::dvec4& a = rgb_tau[i0];
    const glm::dvec4& b = rgb_tau[i0 + 1];
    return a + (b - a) * w;
  }
};

// Whether the TF has alpha > 0 anywhere in [lo, hi] (piecewise linear: at
// an end or at a control point inside).
bool visible_between(const TransferFunction& tf, double lo, double hi) {
  if (tf.evaluate(lo).a > 0.0 || tf.evaluate(hi).a > 0.0) return true;
  return std::any_of(tf.points.begin(), tf.points.end(),
                     [&](const TfPoint& p) { return p.value > lo && p.value < hi && p.rgba.a > 0.0; });
}

glm::vec4 table_entry(const FineTf& fine, const TransferFunction& tf, double front, double back, double length) {
  // Empty exactly when the TF is 0 all along (decided first: no sub-steps to
  // integrate), also where the sub-steps' middles would miss a sliver at an
  // end: emptiness decides skipping.
  if (!visible_between(tf, std::min(front, back), std::max(front, back))) {
    return glm::vec4(glm::vec3(tf.evaluate(0.5 * (front + back))), 0.0f);
  }
  const auto k = static_cast<std::uint32_t>(std::clamp(std::ceil(std::abs(back - front) * 1024.0), 1.0, 1024.0));
  // Past 1 - 1e-12 the rest changes no float of the entry.
  const glm::dvec4 s = composite_substeps(fine, front, back, length, k, 1.0 - 1e-12);
  const double opacity = s.a;
  if (!(opacity > 0.0)) return glm::vec4(glm::vec3(tf.evaluate(0.5 * (front + back))), std::numeric_limits<float>::min());
  return {glm::vec3(glm::dvec3(s) / opacity), std::max(static_cast<float>(opacity), std::numeric_limits<float>::min())};
}

}  // namespace

PreintegrationTable build_preintegration_table(const TransferFunction& tf, double length, std::uint32_t size,
                                               unsigned threads) {
  const auto start = std::chrono::steady_clock::now();
  PreintegrationTable t;
  t.size = std::max<std::uint32_t>(size, 2);
  t.length = length;
  t.texels.resize(std::size_t{t.size} * t.size);
  const FineTf fine(tf);
  const auto rows = [&](std::uint32_t first, std::uint32_t stride) {
    for (std::uint32_t j = first; j < t.size; j += stride) {
      const double back = static_cast<double>(j) / (t.size - 1);
      for (std::uint32_t i = 0; i < t.size; ++i) {
        t.texels[std::size_t{j} * t.size + i] =
            table_entry(fine, tf, static_cast<double>(i) / (t.size - 1), back, length);
      }
    }
  };
  unsigned n = threads != 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  n = std::min(n, t.size);
  std::vector<std::thread> pool;
  for (unsigned w = 1; w < n; ++w) pool.emplace_back(rows, w, n);
  rows(0, n);
  for (auto& th : pool) th.join();
  t.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return t;
}

}  // namespace voltune
