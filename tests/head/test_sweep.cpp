// Sweeps without a wall: grid and toggle parsing, the views file, wall
// frames from records (slowest node, pooled quality), resuming from a JSON
// Lines file (sessions, truncated last line), the table, the multiplicative
// check, the grid's best setting for a budget, the progress line.
#include <catch2/catch.hpp>

#include <tuple>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/record_store.hpp"
#include "head/study/sweep_data.hpp"
#include "head/study/sweep_grid.hpp"
#include "head/study/sweep_progress.hpp"
#include "head/study/sweep_views.hpp"

using namespace voltune;
using namespace voltune::sweep;
using Approx = Catch::Detail::Approx;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> grid_of(const std::string& text) {
  auto g = parse_grid(text, "--sample-dist");
  INFO(text << ": " << (g ? std::string() : g.error().message));
  REQUIRE(g);
  return *g;
}

std::string grid_error(const std::string& text) {
  auto g = parse_grid(text, "--image-factor");
  REQUIRE_FALSE(g);
  return g.error().message;
}

ViewsConfig views_of(const nlohmann::json& j) {
  auto c = views_config_from_json(j, "views.json");
  INFO((c ? std::string() : c.error().message));
  REQUIRE(c);
  return *c;
}

std::string views_error(const nlohmann::json& j) {
  auto c = views_config_from_json(j, "views.json");
  REQUIRE_FALSE(c);
  return c.error().message;
}

nlohmann::json small_views() {
  return {{"volume", "jet:40x20x20"},
          {"transfer_function", "jet"},
          {"views", {{{"name", "side"}, {"camera", "orbit:0,5,0.5"}}, {{"name", "oblique"}, {"camera", "orbit:60,30"}}}},
          {"frames_per_setting", 2},
          {"reference_frames", 1}};
}

Plan small_plan() {
  Grid grid{{0.5, 1.0}, {1.0, 2.0}, {}};
  auto plan = make_plan(views_of(small_views()), grid, {"left", "right"});
  REQUIRE(plan);
  return *plan;
}

// The record node `node` would send for one frame of (view, params).
MetricRecord record(const Plan& plan, const std::string& node, std::uint64_t frame, std::size_t view,
                    const RenderParams& params, double time_ms, std::optional<double> psnr = 40.0,
                    std::optional<double> mssim = 0.98) {
  MetricRecord r;
  r.node = node;
  r.frame_id = frame;
  r.volume = plan.config.volume;
  r.transfer_function = plan.config.transfer_function.name;
  r.camera = plan.cameras[view];
  r.view.wall_width = 380;
  r.view.wall_height = 200;
  r.view.tile = {node == "left" ? 0u : 180u, 0, 200, 200};
  r.params = params;
  r.time_ms = time_ms;
  r.frame_ms = time_ms + 2.0;
  r.psnr = psnr;
  r.mssim = mssim;
  r.reference_ms = 500.0;
  return r;
}

