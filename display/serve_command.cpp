#include "display/serve_command.hpp"

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <iostream>
#include <memory>

#include "common/wall_config.hpp"
#include "display/daemon.hpp"
#include "display/daemon_token.hpp"
#include "display/reference.hpp"
#include "common/gpu/presenter.hpp"
#include "common/gpu/window.hpp"
#include "common/gpu/check.hpp"

namespace voltune {

namespace {

// ZeroMQ connects from `tcp://BIND:0`; an address this host does not have
// would leave the daemon retrying silently forever. An interface name is
// taken as it is (ZeroMQ checks it when connecting).
Status check_local_address(const std::string& bind) {
  std::string host = bind;
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  in_addr v4{};
  in6_addr v6{};
  const bool is_v4 = inet_pton(AF_INET, host.c_str(), &v4) == 1;
  const bool is_v6 = !is_v4 && inet_pton(AF_INET6, host.c_str(), &v6) == 1;
  if (!is_v4 && !is_v6) {
    if (if_nametoindex(host.c_str()) != 0) return ok_status();
    return make_error("'" + bind + "' is neither an IP address nor an interface of this host");
  }
  const int fd = socket(is_v4 ? AF_INET : AF_INET6, SOCK_STREAM, 0);
  if (fd < 0) return ok_status();  // cannot tell; ZeroMQ will
  int rc = 0;
  if (is_v4) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr = v4;
    rc = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  } else {
    sockaddr_in6 a{};
    a.sin6_family = AF_INET6;
    a.sin6_addr = v6;
    rc = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  }
  const int err = errno;
  close(fd);
  if (rc != 0 && err == EADDRNOTAVAIL) return make_error("'" + bind + "' is not an address of this host");
  return ok_status();
}

}  // namespace

CLI::App* add_serve_command(CLI::App& app, ServeCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand("serve", "Run the display daemon of one wall node");
  cmd->add_option("--wall", o.wall, "Wall configuration (JSON)")->required();
  cmd->add_option("--node", o.node, "This node: index in the wall's node list, or its id")->required();
  auto* headless = cmd->add_flag("--headless", o.headless, "No window (default)");
  auto* window = cmd->add_flag("--window", o.window, "Fullscreen window on the node's configured monitor");
  auto* windowed = cmd->add_flag("--windowed", o.windowed, "A plain window of the tile's size (local walls)");
  headless->excludes(window)->excludes(windowed);
  window->excludes(windowed);
  o.reference_cache = default_reference_cache();
  cmd->add_option("--reference-cache", o.reference_cache, "Folder of cached references ('none': memory only)")
      ->capture_default_str();
  cmd->add_flag("--insecure", o.insecure,
                "Serve a wall whose sockets go beyond loopback without CURVE keys (docs/wall.md, security)");
  cmd->add_option("--token-file", o.token_file,
                  "File holding this daemon's token (created 0600 if missing): a restarted daemon is the same node "
                  "to a head that outlived it (docs/wall.md, security)");
  cmd->add_option("--exit-with", o.exit_with, "Exit when the process with this pid ends (tests, --local, --demo)")
      ->check(CLI::Range(1, 1 << 30));
  cmd->add_option("--device", o.gpu.device, "Vulkan device: index or name substring (or VOLTUNE_DEVICE)");
  cmd->add_flag("--validate", o.gpu.validation, "Enable the Vulkan validation layer (or VOLTUNE_VALIDATION=1)");
  return cmd;
}

