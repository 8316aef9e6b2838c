#include "display/export_volume_command.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/volume_io.hpp"

namespace voltune {

CLI::App* add_export_volume_command(CLI::App& app, ExportVolumeCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "export-volume", "Write a volume's voxels as headerless raw + JSON sidecar (FILE.raw.json)");
  cmd->add_option("--volume", o.volume, volume_spec_help())
      ->required();
  cmd->add_option("--out", o.out, "Output raw file; the sidecar is written to OUT.json")->required();
  return cmd;
}

namespace {

struct Failure {
  std::string message;
};

// The source type the raw loader must be told to get the same Volume back.
struct Encoded {
  std::string type;
  std::vector<std::byte> bytes;  // native byte order
};

Encoded encode(const Volume& v) {
  switch (v.type) {
    case VoxelType::UInt8:
      return {"uint8", v.voxels};
    case VoxelType::Float32:
      return {"float32", v.voxels};
    case VoxelType::UInt16:
      break;
  }
  if (v.source_offset == 0.0) return {"uint16", v.voxels};
  // int16 sources are stored as s + 32768: undo the offset so the raw loader,
  // reading int16, stores exactly the same values again.
  std::vector<std::byte> bytes(v.voxels.size());
  for (std::size_t i = 0; i < v.voxel_count(); ++i) {
    std::uint16_t stored = 0;
    std::memcpy(&stored, v.voxels.data() + 2 * i, 2);
    const auto source = static_cast<std::int16_t>(static_cast<int>(stored) - 32768);
    std::memcpy(bytes.data() + 2 * i, &source, 2);
  }
  return {"int16", std::move(bytes)};
}

// The range the raw loader will normalise by: min and max of the source values.
std::pair<double, double> data_range(const Volume& v) {
  double lo = 0.0, hi = 0.0;
  const std::size_t n = v.voxel_count();
  if (n == 0) return {lo, hi};
  auto scan = [&](auto read) {
    lo = hi = read(0);
    for (std::size_t i = 1; i < n; ++i) {
      const double x = read(i);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  };
  const std::byte* p = v.voxels.data();
  switch (v.type) {
    case VoxelType::UInt8:
      scan([&](std::size_t i) { return static_cast<double>(std::to_integer<std::uint8_t>(p[i])); });
      break;
    case VoxelType::UInt16:
      scan([&](std::size_t i) {
        std::uint16_t s = 0;
        std::memcpy(&s, p + 2 * i, 2);
        return static_cast<double>(s) + v.source_offset;
      });
      break;
    case VoxelType::Float32:
      scan([&](std::size_t i) {
        float f = 0.0f;
        std::memcpy(&f, p + 4 * i, 4);
        return static_cast<double>(f);
      });
      break;
  }
  return {lo, hi};
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void write_file(const std::string& path, const void* data, std::size_t size) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Failure{"cannot write '" + path + "': it is a directory"};
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::filesystem::create_directories(parent, ec);
    if (ec) throw Failure{"cannot create the folder of '" + path + "': " + ec.message()};
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Failure{"cannot open '" + path + "' for writing: " + std::strerror(errno)};
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) throw Failure{"could not write all " + std::to_string(size) + " bytes to '" + path + "'"};
}

}  // namespace

int run_export_volume_command(const ExportVolumeCommandOptions& o) {
  try {
    const std::string ext = lower_extension(o.out);
    if (ext == ".nrrd" || ext == ".nhdr" || ext == ".mhd" || ext == ".mha") {
      throw Failure{"--out '" + o.out + "': a " + ext +
                    " name would be read back as that format, not as raw voxels; use e.g. a .raw name"};
    }
    if (o.out.empty()) throw Failure{"--out must not be empty"};
    auto volume = load_volume(o.volume);
    if (!volume) throw Failure{volume.error().message};
    const Encoded encoded = encode(*volume);
    const auto [lo, hi] = data_range(*volume);

    const std::string sidecar = o.out + ".json";
    const nlohmann::json layout = {
        {"dims", {volume->dims[0], volume->dims[1], volume->dims[2]}},
        {"type", encoded.type},
        {"spacing", {volume->spacing.x, volume->spacing.y, volume->spacing.z}},
        {"endian", std::endian::native == std::endian::big ? "big" : "little"},
        // Informational (the raw loader reads only the keys above): what the
        // voxels are and the range voltune normalised them by for the
        // transfer function, normalised = (value - min) / (max - min).
        {"source", o.volume},
        {"value_range", {volume->value_min, volume->value_max}},
        {"data_range", {lo, hi}}};
    write_file(o.out, encoded.bytes.data(), encoded.bytes.size());
    const std::string text = layout.dump(2) + "\n";
    write_file(sidecar, text.data(), text.size());

    std::printf("voltune-display: wrote %s (%ux%ux%u %s, %zu bytes) and %s\n", o.out.c_str(), volume->dims[0],
                volume->dims[1], volume->dims[2], encoded.type.c_str(), encoded.bytes.size(), sidecar.c_str());
    if (lo != volume->value_min || hi != volume->value_max) {
      // The raw loader normalises by the data's own range; say so when that
      // is not the range this volume was normalised by.
      std::printf("  note: '%s' is normalised by [%g, %g] but its voxels span [%g, %g]; the raw file "
                  "loaded back normalises by [%g, %g]\n",
                  o.volume.c_str(), volume->value_min, volume->value_max, lo, hi, lo, hi);
    }
    return 0;
  } catch (const Failure& e) {
    std::cerr << "voltune-display export-volume: " << e.message << "\n";
    return 2;
  }
}

}  // namespace voltune
