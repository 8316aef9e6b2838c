#pragma once
// `voltune-display bench-refine`: what refinement at rest costs against
// rendering the reference at once (common/refinement.hpp). One tile: the
// reference frame, then for each stride a seeded frame and its stride^2
// passes; medians over rounds, interleaved, of the reference's time and of
// the passes' sum, their ratio, the slowest pass, and whether the passes
// ended on the reference image.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/param_flags.hpp"
#include "display/gpu_context.hpp"

namespace voltune {

struct RefineBenchOptions {
  std::string volume = "jet:360x160x160";
  std::optional<std::string> tf;
  std::uint32_t width = 216, height = 410;  // a tile of the local 5-node wall
  std::string camera = "orbit:60,20,0.5";
  ParamFlags params;  // the seed's (the controller's) setting; passes render its reference params
  std::string strides = "1,2,3,4,5,6,8";
  std::uint32_t repeat = 3;
  std::optional<std::string> json_out;
  GpuOptions gpu;
};

CLI::App* add_refine_bench_command(CLI::App& app, RefineBenchOptions& options);
int run_refine_bench_command(const RefineBenchOptions& options);

}  // namespace voltune
