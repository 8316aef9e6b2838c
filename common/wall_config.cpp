#include "common/wall_config.hpp"

#include <unistd.h>

#include <filesystem>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"

namespace voltune {

using nlohmann::json;

namespace {

constexpr std::uint32_t kMaxWallSide = 65536;
constexpr std::uint32_t kMaxTimeoutMs = 3'600'000;
constexpr std::uint32_t kMaxFrameTimeoutMs = 86'400'000;
constexpr std::size_t kMaxHostLength = 255;

std::string node_path(std::size_t i) { return "nodes[" + std::to_string(i) + "]"; }
std::string node_name(const WallConfig& c, std::size_t i) { return node_path(i) + " '" + c.nodes[i].id + "'"; }

// "x 2100..2399, y 0..4095" (inclusive pixel ranges).
std::string rect_text(std::uint32_t x0, std::uint32_t x1, std::uint32_t y0, std::uint32_t y1) {
  return "x " + std::to_string(x0) + ".." + std::to_string(x1 - 1) + ", y " + std::to_string(y0) +
         ".." + std::to_string(y1 - 1);
}

// A ZeroMQ tcp address: IPv6 literals need brackets.
std::string tcp_host(const std::string& host) {
  return host.find(':') != std::string::npos ? "[" + host + "]" : host;
}

bool is_wildcard(const std::string& host) { return host == "*" || host == "0.0.0.0" || host == "::"; }

Status check_host(const std::string& host, const std::string& at) {
  if (host.empty()) return make_error(at + ": must not be empty");
  if (is_wildcard(host)) {
    return make_error(at + ": '" + host + "' is a wildcard; name the one interface to use");
  }
  for (const char ch : host) {
    if (ch <= ' ' || ch == ';' || ch == '/' || ch == '[' || ch == ']') {
      return make_error(at + ": '" + host + "' is not a host name or address");
    }
  }
  return ok_status();
}

// ---------------------------------------------------------------------------
// Overlaps. Along one axis two overlapping tiles either share the same span,
// overlap like stairs (one starts inside the other and ends beyond it: the
// blend case), or one span contains the other.
enum class Span { Same, FirstBefore, SecondBefore, Contains };

Span span_relation(std::uint32_t a0, std::uint32_t a1, std::uint32_t b0, std::uint32_t b1) {
  if (a0 == b0 && a1 == b1) return Span::Same;
  if (a0 < b0 && a1 < b1) return Span::FirstBefore;
  if (b0 < a0 && b1 < a1) return Span::SecondBefore;
  return Span::Contains;
}

struct EdgeUse {  // blend edges that some neighbour's overlap matches
  bool left = false, right = false, top = false, bottom = false;
};

// Checks one staircase overlap of width `w` along an axis: the earlier tile's
// far ramp and the later tile's near ramp must both be exactly w.
Status check_stair(const WallConfig& c, std::size_t first, std::size_t second, std::uint32_t w,
                   bool horizontal, const std::string& where) {
  const Blend& a = c.nodes[first].blend;
  const Blend& b = c.nodes[second].blend;
  const std::uint32_t a_far = horizontal ? a.right : a.bottom;
  const std::uint32_t b_near = horizontal ? b.left : b.top;
  if (a_far == w && b_near == w) return ok_status();
  const char* far_name = horizontal ? "right" : "bottom";
  const char* near_name = horizontal ? "left" : "top";
  return make_error(node_name(c, first) + " and " + node_name(c, second) + " overlap at " + where +
                    " (" + std::to_string(w) + " px " + (horizontal ? "wide" : "high") +
                    "), so both must blend it: " + node_path(first) + ".blend." + far_name + " is " +
                    std::to_string(a_far) + " and " + node_path(second) + ".blend." + near_name +
                    " is " + std::to_string(b_near) + ", both must be " + std::to_string(w));
}

Status check_overlaps(const WallConfig& c, std::vector<EdgeUse>& used) {
  for (std::size_t i = 0; i < c.nodes.size(); ++i) {
    for (std::size_t j = i + 1; j < c.nodes.size(); ++j) {
      const PixelRect& a = c.nodes[i].tile;
      const PixelRect& b = c.nodes[j].tile;
      const std::uint32_t x0 = std::max(a.x, b.x), x1 = std::min(a.x + a.width, b.x + b.width);
      const std::uint32_t y0 = std::max(a.y, b.y), y1 = std::min(a.y + a.height, b.y + b.height);
      if (x0 >= x1 || y0 >= y1) continue;
      const std::string where = rect_text(x0, x1, y0, y1);
      const Span sx = span_relation(a.x, a.x + a.width, b.x, b.x + b.width);
      const Span sy = span_relation(a.y, a.y + a.height, b.y, b.y + b.height);
      const bool stair_x = sx == Span::FirstBefore || sx == Span::SecondBefore;
      const bool stair_y = sy == Span::FirstBefore || sy == Span::SecondBefore;
      if (!stair_x && !stair_y) {
        return make_error(node_name(c, i) + " and " + node_name(c, j) + " overlap at " + where +
                          ", which is no blend zone: tiles may overlap only at their edges, where "
                          "both blend");
      }
      if (stair_x) {
        const bool i_first = sx == Span::FirstBefore;
        const std::size_t first = i_first ? i : j, second = i_first ? j : i;
        if (auto s = check_stair(c, first, second, x1 - x0, true, where); !s) return s;
        used[first].right = used[second].left = true;
      }
      if (stair_y) {
        const bool i_first = sy == Span::FirstBefore;
        const std::size_t first = i_first ? i : j, second = i_first ? j : i;
        if (auto s = check_stair(c, first, second, y1 - y0, false, where); !s) return s;
        used[first].bottom = used[second].top = true;
      }
    }
  }
  for (std::size_t i = 0; i < c.nodes.size(); ++i) {
    const Blend& b = c.nodes[i].blend;
    const auto unmatched = [&](const char* edge, std::uint32_t w) {
      return make_error(node_path(i) + ".blend." + edge + ": " + std::to_string(w) +
                        " px ramp, but no tile overlaps '" + c.nodes[i].id + "' at its " + edge +
                        " edge (a ramp without a partner darkens the wall)");
    };
    if (b.left > 0 && !used[i].left) return unmatched("left", b.left);
    if (b.right > 0 && !used[i].right) return unmatched("right", b.right);
    if (b.top > 0 && !used[i].top) return unmatched("top", b.top);
    if (b.bottom > 0 && !used[i].bottom) return unmatched("bottom", b.bottom);
  }
  return ok_status();
}

// ---------------------------------------------------------------------------
// Coverage and partition of unity, on cells instead of pixels: between the
// sorted tile and ramp edges every weight is linear in x and in y, so the sum
// of weights is bilinear over a cell and equals 1 everywhere in it if it does
// at the cell's four corner pixels.
std::vector<std::uint32_t> breakpoints(const WallConfig& c, bool horizontal) {
  std::set<std::uint32_t> s{0, horizontal ? c.wall_width : c.wall_height};
  for (const auto& n : c.nodes) {
    const std::uint32_t start = horizontal ? n.tile.x : n.tile.y;
    const std::uint32_t size = horizontal ? n.tile.width : n.tile.height;
    const std::uint32_t near = horizontal ? n.blend.left : n.blend.top;
    const std::uint32_t far = horizontal ? n.blend.right : n.blend.bottom;
    s.insert({start, start + size, start + near, start + size - far});
  }
  return {s.begin(), s.end()};
}

bool covers(const PixelRect& t, std::uint32_t x, std::uint32_t y) {
  return x >= t.x && x < t.x + t.width && y >= t.y && y < t.y + t.height;
}

Status check_coverage_and_weights(const WallConfig& c) {
  const auto xs = breakpoints(c, true);
  const auto ys = breakpoints(c, false);
  const auto covered = [&](std::uint32_t x, std::uint32_t y) {
    return std::any_of(c.nodes.begin(), c.nodes.end(), [&](const NodeConfig& n) { return covers(n.tile, x, y); });
  };
  for (std::size_t yi = 0; yi + 1 < ys.size(); ++yi) {
    for (std::size_t xi = 0; xi + 1 < xs.size(); ++xi) {
      if (covered(xs[xi], ys[yi])) continue;
      std::size_t end = xi + 1;  // merge the uncovered cells of this row band
      while (end + 1 < xs.size() && !covered(xs[end], ys[yi])) ++end;
      return make_error("wall pixels " + rect_text(xs[xi], xs[end], ys[yi], ys[yi + 1]) +
                        " not covered by any tile");
    }
  }
  for (std::size_t yi = 0; yi + 1 < ys.size(); ++yi) {
    for (std::size_t xi = 0; xi + 1 < xs.size(); ++xi) {
      for (const std::uint32_t y : {ys[yi], ys[yi + 1] - 1}) {
        for (const std::uint32_t x : {xs[xi], xs[xi + 1] - 1}) {
          double sum = 0.0;
          std::string who;
          for (const auto& n : c.nodes) {
            const double w = blend_weight(n, x, y);
            if (w > 0.0) who += (who.empty() ? "'" : ", '") + n.id + "'";
            sum += w;
          }
          if (std::abs(sum - 1.0) > 1e-9) {
            std::ostringstream s;
            s << "wall pixel (" << x << ", " << y << "): blend weights of " << who << " sum to " << sum
              << ", not 1";
            return make_error(s.str());
          }
        }
      }
    }
  }
  return ok_status();
}

Status check_node(const WallConfig& c, std::size_t i) {
  const NodeConfig& n = c.nodes[i];
  const std::string at = node_path(i);
  if (!is_valid_node_id(n.id)) {
    return make_error(at + ".id: '" + n.id +
                      "' is not a node id (1..64 of A-Z a-z 0-9 . _ -, and not \"all\")");
  }
  if (auto s = check_host(n.host, at + ".host"); !s) return s;
  if (auto s = check_host(n.bind, at + ".bind"); !s) return s;
  const PixelRect& t = n.tile;
  if (t.width == 0 || t.height == 0) return make_error(at + ".tile: must not be empty");
  if (std::uint64_t{t.x} + t.width > c.wall_width) {
    return make_error(at + ".tile: extends past the wall's right edge (" + std::to_string(t.x) + "+" +
                      std::to_string(t.width) + " > " + std::to_string(c.wall_width) + ")");
  }
  if (std::uint64_t{t.y} + t.height > c.wall_height) {
    return make_error(at + ".tile: extends past the wall's bottom edge (" + std::to_string(t.y) + "+" +
                      std::to_string(t.height) + " > " + std::to_string(c.wall_height) + ")");
  }
  const Blend& b = n.blend;
  if (std::uint64_t{b.left} + b.right > t.width) {
    return make_error(at + ".blend: left + right (" + std::to_string(b.left) + " + " + std::to_string(b.right) +
                      ") exceeds the tile width " + std::to_string(t.width));
  }
  if (std::uint64_t{b.top} + b.bottom > t.height) {
    return make_error(at + ".blend: top + bottom (" + std::to_string(b.top) + " + " + std::to_string(b.bottom) +
                      ") exceeds the tile height " + std::to_string(t.height));
  }
  if (n.monitor < 0 || n.monitor > 255) return make_error(at + ".monitor: must be in [0, 255]");
  return ok_status();
}

Status check_all(const WallConfig& c) {
  if (c.name.empty()) return make_error("name: must not be empty");
  if (c.wall_width < 1 || c.wall_width > kMaxWallSide) return make_error("wall.width: must be in [1, 65536]");
  if (c.wall_height < 1 || c.wall_height > kMaxWallSide) return make_error("wall.height: must be in [1, 65536]");
  if (auto s = check_host(c.head.host, "head.host"); !s) return s;
  if (auto s = check_host(c.head.bind, "head.bind"); !s) return s;
  if (c.head.event_port == 0) return make_error("head.event_port: must be in [1, 65535]");
  if (c.head.record_port == 0) return make_error("head.record_port: must be in [1, 65535]");
  if (c.head.event_port == c.head.record_port) {
    return make_error("head.record_port: must differ from head.event_port (both " +
                      std::to_string(c.head.event_port) + ")");
  }
  if (c.timeouts.node_lost_ms < 1 || c.timeouts.node_lost_ms > kMaxTimeoutMs) {
    return make_error("timeouts.node_lost_ms: must be in [1, 3600000]");
  }
  if (c.timeouts.heartbeat_ms < 1 || c.timeouts.heartbeat_ms >= c.timeouts.node_lost_ms) {
    // A heartbeat slower than the loss timeout declares idle nodes lost.
    return make_error("timeouts.heartbeat_ms: must be in [1, node_lost_ms) = [1, " +
                      std::to_string(c.timeouts.node_lost_ms) + ")");
  }
  if (c.nodes.empty()) return make_error("nodes: a wall needs at least one node");
  for (std::size_t i = 0; i < c.nodes.size(); ++i) {
    if (auto s = check_node(c, i); !s) return s;
    for (std::size_t j = 0; j < i; ++j) {
      if (c.nodes[j].id == c.nodes[i].id) {
        return make_error(node_path(i) + ".id: '" + c.nodes[i].id + "' is already the id of " + node_path(j));
      }
    }
  }
  std::vector<EdgeUse> used(c.nodes.size());
  if (auto s = check_overlaps(c, used); !s) return s;
  return check_coverage_and_weights(c);
}

// One axis of blend_weight: position p (pixel index inside the tile) of a
// tile `size` long with ramps `near` and `far`.
double ramp(std::uint32_t p, std::uint32_t size, std::uint32_t near, std::uint32_t far) {
  // Numerators are exact half-integers, so the two sides of an overlap add
  // up to w / w.
  if (p < near) return (static_cast<double>(p) + 0.5) / static_cast<double>(near);
  if (p >= size - far) return (static_cast<double>(size - p) - 0.5) / static_cast<double>(far);
  return 1.0;
}

json curve_json(const std::optional<CurveKeys>& keys) {
  return keys ? json{{"public", keys->public_key}, {"secret_file", keys->secret_file}} : json(nullptr);
}

json node_json(const NodeConfig& n) {
  json j = {{"id", n.id},
          {"host", n.host},
          {"bind", n.bind},
          {"tile", {n.tile.x, n.tile.y, n.tile.width, n.tile.height}},
          {"blend", {{"left", n.blend.left}, {"right", n.blend.right}, {"top", n.blend.top}, {"bottom", n.blend.bottom}}},
          {"monitor", n.monitor}};
  if (n.curve) j["curve"] = curve_json(n.curve);
  return j;
}

}  // namespace

bool is_valid_node_id(std::string_view id) {
  if (id.empty() || id.size() > 64 || id == "all") return false;
  return std::all_of(id.begin(), id.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '.' ||
           ch == '_' || ch == '-';
  });
}

