#pragma once
// `voltune-display export-tf`: writes a transfer function (a preset name,
// voltune's own JSON file or a ParaView preset file, as --tf takes it) as a
// ParaView JSON colour-map preset file, which ParaView's "Choose Preset"
// dialog imports (common/paraview_tf.hpp). No Vulkan device is needed.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace voltune {

struct ExportTfCommandOptions {
  std::string tf;                    // spec, as for render --tf
  std::string out;                   // FILE.json
  std::optional<std::string> range;  // LO,HI: positions in these data units instead of [0, 1]
  std::optional<std::string> name;   // the preset's "Name" (default: the TF's name)
};

CLI::App* add_export_tf_command(CLI::App& app, ExportTfCommandOptions& options);
// Returns the process exit code (0 ok, 2 bad input or an unwritable output).
int run_export_tf_command(const ExportTfCommandOptions& options);

}  // namespace voltune
