// Protocol messages: round trips of every type, each strictness rule, base64,
// and robustness against random and mutated bytes.
#include <catch2/catch.hpp>

#include <functional>
#include <random>

#include <nlohmann/json.hpp>

#include "common/base64.hpp"
#include "common/protocol.hpp"

using namespace voltune;
using namespace voltune::protocol;
using nlohmann::json;

namespace {

MetricRecord sample_record() {
  MetricRecord r;
  r.node = "left";
  r.frame_id = 42;
  r.device = "llvmpipe";
  r.time_ms = 3.25;
  r.samples = 123456789012ULL;
  r.psnr = std::numeric_limits<double>::infinity();
  r.view = {1080, 410, {0, 0, 240, 410}};  // a record on the wire has a valid tile
  return r;
}

std::vector<std::uint8_t> fake_png() {
  return {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
}

// One message of every type, with non-default values.
std::vector<AnyMessage> samples() {
  State state;
  state.head_session = "1234-abcd";
  state.state_seq = 17;
  state.camera = orbit_camera(Box{}, 30.0, 20.0, 1.5, 40.0);
  state.params.sample_dist = 1.25;
  state.params.image_factor = 2.0;
  state.params.ess_factor = 4;
  state.transfer_function = *preset_transfer_function("ml");
  state.volume = "ml:64";
  state.reference_params = reference_params(state.params);
  Hello hello{"left", 4242, "llvmpipe (LLVM 15.0.7, 256 bits)", kProtocolVersion, {"counters", "timestamps"},
              "0123456789abcdef0123456789abcdef"};
  TileImage rgba{"right", "1234-abcd", 9, ImageKind::Preview, 2, 2, ImageEncoding::Rgba8Base64, {}};
  for (int i = 0; i < 16; ++i) rgba.data.push_back(static_cast<std::uint8_t>(i * 17));
  TileImage png{"left", "1234-abcd", 10, ImageKind::Full, 240, 410, ImageEncoding::PngBase64, fake_png()};
  return {state,
          Frame{"1234-abcd", 7, 17, ImageRequest::Preview, 320},
          Command{"1234-abcd", CommandKind::CaptureReference},
          Command{"1234-abcd", CommandKind::Quit},
          Welcome{"left", "head-2024-1"},
          hello,
          Heartbeat{"centre", "1234-abcd", 17, 6},
          Record{"left", "1234-abcd", 42, sample_record()},
          FrameDone{"left", "1234-abcd", 7, 17, 12.5},
          FrameFailed{"left", "1234-abcd", 8, 17, "volume 'x.nrrd' is outside the data folders"},
          rgba,
          png,
          ErrorReport{"right", "device lost"},
          Frame{"1234-abcd", 8, 17, ImageRequest::Preview, 128, RefinePass{5, 3}},
          Heartbeat{"centre", "1234-abcd", 17, 6, 7, 42, Loading{0.25, 1500.0}},
          Heartbeat{"centre", "", 0, 0, 0, 0, Loading{std::nullopt, 12.0}},
          Ack{"left", "1234-abcd", true},
          Ack{"right", "1234-abcd", false}};
}

ProtocolError error_of(std::string_view bytes, Channel channel = Channel::Any) {
  auto r = parse_message(bytes, "test", channel);
  REQUIRE_FALSE(r.ok());
  return r.error();
}

// A valid encoded frame message as JSON, to break one field at a time.
json frame_json() { return to_json(Message{5, Frame{"1234-abcd", 7, 17, ImageRequest::None, 256}}); }

}  // namespace

TEST_CASE("Every message type survives encode and parse", "[common.protocol]") {
  std::uint64_t seq = 1;
  for (const auto& body : samples()) {
    const Message m{seq++, body};
    const std::string bytes = encode(m);
    INFO(bytes.substr(0, 300));
    auto parsed = parse_message(bytes, "test");
    INFO((parsed ? "" : parsed.error().message));
    REQUIRE(parsed.ok());
    CHECK(parsed->seq == m.seq);
    CHECK(type_of(parsed->body) == type_of(body));
    CHECK(parsed->body.index() == body.index());
    CHECK(to_json(parsed->body) == to_json(body));
    CHECK(encode(*parsed) == bytes);
    // And on its own channel.
    const Channel own = std::holds_alternative<Ack>(body) ? Channel::Replies
                        : sent_by_head(body)              ? Channel::Events
                                                          : Channel::Records;
    CHECK(parse_message(bytes, "test", own).ok());
  }
}

TEST_CASE("Parsed messages carry the values that were sent", "[common.protocol]") {
  const auto all = samples();
  auto frame = parse_message(encode({1, all[1]}), "test");
  REQUIRE(frame.ok());
  const auto& f = std::get<Frame>(frame->body);
  CHECK(f.frame_id == 7);
  CHECK(f.state_seq == 17);
  CHECK(f.want_image == ImageRequest::Preview);
  CHECK(f.preview_width == 320);

  auto state = parse_message(encode({1, all[0]}), "test");
  REQUIRE(state.ok());
  const auto& s = std::get<State>(state->body);
  const auto& sent = std::get<State>(all[0]);
  CHECK(s.camera.eye == sent.camera.eye);  // exact: JSON doubles round-trip
  CHECK(s.camera.forward == sent.camera.forward);
  CHECK(s.params.sample_dist == 1.25);
  CHECK(s.reference_params.ert == false);
  CHECK(s.transfer_function.points.size() == sent.transfer_function.points.size());

  auto record = parse_message(encode({1, all[7]}), "test");
  REQUIRE(record.ok());
  const auto& r = std::get<Record>(record->body).record;
  CHECK(r.samples == 123456789012ULL);
  CHECK(std::isinf(*r.psnr));

  auto tile = parse_message(encode({1, all[10]}), "test");
  REQUIRE(tile.ok());
  CHECK(std::get<TileImage>(tile->body).data == std::get<TileImage>(all[10]).data);
}

TEST_CASE("Message types travel one way, errors both ways", "[common.protocol]") {
  for (const auto& body : samples()) CHECK((sent_by_head(body) || sent_by_display(body)));
  CHECK(sent_by_head(ErrorReport{"left", "x"}));
  CHECK(sent_by_display(ErrorReport{"left", "x"}));
  const auto e = error_of(encode({1, samples()[0]}), Channel::Records);
  CHECK(e.kind == ProtocolErrorKind::UnknownType);
  CHECK_THAT(e.message, Catch::Contains("'state' message") && Catch::Contains("records socket"));
  CHECK(error_of(encode({1, Heartbeat{"left", "", 1, 1}}), Channel::Events).kind == ProtocolErrorKind::UnknownType);
  // Acks go from the head to one daemon on the records socket, nowhere else.
  const Ack ack{"left", "s", true};
  CHECK(error_of(encode({1, ack}), Channel::Records).kind == ProtocolErrorKind::UnknownType);
  CHECK(error_of(encode({1, ack}), Channel::Events).kind == ProtocolErrorKind::UnknownType);
  CHECK(error_of(encode({1, samples()[0]}), Channel::Replies).kind == ProtocolErrorKind::UnknownType);
  CHECK(parse_message(encode({1, ack}), "test", Channel::Replies).ok());
}

TEST_CASE("Topics match exactly, not by prefix", "[common.protocol]") {
  CHECK(topic_addresses("all", "left"));
  CHECK(topic_addresses("left", "left"));
  CHECK_FALSE(topic_addresses("left-centre", "left"));
  CHECK_FALSE(topic_addresses("lef", "left"));
}

TEST_CASE("Malformed messages are rejected with origin, type and field", "[common.protocol]") {
  using Mutation = void (*)(json&);
  struct Case {
    const char* what;
    Mutation mutate;
    const char* expect;
  };
  const Case cases[] = {
      {"missing v", [](json& j) { j.erase("v"); }, "test: 'frame' message: v: missing"},
      {"v a string", [](json& j) { j["v"] = "1"; }, "v: must be an integer"},
      {"v a float", [](json& j) { j["v"] = 1.0; }, "v: must be an integer"},
      {"missing type", [](json& j) { j.erase("type"); }, "type: missing"},
      {"type a number", [](json& j) { j["type"] = 3; }, "type: must be a string"},
      {"missing seq", [](json& j) { j.erase("seq"); }, "'frame' message: seq: missing"},
      {"negative seq", [](json& j) { j["seq"] = -1; }, "seq: must be a non-negative integer"},
      {"fractional seq", [](json& j) { j["seq"] = 1.5; }, "seq: must be a non-negative integer"},
      {"unknown envelope key", [](json& j) { j["extra"] = 1; }, "extra: unknown key"},
      {"missing body", [](json& j) { j.erase("body"); }, "body: missing"},
      {"body an array", [](json& j) { j["body"] = json::array(); }, "body: must be a JSON object"},
      {"unknown body key", [](json& j) { j["body"]["colour"] = 1; }, "body.colour: unknown key"},
      {"missing frame_id", [](json& j) { j["body"].erase("frame_id"); }, "'frame' message: body.frame_id: missing"},
      {"negative frame_id", [](json& j) { j["body"]["frame_id"] = -3; }, "body.frame_id: must be a non-negative integer, got -3"},
      {"frame_id 0", [](json& j) { j["body"]["frame_id"] = 0; }, "body.frame_id: 0 is out of range"},
      {"frame_id a string", [](json& j) { j["body"]["frame_id"] = "7"; }, "body.frame_id"},
      {"preview_width 0", [](json& j) { j["body"]["preview_width"] = 0; }, "body.preview_width: 0 is out of range [1, 8192]"},
      {"preview_width too large", [](json& j) { j["body"]["preview_width"] = 8193; }, "body.preview_width: 8193"},
      {"want_image unknown", [](json& j) { j["body"]["want_image"] = "some"; }, "body.want_image: 'some' is not one of"},
      {"want_image a bool", [](json& j) { j["body"]["want_image"] = true; }, "body.want_image: must be a string"},
      {"refine stride 9", [](json& j) { j["body"]["refine"] = {{"pass", 0}, {"stride", 9}}; }, "body.refine.stride: 9 is out of range [1, 8]"},
      {"refine pass past the last", [](json& j) { j["body"]["refine"] = {{"pass", 9}, {"stride", 3}}; }, "body.refine.pass: 9 is out of range [0, 8]"},
      {"refine without pass", [](json& j) { j["body"]["refine"] = {{"stride", 3}}; }, "body.refine.pass: missing"},
      {"refine unknown key", [](json& j) { j["body"]["refine"] = {{"pass", 0}, {"stride", 2}, {"x", 1}}; }, "body.refine.x: unknown key"},
      {"refine a number", [](json& j) { j["body"]["refine"] = 3; }, "body.refine: must be a JSON object"},
  };
  for (const auto& c : cases) {
    json j = frame_json();
    c.mutate(j);
    const auto e = error_of(j.dump());
    INFO(c.what << ": " << e.message);
    CHECK(e.kind == ProtocolErrorKind::Malformed);
    CHECK_THAT(e.message, Catch::StartsWith("test: ") && Catch::Contains(c.expect));
  }
}

TEST_CASE("Body fields of every type are checked", "[common.protocol]") {
  struct Case {
    AnyMessage body;
    const char* field;
    json value;
    std::string expect;
  };
  const auto all = samples();
  const Case cases[] = {
      {all[0], "volume", "", "'state' message: body.volume: must not be empty"},
      {all[0], "state_seq", -1, "body.state_seq"},
      {all[0], "camera", json{{"eye", {0, 0, 0}}, {"forward", {0, 2, 0}}, {"up", {0, 0, 1}}, {"fovy", 30}}, "body.camera.forward: must be a unit vector"},
      {all[0], "camera", json{{"eye", {0, 0, 0}}, {"forward", {0, 1, 0}}, {"up", {0, 1, 0}}, {"fovy", 30}}, "body.camera.up: must be orthogonal"},
      {all[0], "camera", json{{"eye", {0, 0}}, {"forward", {0, 1, 0}}, {"up", {0, 0, 1}}, {"fovy", 30}}, "body.camera.eye: must be an array of 3"},
      {all[0], "camera", json{{"eye", {0, 0, 0}}, {"forward", {0, 1, 0}}, {"up", {0, 0, 1}}, {"fovy", 200}}, "body.camera.fovy"},
      {all[0], "transfer_function", json{{"points", json::array()}}, "body.transfer_function: transfer function has no control points"},
      {all[0], "transfer_function", json{{"name", 3}, {"points", json::array()}}, "body.transfer_function.name: must be a string"},
      {all[1], "state_seq", 1.5, "body.state_seq"},
      {all[2], "command", "reboot", "'command' message: body.command: 'reboot' is not one of"},
      {all[4], "head_session", "", "body.head_session: must not be empty"},
      {all[5], "pid", 0, "'hello' message: body.pid: 0 is out of range"},
      {all[5], "protocol", kProtocolVersion + 1,
       "body.protocol: " + std::to_string(kProtocolVersion + 1) + " differs from the envelope's \"v\" " +
           std::to_string(kProtocolVersion)},
      {all[5], "token", "0123", "'hello' message: body.token"},
      {all[5], "token", "0123456789ABCDEF0123456789ABCDEF", "body.token: must be 32 lowercase hex digits"},
      {all[5], "capabilities", json{1}, "body.capabilities[0]"},
      {all[5], "node", "no such/node", "body.node: 'no such/node' is not a node id"},
      {all[6], "last_frame_id", -1, "'heartbeat' message: body.last_frame_id"},
      {all[6], "rendering", -1, "'heartbeat' message: body.rendering"},
      {all[14], "loading", json{{"progress", 1.5}, {"elapsed_ms", 1}}, "body.loading.progress"},
      {all[14], "loading", json{{"progress", 0.5}}, "body.loading.elapsed_ms"},
      {all[16], "holder", 1, "'ack' message: body.holder"},
      {all[16], "head_session", "", "'ack' message: body.head_session"},
      {all[7], "frame_id", 43, "body.record.frame_id: 42 differs from body.frame_id 43"},
      {all[7], "record", json::array(), "body.record: must be an object"},
      {all[7], "record", json{{"node", "left"}}, "body.record"},
      {all[8], "frame_ms", -1.0, "'frame_done' message: body.frame_ms"},
      {all[8], "frame_ms", 1e308, "'frame_done' message: body.frame_ms"},
      {all[8], "head_session", "", "'frame_done' message: body.head_session: must not be empty"},
      {all[9], "message", "", "'frame_failed' message: body.message: must not be empty"},
      {all[9], "frame_id", 0, "'frame_failed' message: body.frame_id"},
      {all[10], "data", "AAAA", "body.data: decodes to 3 bytes, 2x2 RGBA8 is 16"},
      {all[10], "width", 8193, "body.width: 8193 is out of range [1, 8192]"},  // previews are at most 8192 wide
      {all[10], "encoding", "jpeg", "body.encoding: 'jpeg' is not one of"},
      {all[10], "kind", "thumbnail", "body.kind"},
      {all[11], "data", base64_encode(std::string_view("not a png file")), "body.data: is not a PNG file"},
      {all[11], "data", "iVBO!w0KGgo=", "body.data: invalid base64 character at offset 4"},
      {all[11], "height", 0, "'tile_image' message: body.height"},
      {all[12], "message", "", "'error' message: body.message: must not be empty"},
      {all[0], "head_session", "", "'state' message: body.head_session: must not be empty"},
      {all[1], "head_session", 7, "'frame' message: body.head_session: must be a string"},
      {all[2], "head_session", json(), "'command' message: body.head_session"},
  };
  for (const auto& c : cases) {
    json j = to_json(Message{1, c.body});
    j["body"][c.field] = c.value;
    const auto e = error_of(j.dump());
    INFO(c.expect << " <- " << e.message);
    CHECK(e.kind == ProtocolErrorKind::Malformed);
    CHECK_THAT(e.message, Catch::StartsWith("test: ") && Catch::Contains(c.expect));
  }
  // A record whose node differs from the message's.
  json j = to_json(Message{1, all[7]});
  j["body"]["node"] = "right";
  CHECK_THAT(error_of(j.dump()).message, Catch::Contains("body.record.node: 'left' differs from body.node 'right'"));
}

TEST_CASE("Input that is not a JSON object is malformed", "[common.protocol]") {
  const std::string valid = encode({1, Frame{}});
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, valid.size() / 2, valid.size() - 1}) {
    const auto e = error_of(valid.substr(0, cut));
    INFO(cut << ": " << e.message);
    CHECK(e.kind == ProtocolErrorKind::Malformed);
    CHECK_THAT(e.message, Catch::StartsWith("test: not valid JSON"));
  }
  CHECK_THAT(error_of("[1, 2]").message, Catch::Contains("test: message must be a JSON object"));
  CHECK_THAT(error_of("\"frame\"").message, Catch::Contains("must be a JSON object"));
  CHECK(error_of("{\"v\": 1} trailing").kind == ProtocolErrorKind::Malformed);
  CHECK_THAT(error_of("{\"v\": 1e400}").message, Catch::StartsWith("test: not valid JSON"));
  CHECK(error_of(std::string("{\"v\":1,\"type\":\"\xff\"}")).kind == ProtocolErrorKind::Malformed);  // bad UTF-8
  const auto deep = error_of(std::string(100, '[') + std::string(100, ']'));
  CHECK_THAT(deep.message, Catch::Contains("nests deeper than 32"));
}

