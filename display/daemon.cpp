#include "display/daemon.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <random>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <thread>

#include "common/image_quality.hpp"
#include "common/net/curve.hpp"
#include "common/volume_io.hpp"
#include "display/frame_record.hpp"
#include "common/gpu/presenter.hpp"
#include "common/overlay_raster.hpp"

namespace voltune {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using Clock = std::chrono::steady_clock;

void log_line(const std::string& node, const std::string& text) {
  std::fprintf(stderr, "[voltune-display %s] %s\n", node.c_str(), text.c_str());
  std::fflush(stderr);
}

}  // namespace

DisplayDaemon::DisplayDaemon(const DaemonOptions& options, GpuContext& gpu, Presenter* presenter)
    : options_(options),
      gpu_(gpu),
      presenter_(presenter),
      caster_(std::make_unique<RayCaster>(gpu.device)),
      references_(options.reference_cache),
      node_id_(options.wall.nodes.at(options.node).id),
      view_(tile_view(options.wall, options.node)),
      context_(1),
      events_(context_, zmq::socket_type::sub),
      records_(context_, zmq::socket_type::dealer),
      trace_(std::getenv("VOLTUNE_TRACE") != nullptr) {
  events_.set(zmq::sockopt::linger, 0);
  events_.set(zmq::sockopt::subscribe, std::string(protocol::kTopicAll));
  events_.set(zmq::sockopt::subscribe, node_id_);
  // Records must not be lost: queue while the head is away, and let a few
  // seconds of them drain at exit (run() shortens that when no head is there).
  records_.set(zmq::sockopt::sndhwm, 100000);
  records_.set(zmq::sockopt::linger, 5000);
  // A routing id of our own (random, never starting with 0, which ZeroMQ
  // reserves): the head ties this node's name to it, and it survives a
  // reconnect, so the head keeps knowing who speaks.
  {
    std::random_device rd;
    std::string id(16, '\0');
    for (auto& ch : id) ch = static_cast<char>(1 + rd() % 255);
    records_.set(zmq::sockopt::routing_id, zmq::buffer(id));
  }
  if (const auto& head_keys = options.wall.head.curve) {
    const CurveKeys& own = *options.wall.nodes.at(options.node).curve;
    for (auto* socket : {&events_, &records_}) {
      if (auto s = net::make_curve_client(*socket, own, head_keys->public_key); !s) {
        throw std::runtime_error(s.error().message);
      }
    }
  }
  events_.connect(node_event_connect_endpoint(options.wall, options.node));
  records_.connect(node_record_connect_endpoint(options.wall, options.node));
}

DisplayDaemon::~DisplayDaemon() { gpu_.device.wait_idle(); }

void DisplayDaemon::send(protocol::AnyMessage body) {
  const std::string bytes = protocol::encode({++send_seq_, std::move(body)});
  if (trace_) log_line(node_id_, "send: " + bytes.substr(0, 120));
  records_.send(zmq::buffer(bytes), zmq::send_flags::none);
}

void DisplayDaemon::send_hello() {
  std::vector<std::string> caps = {"counters"};
  const auto& info = gpu_.device.info();
  if (info.timestamp_valid_bits > 0) caps.push_back("timestamps");
  if (info.calibrated_monotonic) caps.push_back("calibrated_timestamps");
  if (presenter_ != nullptr) caps.push_back("window");
  send(protocol::Hello{node_id_, static_cast<std::int64_t>(getpid()), info.name, protocol::kProtocolVersion, caps});
}

void DisplayDaemon::send_heartbeat() {
  send(protocol::Heartbeat{node_id_, head_session_, state_ ? state_->state_seq : 0, last_frame_id_});
}

void DisplayDaemon::send_error(const std::string& message) {
  log_line(node_id_, "error: " + message);
  send(protocol::ErrorReport{node_id_, message.substr(0, 4000)});
}

int DisplayDaemon::run() {
  const int rc = serve();
  // Records still queued go out if a head is listening; with none heard of
  // lately they could only wait for the linger to run out.
  const bool head_near = Clock::now() - last_head_event_ < 4 * std::chrono::milliseconds(options_.wall.timeouts.heartbeat_ms);
  records_.set(zmq::sockopt::linger, head_near ? 2000 : 0);
  return rc;
}

