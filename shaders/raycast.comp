#version 460
// The ray caster: one invocation per low-resolution sample of the tile.
// Front-to-back compositing of midpoint samples of equal segments (the last
// one shorter) with opacity correction, optional Blinn-Phong shading, early
// ray termination, empty-space skipping with adaptive backtracking (the
// paper's x n rule), leaps over empty bricks (occupancy grid), precomputed
// gradients and counters. Each optional effect is a specialization constant,
// so a variant that does not need it carries none of its cost (on llvmpipe a
// runtime `if` costs as much as the work it guards: docs/performance.md).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "raycast_interface.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(constant_id = 0) const bool kShading = true;
layout(constant_id = 1) const bool kErt = true;
layout(constant_id = 2) const bool kEss = true;
layout(constant_id = 3) const bool kAdaptive = true;
layout(constant_id = 4) const bool kCounters = true;
layout(constant_id = 5) const bool kEssGrid = true;  // occupancy-grid leaps (essGrid)
layout(constant_id = 6) const bool kPregrad = false; // value + gradient from one RGBA fetch
layout(constant_id = 7) const bool kSplit = false;   // search and composite in separate loops
layout(constant_id = 8) const bool kFootprint = true; // 4 x 2 pixel blocks per 8 invocations
layout(constant_id = 9) const bool kDirect = false;   // image factor 1, no blending: write the tile's RGBA8 pixels
// Whole segments read alpha already corrected for the step from the TF
// texture's first half (1 - (1 - alpha)^sampleDist, display/raycaster.cpp):
// no exp2/log2 per sample. Off: the second half (the TF's alpha), corrected
// per sample.
layout(constant_id = 10) const bool kOpacityTable = true;
// Pre-integrated segments (Engel et al. 2001): segment s runs from the value
// at its start to the value at its end, looked up in a 2D table of whole
// segments (common/preintegration.hpp); shaded with the gradient at its
// middle (the mean of its ends' gradients measured 2 dB worse on the jet at
// sampleDist 4: over several voxels the field is far from linear).
layout(constant_id = 11) const bool kPreintegrated = false;
const float kPreintSize = 256.0;  // kPreintegrationSize (display/raycast_interface.hpp)
// k >= 0: shininess is 2^k, and the highlight n.l^shininess is k squarings
// (exact to rounding) instead of pow's exp2(log2), 4.5 % of a default frame
// on llvmpipe; -1: pow (display/shader_variant.hpp, shininess_squarings).
layout(constant_id = 12) const int kShininessSquarings = -1;

layout(set = 0, binding = BINDING_VOLUME) uniform sampler3D volume_tex;
layout(set = 0, binding = BINDING_TF) uniform sampler1D tf_tex;
layout(std430, set = 0, binding = BINDING_LOWRES) writeonly buffer LowRes { vec4 lowres_colour[]; };
// kDirect: the samples are the tile's pixels, written as upscale.comp would (no upscale pass).
layout(std430, set = 0, binding = BINDING_OUTPUT) writeonly buffer Output { uint output_rgba8[]; };
// 0 where a brick may hold a sample with opacity > 0, else the Chebyshev
// distance in bricks to the nearest such brick (display/occupancy_grid.hpp).
layout(std430, set = 0, binding = BINDING_OCCUPANCY) readonly buffer Occupancy { uint brick_distance[]; };
// rgb: central differences at the voxels, a: the value (display/gradient_volume.hpp).
layout(set = 0, binding = BINDING_GRADIENT) uniform sampler3D gradient_tex;
// rgb: the segment's opacity-weighted mean colour, a: its opacity; x = front, y = back value.
layout(set = 0, binding = BINDING_PREINT) uniform sampler2D preint_tex;

float normalised_value(vec3 tc) {
  return clamp(texture(volume_tex, tc).r * frame.value_map.x + frame.value_map.y, 0.0, 1.0);
}

