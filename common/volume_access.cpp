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

std::string canonical_dir(const std::string& d) {
  std::error_code ec;
  std::string dir = std::filesystem::weakly_canonical(std::filesystem::absolute(d, ec), ec).string();
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return dir;
}

}  // namespace

VolumeFileScope::VolumeFileScope(const std::vector<std::string>& dirs) {
  std::vector<std::string> canon;
  for (const auto& d : dirs) canon.push_back(canonical_dir(d));
  std::lock_guard lock(g_mutex);
  previous_ = std::move(g_dirs);
  g_dirs = std::move(canon);
}

VolumeFileScope::~VolumeFileScope() {
  std::lock_guard lock(g_mutex);
  g_dirs = std::move(previous_);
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