int DisplayDaemon::serve() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto heartbeat = std::chrono::milliseconds(options_.wall.timeouts.heartbeat_ms);
  auto last_sent = Clock::now() - heartbeat;
  log_line(node_id_, "tile " + std::to_string(view_.tile.x) + "," + std::to_string(view_.tile.y) + "," +
                         std::to_string(view_.tile.width) + "," + std::to_string(view_.tile.height) + " of " +
                         std::to_string(view_.wall_width) + "x" + std::to_string(view_.wall_height) + " on " +
                         gpu_.device.info().name);
  while (!quit_ && g_stop == 0) {
    // Until welcomed, hello doubles as the heartbeat (the head may not be up yet).
    if (Clock::now() - last_sent >= heartbeat) {
      if (head_session_.empty()) {
        send_hello();
      } else {
        send_heartbeat();
      }
      last_sent = Clock::now();
    }
    zmq::pollitem_t items[] = {{static_cast<void*>(events_), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, 1, std::chrono::milliseconds(std::max<long>(1, heartbeat.count() / 4)));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // SIGTERM or SIGINT: the loop condition ends it
      throw;
    }
    if ((items[0].revents & ZMQ_POLLIN) != 0) {
      std::vector<zmq::message_t> parts;
      const auto received = zmq::recv_multipart(events_, std::back_inserter(parts), zmq::recv_flags::dontwait);
      if (!received) continue;
      if (parts.size() != 2) {
        status_.malformed++;
        status_.last_error = "events message with " + std::to_string(parts.size()) + " frames, expected 2";
        log_line(node_id_, status_.last_error);
        continue;
      }
      if (!handle_event(parts[0].to_string(), parts[1].to_string())) return 1;
      if (pending_frame_ && state_ && state_->state_seq >= pending_frame_->state_seq) {
        const protocol::Frame frame = *pending_frame_;
        pending_frame_.reset();
        render_frame(frame);
        last_sent = Clock::now();
      }
    }
  }
  log_line(node_id_, quit_ ? "quit" : "stopped by signal");
  return 0;
}

bool DisplayDaemon::handle_event(const std::string& topic, const std::string& bytes) {
  if (trace_) log_line(node_id_, "event on '" + topic + "': " + bytes.substr(0, 120));
  if (!protocol::topic_addresses(topic, node_id_)) return true;  // a longer id sharing our prefix
  auto parsed = protocol::parse_message(bytes, "events socket (topic '" + topic + "')", protocol::Channel::Events);
  if (!parsed) {
    const protocol::ProtocolError& e = parsed.error();
    status_.count(e);
    log_line(node_id_, "rejected: " + e.message);
    if (e.kind == protocol::ProtocolErrorKind::VersionMismatch) {
      send_error(protocol::version_mismatch_text(e.peer_version, "the head", "this daemon"));
      return false;  // a head of another version: nothing we can do
    }
    return true;
  }
  last_head_event_ = Clock::now();
  return std::visit(
      [&](const auto& m) -> bool {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, protocol::Welcome>) {
          if (m.node == node_id_ && m.head_session != head_session_) join_session(m.head_session);
        } else if constexpr (std::is_same_v<T, protocol::State>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          if (!state_ || m.state_seq > state_->state_seq) apply_state(m);
        } else if constexpr (std::is_same_v<T, protocol::Frame>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          if (m.frame_id <= last_frame_id_) return true;  // a re-sent request we already served
          if (state_ && state_->state_seq >= m.state_seq) {
            render_frame(m);
          } else {
            pending_frame_ = m;  // its state is on its way
          }
        } else if constexpr (std::is_same_v<T, protocol::Command>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          switch (m.command) {
            case protocol::CommandKind::Quit: quit_ = true; break;
            case protocol::CommandKind::Clear: references_ = ReferenceCache(options_.reference_cache); break;
            case protocol::CommandKind::CaptureReference: capture_reference(); break;
          }
        } else if constexpr (std::is_same_v<T, protocol::Overlay>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          // Only on this node's own topic: "all" would put one plot on every tile.
          if (topic != node_id_) return true;
          if (!overlay_ || m.revision > overlay_->revision) overlay_ = m;
        } else if constexpr (std::is_same_v<T, protocol::ErrorReport>) {
          // Logged, not obeyed: a version mismatch shows up in our own parser
          // (the head's events carry its version), and anyone can send bytes.
          log_line(node_id_, "the head reports: " + m.message);
        }
        return true;
      },
      parsed->body);
}

bool DisplayDaemon::of_my_session(const std::string& head_session, std::string_view type) {
  if (!head_session_.empty() && head_session == head_session_) return true;
  // Before a welcome, or from another head (an earlier one's last events, or
  // a program holding the head's ports): nothing of it may stick.
  if (foreign_sessions_.size() < 64 && foreign_sessions_.insert(head_session).second) {
    log_line(node_id_, "ignoring '" + std::string(type) + "' of head session '" + head_session.substr(0, 64) +
                           "' (" + (head_session_.empty() ? "not welcomed yet" : "joined '" + head_session_ + "'") +
                           ")");
  }
  return false;
}

