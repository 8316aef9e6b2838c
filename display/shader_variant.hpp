#pragma once
// Which compiled variant of the ray caster runs: the effects the parameters
// ask for, minus those the scene makes pointless (which is always safe: the
// image does not change).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <string>
#include <vector>

#include "common/render_params.hpp"
#include "common/transfer_function.hpp"

namespace voltune {

// The effects a compiled ray caster has, named as the render parameters
// that ask for them (essGrid) or, for pregrad, as what ran of `gradients`.
struct ShaderVariant {
  bool shading = true;
  bool ert = true;
  bool ess = true;
  bool adaptive = true;
  bool counters = true;
  bool ess_grid = true;  // occupancy-grid leaps
  bool pregrad = false;  // precomputed gradients (only with shading)
  bool opacity_table = true;  // the TF table holds alpha' for a whole segment
  bool preintegrated = false;  // segments from the pre-integrated (front, back) table
  // e.g. "shading+pregrad+ert+ess+adaptive+essGrid+counters", or "plain" with none.
  std::string name() const;
  bool operator==(const ShaderVariant&) const = default;
};

// What selects one compiled raycast.comp: the variant and how the frame is laid out.
struct RaycastKey {
  ShaderVariant variant;
  bool split_loop = false;  // search and composite in separate loops (bench only)
  bool footprint = true;    // runs of 8 invocations cover 4 x 2 pixels
  bool direct = false;      // image factor 1 without blending: the ray caster writes the tile's pixels
  // Blinn-Phong's highlight n.l^shininess as k squarings when shininess is
  // 2^k (k <= 8), -1: the general pow (shininess_squarings below).
  std::int32_t shininess_squarings = -1;
};
struct UpscaleKey {
  bool identity = false;  // image factor 1: one sample per pixel
  bool blend = false;     // the tile has edge-blend ramps
  bool interleave = false;  // a refinement pass: one pixel lattice into the accumulation
  bool seed = false;        // keep the tile as the accumulation refinement starts from
};

// The specialization constants of a shader, in one list: the constant_id and
// the name the shader declares (layout(constant_id = N) const bool NAME) and
// the value for a key (a bool's 0 or 1, an int's bits). The compute program
// takes its ids from the list and every pipeline its values;
// tests/display/test_spec_constants.cpp checks the list against the shader sources.
template <class Key>
struct SpecConstant {
  std::uint32_t id;
  std::string_view name;
  std::uint32_t (*value)(const Key&);
};

inline constexpr SpecConstant<RaycastKey> kRaycastConstants[] = {
    {0, "kShading", [](const RaycastKey& k) -> std::uint32_t { return k.variant.shading; }},
    {1, "kErt", [](const RaycastKey& k) -> std::uint32_t { return k.variant.ert; }},
    {2, "kEss", [](const RaycastKey& k) -> std::uint32_t { return k.variant.ess; }},
    {3, "kAdaptive", [](const RaycastKey& k) -> std::uint32_t { return k.variant.adaptive; }},
    {4, "kCounters", [](const RaycastKey& k) -> std::uint32_t { return k.variant.counters; }},
    {5, "kEssGrid", [](const RaycastKey& k) -> std::uint32_t { return k.variant.ess_grid; }},
    {6, "kPregrad", [](const RaycastKey& k) -> std::uint32_t { return k.variant.pregrad; }},
    {7, "kSplit", [](const RaycastKey& k) -> std::uint32_t { return k.split_loop; }},
    {8, "kFootprint", [](const RaycastKey& k) -> std::uint32_t { return k.footprint; }},
    {9, "kDirect", [](const RaycastKey& k) -> std::uint32_t { return k.direct; }},
    {10, "kOpacityTable", [](const RaycastKey& k) -> std::uint32_t { return k.variant.opacity_table; }},
    {11, "kPreintegrated", [](const RaycastKey& k) -> std::uint32_t { return k.variant.preintegrated; }},
    {12, "kShininessSquarings",
     [](const RaycastKey& k) -> std::uint32_t { return static_cast<std::uint32_t>(k.shininess_squarings); }},
};
inline constexpr SpecConstant<UpscaleKey> kUpscaleConstants[] = {
    {0, "kIdentity", [](const UpscaleKey& k) -> std::uint32_t { return k.identity; }},
    {1, "kBlend", [](const UpscaleKey& k) -> std::uint32_t { return k.blend; }},
    {2, "kInterleave", [](const UpscaleKey& k) -> std::uint32_t { return k.interleave; }},
    {3, "kSeed", [](const UpscaleKey& k) -> std::uint32_t { return k.seed; }},
};

template <class Key, std::size_t N>
std::vector<std::uint32_t> spec_ids(const SpecConstant<Key> (&list)[N]) {
  std::vector<std::uint32_t> ids;
  for (const auto& c : list) ids.push_back(c.id);
  return ids;
}
template <class Key, std::size_t N>
std::vector<std::uint32_t> spec_values(const SpecConstant<Key> (&list)[N], const Key& key) {
  std::vector<std::uint32_t> values;
  for (const auto& c : list) values.push_back(c.value(key));
  return values;
}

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

// k when shininess is exactly 2^k with k in [0, 8], else -1. x^(2^k) by k
// squarings is exact to rounding and measured 4.5 % faster per frame than
// pow's exp2(log2) on llvmpipe at the default 32 (docs/performance.md).
std::int32_t shininess_squarings(double shininess);

}  // namespace voltune
