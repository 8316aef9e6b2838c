#include "display/daemon_token.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/protocol.hpp"

namespace voltune {

namespace {

std::string errno_text(int err) { return std::strerror(err); }

Result<std::string> read_token(int fd, const std::string& path) {
  struct stat st {};
  if (fstat(fd, &st) != 0) return make_error("token file '" + path + "': " + errno_text(errno));
  if (!S_ISREG(st.st_mode)) return make_error("token file '" + path + "': not a regular file");
  if (st.st_uid != geteuid()) {
    return make_error("token file '" + path + "': owned by uid " + std::to_string(st.st_uid) + ", not by this user (uid " +
                      std::to_string(geteuid()) + ")");
  }
  if ((st.st_mode & 077) != 0) {
    return make_error("token file '" + path + "': others may read or write it (mode " +
                      std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
                      std::to_string(st.st_mode & 7) + "); chmod 600 it or remove it for a new token");
  }
  char buf[protocol::kTokenLength + 2] = {};
  const ssize_t n = ::read(fd, buf, sizeof(buf));
  if (n < 0) return make_error("token file '" + path + "': " + errno_text(errno));
  std::string text(buf, static_cast<std::size_t>(n));
  if (!text.empty() && text.back() == '\n') text.pop_back();
  if (!protocol::is_token(text)) {
    return make_error("token file '" + path + "': does not hold a token (" + std::to_string(protocol::kTokenLength) +
                      " lowercase hex digits); remove it for a new one");
  }
  return text;
}

}  // namespace

Result<std::string> load_or_create_token(const std::string& path) {
  // O_NOFOLLOW: a symlink planted in the token's place is refused, and
  // O_NONBLOCK: a FIFO there cannot hang the open.
  int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd >= 0) {
    auto token = read_token(fd, path);
    ::close(fd);
    return token;
  }
  if (errno == ELOOP) return make_error("token file '" + path + "': is a symbolic link (refused)");
  if (errno != ENOENT) return make_error("token file '" + path + "': " + errno_text(errno));
  const std::string token = protocol::new_token();
  fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return make_error("token file '" + path + "': cannot create it: " + errno_text(errno));
  const std::string line = token + "\n";
  const bool written = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) {
    ::unlink(path.c_str());
    return make_error("token file '" + path + "': cannot write it (disk full?)");
  }
  return token;
}

}  // namespace voltune
