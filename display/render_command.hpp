#pragma once
// `voltune-display render`: one frame of one tile (or the whole image) to a
// PNG and a JSON record.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/param_flags.hpp"
#include "common/volume_io.hpp"
#include "display/gpu_context.hpp"

namespace voltune {

struct RenderCommandOptions {
  std::string volume = "ml:128";
  std::optional<std::string> raw_dims;     // WxHxD
  std::optional<std::string> raw_type;
  std::optional<std::string> raw_spacing;  // SX,SY,SZ
  bool raw_big_endian = false;
  std::optional<std::string> tf;
  std::uint32_t width = 1024, height = 1024;
  std::optional<std::string> tile;       // X,Y,W,H
  std::optional<std::string> wall_size;  // W,H
  std::string camera = "orbit:30,20";
  ParamFlags params;  // the table's flags
  bool no_counters = false;
  std::uint32_t repeat = 0;
  std::string out = "out/render.png";
  std::optional<std::string> metrics;
  bool with_reference = false;
  std::optional<std::string> compare_to;      // REF.png of the same size
  std::optional<std::string> reference_out;   // write the reference used
  std::string reference_cache;  // default_reference_cache(); "none": memory only
  double reference_sample_dist = 0.5;
  GpuOptions gpu;
};

// Declares the subcommand's flags on `app`, bound to `options`.
CLI::App* add_render_command(CLI::App& app, RenderCommandOptions& options);
// Runs it; returns the process exit code (0 ok, 2 bad input, 1 device failure).
int run_render_command(const RenderCommandOptions& options);

}  // namespace voltune
