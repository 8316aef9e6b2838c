#include "common/net/curve.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/regular_file.hpp"

#include <zmq_addon.hpp>

namespace voltune::net {

bool curve_available() { return zmq_has("curve") != 0; }

std::pair<std::string, std::string> generate_keypair() {
  char pub[41] = {}, sec[41] = {};
  if (zmq_curve_keypair(pub, sec) != 0) throw zmq::error_t();
  return {pub, sec};
}

Result<std::string> read_secret_key(const std::string& path) {
  // A regular file (never blocking on a FIFO), this user's, that no one else
  // may read or write (0600 or 0400), and small: a key is 40 characters.
  auto file = open_regular_file(path);
  if (!file) return make_error("CURVE secret key: " + file.error().message);
  struct stat st {};
  if (fstat(fileno(file->get()), &st) != 0) return make_error("cannot read the CURVE secret key '" + path + "'");
  if (st.st_uid != geteuid()) {
    return make_error("CURVE secret key '" + path + "' belongs to uid " + std::to_string(st.st_uid) +
                      ", not to this user (uid " + std::to_string(geteuid()) + ")");
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return make_error("CURVE secret key '" + path + "' has mode " + mode +
                      ": others may read or change it; `chmod 600 " + path + "`");
  }
  if (st.st_size > 4096) {
    return make_error("CURVE secret key '" + path + "' is " + std::to_string(st.st_size) +
                      " bytes; a key file holds 40 characters");
  }
  std::string key(4097, '\0');
  key.resize(std::fread(key.data(), 1, key.size(), file->get()));
  const auto first = key.find_first_not_of(" \t\r\n");
  const auto last = key.find_last_not_of(" \t\r\n");
  key = first == std::string::npos ? "" : key.substr(first, last - first + 1);
  if (!is_z85_key(key)) return make_error("'" + path + "' does not hold a Z85 CURVE secret key (40 characters)");
  return key;
}

Status write_secret_key(const std::string& path, const std::string& secret) {
  // 0600 from the first byte (no window in which others could open it).
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, S_IRUSR | S_IWUSR);
  if (fd < 0) return make_error("cannot write '" + path + "': " + std::strerror(errno));
  fchmod(fd, S_IRUSR | S_IWUSR);
  std::FILE* f = fdopen(fd, "w");
  if (f == nullptr) {
    ::close(fd);
    return make_error("cannot write '" + path + "'");
  }
  const bool ok = std::fprintf(f, "%s\n", secret.c_str()) > 0;
  std::fclose(f);
  if (!ok) return make_error("cannot write '" + path + "'");
  return ok_status();
}

Status make_curve_server(zmq::socket_t& socket, const CurveKeys& head) {
  if (!curve_available()) return make_error("this libzmq has no CURVE support");
  auto secret = read_secret_key(head.secret_file);
  if (!secret) return secret.error();
  socket.set(zmq::sockopt::curve_server, true);
  socket.set(zmq::sockopt::curve_secretkey, *secret);
  socket.set(zmq::sockopt::zap_domain, "voltune");
  return ok_status();
}

Status make_curve_client(zmq::socket_t& socket, const CurveKeys& own, const std::string& server_public) {
  if (!curve_available()) return make_error("this libzmq has no CURVE support");
  auto secret = read_secret_key(own.secret_file);
  if (!secret) return secret.error();
  socket.set(zmq::sockopt::curve_serverkey, server_public);
  socket.set(zmq::sockopt::curve_publickey, own.public_key);
  socket.set(zmq::sockopt::curve_secretkey, *secret);
  return ok_status();
}

ZapHandler::ZapHandler(zmq::context_t& context, std::map<std::string, std::string> allowed)
    : socket_(context, zmq::socket_type::rep), allowed_(std::move(allowed)) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");
  thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
  stop_ = true;
  thread_.join();
}

std::string ZapHandler::last_refusal() const {
  std::lock_guard lock(last_mutex_);
  return last_refusal_;
}

void ZapHandler::serve() {
  while (!stop_) {
    zmq::pollitem_t items[] = {{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 1, std::chrono::milliseconds(50));
    if ((items[0].revents & ZMQ_POLLIN) == 0) continue;
    std::vector<zmq::message_t> request;
    if (!zmq::recv_multipart(socket_, std::back_inserter(request), zmq::recv_flags::dontwait)) continue;
    // RFC 27: version, request id, domain, address, identity, mechanism, credentials...
    std::string status = "400", text = "unknown key", user;
    char z85[41] = {};
    if (request.size() >= 7 && request[5].to_string() == "CURVE" && request[6].size() == 32) {
      zmq_z85_encode(z85, static_cast<const std::uint8_t*>(request[6].data()), 32);
      if (auto it = allowed_.find(z85); it != allowed_.end()) {
        status = "200";
        text = "OK";
        user = it->second;
      }
    }
    if (status != "200") {
      ++refused_;
      const std::string address = request.size() > 3 ? request[3].to_string().substr(0, 64) : "?";
      std::lock_guard lock(last_mutex_);
      last_refusal_ = "from " + address + (z85[0] != '\0' ? " with key " + std::string(z85).substr(0, 8) + "..." :
                                                               std::string(" without a CURVE key"));
    }
    const std::string request_id = request.size() > 1 ? request[1].to_string() : std::string();
    std::vector<zmq::const_buffer> reply = {zmq::str_buffer("1.0"), zmq::buffer(request_id), zmq::buffer(status),
                                            zmq::buffer(text),       zmq::buffer(user),       zmq::str_buffer("")};
    zmq::send_multipart(socket_, reply);
  }
}

}  // namespace voltune::net
