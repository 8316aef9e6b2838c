#pragma once
// Files written whole or not at all: the bytes go to a temporary file beside
// the target, every write and the close are checked, then it is renamed over
// the target. A full disk (or any I/O error) leaves the old file (or none),
// never a 0-byte or half file, and the error names the file, the reason and
// the space left on its disk.
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace voltune {

Status write_file_atomically(const std::string& path, std::string_view bytes);

// " (the disk holding DIR has N MiB free)" for an error message; "" when
// statvfs cannot tell.
std::string free_space_note(const std::string& path);

}  // namespace voltune
