#pragma once
// Precomputed gradients for shading: central differences of the normalised
// values at the voxel centres, stored with the value itself in one RGBA
// texture, so a shaded sample costs one trilinear fetch instead of seven.
// Trilinear interpolation of voxel gradients differs from central differences
// of the interpolated field (the paper's method) by a little; the difference
// is measured against the reference in docs/performance.md.
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/volume.hpp"

namespace voltune {

struct PackedGradients {
  VkFormat format = VK_FORMAT_UNDEFINED;  // RGBA8 / RGBA16 UNORM, RGBA32 float
  std::vector<std::byte> texels;          // rgb: encoded gradient, a: the voxel as stored
  // decoded = channel * scale + bias: the central difference v(i+1) - v(i-1)
  // of normalised values (the shader multiplies by 1 / (2 spacing)).
  float scale = 1.0f, bias = 0.0f;
  double build_ms = 0.0;
};

// Bytes the texture would take (to decide before building it).
std::size_t packed_gradient_bytes(const Volume& volume);

// `normalised_floats`: for Float32 volumes, the texels as uploaded. Integer
// volumes keep their stored value in alpha (so the value fetch is the same
// UNORM filter as the scalar texture) and quantise gradients to 8 or 16 bits
// relative to the largest difference in the volume; a difference of 0 is
// code 128 (32768), which decodes to under 1e-6: flat for the shader.
PackedGradients build_packed_gradients(const Volume& volume, const std::vector<float>& normalised_floats);

}  // namespace voltune
