#include "common/protocol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <type_traits>

#include <glm/geometric.hpp>

#include "common/base64.hpp"
#include "common/strict_json.hpp"
#include "common/wall_config.hpp"

namespace voltune::protocol {

using nlohmann::json;

namespace {

constexpr std::uint64_t kU64Max = std::numeric_limits<std::uint64_t>::max();
constexpr double kHuge = std::numeric_limits<double>::max();
constexpr int kMaxDepth = 32;
constexpr std::size_t kMaxText = 4096;
constexpr std::size_t kMaxSession = 128;
constexpr std::array<std::uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

// ---- enum names -----------------------------------------------------------

template <class E, std::size_t N>
using Names = std::array<std::pair<E, std::string_view>, N>;

constexpr Names<ImageRequest, 3> kImageRequests{{{ImageRequest::None, "none"},
                                                 {ImageRequest::Preview, "preview"},
                                                 {ImageRequest::Full, "full"}}};
constexpr Names<ImageKind, 2> kImageKinds{{{ImageKind::Preview, "preview"}, {ImageKind::Full, "full"}}};
constexpr Names<ImageEncoding, 2> kEncodings{{{ImageEncoding::PngBase64, "png-base64"},
                                              {ImageEncoding::Rgba8Base64, "rgba8-base64"}}};
constexpr Names<CommandKind, 3> kCommands{{{CommandKind::CaptureReference, "capture_reference"},
                                           {CommandKind::Clear, "clear"},
                                           {CommandKind::Quit, "quit"}}};

template <class E, std::size_t N>
std::string name_of(const Names<E, N>& names, E e) {
  for (const auto& [value, name] : names) {
    if (value == e) return std::string(name);
  }
  assert(false);
  return {};
}

// Reads a string field that must be one of `names`.
template <class E, std::size_t N>
E read_enum(JsonReader& r, std::string_view key, const Names<E, N>& names) {
  const std::string text = r.string(key, 0, 64);
  if (!r.ok()) return names[0].first;
  std::string list;
  for (const auto& [value, name] : names) {
    if (name == text) return value;
    list += (list.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  }
  r.fail(r.path(key), "'" + text + "' is not one of " + list);
  return names[0].first;
}

// ---- shared body pieces ---------------------------------------------------

glm::dvec3 read_vec3(JsonReader& r, std::string_view key, double lo, double hi) {
  const json* a = r.value(key, json::value_t::array);
  if (a && a->size() != 3) r.fail(r.path(key), "must be an array of 3 numbers");
  glm::dvec3 v{0.0};
  for (glm::length_t k = 0; a && r.ok() && k < 3; ++k) {
    v[k] = r.number_at((*a)[static_cast<std::size_t>(k)], r.path(key) + "[" + std::to_string(k) + "]", lo, hi);
  }
  return v;
}

std::string read_node(JsonReader& r) {
  std::string id = r.string("node", 1, 64);
  if (r.ok() && !is_valid_node_id(id)) r.fail(r.path("node"), "'" + id + "' is not a node id");
  return id;
}

// The Camera::to_json() form: an orthonormal view basis, so the daemons
// render exactly the head's camera (no look-at recomputation).
Camera read_camera(JsonReader r) {
  Camera c;
  c.eye = read_vec3(r, "eye", -kHuge, kHuge);
  c.forward = read_vec3(r, "forward", -2.0, 2.0);  // unit, checked below
  c.up = read_vec3(r, "up", -2.0, 2.0);
  c.fovy_deg = r.number("fovy", 0.5, 179.0);
  if (!r.ok()) return c;
  constexpr double kTol = 1e-6;
  if (std::abs(glm::length(c.forward) - 1.0) > kTol) r.fail(r.path("forward"), "must be a unit vector");
  else if (std::abs(glm::length(c.up) - 1.0) > kTol) r.fail(r.path("up"), "must be a unit vector");
  else if (std::abs(glm::dot(c.forward, c.up)) > kTol) r.fail(r.path("up"), "must be orthogonal to forward");
  return c;
}

constexpr std::string_view kCameraKeys[] = {"eye", "forward", "up", "fovy"};

// ---- bodies: to_json and read ---------------------------------------------

json body_json(const State& m) {
  return {{"head_session", m.head_session},
          {"state_seq", m.state_seq},
          {"camera", m.camera.to_json()},
          {"params", m.params.to_json()},
          {"transfer_function", m.transfer_function.to_json()},
          {"volume", m.volume},
          {"reference_params", m.reference_params.to_json()}};
}
json body_json(const Frame& m) {
  json j = {{"head_session", m.head_session},
          {"frame_id", m.frame_id},
          {"state_seq", m.state_seq},
          {"want_image", name_of(kImageRequests, m.want_image)},
          {"preview_width", m.preview_width}};
  if (m.refine) j["refine"] = {{"pass", m.refine->pass}, {"stride", m.refine->stride}};
  return j;
}
json body_json(const Command& m) {
  return {{"head_session", m.head_session}, {"command", name_of(kCommands, m.command)}};
}
json body_json(const Welcome& m) { return {{"node", m.node}, {"head_session", m.head_session}}; }
json body_json(const Hello& m) {
  return {{"node", m.node}, {"pid", m.pid}, {"device", m.device}, {"protocol", m.protocol},
          {"capabilities", m.capabilities}, {"token", m.token}};
}
json body_json(const Heartbeat& m) {
  json j = {{"node", m.node}, {"head_session", m.head_session}, {"state_seq", m.state_seq},
            {"last_frame_id", m.last_frame_id}, {"rendering", m.rendering}, {"heard_seq", m.heard_seq}};
  if (m.loading) {
    j["loading"] = {{"progress", m.loading->progress ? json(*m.loading->progress) : json(nullptr)},
                    {"elapsed_ms", m.loading->elapsed_ms}};
  }
  return j;
}
json body_json(const Ack& m) {
  return {{"node", m.node}, {"head_session", m.head_session}, {"holder", m.holder}};
}
json body_json(const Record& m) {
  return {{"node", m.node}, {"head_session", m.head_session}, {"frame_id", m.frame_id},
          {"record", voltune::to_json(m.record)}};
}
json body_json(const FrameDone& m) {
  return {{"node", m.node}, {"head_session", m.head_session}, {"frame_id", m.frame_id},
          {"state_seq", m.state_seq}, {"frame_ms", m.frame_ms}};
}
json body_json(const FrameFailed& m) {
  return {{"node", m.node}, {"head_session", m.head_session}, {"frame_id", m.frame_id},
          {"state_seq", m.state_seq}, {"message", m.message}};
}
json body_json(const TileImage& m) {
  return {{"node", m.node},
          {"head_session", m.head_session},
          {"frame_id", m.frame_id},
          {"kind", name_of(kImageKinds, m.kind)},
          {"width", m.width},
          {"height", m.height},
          {"encoding", name_of(kEncodings, m.encoding)},
          {"data", base64_encode(m.data)}};
}
json body_json(const ErrorReport& m) { return {{"node", m.node}, {"message", m.message}}; }
json body_json(const Overlay& m) {
  const PlotOverlay& o = m.overlay;
  json texts = json::array();
  for (const OverlayText& t : o.texts) {
    texts.push_back({{"text", t.text}, {"at", t.at}, {"rgba", t.rgba}, {"scale", t.scale}});
  }
  return {{"head_session", m.head_session}, {"revision", m.revision}, {"visible", o.visible},
          {"rect", {o.x, o.y, o.width, o.height}}, {"opacity", o.opacity}, {"background", o.background},
          {"lines", base64_encode(encode_overlay_lines(o.lines))}, {"texts", std::move(texts)}};
}

// Each reader gets the "body" object reader (keys checked by the caller's
// table) and the envelope's "v".
// A head session id: what Welcome hands out and every later message names.
std::string read_session(JsonReader& b) { return b.string("head_session", 1, kMaxSession); }

State read_state(JsonReader& b, int) {
  State m;
  m.head_session = read_session(b);
  m.state_seq = b.uint("state_seq", 0, kU64Max);
  m.camera = read_camera(b.object("camera", kCameraKeys));
  read_params(b, "params", m.params, ParamsForm::Full);
  JsonReader tf = b.object("transfer_function", {"name", "points"});
  if (tf.has("name")) (void)tf.string("name", 0, 256);  // the TF reader assumes a string
  (void)tf.value("points", json::value_t::array);
  if (b.ok()) {
    const std::string at = b.path("transfer_function");
    auto parsed = transfer_function_from_json(*b.value("transfer_function", json::value_t::object), at);
    if (parsed) m.transfer_function = std::move(*parsed);
    else b.fail("", parsed.error().message);
  }
  m.volume = b.string("volume", 1, kMaxText);
  read_params(b, "reference_params", m.reference_params, ParamsForm::Full);
  return m;
}

Frame read_frame(JsonReader& b, int) {
  Frame m;
  m.head_session = read_session(b);
  m.frame_id = b.uint("frame_id", 1, kU64Max);
  m.state_seq = b.uint("state_seq", 0, kU64Max);
  m.want_image = read_enum(b, "want_image", kImageRequests);
  m.preview_width = static_cast<std::uint32_t>(b.uint("preview_width", 1, kMaxPreviewWidth));
  if (b.has("refine")) {
    JsonReader r = b.object("refine", {"pass", "stride"});
    RefinePass pass;
    pass.stride = static_cast<std::uint32_t>(r.uint("stride", 1, kMaxRefineStride));
    pass.pass = static_cast<std::uint32_t>(r.uint("pass", 0, std::uint64_t{pass.stride} * pass.stride - 1));
    if (b.ok()) m.refine = pass;
  }
  return m;
}

Command read_command(JsonReader& b, int) {
  Command m;
  m.head_session = read_session(b);
  m.command = read_enum(b, "command", kCommands);
  return m;
}

Welcome read_welcome(JsonReader& b, int) {
  Welcome m;
  m.node = read_node(b);
  m.head_session = read_session(b);
  return m;
}

Hello read_hello(JsonReader& b, int version) {
  Hello m;
  m.node = read_node(b);
  m.pid = b.integer("pid", 1, std::numeric_limits<std::int32_t>::max());
  m.device = b.string("device", 1, 256);
  m.protocol = static_cast<int>(b.integer("protocol", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  if (b.ok() && m.protocol != version) {
    b.fail(b.path("protocol"), std::to_string(m.protocol) + " differs from the envelope's \"v\" " + std::to_string(version));
  }
  const json* caps = b.value("capabilities", json::value_t::array);
  if (caps && caps->size() > 64) b.fail(b.path("capabilities"), "more than 64 entries");
  for (std::size_t i = 0; caps && b.ok() && i < caps->size(); ++i) {
    const json& c = (*caps)[i];
    if (!c.is_string() || c.get_ref<const std::string&>().empty() || c.get_ref<const std::string&>().size() > 64) {
      b.fail(b.path("capabilities") + "[" + std::to_string(i) + "]", "must be a string of 1..64 bytes");
    } else {
      m.capabilities.push_back(c.get<std::string>());
    }
  }
  m.token = b.string("token", kTokenLength, kTokenLength);
  if (b.ok() && !is_token(m.token)) b.fail(b.path("token"), "must be " + std::to_string(kTokenLength) + " lowercase hex digits");
  return m;
}

Heartbeat read_heartbeat(JsonReader& b, int) {
  Heartbeat m;
  m.node = read_node(b);
  m.head_session = b.string("head_session", 0, kMaxSession);  // "" before any welcome
  m.state_seq = b.uint("state_seq", 0, kU64Max);
  m.last_frame_id = b.uint("last_frame_id", 0, kU64Max);
  m.rendering = b.uint("rendering", 0, kU64Max);
  m.heard_seq = b.uint("heard_seq", 0, kU64Max);
  if (b.has("loading")) {
    JsonReader l = b.object("loading", {"progress", "elapsed_ms"});
    Loading loading;
    const json* p = l.any("progress");
    if (p != nullptr && !p->is_null()) loading.progress = l.number("progress", 0.0, 1.0);
    loading.elapsed_ms = l.number("elapsed_ms", 0.0, 1e12);
    if (b.ok()) m.loading = loading;
  }
  return m;
}

Ack read_ack(JsonReader& b, int) {
  Ack m;
  m.node = read_node(b);
  m.head_session = read_session(b);
  m.holder = b.boolean("holder");
  return m;
}

Record read_record(JsonReader& b, int) {
  Record m;
  m.node = read_node(b);
  m.head_session = read_session(b);
  m.frame_id = b.uint("frame_id", 1, kU64Max);
  const json* rec = b.value("record", json::value_t::object);
  if (!rec || !b.ok()) return m;
  auto parsed = metric_record_from_json(*rec, b.path("record"));
  if (!parsed) {
    b.fail("", parsed.error().message);
  } else if (parsed->node != m.node) {
    b.fail(b.path("record.node"), "'" + parsed->node + "' differs from body.node '" + m.node + "'");
  } else if (parsed->frame_id != m.frame_id) {
    b.fail(b.path("record.frame_id"), std::to_string(parsed->frame_id) + " differs from body.frame_id " +
                                          std::to_string(m.frame_id));
  } else if (auto s = check_wire_ranges(*parsed); !s) {
    b.fail(b.path("record"), s.error().message);
  } else {
    m.record = std::move(*parsed);
  }
  return m;
}

FrameDone read_frame_done(JsonReader& b, int) {
  FrameDone m;
  m.node = read_node(b);
  m.head_session = read_session(b);
  m.frame_id = b.uint("frame_id", 1, kU64Max);
  m.state_seq = b.uint("state_seq", 0, kU64Max);
  m.frame_ms = b.number("frame_ms", 0.0, 1e9);
  return m;
}

FrameFailed read_frame_failed(JsonReader& b, int) {
  FrameFailed m;
  m.node = read_node(b);
  m.head_session = read_session(b);
  m.frame_id = b.uint("frame_id", 1, kU64Max);
  m.state_seq = b.uint("state_seq", 0, kU64Max);
  m.message = b.string("message", 1, kMaxText);
  return m;
}

TileImage read_tile_image(JsonReader& b, int) {
  TileImage m;
  m.node = read_node(b);
  m.head_session = read_session(b);
  m.frame_id = b.uint("frame_id", 1, kU64Max);
  m.kind = read_enum(b, "kind", kImageKinds);
  const std::uint64_t max_width = m.kind == ImageKind::Preview ? kMaxPreviewWidth : kMaxImageSide;
  m.width = static_cast<std::uint32_t>(b.uint("width", 1, max_width));
  m.height = static_cast<std::uint32_t>(b.uint("height", 1, kMaxImageSide));
  m.encoding = read_enum(b, "encoding", kEncodings);
  const json* data = b.value("data", json::value_t::string);
  if (!data || !b.ok()) return m;
  const auto& text = data->get_ref<const std::string&>();
  const auto size = base64_decoded_size(text);
  const std::uint64_t rgba_size = std::uint64_t{m.width} * m.height * 4;
  if (size && m.encoding == ImageEncoding::Rgba8Base64 && *size != rgba_size) {
    b.fail(b.path("data"), "decodes to " + std::to_string(*size) + " bytes, " + std::to_string(m.width) + "x" +
                               std::to_string(m.height) + " RGBA8 is " + std::to_string(rgba_size));
    return m;
  }
  auto bytes = base64_decode(text, b.path("data"));
  if (!bytes) {
    b.fail("", bytes.error().message);
    return m;
  }
  if (m.encoding == ImageEncoding::PngBase64 &&
      (bytes->size() < kPngSignature.size() ||
       std::memcmp(bytes->data(), kPngSignature.data(), kPngSignature.size()) != 0)) {
    b.fail(b.path("data"), "is not a PNG file (no PNG signature)");
    return m;
  }
  m.data = std::move(*bytes);
  return m;
}

Rgba8 read_rgba8(JsonReader& r, const nlohmann::json& v, const std::string& at) {
  Rgba8 c{};
  if (!v.is_array() || v.size() != 4) {
    r.fail(at, "must be [r, g, b, a], 4 integers 0..255");
    return c;
  }
  for (std::size_t k = 0; k < 4; ++k) c[k] = static_cast<std::uint8_t>(r.uint_at(v[k], at + "[" + std::to_string(k) + "]", 0, 255));
  return c;
}

Overlay read_overlay(JsonReader& b, int) {
  Overlay m;
  m.head_session = read_session(b);
  m.revision = b.uint("revision", 1, kU64Max);
  PlotOverlay& o = m.overlay;
  o.visible = b.boolean("visible");
  if (const json* rect = b.value("rect", json::value_t::array)) {
    const std::string at = b.path("rect");
    if (rect->size() != 4) {
      b.fail(at, "must be [x, y, width, height] in wall pixels");
    } else {
      o.x = static_cast<std::int32_t>(b.integer_at((*rect)[0], at + "[0]", -(1 << 20), 1 << 20));
      o.y = static_cast<std::int32_t>(b.integer_at((*rect)[1], at + "[1]", -(1 << 20), 1 << 20));
      o.width = static_cast<std::uint32_t>(b.uint_at((*rect)[2], at + "[2]", 0, kMaxImageSide));
      o.height = static_cast<std::uint32_t>(b.uint_at((*rect)[3], at + "[3]", 0, kMaxImageSide));
    }
  }
  o.opacity = b.number("opacity", 0.0, 1.0);
  if (const json* bg = b.value("background", json::value_t::array)) o.background = read_rgba8(b, *bg, b.path("background"));
  const std::string lines_text = b.string("lines", 0, kMaxMessageBytes);
  if (b.ok()) {
    auto bytes = base64_decode(lines_text, b.path("lines"));
    if (!bytes) {
      b.fail("", bytes.error().message);
    } else if (auto lines = decode_overlay_lines(*bytes, b.path("lines")); !lines) {
      b.fail("", lines.error().message);
    } else {
      o.lines = std::move(*lines);
    }
  }
  if (const json* texts = b.value("texts", json::value_t::array)) {
    if (texts->size() > kMaxOverlayTexts) b.fail(b.path("texts"), "more than " + std::to_string(kMaxOverlayTexts) + " texts");
    for (std::size_t i = 0; i < texts->size() && b.ok() && i < kMaxOverlayTexts; ++i) {
      JsonReader t = b.nested((*texts)[i], b.path("texts") + "[" + std::to_string(i) + "]", {"text", "at", "rgba", "scale"});
      OverlayText x;
      x.text = t.string("text", 0, kMaxOverlayText);
      if (const json* at = t.value("at", json::value_t::array)) {
        if (at->size() != 2) t.fail(t.path("at"), "must be [x, y] in 1/65535 of the rectangle");
        else for (std::size_t k = 0; k < 2; ++k) x.at[k] = static_cast<std::uint16_t>(t.uint_at((*at)[k], t.path("at"), 0, 65535));
      }
      if (const json* c = t.value("rgba", json::value_t::array)) x.rgba = read_rgba8(t, *c, t.path("rgba"));
      x.scale = static_cast<std::uint8_t>(t.uint("scale", 1, 8));
      o.texts.push_back(std::move(x));
    }
  }
  if (b.ok()) {
    if (Status s = validate_overlay(o, "overlay"); !s) b.fail("", s.error().message);
  }
  return m;
}

ErrorReport read_error(JsonReader& b, int) {
  ErrorReport m;
  m.node = read_node(b);
  m.message = b.string("message", 1, kMaxText);
  return m;
}

// ---- the type table ---------------------------------------------------------

constexpr std::string_view kStateKeys[] = {"head_session", "state_seq", "camera", "params", "transfer_function", "volume",
                                           "reference_params"};
constexpr std::string_view kFrameKeys[] = {"head_session", "frame_id", "state_seq", "want_image", "preview_width",
                                           "refine"};
constexpr std::string_view kCommandKeys[] = {"head_session", "command"};
constexpr std::string_view kWelcomeKeys[] = {"node", "head_session"};
constexpr std::string_view kHelloKeys[] = {"node", "pid", "device", "protocol", "capabilities", "token"};
constexpr std::string_view kHeartbeatKeys[] = {"node", "head_session", "state_seq", "last_frame_id", "rendering",
                                               "heard_seq", "loading"};
constexpr std::string_view kAckKeys[] = {"node", "head_session", "holder"};
constexpr std::string_view kRecordKeys[] = {"node", "head_session", "frame_id", "record"};
constexpr std::string_view kFrameDoneKeys[] = {"node", "head_session", "frame_id", "state_seq", "frame_ms"};
constexpr std::string_view kFrameFailedKeys[] = {"node", "head_session", "frame_id", "state_seq", "message"};
constexpr std::string_view kTileImageKeys[] = {"node", "head_session", "frame_id", "kind", "width", "height", "encoding", "data"};
constexpr std::string_view kErrorKeys[] = {"node", "message"};
constexpr std::string_view kOverlayKeys[] = {"head_session", "revision", "visible", "rect", "opacity",
                                             "background", "lines", "texts"};

// Where a type travels: head to displays on events, displays to head on
// records, or head to one display on records (replies).
struct TypeInfo {
  std::string_view type;
  bool on_events, on_records, on_replies;
  JsonReader::Keys keys;
  AnyMessage (*read)(JsonReader&, int);
};

template <class T, T (*F)(JsonReader&, int)>
AnyMessage read_any(JsonReader& b, int v) {
  return F(b, v);
}

const std::array<TypeInfo, std::variant_size_v<AnyMessage>>& types() {
  static const std::array<TypeInfo, std::variant_size_v<AnyMessage>> table{{
      {State::kType, true, false, false, kStateKeys, read_any<State, read_state>},
      {Frame::kType, true, false, false, kFrameKeys, read_any<Frame, read_frame>},
      {Command::kType, true, false, false, kCommandKeys, read_any<Command, read_command>},
      {Welcome::kType, true, false, false, kWelcomeKeys, read_any<Welcome, read_welcome>},
      {Hello::kType, false, true, false, kHelloKeys, read_any<Hello, read_hello>},
      {Heartbeat::kType, false, true, false, kHeartbeatKeys, read_any<Heartbeat, read_heartbeat>},
      {Record::kType, false, true, false, kRecordKeys, read_any<Record, read_record>},
      {FrameDone::kType, false, true, false, kFrameDoneKeys, read_any<FrameDone, read_frame_done>},
      {FrameFailed::kType, false, true, false, kFrameFailedKeys, read_any<FrameFailed, read_frame_failed>},
      {TileImage::kType, false, true, false, kTileImageKeys, read_any<TileImage, read_tile_image>},
      {ErrorReport::kType, true, true, false, kErrorKeys, read_any<ErrorReport, read_error>},
      {Overlay::kType, true, false, false, kOverlayKeys, read_any<Overlay, read_overlay>},
      {Ack::kType, false, false, true, kAckKeys, read_any<Ack, read_ack>},
  }};
  return table;
}

const TypeInfo* find_type(std::string_view type) {
  for (const auto& t : types()) {
    if (t.type == type) return &t;
  }
  return nullptr;
}

// Cheap guard before parsing: nlohmann's DOM is fine with depth, but every
// consumer that recurses (dump, compare) is not.
bool nesting_within(std::string_view s, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (const char c : s) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

ProtocolError make_protocol_error(ProtocolErrorKind kind, std::string message, std::string type = {},
                                  std::string node = {}) {
  return ProtocolError{kind, std::move(message), std::move(type), std::move(node), 0};
}

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::Events: return "the events socket (head to displays)";
    case Channel::Records: return "the records socket (displays to head)";
    case Channel::Replies: return "the records socket (head to a display)";
    case Channel::Any: break;
  }
  return "any socket";
}

bool travels_on(const TypeInfo& info, Channel c) {
  switch (c) {
    case Channel::Events: return info.on_events;
    case Channel::Records: return info.on_records;
    case Channel::Replies: return info.on_replies;
    case Channel::Any: break;
  }
  return true;
}

ParseResult parse_json(const json& j, std::size_t size, const std::string& origin, Channel channel) {
  if (!j.is_object()) {
    return make_protocol_error(ProtocolErrorKind::Malformed, origin + ": message must be a JSON object, got " + json_excerpt(j));
  }
  // Best-effort peeks, so even a rejected message names its type and node.
  std::string type, node;
  if (const auto t = j.find("type"); t != j.end() && t->is_string()) type = t->get<std::string>();
  if (const auto b = j.find("body"); b != j.end() && b->is_object()) {
    if (const auto n = b->find("node"); n != b->end() && n->is_string()) node = n->get<std::string>().substr(0, 64);
  }
  const std::string source = origin + (type.empty() ? ": message" : ": '" + type.substr(0, 64) + "' message");
  const auto fail = [&](ProtocolErrorKind kind, const std::string& text) {
    return make_protocol_error(kind, source + ": " + text, type, node);
  };

  // The version first, before any strictness that a newer version may relax.
  const auto vit = j.find("v");
  if (vit == j.end()) return fail(ProtocolErrorKind::Malformed, "v: missing");
  const bool integral = vit->is_number_integer();
  const bool in_range = integral && (vit->is_number_unsigned() ? vit->get<std::uint64_t>() <= 1'000'000
                                                               : vit->get<std::int64_t>() >= -1'000'000 &&
                                                                     vit->get<std::int64_t>() <= 1'000'000);
  if (!in_range) {
    return fail(ProtocolErrorKind::Malformed, "v: must be an integer protocol version, got " + json_excerpt(*vit));
  }
  const int v = static_cast<int>(vit->get<std::int64_t>());
  if (v != kProtocolVersion) {
    ProtocolError e = fail(ProtocolErrorKind::VersionMismatch,
                           version_mismatch_text(v, node.empty() ? "the sender" : "node '" + node + "'", "side"));
    e.peer_version = v;
    return e;
  }
  JsonReader env(j, source, {"v", "type", "seq", "body"});
  (void)env.string("type", 1, 64);
  const std::uint64_t seq = env.uint("seq", 0, kU64Max);
  if (!env.ok()) return make_protocol_error(ProtocolErrorKind::Malformed, env.error().message, type, node);

  const TypeInfo* info = find_type(type);
  if (!info) {
    std::string list;
    for (const auto& t : types()) list += (list.empty() ? "" : ", ") + std::string(t.type);
    return fail(ProtocolErrorKind::UnknownType, "unknown message type (known: " + list + ")");
  }
  if (!travels_on(*info, channel)) {
    return fail(ProtocolErrorKind::UnknownType, std::string("does not travel on ") + channel_name(channel));
  }
  if (info->type != TileImage::kType && size > kMaxMessageBytes) {
    return fail(ProtocolErrorKind::Oversized, std::to_string(size) + " bytes exceed the limit of " +
                                                  std::to_string(kMaxMessageBytes) + " for this type");
  }
  JsonReader body = env.object("body", info->keys);
  AnyMessage m = info->read(body, kProtocolVersion);
  if (!env.ok()) return make_protocol_error(ProtocolErrorKind::Malformed, env.error().message, type, node);
  return Message{seq, std::move(m)};
}

}  // namespace

bool topic_addresses(std::string_view topic, std::string_view node) { return topic == kTopicAll || topic == node; }

std::string_view type_of(const AnyMessage& body) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kType; }, body);
}

