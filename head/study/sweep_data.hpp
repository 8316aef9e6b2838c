#pragma once
// What a sweep measured, from its records: wall frames (one record per
// node), their cost and pooled quality, which (view, setting) they belong
// to, the per-setting medians (the table), the Pareto fronts, and the check
// of the multiplicative-speedup assumption. Pure logic: the tests feed it
// records; the sweep command feeds it DIR/metrics.jsonl (which is also how an
// interrupted sweep resumes).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/camera.hpp"
#include "common/metric_record.hpp"
#include "common/result.hpp"
#include "head/study/sweep_grid.hpp"
#include "head/study/sweep_views.hpp"

namespace voltune::sweep {

// One frame of the whole wall.
struct FrameSample {
  std::uint64_t frame_id = 0;
  double time_ms = 0.0;    // the slowest node's time_ms (its frame_ms when it has no GPU timestamps)
  double frame_ms = 0.0;   // the slowest node's frame_ms
  std::string slowest_node;
  std::optional<double> psnr;   // pooled over the tiles (from the summed squared error); every tile needs one
  std::optional<double> mssim;  // area-weighted over the tiles
  std::optional<double> reference_ms;  // the largest of the nodes' own reference render times
  std::size_t nodes = 0;
};

// The records of one frame, one per node.
FrameSample summarise_frame(const std::vector<MetricRecord>& records);

// Medians over the frames of one (view, setting).
struct Summary {
  std::size_t frames = 0;
  double time_ms = 0.0;
  double frame_ms = 0.0;
  std::optional<double> psnr, mssim;  // when every frame has quality
  std::optional<double> reference_ms;
};
Summary summarise(const std::vector<FrameSample>& frames);

// Records in file order -> wall frames. Frame ids restart at 1 with every
// head session, so the file is cut into sessions first: a new one starts
// when a node's frame id does not increase. Within a session records with
// the same frame id form one frame.
std::vector<std::vector<MetricRecord>> group_frames(const std::vector<MetricRecord>& records);

// What a sweep is about, with the cameras computed.
struct Plan {
  ViewsConfig config;
  Grid grid;
  std::vector<Camera> cameras;         // per view
  std::vector<RenderParams> settings;  // the grid in setting order
  std::vector<std::string> node_ids;   // every node of the wall
};
Result<Plan> make_plan(const ViewsConfig& config, const Grid& grid, const std::vector<std::string>& node_ids);

// The frames that belong to the plan: per view, the reference frames (params
// = reference_params) and per setting the complete frames (every node, each
// once, same camera and params, every tile with quality).
struct Indexed {
  std::vector<std::vector<FrameSample>> reference;            // [view]
  std::vector<std::vector<std::vector<FrameSample>>> frames;  // [view][setting]
  std::size_t frames_total = 0;       // wall frames in the records
  std::size_t frames_foreign = 0;     // of another volume, view or setting
  std::size_t frames_incomplete = 0;  // a node missing or twice, or without quality
};
Indexed index_frames(const Plan& plan, const std::vector<MetricRecord>& records);
bool same_camera(const Camera& a, const Camera& b);

// Frames still to render: reference frames per view, frames per (view, setting).
struct Todo {
  std::vector<std::uint32_t> reference;             // [view]
  std::vector<std::vector<std::uint32_t>> frames;   // [view][setting]
  std::uint64_t total = 0;
  bool view_needed(std::size_t view) const;
};
Todo todo(const Plan& plan, const Indexed& have);

// The table: one row per view's reference and per (view, setting) measured.
struct Row {
  std::size_t view = 0;
  bool reference = false;
  std::size_t order = 0;  // the setting's index in the grid (reference rows: 0)
  RenderParams setting;
  Summary summary;
  std::optional<double> rel_perf;       // the view's reference time / this time
  std::optional<double> predicted_ms;   // multiplicative model from the grid's axes (see MultiplicativeCheck)
  bool pareto_mssim = false, pareto_psnr = false;
};

struct ViewCheck {
  std::size_t points = 0;            // settings off both axes with a prediction
  double median_abs_rel_error = 0.0;
  double max_abs_rel_error = 0.0;
};

struct Table {
  std::vector<Row> rows;
  std::vector<ViewCheck> checks;     // per view
  ViewCheck check;                   // all views together
};
// Rows in view order, the reference first, then the settings in grid order.
// The multiplicative model per view and toggle combination, anchored at the
// grid's first sampleDist s0 and first imageFactor f0:
// t(s, f) ~ t(s, f0) * t(s0, f) / t(s0, f0).
Table make_table(const Plan& plan, const Indexed& have);

Status write_table_csv(const std::string& path, const Plan& plan, const Table& table);
std::string table_markdown(const Plan& plan, const Table& table);

// The best setting of the grid for a budget, like the tuner picks it: the
// best worst-case quality over the views among settings whose slowest-node
// time is within the budget on every view (needs every view measured).
struct GridChoice {
  bool found = false;
  std::size_t order = 0;
  RenderParams setting;
  double worst_quality = 0.0;
  double worst_time_ms = 0.0;
};
GridChoice best_under_budget(const Plan& plan, const Table& table, double budget_ms, bool mssim);

}  // namespace voltune::sweep
