#pragma once
// The oracle: an independent float64 CPU ray caster that computes the plain
// emission-absorption integral the GPU ray caster approximates
// (docs/raycaster.md, docs/oracle.md). It mirrors the GPU's *definition* --
// cell-centred box, clamp-to-edge trilinear sampling, equal segments with a
// shorter last one sampled at their midpoints, opacity correction, head-light
// Blinn-Phong, front-to-back compositing, bilinear upscale in wall
// coordinates -- but by default none of its optimisations: no early ray
// termination, no empty-space skipping, no backtracking (RenderParams::ert,
// ess, ess_factor, adaptive and ert_threshold are ignored). The tests of those
// optimisations can ask for the GPU's control flow explicitly
// (OracleOptions::optimisations). Everything is double; one plain function
// per step so the edge-case tests can call each on its own.
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "common/camera.hpp"
#include "common/image.hpp"
#include "common/render_params.hpp"
#include "common/transfer_function.hpp"
#include "common/volume.hpp"

namespace voltune::oracle {

// The GPU's optimisations, replayed in float64 with the shader's control flow
// (docs/raycaster.md): off by default. They change which samples are taken,
// never how a sample is computed.
struct Optimisations {
  std::optional<double> ert_threshold;  // stop once A >= threshold after a non-empty sample
  std::uint32_t ess_factor = 0;         // 0: no skipping; n: advance n segments while transparent
  bool adaptive = true;                 // with skipping: backtrack on landing on matter
  // What the GPU does with these parameters (ert, ert_threshold, ess,
  // ess_factor, adaptive). The variants the scene drops (docs/raycaster.md)
  // change nothing, so they need no mirror.
  static Optimisations of(const RenderParams& params);
};

struct OracleOptions {
  // false: the transfer function's control points, evaluated exactly
  // (TransferFunction::evaluate). true: the GPU's lookup table -- the TF baked
  // to `table_size` float entries (entry i at i / (size - 1)) and
  // interpolated linearly at v * (size - 1) -- so tests can tell table error
  // from everything else.
  bool use_table = false;
  std::uint32_t table_size = 1024;
  // Worker threads over low-resolution rows; 0 = one per core. The result is
  // bit-identical for every count (rays are independent, counts are integers).
  unsigned threads = 0;
  Optimisations optimisations;  // default: the plain integral
};

// ---- Steps -----------------------------------------------------------------

// Ray-box slab test. Direction components with |d| < 1e-20 are parallel to
// their slab: inside or outside it for the whole ray (as the shader does). A
// hit needs t_far > t_near, so rays that only touch an edge or a corner miss.
struct Interval {
  double t_near = 0.0, t_far = 0.0;  // unclamped: t_near < 0 when the origin is inside
  int near_axis = -1, far_axis = -1; // the slab that decided each end (-1: none)
};
std::optional<Interval> intersect_box(const Ray& ray, const Box& box);

// Normalised value at texture coordinate tc (box corner 0, opposite corner 1):
// clamp-to-edge trilinear interpolation of the stored values (texel centres at
// (i + 0.5) / n), then the volume's affine value map, clamped to [0, 1].
double sample_volume(const Volume& volume, const glm::dvec3& tc);

// The transfer function as the oracle evaluates it (see OracleOptions).
class TransferLookup {
 public:
  // preintegration_length > 0 (sampleDist, with RenderParams::preintegrated):
  // segments are pre-integrated, from the GPU's table with use_table, else
  // exactly (finely sub-stepped in float64).
  TransferLookup(const TransferFunction& tf, const OracleOptions& options, double preintegration_length = 0.0);
  glm::dvec4 operator()(double value) const;
  // A pre-integrated segment of `length` reference steps from value `front`
  // to `back` (colour: its opacity-weighted mean; alpha: its opacity). Table:
  // bilinear in the GPU's table, a shorter last segment with its share
  // 1 - (1 - a)^(length / table length), as the shader does.
  glm::dvec4 segment(double front, double back, double length) const;
  bool uses_table() const { return !table_.empty(); }
  // The GPU's whole-segment alpha with the opacity table
  // (RenderParams::opacity_table; needs the table): each entry's alpha baked
  // to 1 - (1 - a)^exponent in double and stored as float (never rounded to
  // 0 where a > 0), then interpolated like operator().
  double baked_alpha(double value, double exponent) const;