// The TF texture holds two tables of n entries: [0, n) with alpha baked for a
// whole segment, [n, 2n) with the TF's alpha; entry i of each at v = i / (n - 1).
vec4 tf_table(float v, float first) {
  const float n = frame.value_map.z;
  return texture(tf_tex, (first + v * (n - 1.0) + 0.5) / (2.0 * n));
}

vec4 transfer(float v) {
  return tf_table(v, kOpacityTable ? 0.0 : frame.value_map.z);
}

vec4 preintegrated(float front, float back) {
  return texture(preint_tex, (vec2(front, back) * (kPreintSize - 1.0) + 0.5) / kPreintSize);
}

// The normalised value at tc, and with kPregrad the packed texel it came from.
float value_at(vec3 tc, out vec4 packed) {
  if (kPregrad) {
    packed = texture(gradient_tex, tc);
    return clamp(packed.a * frame.value_map.x + frame.value_map.y, 0.0, 1.0);
  }
  packed = vec4(0.0);
  return normalised_value(tc);
}

vec3 gradient(vec3 tc) {
  const vec3 d = frame.voxel_tc.xyz;
  return vec3(normalised_value(tc + vec3(d.x, 0.0, 0.0)) - normalised_value(tc - vec3(d.x, 0.0, 0.0)),
              normalised_value(tc + vec3(0.0, d.y, 0.0)) - normalised_value(tc - vec3(0.0, d.y, 0.0)),
              normalised_value(tc + vec3(0.0, 0.0, d.z)) - normalised_value(tc - vec3(0.0, 0.0, d.z))) *
         frame.grad_scale.xyz;
}

// Blinn-Phong with a head light (light and viewer at the eye, so the half
// vector is the light direction), two-sided. A flat gradient has no normal:
// the sample keeps its unlit colour instead of normalising a zero vector.
vec3 shade(vec3 colour, vec3 g, vec3 dir) {
  const float len = length(g);
  if (len <= frame.value_map.w) return colour;
  const float ndl = abs(dot(g / len, dir));
  // pow(0, y) is undefined for y <= 0 in GLSL: shininess is >= 1 (validate())
  // and |n.l| = 0 gives no highlight, as x^y -> 0 for y > 0.
  float highlight = ndl;
  if (kShininessSquarings >= 0) {
    for (int i = 0; i < kShininessSquarings; ++i) highlight *= highlight;
  } else {
    highlight = ndl > 0.0 ? pow(ndl, frame.lighting.w) : 0.0;
  }
  return colour * (frame.lighting.x + frame.lighting.y * ndl) + vec3(frame.lighting.z * highlight);
}

// Slab test that never divides by zero: an axis-parallel ray is inside or
// outside that slab for its whole length.
bool intersect_box(vec3 o, vec3 d, out float t_near, out float t_far) {
  t_near = -3.0e38;
  t_far = 3.0e38;
  for (int a = 0; a < 3; ++a) {
    if (abs(d[a]) < 1.0e-20) {
      if (o[a] < frame.box_min[a] || o[a] > frame.box_max[a]) return false;
    } else {
      const float inv = 1.0 / d[a];
      const float ta = (frame.box_min[a] - o[a]) * inv;
      const float tb = (frame.box_max[a] - o[a]) * inv;
      t_near = max(t_near, min(ta, tb));
      t_far = min(t_far, max(ta, tb));
    }
  }
  return t_far > t_near;
}