TEST_CASE("Unknown types are their own kind and list the known ones", "[common.protocol]") {
  json j = frame_json();
  j["type"] = "teleport";
  const auto e = error_of(j.dump());
  CHECK(e.kind == ProtocolErrorKind::UnknownType);
  CHECK(e.type == "teleport");
  CHECK_THAT(e.message, Catch::Contains("test: 'teleport' message: unknown message type") && Catch::Contains("frame_done"));
}

TEST_CASE("Oversized messages are rejected, on the events socket before parsing", "[common.protocol]") {
  const std::string big(kMaxMessageBytes + 1, ' ');  // would parse as nothing
  const auto early = error_of(big, Channel::Events);
  CHECK(early.kind == ProtocolErrorKind::Oversized);
  CHECK_THAT(early.message, Catch::Contains("65537 bytes exceeds the limit of 65536"));

  // A large non-image message on the records socket: rejected once its type is known.
  json j = to_json(Message{1, ErrorReport{"left", "x"}});
  j["body"]["message"] = std::string(kMaxMessageBytes, 'x');
  const auto late = error_of(j.dump(), Channel::Records);
  CHECK(late.kind == ProtocolErrorKind::Oversized);
  CHECK_THAT(late.message, Catch::Contains("'error' message"));
  CHECK(late.node == "left");

  // A tile image may be larger.
  TileImage tile{"left", "s", 1, ImageKind::Full, 256, 256, ImageEncoding::Rgba8Base64,
                 std::vector<std::uint8_t>(256 * 256 * 4, 7)};
  const std::string bytes = encode({1, tile});
  REQUIRE(bytes.size() > kMaxMessageBytes);
  CHECK(parse_message(bytes, "test", Channel::Records).ok());
  CHECK(error_of(bytes, Channel::Events).kind == ProtocolErrorKind::Oversized);

  CHECK(error_of(std::string(kMaxTileImageBytes + 1, ' ')).kind == ProtocolErrorKind::Oversized);
}

