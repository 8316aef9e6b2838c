// The oracle's per-sample and per-ray steps (see oracle.hpp, docs/oracle.md).
#include "tests/oracle/oracle.hpp"

#include "common/preintegration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace voltune::oracle {

namespace {

constexpr double kParallel = 1e-20;       // the shader's slab-parallel threshold
constexpr double kFloatEps = 0x1p-24;     // unit roundoff of float32
constexpr double kInf = std::numeric_limits<double>::infinity();

// Stored value (before the value map) of voxel (x, y, z) as a UNORM/float
// texel: what the texture unit interpolates.
double stored(const Volume& v, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return v.stored_unit(x + std::size_t{v.dims[0]} * (y + std::size_t{v.dims[1]} * z));
}

// Clamp-to-edge linear filter along one axis: texel centres at (i + 0.5) / n,
// so u = tc n - 0.5, clamped to the first and last centre.
struct Lerp1 {
  std::uint32_t i0 = 0, i1 = 0;
  double w = 0.0;  // weight of i1
};
Lerp1 lerp_axis(double tc, std::uint32_t n) {
  const double last = static_cast<double>(n) - 1.0;
  const double u = std::clamp(tc * static_cast<double>(n) - 0.5, 0.0, last);
  const double base = std::floor(u);
  Lerp1 l;
  l.i0 = static_cast<std::uint32_t>(base);
  l.i1 = std::min(l.i0 + 1, n - 1);
  l.w = u - base;
  return l;
}

double lerp(double a, double b, double w) { return a + (b - a) * w; }

}  // namespace

std::optional<Interval> intersect_box(const Ray& ray, const Box& box) {
  Interval r;
  r.t_near = -kInf;
  r.t_far = kInf;
  for (int a = 0; a < 3; ++a) {
    const double o = ray.origin[a];
    const double d = ray.direction[a];
    if (std::abs(d) < kParallel) {
      if (o < box.min[a] || o > box.max[a]) return std::nullopt;
      continue;
    }
    const double ta = (box.min[a] - o) / d;
    const double tb = (box.max[a] - o) / d;
    const double lo = std::min(ta, tb);
    const double hi = std::max(ta, tb);
    if (lo > r.t_near) r.t_near = lo, r.near_axis = a;
    if (hi < r.t_far) r.t_far = hi, r.far_axis = a;
  }
  if (!(r.t_far > r.t_near)) return std::nullopt;
  return r;
}

double sample_volume(const Volume& volume, const glm::dvec3& tc) {
  const Lerp1 x = lerp_axis(tc.x, volume.dims[0]);
  const Lerp1 y = lerp_axis(tc.y, volume.dims[1]);
  const Lerp1 z = lerp_axis(tc.z, volume.dims[2]);
  const auto s = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return stored(volume, i, j, k); };
  const double c00 = lerp(s(x.i0, y.i0, z.i0), s(x.i1, y.i0, z.i0), x.w);
  const double c10 = lerp(s(x.i0, y.i1, z.i0), s(x.i1, y.i1, z.i0), x.w);
  const double c01 = lerp(s(x.i0, y.i0, z.i1), s(x.i1, y.i0, z.i1), x.w);
  const double c11 = lerp(s(x.i0, y.i1, z.i1), s(x.i1, y.i1, z.i1), x.w);
  const double value = lerp(lerp(c00, c10, y.w), lerp(c01, c11, y.w), z.w);
  // The value map is affine, so mapping after interpolating equals
  // interpolating the mapped voxels (before the clamp), as the shader does.
  return std::clamp(value * volume.normalise_scale() + volume.normalise_bias(), 0.0, 1.0);
}

TransferLookup::TransferLookup(const TransferFunction& tf, const OracleOptions& options, double preintegration_length)
    : tf_(&tf), preint_length_(preintegration_length) {
  if (options.use_table) {
    const std::size_t n = std::max<std::uint32_t>(options.table_size, 2);
    for (const glm::vec4& e : tf.bake(n)) table_.emplace_back(e);
    if (preintegration_length > 0.0) {
      const PreintegrationTable t = build_preintegration_table(tf, preintegration_length, 256, 1);
      preint_size_ = t.size;
      for (const glm::vec4& e : t.texels) preint_.emplace_back(e);
    }
  }
}