void DisplayDaemon::join_session(const std::string& head_session) {
  if (!head_session_.empty()) log_line(node_id_, "a new head session; starting clean");
  head_session_ = head_session;
  // Nothing of the previous head survives: its state (a new head counts
  // state_seq from 1 again), its frame counter and a frame waiting for its
  // state. The loaded volume stays as a cache, checked again on the next state.
  state_.reset();
  overlay_.reset();
  pending_frame_.reset();
  last_frame_id_ = 0;
  foreign_sessions_.clear();
  // A heartbeat naming the session tells the head its events reach us.
  send_heartbeat();
}

namespace {

// A file volume's modification time and size, to notice it changed on disk
// between sessions; nothing for procedural specs.
std::optional<std::pair<std::int64_t, std::uintmax_t>> volume_stamp(const std::string& spec) {
  std::error_code ec;
  const std::filesystem::path path(spec);
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  const auto size = std::filesystem::file_size(path, ec);
  const auto time = std::filesystem::last_write_time(path, ec);
  if (ec) return std::nullopt;
  return std::pair{static_cast<std::int64_t>(time.time_since_epoch().count()), size};
}

}  // namespace

Status DisplayDaemon::load_volume_for(const std::string& spec) {
  // The wall's data folders first: a path outside is refused without
  // looking at it, so the reply does not tell whether it exists.
  if (auto allowed = check_volume_allowed(options_.wall, spec); !allowed) return allowed.error();
  try {
    // A procedural spec never names a file, even if one of that name exists.
    auto volume = is_procedural_spec(spec) ? make_procedural_volume(spec) : load_volume(spec);
    if (!volume) return volume.error();
    if (auto s = caster_->set_volume(*volume); !s) return s.error();
  } catch (const std::exception& e) {  // the loaders return errors; this is the net under them
    return make_error("volume '" + spec + "': " + e.what());
  }
  return ok_status();
}

void DisplayDaemon::apply_state(const protocol::State& state) {
  const bool fresh_session = !state_;
  if (state.volume != loaded_volume_ || (fresh_session && volume_stamp(state.volume) != loaded_stamp_)) {
    const auto start = Clock::now();
    send_heartbeat();  // a long load must not look like silence
    const bool changed_on_disk = state.volume == loaded_volume_;
    loaded_volume_.clear();
    if (changed_on_disk) references_ = ReferenceCache(options_.reference_cache);  // of the old data
    if (auto s = load_volume_for(state.volume); !s) {
      volume_error_ = s.error().message;
      send_error(volume_error_);
    } else {
      volume_error_.clear();
      loaded_volume_ = state.volume;
      loaded_stamp_ = volume_stamp(state.volume);
      log_line(node_id_, "loaded " + state.volume + " in " +
                             std::to_string(std::chrono::duration<double>(Clock::now() - start).count()) + " s");
    }
  }
  if (!state_ || state.transfer_function.to_json() != state_->transfer_function.to_json()) {
    caster_->set_transfer_function(state.transfer_function);
  }
  state_ = state;
}

std::string DisplayDaemon::reference_key() const {
  return ReferenceCache::key_of(*caster_, state_->transfer_function, state_->camera, view_,
                                state_->reference_params);
}

void DisplayDaemon::capture_reference() {
  if (!state_ || !volume_error_.empty() || loaded_volume_.empty()) return;
  auto r = references_.get(*caster_, state_->transfer_function, state_->camera, view_, state_->reference_params,
                           [this](double) { send_heartbeat(); });
  if (!r) send_error("reference: " + r.error().message);
}

void DisplayDaemon::fail_frame(const protocol::Frame& frame, const std::string& why) {
  log_line(node_id_, "cannot render frame " + std::to_string(frame.frame_id) + ": " + why);
  last_frame_id_ = frame.frame_id;  // answered: a re-sent request gets no second answer
  send(protocol::FrameFailed{node_id_, head_session_, frame.frame_id, frame.state_seq, why.substr(0, 4000)});
}

