#include "display/compare_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/image.hpp"
#include "common/image_quality.hpp"

namespace voltune {

CLI::App* add_compare_command(CLI::App& app, CompareCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand("compare", "PSNR, SSIM and MS-SSIM of A.png against B.png (same size)");
  cmd->add_option("A", o.a, "Image to judge (PNG)")->required();
  cmd->add_option("B", o.b, "Reference image (PNG) of the same size")->required();
  cmd->add_option("--json", o.json, "Also write the figures as JSON (PSNR of identical images: \"inf\")");
  return cmd;
}

namespace {

struct Failure {
  std::string message;
};

ImageRGBA8 load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Failure{"no such file '" + path + "'"};
  if (std::filesystem::is_directory(path, ec)) throw Failure{"'" + path + "' is a directory, not a PNG"};
  auto image = read_png(path);
  if (!image) throw Failure{image.error().message};
  return std::move(image).value();
}

nlohmann::json number_or_inf(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

}  // namespace

int run_compare_command(const CompareCommandOptions& o) {
  try {
    const ImageRGBA8 a = load(o.a);
    const ImageRGBA8 b = load(o.b);
    if (a.width != b.width || a.height != b.height) {
      throw Failure{"'" + o.a + "' is " + std::to_string(a.width) + "x" + std::to_string(a.height) + " but '" +
                    o.b + "' is " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                    ": images must have the same size"};
    }
    auto quality = compare_images(a, b);
    if (!quality) throw Failure{quality.error().message};
    const ImageQuality& q = *quality;

    std::printf("compare: %s vs %s (%ux%u)\n", o.a.c_str(), o.b.c_str(), a.width, a.height);
    if (std::isinf(q.psnr)) {
      std::printf("  psnr   inf dB (identical RGB)\n");
    } else {
      std::printf("  psnr   %.3f dB\n", q.psnr);
    }
    std::printf("  ssim   %.6f\n", q.msssim.ssim);
    std::printf("  mssim  %.6f (%d scale%s%s)\n", q.msssim.mssim, q.msssim.scales, q.msssim.scales == 1 ? "" : "s",
                q.msssim.reduced ? ", reduced: image too small for 5" : "");

    if (o.json) {
      const nlohmann::json out = {{"a", o.a},
                                  {"b", o.b},
                                  {"width", a.width},
                                  {"height", a.height},
                                  {"psnr", number_or_inf(q.psnr)},
                                  {"ssim", q.msssim.ssim},
                                  {"mssim", q.msssim.mssim},
                                  {"mssim_scales", q.msssim.scales},
                                  {"mssim_reduced", q.msssim.reduced}};
      std::error_code ec;
      const auto parent = std::filesystem::path(*o.json).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent, ec);
      std::ofstream file(*o.json);
      if (!file) throw Failure{"cannot write JSON file '" + *o.json + "'"};
      file << out.dump(2) << "\n";
      file.close();
      if (!file) throw Failure{"could not write JSON file '" + *o.json + "'"};
    }
    return 0;
  } catch (const Failure& e) {
    std::cerr << "voltune-display compare: " << e.message << "\n";
    return 2;
  }
}

}  // namespace voltune
