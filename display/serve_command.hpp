#pragma once
// `voltune-display serve`: the display daemon of one wall node.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "display/gpu_context.hpp"

namespace voltune {

struct ServeCommandOptions {
  std::string wall;
  std::string node;  // index or id
  bool headless = false;
  bool window = false;    // fullscreen on the node's monitor
  bool windowed = false;  // a plain window of the tile's size (local walls)
  std::string reference_cache;  // default_reference_cache(); "none": memory only
  bool insecure = false;  // a wall beyond loopback without CURVE keys
  std::string token_file;  // empty: a new token for this process
  int exit_with = 0;       // pid: exit when it ends (0: never)
  GpuOptions gpu;
};

CLI::App* add_serve_command(CLI::App& app, ServeCommandOptions& options);
int run_serve_command(const ServeCommandOptions& options);

}  // namespace voltune