void DisplayDaemon::render_frame(const protocol::Frame& frame) {
  if (!volume_error_.empty() || loaded_volume_.empty()) {
    fail_frame(frame, volume_error_.empty() ? "no volume loaded" : volume_error_);
    return;
  }
  if (state_->state_seq != frame.state_seq) {
    // The head changes its state only between frames; a frame of an older
    // state would be rendered with the wrong scene.
    fail_frame(frame, "asked with state " + std::to_string(frame.state_seq) + ", but state " +
                          std::to_string(state_->state_seq) + " came before it");
    return;
  }
  RenderOptions options;
  options.blend = options_.wall.nodes[options_.node].blend;
  // A refinement pass renders the reference params on one pixel lattice into
  // the tile shown last (common/refinement.hpp); every other frame seeds it.
  const std::optional<protocol::RefinePass> refine = frame.refine;
  const RenderParams& params = refine ? state_->reference_params : state_->params;
  options.seed_refinement = !refine;
  if (refine) options.interleave = RenderOptions::Interleave{refine->stride, refine_offset(refine->stride, refine->pass)};
  // Render on a worker thread and keep heartbeating meanwhile: a frame that
  // takes longer than the head's node_lost_ms must not look like a dead node.
  // Only the worker touches the GPU until it is done; the sockets stay here.
  auto pending = std::async(std::launch::async, [&]() -> Result<FrameResult> {
    if (refine && !caster_->has_refinement_seed(state_->camera, view_)) {
      // Nothing of this view to refine (this daemon joined, or the volume
      // reloaded, since the last frame): the state's frame first, as the seed.
      RenderOptions seed = options;
      seed.interleave.reset();
      seed.seed_refinement = true;
      if (auto r = caster_->render(state_->camera, view_, state_->params, seed); !r) return r.error();
    }
    return caster_->render(state_->camera, view_, params, options);
  });
  const auto heartbeat = std::chrono::milliseconds(options_.wall.timeouts.heartbeat_ms);
  while (pending.wait_for(heartbeat) != std::future_status::ready) send_heartbeat();
  Result<FrameResult> result = make_error("no result");
  try {
    result = pending.get();
  } catch (const std::exception& e) {  // a device error: this frame fails, the head hears why
    fail_frame(frame, std::string("render: ") + e.what());
    return;
  }
  if (!result) {
    fail_frame(frame, result.error().message);
    return;
  }
  // The plot goes over what is shown (after edge blending) and over the tile
  // sent back, never into the image the quality metrics compare.
  const auto overlay_start = Clock::now();
  const bool overlay_shown = overlay_ && overlay_->overlay.visible;
  if (overlay_shown) {
    caster_->edit_shown_image([&](std::uint8_t* rgba, std::uint32_t w, std::uint32_t h) {
      composite_overlay(overlay_->overlay, view_.tile.x, view_.tile.y, rgba, w, h);
    });
  }
  const double overlay_ms = std::chrono::duration<double, std::milli>(Clock::now() - overlay_start).count();
  const auto present_start = Clock::now();
  if (presenter_ != nullptr) {
    presenter_->present(caster_->output_buffer(), caster_->shown_image_offset(), view_.tile.width,
                        view_.tile.height);
  }
  const double present_ms = std::chrono::duration<double, std::milli>(Clock::now() - present_start).count();
  last_frame_id_ = frame.frame_id;
  send(protocol::FrameDone{node_id_, head_session_, frame.frame_id, state_->state_seq,
                           result->timings.frame_ms + present_ms + overlay_ms});

  // After frame_done: the lock need not wait for quality metrics or images.
  const RecordContext context{node_id_, frame.frame_id, state_->volume, state_->transfer_function.name,
                              state_->camera, view_, params};
  MetricRecord record = make_record(*result, gpu_.device.info(), context);
  if (refine) {
    record.refine_pass = refine->pass;
    record.refine_passes = std::uint64_t{refine->stride} * refine->stride;
  }
  record.breakdown.present_ms = present_ms + overlay_ms;  // drawing the plot counts as presenting
  record.frame_ms += present_ms + overlay_ms;
  const std::string key = reference_key();
  if (auto ref = references_.find(key, view_)) {
    const auto q_start = Clock::now();
    if (auto q = compare_images(result->image, ref->image)) {
      set_quality(record, *q);
      record.reference = "cache:" + key;
      record.reference_ms = ref->render_ms;
    }
    record.breakdown.quality_ms = std::chrono::duration<double, std::milli>(Clock::now() - q_start).count();
  }
  send(protocol::Record{node_id_, head_session_, frame.frame_id, record});

  if (frame.want_image != protocol::ImageRequest::None) {
    if (overlay_shown) {  // the tile as the node shows it (the edge blending stays the head's)
      composite_overlay(overlay_->overlay, view_.tile.x, view_.tile.y, result->image.pixels.data(),
                        result->image.width, result->image.height);
    }
    protocol::TileImage image;
    image.node = node_id_;
    image.head_session = head_session_;
    image.frame_id = frame.frame_id;
    if (frame.want_image == protocol::ImageRequest::Full) {
      image.kind = protocol::ImageKind::Full;
      image.encoding = protocol::ImageEncoding::Rgba8Base64;
      image.width = result->image.width;
      image.height = result->image.height;
      image.data = std::move(result->image.pixels);
    } else {
      const double s = static_cast<double>(frame.preview_width) / view_.wall_width;
      const auto w = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(view_.tile.width * s)));
      const auto h = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(view_.tile.height * s)));
      const ImageRGBA8 preview = resized(result->image, w, h);
      image.kind = protocol::ImageKind::Preview;
      image.encoding = protocol::ImageEncoding::PngBase64;
      image.width = w;
      image.height = h;
      image.data = encode_png(preview);
    }
    send(std::move(image));
  }
}

}  // namespace voltune
