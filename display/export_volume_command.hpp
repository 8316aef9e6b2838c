#pragma once
// `voltune-display export-volume`: writes the voxels of any volume spec or
// file as a headerless raw file plus the JSON sidecar that the raw loader
// reads (FILE.raw.json), so other programs (VTK, scripts/bench-vs-vtk.py)
// can load exactly the volume voltune renders.
#include <string>

#include <CLI/CLI.hpp>

namespace voltune {

struct ExportVolumeCommandOptions {
  std::string volume;  // spec or file, as for render
  std::string out;     // FILE.raw; the sidecar goes to FILE.raw.json
};

CLI::App* add_export_volume_command(CLI::App& app, ExportVolumeCommandOptions& options);
// Returns the process exit code (0 ok, 2 bad input or an unwritable output).
int run_export_volume_command(const ExportVolumeCommandOptions& options);

}  // namespace voltune
