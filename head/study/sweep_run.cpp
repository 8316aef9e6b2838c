#include "head/study/sweep_run.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace voltune::sweep {

Result<std::unique_ptr<WallRun>> WallRun::start(const WallConfig& wall, const WallRunOptions& options,
                                                const std::string& jsonl, WallScene scene,
                                                std::function<void(const std::string&)> log) {
  auto volume = volume_spec_for_wall(wall, scene.volume);  // before any node is asked
  if (!volume) return volume.error();
  scene.volume = *volume;
  std::unique_ptr<WallRun> run(new WallRun());
  run->options_ = options;
  run->log_ = std::move(log);
  auto writer = RecordWriter::open(jsonl);
  if (!writer) return writer.error();
  run->writer_ = std::make_unique<RecordWriter>(std::move(writer).value());
  if (options.local) {
    LocalWallOptions lo;
    lo.log_dir = options.log_dir;
    if (!options.reference_cache.empty()) lo.extra_args = {"--reference-cache", options.reference_cache};
    if (options.insecure) lo.extra_args.push_back("--insecure");
    auto daemons = LocalWall::start(options.wall_path, wall, lo);
    if (!daemons) {
      run->writer_.reset();
      remove_if_empty(jsonl);
      return daemons.error();
    }
    run->local_ = std::move(daemons).value();
    run->log_("started " + std::to_string(wall.nodes.size()) + " display daemons of " + wall.name + " here (logs in " +
              options.log_dir + ")");
  }
  SessionSinks sinks;
  WallRun* self = run.get();
  sinks.record = [self](const MetricRecord& r) {
    if (!self->writer_->append(r)) ++self->write_failures_;
    if (self->measurer_) self->measurer_->on_record(r);
  };
  sinks.log = [self](const std::string& node, const std::string& event) { self->log_(node + ": " + event); };
  auto session = WallSession::open(wall, sinks, {options.insecure});
  if (!session) {  // e.g. another head holds the ports
    run->writer_.reset();
    remove_if_empty(jsonl);
    return session.error();
  }
  run->session_ = std::move(session).value();
  run->measurer_ = std::make_unique<WallMeasurer>(*run->session_, std::move(scene));
  // No state yet: the first measurement publishes the scene, so the frame
  // that waits for the volume to load gets the session's long loading limit.
  if (!run->session_->wait_for_nodes(std::chrono::milliseconds(static_cast<long>(options.join_timeout_s * 1000)))) {
    std::vector<std::string> missing;
    for (const auto& n : run->session_->nodes()) {
      if (!n.live) missing.push_back(n.id);
    }
    return make_error("within " + std::to_string(options.join_timeout_s) + " s, " +
                      never_joined_hint(missing, options.wall_path));
  }
  return run;
}

WallRun::~WallRun() {
  if (session_ && (options_.local || options_.quit_nodes)) {
    session_->command(protocol::CommandKind::Quit);
    session_->pump(std::chrono::milliseconds(100));
  }
}

std::string find_plot_script() {
  if (const char* env = std::getenv("VOLTUNE_PLOT_SCRIPT"); env != nullptr && *env != '\0') return env;
#ifdef VOLTUNE_SOURCE_DIR
  const std::string in_tree = std::string(VOLTUNE_SOURCE_DIR) + "/scripts/plot_sweep.py";
  if (std::filesystem::exists(in_tree)) return in_tree;
#endif
  return "scripts/plot_sweep.py";
}

namespace {
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}
}  // namespace

void run_plot_script(const std::string& dir, const std::string& extra_args) {
  const std::string script = find_plot_script();
  const std::string command = "/usr/bin/python3 " + quoted(script) + " " + quoted(dir) + extra_args;
  const bool have = std::filesystem::exists("/usr/bin/python3") && std::filesystem::exists(script) &&
                    std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
  if (!have) {
    std::printf("plots: not drawn here (needs /usr/bin/python3 with numpy and matplotlib); run: %s\n", command.c_str());
    return;
  }
  std::fflush(stdout);
  if (std::system(command.c_str()) != 0) std::printf("plots: %s failed (the tables are written)\n", command.c_str());
}

}  // namespace voltune::sweep
