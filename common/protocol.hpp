#pragma once
// The messages between the head and the display daemons: versioned JSON, one
// struct per message type, strict parsing. Transport-free (the ZeroMQ loops
// live in display/ and head/). Every message, field and range, the sockets,
// the handshake and the frame lock are in docs/protocol.md.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/camera.hpp"
#include "common/metric_record.hpp"
#include "common/plot_overlay.hpp"
#include "common/render_params.hpp"
#include "common/transfer_function.hpp"

namespace voltune::protocol {

// 2: every head event names its head session, the records socket is
// ROUTER/DEALER (the head knows which connection spoke), frame_failed.
// 3: the head answers on the records socket (ack), so a daemon knows its
// records are heard; hello carries the daemon's token; heartbeats say what
// the daemon is busy with (rendering, loading).
inline constexpr int kProtocolVersion = 3;
// Largest encoded message except tile images; checked before parsing.
inline constexpr std::size_t kMaxMessageBytes = 64 * 1024;
// Largest tile_image: a full 2400x4096 RGBA8 tile of the reference wall is
// 52.4 MB in base64.
inline constexpr std::size_t kMaxTileImageBytes = 64 * 1024 * 1024;
inline constexpr std::uint32_t kMaxPreviewWidth = 8192;
inline constexpr std::uint32_t kMaxImageSide = 65536;

// PUB/SUB topic (first frame) addressing every daemon; the others are node ids.
inline constexpr std::string_view kTopicAll = "all";
// ZeroMQ SUB filters by prefix ("left" also receives "left-centre"), so a
// daemon subscribes to "all" and its id and keeps a message only when this
// holds.
bool topic_addresses(std::string_view topic, std::string_view node);

enum class ImageRequest { None, Preview, Full };
enum class ImageKind { Preview, Full };
enum class ImageEncoding { PngBase64, Rgba8Base64 };
enum class CommandKind { CaptureReference, Clear, Quit };

// ---- head -> displays (PUB/SUB) -------------------------------------------

// The whole state, on every change and periodically, so late joiners catch up.
struct State {
  static constexpr std::string_view kType = "state";
  // The head session this state belongs to: a daemon applies only the states
  // of the session it joined (a new head's state_seq counts from 1 again).
  std::string head_session;
  std::uint64_t state_seq = 0;  // increases with every change
  Camera camera;
  RenderParams params;
  TransferFunction transfer_function;
  std::string volume;  // volume spec, as voltune-display render takes it
  RenderParams reference_params;
};

// A refinement pass at rest (issue 15.3): the frame renders the state's
// reference_params on the pixels of one lattice of a stride x stride
// interleave (pass k of stride^2, order in common/refinement.hpp) into the
// tile it showed last; after all passes the tile is the reference image.
struct RefinePass {
  std::uint32_t pass = 0;    // 0 .. stride^2 - 1
  std::uint32_t stride = 1;  // 1 .. kMaxRefineStride
  bool operator==(const RefinePass&) const = default;
};
inline constexpr std::uint32_t kMaxRefineStride = 8;

struct Frame {
  static constexpr std::string_view kType = "frame";
  std::string head_session;
  std::uint64_t frame_id = 1;  // from 1; 0 means "no frame yet" in heartbeats
  std::uint64_t state_seq = 0;  // the state this frame must be rendered with
  ImageRequest want_image = ImageRequest::None;
  std::uint32_t preview_width = 256;  // 1..kMaxPreviewWidth, used when want_image is Preview
  std::optional<RefinePass> refine;   // absent: render the state's params
};

struct Command {
  static constexpr std::string_view kType = "command";
  std::string head_session;
  CommandKind command = CommandKind::Clear;
};

// The plot drawn over the tiles of the nodes it is sent to (on their own
// topics): the whole overlay each time it changes; `revision` increases with
// every change of this head session, so a late or repeated one is dropped.
struct Overlay {
  static constexpr std::string_view kType = "overlay";
  std::string head_session;
  std::uint64_t revision = 0;
  PlotOverlay overlay;
};

struct Welcome {
  static constexpr std::string_view kType = "welcome";
  std::string node;
  std::string head_session;  // changes when the head restarts
};

// ---- displays -> head (PUSH/PULL) -----------------------------------------

// A daemon's token: 32 lowercase hex digits, the same in every hello of one
// daemon. The head holds a node's name for the connection whose hello came
// first in its session; another connection takes it over only with the same
// token (the same daemon on a new connection), never by a claim alone.
inline constexpr std::size_t kTokenLength = 32;
bool is_token(std::string_view text);
std::string new_token();  // from the system's random source

struct Hello {
  static constexpr std::string_view kType = "hello";
  std::string node;
  std::int64_t pid = 0;
  std::string device;  // Vulkan device name
  int protocol = kProtocolVersion;  // must equal the envelope's "v"
  std::vector<std::string> capabilities;
  std::string token;  // is_token()
};

// What a loading daemon tells in its heartbeats (a load may take longer
// than node_lost_ms: the head must see it is busy, not gone).
struct Loading {
  std::optional<double> progress;  // 0..1, or unknown
  double elapsed_ms = 0.0;
  bool operator==(const Loading&) const = default;
};

struct Heartbeat {
  static constexpr std::string_view kType = "heartbeat";
  std::string node;
  // The head session whose welcome this daemon got ("" before any): proves
  // to that head that its events reach the daemon (docs/protocol.md).
  std::string head_session;
  std::uint64_t state_seq = 0;      // last state applied
  std::uint64_t last_frame_id = 0;  // last frame done, 0 = none yet
  std::uint64_t rendering = 0;      // the frame being rendered now, 0 = none
  // The envelope seq of the last message on topic "all" of that session the
  // daemon has handled: a frame request published later than this is still
  // queued behind other work (a reference, a load), not lost.
  std::uint64_t heard_seq = 0;
  std::optional<Loading> loading;   // while a volume loads
};

// ---- head -> one display, on the records socket (ROUTER to DEALER) ----------

// The head's answer to each hello and heartbeat, sent back on the connection
// it came from: the daemon's proof that its records reach the head. `holder`:
// this connection holds the node's name (false: the daemon must say hello).
struct Ack {
  static constexpr std::string_view kType = "ack";
  std::string node;
  std::string head_session;
  bool holder = false;
};

struct Record {
  static constexpr std::string_view kType = "record";
  std::string node;
  std::string head_session;  // the session that asked for the frame
  std::uint64_t frame_id = 0;
  MetricRecord record;  // its node and frame_id equal the message's
};

struct FrameDone {
  static constexpr std::string_view kType = "frame_done";
  std::string node;
  std::string head_session;
  std::uint64_t frame_id = 0;
  std::uint64_t state_seq = 0;
  double frame_ms = 0.0;
};

// The node cannot render a frame it was asked for (no volume, a load error,
// a device error): the head ends the frame for this node with `message`
// instead of waiting.
struct FrameFailed {
  static constexpr std::string_view kType = "frame_failed";
  std::string node;
  std::string head_session;
  std::uint64_t frame_id = 0;
  std::uint64_t state_seq = 0;
  std::string message;
};

struct TileImage {
  static constexpr std::string_view kType = "tile_image";
  std::string node;
  std::string head_session;
  std::uint64_t frame_id = 0;
  ImageKind kind = ImageKind::Preview;
  std::uint32_t width = 0, height = 0;
  ImageEncoding encoding = ImageEncoding::PngBase64;
  // The image bytes (base64 only on the wire): a PNG file, or exactly
  // width * height * 4 bytes of RGBA8, rows top to bottom.
  std::vector<std::uint8_t> data;
};

// ---- both ways --------------------------------------------------------------

// From a daemon: something went wrong there. From the head (on the node's
// topic): why the head refuses the node, e.g. a protocol version mismatch.
struct ErrorReport {
  static constexpr std::string_view kType = "error";
  std::string node;
  std::string message;
};

using AnyMessage = std::variant<State, Frame, Command, Welcome, Hello, Heartbeat, Record, FrameDone,
                                FrameFailed, TileImage, ErrorReport, Overlay, Ack>;

// The envelope: {"v": version, "type": ..., "seq": ..., "body": {...}}.
struct Message {
  std::uint64_t seq = 0;  // per sender and socket, from 1, +1 per message
  AnyMessage body;
};

std::string_view type_of(const AnyMessage& body);
// Whether the head sends this type (events, or an ack on the records socket)
// or the daemons do (records); ErrorReport goes both ways.
bool sent_by_head(const AnyMessage& body);
bool sent_by_display(const AnyMessage& body);

nlohmann::json to_json(const AnyMessage& body);  // the body object alone
nlohmann::json to_json(const Message& message);  // the envelope
// Compact JSON text; invalid UTF-8 in strings is replaced, never thrown on.
// Encoding does not validate: a receiver rejects what is out of range.
std::string encode(const Message& message);

// ---- parsing ----------------------------------------------------------------

enum class ProtocolErrorKind { Malformed, Oversized, UnknownType, VersionMismatch };
std::string_view to_string(ProtocolErrorKind kind);

struct ProtocolError {
  ProtocolErrorKind kind = ProtocolErrorKind::Malformed;
  std::string message;   // names the origin, the type and the field
  std::string type;      // the message type, when it could be read
  std::string node;      // body.node, when it could be read (to count against that node)
  int peer_version = 0;  // VersionMismatch: the version the sender speaks
};

// Which socket and direction the bytes came from: a type that does not
// travel there is UnknownType. Events: head to displays (PUB/SUB); Records:
// displays to head; Replies: the head's answers on the records socket (what
// a daemon's DEALER receives). Events and Replies cap the size at
// kMaxMessageBytes before parsing.
enum class Channel { Events, Records, Replies, Any };

class [[nodiscard]] ParseResult {
 public:
  ParseResult(Message message) : state_(std::move(message)) {}  // NOLINT: implicit on purpose
  ParseResult(ProtocolError error) : state_(std::move(error)) {}  // NOLINT
  bool ok() const { return std::holds_alternative<Message>(state_); }
  explicit operator bool() const { return ok(); }
  Message& value() & { assert(ok()); return std::get<Message>(state_); }
  const Message& value() const& { assert(ok()); return std::get<Message>(state_); }
  Message& operator*() & { return value(); }
  const Message& operator*() const& { return value(); }
  Message* operator->() { return &value(); }
  const Message* operator->() const { return &value(); }
  const ProtocolError& error() const { assert(!ok()); return std::get<ProtocolError>(state_); }

