#include <catch2/catch.hpp>

#include <cstdlib>

#include "common/gpu/device_selection.hpp"
#include "common/gpu/timestamps.hpp"

using namespace voltune::vk;

TEST_CASE("Automatic selection prefers discrete > integrated > virtual > CPU", "[display.device]") {
  const std::vector<DeviceCandidate> devices = {
      {"llvmpipe", DeviceKind::Cpu, true, ""},
      {"virtio", DeviceKind::Virtual, true, ""},
      {"Intel UHD", DeviceKind::Integrated, true, ""},
      {"NVIDIA H100", DeviceKind::Discrete, true, ""},
  };
  auto chosen = select_device(devices, "");
  REQUIRE(chosen.ok());
  CHECK(*chosen == 3);
  auto without_discrete = std::vector<DeviceCandidate>(devices.begin(), devices.begin() + 3);
  CHECK(*select_device(without_discrete, "") == 2);
  auto cpu_and_virtual = std::vector<DeviceCandidate>(devices.begin(), devices.begin() + 2);
  CHECK(*select_device(cpu_and_virtual, "") == 1);
}

TEST_CASE("Unsuitable devices are skipped, and named in the error", "[display.device]") {
  const std::vector<DeviceCandidate> devices = {
      {"Old GPU", DeviceKind::Discrete, false, "no shaderInt64"},
      {"llvmpipe", DeviceKind::Cpu, true, ""},
  };
  CHECK(*select_device(devices, "") == 1);
  auto forced = select_device(devices, "old");
  REQUIRE_FALSE(forced.ok());
  CHECK_THAT(forced.error().message, Catch::Contains("no shaderInt64"));
  auto none = select_device({devices[0]}, "");
  REQUIRE_FALSE(none.ok());
  CHECK_THAT(none.error().message, Catch::Contains("[0] Old GPU (discrete)"));
}

TEST_CASE("A request picks by index or case-insensitive name substring", "[display.device]") {
  const std::vector<DeviceCandidate> devices = {
      {"NVIDIA H100", DeviceKind::Discrete, true, ""},
      {"llvmpipe (LLVM 15.0.6, 256 bits)", DeviceKind::Cpu, true, ""},
  };
  CHECK(*select_device(devices, "1") == 1);
  CHECK(*select_device(devices, "LLVMPIPE") == 1);
  CHECK(*select_device(devices, "h100") == 0);
  auto missing = select_device(devices, "radeon");
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.error().message, Catch::Contains("radeon") && Catch::Contains("[1] llvmpipe"));
  CHECK_FALSE(select_device(devices, "7").ok());
}

TEST_CASE("The flag wins over VOLTUNE_DEVICE", "[display.device]") {
  setenv("VOLTUNE_DEVICE", "llvmpipe", 1);
  CHECK(device_request(std::nullopt) == "llvmpipe");
  CHECK(device_request(std::string("0")) == "0");
  unsetenv("VOLTUNE_DEVICE");
  CHECK(device_request(std::nullopt).empty());
}

TEST_CASE("Timestamp intervals survive a wrap of the valid bits", "[display.device][robust]") {
  CHECK(timestamp_ticks(100, 250, 64) == 150);
  // A 32-bit counter that wrapped between the two queries.
  CHECK(timestamp_ticks(0xFFFFFF00u, 0x00000100u, 32) == 0x200u);
  // Bits above the valid ones are garbage and ignored.
  CHECK(timestamp_ticks(0xABCD0000000000F0ull, 0x12340000000001F0ull, 36) == 0x100u);
  CHECK(timestamp_ticks(~0ull - 5, 4, 64) == 10);
  CHECK(timestamp_ticks(42, 42, 64) == 0);  // a zero-length kernel
  CHECK(ticks_to_ms(1'000'000, 1.0f) == Approx(1.0));
  CHECK(ticks_to_ms(1'000, 41.666f) == Approx(0.041666));
}
