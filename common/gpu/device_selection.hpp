#pragma once
// Which physical device to use: discrete > integrated > virtual > CPU, unless
// the user names one by index or by a case-insensitive name substring
// (--device, or the VOLTUNE_DEVICE environment variable). Pure logic, so it is
// tested without a GPU.
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace voltune::vk {

enum class DeviceKind { Discrete, Integrated, Virtual, Cpu, Other };
const char* to_string(DeviceKind kind);

struct DeviceCandidate {
  std::string name;
  DeviceKind kind = DeviceKind::Other;
  bool suitable = true;      // has what the ray caster needs
  std::string unsuitable_reason;
};

// Index into `candidates`, or an Error listing every device (with index, kind
// and why it was unsuitable) when none fits. `request` empty = automatic.
Result<std::size_t> select_device(const std::vector<DeviceCandidate>& candidates,
                                  const std::string& request);

// The request from an explicit flag, else VOLTUNE_DEVICE, else empty.
std::string device_request(const std::optional<std::string>& flag);

}  // namespace voltune::vk