TEST_CASE("A different protocol version is a mismatch naming both versions", "[common.protocol]") {
  json j = to_json(Message{1, Hello{"left", 99, "gpu", kProtocolVersion, {}, new_token()}});
  const int other = kProtocolVersion + 1;
  j["v"] = other;
  j["body"]["protocol"] = other;
  j["body"]["new_field"] = true;  // a newer version may add fields: still a mismatch, not malformed
  j["also_new"] = 1;
  const auto e = error_of(j.dump());
  CHECK(e.kind == ProtocolErrorKind::VersionMismatch);
  CHECK(e.peer_version == other);
  CHECK(e.node == "left");
  CHECK(e.type == "hello");
  const std::string mine = std::to_string(kProtocolVersion), theirs = std::to_string(other);
  CHECK_THAT(e.message, Catch::Contains("test: 'hello' message: protocol version " + theirs + " from node 'left'") &&
                            Catch::Contains("speaks " + mine));
  CHECK(version_mismatch_text(other, "node 'left'", "head") ==
        "protocol version " + theirs + " from node 'left', this head speaks " + mine);

  // A head of version 1 (no head_session yet) is told apart, not misread.
  json v1 = frame_json();
  v1["v"] = 1;
  v1["body"].erase("head_session");
  CHECK(error_of(v1.dump()).peer_version == 1);

  json old = frame_json();
  old["v"] = 0;
  CHECK(error_of(old.dump()).kind == ProtocolErrorKind::VersionMismatch);
}

