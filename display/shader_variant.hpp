#pragma once
// Which compiled variant of the ray caster runs: the effects the parameters
// ask for, minus those the scene makes pointless (which is always safe: the
// image does not change).
#include <cstddef>
#include <string>
#include <vector>

#include "common/render_params.hpp"
#include "common/transfer_function.hpp"

namespace voltune {

struct ShaderVariant {
  bool shading = true;
  bool ert = true;
  bool ess = true;
  bool adaptive = true;
  bool counters = true;
  bool grid = true;      // occupancy-grid skipping
  bool pregrad = false;  // precomputed gradients (only with shading)
  // e.g. "shading+pregrad+ert+ess+adaptive+grid+counters", or "plain" with none.
  std::string name() const;
  bool operator==(const ShaderVariant&) const = default;
};

struct VariantChoice {
  ShaderVariant variant;
  std::vector<std::string> notes;  // why an effect was left out
};

// What the scene offers beyond the parameters.
struct VariantContext {
  bool counters = true;
  std::size_t gradient_bytes = 0;   // the precomputed-gradient texture of this volume
  std::size_t gradient_budget = 0;  // the most it may take (a share of device memory)
};

VariantChoice choose_variant(const RenderParams& params, const TransferFunction& tf, const VariantContext& context);

}  // namespace voltune
