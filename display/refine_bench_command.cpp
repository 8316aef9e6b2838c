#include "display/refine_bench_command.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/camera.hpp"
#include "common/protocol.hpp"
#include "common/refinement.hpp"
#include "common/statistics.hpp"
#include "common/transfer_function.hpp"
#include "common/volume_io.hpp"
#include "display/raycaster.hpp"
#include "common/gpu/check.hpp"

namespace voltune {

CLI::App* add_refine_bench_command(CLI::App& app, RefineBenchOptions& o) {
  CLI::App* cmd = app.add_subcommand("bench-refine", "Measure refinement at rest against one reference frame");
  cmd->add_option("--volume", o.volume, voltune::volume_spec_help())->capture_default_str();
  cmd->add_option("--tf", o.tf, "Transfer function: " + voltune::transfer_function_help());
  cmd->add_option("--width", o.width, "Tile width")->capture_default_str()->check(CLI::Range(1u, 65536u));
  cmd->add_option("--height", o.height, "Tile height")->capture_default_str()->check(CLI::Range(1u, 65536u));
  cmd->add_option("--camera", o.camera, "orbit:AZ,EL[,DIST] or FILE.json")->capture_default_str();
  o.params.add_to(*cmd);
  cmd->add_option("--strides", o.strides, "Comma-separated strides (1..8)")->capture_default_str();
  cmd->add_option("--repeat", o.repeat, "Rounds (after one warm-up)")->capture_default_str()->check(CLI::Range(1u, 100u));
  cmd->add_option("--json", o.json_out, "Also write the figures as JSON");
  cmd->add_option("--device", o.gpu.device, "Vulkan device: index or name substring");
  cmd->add_flag("--validate", o.gpu.validation, "Enable the Vulkan validation layer");
  return cmd;
}

namespace {

int fail(const std::string& message, int code) {
  std::cerr << "voltune-display bench-refine: " << message << "\n";
  return code;
}

}  // namespace

int run_refine_bench_command(const RefineBenchOptions& o) {
  auto given = o.params.apply(RenderParams{});
  if (!given) return fail(given.error().message, 2);
  const RenderParams seed_params = *given;
  const RenderParams reference = reference_params(seed_params);
  std::vector<std::uint32_t> strides;
  std::stringstream list(o.strides);
  for (std::string s; std::getline(list, s, ',');) {
    char* end = nullptr;
    const unsigned long v = std::strtoul(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < 1 || v > protocol::kMaxRefineStride) {
      return fail("--strides: '" + s + "' is not a stride in 1.." + std::to_string(protocol::kMaxRefineStride), 2);
    }
    strides.push_back(static_cast<std::uint32_t>(v));
  }
  if (strides.empty()) return fail("--strides is empty", 2);
  auto volume = load_volume(o.volume);
  if (!volume) return fail(volume.error().message, 2);
  auto tf = load_transfer_function(o.tf ? *o.tf : default_preset_for(o.volume));
  if (!tf) return fail(tf.error().message, 2);
  auto camera = parse_camera_spec(o.camera, centred_box(volume->extent()));
  if (!camera) return fail(camera.error().message, 2);
  try {
    auto gpu = create_gpu_context(o.gpu);
    if (!gpu) return fail(gpu.error().message, 1);
    RayCaster caster((*gpu)->device);
    if (auto s = caster.set_volume(*volume); !s) return fail(s.error().message, 2);
    caster.set_transfer_function(*tf);
    const TileView view{o.width, o.height, {0, 0, o.width, o.height}};
    const auto time_of = [](const FrameResult& r) { return r.timings.time_ms.value_or(r.timings.frame_ms); };

    struct Row {
      std::vector<double> passes_time, passes_frame, slowest;
      bool exact = true;
    };
    std::vector<Row> rows(strides.size());
    std::vector<double> ref_time, ref_frame;
    for (std::uint32_t round = 0; round <= o.repeat; ++round) {  // round 0 warms up
      auto ref = caster.render(*camera, view, reference);
      if (!ref) return fail(ref.error().message, 2);
      if (round > 0) {
        ref_time.push_back(time_of(*ref));
        ref_frame.push_back(ref->timings.frame_ms);
      }
      for (std::size_t i = 0; i < strides.size(); ++i) {
        RenderOptions seed;
        seed.seed_refinement = true;
        if (auto r = caster.render(*camera, view, seed_params, seed); !r) return fail(r.error().message, 2);
        double sum_time = 0.0, sum_frame = 0.0, slowest = 0.0;
        ImageRGBA8 last;
        const std::uint32_t s = strides[i];
        for (std::uint32_t k = 0; k < s * s; ++k) {
          RenderOptions pass;
          pass.interleave = RenderOptions::Interleave{s, refine_offset(s, k)};
          auto r = caster.render(*camera, view, reference, pass);
          if (!r) return fail(r.error().message, 2);
          sum_time += time_of(*r);
          sum_frame += r->timings.frame_ms;
          slowest = std::max(slowest, time_of(*r));
          if (k + 1 == s * s) last = std::move(r->image);
        }
        rows[i].exact = rows[i].exact && last == ref->image;
        if (round > 0) {
          rows[i].passes_time.push_back(sum_time);
          rows[i].passes_frame.push_back(sum_frame);
          rows[i].slowest.push_back(slowest);
        }
      }
    }
    const double t_ref = median(ref_time), f_ref = median(ref_frame);
    std::printf("# voltune-display bench-refine: %s, %ux%u, %s; seed %s, passes of the reference %s\n",
                o.volume.c_str(), o.width, o.height, o.camera.c_str(), params_label(seed_params).c_str(),
                params_label(reference).c_str());
    std::printf("# device %s (CPU devices: %u worker threads); medians of %u rounds; reference frame: time_ms %.1f, "
                "frame_ms %.1f\n\n",
                (*gpu)->device.info().name.c_str(), vk::cpu_device_threads(), o.repeat, t_ref, f_ref);
    std::printf("| stride | passes | sum of time_ms | / reference | sum of frame_ms | / reference | slowest pass time_ms | "
                "ends on the reference |\n|---|---|---|---|---|---|---|---|\n");
    nlohmann::json out = {{"volume", o.volume}, {"width", o.width}, {"height", o.height}, {"camera", o.camera},
                          {"device", (*gpu)->device.info().name}, {"repeat", o.repeat},
                          {"reference_time_ms", t_ref}, {"reference_frame_ms", f_ref}, {"strides", nlohmann::json::array()}};
    for (std::size_t i = 0; i < strides.size(); ++i) {
      const double t = median(rows[i].passes_time), f = median(rows[i].passes_frame), sl = median(rows[i].slowest);
      std::printf("| %u | %u | %.1f | %.2f | %.1f | %.2f | %.1f | %s |\n", strides[i], strides[i] * strides[i], t,
                  t / t_ref, f, f / f_ref, sl, rows[i].exact ? "yes" : "NO");
      out["strides"].push_back({{"stride", strides[i]}, {"passes_time_ms", t}, {"passes_frame_ms", f},
                                {"slowest_pass_time_ms", sl}, {"ratio_time", t / t_ref}, {"ratio_frame", f / f_ref},
                                {"exact", rows[i].exact}});
    }
    if (o.json_out) std::ofstream(*o.json_out) << out.dump(2) << "\n";
    if ((*gpu)->instance.validation_messages() > 0) {
      return fail("the validation layer reported " + std::to_string((*gpu)->instance.validation_messages()) +
                      " message(s)", 1);
    }
    const bool all_exact = std::all_of(rows.begin(), rows.end(), [](const Row& r) { return r.exact; });
    return all_exact ? 0 : 1;
  } catch (const vk::VulkanError& e) {
    return fail(std::string("Vulkan error: ") + e.what(), 1);
  }
}

}  // namespace voltune