Status validate(const WallConfig& config, const std::string& what) {
  if (auto s = check_all(config); !s) return make_error((what.empty() ? "" : what + ": ") + s.error().message);
  return ok_status();
}

bool is_z85_key(std::string_view text) {
  static constexpr std::string_view kAlphabet =
      "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";
  return text.size() == 40 && text.find_first_not_of(kAlphabet) == std::string_view::npos;
}

std::string resolve_next_to(const std::string& wall_file, const std::string& path) {
  if (path.empty() || path.front() == '/') return path;
  const auto dir = std::filesystem::path(wall_file).parent_path();
  return dir.empty() ? path : (dir / path).string();
}

namespace {
std::optional<CurveKeys> read_curve(JsonReader& parent) {
  if (!parent.has("curve")) return std::nullopt;
  JsonReader k = parent.object("curve", {"public", "secret_file"});
  CurveKeys keys;
  keys.public_key = k.string("public", 40, 40);
  keys.secret_file = k.string("secret_file", 1, 4096);
  if (k.ok() && !is_z85_key(keys.public_key)) k.fail(k.path("public"), "is not a Z85 CURVE key (40 characters)");
  return keys;
}

}  // namespace

Result<WallConfig> wall_config_from_json(const json& j, const std::string& what) {
  if (const std::string kind = json_file_kind(j); !kind.empty() && kind != "a wall file") {
    return make_error(what + ": this is " + kind + ", not a wall file (\"head\", \"nodes\": docs/wall.md)");
  }
  JsonReader r(j, what, {"name", "description", "wall", "head", "timeouts", "data_dirs", "limits", "nodes"});
  WallConfig c;
  c.name = r.string("name", 1, 256);
  if (r.has("description")) c.description = r.string("description", 0, 4096);
  JsonReader wall = r.object("wall", {"width", "height"});
  c.wall_width = static_cast<std::uint32_t>(wall.uint("width", 1, kMaxWallSide));
  c.wall_height = static_cast<std::uint32_t>(wall.uint("height", 1, kMaxWallSide));
  JsonReader head = r.object("head", {"host", "bind", "event_port", "record_port", "curve"});
  c.head.host = head.string("host", 1, kMaxHostLength);
  c.head.bind = head.has("bind") ? head.string("bind", 1, kMaxHostLength) : c.head.host;
  c.head.event_port = static_cast<std::uint16_t>(head.uint("event_port", 1, 65535));
  c.head.record_port = static_cast<std::uint16_t>(head.uint("record_port", 1, 65535));
  c.head.curve = read_curve(head);
  JsonReader timeouts = r.object("timeouts", {"node_lost_ms", "heartbeat_ms", "frame_ms"}, /*optional=*/true);
  c.timeouts.node_lost_ms =
      static_cast<std::uint32_t>(timeouts.uint_or("node_lost_ms", Timeouts{}.node_lost_ms, 1, kMaxTimeoutMs));
  c.timeouts.heartbeat_ms =
      static_cast<std::uint32_t>(timeouts.uint_or("heartbeat_ms", Timeouts{}.heartbeat_ms, 1, kMaxTimeoutMs));
  c.timeouts.frame_ms =
      static_cast<std::uint32_t>(timeouts.uint_or("frame_ms", Timeouts{}.frame_ms, 1, kMaxFrameTimeoutMs));
  if (r.has("limits")) {
    JsonReader limits = r.object("limits", {"max_volume_mb"});
    if (limits.has("max_volume_mb")) c.max_volume_mb = limits.uint("max_volume_mb", 1, std::uint64_t{1} << 30);
  }
  if (const json* dirs = r.has("data_dirs") ? r.value("data_dirs", json::value_t::array) : nullptr) {
    if (dirs->size() > 64) r.fail(r.path("data_dirs"), "more than 64 folders");
    for (std::size_t i = 0; r.ok() && i < dirs->size(); ++i) {
      const json& d = (*dirs)[i];
      if (!d.is_string() || d.get_ref<const std::string&>().empty() || d.get_ref<const std::string&>().size() > 4096) {
        r.fail(r.path("data_dirs") + "[" + std::to_string(i) + "]", "must be a folder path of 1..4096 bytes");
      } else {
        c.data_dirs.push_back(d.get<std::string>());
      }
    }
  }
  const json* nodes = r.value("nodes", json::value_t::array);
  if (nodes && nodes->empty()) r.fail(r.path("nodes"), "a wall needs at least one node");
  for (std::size_t i = 0; nodes && r.ok() && i < nodes->size(); ++i) {
    JsonReader n = r.nested((*nodes)[i], node_path(i), {"id", "host", "bind", "tile", "blend", "monitor", "curve"});
    NodeConfig node;
    node.id = n.string("id", 1, 64);
    node.host = n.string("host", 1, kMaxHostLength);
    node.bind = n.string("bind", 1, kMaxHostLength);
    const json* tile = n.value("tile", json::value_t::array);
    if (tile && tile->size() != 4) n.fail(n.path("tile"), "must be [x, y, width, height]");
    if (tile && n.ok()) {
      std::uint32_t v[4];
      for (std::size_t k = 0; k < 4; ++k) {
        v[k] = static_cast<std::uint32_t>(n.uint_at((*tile)[k], n.path("tile") + "[" + std::to_string(k) + "]", 0, kMaxWallSide));
      }
      node.tile = {v[0], v[1], v[2], v[3]};
    }
    JsonReader blend = n.object("blend", {"left", "right", "top", "bottom"}, /*optional=*/true);
    node.blend.left = static_cast<std::uint32_t>(blend.uint_or("left", 0, 0, kMaxWallSide));
    node.blend.right = static_cast<std::uint32_t>(blend.uint_or("right", 0, 0, kMaxWallSide));
    node.blend.top = static_cast<std::uint32_t>(blend.uint_or("top", 0, 0, kMaxWallSide));
    node.blend.bottom = static_cast<std::uint32_t>(blend.uint_or("bottom", 0, 0, kMaxWallSide));
    node.monitor = static_cast<int>(n.integer_or("monitor", 0, 0, 255));
    node.curve = read_curve(n);
    if (n.ok() && node.curve.has_value() != c.head.curve.has_value()) {
      n.fail(n.path("curve"), c.head.curve ? "missing: with head.curve set, every node needs its keys"
                                           : "given, but head.curve is not: set both or neither");
    }
    c.nodes.push_back(std::move(node));
  }
  if (!r.ok()) return r.error();
  if (auto s = validate(c, what); !s) return s.error();
  return c;
}

