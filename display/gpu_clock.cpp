#include "display/gpu_clock.hpp"

#include <time.h>

#include <cmath>

#include "common/gpu/check.hpp"

namespace voltune {

std::int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

GpuClock::GpuClock(const vk::Device& device)
    : device_(device.get()),
      period_ns_(device.info().timestamp_period_ns),
      valid_bits_(device.info().timestamp_valid_bits) {
  if (device.info().calibrated_monotonic && valid_bits_ > 0) {
    get_timestamps_ = reinterpret_cast<PFN_vkGetCalibratedTimestampsEXT>(
        vkGetDeviceProcAddr(device_, "vkGetCalibratedTimestampsEXT"));
  }
}

void GpuClock::calibrate() {
  if (get_timestamps_ == nullptr) return;
  VkCalibratedTimestampInfoEXT infos[2] = {{VK_STRUCTURE_TYPE_CALIBRATED_TIMESTAMP_INFO_EXT},
                                           {VK_STRUCTURE_TYPE_CALIBRATED_TIMESTAMP_INFO_EXT}};
  infos[0].timeDomain = VK_TIME_DOMAIN_DEVICE_EXT;
  infos[1].timeDomain = VK_TIME_DOMAIN_CLOCK_MONOTONIC_EXT;
  std::uint64_t stamps[2] = {0, 0};
  std::uint64_t deviation = 0;
  vk::vk_check(get_timestamps_(device_, 2, infos, stamps, &deviation), "vkGetCalibratedTimestampsEXT");
  gpu_ticks_ = stamps[0];
  mono_ns_ = static_cast<std::int64_t>(stamps[1]);
  deviation_ns_ = deviation;
  calibrated_ = true;
}

std::optional<std::int64_t> GpuClock::to_monotonic_ns(std::uint64_t ticks) const {
  if (!calibrated_) return std::nullopt;
  const std::uint64_t mask = valid_bits_ >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << valid_bits_) - 1;
  std::uint64_t delta = (ticks - gpu_ticks_) & mask;
  // A timestamp before the calibration point wraps to a huge delta: read it
  // as negative when it is past half the counter's range.
  const std::uint64_t half = mask / 2 + 1;
  const double signed_ticks = delta >= half ? -static_cast<double>((mask - delta) + 1) : static_cast<double>(delta);
  return mono_ns_ + static_cast<std::int64_t>(std::llround(signed_ticks * period_ns_));
}

}  // namespace voltune