bool sent_by_head(const AnyMessage& body) {
  const TypeInfo* t = find_type(type_of(body));
  return t->on_events || t->on_replies;
}
bool sent_by_display(const AnyMessage& body) { return find_type(type_of(body))->on_records; }

std::string new_token() {
  std::random_device rd;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string t;
  for (std::size_t i = 0; i < kTokenLength; ++i) t += kHex[rd() % 16];
  return t;
}

bool is_token(std::string_view text) {
  return text.size() == kTokenLength &&
         std::all_of(text.begin(), text.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

json to_json(const AnyMessage& body) {
  return std::visit([](const auto& m) { return body_json(m); }, body);
}

json to_json(const Message& message) {
  return {{"v", kProtocolVersion}, {"type", type_of(message.body)}, {"seq", message.seq}, {"body", to_json(message.body)}};
}

std::string encode(const Message& message) {
  return to_json(message).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string_view to_string(ProtocolErrorKind kind) {
  switch (kind) {
    case ProtocolErrorKind::Malformed: return "malformed";
    case ProtocolErrorKind::Oversized: return "oversized";
    case ProtocolErrorKind::UnknownType: return "unknown type";
    case ProtocolErrorKind::VersionMismatch: return "version mismatch";
  }
  return "?";
}

ParseResult parse_message(std::string_view bytes, const std::string& origin, Channel channel) {
  const std::size_t limit =
      channel == Channel::Events || channel == Channel::Replies ? kMaxMessageBytes : kMaxTileImageBytes;
  if (bytes.size() > limit) {
    return make_protocol_error(ProtocolErrorKind::Oversized, origin + ": message of " + std::to_string(bytes.size()) +
                                                                 " bytes exceeds the limit of " + std::to_string(limit));
  }
  if (!nesting_within(bytes, kMaxDepth)) {
    return make_protocol_error(ProtocolErrorKind::Malformed,
                               origin + ": message nests deeper than " + std::to_string(kMaxDepth) + " levels");
  }
  try {
    json j;
    try {
      j = json::parse(bytes.begin(), bytes.end());
    } catch (const json::parse_error& e) {
      return make_protocol_error(ProtocolErrorKind::Malformed,
                                 origin + ": not valid JSON (at byte " + std::to_string(e.byte) + ")");
    } catch (const json::exception& e) {  // e.g. a number beyond double's range
      return make_protocol_error(ProtocolErrorKind::Malformed, origin + ": not valid JSON (" + e.what() + ")");
    }
    return parse_json(j, bytes.size(), origin, channel);
  } catch (const std::exception& e) {
    // The readers check types before every get(); this is the net for the
    // contract "never throws, whatever the bytes".
    return make_protocol_error(ProtocolErrorKind::Malformed, origin + ": unreadable message (" + e.what() + ")");
  }
}

void NodeStatus::count_foreign(std::string why) {
  ++foreign;
  last_error = std::move(why);
}

void NodeStatus::count_unasked(std::string why) {
  ++unasked;
  last_error = std::move(why);
}

void NodeStatus::count(const ProtocolError& error) {
  switch (error.kind) {
    case ProtocolErrorKind::Malformed: ++malformed; break;
    case ProtocolErrorKind::Oversized: ++oversized; break;
    case ProtocolErrorKind::UnknownType: ++unknown_type; break;
    case ProtocolErrorKind::VersionMismatch: ++version_mismatch; break;
  }
  last_error = error.message;
}

json NodeStatus::to_json() const {
  return {{"malformed", malformed},
          {"oversized", oversized},
          {"unknown_type", unknown_type},
          {"version_mismatch", version_mismatch},
          {"foreign", foreign},
          {"unasked", unasked},
          {"rejected", rejected()},
          {"last_error", last_error}};
}

Status check_camera(const Camera& camera) {
  const json j = camera.to_json();
  JsonReader r(j, "camera", "", kCameraKeys);
  (void)read_camera(r);
  return r.status();
}

std::string version_mismatch_text(int peer_version, std::string_view peer, std::string_view self) {
  return "protocol version " + std::to_string(peer_version) + " from " + std::string(peer) + ", this " +
         std::string(self) + " speaks " + std::to_string(kProtocolVersion);
}

}  // namespace voltune::protocol