Result<WallConfig> load_wall_config(const std::string& path) {
  // Directories, duplicate keys and deep nesting are errors (strict_json.hpp).
  auto j = read_json_file(path);
  if (!j) return j.error();
  auto c = wall_config_from_json(*j, path);
  if (!c) return c;
  if (c->head.curve) c->head.curve->secret_file = resolve_next_to(path, c->head.curve->secret_file);
  for (auto& d : c->data_dirs) d = resolve_next_to(path, d);
  for (auto& n : c->nodes) {
    if (n.curve) n.curve->secret_file = resolve_next_to(path, n.curve->secret_file);
  }
  return c;
}

json to_json(const WallConfig& c) {
  json nodes = json::array();
  for (const auto& n : c.nodes) nodes.push_back(node_json(n));
  json head = {{"host", c.head.host}, {"bind", c.head.bind}, {"event_port", c.head.event_port},
               {"record_port", c.head.record_port}};
  if (c.head.curve) head["curve"] = curve_json(c.head.curve);
  json out = {{"name", c.name},
          {"description", c.description},
          {"wall", {{"width", c.wall_width}, {"height", c.wall_height}}},
          {"head", head},
          {"timeouts", {{"node_lost_ms", c.timeouts.node_lost_ms},
                        {"heartbeat_ms", c.timeouts.heartbeat_ms},
                        {"frame_ms", c.timeouts.frame_ms}}},
          {"data_dirs", c.data_dirs},
          {"nodes", nodes}};
  if (c.max_volume_mb) out["limits"] = {{"max_volume_mb", *c.max_volume_mb}};
  return out;
}

