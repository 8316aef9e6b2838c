#pragma once
// C++ mirror of shaders/raycast_interface.glsl: binding numbers, the std140
// per-frame uniform block and the counters buffer.
#include <cstddef>
#include <cstdint>

namespace voltune {

namespace binding {
inline constexpr std::uint32_t kFrame = 0;
inline constexpr std::uint32_t kVolume = 1;
inline constexpr std::uint32_t kTransferFunction = 2;
inline constexpr std::uint32_t kLowRes = 3;
inline constexpr std::uint32_t kCounters = 4;
inline constexpr std::uint32_t kOutput = 5;
inline constexpr std::uint32_t kOccupancy = 6;
inline constexpr std::uint32_t kGradient = 7;
inline constexpr std::uint32_t kPreintegration = 8;
inline constexpr std::uint32_t kAccumulation = 9;
inline constexpr std::uint32_t kCamera = 10;  // FrameUniforms' first 64 bytes as a storage buffer (raycast_interface.glsl)
}  // namespace binding

struct alignas(16) Float4 { float x = 0, y = 0, z = 0, w = 0; };
struct alignas(16) UInt4 { std::uint32_t x = 0, y = 0, z = 0, w = 0; };

struct FrameUniforms {
  Float4 eye, forward, right, up;
  Float4 box_min, box_max, inv_extent;
  Float4 voxel_tc, grad_scale;
  Float4 background, lighting, value_map, march;
  UInt4 grid, lowres, tile, misc;
  UInt4 blend;
  Float4 brick_map;
  UInt4 bricks;
  Float4 gradient_map;
};
static_assert(sizeof(FrameUniforms) == 21 * 16);
// The camera block of the shader (binding kCamera) reads these as its four vec4s.
static_assert(offsetof(FrameUniforms, eye) == 0 && offsetof(FrameUniforms, forward) == 16 &&
              offsetof(FrameUniforms, right) == 32 && offsetof(FrameUniforms, up) == 48);
static_assert(offsetof(FrameUniforms, brick_map) == 18 * 16);
static_assert(offsetof(FrameUniforms, gradient_map) == 20 * 16);
static_assert(offsetof(FrameUniforms, march) == 12 * 16);
static_assert(offsetof(FrameUniforms, grid) == 13 * 16);
static_assert(offsetof(FrameUniforms, misc) == 16 * 16);
static_assert(offsetof(FrameUniforms, blend) == 17 * 16);

struct GpuCounters {
  std::uint64_t rays = 0;        // rays that entered the volume
  std::uint64_t samples = 0;     // samples taken
  std::uint64_t non_empty = 0;   // samples with opacity > 0
  std::uint64_t ert_rays = 0;    // rays ended early by ERT
  std::uint64_t td = 0;          // lockstep-wasted iterations
  std::uint64_t iterations = 0;  // loop iterations of all rays
  std::uint64_t cut_rays = 0;    // rays the driver's loop limit cut short (the frame is refused)
};
static_assert(sizeof(GpuCounters) == 7 * 8);
// The GPU keeps kCounterSlots copies of 64 bytes (7 counters and padding)
// that the host adds up (shaders/raycast_interface.glsl).
inline constexpr std::uint32_t kCounterSlots = 16;
inline constexpr std::size_t kCounterSlotBytes = 64;


inline constexpr std::uint32_t kTransferFunctionSize = 1024;
// Entries per axis of the pre-integration table (kPreintSize in raycast.comp).
inline constexpr std::uint32_t kPreintegrationSize = 256;
inline constexpr std::uint32_t kWorkgroupSize = 8;  // 8 x 8 invocations in both passes

}  // namespace voltune
