// The interface of the ray-casting passes: bindings, the per-frame uniform
// block and the counters. Mirrored byte for byte by
// display/raycast_interface.hpp (static_asserts there check the offsets).
#ifndef VOLTUNE_RAYCAST_INTERFACE_GLSL
#define VOLTUNE_RAYCAST_INTERFACE_GLSL

#define BINDING_FRAME 0
#define BINDING_VOLUME 1
#define BINDING_TF 2
#define BINDING_LOWRES 3
#define BINDING_COUNTERS 4
#define BINDING_OUTPUT 5
#define BINDING_OCCUPANCY 6
#define BINDING_GRADIENT 7
#define BINDING_PREINT 8
#define BINDING_ACCUM 9
#define BINDING_CAMERA 10

// Pixels per side of a refinement lattice's blocks (kRefineBlock in common/refinement.hpp).
const uint kRefineBlock = 4u;

layout(std140, set = 0, binding = BINDING_FRAME) uniform Frame {
  vec4 eye;           // xyz: camera position (world)
  vec4 forward;       // xyz: unit view direction
  vec4 right;         // xyz: half-width of the wall's image plane at distance 1
  vec4 up;            // xyz: half-height of the wall's image plane at distance 1
  vec4 box_min;       // xyz: volume box (world)
  vec4 box_max;       // xyz
  vec4 inv_extent;    // xyz: 1 / (box_max - box_min)
  vec4 voxel_tc;      // xyz: one voxel in texture coordinates (1 / dims)
  vec4 grad_scale;    // xyz: 1 / (2 spacing), central differences in world units
  vec4 background;    // rgb
  vec4 lighting;      // ambient, diffuse, specular, shininess
  vec4 value_map;     // x scale, y bias (stored -> normalised), z TF table size, w flat-gradient epsilon
  vec4 march;         // x step (world), y 1 / reference step (world), z ERT threshold, w image factor
  uvec4 grid;         // xy wall size (px), zw low-res grid size (samples)
  uvec4 lowres;       // xy first low-res sample of this tile, zw samples rendered
  uvec4 tile;         // xy tile origin (wall px), zw tile size (px)
  uvec4 misc;         // x ESS factor, y workgroup row stride (load balance), z refinement stride (0: none), w its block offset x | y << 16
  uvec4 blend;        // edge-blend ramp widths inside the tile: left, right, top, bottom (px)
  vec4 brick_map;     // xyz: voxels per axis / brick size, w: 0.5 / brick size (tc -> brick coordinates)
  uvec4 bricks;       // xyz: bricks per axis of the occupancy grid
  vec4 gradient_map;  // x scale, y bias: stored gradient channel -> central difference (normalised)
} frame;

// The camera again, the first 64 bytes of the same buffer read as a storage
// buffer: lavapipe inlines uniform-buffer values that decide a branch and
// compiles a shader variant per value set, so with the eye read from `frame`
// every new camera position compiled the ray caster again (about 270 ms a
// frame on the 5-node wall while flying; docs/performance.md). Storage-buffer
// values are never inlined.
layout(std430, set = 0, binding = BINDING_CAMERA) readonly buffer Camera {
  vec4 eye;
  vec4 forward;
  vec4 right;
  vec4 up;
} camera;

// Exact 64-bit counters of one frame (see docs/metrics.md), in
// COUNTER_SLOTS copies of 64 bytes that the host adds up: workgroups spread
// their atomics over them, so CPU threads do not fight over one cache line.
#define COUNTER_SLOTS 16
struct CounterSlot {
  uint64_t rays;        // rays that entered the volume
  uint64_t samples;     // volume samples taken (including resamples after backtracking)
  uint64_t non_empty;   // samples whose transfer-function opacity is > 0
  uint64_t ert_rays;    // rays stopped by early ray termination before their last sample
  uint64_t td;          // iterations wasted by lockstep, summed over subgroups
  uint64_t iterations;  // loop iterations over all rays
  uint64_t cut_rays;    // rays whose loop ended with segments left and no ERT: the
                        // driver cut it short (llvmpipe ends a shader's loops after
                        // 65535 iterations in all); written with or without kCounters
  uint64_t pad;
};
layout(std430, set = 0, binding = BINDING_COUNTERS) buffer Counters { CounterSlot counter_slots[COUNTER_SLOTS]; };

#endif