std::uint64_t volume_byte_limit(const WallConfig& config) {
  if (config.max_volume_mb) return *config.max_volume_mb << 20;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::uint64_t{8} << 30;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2;
}

bool is_loopback_host(std::string_view host) {
  if (host == "localhost" || host == "lo" || host == "::1" || host == "[::1]") return true;
  // 127.0.0.0/8 as a dotted quad.
  if (!host.starts_with("127.")) return false;
  int dots = 0;
  for (const char ch : host) {
    if (ch == '.') ++dots;
    else if (ch < '0' || ch > '9') return false;
  }
  return dots == 3;
}

namespace {
// The first address of the wall beyond loopback, "" when none.
std::string first_remote_address(const WallConfig& c) {
  if (!is_loopback_host(c.head.bind)) return "head.bind '" + c.head.bind + "'";
  if (!is_loopback_host(c.head.host)) return "head.host '" + c.head.host + "'";
  for (std::size_t i = 0; i < c.nodes.size(); ++i) {
    if (!is_loopback_host(c.nodes[i].bind)) return node_path(i) + ".bind '" + c.nodes[i].bind + "'";
  }
  return {};
}
}  // namespace

bool runs_insecure(const WallConfig& config) { return !config.head.curve && !first_remote_address(config).empty(); }