TEST_CASE("NodeStatus counts rejected messages by kind", "[common.protocol]") {
  NodeStatus status;
  status.count(error_of("nope"));
  status.count(error_of("nope"));
  status.count(error_of(std::string(kMaxMessageBytes + 1, ' '), Channel::Events));
  json j = frame_json();
  j["type"] = "x";
  status.count(error_of(j.dump()));
  j = frame_json();
  j["v"] = 9;
  status.count(error_of(j.dump()));
  CHECK(status.malformed == 2);
  CHECK(status.oversized == 1);
  CHECK(status.unknown_type == 1);
  CHECK(status.version_mismatch == 1);
  CHECK(status.rejected() == 5);
  CHECK_THAT(status.last_error, Catch::Contains("protocol version 9"));
  CHECK(status.to_json()["rejected"] == 5);
}

TEST_CASE("Base64 follows the RFC 4648 test vectors and is strict", "[common.protocol]") {
  const std::pair<const char*, const char*> vectors[] = {
      {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"},
      {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, coded] : vectors) {
    CHECK(base64_encode(std::string_view(plain)) == coded);
    auto d = base64_decode(coded, "v");
    REQUIRE(d.ok());
    CHECK(std::string(d->begin(), d->end()) == plain);
    CHECK(base64_decoded_size(coded) == std::string_view(plain).size());
  }
  std::vector<std::uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  auto back = base64_decode(base64_encode(all), "all");
  REQUIRE(back.ok());
  CHECK(*back == all);
  for (const char* bad : {"Zg=", "Zg", "Zh==", "Zm9=", "Z===", "====", "=Zg=", "Zm9v!A==", "Zm 9v", "Zg==Zg=="}) {
    auto d = base64_decode(bad, "bad");
    INFO(bad);
    CHECK_FALSE(d.ok());
    if (!d.ok()) CHECK_THAT(d.error().message, Catch::StartsWith("bad: "));
  }
}

TEST_CASE("Random bytes and mutated messages never crash the parser", "[common.protocol]") {
  std::mt19937 rng(20240601);
  const auto check = [](const std::string& bytes) {
    ParseResult r = ProtocolError{};
    REQUIRE_NOTHROW(r = parse_message(bytes, "fuzz"));
    if (r.ok()) {
      // Whatever was accepted encodes and parses back to the same thing.
      const std::string again = encode(r.value());
      auto r2 = parse_message(again, "fuzz");
      REQUIRE(r2.ok());
      CHECK(encode(r2.value()) == again);
    } else {
      CHECK_THAT(r.error().message, Catch::StartsWith("fuzz: "));
    }
    return r.ok();
  };
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 2000; ++i) {
    std::string s(std::uniform_int_distribution<std::size_t>(0, 200)(rng), '\0');
    for (auto& ch : s) ch = static_cast<char>(byte(rng));
    check(s);
  }
  // Mutations of valid messages: flip, insert, delete, swap in JSON tokens.
  std::vector<std::string> seeds;
  for (const auto& body : samples()) seeds.push_back(encode({3, body}));
  const std::string tokens[] = {"{", "}", "[", "]", ",", ":", "\"", "-1", "0", "1e999", "null", "true",
                                "\"x\"", "18446744073709551616", "-9223372036854775809", "\\u0000", "1.5"};
  int accepted = 0;
  for (int i = 0; i < 6000; ++i) {
    std::string s = seeds[static_cast<std::size_t>(i) % seeds.size()];
    const int edits = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t pos = std::uniform_int_distribution<std::size_t>(0, s.size() - 1)(rng);
      switch (std::uniform_int_distribution<int>(0, 4)(rng)) {
        case 0: s[pos] = static_cast<char>(byte(rng)); break;
        case 1: s.insert(pos, 1, static_cast<char>(byte(rng))); break;
        case 2: s.erase(pos, std::uniform_int_distribution<std::size_t>(1, 8)(rng)); break;
        case 3: s.insert(pos, tokens[std::uniform_int_distribution<std::size_t>(0, std::size(tokens) - 1)(rng)]); break;
        default: {  // replace a digit, which often keeps the JSON valid
          const std::size_t d = s.find_first_of("0123456789", pos);
          if (d != std::string::npos) s[d] = static_cast<char>('0' + byte(rng) % 10);
        }
      }
    }
    accepted += check(s) ? 1 : 0;
  }
  // Some mutations keep the message valid (digits), most do not.
  CHECK(accepted > 0);
  CHECK(accepted < 6000);
}