 private:
  std::variant<Message, ProtocolError> state_;
};

// Strict: oversized input (before parsing; then per type), not JSON, nesting
// deeper than 32, not an object, a missing/mistyped/unknown envelope key, a
// different "v" (VersionMismatch, checked before the type and body), an
// unknown type or one that does not travel on `channel`, a missing, mistyped,
// unknown or out-of-range body field: each an error naming `origin`, the type
// and the field. Never throws, whatever the bytes.
ParseResult parse_message(std::string_view bytes, const std::string& origin, Channel channel = Channel::Any);

// What a receiver keeps per peer: rejected messages by kind and the last
// reason, shown in the node's status.
// Besides what the parser rejects, the head refuses well-formed messages
// that cannot be true: `foreign` names this node but came from another
// connection (or CURVE key) than the one that holds its name; `unasked`
// concerns a frame the head did not ask of this node, repeats one already
// taken, or does not match what was asked (scene, tile, sizes).
struct NodeStatus {
  std::uint64_t malformed = 0, oversized = 0, unknown_type = 0, version_mismatch = 0;
  std::uint64_t foreign = 0, unasked = 0;
  std::string last_error;
  void count(const ProtocolError& error);
  void count_foreign(std::string why);
  void count_unasked(std::string why);
  std::uint64_t rejected() const {
    return malformed + oversized + unknown_type + version_mismatch + foreign + unasked;
  }
  nlohmann::json to_json() const;
};

// Whether a daemon takes `camera` in a state: finite, forward and up unit and
// orthogonal (1e-6), fovy in [0.5, 179]. The error names the field.
Status check_camera(const Camera& camera);

// "protocol version 2 from node 'left', this head speaks 1": what the head
// answers a mismatched hello with (an ErrorReport on the node's topic).
std::string version_mismatch_text(int peer_version, std::string_view peer, std::string_view self);

}  // namespace voltune::protocol