namespace {

// Where a value falls in an n-entry table: linear filter at (v (n - 1) + 0.5) / n
// with texel centres at (i + 0.5) / n, so the continuous index is v (n - 1),
// clamped to the table.
struct TableSpot {
  std::size_t i0 = 0, i1 = 0;
  double w = 0.0;
};
TableSpot table_spot(double value, std::size_t n) {
  const double last = static_cast<double>(n - 1);
  const double u = std::clamp(value * last, 0.0, last);
  const double base = std::floor(u);
  const auto i0 = static_cast<std::size_t>(base);
  return {i0, std::min(i0 + 1, n - 1), u - base};
}

double baked_entry(double a, double exponent) {
  if (a <= 0.0 || a >= 1.0) return a;
  return std::max(static_cast<float>(-std::expm1(exponent * std::log1p(-a))), std::numeric_limits<float>::min());
}

}  // namespace

glm::dvec4 TransferLookup::operator()(double value) const {
  if (table_.empty()) return tf_->evaluate(value);
  const TableSpot t = table_spot(value, table_.size());
  return table_[t.i0] + (table_[t.i1] - table_[t.i0]) * t.w;
}

double TransferLookup::baked_alpha(double value, double exponent) const {
  const TableSpot t = table_spot(value, table_.size());
  const double a0 = baked_entry(table_[t.i0].a, exponent), a1 = baked_entry(table_[t.i1].a, exponent);
  return a0 + (a1 - a0) * t.w;
}

glm::dvec4 TransferLookup::segment(double front, double back, double length) const {
  if (preint_.empty()) {
    // Sub-steps well below the GPU table's 1/256 and the TF's 1/1024 of value.
    const auto k = static_cast<std::uint32_t>(64.0 + std::ceil(std::abs(back - front) * 8192.0));
    return preintegrate_segment([this](double v) { return tf_->evaluate(v); }, front, back, length, k);
  }
  const TableSpot x = table_spot(front, preint_size_), y = table_spot(back, preint_size_);
  const auto at = [&](std::size_t i, std::size_t j) { return preint_[j * preint_size_ + i]; };
  glm::dvec4 c = (at(x.i0, y.i0) * (1.0 - x.w) + at(x.i1, y.i0) * x.w) * (1.0 - y.w) +
                 (at(x.i0, y.i1) * (1.0 - x.w) + at(x.i1, y.i1) * x.w) * y.w;
  if (length < preint_length_ && c.a < 1.0) c.a = 1.0 - std::pow(1.0 - c.a, length / preint_length_);
  return c;
}

double correct_opacity(double alpha, double segment, double reference) {
  if (alpha >= 1.0) return 1.0;
  if (alpha <= 0.0) return 0.0;
  return 1.0 - std::pow(1.0 - alpha, segment / reference);
}

glm::dvec3 gradient(const Volume& volume, const glm::dvec3& tc) {
  glm::dvec3 g;
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 step(0.0);
    step[a] = 1.0 / static_cast<double>(volume.dims[static_cast<std::size_t>(a)]);
    g[a] = (sample_volume(volume, tc + step) - sample_volume(volume, tc - step)) / (2.0 * volume.spacing[a]);
  }
  return g;
}

glm::dvec3 shade(const glm::dvec3& colour, const glm::dvec3& g, const glm::dvec3& dir, const Lighting& lighting,
                 double flat_threshold) {
  const double len = glm::length(g);
  if (len <= flat_threshold) return colour;
  const double ndl = std::abs(glm::dot(g / len, dir));
  return colour * (lighting.ambient + lighting.diffuse * ndl) + glm::dvec3(lighting.specular * std::pow(ndl, lighting.shininess));
}

void composite(Accumulator& acc, const glm::dvec3& colour, double alpha) {
  acc.colour += (1.0 - acc.opacity) * alpha * colour;
  acc.opacity += (1.0 - acc.opacity) * alpha;
}

