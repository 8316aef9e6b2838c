#include "common/gpu/device.hpp"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include "common/gpu/check.hpp"

namespace voltune::vk {

namespace {

DeviceKind kind_of(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return DeviceKind::Discrete;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return DeviceKind::Integrated;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return DeviceKind::Virtual;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return DeviceKind::Cpu;
    default: return DeviceKind::Other;
  }
}

bool has_device_extension(VkPhysicalDevice physical, const char* name) {
  std::uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, exts.data());
  for (const auto& e : exts) {
    if (std::strcmp(e.extensionName, name) == 0) return true;
  }
  return false;
}

std::optional<std::uint32_t> compute_queue_family(VkPhysicalDevice physical, VkSurfaceKHR surface = VK_NULL_HANDLE) {
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, families.data());
  std::optional<std::uint32_t> any;
  for (std::uint32_t i = 0; i < n; ++i) {
    if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) continue;
    if (surface != VK_NULL_HANDLE) {
      VkBool32 present = VK_FALSE;
      vkGetPhysicalDeviceSurfaceSupportKHR(physical, i, surface, &present);
      if (!present || (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) == 0) continue;
    }
    // Prefer a family with timestamps: the kernel time is the headline metric.
    if (families[i].timestampValidBits > 0) return i;
    if (!any) any = i;
  }
  return any;
}

// What the ray caster needs; empty string = suitable.
std::string unsuitable_reason(VkPhysicalDevice physical, VkSurfaceKHR surface) {
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(physical, &props);
  if (props.apiVersion < VK_API_VERSION_1_2) return "needs Vulkan 1.2";
  if (!compute_queue_family(physical, surface)) {
    return surface != VK_NULL_HANDLE ? "no queue that computes, draws and presents to the window" : "no compute queue";
  }
  if (surface != VK_NULL_HANDLE && !has_device_extension(physical, VK_KHR_SWAPCHAIN_EXTENSION_NAME)) {
    return "no VK_KHR_swapchain";
  }
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceFeatures2 f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  f.pNext = &f12;
  vkGetPhysicalDeviceFeatures2(physical, &f);
  if (!f.features.shaderInt64) return "no shaderInt64";
  if (!f12.shaderBufferInt64Atomics) return "no shaderBufferInt64Atomics (64-bit counters)";
  VkPhysicalDeviceSubgroupProperties sub{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  p2.pNext = &sub;
  vkGetPhysicalDeviceProperties2(physical, &p2);
  if ((sub.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) == 0 ||
      (sub.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT) == 0 ||
      (sub.supportedOperations & VK_SUBGROUP_FEATURE_BALLOT_BIT) == 0) {
    return "no subgroup arithmetic/ballot in compute shaders";
  }
  return {};
}

}  // namespace

Result<Device> Device::create(const Instance& instance, const DeviceOptions& options) {
  std::uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance.get(), &n, nullptr);
  std::vector<VkPhysicalDevice> physicals(n);
  vkEnumeratePhysicalDevices(instance.get(), &n, physicals.data());

  std::vector<DeviceCandidate> candidates;
  for (auto p : physicals) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(p, &props);
    DeviceCandidate c{props.deviceName, kind_of(props.deviceType), true, unsuitable_reason(p, options.present_surface)};
    c.suitable = c.unsuitable_reason.empty();
    candidates.push_back(c);
  }
  auto chosen = select_device(candidates, options.request);
  if (!chosen) return chosen.error();

  Device d;
  d.instance_ = instance.get();
  d.physical_ = physicals[*chosen];
  d.queue_family_ = *compute_queue_family(d.physical_, options.present_surface);

  VkPhysicalDeviceIDProperties id{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES};
  VkPhysicalDeviceSubgroupProperties sub{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  sub.pNext = &id;
  VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  p2.pNext = &sub;
  vkGetPhysicalDeviceProperties2(d.physical_, &p2);
  std::uint32_t qn = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(d.physical_, &qn, nullptr);
  std::vector<VkQueueFamilyProperties> families(qn);
  vkGetPhysicalDeviceQueueFamilyProperties(d.physical_, &qn, families.data());

  d.info_.name = p2.properties.deviceName;
  d.info_.kind = kind_of(p2.properties.deviceType);
  d.info_.vendor_id = p2.properties.vendorID;
  d.info_.device_id = p2.properties.deviceID;
  std::memcpy(d.info_.uuid, id.deviceUUID, VK_UUID_SIZE);
  d.info_.subgroup_size = sub.subgroupSize;
  d.info_.timestamp_period_ns = p2.properties.limits.timestampPeriod;
  d.info_.timestamp_valid_bits = families[d.queue_family_].timestampValidBits;
  d.info_.max_image_dimension_3d = p2.properties.limits.maxImageDimension3D;
  vkGetPhysicalDeviceMemoryProperties(d.physical_, &d.memory_);
  for (std::uint32_t h = 0; h < d.memory_.memoryHeapCount; ++h) {
    if (d.memory_.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) {
      d.info_.device_local_bytes = std::max<std::uint64_t>(d.info_.device_local_bytes, d.memory_.memoryHeaps[h].size);
    }
  }

  std::vector<const char*> extensions;
  if (options.present_surface != VK_NULL_HANDLE) {
    extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    d.info_.can_present = true;
  }
  if (has_device_extension(d.physical_, VK_EXT_CALIBRATED_TIMESTAMPS_EXTENSION_NAME)) {
    extensions.push_back(VK_EXT_CALIBRATED_TIMESTAMPS_EXTENSION_NAME);
    d.info_.calibrated_timestamps = true;
  }

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue_info.queueFamilyIndex = d.queue_family_;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;

  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  f12.shaderBufferInt64Atomics = VK_TRUE;
  f12.hostQueryReset = VK_TRUE;
  VkPhysicalDeviceVulkan12Features supported12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceFeatures2 supported{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  supported.pNext = &supported12;
  vkGetPhysicalDeviceFeatures2(d.physical_, &supported);
  f12.hostQueryReset = supported12.hostQueryReset;
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  features.pNext = &f12;
  features.features.shaderInt64 = VK_TRUE;

  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  info.pNext = &features;
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue_info;
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  if (VkResult r = vkCreateDevice(d.physical_, &info, nullptr, &d.device_); r != VK_SUCCESS) {
    return make_error("could not create a logical device on '" + d.info_.name + "': " + result_name(r));
  }
  vkGetDeviceQueue(d.device_, d.queue_family_, 0, &d.queue_);

  if (d.info_.calibrated_timestamps) {
    auto get_domains = reinterpret_cast<PFN_vkGetPhysicalDeviceCalibrateableTimeDomainsEXT>(
        vkGetInstanceProcAddr(d.instance_, "vkGetPhysicalDeviceCalibrateableTimeDomainsEXT"));
    std::uint32_t count = 0;
    if (get_domains != nullptr && get_domains(d.physical_, &count, nullptr) == VK_SUCCESS) {
      std::vector<VkTimeDomainEXT> domains(count);
      get_domains(d.physical_, &count, domains.data());
      bool has_device = false;
      for (auto dom : domains) {
        if (dom == VK_TIME_DOMAIN_CLOCK_MONOTONIC_EXT) d.info_.calibrated_monotonic = true;
        if (dom == VK_TIME_DOMAIN_DEVICE_EXT) has_device = true;
      }
      d.info_.calibrated_monotonic = d.info_.calibrated_monotonic && has_device;
    }
  }

  if (instance.debug_utils_enabled()) {
    d.set_object_name_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        vkGetDeviceProcAddr(d.device_, "vkSetDebugUtilsObjectNameEXT"));
  }

  VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool_info.queueFamilyIndex = d.queue_family_;
  VkCommandPool pool = VK_NULL_HANDLE;
  vk_check(vkCreateCommandPool(d.device_, &pool_info, nullptr, &pool), "vkCreateCommandPool");
  d.command_pool_ = CommandPool(d.device_, pool);
  d.set_name(VK_OBJECT_TYPE_COMMAND_POOL, pool, "voltune.command_pool");
  d.set_name(VK_OBJECT_TYPE_QUEUE, d.queue_, "voltune.compute_queue");
  return d;
}

