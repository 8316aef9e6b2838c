#version 460
// Bilinear upscale of the low-resolution samples to the tile's pixels, in
// wall coordinates: a pixel of the tile interpolates exactly as the same
// pixel of the whole wall would, so tiles meet without seams. At image factor
// 1 every pixel lands on a sample and is copied unchanged.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "raycast_interface.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// Compile-time choices (a runtime branch costs its whole body on llvmpipe):
layout(constant_id = 0) const bool kIdentity = false;  // image factor 1: one sample per pixel
layout(constant_id = 1) const bool kBlend = false;     // the tile has edge-blend ramps
// A refinement pass (common/refinement.hpp): the samples are the pixels of
// one lattice of 4 x 4 blocks (misc.z stride, misc.w block offset); they replace those pixels of the
// accumulated tile, and the tile shown is the accumulation.
layout(constant_id = 2) const bool kInterleave = false;
// Keep this frame's tile as the accumulation a refinement pass starts from.
layout(constant_id = 3) const bool kSeed = false;

layout(std430, set = 0, binding = BINDING_LOWRES) readonly buffer LowRes { vec4 lowres_colour[]; };
layout(std430, set = 0, binding = BINDING_OUTPUT) writeonly buffer Output { uint output_rgba8[]; };
layout(std430, set = 0, binding = BINDING_ACCUM) buffer Accumulation { uint accum_rgba8[]; };

// Edge-blend ramp of one axis at pixel p of a tile `size` long, with ramps
// `near` and `far` wide: neighbouring tiles' ramps sum to one at every pixel
// of their overlap (common/wall_config.cpp holds the same formula).
float ramp(uint p, uint size, uint near, uint far) {
  if (p < near) return (float(p) + 0.5) / float(near);
  if (p + far >= size) return (float(size - p) - 0.5) / float(far);
  return 1.0;
}

vec4 fetch(ivec2 global_sample) {
  const ivec2 last = ivec2(frame.lowres.zw) - 1;
  const ivec2 k = clamp(global_sample - ivec2(frame.lowres.xy), ivec2(0), last);
  return lowres_colour[k.y * int(frame.lowres.z) + k.x];
}

// The tile's colour at pixel p from the low-resolution samples.
vec4 frame_colour(uvec2 p) {
  vec4 c;
  if (kIdentity) {
    c = fetch(ivec2(frame.tile.xy + p));  // what the bilinear weights below give at factor 1
  } else {
    const vec2 wall = vec2(frame.tile.xy + p) + 0.5;
    const vec2 u = clamp(wall / frame.march.w - 0.5, vec2(0.0), vec2(frame.grid.zw) - 1.0);
    const vec2 base = floor(u);
    const vec2 w = u - base;
    const ivec2 k0 = ivec2(base);
    const ivec2 k1 = min(k0 + 1, ivec2(frame.grid.zw) - 1);
    const vec4 top = mix(fetch(k0), fetch(ivec2(k1.x, k0.y)), w.x);
    const vec4 bottom = mix(fetch(ivec2(k0.x, k1.y)), fetch(k1), w.x);
    c = mix(top, bottom, w.y);
  }
  return c;
}

void main() {
  const uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= frame.tile.z || p.y >= frame.tile.w) return;
  const uint index = p.y * frame.tile.z + p.x;
  vec3 rgb;
  uint packed;
  if (kInterleave) {
    const uint stride = frame.misc.z;
    const uvec2 offset = uvec2(frame.misc.w & 0xffffu, frame.misc.w >> 16u);
    const uvec2 wall = frame.tile.xy + p;
    const uvec2 block = wall / kRefineBlock;
    if (all(equal(block % stride, offset))) {  // sample k = (block / stride) * 4 + wall % 4
      rgb = fetch(ivec2((block / stride) * kRefineBlock + wall % kRefineBlock)).rgb;
      packed = packUnorm4x8(vec4(rgb, 1.0));
      accum_rgba8[index] = packed;
    } else {
      packed = accum_rgba8[index];
      rgb = unpackUnorm4x8(packed).rgb;
    }
  } else {
    rgb = frame_colour(p).rgb;
    packed = packUnorm4x8(vec4(rgb, 1.0));
    if (kSeed) accum_rgba8[index] = packed;
  }
  output_rgba8[index] = packed;
  // With edge blending, a second copy follows the first: the ramped tile as
  // the projector shows it; the unramped one stays for the quality metrics.
  if (kBlend) {
    const float weight = ramp(p.x, frame.tile.z, frame.blend.x, frame.blend.y) *
                         ramp(p.y, frame.tile.w, frame.blend.z, frame.blend.w);
    output_rgba8[frame.tile.z * frame.tile.w + index] = packUnorm4x8(vec4(rgb * weight, 1.0));
  }
}
