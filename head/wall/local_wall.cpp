#include "head/wall/local_wall.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <thread>

namespace voltune {

std::string find_display_binary() {
  if (const char* env = std::getenv("VOLTUNE_DISPLAY"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const auto& candidate : {self.parent_path() / "voltune-display",
                                  self.parent_path().parent_path() / "display" / "voltune-display"}) {
      if (std::filesystem::exists(candidate)) return candidate.string();
    }
  }
  return "voltune-display";  // from PATH
}

std::string never_joined_hint(const std::vector<std::string>& nodes, const std::string& wall_path) {
  std::string list;
  for (const auto& n : nodes) list += (list.empty() ? "" : ", ") + n;
  return "node(s) " + list + " never joined: start the wall's daemons with `scripts/launch-wall.sh " +
         (wall_path.empty() ? std::string("WALL.json") : wall_path) +
         " start` (see their logs under out/wall-logs/), or pass --local to start them on this machine";
}

std::string find_config(const std::string& name) {
  if (const char* env = std::getenv("VOLTUNE_CONFIG_DIR"); env != nullptr && *env != '\0') {
    return (std::filesystem::path(env) / name).string();
  }
  const std::filesystem::path source_configs = std::filesystem::path(VOLTUNE_SOURCE_DIR) / "configs" / name;
  if (std::filesystem::exists(source_configs)) return source_configs.string();
  return (std::filesystem::path("configs") / name).string();
}

Result<std::unique_ptr<LocalWall>> LocalWall::start(const std::string& wall_path, const WallConfig& wall,
                                                    const LocalWallOptions& options) {
  auto w = std::unique_ptr<LocalWall>(new LocalWall());
  w->wall_path_ = wall_path;
  w->options_ = options;
  if (w->options_.display_binary.empty()) w->options_.display_binary = find_display_binary();
  std::error_code ec;
  std::filesystem::create_directories(options.log_dir, ec);
  for (const auto& n : wall.nodes) w->node_ids_.push_back(n.id);
  w->pids_.assign(wall.nodes.size(), -1);
  for (std::size_t i = 0; i < wall.nodes.size(); ++i) {
    if (auto s = w->spawn(i); !s) return s.error();
  }
  return w;
}

Status LocalWall::spawn(std::size_t i) {
  const std::string log = log_of(i);
  // The token file keeps a restarted daemon the same node to this head;
  // --exit-with ends the daemons with this process, however it ends.
  std::vector<std::string> args = {options_.display_binary, "serve", "--wall", wall_path_, "--node", node_ids_[i],
                                   "--token-file", options_.log_dir + "/" + node_ids_[i] + ".token",
                                   "--exit-with", std::to_string(getpid())};
  args.insert(args.end(), options_.extra_args.begin(), options_.extra_args.end());
  const pid_t pid = fork();
  if (pid < 0) return make_error(std::string("cannot start a display daemon: ") + std::strerror(errno));
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  pids_[i] = pid;
  return ok_status();
}

std::size_t LocalWall::running() const {
  std::size_t n = 0;
  for (pid_t pid : pids_) {
    if (pid <= 0) continue;
    siginfo_t info{};
    // WNOWAIT: the exit status stays for reap_exited().
    if (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0) ++n;
  }
  return n;
}

std::string LocalWall::log_of(std::size_t i) const { return options_.log_dir + "/" + node_ids_[i] + ".log"; }

std::vector<DaemonExit> LocalWall::reap_exited(std::size_t tail_lines) {
  std::vector<DaemonExit> ended;
  for (std::size_t i = 0; i < pids_.size(); ++i) {
    int status = 0;
    if (pids_[i] <= 0 || waitpid(pids_[i], &status, WNOHANG) != pids_[i]) continue;
    DaemonExit e{node_ids_[i], pids_[i], "", log_of(i), {}};
    if (WIFEXITED(status)) {
      e.how = "exited with code " + std::to_string(WEXITSTATUS(status));
    } else if (WIFSIGNALED(status)) {
      e.how = "killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
    } else {
      e.how = "ended (wait status " + std::to_string(status) + ")";
    }
    std::ifstream log(e.log_path);
    std::deque<std::string> last;
    for (std::string line; std::getline(log, line);) {
      last.push_back(line.substr(0, 300));
      if (last.size() > tail_lines) last.pop_front();
    }
    e.log_tail.assign(last.begin(), last.end());
    pids_[i] = -1;
    ended.push_back(std::move(e));
  }
  return ended;
}

void LocalWall::kill_node(std::size_t i) {
  if (pids_[i] <= 0) return;
  ::kill(pids_[i], SIGKILL);
  waitpid(pids_[i], nullptr, 0);
  pids_[i] = -1;
}

Status LocalWall::restart_node(std::size_t i) {
  if (pids_[i] > 0) kill_node(i);
  return spawn(i);
}

LocalWall::~LocalWall() {
  for (pid_t pid : pids_) {
    if (pid > 0) ::kill(pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (pid_t& pid : pids_) {
    if (pid <= 0) continue;
    while (waitpid(pid, nullptr, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid = -1;
  }
}

}  // namespace voltune