int run_serve_command(const ServeCommandOptions& o) {
  auto wall = load_wall_config(o.wall);
  if (!wall) {
    std::cerr << "voltune-display serve: " << wall.error().message << "\n";
    return 2;
  }
  std::size_t node = 0;
  if (!o.node.empty() && o.node.find_first_not_of("0123456789") == std::string::npos && o.node.size() < 6) {
    node = std::stoul(o.node);
    if (node >= wall->nodes.size()) {
      std::cerr << "voltune-display serve: --node " << o.node << ": the wall has " << wall->nodes.size()
                << " nodes\n";
      return 2;
    }
  } else {
    auto found = find_node(*wall, o.node);
    if (!found) {
      std::cerr << "voltune-display serve: --node: " << found.error().message << "\n";
      return 2;
    }
    node = *found;
  }
  if (auto s = check_transport_security(*wall, o.insecure, o.wall); !s) {
    std::cerr << "voltune-display serve: " << s.error().message << "\n";
    return 2;
  }
  if (auto s = check_local_address(wall->nodes[node].bind); !s) {
    std::cerr << "voltune-display serve: " << o.wall << ": nodes[" << node << "].bind: " << s.error().message
              << "\n";
    return 2;
  }
  std::string token;
  if (!o.token_file.empty()) {
    auto t = load_or_create_token(o.token_file);
    if (!t) {
      std::cerr << "voltune-display serve: --token-file: " << t.error().message << "\n";
      return 2;
    }
    token = *t;
  }
  if (o.exit_with > 0 && ::kill(o.exit_with, 0) != 0 && errno == ESRCH) {
    std::cerr << "voltune-display serve: --exit-with " << o.exit_with << ": no such process\n";
    return 2;
  }
  for (const std::string& warning : port_warnings(*wall)) {
    std::fprintf(stderr, "[voltune-display %s] warning: %s\n", wall->nodes[node].id.c_str(), warning.c_str());
  }
  try {
    const bool want_window = o.window || o.windowed;
    std::unique_ptr<Window> window;
    if (want_window) {
      const auto& n = wall->nodes[node];
      WindowOptions wo;
      wo.title = "voltune " + n.id;
      wo.width = n.tile.width;
      wo.height = n.tile.height;
      wo.monitor = o.window ? n.monitor : -1;
      auto created = Window::create(wo);
      if (!created) {
        std::cerr << "voltune-display serve: " << created.error().message << "\n";
        return 1;
      }
      window = std::move(created).value();
    }
    // With a window, the instance needs surface extensions and the device a
    // queue that presents to it.
    GpuOptions gpu_options = o.gpu;
    auto context = std::make_unique<GpuContext>();
    auto instance = vk::Instance::create({gpu_options.validation || std::getenv("VOLTUNE_VALIDATION") != nullptr,
                                          window ? Window::required_instance_extensions()
                                                 : std::vector<const char*>{}});
    if (!instance) {
      std::cerr << "voltune-display serve: " << instance.error().message << "\n";
      return 1;
    }
    context->instance = std::move(instance).value();
    VkSurfaceKHR surface = window ? window->create_surface(context->instance.get()) : VK_NULL_HANDLE;
    auto device = vk::Device::create(context->instance, {vk::device_request(gpu_options.device), surface});
    if (!device) {
      if (surface != VK_NULL_HANDLE) vkDestroySurfaceKHR(context->instance.get(), surface, nullptr);
      std::cerr << "voltune-display serve: " << device.error().message << "\n";
      return 1;
    }
    context->device = std::move(device).value();
    std::unique_ptr<Presenter> presenter;
    if (window) presenter = std::make_unique<Presenter>(context->device, *window, surface);

    DaemonOptions options{*wall, node, o.reference_cache == "none" ? std::string{} : o.reference_cache, token,
                          static_cast<pid_t>(o.exit_with)};
    int rc = 0;
    {
      DisplayDaemon daemon(options, *context, presenter.get());
      rc = daemon.run();
    }
    if (presenter) std::fprintf(stderr, "voltune-display serve: presented %llu frames\n",
                                static_cast<unsigned long long>(presenter->frames_presented()));
    presenter.reset();
    if (context->instance.validation_messages() > 0) {
      std::cerr << "voltune-display serve: the validation layer reported "
                << context->instance.validation_messages() << " message(s)\n";
      return 1;
    }
    return rc;
  } catch (const vk::VulkanError& e) {
    std::cerr << "voltune-display serve: Vulkan error: " << e.what() << "\n";
    return 1;
  } catch (const zmq::error_t& e) {
    std::cerr << "voltune-display serve: ZeroMQ error: " << e.what() << "\n";
    return 1;
  } catch (const std::runtime_error& e) {  // CURVE keys that cannot be read
    std::cerr << "voltune-display serve: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace voltune