// Both nodes' records of frames [first, first + n) of (view, params); the
// right node is the slower one.
void add_frames(std::vector<MetricRecord>& out, const Plan& plan, std::uint64_t first, std::uint32_t n,
                std::size_t view, const RenderParams& params, double time_ms) {
  for (std::uint32_t i = 0; i < n; ++i) {
    out.push_back(record(plan, "left", first + i, view, params, time_ms * 0.5));
    out.push_back(record(plan, "right", first + i, view, params, time_ms + static_cast<double>(i)));
  }
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("voltune-test-sweep-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("sweep grid: lists and ranges", "[head.sweep]") {
  CHECK(grid_of("0.5,1,2") == std::vector<double>{0.5, 1.0, 2.0});
  CHECK(grid_of(" 2, 1 ") == std::vector<double>{2.0, 1.0});  // the order given
  CHECK(grid_of("1") == std::vector<double>{1.0});
  CHECK(grid_of("0.5:2:0.5") == std::vector<double>{0.5, 1.0, 1.5, 2.0});
  CHECK(grid_of("1:1:0.5") == std::vector<double>{1.0});
  CHECK(grid_of("1:2.2:0.5") == std::vector<double>{1.0, 1.5, 2.0});
  // 0.1 steps: the end is kept although 0.1 * 10 accumulates above 1.
  const auto tenth = grid_of("0:1:0.1");
  REQUIRE(tenth.size() == 11);
  CHECK(tenth.back() == Approx(1.0));
  CHECK(tenth[3] == 0.0 + 3 * 0.1);  // a + i*step, not a sum
  const auto third = grid_of("1:2:0.333333333333");
  CHECK(third.size() == 4);
  CHECK(grid_of("0.5:4:0.0035").size() == 1001);
  CHECK(grid_of("0:9999:1").size() == 10000);
}

TEST_CASE("sweep grid: bad input names the flag", "[head.sweep]") {
  CHECK(grid_error("") == "--image-factor: empty; give a list '0.5,1,2' or a range 'A:B:STEP'");
  CHECK(grid_error("1:2:0").find("STEP must be > 0") != std::string::npos);
  CHECK(grid_error("1:2:-1").find("STEP must be > 0") != std::string::npos);
  CHECK(grid_error("2:1:0.5").find("B (1) is below A (2)") != std::string::npos);
  CHECK(grid_error("1:2").find("A:B:STEP") != std::string::npos);
  CHECK(grid_error("1:2:3:4").find("A:B:STEP") != std::string::npos);
  CHECK(grid_error("1,,2").find("--image-factor (value 2): '' is not a number") != std::string::npos);
  CHECK(grid_error("1,x").find("'x' is not a number") != std::string::npos);
  CHECK(grid_error("1,2,1").find("1 is listed twice") != std::string::npos);
  CHECK(grid_error("0:10000:1").find("more than 10000") != std::string::npos);
  CHECK(grid_error("0:1:1e-12").find("more than 10000") != std::string::npos);
  CHECK(grid_error("1,inf").find("not") != std::string::npos);
  CHECK(grid_error("nan:2:1").find("not") != std::string::npos);
}

TEST_CASE("sweep grid: toggles and settings in setting order", "[head.sweep]") {
  auto t = parse_toggles("ert, shading", "--toggle");
  REQUIRE(t);
  CHECK(*t == std::vector<Toggle>{find_param("ert"), find_param("shading")});
  CHECK(parse_toggles("", "--toggle")->empty());
  CHECK(parse_toggles("ert,ert", "--toggle").error().message == "--toggle: 'ert' is listed twice");
  CHECK(parse_toggles("ert,gamma", "--toggle").error().message ==
        "--toggle: unknown toggle 'gamma' (ert, ess, adaptive, shading, essGrid, pregrad, opacityTable, preintegrated)");

  RenderParams base;  // ert, ess, adaptive, shading on
  auto settings = grid_settings({{0.5, 1.0}, {1.0, 2.0, 4.0}, *t}, base);
  REQUIRE(settings);
  REQUIRE(settings->size() == 2 * 3 * 4);
  // Toggle combinations outermost, the base states first; then sampleDist, then imageFactor.
  const auto knobs = [](const RenderParams& p) {
    return std::tuple(p.sample_dist, p.image_factor, p.ert, p.ess, p.adaptive, p.shading);
  };
  CHECK(knobs((*settings)[0]) == std::tuple(0.5, 1.0, true, true, true, true));
  CHECK(knobs((*settings)[1]) == std::tuple(0.5, 2.0, true, true, true, true));
  CHECK(knobs((*settings)[3]) == std::tuple(1.0, 1.0, true, true, true, true));
  CHECK(knobs((*settings)[6]) == std::tuple(0.5, 1.0, false, true, true, true));
  CHECK(knobs((*settings)[12]) == std::tuple(0.5, 1.0, true, true, true, false));
  CHECK(knobs((*settings)[23]) == std::tuple(1.0, 4.0, false, true, true, false));
  CHECK(params_label((*settings)[23]) == "sampleDist=1 imageFactor=4 -ert ess adaptive -shading essGrid pregrad opacityTable -preintegrated");

  CHECK(grid_settings({{0.5}, {0.5}, {}}, base).error().message.find("--image-factor: imageFactor = 0.5") == 0);
  CHECK(grid_settings({{0.0001}, {1}, {}}, base).error().message.find("--sample-dist: sampleDist") == 0);
  CHECK_FALSE(grid_settings({{}, {1}, {}}, base));

  const RenderParams p = (*settings)[23];
  CHECK(p.sample_dist == 1.0);
  CHECK_FALSE(p.ert);
  CHECK(p.ess_factor == base.ess_factor);
  CHECK(same_params(p, p));
  RenderParams q = p;
  q.ert_threshold = 0.5;
  CHECK_FALSE(same_params(p, q));
}

TEST_CASE("sweep views file: strict parsing", "[head.sweep]") {
  const ViewsConfig c = views_of(small_views());
  CHECK(c.volume == "jet:40x20x20");
  CHECK(c.transfer_function.name == "jet");
  REQUIRE(c.views.size() == 2);
  CHECK(c.views[1].name == "oblique");
  CHECK(c.views[1].orbit.azimuth == 60.0);
  CHECK(c.views[1].orbit.distance == 1.0);
  CHECK(c.frames_per_setting == 2);
  CHECK(c.reference_frames == 1);
  CHECK(same_params(c.reference_params, reference_params(RenderParams{})));

  auto j = small_views();
  j["reference_params"] = {{"sampleDist", 0.25}};
  j["params"] = {{"essFactor", 4u}};
  const ViewsConfig d = views_of(j);
  CHECK(d.reference_params.sample_dist == 0.25);
  CHECK(d.reference_params.ess_factor == 4);
  CHECK(d.params.ess_factor == 4);
  j.erase("frames_per_setting");
  j.erase("reference_frames");
  CHECK(views_of(j).frames_per_setting == 3);

  auto bad = small_views();
  bad["frame"] = 1;
  CHECK(views_error(bad).find("views.json.frame: unknown key") == 0);
  bad = small_views();
  bad.erase("volume");
  CHECK(views_error(bad) == "views.json.volume: required, a volume spec or file");
  bad = small_views();
  bad["views"] = nlohmann::json::array();
  CHECK(views_error(bad).find("views.json.views: required") == 0);
  bad = small_views();
  bad["views"][1]["name"] = "side";
  CHECK(views_error(bad) == "views.json.views[1].name: 'side' is already a view's name");
  bad = small_views();
  bad["views"][0]["camera"] = "orbit:0";
  CHECK(views_error(bad).find("views.json.views[0].camera: expected orbit:AZ,EL[,DIST]") == 0);
  bad = small_views();
  bad["views"][0]["cam"] = "orbit:0,0";
  CHECK(views_error(bad).find("views.json.views[0].cam: unknown key (known: name, camera)") == 0);
  bad = small_views();
  bad["views"][0]["camra"] = "orbit:0,0";
  CHECK(views_error(bad).find("views.json.views[0].camra: unknown key (did you mean 'camera'?") == 0);
  bad = small_views();
  bad["frames_per_setting"] = 0;
  CHECK(views_error(bad) == "views.json.frames_per_setting: must be a whole number in 1..1000");
  bad = small_views();
  bad["params"] = {{"sampleDist", -1}};
  CHECK(views_error(bad).find("views.json.params: sampleDist") == 0);
  bad = small_views();
  bad["transfer_function"] = "nope";
  CHECK(views_error(bad).find("views.json.transfer_function:") == 0);
  bad = small_views();
  bad["views"][0]["name"] = "a,b";
  CHECK(views_error(bad).find("views.json.views[0].name: must not contain") == 0);

  CHECK_FALSE(load_views_config("/nonexistent/views.json"));
  auto box = volume_box("jet:40x20x20");
  REQUIRE(box);
  CHECK(box->max.x == 20.0);
  CHECK(box->min.z == -10.0);
  CHECK_FALSE(volume_box("jet:40x20"));
}

TEST_CASE("sweep: a wall frame is its slowest node with pooled quality", "[head.sweep]") {
  const Plan plan = small_plan();
  const RenderParams p = plan.config.params;
  // Left: PSNR 30 dB, right: identical to its reference (+inf): pooled over equal areas.
  MetricRecord l = record(plan, "left", 7, 0, p, 10.0, 30.0, 0.9);
  MetricRecord r = record(plan, "right", 7, 0, p, 25.0, kInf, 1.0);
  r.reference_ms = 800.0;
  const FrameSample f = summarise_frame({l, r});
  CHECK(f.frame_id == 7);
  CHECK(f.time_ms == 25.0);
  CHECK(f.frame_ms == 27.0);
  CHECK(f.slowest_node == "right");
  REQUIRE(f.psnr);
  CHECK(*f.psnr == Approx(30.0 + 10.0 * std::log10(2.0)));  // half the squared error
  CHECK(*f.mssim == Approx(0.95));
  CHECK(*f.reference_ms == 800.0);
  // Without GPU timestamps the frame time counts.
  l.time_ms.reset();
  l.frame_ms = 40.0;
  CHECK(summarise_frame({l, r}).time_ms == 40.0);
  // A tile without quality: no wall quality.
  r.psnr.reset();
  CHECK_FALSE(summarise_frame({l, r}).psnr);
  // Identical everywhere: +inf.
  MetricRecord a = record(plan, "left", 1, 0, p, 1.0, kInf, 1.0);
  MetricRecord b = record(plan, "right", 1, 0, p, 1.0, kInf, 1.0);
  CHECK(*summarise_frame({a, b}).psnr == kInf);

  std::vector<FrameSample> frames(3);
  frames[0].time_ms = 30, frames[1].time_ms = 10, frames[2].time_ms = 20;
  for (auto& x : frames) x.psnr = 40.0, x.mssim = 0.9;
  frames[1].psnr = kInf;
  const Summary s = summarise(frames);
  CHECK(s.frames == 3);
  CHECK(s.time_ms == 20.0);
  CHECK(*s.psnr == 40.0);
  frames.pop_back();
  CHECK(*summarise(frames).psnr == kInf);  // median of {40, inf}
}

TEST_CASE("sweep resume: frames from a JSON Lines file with two sessions and a truncated line", "[head.sweep]") {
  const Plan plan = small_plan();
  const RenderParams ref = plan.config.reference_params;
  const auto at = [&](std::size_t k) { return plan.settings[k]; };
  std::vector<MetricRecord> records;
  // Session 1: view 0's reference and settings 0 and 1 (2 frames each), then
  // setting 2 with only one frame (interrupted).
  add_frames(records, plan, 1, 1, 0, ref, 500.0);
  add_frames(records, plan, 2, 2, 0, at(0), 100.0);
  add_frames(records, plan, 4, 2, 0, at(1), 40.0);
  add_frames(records, plan, 6, 1, 0, at(2), 60.0);
  // Session 2 (frame ids restart): view 0 again, setting 2 completed; view 1's
  // reference and setting 3, whose second frame lost its right record.
  add_frames(records, plan, 1, 1, 0, ref, 520.0);
  add_frames(records, plan, 2, 1, 0, at(2), 62.0);
  add_frames(records, plan, 3, 1, 1, ref, 700.0);
  add_frames(records, plan, 4, 1, 1, at(3), 50.0);
  records.push_back(record(plan, "left", 5, 1, at(3), 25.0));
  // A frame of another scene.
  MetricRecord other = record(plan, "left", 6, 1, at(3), 1.0);
  other.volume = "ml:8";
  records.push_back(other);

  const auto dir = temp_dir("resume");
  const std::string path = (dir / "metrics.jsonl").string();
  {
    auto w = RecordWriter::open(path);
    REQUIRE(w);
    for (const auto& r : records) REQUIRE(w->append(r));
  }
  {
    std::ofstream f(path, std::ios::app);
    f << "{\"record_version\": 1, \"node\": \"ri";  // killed mid-write
  }
  auto read = read_records(path);
  REQUIRE(read);
  CHECK(read->skipped.size() == 1);
  REQUIRE(read->records.size() == records.size());

  const auto groups = group_frames(read->records);
  CHECK(groups.size() == 6 + 6);
  const Indexed have = index_frames(plan, read->records);
  CHECK(have.frames_total == 12);
  CHECK(have.frames_foreign == 1);     // the ml:8 frame
  CHECK(have.frames_incomplete == 1);  // view 1, setting 3, session 2's frame 5: the right record is missing
  REQUIRE(have.reference[0].size() == 2);
  CHECK(have.reference[1].size() == 1);
  CHECK(have.frames[0][0].size() == 2);
  CHECK(have.frames[0][1].size() == 2);
  CHECK(have.frames[0][2].size() == 2);  // one frame from each session
  CHECK(have.frames[0][3].empty());
  CHECK(have.frames[1][3].size() == 1);
  CHECK(have.frames[0][1][0].time_ms == 40.0);
  CHECK(have.frames[0][1][1].time_ms == 41.0);

  const Todo t = todo(plan, have);
  CHECK(t.reference == std::vector<std::uint32_t>{0, 0});
  CHECK(t.frames[0] == std::vector<std::uint32_t>{0, 0, 0, 2});
  CHECK(t.frames[1] == std::vector<std::uint32_t>{2, 2, 2, 1});
  CHECK(t.total == 9);
  CHECK(t.view_needed(0));
  std::filesystem::remove_all(dir);
}

TEST_CASE("sweep: frames of other volumes, views or parameters are not counted", "[head.sweep]") {
  const Plan plan = small_plan();
  std::vector<MetricRecord> records;
  RenderParams odd = plan.config.params;
  odd.sample_dist = 0.7;  // not in the grid
  add_frames(records, plan, 1, 1, 0, odd, 10.0);
  std::vector<MetricRecord> moved;
  add_frames(moved, plan, 2, 1, 0, plan.settings[0], 10.0);
  for (auto& r : moved) r.camera.eye.x += 0.5;  // another view
  records.insert(records.end(), moved.begin(), moved.end());
  std::vector<MetricRecord> no_quality;
  add_frames(no_quality, plan, 3, 1, 0, plan.settings[0], 10.0);
  for (auto& r : no_quality) r.psnr.reset();
  records.insert(records.end(), no_quality.begin(), no_quality.end());
  const Indexed have = index_frames(plan, records);
  CHECK(have.frames_total == 3);
  CHECK(have.frames_foreign == 2);
  CHECK(have.frames_incomplete == 1);
  CHECK(have.frames[0][0].empty());
}

TEST_CASE("sweep table: medians, relPerf, fronts, the multiplicative check, the best under a budget", "[head.sweep]") {
  const Plan plan = small_plan();  // settings: (0.5,1) (0.5,2) (1,1) (1,2)
  const RenderParams ref = plan.config.reference_params;
  const auto at = [&](std::size_t k) { return plan.settings[k]; };
  std::vector<MetricRecord> records;
  std::uint64_t frame = 1;
  const auto add = [&](std::size_t view, const RenderParams& p, double t, double psnr, double mssim) {
    for (int i = 0; i < 2; ++i, ++frame) {
      records.push_back(record(plan, "left", frame, view, p, t / 2, psnr, mssim));
      records.push_back(record(plan, "right", frame, view, p, t, psnr, mssim));
    }
  };
  // View 0: exactly multiplicative (t = 400 * s-ratio * f-ratio).
  add(0, ref, 800.0, kInf, 1.0);
  add(0, at(0), 400.0, 45.0, 0.99);
  add(0, at(1), 100.0, 35.0, 0.95);
  add(0, at(2), 200.0, 40.0, 0.97);
  add(0, at(3), 50.0, 30.0, 0.90);
  // View 1: (1, 2) slower than predicted by 20 %, and dominated by (1, 1).
  add(1, ref, 1000.0, kInf, 1.0);
  add(1, at(0), 500.0, 44.0, 0.985);
  add(1, at(1), 125.0, 33.0, 0.93);
  add(1, at(2), 250.0, 38.0, 0.96);
  add(1, at(3), 300.0, 28.0, 0.88);
  const Indexed have = index_frames(plan, records);
  const Table table = make_table(plan, have);
  REQUIRE(table.rows.size() == 10);
  CHECK(table.rows[0].reference);
  CHECK(table.rows[0].summary.time_ms == 800.0);
  CHECK(*table.rows[0].summary.reference_ms == 500.0);
  const Row& r01 = table.rows[2];
  CHECK(r01.order == 1);
  CHECK(r01.summary.frames == 2);
  CHECK(r01.summary.time_ms == 100.0);
  CHECK(*r01.rel_perf == Approx(8.0));
  CHECK(*table.rows[4].predicted_ms == Approx(50.0));
  CHECK(table.checks[0].points == 1);
  CHECK(table.checks[0].max_abs_rel_error == Approx(0.0).margin(1e-12));
  CHECK(*table.rows[9].predicted_ms == Approx(62.5));
  CHECK(table.checks[1].max_abs_rel_error == Approx(300.0 / 62.5 - 1.0));
  CHECK(table.check.points == 2);
  // Fronts: view 0 all four are trade-offs; view 1 (1,2) is dominated by (0.5,2).
  for (std::size_t i = 1; i <= 4; ++i) CHECK(table.rows[i].pareto_mssim);
  CHECK(table.rows[6].pareto_mssim);
  CHECK_FALSE(table.rows[9].pareto_mssim);
  CHECK_FALSE(table.rows[9].pareto_psnr);

  const std::string md = table_markdown(plan, table);
  CHECK(md.find("| side | 1 | 0.5 | 2 | ert ess adaptive shading essGrid pregrad opacityTable -preintegrated | 2 | 100.00 |") != std::string::npos);
  CHECK(md.find("| oblique | ref |") != std::string::npos);
  CHECK(md.find("median |error| 0.0 %") != std::string::npos);
  const auto dir = temp_dir("table");
  REQUIRE(write_table_csv((dir / "sweep.csv").string(), plan, table));
  std::ifstream csv(dir / "sweep.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  CHECK(header.find("view,view_index,kind,order,sampleDist,imageFactor") == 0);
  CHECK(first.find("side,0,reference,0,0.5,1,0,0,0,1,1,0,2,800.0000,") == 0);  // the reference: grid on, central gradients
  CHECK(first.find(",inf,1.000000,") != std::string::npos);
  std::filesystem::remove_all(dir);

  // Budget 130 ms on both views: (0.5, 2) at 125 ms worst, mssim 0.93.
  GridChoice c = best_under_budget(plan, table, 130.0, true);
  REQUIRE(c.found);
  CHECK(c.order == 1);
  CHECK(c.worst_quality == 0.93);
  CHECK(c.worst_time_ms == 125.0);
  c = best_under_budget(plan, table, 260.0, false);
  CHECK(c.order == 2);
  CHECK(c.worst_quality == 38.0);
  CHECK_FALSE(best_under_budget(plan, table, 10.0, true).found);
}

TEST_CASE("sweep progress line with ETA", "[head.sweep]") {
  std::FILE* sink = std::tmpfile();
  REQUIRE(sink != nullptr);
  ProgressBar bar("sweep", 10, sink, 0);
  CHECK(bar.line(0, 0.0, "x") == "sweep [------------------------]   0% 0/10  ETA ?  elapsed 0:00  x");
  CHECK(bar.line(5, 30.0, "") == "sweep [############------------]  50% 5/10  ETA 0:30  elapsed 0:30");
  CHECK(bar.line(10, 65.0, "done").find("100% 10/10  ETA 0:00  elapsed 1:05  done") != std::string::npos);
  CHECK(ProgressBar::format_duration(3723) == "1:02:03");
  bar.update(3, "a");
  bar.update(4, "b");  // plain mode: within 5 s, not printed
  bar.finish();
  std::rewind(sink);
  char buf[512] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, sink);
  std::fclose(sink);
  const std::string out(buf, n);
  CHECK(out.find("3/10") != std::string::npos);
  CHECK(out.find("4/10") != std::string::npos);  // the final line
  CHECK(out.find('\r') == std::string::npos);
}

TEST_CASE("sweep toggles essGrid and pregrad map to the lever parameters", "[head.sweep]") {
  RenderParams base;  // gradients auto, grid on
  const ParamRow& grid = *find_param("essGrid");
  const ParamRow& pregrad = *find_param("pregrad");
  CHECK(toggle_state(grid, base));
  CHECK(toggle_state(pregrad, base));
  RenderParams off = base;
  set_toggle(grid, off, false);
  set_toggle(pregrad, off, false);
  CHECK_FALSE(off.ess_grid);
  CHECK(off.gradients == GradientSource::Central);
  CHECK_FALSE(toggle_state(pregrad, off));
  RenderParams on = off;
  set_toggle(pregrad, on, true);
  CHECK(on.gradients == GradientSource::Auto);  // on again: the scene's choice
  base.gradients = GradientSource::Precomputed;
  RenderParams kept = base;
  set_toggle(pregrad, kept, true);
  CHECK(kept.gradients == GradientSource::Precomputed);  // on keeps an explicit request
  const auto t = parse_toggles("pregrad,essGrid", "--toggle");
  REQUIRE(t.ok());
  CHECK(t->size() == 2);
}
