#pragma once
// A local wall for multi-process tests: a wall file with free loopback ports
// in a temp folder, its display daemons started as child processes
// (validation layer on), and helpers to drive a head session.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "common/protocol.hpp"
#include "common/wall_config.hpp"
#include "head/wall/local_wall.hpp"
#include "head/wall/session.hpp"

namespace voltune::test {

struct TestWall {
  std::string dir;        // temp folder: wall file and daemon logs
  std::string wall_path;  // the wall file
  WallConfig wall;
  std::unique_ptr<LocalWall> daemons;
  std::vector<MetricRecord> records;  // every record the head received
  std::vector<std::string> events;    // the head's log lines
  std::vector<protocol::TileImage> images;  // every tile image the head received
  nlohmann::json file;                      // what the wall file holds

  // `nodes` tiles of `tile_w` x `tile_h` side by side, overlapping by `blend` px.
  TestWall(std::size_t nodes, std::uint32_t tile_w, std::uint32_t tile_h, std::uint32_t blend, bool curve = false,
           std::uint32_t node_lost_ms = 3000);
  ~TestWall();
  // Rewrites the wall file with `key` (top level or "timeouts.KEY") set to
  // `value`; before start_daemons().
  void set(const std::string& key, const nlohmann::json& value);

  void start_daemons();
  // The daemons on another wall file than the head's (e.g. a record port
  // that goes through a proxy), with extra serve flags.
  void start_daemons_on(const std::string& daemon_wall_path, const std::vector<std::string>& extra = {});
  // Writes `j` as a wall file DIR/NAME and returns its path.
  std::string write_wall_file(const std::string& name, const nlohmann::json& j) const;
  // Waits until node `id`'s log holds `text` (true) or `timeout` passes.
  bool wait_for_log(const std::string& id, const std::string& text, std::chrono::milliseconds timeout) const;
  std::unique_ptr<WallSession> open_session();  // sinks collect records and events
  // The lines of node `id`'s log, for failure messages and validation checks.
  std::string log_of(const std::string& id) const;
  // Any "[vulkan validation]" line in any daemon log.
  bool validation_reported() const;
};

protocol::State demo_state(const std::string& volume, double azimuth, double elevation, const WallConfig& wall);

}  // namespace voltune::test
