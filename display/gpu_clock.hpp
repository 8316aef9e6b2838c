#pragma once
// Places GPU timestamps on CLOCK_MONOTONIC with VK_EXT_calibrated_timestamps,
// so a record says when on the node's clock the kernel ran. Without the
// extension (or without a CLOCK_MONOTONIC domain) there is no placement.
#include <cstdint>
#include <optional>

#include "common/gpu/device.hpp"

namespace voltune {

std::int64_t monotonic_now_ns();

class GpuClock {
 public:
  explicit GpuClock(const vk::Device& device);
  bool available() const { return get_timestamps_ != nullptr; }
  // Takes a fresh (GPU, CLOCK_MONOTONIC) pair; call once per frame.
  void calibrate();
  // CLOCK_MONOTONIC nanoseconds of a raw GPU timestamp, relative to the last
  // calibration (wrap-safe within half the counter's range).
  std::optional<std::int64_t> to_monotonic_ns(std::uint64_t ticks) const;
  // Uncertainty of the last calibration, ns.
  std::uint64_t max_deviation_ns() const { return deviation_ns_; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  PFN_vkGetCalibratedTimestampsEXT get_timestamps_ = nullptr;
  double period_ns_ = 1.0;
  std::uint32_t valid_bits_ = 64;
  std::uint64_t gpu_ticks_ = 0;
  std::int64_t mono_ns_ = 0;
  std::uint64_t deviation_ns_ = 0;
  bool calibrated_ = false;
};

}  // namespace voltune
