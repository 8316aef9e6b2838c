#include "display/bench_command.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/camera.hpp"
#include "common/statistics.hpp"
#include "common/transfer_function.hpp"
#include "common/volume_io.hpp"
#include "display/raycaster.hpp"
#include "common/gpu/check.hpp"

namespace voltune {

CLI::App* add_bench_command(CLI::App& app, BenchCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand("bench", "Measure what each ray-caster effect costs (medians, ratios)");
  cmd->add_option("--volume", o.volume, voltune::volume_spec_help())->capture_default_str();
  cmd->add_option("--tf", o.tf, "Transfer function: " + voltune::transfer_function_help());
  cmd->add_option("--width", o.width, "Image width")->capture_default_str()->check(CLI::Range(1u, 65536u));
  cmd->add_option("--height", o.height, "Image height")->capture_default_str()->check(CLI::Range(1u, 65536u));
  cmd->add_option("--camera", o.camera, "orbit:AZ,EL[,DIST] or FILE.json")->capture_default_str();
  o.params.add_to(*cmd);  // the base every variant modifies: the table's flags
  cmd->add_option("--repeat", o.repeat, "Timed frames per variant (after one warm-up)")->capture_default_str()
      ->check(CLI::Range(1u, 1000u));
  cmd->add_option("--variants", o.variants,
                  "Comma-separated variants, each modifiers joined by '+': a switch of the table as its flag "
                  "without dashes (each of the Render parameters below: no-shading, no-ess-grid, no-opacity-table, ...), a choice by name "
                  "(auto, central, precomputed), or all, plain, no-skip (no ess, adaptive, essGrid), paper (x n rule, "
                  "no essGrid, central gradients, opacity corrected per sample), no-counters, no-balance (identity workgroup order), split-loop "
                  "(search and composite in separate loops), row-lanes (8 invocations = a row of 8 pixels, not 4 x 2), pow-shininess (the highlight through pow even for a power-of-two shininess)")
      ->capture_default_str();
  cmd->add_option("--json", o.json_out, "Also write the figures as JSON");
  cmd->add_option("--device", o.gpu.device, "Vulkan device: index or name substring");
  cmd->add_flag("--validate", o.gpu.validation, "Enable the Vulkan validation layer");
  return cmd;
}

namespace {

// Modifiers beyond the table's switches and choices.
constexpr const char* kBenchModifiers =
    "all, plain, no-skip, paper, no-counters, no-balance, split-loop, row-lanes, pow-shininess";

// A table switch by its flag without dashes ("no-ess-grid"), or a choice by
// name ("central"): the same spelling as the render command's flags.
bool apply_param_modifier(const std::string& m, RenderParams& p) {
  for (const auto& row : render_param_table()) {
    if (row.kind == ParamKind::Bool && param_flag(row).substr(2) == m) {
      row.set(p, 0, row.get(RenderParams{}, 0) != 0.0 ? 0.0 : 1.0);
      return true;
    }
    for (std::size_t k = 0; row.kind == ParamKind::Choice && k < row.choices.size(); ++k) {
      if (row.choices[k] == m) {
        row.set(p, 0, static_cast<double>(k));
        return true;
      }
    }
  }
  return false;
}

struct Variant {
  std::string name;
  RenderParams params;
  RenderOptions options;
};

// One modifier of a variant name; names join modifiers with '+'
// ("paper+no-shading").
Status apply_modifier(const std::string& m, Variant& v) {
  RenderParams& p = v.params;
  if (apply_param_modifier(m, p) || m == "all") {
  } else if (m == "plain") {
    p.shading = p.ert = p.ess = p.adaptive = p.ess_grid = false;
    v.options.counters = false;
  } else if (m == "no-skip") {
    p.ess = p.adaptive = p.ess_grid = false;
  } else if (m == "paper") {
    // The paper's ray caster: x n skipping with backtracking, central
    // differences, the opacity correction per sample.
    p.ess = p.adaptive = true;
    p.ess_grid = p.opacity_table = false;
    p.gradients = GradientSource::Central;
  } else if (m == "no-counters") {
    v.options.counters = false;
  } else if (m == "no-balance") {
    v.options.balance_rows = false;
  } else if (m == "split-loop") {
    v.options.split_loop = true;
  } else if (m == "row-lanes") {
    v.options.footprint = false;
  } else if (m == "pow-shininess") {
    v.options.general_shininess = true;
  } else {
    std::string known;
    for (const auto& row : render_param_table()) {
      if (row.kind == ParamKind::Bool) known += param_flag(row).substr(2) + ", ";
      for (const auto c : row.choices) known += std::string(c) + ", ";
    }
    return make_error("unknown bench variant '" + m + "' (" + known + kBenchModifiers + "; join with '+')");
  }
  return ok_status();
}

Result<Variant> parse_variant(const std::string& name, const RenderParams& base) {
  Variant v{name, base, {}};
  std::stringstream parts(name);
  for (std::string m; std::getline(parts, m, '+');) {
    if (auto s = apply_modifier(m, v); !s) return s.error();
  }
  return v;
}

}  // namespace

int run_bench_command(const BenchCommandOptions& o) {
  auto given = o.params.apply(RenderParams{});
  if (!given) {
    std::cerr << "voltune-display bench: " << given.error().message << "\n";
    return 2;
  }
  const RenderParams base = *given;
  std::vector<Variant> variants;
  std::stringstream list(o.variants);
  for (std::string name; std::getline(list, name, ',');) {
    auto v = parse_variant(name, base);
    if (!v) {
      std::cerr << "voltune-display bench: " << v.error().message << "\n";
      return 2;
    }
    variants.push_back(*v);
  }
  if (variants.empty()) {
    std::cerr << "voltune-display bench: --variants is empty\n";
    return 2;
  }
  auto volume = load_volume(o.volume);
  if (!volume) {
    std::cerr << "voltune-display bench: " << volume.error().message << "\n";
    return 2;
  }
  auto tf = load_transfer_function(o.tf ? *o.tf : default_preset_for(o.volume));
  if (!tf) {
    std::cerr << "voltune-display bench: " << tf.error().message << "\n";
    return 2;
  }
  auto camera = parse_camera_spec(o.camera, centred_box(volume->extent()));
  if (!camera) {
    std::cerr << "voltune-display bench: " << camera.error().message << "\n";
    return 2;
  }
  try {
    auto gpu = create_gpu_context(o.gpu);
    if (!gpu) {
      std::cerr << "voltune-display bench: " << gpu.error().message << "\n";
      return 1;
    }
    RayCaster caster((*gpu)->device);
    if (auto s = caster.set_volume(*volume); !s) {
      std::cerr << "voltune-display bench: " << s.error().message << "\n";
      return 2;
    }
    caster.set_transfer_function(*tf);
    const TileView view{o.width, o.height, {0, 0, o.width, o.height}};

    std::vector<std::vector<double>> time_ms(variants.size()), frame_ms(variants.size());
    std::vector<std::string> compiled(variants.size());
    std::vector<std::optional<GpuCounters>> counters(variants.size());
    // Warm-up: the real shader compile happens at the first dispatch.
    for (std::size_t i = 0; i < variants.size(); ++i) {
      auto r = caster.render(*camera, view, variants[i].params, variants[i].options);
      if (!r) {
        std::cerr << "voltune-display bench: " << r.error().message << "\n";
        return 2;
      }
      compiled[i] = r->variant.variant.name();
      counters[i] = r->counters;
    }
    for (std::uint32_t round = 0; round < o.repeat; ++round) {
      for (std::size_t i = 0; i < variants.size(); ++i) {
        auto r = caster.render(*camera, view, variants[i].params, variants[i].options);
        frame_ms[i].push_back(r->timings.frame_ms);
        time_ms[i].push_back(r->timings.time_ms.value_or(r->timings.frame_ms));
      }
    }

    std::printf("# voltune-display bench: %s, %ux%u, %s, sampleDist %g, imageFactor %g\n", o.volume.c_str(),
                o.width, o.height, o.camera.c_str(), base.sample_dist, base.image_factor);
    std::printf("# device %s (CPU devices: %u worker threads); medians of %u frames, interleaved; ratio = "
                "time_ms / first variant's\n\n",
                (*gpu)->device.info().name.c_str(), vk::cpu_device_threads(), o.repeat);
    const auto mem = caster.memory_use();
    const auto mib = [](std::size_t b) { return static_cast<double>(b) / (1024.0 * 1024.0); };
    std::printf("# memory: volume %.1f MiB, precomputed gradients %.1f MiB (built in %.0f ms), occupancy grid "
                "%.1f KiB (%zu of %zu bricks empty under this transfer function)\n\n",
                mib(mem.volume_bytes), mib(mem.gradient_bytes), mem.gradient_build_ms,
                static_cast<double>(mem.occupancy_bytes) / 1024.0, mem.empty_bricks, mem.bricks);
    if (mem.preintegration_builds > 0) {
      std::printf("# pre-integration table: %.1f MiB, %zu built (one per sampleDist), the last in %.1f ms\n\n",
                  mib(mem.preintegration_bytes), mem.preintegration_builds, mem.preintegration_build_ms);
    }
    std::printf("| variant | compiled as | time_ms | min | max | frame_ms | ratio | samples | non_empty | "
                "M samples/s | ns/sample | useful M/s |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    nlohmann::json out = {{"volume", o.volume}, {"width", o.width}, {"height", o.height},
                          {"camera", o.camera}, {"device", (*gpu)->device.info().name},
                          {"repeat", o.repeat}, {"variants", nlohmann::json::array()},
                          {"memory", {{"volume_bytes", mem.volume_bytes}, {"gradient_bytes", mem.gradient_bytes},
                                      {"gradient_build_ms", mem.gradient_build_ms},
                                      {"occupancy_bytes", mem.occupancy_bytes}, {"bricks", mem.bricks},
                                      {"empty_bricks", mem.empty_bricks},
                                      {"preintegration_builds", mem.preintegration_builds},
                                      {"preintegration_build_ms", mem.preintegration_build_ms}}}};
    const double first = median(time_ms[0]);
    for (std::size_t i = 0; i < variants.size(); ++i) {
      const double t = median(time_ms[i]);
      const double mn = *std::min_element(time_ms[i].begin(), time_ms[i].end());
      const double mx = *std::max_element(time_ms[i].begin(), time_ms[i].end());
      const std::string samples = counters[i] ? std::to_string(counters[i]->samples) : "-";
      const std::string non_empty = counters[i] ? std::to_string(counters[i]->non_empty) : "-";
      // Rates from this variant's counters (the samples it really took) over its own time.
      char rate[32] = "-", ns[32] = "-", useful[32] = "-";
      if (counters[i] && counters[i]->samples > 0 && t > 0.0) {
        const auto n = static_cast<double>(counters[i]->samples);
        std::snprintf(rate, sizeof rate, "%.1f", n / (t * 1e3));
        std::snprintf(ns, sizeof ns, "%.2f", t * 1e6 / n);
        std::snprintf(useful, sizeof useful, "%.1f", static_cast<double>(counters[i]->non_empty) / (t * 1e3));
      }
      std::printf("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.3f | %s | %s | %s | %s | %s |\n",
                  variants[i].name.c_str(), compiled[i].c_str(), t, mn, mx, median(frame_ms[i]), t / first,
                  samples.c_str(), non_empty.c_str(), rate, ns, useful);
      out["variants"].push_back({{"name", variants[i].name}, {"compiled", compiled[i]},
                                 {"time_ms", t}, {"time_ms_min", mn}, {"time_ms_max", mx},
                                 {"frame_ms", median(frame_ms[i])}, {"ratio", t / first},
                                 {"samples", counters[i] ? nlohmann::json(counters[i]->samples) : nlohmann::json()},
                                 {"non_empty", counters[i] ? nlohmann::json(counters[i]->non_empty) : nlohmann::json()}});
      // Every timed frame, in order, so runs can be pooled (scripts/bench-vs-vtk.py).
      out["variants"].back()["time_ms_frames"] = time_ms[i];
      out["variants"].back()["frame_ms_frames"] = frame_ms[i];
    }
    if (o.json_out) std::ofstream(*o.json_out) << out.dump(2) << "\n";
    if ((*gpu)->instance.validation_messages() > 0) {
      std::cerr << "voltune-display bench: the validation layer reported " << (*gpu)->instance.validation_messages()
                << " message(s)\n";
      return 1;
    }
    return 0;
  } catch (const vk::VulkanError& e) {
    std::cerr << "voltune-display bench: Vulkan error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace voltune
