// voltune-display: the display-node program. `render` draws one frame
// headless, `bench` measures the effects (`bench-refine` refinement at rest),
// `serve` is the wall daemon;
// `export-volume` writes a volume as raw + sidecar, `compare` scores two PNGs,
// `export-tf` writes a transfer function as a ParaView preset.
#include <exception>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>

#include "common/cli_suggestions.hpp"
#include "display/bench_command.hpp"
#include "display/compare_command.hpp"
#include "display/export_tf_command.hpp"
#include "display/export_volume_command.hpp"
#include "display/refine_bench_command.hpp"
#include "display/render_command.hpp"
#include "display/serve_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"voltune-display: ray casts one tile of a powerwall with Vulkan compute"};
  app.require_subcommand(1);
  voltune::RenderCommandOptions render;
  CLI::App* render_cmd = voltune::add_render_command(app, render);
  voltune::BenchCommandOptions bench;
  CLI::App* bench_cmd = voltune::add_bench_command(app, bench);
  voltune::RefineBenchOptions bench_refine;
  CLI::App* bench_refine_cmd = voltune::add_refine_bench_command(app, bench_refine);
  voltune::ServeCommandOptions serve;
  CLI::App* serve_cmd = voltune::add_serve_command(app, serve);
  voltune::ExportVolumeCommandOptions export_volume;
  CLI::App* export_volume_cmd = voltune::add_export_volume_command(app, export_volume);
  voltune::CompareCommandOptions compare;
  CLI::App* compare_cmd = voltune::add_compare_command(app, compare);
  voltune::ExportTfCommandOptions export_tf;
  CLI::App* export_tf_cmd = voltune::add_export_tf_command(app, export_tf);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    for (const auto& line : voltune::cli_suggestions(app, argc, argv)) std::cerr << line << "\n";
    return 2;  // every bad flag or value is bad input
  }
  // The commands report expected failures themselves; this is the net under
  // them, so nothing ends in an abort (e.g. out of memory on a valid volume).
  try {
    if (render_cmd->parsed()) return voltune::run_render_command(render);
    if (bench_cmd->parsed()) return voltune::run_bench_command(bench);
    if (bench_refine_cmd->parsed()) return voltune::run_refine_bench_command(bench_refine);
    if (serve_cmd->parsed()) return voltune::run_serve_command(serve);
    if (export_volume_cmd->parsed()) return voltune::run_export_volume_command(export_volume);
    if (compare_cmd->parsed()) return voltune::run_compare_command(compare);
    if (export_tf_cmd->parsed()) return voltune::run_export_tf_command(export_tf);
  } catch (const std::bad_alloc&) {
    std::cerr << "voltune-display: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "voltune-display: unexpected error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
