#include "display/render_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/camera.hpp"
#include "common/statistics.hpp"
#include "common/text_values.hpp"
#include "common/transfer_function.hpp"
#include "common/volume_io.hpp"
#include "common/image_quality.hpp"
#include "common/record_store.hpp"
#include "display/frame_record.hpp"
#include "display/reference.hpp"
#include "display/raycaster.hpp"
#include "common/gpu/check.hpp"

namespace voltune {

CLI::App* add_render_command(CLI::App& app, RenderCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand("render", "Render one frame of a tile (or the whole image) to PNG + JSON");
  cmd->add_option("--volume", o.volume, volume_spec_help())
      ->capture_default_str();
  cmd->add_option("--raw-dims", o.raw_dims, "Raw files: dimensions WxHxD");
  cmd->add_option("--raw-type", o.raw_type, "Raw files: uint8 | uint16 | int16 | float32");
  cmd->add_option("--raw-spacing", o.raw_spacing, "Raw files: voxel spacing SX,SY,SZ (default 1,1,1)");
  cmd->add_flag("--raw-big-endian", o.raw_big_endian, "Raw files: big-endian voxels");
  cmd->add_option("--tf", o.tf, "Transfer function (default: chosen by the volume): " + transfer_function_help());
  cmd->add_option("--width", o.width, "Image width when no --tile is given")->capture_default_str()
      ->check(CLI::Range(1u, 65536u));
  cmd->add_option("--height", o.height, "Image height when no --tile is given")->capture_default_str()
      ->check(CLI::Range(1u, 65536u));
  cmd->add_option("--tile", o.tile, "Tile X,Y,W,H in wall pixels (needs --wall-size)");
  cmd->add_option("--wall-size", o.wall_size, "Wall size W,H in pixels");
  cmd->add_option("--camera", o.camera, "orbit:AZ,EL[,DIST] (degrees; DIST in fit distances) or FILE.json")
      ->capture_default_str();
  o.params.add_to(*cmd);  // every render parameter, from the table
  cmd->add_flag("--no-counters", o.no_counters, "Compile the metric counters out");
  cmd->add_option("--repeat", o.repeat, "Render N more timed frames after the first (warm-up) one")
      ->capture_default_str();
  cmd->add_option("--out", o.out, "Output PNG")->capture_default_str();
  cmd->add_option("--metrics", o.metrics, "Output JSON record (FILE.jsonl: append one line)");
  cmd->add_flag("--with-reference", o.with_reference,
                "Render (or take from the cache) the high-quality reference of this view; fill psnr/mssim");
  cmd->add_option("--compare-to", o.compare_to, "Compare against this PNG (same size) instead of a reference");
  cmd->add_option("--reference-out", o.reference_out, "Write the reference image used to this PNG");
  o.reference_cache = default_reference_cache();
  cmd->add_option("--reference-cache", o.reference_cache, "Folder of cached references ('none': no disk cache)")
      ->capture_default_str();
  cmd->add_option("--reference-sample-dist", o.reference_sample_dist, "sampleDist of the reference")
      ->capture_default_str();
  cmd->add_option("--device", o.gpu.device, "Vulkan device: index or name substring (or VOLTUNE_DEVICE)");
  cmd->add_flag("--validate", o.gpu.validation, "Enable the Vulkan validation layer (or VOLTUNE_VALIDATION=1)");
  return cmd;
}

namespace {

struct BadInput {
  std::string message;
};

template <class T>
T require(Result<T> r) {
  if (!r) throw BadInput{r.error().message};
  return std::move(r).value();
}

RawOptions raw_options(const RenderCommandOptions& o) {
  RawOptions raw;
  if (o.raw_dims) {
    const auto d = require(parse_uints(*o.raw_dims, 'x', 3, "--raw-dims"));
    raw.dims = std::array<std::uint32_t, 3>{d[0], d[1], d[2]};
  }
  if (o.raw_type) raw.type = require(parse_source_type(*o.raw_type));
  if (o.raw_spacing) {
    const auto s = require(parse_doubles(*o.raw_spacing, ',', 3, "--raw-spacing"));
    if (std::any_of(s.begin(), s.end(), [](double v) { return !(v > 0.0); })) {
      throw BadInput{"--raw-spacing: every spacing must be > 0"};
    }
    raw.spacing = {s[0], s[1], s[2]};
  }
  raw.big_endian = o.raw_big_endian;
  return raw;
}

TileView tile_view(const RenderCommandOptions& o) {
  TileView view;
  if (o.tile || o.wall_size) {
    if (!o.tile || !o.wall_size) throw BadInput{"--tile and --wall-size go together"};
    const auto w = require(parse_uints(*o.wall_size, ',', 2, "--wall-size"));
    const auto t = require(parse_uints(*o.tile, ',', 4, "--tile"));
    view = {w[0], w[1], {t[0], t[1], t[2], t[3]}};
  } else {
    view = {o.width, o.height, {0, 0, o.width, o.height}};
  }
  if (auto s = validate(view); !s) throw BadInput{s.error().message};
  return view;
}

RenderParams render_params(const RenderCommandOptions& o) { return require(o.params.apply(RenderParams{})); }


}  // namespace

int run_render_command(const RenderCommandOptions& o) {
  try {
    const TileView view = tile_view(o);
    const RenderParams params = render_params(o);
    const Volume volume = require(load_volume(o.volume, raw_options(o)));
    const TransferFunction tf = require(load_transfer_function(o.tf ? *o.tf : default_preset_for(o.volume)));
    const Camera camera = require(parse_camera_spec(o.camera, centred_box(volume.extent())));

    auto gpu = create_gpu_context(o.gpu);
    if (!gpu) {
      std::cerr << "voltune-display: " << gpu.error().message << "\n";
      return 1;
    }
    RayCaster caster((*gpu)->device);
    if (auto s = caster.set_volume(volume); !s) throw BadInput{s.error().message};
    caster.set_transfer_function(tf);

    const RenderOptions options{!o.no_counters, true};
    FrameResult frame = require(caster.render(camera, view, params, options));
    std::vector<double> frame_ms{frame.timings.frame_ms}, time_ms;
    if (frame.timings.time_ms) time_ms.push_back(*frame.timings.time_ms);
    if (o.repeat > 0) {
      frame_ms.clear();
      time_ms.clear();
      for (std::uint32_t i = 0; i < o.repeat; ++i) {
        frame = require(caster.render(camera, view, params, options));
        frame_ms.push_back(frame.timings.frame_ms);
        if (frame.timings.time_ms) time_ms.push_back(*frame.timings.time_ms);
      }
    }
    if (auto s = write_png(o.out, frame.image); !s) throw BadInput{s.error().message};

    const RecordContext context{"local", 0, o.volume, tf.name, camera, view, params};
    MetricRecord record = make_record(frame, (*gpu)->device.info(), context);
    record.tf_fingerprint = tf_fingerprint_hex(tf);
    record.frames = static_cast<std::uint32_t>(frame_ms.size());
    record.frame_ms = median(frame_ms);
    record.frame_ms_min = *std::min_element(frame_ms.begin(), frame_ms.end());
    record.frame_ms_max = *std::max_element(frame_ms.begin(), frame_ms.end());
    if (!time_ms.empty()) {
      record.time_ms = median(time_ms);
      record.time_ms_min = *std::min_element(time_ms.begin(), time_ms.end());
      record.time_ms_max = *std::max_element(time_ms.begin(), time_ms.end());
    }

    std::optional<ImageRGBA8> reference;
    if (o.compare_to) {
      reference = require(read_png(*o.compare_to));
      record.reference = *o.compare_to;
    } else if (o.with_reference) {
      RenderParams ref_params = reference_params(params);
      ref_params.sample_dist = o.reference_sample_dist;
      if (auto s = validate(ref_params); !s) throw BadInput{"--reference-sample-dist: " + s.error().message};
      ReferenceCache cache(o.reference_cache == "none" ? std::string{} : o.reference_cache);
      const bool tty = isatty(fileno(stderr)) != 0;
      int last_quarter = -1;
      auto ref = require(cache.get(caster, tf, camera, view, ref_params, [&](double done) {
        if (tty) {
          std::fprintf(stderr, "\rreference: %3.0f %%", 100.0 * done);
          if (done >= 1.0) std::fprintf(stderr, "\n");
        } else if (static_cast<int>(done * 4) > last_quarter) {
          last_quarter = static_cast<int>(done * 4);
          std::fprintf(stderr, "reference: %3.0f %%\n", 100.0 * done);
        }
      }));
      record.reference = "cache:" + ref.key;
      record.reference_ms = ref.render_ms;
      record.reference_tf = ref.tf;
      reference = std::move(ref.image);
    }
    if (reference) {
      if (reference->width != frame.image.width || reference->height != frame.image.height) {
        throw BadInput{"reference image is " + std::to_string(reference->width) + "x" +
                       std::to_string(reference->height) + " but the frame is " +
                       std::to_string(frame.image.width) + "x" + std::to_string(frame.image.height)};
      }
      const auto quality_start = std::chrono::steady_clock::now();
      set_quality(record, require(compare_images(frame.image, *reference)));
      record.breakdown.quality_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - quality_start).count();
      if (o.reference_out) {
        if (auto s = write_png(*o.reference_out, *reference); !s) throw BadInput{s.error().message};
      }
    } else if (o.reference_out) {
      throw BadInput{"--reference-out needs --with-reference or --compare-to"};
    }

    if (o.metrics && o.metrics->ends_with(".jsonl")) {
      auto writer = require(RecordWriter::open(*o.metrics));  // appends one line
      if (auto s = writer.append(record); !s) throw BadInput{s.error().message};
    } else if (o.metrics) {
      std::error_code ec;
      const auto parent = std::filesystem::path(*o.metrics).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent, ec);
      std::ofstream out(*o.metrics);
      if (!out) throw BadInput{"cannot write metrics file '" + *o.metrics + "'"};
      out << to_json(record).dump(2) << "\n";
    }
    std::printf("voltune-display: wrote %s (%ux%u)%s%s\n", o.out.c_str(), frame.image.width, frame.image.height,
                o.metrics ? " and " : "", o.metrics ? o.metrics->c_str() : "");
    // Without --repeat the one frame is the first, whose frame_ms includes
    // building the shader variant's pipeline (seconds on a CPU device).
    if (o.repeat > 0) {
      std::printf("  device %s, variant %s, frame_ms %.2f (median of %u)", record.device.c_str(),
                  record.variant.c_str(), record.frame_ms, record.frames);
    } else {
      std::printf("  device %s, variant %s, frame_ms %.2f (the first frame: includes the pipeline compile; "
                  "--repeat N times N more)",
                  record.device.c_str(), record.variant.c_str(), record.frame_ms);
    }
    if (record.time_ms) std::printf(", time_ms %.2f", *record.time_ms);
    if (record.util) std::printf(", util %.0f %% (%s)", *record.util, record.util_source.c_str());
    std::printf("\n");
    if (record.psnr) {
      std::printf("  quality vs %s: psnr %.2f dB, mssim %.5f\n", record.reference.c_str(), *record.psnr,
                  *record.mssim);
    }
    for (const auto& note : frame.variant.notes) std::printf("  note: %s\n", note.c_str());
    if ((*gpu)->instance.validation_messages() > 0) {
      std::cerr << "voltune-display: the validation layer reported " << (*gpu)->instance.validation_messages()
                << " message(s)\n";
      return 1;
    }
    return 0;
  } catch (const BadInput& e) {
    std::cerr << "voltune-display render: " << e.message << "\n";
    return 2;
  } catch (const vk::VulkanError& e) {
    std::cerr << "voltune-display render: Vulkan error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace voltune
