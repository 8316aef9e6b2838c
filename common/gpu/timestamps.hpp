#pragma once
// GPU timestamps: a small query pool, and the tick arithmetic that masks to
// timestampValidBits (so a counter that wraps between two queries still gives
// the right interval) and scales by timestampPeriod.
#include <cstdint>
#include <optional>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"
#include "common/gpu/handle.hpp"

namespace voltune::vk {

// Ticks from `begin` to `end` of a counter with `valid_bits` bits (1..64).
inline std::uint64_t timestamp_ticks(std::uint64_t begin, std::uint64_t end, std::uint32_t valid_bits) {
  const std::uint64_t mask = valid_bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << valid_bits) - 1;
  return ((end & mask) - (begin & mask)) & mask;
}

inline double ticks_to_ms(std::uint64_t ticks, float period_ns) {
  return static_cast<double>(ticks) * static_cast<double>(period_ns) * 1e-6;
}

class TimestampQueries {
 public:
  TimestampQueries() = default;
  // No pool (and empty reads) when the queue has no timestamps.
  TimestampQueries(const Device& device, std::uint32_t count, const std::string& name);

  bool available() const { return static_cast<bool>(pool_); }
  void reset(VkCommandBuffer cmd) const;
  void write(VkCommandBuffer cmd, std::uint32_t index, VkPipelineStageFlagBits stage) const;
  // Raw ticks of every query after the submission finished; empty when unavailable.
  std::vector<std::uint64_t> read() const;

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  std::uint32_t count_ = 0;
  QueryPool pool_;
};

}  // namespace voltune::vk
