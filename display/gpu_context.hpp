#pragma once
// Instance + device for the command-line tools and tests, from the common
// options: --device / VOLTUNE_DEVICE and --validate / VOLTUNE_VALIDATION=1.
#include <memory>
#include <optional>
#include <string>

#include "common/result.hpp"
#include "common/gpu/device.hpp"
#include "common/gpu/instance.hpp"

namespace voltune {

struct GpuOptions {
  std::optional<std::string> device;  // index or name substring
  bool validation = false;            // also on when VOLTUNE_VALIDATION=1
};

struct GpuContext {
  vk::Instance instance;
  vk::Device device;
};

// Heap-allocated so the device's address stays stable for its users.
Result<std::unique_ptr<GpuContext>> create_gpu_context(const GpuOptions& options);

}  // namespace voltune
