#pragma once
// Which files the volume loaders may open. By default any (the command-line
// tools read the user's own files); while a VolumeFileScope lives, only files
// inside its folders, checked for every file a loader opens: the header and
// each data file it names (an NRRD `data file:`, a MetaImage
// `ElementDataFile`, a raw file's sidecar), with `..` and symbolic links
// resolved. Outside, missing and unreadable get the same words, and nothing
// of a file outside (its existence, its size) is said.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace voltune {

class VolumeFileScope {
 public:
  // `dirs` empty: no file at all (a wall without data_dirs). `max_bytes`:
  // the largest volume a loader may allocate (its voxels decompressed);
  // 0: no limit beyond the loaders' own.
  explicit VolumeFileScope(const std::vector<std::string>& dirs, std::uint64_t max_bytes = 0);
  ~VolumeFileScope();
  VolumeFileScope(const VolumeFileScope&) = delete;
  VolumeFileScope& operator=(const VolumeFileScope&) = delete;

 private:
  std::optional<std::vector<std::string>> previous_;  // restored at the end (scopes nest)
  std::uint64_t previous_max_ = 0;
};

// OK outside any scope; inside one, OK only for a readable file in its folders.
Status check_volume_file(const std::string& path);
// Called by every loader before it allocates a volume of `bytes`: an error
// naming `what`, the size and the limit (the wall's limits.max_volume_mb)
// when a scope's limit is smaller.
Status check_volume_bytes(std::uint64_t bytes, const std::string& what);

}  // namespace voltune
