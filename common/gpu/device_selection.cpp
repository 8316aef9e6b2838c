#include "common/gpu/device_selection.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace voltune::vk {

const char* to_string(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::Discrete: return "discrete";
    case DeviceKind::Integrated: return "integrated";
    case DeviceKind::Virtual: return "virtual";
    case DeviceKind::Cpu: return "cpu";
    case DeviceKind::Other: return "other";
  }
  return "other";
}

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string describe(const std::vector<DeviceCandidate>& candidates) {
  std::string list;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const auto& c = candidates[i];
    list += "\n  [" + std::to_string(i) + "] " + c.name + " (" + to_string(c.kind) + ")";
    if (!c.suitable) list += " - unsuitable: " + c.unsuitable_reason;
  }
  return list.empty() ? "\n  (no Vulkan devices found)" : list;
}

}  // namespace

Result<std::size_t> select_device(const std::vector<DeviceCandidate>& candidates,
                                  const std::string& request) {
  if (!request.empty()) {
    const bool numeric = std::all_of(request.begin(), request.end(),
                                     [](unsigned char c) { return std::isdigit(c) != 0; });
    std::optional<std::size_t> match;
    if (numeric && request.size() < 6) {
      const std::size_t index = std::stoul(request);
      if (index < candidates.size()) match = index;
    } else {
      const std::string needle = lower(request);
      for (std::size_t i = 0; i < candidates.size() && !match; ++i) {
        if (lower(candidates[i].name).find(needle) != std::string::npos) match = i;
      }
    }
    if (!match) return make_error("no Vulkan device matches '" + request + "'; devices:" + describe(candidates));
    if (!candidates[*match].suitable) {
      return make_error("Vulkan device '" + candidates[*match].name + "' cannot run voltune: " +
                        candidates[*match].unsuitable_reason + "; devices:" + describe(candidates));
    }
    return *match;
  }
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!candidates[i].suitable) continue;
    if (!best || candidates[i].kind < candidates[*best].kind) best = i;
  }
  if (!best) return make_error("no suitable Vulkan device; devices:" + describe(candidates));
  return *best;
}

std::string device_request(const std::optional<std::string>& flag) {
  if (flag && !flag->empty()) return *flag;
  if (const char* env = std::getenv("VOLTUNE_DEVICE"); env != nullptr) return env;
  return {};
}

}  // namespace voltune::vk
