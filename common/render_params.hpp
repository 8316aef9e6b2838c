#pragma once
// The knobs of the ray caster, as the paper names them, and their checks.
#include <cstdint>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "common/result.hpp"

namespace voltune {

struct Lighting {
  double ambient = 0.25;
  double diffuse = 0.7;
  double specular = 0.35;
  double shininess = 32.0;
};

// Where the shading gradient comes from. Central: six extra trilinear fetches
// per shaded sample (the paper's method). Precomputed: central differences at
// the voxels, stored beside the value in one RGBA texture (one fetch gives
// value and gradient; costs 4 or 8 bytes per voxel). Auto: precomputed when
// shading is on and the texture fits the device's memory budget.
enum class GradientSource { Auto, Central, Precomputed };
const char* to_string(GradientSource g);
Result<GradientSource> parse_gradient_source(std::string_view text);

struct RenderParams {
  double sample_dist = 0.5;     // step length in voxels of the smallest spacing
  double image_factor = 1.0;    // render at ceil(W/f) x ceil(H/f), upscale bilinearly
  bool ert = true;              // early ray termination
  double ert_threshold = 0.99;  // accumulated opacity that stops a ray
  bool ess = true;              // empty-space skipping
  std::uint32_t ess_factor = 6; // steps advanced at once while transparent
  bool adaptive = true;         // step back ess_factor - 1 and resample on a hit
  bool ess_grid = true;         // skip bricks the transfer function makes empty (occupancy grid)
  GradientSource gradients = GradientSource::Auto;
  bool shading = true;          // Blinn-Phong with central-difference gradients
  glm::dvec3 background{0.0, 0.0, 0.0};
  Lighting lighting;

  nlohmann::json to_json() const;
};

// Ranges accepted (the message names the parameter, its value and the range):
// sample_dist [0.001, 1000], image_factor [1, 64], ert_threshold [0, 1],
// ess_factor [1, 4096], background in [0, 1], ambient, diffuse and specular
// [0, 10], shininess [1, 1000] (|n.l|^0 would need pow(0, 0) at |n.l| = 0,
// which GLSL leaves undefined; docs/robustness.md).
Status validate(const RenderParams& params);

// The high-quality settings a reference image is rendered with.
RenderParams reference_params(const RenderParams& base);

}  // namespace voltune
