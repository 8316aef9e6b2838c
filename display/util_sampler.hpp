#pragma once
// GPU utilisation over a frame, honestly sourced:
//  - "nvml": NVIDIA's NVML, loaded at run time with dlopen (no build
//    dependency), the NVML device matched to the Vulkan device by UUID, the
//    utilisation samples NVML took during the frame averaged;
//  - "cpu": on a CPU device (lavapipe), the process's CPU time over the frame
//    as a percentage of all cores;
//  - "none": anything else; no number is invented.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "common/gpu/device.hpp"

namespace voltune {

struct UtilReading {
  std::optional<double> util;  // percent
  std::string source = "none";
};

class UtilSampler {
 public:
  virtual ~UtilSampler() = default;
  virtual void begin_frame() = 0;
  virtual UtilReading end_frame() = 0;
  virtual std::string source() const = 0;
};

// Picks the best source for `device` (see above); never fails.
std::unique_ptr<UtilSampler> make_util_sampler(const vk::DeviceInfo& device);

// The UUID NVML prints ("GPU-xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx") as the 16
// bytes Vulkan reports in VkPhysicalDeviceIDProperties::deviceUUID.
std::optional<std::array<std::uint8_t, 16>> parse_nvml_uuid(const std::string& text);

// CPU-time sampler, exposed for tests: percent of `cores` over the window.
double cpu_percent(double cpu_seconds, double wall_seconds, unsigned cores);

}  // namespace voltune