TEST_CASE("The lever parameters travel, default when absent and are checked by name", "[common.protocol]") {
  auto all = samples();
  State& st = std::get<State>(all[0]);
  st.params.ess_grid = false;
  st.params.gradients = GradientSource::Precomputed;
  auto parsed = parse_message(encode({1, st}), "test");
  REQUIRE(parsed.ok());
  CHECK_FALSE(std::get<State>(parsed->body).params.ess_grid);
  CHECK(std::get<State>(parsed->body).params.gradients == GradientSource::Precomputed);
  // A head from before the levers sends neither key: the defaults apply.
  json j = to_json(Message{1, st});
  j["body"]["params"].erase("essGrid");
  j["body"]["params"].erase("gradients");
  auto old = parse_message(j.dump(), "test");
  REQUIRE(old.ok());
  CHECK(std::get<State>(old->body).params.ess_grid);
  CHECK(std::get<State>(old->body).params.gradients == GradientSource::Auto);
  j["body"]["params"]["gradients"] = "sobel";
  CHECK_THAT(error_of(j.dump()).message, Catch::Contains("body.params.gradients") && Catch::Contains("'sobel'"));
  j["body"]["params"]["gradients"] = "auto";
  j["body"]["params"]["essGrid"] = 1;
  CHECK_THAT(error_of(j.dump()).message, Catch::Contains("body.params.essGrid"));
}

