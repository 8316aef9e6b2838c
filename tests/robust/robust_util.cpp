// Shared helpers of the [robust] tests (robust_util.hpp).
#include "tests/robust/robust_util.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <glm/common.hpp>

#include "common/image_quality.hpp"

namespace voltune::robust {

using namespace voltune::test;

Unorm8Tolerance unorm8_tolerance(const std::string& spec) {
  // Measured on lavapipe, 96x96, orbit 30,20 (unshaded / shaded): ml:32 5 / 4
  // levels, 55.4 / 54.9 dB, MS-SSIM 0.99997 / 0.99994; sphere:32 1 / 3, 66.2 /
  // 62.2 dB, 0.99999 / 0.99998; jet:64x32x32 1 / 4, 67.1 / 63.0 dB, 0.99999 /
  // 0.99998; jet with spacing (0.5, 1, 1.5) 6, 61.3 dB; axis-aligned and
  // grazing sphere views <= 3, >= 60.6 dB.
  if (spec.starts_with("ml:")) return {8, 50.0, 0.9995};  // steepest TF (slopes 4-5.3)
  if (spec.starts_with("jet:")) return {9, 57.0, 0.9998};
  return {5, 57.0, 0.9998};  // sphere (grey TF); constant volumes filter exactly
}

bool report_enabled() {
  static const bool on = [] {
    const char* e = std::getenv("VOLTUNE_ORACLE_REPORT");
    return e != nullptr && std::string(e) != "0";
  }();
  return on;
}

bool exact_float_filter() { return gpu().device.info().kind == vk::DeviceKind::Cpu; }

Camera orbit(const Volume& v, double az, double el, double dist) {
  return orbit_camera(centred_box(v.extent()), az, el, dist);
}

RenderParams plain(bool shading) {
  RenderParams p;
  p.ert = false;
  p.ess = false;
  p.ess_grid = false;
  p.gradients = GradientSource::Central;  // the oracle's gradients
  p.shading = shading;
  return p;
}

Volume float_copy(const Volume& v) {
  Volume f = v;
  f.type = VoxelType::Float32;
  f.voxels.assign(v.voxel_count() * sizeof(float), std::byte{0});
  std::size_t i = 0;
  for (std::uint32_t z = 0; z < v.dims[2]; ++z)
    for (std::uint32_t y = 0; y < v.dims[1]; ++y)
      for (std::uint32_t x = 0; x < v.dims[0]; ++x, ++i) {
        const auto value = static_cast<float>(v.normalised(x, y, z));
        std::memcpy(f.voxels.data() + i * sizeof(float), &value, sizeof(float));
      }
  f.value_min = 0.0;
  f.value_max = 1.0;
  f.source_offset = 0.0;
  f.description = v.description + " (float32)";
  return f;
}

Volume constant_volume(std::uint32_t n, std::uint8_t value) {
  Volume v;
  v.dims = {n, n, n};
  v.type = VoxelType::UInt8;
  v.value_min = 0.0;
  v.value_max = 255.0;
  v.voxels.assign(v.voxel_count(), std::byte{value});
  v.description = "constant:" + std::to_string(n) + "=" + std::to_string(value);
  return v;
}

double table_error(const TransferFunction& tf, std::optional<double> opacity_exponent) {
  oracle::OracleOptions table;
  table.use_table = true;
  const oracle::TransferLookup lookup(tf, table);
  double e = 0.0;
  for (int i = 0; i <= 400000; ++i) {
    const double v = i / 400000.0;
    const glm::dvec4 exact = tf.evaluate(v);
    const glm::dvec4 d = glm::abs(lookup(v) - exact);
    e = std::max({e, d.r, d.g, d.b, d.a});
    if (opacity_exponent) {
      e = std::max(e, std::abs(lookup.baked_alpha(v, *opacity_exponent) -
                               oracle::correct_opacity(exact.a, *opacity_exponent, 1.0)));
    }
  }
  return e;
}

TransferFunction constant_tf(const glm::dvec3& rgb, double alpha) {
  return {"constant", {{0.0, {rgb, alpha}}, {1.0, {rgb, alpha}}}};
}

Agreement agreement(const ImageRGBA8& gpu_image, const oracle::OracleImage& ref) {
  REQUIRE(gpu_image.width == ref.width);
  REQUIRE(gpu_image.height == ref.height);
  const ImageRGBA8 ref8 = oracle::to_rgba8(ref);
  const ImageDiff d = compare(gpu_image, ref8);
  Agreement a;
  a.max_abs = d.max_abs;
  a.psnr = d.psnr;
  a.differing = d.differing_pixels;
  for (std::size_t p = 0; p < ref.colour.size(); ++p) {
    for (std::size_t c = 0; c < 3; ++c) {
      const double exact = 255.0 * std::clamp(ref.colour[p][static_cast<int>(c)], 0.0, 1.0);
      a.max_dev = std::max(a.max_dev, std::abs(double(gpu_image.pixels[p * 4 + c]) - exact));
    }
  }
  auto ms = msssim_rgb(gpu_image, ref8);
  REQUIRE(ms.ok());
  a.msssim = ms->mssim;
  return a;
}

std::string Run::describe() const {
  std::ostringstream out;
  out << what << ": max " << a.max_abs << " levels, deviation " << a.max_dev << ", PSNR " << a.psnr
      << " dB, MS-SSIM " << a.msssim << ", " << a.differing << " pixels differ";
  return out.str();
}

Run run(const Volume& vol, const TransferFunction& tf, const Camera& cam, const TileView& view,
        const RenderParams& params, bool use_table, const std::string& what,
        const oracle::Optimisations& optimisations, const RenderOptions& options) {
  Run r;
  r.what = what + (use_table ? " (TF table)" : " (exact TF)");
  r.optimised = optimisations.ert_threshold.has_value() || optimisations.ess_factor > 0;
  // The oracle is the paper's ray caster: central differences of the
  // trilinear field and no occupancy grid (whose counters it does not
  // model). Both levers are checked against the paper's path on the GPU in
  // tests/display/test_levers.cpp (the grid bit for bit, hard views included).
  RenderParams gpu_params = params;
  if (gpu_params.gradients == GradientSource::Auto) gpu_params.gradients = GradientSource::Central;
  gpu_params.ess_grid = false;
  r.gpu = render_or_fail(caster_with(vol, tf), cam, view, gpu_params, options);
  oracle::OracleOptions o;
  o.use_table = use_table;
  o.optimisations = optimisations;
  r.ref = oracle::render_oracle(vol, tf, cam, view, params, o);
  r.a = agreement(r.gpu.image, r.ref);
  REQUIRE(r.gpu.counters.has_value());
  if (report_enabled()) {
    const GpuCounters& g = *r.gpu.counters;
    const oracle::OracleStats& s = r.ref.stats;
    std::printf("%-64s max %d dev %.3f PSNR %6.2f MS-SSIM %.6f diff px %4zu | rays %llu/%llu samples "
                "%llu/%llu non-empty %llu/%llu ert %llu/%llu ambiguous %llu/%llu/%llu\n",
                r.what.c_str(), r.a.max_abs, r.a.max_dev, r.a.psnr, r.a.msssim, r.a.differing,
                static_cast<unsigned long long>(g.rays), static_cast<unsigned long long>(s.rays),
                static_cast<unsigned long long>(g.samples), static_cast<unsigned long long>(s.samples),
                static_cast<unsigned long long>(g.non_empty), static_cast<unsigned long long>(s.non_empty),
                static_cast<unsigned long long>(g.ert_rays), static_cast<unsigned long long>(s.ert_rays),
                static_cast<unsigned long long>(s.ambiguous_rays),
                static_cast<unsigned long long>(s.enter_ambiguous_rays),
                static_cast<unsigned long long>(s.ert_ambiguous_rays));
  }
  return r;
}

void check_counters(const Run& r) {
  // With ERT and ESS off: one sample per segment, so the GPU's sums equal the
  // oracle's except for rays whose chord L lies within float32 error of a
  // point where ceil(L / step) or "entered" changes (count_ambiguous(); at
  // most one sample each).
  const GpuCounters& g = *r.gpu.counters;
  const oracle::OracleStats& s = r.ref.stats;
  INFO(r.what << ": GPU rays " << g.rays << " samples " << g.samples << " ert " << g.ert_rays << "; oracle rays "
              << s.rays << " samples " << s.samples << " ert " << s.ert_rays << ", " << s.ambiguous_rays
              << " ambiguous rays (" << s.enter_ambiguous_rays << " on entering, " << s.ert_ambiguous_rays
              << " at the ERT threshold) of " << s.lowres_samples);
  const auto diff = [](std::uint64_t a, std::uint64_t b) { return a > b ? a - b : b - a; };
  CHECK(diff(g.rays, s.rays) <= s.enter_ambiguous_rays);
  // The bound means something only while few rays are near a decision. Where
  // many are (an eye exactly on a face: every outgoing ray has a chord of
  // length 0 at t = 0), the counts must be equal.
  const bool few_ambiguous = s.ambiguous_rays * 50 <= s.lowres_samples;
  if (!few_ambiguous) {
    CHECK(g.rays == s.rays);
    CHECK(g.samples == s.samples);
  }
  if (!r.optimised) {
    CHECK(diff(g.samples, s.samples) <= s.ambiguous_rays);
    CHECK(g.ert_rays == 0);
    CHECK(g.iterations == g.samples);
  } else {
    CHECK(diff(g.ert_rays, s.ert_rays) <= s.ambiguous_rays + s.ert_ambiguous_rays);
  }
}

void check_float_path(const Run& r, double tf_error, const std::string& spec) {
  INFO(r.describe() << "; table error " << tf_error);
  if (!exact_float_filter()) {
    WARN("device filters with quantised weights: float32 texels get the UNORM8 tolerances");
    const Unorm8Tolerance t = unorm8_tolerance(spec);
    CHECK(r.a.max_abs <= t.max_abs);
    CHECK(r.a.psnr >= t.psnr);
    return;
  }
  CHECK(r.a.max_dev <= kRounding + kFloat32 + 2.0 * 255.0 * tf_error);
  CHECK(r.a.psnr >= kFloatPsnr);
}

void check_unorm8_path(const Run& r, const Unorm8Tolerance& t) {
  INFO(r.describe());
  CHECK(r.a.max_abs <= t.max_abs);
  CHECK(r.a.psnr >= t.psnr);
  CHECK(r.a.msssim >= t.msssim);
}

void compare_all(const Volume& vol, const TransferFunction& tf, const Camera& cam, const TileView& view,
                 const RenderParams& params, const std::string& what, std::optional<Unorm8Tolerance> unorm8) {
  const double tf_error =
      table_error(tf, params.opacity_table ? std::optional<double>(params.sample_dist) : std::nullopt);
  const Volume f = vol.type == VoxelType::Float32 ? vol : float_copy(vol);
  for (bool table : {true, false}) {
    const Run r = run(f, tf, cam, view, params, table, what + " float32");
    check_float_path(r, table ? 0.0 : tf_error, vol.description);
    check_counters(r);
    if (table && exact_float_filter()) {
      // Same texels, same table: a sample can only flip between empty and
      // non-empty where its alpha is within float32 error of 0. Measured: at
      // most 2 of 10^5 samples.
      const auto g = static_cast<double>(r.gpu.counters->non_empty);
      const auto o = static_cast<double>(r.ref.stats.non_empty);
      INFO(r.what << ": non-empty samples GPU " << g << ", oracle " << o);
      CHECK(std::abs(g - o) <= 4.0 + 1e-4 * o);
    }
  }
  if (vol.type == VoxelType::UInt8) {
    const Run r = run(vol, tf, cam, view, params, false, what + " unorm8");
    check_unorm8_path(r, unorm8 ? *unorm8 : unorm8_tolerance(vol.description));
    check_counters(r);
  }
}

Homogeneous against_exact(const Volume& vol, const ImageRGBA8& image, const Camera& cam, const TileView& view,
                          const RenderParams& p, const glm::dvec3& rgb, double alpha) {
  Homogeneous h;
  const Box box = centred_box(vol.extent());
  const double step = p.sample_dist * vol.min_spacing();
  for (std::uint32_t y = 0; y < view.tile.height; ++y) {
    for (std::uint32_t x = 0; x < view.tile.width; ++x) {
      const Ray ray = oracle::lowres_ray(cam, view.wall_width, view.wall_height, 1.0, x, y);
      const auto hit = oracle::intersect_box(ray, box);
      double a = 0.0;
      if (hit && hit->t_far > std::max(hit->t_near, 0.0)) {
        const double length = hit->t_far - std::max(hit->t_near, 0.0);
        a = 1.0 - std::pow(1.0 - alpha, length / vol.min_spacing());
        ++h.entered;
        h.min_opacity = std::min(h.min_opacity, a);
        const double q = length / step;
        h.samples += static_cast<std::uint64_t>(std::max(1.0, std::ceil(q)));
        if (std::abs(q - std::round(q)) < 1e-4) ++h.ambiguous;
      }
      h.max_opacity = std::max(h.max_opacity, a);
      for (int c = 0; c < 3; ++c) {
        const double exact = 255.0 * (rgb[c] * a + (1.0 - a) * p.background[c]);
        h.max_dev = std::max(h.max_dev, std::abs(double(image.at(x, y)[c]) - exact));
      }
    }
  }
  return h;
}

}  // namespace voltune::robust
