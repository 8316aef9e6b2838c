#pragma once
// The powerwall as a JSON file: wall size, where the head listens, and each
// display node's tile of the wall image with its edge-blend ramps. Field by
// field, with the validation rules and the ramp formula, in docs/wall.md.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "common/camera.hpp"
#include "common/result.hpp"

namespace voltune {

// Width in pixels of the ramp inside a tile at each of its edges; 0 = no ramp.
struct Blend {
  std::uint32_t left = 0, right = 0, top = 0, bottom = 0;
  bool operator==(const Blend&) const = default;
};

// ZeroMQ CURVE keys of one peer: its public key in Z85 (40 characters) and
// the file holding its secret key (Z85, 40 characters; only the machine
// that is this peer needs it). Relative paths are relative to the wall file.
struct CurveKeys {
  std::string public_key;
  std::string secret_file;
  bool operator==(const CurveKeys&) const = default;
};

struct NodeConfig {
  std::string id;    // also the node's ZeroMQ topic (docs/protocol.md)
  std::string host;  // machine the daemon runs on (what a launcher connects to)
  std::string bind;  // local interface address the daemon's sockets use
  PixelRect tile;    // wall pixels this node renders
  Blend blend;
  int monitor = 0;   // GLFW monitor index when presenting fullscreen
  std::optional<CurveKeys> curve;  // with the head's: this node's keys (docs/wall.md, security)
  bool operator==(const NodeConfig&) const = default;
};

struct HeadConfig {
  std::string host;  // address the display daemons connect to
  std::string bind;  // interface the head binds (defaults to host in the file)
  std::uint16_t event_port = 5550;   // head PUBlishes events here
  std::uint16_t record_port = 5551;  // head PULLs records here
  // CURVE: when set, every node has keys too; daemons accept events only from
  // this key, the head takes records only from the nodes' keys.
  std::optional<CurveKeys> curve;
  bool operator==(const HeadConfig&) const = default;
};

struct Timeouts {
  std::uint32_t node_lost_ms = 3000;  // silence after which a node is declared lost
  std::uint32_t heartbeat_ms = 500;   // how often an idle daemon says it is alive
  // A live node that has neither finished nor failed a frame this long after
  // it was asked has failed it (a hung device keeps heartbeating).
  std::uint32_t frame_ms = 120'000;
  bool operator==(const Timeouts&) const = default;
};

struct WallConfig {
  std::string name;
  std::string description;  // free text, optional in the file
  std::uint32_t wall_width = 0, wall_height = 0;
  HeadConfig head;
  Timeouts timeouts;
  // Folders the daemons may load volume files from (absolute once loaded:
  // relative entries are resolved against the wall file's folder). Empty:
  // procedural volumes only. Files outside are refused before they are looked at.
  std::vector<std::string> data_dirs;
  // limits.max_volume_mb: the largest volume (its voxels, as the file stores
  // them, decompressed) a node loads; unset: half this machine's memory.
  std::optional<std::uint64_t> max_volume_mb;
  std::vector<NodeConfig> nodes;
  bool operator==(const WallConfig&) const = default;
};

// The byte limit of one volume on this machine (see max_volume_mb).
std::uint64_t volume_byte_limit(const WallConfig& config);

// Z85 text of a 32-byte CURVE key: 40 characters of the Z85 alphabet.
bool is_z85_key(std::string_view text);
// `path` resolved against the folder of `wall_file` when relative.
std::string resolve_next_to(const std::string& wall_file, const std::string& path);

// Reads and validates a wall file; errors start with the path. Relative
// CURVE secret-file paths are resolved against the wall file's folder.
Result<WallConfig> load_wall_config(const std::string& path);
// Parses strictly (unknown keys are errors, so typos do not pass silently)
// and validates; `what` names the source in errors.
Result<WallConfig> wall_config_from_json(const nlohmann::json& j, const std::string& what);
// Every rule of docs/wall.md: ranges, tiles inside the wall, unique ids,
// overlaps only as matching blend zones, full coverage, weights summing to 1.
Status validate(const WallConfig& config, const std::string& what);
// Every field written, so wall_config_from_json(to_json(c)) == c.
nlohmann::json to_json(const WallConfig& config);

// Whether `host` (an address or name from the wall file) stays on this
// machine: 127.0.0.0/8, ::1, localhost, or the loopback interface "lo".
bool is_loopback_host(std::string_view host);
// A wall whose head or node sockets use an address beyond loopback must have
// CURVE keys, unless the user said --insecure: without them anyone on that
// network can drive the daemons or speak for a node (docs/wall.md, security).
// The error names the address, the risk and both ways out.
Status check_transport_security(const WallConfig& config, bool insecure, const std::string& what);
// True when the wall runs without CURVE keys and beyond loopback (what
// --insecure allowed): the GUI shows it.
bool runs_insecure(const WallConfig& config);

// "word:..." with a word of letters and no path before the colon: a
// procedural volume spec (ml:N, sphere:N, jet:WxHxD), never a file.
bool is_procedural_spec(std::string_view spec);

// Whether volume `spec` may be loaded on this wall: procedural specs always;
// a file only when its canonical path lies inside one of `data_dirs`. The
// error does not say whether the file exists.
Status check_volume_allowed(const WallConfig& config, std::string_view spec);
// What a head sends its daemons for `spec`: a file as an absolute path (the
// daemons may run in another folder than the head), checked as above.
Result<std::string> volume_spec_for_wall(const WallConfig& config, const std::string& spec);

// Node ids are topics and file names: 1..64 of [A-Za-z0-9._-], not "all".
bool is_valid_node_id(std::string_view id);
// Index of the node with this id; the error lists the ids there are.
Result<std::size_t> find_node(const WallConfig& config, std::string_view id);
// The wall size and node `node`'s tile (node < nodes.size()).
TileView tile_view(const WallConfig& config, std::size_t node);

// The kernel's local (ephemeral) port range of this machine's network
// namespace (/proc/sys/net/ipv4/ip_local_port_range), when readable.
std::optional<std::pair<std::uint16_t, std::uint16_t>> local_port_range();
// A warning for each head port inside `range` (default: local_port_range()):
// a daemon connecting there while nothing listens may be given that very
// port as its source and connect to itself. Each names the range and the fix.
std::vector<std::string> port_warnings(const WallConfig& config,
                                       std::optional<std::pair<std::uint16_t, std::uint16_t>> range = local_port_range());

// ZeroMQ endpoints: the head binds tcp://head.bind:port; a daemon connects
// from its own interface, tcp://node.bind:0;head.host:port.
std::string head_event_bind_endpoint(const WallConfig& config);
std::string head_record_bind_endpoint(const WallConfig& config);
std::string node_event_connect_endpoint(const WallConfig& config, std::size_t node);
std::string node_record_connect_endpoint(const WallConfig& config, std::size_t node);

// This tile's weight for the wall pixel (wall_x, wall_y), evaluated at the
// pixel centre: the product of an x-ramp and a y-ramp. A ramp of width w at
// the left edge is (x + 0.5 - tile.x) / w, mirrored at the right edge (and the
// same in y); 1 outside blend zones, 0 outside the tile. On a valid wall the
// weights of all tiles sum to 1 at every wall pixel.
double blend_weight(const NodeConfig& node, std::uint32_t wall_x, std::uint32_t wall_y);

}  // namespace voltune
