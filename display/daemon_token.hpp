#pragma once
// The token a daemon proves itself with (protocol::Hello::token). Kept in a
// file, a daemon restarted by its operator is the same daemon to a head that
// outlived it; only the user who owns the file can read it.
#include <string>

#include "common/result.hpp"

namespace voltune {

// The token in `path`, or a new one written there (mode 0600) when the file
// does not exist. Refused: a file that is not a regular file of this user
// (symlinks included), one that others may read or write (mode beyond 0600),
// one longer than a token, or one that holds anything but 32 hex digits and
// an optional newline. The error names the file and the fix.
Result<std::string> load_or_create_token(const std::string& path);

}  // namespace voltune