Status check_transport_security(const WallConfig& config, bool insecure, const std::string& what) {
  if (config.head.curve || insecure) return ok_status();
  const std::string remote = first_remote_address(config);
  if (remote.empty()) return ok_status();
  return make_error(what + ": " + remote +
                    " is beyond loopback and the wall has no CURVE keys, so anyone on that network could "
                    "drive the daemons or speak for a node. Secure it with `voltune-head keygen --wall " + what +
                    " --dir KEYS --out SECURE.json`, or pass --insecure to run it unprotected");
}

bool is_procedural_spec(std::string_view spec) {
  const auto colon = spec.find(':');
  return colon != std::string_view::npos && colon > 0 &&
         std::all_of(spec.begin(), spec.begin() + static_cast<std::ptrdiff_t>(colon),
                     [](char ch) { return std::isalpha(static_cast<unsigned char>(ch)) != 0; });
}

Status check_volume_allowed(const WallConfig& config, std::string_view spec) {
  if (is_procedural_spec(spec)) return ok_status();
  if (config.data_dirs.empty()) {
    return make_error("volume '" + std::string(spec) + "': wall '" + config.name +
                      "' allows procedural volumes only (it lists no data_dirs)");
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  // Canonical: "..", "." and symbolic links resolved, so neither can lead out.
  const fs::path file = fs::weakly_canonical(fs::absolute(fs::path(std::string(spec)), ec), ec);
  std::string dirs;
  for (const auto& d : config.data_dirs) {
    std::error_code dec;
    std::string dir = fs::weakly_canonical(fs::absolute(fs::path(d), dec), dec).string();
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    if (!ec && !dec && file.string().starts_with(dir == "/" ? dir : dir + "/")) return ok_status();
    dirs += (dirs.empty() ? "" : ", ") + d;
  }
  return make_error("volume '" + std::string(spec) + "' is outside the data folders of wall '" + config.name + "' (" +
                    dirs + "): add its folder to data_dirs in the wall file");
}

Result<std::string> volume_spec_for_wall(const WallConfig& config, const std::string& spec) {
  if (is_procedural_spec(spec)) return spec;
  std::error_code ec;
  const std::string path = std::filesystem::absolute(spec, ec).lexically_normal().string();
  if (auto s = check_volume_allowed(config, path); !s) return s.error();
  return path;
}

Result<std::size_t> find_node(const WallConfig& config, std::string_view id) {
  std::string ids;
  for (std::size_t i = 0; i < config.nodes.size(); ++i) {
    if (config.nodes[i].id == id) return i;
    ids += (ids.empty() ? "" : ", ") + config.nodes[i].id;
  }
  return make_error("wall '" + config.name + "' has no node '" + std::string(id) + "' (nodes: " + ids + ")");
}

TileView tile_view(const WallConfig& config, std::size_t node) {
  assert(node < config.nodes.size());
  return {config.wall_width, config.wall_height, config.nodes[node].tile};
}

std::optional<std::pair<std::uint16_t, std::uint16_t>> local_port_range() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  long lo = 0, hi = 0;
  if (!(in >> lo >> hi) || lo < 1 || hi > 65535 || lo > hi) return std::nullopt;
  return std::pair{static_cast<std::uint16_t>(lo), static_cast<std::uint16_t>(hi)};
}