 private:
  const TransferFunction* tf_;
  std::vector<glm::dvec4> table_;  // empty: exact evaluation
  std::vector<glm::dvec4> preint_;  // the GPU's pre-integration table (use_table)
  std::uint32_t preint_size_ = 0;
  double preint_length_ = 0.0;
};

// alpha' = 1 - (1 - alpha)^(segment / reference); alpha >= 1 gives exactly 1.
double correct_opacity(double alpha, double segment, double reference);

// Central differences of the normalised value, one voxel per axis, in
// normalised units per world unit.
glm::dvec3 gradient(const Volume& volume, const glm::dvec3& tc);

// Two-sided head-light Blinn-Phong: c (ka + kd |n.l|) + ks |n.l|^shininess with
// l = the ray direction; a gradient of length <= flat_threshold has no normal
// and leaves the colour unchanged.
glm::dvec3 shade(const glm::dvec3& colour, const glm::dvec3& g, const glm::dvec3& dir,
                 const Lighting& lighting, double flat_threshold);

// Front-to-back "over": C += (1 - A) a c, A += (1 - A) a.
struct Accumulator {
  glm::dvec3 colour{0.0};
  double opacity = 0.0;
};
void composite(Accumulator& acc, const glm::dvec3& colour, double alpha);

// ---- One ray ----------------------------------------------------------------

struct OracleRay {
  bool entered = false;      // the chord has positive length (the GPU's `rays` counter)
  double t0 = 0.0, t1 = 0.0; // chord, t0 clamped to 0 (camera inside)
  std::uint32_t segments = 0;   // n = max(1, ceil(L / step))
  std::uint32_t samples = 0;    // samples taken: n for the plain integral; with
                                // optimisations as the GPU counts them (landings included)
  std::uint32_t iterations = 0; // loop iterations (the GPU's `iterations`)
  std::uint32_t non_empty = 0;  // composited samples with TF alpha > 0
  bool terminated = false;      // stopped by ERT before its last segment (`ert_rays`)
  // With ERT: the smallest |A - threshold| at a composited sample, so tests
  // can tell where float32 accumulation may decide differently.
  double ert_margin = 0.0;
  Accumulator acc;              // before the background
  glm::dvec3 final_colour{0.0}; // C + (1 - A) background
  // How near this ray is to a float32 decision of the GPU: distance (in world
  // units) of L from the nearest value where `entered` or n would change, and
  // an upper estimate of how far the GPU's float32 L can be from this L (see
  // float32_chord_error). A ray whose margin is below the error may take one
  // sample more or less (or enter / not enter) on the GPU.
  double count_margin = 0.0;
  double count_error = 0.0;
  bool count_ambiguous() const { return count_margin <= count_error; }
  bool enter_ambiguous = false;  // |L| within count_error of 0 (entered may differ)
};

// Marches one ray through the volume (the plain integral unless `opt` asks
// for the GPU's optimisations).
OracleRay march(const Volume& volume, const TransferLookup& tf, const Ray& ray, const RenderParams& params,
                const Optimisations& opt = {});

// Ray of low-resolution sample (kx, ky) of the wall (global indices) at image
// factor f: wall coordinate ((k + 0.5) f) through wall_ray().
Ray lowres_ray(const Camera& camera, std::uint32_t wall_width, std::uint32_t wall_height, double image_factor,
               std::uint32_t kx, std::uint32_t ky);

// trace_ray = march(lowres_ray(...)).
OracleRay trace_ray(const Volume& volume, const TransferFunction& tf, const Camera& camera, const TileView& view,
                    const RenderParams& params, std::uint32_t kx, std::uint32_t ky, const OracleOptions& options = {});

// Estimated bound on |L_float32 - L_exact| for a ray and its interval: the
// error of the shader's float32 uniforms (eye, box, direction) and slab
// arithmetic propagated through t = (b - o) / d, with a safety factor of 4.
double float32_chord_error(const Ray& ray, const Box& box, const Interval& hit, double t0);

// ---- Whole tiles --------------------------------------------------------------

// Sums over the rays of the low-resolution samples a tile renders (the same
// rays whose counts the GPU adds up).
struct OracleStats {
  std::uint64_t rays = 0;       // rays that entered
  std::uint64_t samples = 0;
  std::uint64_t non_empty = 0;
  std::uint64_t ert_rays = 0;            // with OracleOptions::optimisations only
  std::uint64_t iterations = 0;
  std::uint64_t ert_ambiguous_rays = 0;  // ERT margin within float32 accumulation error
  std::uint64_t lowres_samples = 0;      // rays cast (entered or not)
  std::uint64_t ambiguous_rays = 0;      // count_ambiguous(): may differ by one sample on the GPU
  std::uint64_t enter_ambiguous_rays = 0;// may enter on one side only
};

struct OracleLowRes {
  LowResGrid grid;
  std::vector<glm::dvec4> samples;  // grid.width x grid.height: final colour, opacity
  OracleStats stats;
};

// Marches every low-resolution sample `view` needs (low_res_grid()).
OracleLowRes march_grid(const Volume& volume, const TransferFunction& tf, const Camera& camera, const TileView& view,
                        const RenderParams& params, const OracleOptions& options = {});

struct OracleImage {
  std::uint32_t width = 0, height = 0;  // the tile
  std::vector<glm::dvec3> colour;       // row-major, top row first; final colour (background included)
  std::vector<double> opacity;          // upscaled like the colour
  OracleStats stats;
  LowResGrid grid;
};

// Bilinear upscale of the low-resolution samples to the tile's pixels in wall
// coordinates: pixel (i, j) at wall (tile.x + i + 0.5, tile.y + j + 0.5),
// u = wall / f - 0.5 clamped to [0, grid - 1], between floor(u) and
// min(floor(u) + 1, grid - 1).
OracleImage upscale(const OracleLowRes& lowres, const TileView& view, double image_factor);

// march_grid + upscale.
OracleImage render_oracle(const Volume& volume, const TransferFunction& tf, const Camera& camera,
                          const TileView& view, const RenderParams& params, const OracleOptions& options = {});

// 8 bits per channel: round(clamp(c, 0, 1) * 255), alpha 255 (as the GPU writes).
std::uint8_t to_unorm8(double c);
ImageRGBA8 to_rgba8(const OracleImage& image);

}  // namespace voltune::oracle