void main() {
  uvec2 group = gl_WorkGroupID.xy;
  // Spread image rows over the device's worker threads (llvmpipe hands each
  // thread a contiguous block of workgroups). Stride 1 = identity.
  group.y = (group.y * frame.misc.y) % gl_NumWorkGroups.y;
  // kFootprint: each run of 8 invocations (a subgroup on llvmpipe) covers a
  // 4 x 2 block of pixels instead of a row of 8: closer rays, less lockstep waste.
  uvec2 within = gl_LocalInvocationID.xy;
  if (kFootprint) {
    const uint i = gl_LocalInvocationIndex;
    within = uvec2((i / 8u) % 2u * 4u + i % 4u, (i / 16u) * 2u + (i / 4u) % 2u);
  }
  const uvec2 local = group * gl_WorkGroupSize.xy + within;
  const bool inside = local.x < frame.lowres.z && local.y < frame.lowres.w;

  vec3 colour = vec3(0.0);
  float opacity = 0.0;
  uint iterations = 0u;
  uint samples = 0u;
  uint non_empty = 0u;
  bool entered = false;
  bool terminated = false;
  bool cut = false;

  if (inside) {
    const uvec2 k = frame.lowres.xy + local;
    // misc.z > 0: a refinement pass (common/refinement.hpp): sample k is a
    // pixel of the 4 x 4 blocks at block offset misc.w (x | y << 16) of a
    // misc.z interleave, the same ray the reference casts there.
    const uvec2 block_offset = uvec2(frame.misc.w & 0xffffu, frame.misc.w >> 16u);
    const vec2 wall = frame.misc.z != 0u
                          ? vec2(((k / kRefineBlock) * frame.misc.z + block_offset) * kRefineBlock + k % kRefineBlock) + 0.5
                          : (vec2(k) + 0.5) * frame.march.w;
    const vec2 ndc = vec2(2.0 * wall.x / float(frame.grid.x) - 1.0, 1.0 - 2.0 * wall.y / float(frame.grid.y));
    const vec3 dir = normalize(camera.forward.xyz + ndc.x * camera.right.xyz + ndc.y * camera.up.xyz);
    const vec3 origin = camera.eye.xyz;
    float t0, t1;
    if (intersect_box(origin, dir, t0, t1)) {
      t0 = max(t0, 0.0);
      const float len = t1 - t0;
      if (len > 0.0) {
        entered = true;
        const float step = frame.march.x;
        const uint n = max(1u, uint(ceil(len / step)));
        uint s = 0u;             // segment index
        uint previous = 0u;      // segment of the previous sample
        bool skipped = false;    // the previous advance jumped over segments
        uint walk_until = 0u;    // after backtracking: no skipping before this segment
        bool stopped = false;    // ended by ERT
        // The ray in occupancy-brick coordinates: q(t) = q_origin + t q_dir.
        const vec3 tc_origin = (origin - frame.box_min.xyz) * frame.inv_extent.xyz;
        const vec3 q_origin = tc_origin * frame.brick_map.xyz - frame.brick_map.w;
        const vec3 q_dir = dir * frame.inv_extent.xyz * frame.brick_map.xyz;
        const vec3 q_inv = mix(1.0 / q_dir, vec3(1.0e30), lessThan(abs(q_dir), vec3(1.0e-20)));
        // Two phases per composited sample: the search (value fetch, TF
        // lookup, the next position: x n jump or leap over empty bricks) and the composite
        // (gradient, shading, blending). kSplit = false (the default) runs one
        // visit per iteration of the outer loop, both phases every time (the
        // paper's loop); kSplit = true loops in the search until the lane
        // lands on matter. On llvmpipe every branch executes masked for all 8
        // lanes, so splitting keeps the composite out of transparent
        // iterations -- but lanes then idle in each phase, and it measured
        // slower (docs/performance.md). Same samples, same order either way.
        vec3 tc = vec3(0.0);
        vec4 tf = vec4(0.0);
        vec4 packed = vec4(0.0);
        float seg_len = step;
        // kOpacityTable, kPreintegrated: the last composited sample, so a
        // shorter last segment gets its exact share after the loop (nothing
        // follows it).
        bool tail_composited = false;
        float tail_before = 0.0, tail_a = 0.0, tail_v = 0.0;
        vec3 tail_c = vec3(0.0);
        float v = 0.0;
        // kPreintegrated: the value (and packed texel) at the start of
        // segment front_seg -- the end of the one before, when the ray walks.
        uint front_seg = 0xffffffffu;
        float front_v = 0.0;
        vec4 front_packed = vec4(0.0);
        while (s < n) {
          bool found = false;
          while (s < n) {
            ++iterations;
            const float seg_start = float(s) * step;
            seg_len = (s + 1u == n) ? max(len - seg_start, 0.0) : step;
            // The fetch: the segment's middle, or with kPreintegrated its end.
            const float t = t0 + seg_start + (kPreintegrated ? seg_len : 0.5 * seg_len);
            tc = (origin + t * dir - frame.box_min.xyz) * frame.inv_extent.xyz;
            v = value_at(tc, packed);
            if (kPreintegrated) {
              if (front_seg != s) {
                front_v = value_at((origin + (t0 + seg_start) * dir - frame.box_min.xyz) * frame.inv_extent.xyz,
                                   front_packed);
              }
              tf = preintegrated(front_v, v);
              front_seg = s + 1u;
              front_v = v;
              front_packed = packed;
              // Gradients at the middle (central differences below).
              tc = (origin + (t0 + seg_start + 0.5 * seg_len) * dir - frame.box_min.xyz) * frame.inv_extent.xyz;
            } else {
              tf = transfer(v);
            }
            ++samples;
            if (tf.a > 0.0) {
              if (kEss && kAdaptive && skipped) {
                // Landed on matter after a jump: go back to the first skipped
                // segment and walk the jump at the normal step.
                walk_until = s;
                s = previous + 1u;
                skipped = false;
                if (!kSplit) break;
                continue;
              }
              found = true;
              break;
            }
            // A transparent sample: the next one is the x n rule's jump, or
            // -- further and exact -- past the cube of empty bricks around
            // this sample (its brick's distance r to the nearest non-empty
            // brick: the bricks within r - 1 of it are empty too).
            previous = s;
            uint next = s + 1u;
            bool jumped = false;
            if (kEss && s >= walk_until && s + 1u < n) {
              next = min(s + frame.misc.x, n - 1u);
              jumped = next > s + 1u;
            }
            if (kEssGrid) {
              const vec3 q = q_origin + t * q_dir;
              const ivec3 b = clamp(ivec3(floor(q)), ivec3(0), ivec3(frame.bricks.xyz) - 1);
              const uint r = brick_distance[(uint(b.z) * frame.bricks.y + uint(b.y)) * frame.bricks.x + uint(b.x)];
              if (r > 0u) {
                const ivec3 lo_b = b - ivec3(r - 1u);
                const ivec3 hi_b = b + ivec3(r);
                // Cubes reaching the first or last brick reach past the volume (clamp-to-edge samples).
                const vec3 lo = mix(vec3(lo_b), vec3(-1.0e30), lessThanEqual(lo_b, ivec3(0)));
                const vec3 hi = mix(vec3(hi_b), vec3(1.0e30), greaterThanEqual(hi_b, ivec3(frame.bricks.xyz)));
                const vec3 te = max((lo - q_origin) * q_inv, (hi - q_origin) * q_inv);
                const float t_exit = min(te.x, min(te.y, te.z));
                // The first segment whose midpoint is past the exit.
                // Pre-integrated: the first segment that ends past the exit.
                const float after = ceil((t_exit - t0) / step - (kPreintegrated ? 1.0 : 0.5));
                const uint leap = after >= float(n) ? n : max(s + 1u, uint(max(after, 0.0)));
                if (leap >= next) {
                  next = leap;
                  jumped = false;  // nothing visible was skipped: no backtracking
                }
              }
            }
            s = next;
            skipped = jumped;
            if (!kSplit) break;
          }
          if (found) {
            ++non_empty;
            // Without a table: alpha' = 1 - (1 - alpha)^(seg_len / reference step); exact for alpha = 1.
            const float a = (kOpacityTable || kPreintegrated)
                                ? tf.a
                                : (tf.a >= 1.0 ? 1.0 : 1.0 - exp2(log2(1.0 - tf.a) * seg_len * frame.march.y));
            vec3 c = tf.rgb;
            if (kShading) {
              const vec3 pg = kPreintegrated && kPregrad ? texture(gradient_tex, tc).rgb : packed.rgb;
              const vec3 g = kPregrad ? (pg * frame.gradient_map.x + frame.gradient_map.y) * frame.grad_scale.xyz
                                      : gradient(tc);
              c = shade(c, g, dir);
            }
            if (kOpacityTable || kPreintegrated) {
              tail_composited = s + 1u == n;
              tail_before = opacity;
              tail_a = a;
              tail_v = v;
              tail_c = c;
            }
            colour += (1.0 - opacity) * a * c;
            opacity += (1.0 - opacity) * a;
            if (kErt && opacity >= frame.march.z) {
              terminated = s + 1u < n;
              stopped = true;
              break;
            }
            previous = s;
            s += 1u;
            skipped = false;
          }
        }
        // The loop only ends with segments left through ERT -- or when the
        // driver cuts it short (llvmpipe's guard against endless loops stops
        // a shader's loops after 65535 iterations in all). The host refuses
        // such a frame instead of showing a silently truncated image.
        cut = !stopped && s < n;
        const float tail_len = max(len - float(n - 1u) * step, 0.0);  // as seg_len of segment n - 1
        if ((kOpacityTable || kPreintegrated) && tail_composited && tail_len < step) {
          // The last segment is shorter than the table's: its exact opacity
          // from the TF's own alpha (the baked one may have rounded to 1), or
          // the pre-integrated one's share of its length. Once per ray.
          const float raw = kPreintegrated ? tail_a : tf_table(tail_v, frame.value_map.z).a;
          const float e = kPreintegrated ? tail_len / step : tail_len * frame.march.y;
          const float exact = raw >= 1.0 ? 1.0 : 1.0 - exp2(log2(1.0 - raw) * e);
          colour += (1.0 - tail_before) * (exact - tail_a) * tail_c;
          opacity = tail_before + (1.0 - tail_before) * exact;
        }
      }
    }
    const uint index = local.y * frame.lowres.z + local.x;
    const vec4 result = vec4(colour + (1.0 - opacity) * frame.background.rgb, opacity);
    if (kDirect) {
      output_rgba8[index] = packUnorm4x8(vec4(result.rgb, 1.0));
    } else {
      lowres_colour[index] = result;
    }
  }

  const uint slot = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) % COUNTER_SLOTS;
  if (cut) atomicAdd(counter_slots[slot].cut_rays, uint64_t(1));

  if (kCounters) {
    // Per-lane counts stay far below 2^32 / subgroup size (docs/metrics.md),
    // so 32-bit subgroup sums are exact; one 64-bit atomic per subgroup.
    const uint lockstep = subgroupMax(inside ? iterations : 0u);
    const uint wasted = inside ? lockstep - iterations : 0u;
    const uint sum_rays = subgroupAdd(entered ? 1u : 0u);
    const uint sum_samples = subgroupAdd(samples);
    const uint sum_non_empty = subgroupAdd(non_empty);
    const uint sum_ert = subgroupAdd(terminated ? 1u : 0u);
    const uint sum_td = subgroupAdd(wasted);
    const uint sum_iterations = subgroupAdd(iterations);
    if (subgroupElect()) {
      atomicAdd(counter_slots[slot].rays, uint64_t(sum_rays));
      atomicAdd(counter_slots[slot].samples, uint64_t(sum_samples));
      atomicAdd(counter_slots[slot].non_empty, uint64_t(sum_non_empty));
      atomicAdd(counter_slots[slot].ert_rays, uint64_t(sum_ert));
      atomicAdd(counter_slots[slot].td, uint64_t(sum_td));
      atomicAdd(counter_slots[slot].iterations, uint64_t(sum_iterations));
    }
  }
}
