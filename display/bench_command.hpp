#pragma once
// `voltune-display bench`: what each effect costs on this device. Renders the
// same view under a list of variants, interleaved round by round so drift of
// the machine hits all of them alike, and reports medians and ratios to the
// first variant, measured within this one run.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/param_flags.hpp"
#include "display/gpu_context.hpp"

namespace voltune {

struct BenchCommandOptions {
  std::string volume = "ml:256";
  std::optional<std::string> tf;
  std::uint32_t width = 1024, height = 1024;
  std::string camera = "orbit:30,20";
  ParamFlags params;  // the base of every variant
  std::uint32_t repeat = 5;
  std::string variants = "all,no-shading,no-ert,no-ess,no-adaptive,no-counters,plain";
  std::optional<std::string> json_out;
  GpuOptions gpu;
};

CLI::App* add_bench_command(CLI::App& app, BenchCommandOptions& options);
int run_bench_command(const BenchCommandOptions& options);

}  // namespace voltune
