#pragma once
// Shared helpers of the [robust] tests: GPU renders compared with the float64
// oracle (tests/oracle), with the tolerances derived in
// tests/robust/test_oracle_vs_gpu.cpp and docs/robustness.md.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <string>

#include "common/camera.hpp"
#include "common/image.hpp"
#include "common/render_params.hpp"
#include "common/transfer_function.hpp"
#include "common/volume.hpp"
#include "display/raycaster.hpp"
#include "tests/display/gpu_fixture.hpp"
#include "tests/oracle/oracle.hpp"

namespace voltune::robust {

// ---- Tolerances (derivation in test_oracle_vs_gpu.cpp's header comment) ------

inline constexpr double kRounding = 0.5;   // 8-bit rounding of the GPU's output
inline constexpr double kFloat32 = 0.05;   // float32 arithmetic (estimate < 0.01)
inline constexpr double kFloatPsnr = 70.0; // float32 texels: at most 1 in 150 values 1 level off

// UNORM8 texels against the exact TF: measured filter precision with a margin.
struct Unorm8Tolerance {
  int max_abs;
  double psnr;
  double msssim;
};
Unorm8Tolerance unorm8_tolerance(const std::string& spec);
// Camera inside: a voxel covers many pixels (see test_oracle_vs_gpu.cpp).
inline constexpr Unorm8Tolerance kUnorm8Inside{12, 35.0, 0.96};

// ---- Helpers --------------------------------------------------------------------

// VOLTUNE_ORACLE_REPORT=1 prints every measured figure.
bool report_enabled();
// lavapipe (and any CPU device) filters float32 texels in float32.
bool exact_float_filter();

Camera orbit(const Volume& v, double az, double el, double dist = 1.0);
// ERT, ESS and the occupancy grid off, central-difference gradients (the
// oracle's plain integral), shading as asked.
RenderParams plain(bool shading);
// The same normalised field stored as float32 texels with range [0, 1].
Volume float_copy(const Volume& v);
// Every voxel `value` out of 0..255 (a constant field of value / 255).
Volume constant_volume(std::uint32_t n, std::uint8_t value);
// A float32 volume of f(x, y, z); its value range is the values' min and max.
template <class F>
Volume float_volume(std::array<std::uint32_t, 3> dims, F&& f, const std::string& description);
// max over v of |TF table - TF| over all four channels (dense scan); with an
// exponent (sampleDist, the GPU's opacity table) also of |baked alpha of a whole
// segment - its exact 1 - (1 - alpha)^exponent|.
double table_error(const TransferFunction& tf, std::optional<double> opacity_exponent = std::nullopt);
// A transfer function of constant colour and opacity.
TransferFunction constant_tf(const glm::dvec3& rgb, double alpha);

struct Agreement {
  int max_abs = 0;          // largest channel difference of the 8-bit images
  double max_dev = 0.0;     // largest |GPU 8-bit - 255 * oracle| (oracle unrounded)
  double psnr = 0.0;        // of the 8-bit images
  double msssim = 0.0;
  std::size_t differing = 0;
};
Agreement agreement(const ImageRGBA8& gpu_image, const oracle::OracleImage& ref);

struct Run {
  std::string what;
  bool optimised = false;  // the oracle replayed ERT / ESS (Optimisations)
  FrameResult gpu;
  oracle::OracleImage ref;
  Agreement a;
  std::string describe() const;
};

// Renders on the GPU and with the oracle (TF table or exact TF) and compares.
Run run(const Volume& vol, const TransferFunction& tf, const Camera& cam, const TileView& view,
        const RenderParams& params, bool use_table, const std::string& what,
        const oracle::Optimisations& optimisations = {}, const RenderOptions& options = {});

// Counters against the oracle's, within the rays near a float32 decision.
void check_counters(const Run& r);
// Float32 texels: within rounding + float32 (+ table error with the exact TF).
void check_float_path(const Run& r, double tf_error, const std::string& spec);
void check_unorm8_path(const Run& r, const Unorm8Tolerance& t);

// One view, both storages (float32 texels always, UNORM8 when the volume is
// uint8), both TF modes for float32.
void compare_all(const Volume& vol, const TransferFunction& tf, const Camera& cam, const TileView& view,
                 const RenderParams& params, const std::string& what,
                 std::optional<Unorm8Tolerance> unorm8 = std::nullopt);

// A constant medium of opacity `alpha` per voxel and colour `rgb`: the exact
// final colour of each pixel (image factor 1) from the chord of its ray,
// 1 - (1 - alpha)^(L / ref) whatever the step, against a GPU image.
struct Homogeneous {
  double max_dev = 0.0;        // largest |GPU - 255 * exact| over channels and pixels
  std::size_t entered = 0;     // rays with a chord
  double max_opacity = 0.0;    // of the exact answer
  double min_opacity = 1.0;    // over the rays that entered
  std::uint64_t samples = 0;   // sum of ceil(L / step)
  std::uint64_t ambiguous = 0; // rays with L / step within 1e-4 of an integer
};
Homogeneous against_exact(const Volume& vol, const ImageRGBA8& image, const Camera& cam, const TileView& view,
                          const RenderParams& p, const glm::dvec3& rgb, double alpha);

// ---- Template definitions ---------------------------------------------------------

template <class F>
Volume float_volume(std::array<std::uint32_t, 3> dims, F&& f, const std::string& description) {
  Volume v;
  v.dims = dims;
  v.type = VoxelType::Float32;
  v.voxels.resize(v.voxel_count() * sizeof(float));
  double lo = 0.0, hi = 0.0;
  std::size_t i = 0;
  for (std::uint32_t z = 0; z < dims[2]; ++z)
    for (std::uint32_t y = 0; y < dims[1]; ++y)
      for (std::uint32_t x = 0; x < dims[0]; ++x, ++i) {
        const auto value = static_cast<float>(f(x, y, z));
        const auto d = static_cast<double>(value);
        lo = i == 0 ? d : std::min(lo, d);
        hi = i == 0 ? d : std::max(hi, d);
        std::memcpy(v.voxels.data() + i * sizeof(float), &value, sizeof(float));
      }
  v.value_min = lo;
  v.value_max = hi;
  v.description = description;
  return v;
}

}  // namespace voltune::robust