double float32_chord_error(const Ray& ray, const Box& box, const Interval& hit, double t0) {
  // t = (b - o) / d in float32 with b, o and d rounded: first-order error
  //   |dt| <= (|db| + |do|) / |d| + |t| |dd| / |d| + 3 eps |t|,
  // |db| <= eps |b|, |do| <= eps |o| (uniform conversion), |dd| <= 16 eps
  // (ndc, the three-term sum and normalize, each a few roundings).
  const auto end_error = [&](int axis, double t, bool near) {
    if (axis < 0) return 0.0;
    const double d = std::abs(ray.direction[axis]);
    const double o = std::abs(ray.origin[axis]);
    const double b = std::max(std::abs(box.min[axis]), std::abs(box.max[axis]));
    const double e = kFloatEps * ((b + o) / d + 16.0 * std::abs(t) / d + 3.0 * std::abs(t));
    // An entry behind the eye clamps to exactly 0 unless the error reaches 0.
    if (near && t < 0.0 && -t > e) return 0.0;
    return e;
  };
  const double e0 = end_error(hit.near_axis, hit.t_near, true);
  const double e1 = end_error(hit.far_axis, hit.t_far, false);
  const double t1 = hit.t_far;
  // The subtraction and the division by the float32 step add ~3 eps L.
  const double e = e0 + e1 + 3.0 * kFloatEps * (std::abs(t0) + std::abs(t1));
  return 4.0 * e;  // safety factor for the first-order estimate
}

Optimisations Optimisations::of(const RenderParams& params) {
  Optimisations o;
  if (params.ert) o.ert_threshold = params.ert_threshold;
  o.ess_factor = params.ess ? params.ess_factor : 0;
  o.adaptive = params.adaptive;
  return o;
}

