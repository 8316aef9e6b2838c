#pragma once
// Which files the volume loaders may open. By default any (the command-line
// tools read the user's own files); while a VolumeFileScope lives, only files
// inside its folders, checked for every file a loader opens: the header and
// each data file it names (an NRRD `data file:`, a MetaImage
// `ElementDataFile`, a raw file's sidecar), with `..` and symbolic links
// resolved. Outside, missing and unreadable get the same words, and nothing
// of a file outside (its existence, its size) is said.
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace voltune {

class VolumeFileScope {
 public:
  // `dirs` empty: no file at all (a wall without data_dirs).
  explicit VolumeFileScope(const std::vector<std::string>& dirs);
  ~VolumeFileScope();
  VolumeFileScope(const VolumeFileScope&) = delete;
  VolumeFileScope& operator=(const VolumeFileScope&) = delete;

 private:
  std::optional<std::vector<std::string>> previous_;  // restored at the end (scopes nest)
};

// OK outside any scope; inside one, OK only for a readable file in its folders.
Status check_volume_file(const std::string& path);

}  // namespace voltune