Device::Device(Device&& o) noexcept
    : instance_(std::exchange(o.instance_, VK_NULL_HANDLE)),
      physical_(std::exchange(o.physical_, VK_NULL_HANDLE)),
      device_(std::exchange(o.device_, VK_NULL_HANDLE)),
      queue_(std::exchange(o.queue_, VK_NULL_HANDLE)),
      queue_family_(o.queue_family_),
      command_pool_(std::move(o.command_pool_)),
      info_(o.info_),
      memory_(o.memory_),
      set_object_name_(std::exchange(o.set_object_name_, nullptr)) {}

Device& Device::operator=(Device&& o) noexcept {
  if (this != &o) {
    destroy();
    instance_ = std::exchange(o.instance_, VK_NULL_HANDLE);
    physical_ = std::exchange(o.physical_, VK_NULL_HANDLE);
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    queue_ = std::exchange(o.queue_, VK_NULL_HANDLE);
    queue_family_ = o.queue_family_;
    command_pool_ = std::move(o.command_pool_);
    info_ = o.info_;
    memory_ = o.memory_;
    set_object_name_ = std::exchange(o.set_object_name_, nullptr);
  }
  return *this;
}

Device::~Device() { destroy(); }

void Device::destroy() {
  command_pool_.reset();
  if (device_ != VK_NULL_HANDLE) vkDestroyDevice(device_, nullptr);
  device_ = VK_NULL_HANDLE;
}

std::uint32_t Device::memory_type(std::uint32_t type_bits, MemoryDomain domain) const {
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (domain) {
    case MemoryDomain::Device:
      preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
      break;
    case MemoryDomain::Upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case MemoryDomain::Readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  std::optional<std::uint32_t> fallback;
  for (std::uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if ((type_bits & (1u << i)) == 0) continue;
    const auto flags = memory_.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return i;
    if (!fallback) fallback = i;
  }
  if (!fallback) throw VulkanError("no memory type for the requested domain", VK_ERROR_OUT_OF_DEVICE_MEMORY);
  return *fallback;
}

bool Device::memory_is_coherent(std::uint32_t index) const {
  return (memory_.memoryTypes[index].propertyFlags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
}

bool Device::supports_linear_filter(VkFormat format) const {
  VkFormatProperties props;
  vkGetPhysicalDeviceFormatProperties(physical_, format, &props);
  return (props.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) != 0;
}

void Device::set_name(VkObjectType type, std::uint64_t handle, const std::string& name) const {
  if (set_object_name_ == nullptr || handle == 0) return;
  VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
  info.objectType = type;
  info.objectHandle = handle;
  info.pObjectName = name.c_str();
  set_object_name_(device_, &info);
}

void Device::wait_idle() const {
  if (device_ != VK_NULL_HANDLE) vk_check(vkDeviceWaitIdle(device_), "vkDeviceWaitIdle");
}

}  // namespace voltune::vk
