#pragma once
// `voltune-display compare A.png B.png`: PSNR (RGB), SSIM and MS-SSIM (luma)
// of two PNGs of the same size (common/image_quality.hpp), B taken as the
// reference. No Vulkan device is needed.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace voltune {

struct CompareCommandOptions {
  std::string a;                    // test image
  std::string b;                    // reference image
  std::optional<std::string> json;  // also write the figures here
};

CLI::App* add_compare_command(CLI::App& app, CompareCommandOptions& options);
// Returns the process exit code (0 ok, 2 bad input: missing, unreadable or
// differently sized images, unwritable JSON).
int run_compare_command(const CompareCommandOptions& options);

}  // namespace voltune
