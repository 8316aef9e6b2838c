#include "display/export_tf_command.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/paraview_tf.hpp"
#include "common/text_values.hpp"
#include "common/transfer_function.hpp"

namespace voltune {

CLI::App* add_export_tf_command(CLI::App& app, ExportTfCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand("export-tf", "Write a transfer function as a ParaView JSON colour-map preset");
  cmd->add_option("--tf", o.tf, "Transfer function: " + transfer_function_help())
      ->required();
  cmd->add_option("--out", o.out, "Output ParaView preset file (JSON)")->required();
  cmd->add_option("--range", o.range,
                  "LO,HI: write positions in these data units (0 -> LO, 1 -> HI; negative: --range=-1000,3000)");
  cmd->add_option("--name", o.name, "The preset's Name (default: the transfer function's name)");
  return cmd;
}

namespace {

struct Failure {
  std::string message;
};

template <class T>
T require(Result<T> r) {
  if (!r) throw Failure{r.error().message};
  return std::move(r).value();
}

void write_text(const std::string& path, const std::string& text) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Failure{"cannot write '" + path + "': it is a directory"};
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::filesystem::create_directories(parent, ec);
    if (ec) throw Failure{"cannot create the folder of '" + path + "': " + ec.message()};
  }
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw Failure{"cannot open '" + path + "' for writing: " + std::strerror(errno)};
  out << text;
  out.close();
  if (!out) throw Failure{"could not write all of '" + path + "'"};
}

}  // namespace

int run_export_tf_command(const ExportTfCommandOptions& o) {
  try {
    if (o.out.empty()) throw Failure{"--out must not be empty"};
    ParaViewExportOptions options;
    if (o.range) {
      const auto lohi = require(parse_doubles(*o.range, ',', 2, "--range"));
      options.range = std::pair{lohi[0], lohi[1]};
    }
    if (o.name) options.name = *o.name;
    const TransferFunction tf = require(load_transfer_function(o.tf));
    const nlohmann::json preset = require(to_paraview_json(tf, options));
    write_text(o.out, preset.dump(2) + "\n");
    const std::size_t points = preset[0]["RGBPoints"].size() / 4;
    std::printf("voltune-display: wrote %s (ParaView preset '%s', %zu points over [%g, %g])\n", o.out.c_str(),
                preset[0]["Name"].get<std::string>().c_str(), points, options.range ? options.range->first : 0.0,
                options.range ? options.range->second : 1.0);
    return 0;
  } catch (const Failure& e) {
    std::cerr << "voltune-display export-tf: " << e.message << "\n";
    return 2;
  }
}

}  // namespace voltune
