#include "common/gpu/timestamps.hpp"

#include "common/gpu/check.hpp"

namespace voltune::vk {

TimestampQueries::TimestampQueries(const Device& device, std::uint32_t count, const std::string& name)
    : device_(device.get()), count_(count) {
  if (device.info().timestamp_valid_bits == 0) return;
  VkQueryPoolCreateInfo ci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  ci.queryType = VK_QUERY_TYPE_TIMESTAMP;
  ci.queryCount = count;
  VkQueryPool pool = VK_NULL_HANDLE;
  vk_check(vkCreateQueryPool(device_, &ci, nullptr, &pool), "vkCreateQueryPool");
  pool_ = QueryPool(device_, pool);
  device.set_name(VK_OBJECT_TYPE_QUERY_POOL, pool, name);
}

void TimestampQueries::reset(VkCommandBuffer cmd) const {
  if (pool_) vkCmdResetQueryPool(cmd, pool_.get(), 0, count_);
}

void TimestampQueries::write(VkCommandBuffer cmd, std::uint32_t index, VkPipelineStageFlagBits stage) const {
  if (pool_) vkCmdWriteTimestamp(cmd, stage, pool_.get(), index);
}

std::vector<std::uint64_t> TimestampQueries::read() const {
  if (!pool_) return {};
  std::vector<std::uint64_t> ticks(count_);
  vk_check(vkGetQueryPoolResults(device_, pool_.get(), 0, count_, ticks.size() * sizeof(std::uint64_t),
                                 ticks.data(), sizeof(std::uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
           "vkGetQueryPoolResults");
  return ticks;
}

}  // namespace voltune::vk
