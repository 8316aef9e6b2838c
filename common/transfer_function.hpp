#pragma once
// 1D RGBA transfer functions from piecewise-linear control points over the
// normalised value range [0, 1]. Colours are emitted (not premultiplied);
// alpha is the opacity of one reference step (one voxel of the smallest
// spacing) and is corrected for the actual step by the ray caster.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec4.hpp>
#include <nlohmann/json_fwd.hpp>

#include "common/result.hpp"

namespace voltune {

struct TfPoint {
  double value = 0.0;       // normalised position in [0, 1], strictly increasing
  glm::dvec4 rgba{0.0};     // each in [0, 1]
};

struct TransferFunction {
  std::string name;
  std::vector<TfPoint> points;  // at least one; constant beyond the ends

  // Piecewise-linear evaluation, clamped outside the first and last point.
  glm::dvec4 evaluate(double value) const;
  // `n` samples at value i / (n - 1), for the GPU lookup table (n >= 2).
  std::vector<glm::vec4> bake(std::size_t n) const;
  // True when some part of [0, 1] maps to alpha exactly 0, so empty-space
  // skipping can ever skip.
  bool has_transparent_range() const;
  double max_opacity() const;
  nlohmann::json to_json() const;
};

// FNV-1a/64 of the control points as JSON (to_json()["points"].dump()): equal
// for equal points whatever the name, different after any edit (but for a
// 2^-64 chance); tells transfer functions apart in records (head/gui's editor
// names an edited TF BASE*XXXXXXXX after its first 8 hex digits).
std::uint64_t tf_fingerprint(const TransferFunction& tf);
// The same as 16 hex digits, as records carry it.
std::string tf_fingerprint_hex(const TransferFunction& tf);

// Checks ordering and ranges; the message names `what` and the point.
Status validate(const TransferFunction& tf, const std::string& what);

std::vector<std::string> transfer_function_presets();
// A named preset ("ml", "jet", "ct-bone", "mr", "grey", "opaque", "transparent").
Result<TransferFunction> preset_transfer_function(std::string_view name);
// Parses {"points": [[v, r, g, b, a], ...]} or {"points": [{"value": v,
// "rgba": [r, g, b, a]}, ...]}; `what` names the source in errors.
Result<TransferFunction> transfer_function_from_json(const nlohmann::json& j,
                                                     const std::string& what);
// A preset name or a path to a JSON file: voltune's own (above) or a ParaView
// preset file (common/paraview_tf.hpp), whose first preset is read, or the
// one named after '#' in FILE.json#Name.
Result<TransferFunction> load_transfer_function(std::string_view preset_or_file);
// The preset that suits a volume spec when the user gave none.
std::string default_preset_for(std::string_view volume_spec);
// The accepted forms and every preset's name in one line, for --help.
std::string transfer_function_help();

}  // namespace voltune