std::vector<std::string> port_warnings(const WallConfig& c, std::optional<std::pair<std::uint16_t, std::uint16_t>> range) {
  std::vector<std::string> out;
  if (!range) return out;
  const auto [lo, hi] = *range;
  for (const auto& [name, port] : {std::pair{"event_port", c.head.event_port}, std::pair{"record_port", c.head.record_port}}) {
    if (port < lo || port > hi) continue;
    out.push_back("wall '" + c.name + "': head." + name + " " + std::to_string(port) +
                  " lies in this machine's local port range " + std::to_string(lo) + "-" + std::to_string(hi) +
                  " (net.ipv4.ip_local_port_range): a daemon connecting there while no head listens can be given "
                  "that port as its own and connect to itself; use ports below " + std::to_string(lo) +
                  (hi < 65535 ? " or above " + std::to_string(hi) : std::string()) + " (docs/wall.md, ports)");
  }
  return out;
}

std::string head_event_bind_endpoint(const WallConfig& c) {
  return "tcp://" + tcp_host(c.head.bind) + ":" + std::to_string(c.head.event_port);
}

std::string head_record_bind_endpoint(const WallConfig& c) {
  return "tcp://" + tcp_host(c.head.bind) + ":" + std::to_string(c.head.record_port);
}

std::string node_event_connect_endpoint(const WallConfig& c, std::size_t node) {
  assert(node < c.nodes.size());
  return "tcp://" + tcp_host(c.nodes[node].bind) + ":0;" + tcp_host(c.head.host) + ":" +
         std::to_string(c.head.event_port);
}

std::string node_record_connect_endpoint(const WallConfig& c, std::size_t node) {
  assert(node < c.nodes.size());
  return "tcp://" + tcp_host(c.nodes[node].bind) + ":0;" + tcp_host(c.head.host) + ":" +
         std::to_string(c.head.record_port);
}

double blend_weight(const NodeConfig& node, std::uint32_t wall_x, std::uint32_t wall_y) {
  const PixelRect& t = node.tile;
  if (!covers(t, wall_x, wall_y)) return 0.0;
  const Blend& b = node.blend;
  return ramp(wall_x - t.x, t.width, b.left, b.right) * ramp(wall_y - t.y, t.height, b.top, b.bottom);
}

}  // namespace voltune