TEST_CASE("A record on the wire must be plausible: every number has a range", "[common.protocol]") {
  const auto all = samples();
  const auto with = [&](auto mutate) {
    json j = to_json(Message{1, all[7]});
    mutate(j["body"]["record"]);
    return j.dump();
  };
  CHECK(parse_message(with([](json&) {}), "test").ok());
  const std::pair<std::function<void(json&)>, const char*> cases[] = {
      {[](json& r) { r["frame_ms"] = 1e308; }, "frame_ms: 1e+308 is outside [0, 1e+09]"},
      {[](json& r) { r["frame_ms"] = -1; }, "frame_ms: -1"},
      {[](json& r) { r["frame_ms"] = nullptr; }, "frame_ms: NaN"},
      {[](json& r) { r["time_ms"] = 2e9; }, "time_ms"},
      {[](json& r) { r["breakdown"]["gpu_ms"] = -0.5; }, "breakdown.gpu_ms"},
      {[](json& r) { r["rays"] = 18446744073709551615ULL; }, "rays: 18446744073709551615 exceeds"},
      {[](json& r) { r["samples"] = 100; r["non_empty"] = 101; }, "non_empty: 101 exceeds samples"},
      {[](json& r) { r["rays"] = 0; r["ert_rays"] = 1; }, "ert_rays"},
      {[](json& r) { r["ert_percent"] = 101; }, "ert_percent"},
      {[](json& r) { r["psnr"] = -3; }, "psnr"},
      {[](json& r) { r["mssim"] = 1.5; }, "mssim"},
      {[](json& r) { r["util"] = 250; r["util_source"] = "cpu"; }, "util"},
      {[](json& r) { r["start_ns"] = 10; r["end_ns"] = 5; }, "start_ns, end_ns"},
      {[](json& r) { r["tile"] = {0, 0, 0, 0}; }, "view:"},
      {[](json& r) { r["params"]["sampleDist"] = 0; }, "params:"},
      {[](json& r) { r["lowres"]["size"] = {100000, 100000}; }, "lowres.size"},
      {[](json& r) { r["frames"] = 0; }, "frames"},
  };
  for (const auto& [mutate, expect] : cases) {
    const auto e = error_of(with(mutate), Channel::Records);
    INFO(e.message);
    CHECK(e.kind == ProtocolErrorKind::Malformed);
    CHECK_THAT(e.message, Catch::Contains("body.record") && Catch::Contains(expect));
  }
  // The same checks, directly: a record of a real render passes.
  MetricRecord r = sample_record();
  r.rays = 240 * 410;
  r.lowres = {1080, 410, 0, 0, 240, 410};
  r.samples = 1000;
  r.non_empty = 999;
  CHECK(check_wire_ranges(r).ok());
  r.rays = 240 * 410 + 1;
  CHECK_THAT(check_wire_ranges(r).error().message, Catch::Contains("rays"));
}
