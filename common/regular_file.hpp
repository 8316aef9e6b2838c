#pragma once
// Opening a file that must be a regular file, without ever blocking: a FIFO
// named where a volume or a JSON file is expected would hang a plain open
// until someone writes to it. The file is opened non-blocking, checked with
// fstat on the open descriptor (no window to swap it), then read normally.
#include <cstdio>
#include <memory>
#include <string>

#include "common/result.hpp"

namespace voltune {

struct StdioCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using StdioFile = std::unique_ptr<std::FILE, StdioCloser>;

// The opened file for binary reading; errors: "cannot open 'PATH': <strerror>",
// "cannot read 'PATH': is a directory", "... is a FIFO (named pipe), not a
// file", "... is a device, not a file", "... is a socket, not a file".
Result<StdioFile> open_regular_file(const std::string& path);

}  // namespace voltune
