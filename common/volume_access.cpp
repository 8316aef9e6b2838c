#include "common/volume_access.hpp"

#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <optional>

namespace voltune {

namespace {

// For the whole process: a daemon loads one volume at a time (on a worker
// thread), the head loads before it talks to the wall.
std::mutex g_mutex;
std::optional<std::vector<std::string>> g_dirs;  // canonical, without a trailing '/'
std::uint64_t g_max_bytes = 0;                   // 0: none

std::string canonical_dir(const std::string& d) {
  std::error_code ec;
  std::string dir = std::filesystem::weakly_canonical(std::filesystem::absolute(d, ec), ec).string();
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return dir;
}

}  // namespace

VolumeFileScope::VolumeFileScope(const std::vector<std::string>& dirs, std::uint64_t max_bytes) {
  std::vector<std::string> canon;
  for (const auto& d : dirs) canon.push_back(canonical_dir(d));
  std::lock_guard lock(g_mutex);
  previous_ = std::move(g_dirs);
  previous_max_ = g_max_bytes;
  g_dirs = std::move(canon);
  g_max_bytes = max_bytes;
}

VolumeFileScope::~VolumeFileScope() {
  std::lock_guard lock(g_mutex);
  g_dirs = std::move(previous_);
  g_max_bytes = previous_max_;
}

Status check_volume_bytes(std::uint64_t bytes, const std::string& what) {
  std::lock_guard lock(g_mutex);
  if (g_max_bytes == 0 || bytes <= g_max_bytes) return ok_status();
  const auto mib = [](std::uint64_t b) { return std::to_string((b + (1u << 20) - 1) >> 20) + " MiB"; };
  return make_error("'" + what + "': the volume needs " + mib(bytes) + ", more than this wall allows a node (" +
                    mib(g_max_bytes) + ": limits.max_volume_mb in the wall file, default half the memory)");
}

Status check_volume_file(const std::string& path) {
  std::lock_guard lock(g_mutex);
  if (!g_dirs) return ok_status();
  const auto refused = [&] {
    return make_error("'" + path + "': no readable file of that name inside the wall's data folders");
  };
  std::error_code ec;
  // canonical(): the file must exist, and every link on the way is followed.
  const std::string file = std::filesystem::canonical(path, ec).string();
  if (ec) return refused();
  for (const auto& dir : *g_dirs) {
    if (file.starts_with(dir == "/" ? dir : dir + "/") && ::access(file.c_str(), R_OK) == 0) return ok_status();
  }
  return refused();
}

}  // namespace voltune
