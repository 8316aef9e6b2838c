// voltune-head: the head node. `run` drives a batch session on the wall;
// `export-csv` turns JSON Lines records into CSV.
#include <exception>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>

#include "common/cli_suggestions.hpp"
#include "common/record_store.hpp"
#include "head/wall/demo.hpp"
#include "head/gui/gui_command.hpp"
#include "head/wall/keygen_command.hpp"
#include "head/wall/lock_bench.hpp"
#include "head/wall/run_command.hpp"
#include "head/study/sweep_command.hpp"
#include "head/study/tune_command.hpp"

namespace {
int run_main(int argc, char** argv);
}  // namespace

// The commands report expected failures themselves; this is the net under
// them, so nothing ends in an abort.
int main(int argc, char** argv) {
  try {
    return run_main(argc, argv);
  } catch (const std::bad_alloc&) {
    std::cerr << "voltune-head: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "voltune-head: unexpected error: " << e.what() << "\n";
    return 1;
  }
}

namespace {

int run_main(int argc, char** argv) {
  CLI::App app{"voltune-head: drives the display daemons of a powerwall and collects their metrics"};
  bool demo = false;
  std::string demo_out = "out/demo";
  app.add_flag("--demo", demo, "Start configs/local-5x1.json's daemons here, run configs/demo-session.json, stop them");
  app.add_option("--demo-out", demo_out, "Output folder of --demo")->capture_default_str();
  bool no_gui = false;
  app.add_flag("--no-gui", no_gui, "--demo: the batch session even where a display is available");
  app.require_subcommand(0, 1);
  voltune::RunCommandOptions run;
  CLI::App* run_cmd = voltune::add_run_command(app, run);
  voltune::gui::GuiOptions gui;
  CLI::App* gui_cmd = voltune::gui::add_gui_command(app, gui);
  voltune::KeygenOptions keygen;
  CLI::App* keygen_cmd = voltune::add_keygen_command(app, keygen);
  voltune::LockBenchOptions lock_bench;
  CLI::App* lock_bench_cmd = voltune::add_lock_bench_command(app, lock_bench);
  voltune::sweep::SweepCommandOptions sweep;
  CLI::App* sweep_cmd = voltune::sweep::add_sweep_command(app, sweep);
  voltune::tune::TuneCommandOptions tune;
  CLI::App* tune_cmd = voltune::tune::add_tune_command(app, tune);

  std::string csv_in, csv_out;
  CLI::App* csv_cmd = app.add_subcommand("export-csv", "Write the records of a JSON Lines file as CSV (pandas-ready)");
  csv_cmd->add_option("--in", csv_in, "metrics.jsonl")->required();
  csv_cmd->add_option("--out", csv_out, "metrics.csv")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    for (const auto& line : voltune::cli_suggestions(app, argc, argv)) std::cerr << line << "\n";
    return 2;
  }
  if (demo && !no_gui && voltune::gui::display_available()) {
    // With a display, the demo is the GUI on the local wall (docs/gui.md).
    gui.demo = true;
    gui.out_dir = demo_out;
    return voltune::gui::run_gui_command(gui);
  }
  if (demo) return voltune::run_demo(demo_out);
  if (gui_cmd->parsed()) return voltune::gui::run_gui_command(gui);
  if (run_cmd->parsed()) return voltune::run_run_command(run);
  if (lock_bench_cmd->parsed()) return voltune::run_lock_bench(lock_bench);
  if (keygen_cmd->parsed()) return voltune::run_keygen(keygen);
  if (sweep_cmd->parsed()) return voltune::sweep::run_sweep_command(sweep);
  if (tune_cmd->parsed()) return voltune::tune::run_tune_command(tune);
  if (csv_cmd->parsed()) {
    auto records = voltune::read_records(csv_in);
    if (!records) {
      std::cerr << "voltune-head export-csv: " << records.error().message << "\n";
      return 2;
    }
    for (const auto& skipped : records->skipped) std::cerr << "voltune-head export-csv: skipped " << skipped << "\n";
    if (auto s = voltune::write_csv(csv_out, records->records); !s) {
      std::cerr << "voltune-head export-csv: " << s.error().message << "\n";
      return 1;
    }
    std::cout << "voltune-head: wrote " << records->records.size() << " records to " << csv_out << "\n";
    return 0;
  }
  std::cerr << app.help();
  return 2;
}

}  // namespace
