#include "common/gpu/instance.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <cstring>
#include <mutex>
#include <utility>

#include "common/gpu/check.hpp"

namespace voltune::vk {

struct Instance::MessageLog {
  std::atomic<std::uint64_t> count{0};
  std::mutex mutex;
  std::string last;
};

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                VkDebugUtilsMessageTypeFlagsEXT,
                                                const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                void* user) {
  auto* log = static_cast<Instance::MessageLog*>(user);
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    log->count.fetch_add(1);
    std::lock_guard lock(log->mutex);
    log->last = data->pMessage != nullptr ? data->pMessage : "";
    std::fprintf(stderr, "[vulkan validation] %s\n", log->last.c_str());
  }
  return VK_FALSE;
}

bool has_layer(const char* name) {
  std::uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers) {
    if (std::strcmp(l.layerName, name) == 0) return true;
  }
  return false;
}

bool has_instance_extension(const char* name) {
  std::uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data());
  for (const auto& e : exts) {
    if (std::strcmp(e.extensionName, name) == 0) return true;
  }
  return false;
}

}  // namespace

std::uint32_t cpu_device_threads() {
  // llvmpipe (lavapipe) hands each worker thread one contiguous block of a
  // dispatch's workgroups; with one thread per core a core idles once its
  // cheap block is done. Four blocks per core measured ~10 % faster on the
  // ray caster (docs/performance.md). Read by Mesa when the device is
  // created, so it is set before the first instance; a user's value wins.
  static const std::uint32_t threads = [] {
    if (const char* set = std::getenv("LP_NUM_THREADS"); set != nullptr && *set != '\0') {
      return static_cast<std::uint32_t>(std::strtoul(set, nullptr, 10));
    }
    const std::uint32_t n = std::clamp(4u * std::max(1u, std::thread::hardware_concurrency()), 4u, 32u);
    setenv("LP_NUM_THREADS", std::to_string(n).c_str(), 0);
    return n;
  }();
  return threads;
}

Result<Instance> Instance::create(const InstanceOptions& options) {
  cpu_device_threads();
  std::uint32_t api = 0;
  if (vkEnumerateInstanceVersion(&api) != VK_SUCCESS || api < VK_API_VERSION_1_2) {
    return make_error("Vulkan 1.2 is required; the loader offers " +
                      std::to_string(VK_API_VERSION_MAJOR(api)) + "." +
                      std::to_string(VK_API_VERSION_MINOR(api)));
  }
  std::vector<const char*> layers;
  std::vector<const char*> extensions = options.extra_extensions;
  const bool debug_utils = has_instance_extension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (debug_utils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (options.validation) {
    if (!has_layer(kValidationLayer)) {
      return make_error(std::string("validation was requested but ") + kValidationLayer +
                        " is not installed (Debian: vulkan-validationlayers)");
    }
    if (!debug_utils) return make_error("validation needs VK_EXT_debug_utils, which is missing");
    layers.push_back(kValidationLayer);
  }

  Instance result;
  result.log_ = new MessageLog();
  result.debug_utils_ = debug_utils;

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "voltune";
  app.apiVersion = VK_API_VERSION_1_2;

  VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger_info.pfnUserCallback = on_debug_message;
  messenger_info.pUserData = result.log_;

  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  // Chained so that instance creation itself is validated too.
  if (options.validation) info.pNext = &messenger_info;

  if (VkResult r = vkCreateInstance(&info, nullptr, &result.instance_); r != VK_SUCCESS) {
    return make_error(std::string("could not create a Vulkan instance: ") + result_name(r) +
                      " (is a Vulkan driver installed? Debian: mesa-vulkan-drivers)");
  }
  if (options.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(result.instance_, "vkCreateDebugUtilsMessengerEXT"));
    vk_check(create(result.instance_, &messenger_info, nullptr, &result.messenger_),
             "vkCreateDebugUtilsMessengerEXT");
  }
  return result;
}

Instance::Instance(Instance&& other) noexcept
    : instance_(std::exchange(other.instance_, VK_NULL_HANDLE)),
      messenger_(std::exchange(other.messenger_, VK_NULL_HANDLE)),
      debug_utils_(std::exchange(other.debug_utils_, false)),
      log_(std::exchange(other.log_, nullptr)) {}

Instance& Instance::operator=(Instance&& other) noexcept {
  if (this != &other) {
    destroy();
    instance_ = std::exchange(other.instance_, VK_NULL_HANDLE);
    messenger_ = std::exchange(other.messenger_, VK_NULL_HANDLE);
    debug_utils_ = std::exchange(other.debug_utils_, false);
    log_ = std::exchange(other.log_, nullptr);
  }
  return *this;
}

Instance::~Instance() { destroy(); }

void Instance::destroy() {
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    destroy_messenger(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
  instance_ = VK_NULL_HANDLE;
  delete log_;
  log_ = nullptr;
}

std::uint64_t Instance::validation_messages() const { return log_ != nullptr ? log_->count.load() : 0; }

std::string Instance::last_validation_message() const {
  if (log_ == nullptr) return {};
  std::lock_guard lock(log_->mutex);
  return log_->last;
}

}  // namespace voltune::vk