OracleRay march(const Volume& volume, const TransferLookup& tf, const Ray& ray, const RenderParams& params,
                const Optimisations& opt) {
  OracleRay r;
  const Box box = centred_box(volume.extent());
  const glm::dvec3 extent = box.max - box.min;
  const double ref_step = volume.min_spacing();
  const double step = params.sample_dist * ref_step;
  const double flat = 1e-6 / ref_step;
  const bool baked = params.opacity_table && tf.uses_table();  // the GPU's opacity table, mirrored
  r.count_margin = kInf;
  r.ert_margin = kInf;
  const auto hit = intersect_box(ray, box);
  if (!hit) {
    // Near misses: the slabs overlap by -margin (an empty interval).
    Interval probe;
    probe.t_near = -kInf;
    probe.t_far = kInf;
    bool parallel_outside = false;
    for (int a = 0; a < 3; ++a) {
      const double d = ray.direction[a];
      if (std::abs(d) < kParallel) {
        parallel_outside = parallel_outside || ray.origin[a] < box.min[a] || ray.origin[a] > box.max[a];
        continue;
      }
      const double ta = (box.min[a] - ray.origin[a]) / d;
      const double tb = (box.max[a] - ray.origin[a]) / d;
      if (std::min(ta, tb) > probe.t_near) probe.t_near = std::min(ta, tb), probe.near_axis = a;
      if (std::max(ta, tb) < probe.t_far) probe.t_far = std::max(ta, tb), probe.far_axis = a;
    }
    if (!parallel_outside && std::isfinite(probe.t_near) && std::isfinite(probe.t_far) && probe.t_far > 0.0) {
      r.count_margin = probe.t_near - probe.t_far;
      r.count_error = float32_chord_error(ray, box, probe, std::max(probe.t_near, 0.0));
      r.enter_ambiguous = r.count_ambiguous();
    }
    r.final_colour = params.background;
    return r;
  }
  r.t0 = std::max(hit->t_near, 0.0);
  r.t1 = hit->t_far;
  const double length = r.t1 - r.t0;
  r.count_error = float32_chord_error(ray, box, *hit, r.t0);
  r.count_margin = std::abs(length);
  r.enter_ambiguous = r.count_margin <= r.count_error;
  if (!(length > 0.0)) {
    r.final_colour = params.background;
    return r;
  }
  r.entered = true;
  const double x = length / step;
  const double n_real = std::max(1.0, std::ceil(x));
  r.segments = static_cast<std::uint32_t>(n_real);
  const std::uint32_t n = r.segments;
  // n changes where L / step crosses an integer >= 1.
  r.count_margin = std::min(r.count_margin, step * std::abs(x - std::max(1.0, std::round(x))));

  // The shader's loop (raycast.comp): with no optimisations it visits every
  // segment once, in order.
  const bool ess = opt.ess_factor > 0;
  std::uint32_t s = 0, previous = 0, walk_until = 0;
  bool skipped = false;
  while (s < n) {
    ++r.iterations;
    const double seg_start = static_cast<double>(s) * step;
    const double seg_len = s + 1 == n ? length - seg_start : step;
    const double t = r.t0 + seg_start + 0.5 * seg_len;
    const glm::dvec3 tc = (ray.origin + t * ray.direction - box.min) / extent;
    const auto value_at = [&](double at) { return sample_volume(volume, (ray.origin + at * ray.direction - box.min) / extent); };
    // Pre-integrated: the segment from the value at its start to the value at its end.
    const double v = params.preintegrated ? value_at(r.t0 + seg_start + seg_len) : sample_volume(volume, tc);
    const glm::dvec4 rgba =
        params.preintegrated ? tf.segment(value_at(r.t0 + seg_start), v, seg_len / ref_step) : tf(v);
    ++r.samples;
    if (rgba.a > 0.0) {
      if (ess && opt.adaptive && skipped) {
        walk_until = s;
        s = previous + 1;
        skipped = false;
        continue;
      }
      ++r.non_empty;
      // With the GPU's opacity table a whole segment reads the baked alpha; a
      // shorter last one (and every segment without it) the exact formula.
      const bool whole = !(s + 1 == n && seg_len < step);
      const double alpha = params.preintegrated   ? rgba.a
                           : baked && whole ? tf.baked_alpha(v, params.sample_dist)
                                            : correct_opacity(rgba.a, seg_len, ref_step);
      glm::dvec3 c(rgba);
      if (params.shading) c = shade(c, gradient(volume, tc), ray.direction, params.lighting, flat);
      composite(r.acc, c, alpha);
      if (opt.ert_threshold) {
        // A >= 0 holds in float32 too (A += (1 - A) a' with a' >= 0): a
        // threshold <= 0 decides alike whatever the rounding.
        if (*opt.ert_threshold > 0.0) {
          r.ert_margin = std::min(r.ert_margin, std::abs(r.acc.opacity - *opt.ert_threshold));
        }
        if (r.acc.opacity >= *opt.ert_threshold) {
          r.terminated = s + 1 < n;
          break;
        }
      }
      previous = s;
      ++s;
      skipped = false;
    } else {
      previous = s;
      if (ess && s >= walk_until && s + 1 < n) {
        const std::uint32_t next = std::min(s + opt.ess_factor, n - 1);
        skipped = next > s + 1;
        s = next;
      } else {
        ++s;
        skipped = false;
      }
    }
  }
  r.final_colour = r.acc.colour + (1.0 - r.acc.opacity) * params.background;
  return r;
}

Ray lowres_ray(const Camera& camera, std::uint32_t wall_width, std::uint32_t wall_height, double image_factor,
               std::uint32_t kx, std::uint32_t ky) {
  const double px = (static_cast<double>(kx) + 0.5) * image_factor;
  const double py = (static_cast<double>(ky) + 0.5) * image_factor;
  return wall_ray(camera, wall_width, wall_height, px, py);
}

OracleRay trace_ray(const Volume& volume, const TransferFunction& tf, const Camera& camera, const TileView& view,
                    const RenderParams& params, std::uint32_t kx, std::uint32_t ky, const OracleOptions& options) {
  const TransferLookup lookup(tf, options, params.preintegrated ? params.sample_dist : 0.0);
  return march(volume, lookup, lowres_ray(camera, view.wall_width, view.wall_height, params.image_factor, kx, ky),
               params, options.optimisations);
}

}  // namespace voltune::oracle
