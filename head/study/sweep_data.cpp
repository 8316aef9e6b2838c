#include "head/study/sweep_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "common/statistics.hpp"
#include "head/study/pareto.hpp"

namespace voltune::sweep {

namespace {

bool close(double a, double b, double tol = 1e-7) {
  return std::abs(a - b) <= tol * std::max({1.0, std::abs(a), std::abs(b)});
}
bool close(const glm::dvec3& a, const glm::dvec3& b) { return close(a.x, b.x) && close(a.y, b.y) && close(a.z, b.z); }

std::string fmt(double v, int digits) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
std::string fmt(const std::optional<double>& v, int digits) { return v ? fmt(*v, digits) : std::string(); }
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

bool same_camera(const Camera& a, const Camera& b) {
  return close(a.eye, b.eye) && close(a.forward, b.forward) && close(a.up, b.up) && close(a.fovy_deg, b.fovy_deg);
}

FrameSample summarise_frame(const std::vector<MetricRecord>& records) {
  FrameSample f;
  f.nodes = records.size();
  if (records.empty()) return f;
  f.frame_id = records.front().frame_id;
  double sse = 0.0, pixels = 0.0, mssim = 0.0;
  bool all_quality = true;
  double slowest = -1.0;
  for (const auto& r : records) {
    const double t = r.time_ms ? *r.time_ms : r.frame_ms;
    if (t > slowest) {
      slowest = t;
      f.slowest_node = r.node;
    }
    f.frame_ms = std::max(f.frame_ms, r.frame_ms);
    if (r.reference_ms) f.reference_ms = std::max(f.reference_ms.value_or(0.0), *r.reference_ms);
    if (!r.psnr || !r.mssim) {
      all_quality = false;
      continue;
    }
    const double n = static_cast<double>(r.view.tile.width) * r.view.tile.height;
    // The tile's mean squared error over RGB (8 bit) from its PSNR.
    const double mse = std::isinf(*r.psnr) ? 0.0 : 255.0 * 255.0 / std::pow(10.0, *r.psnr / 10.0);
    sse += mse * n;
    pixels += n;
    mssim += *r.mssim * n;
  }
  f.time_ms = std::max(slowest, 0.0);
  if (all_quality && pixels > 0.0) {
    const double mse = sse / pixels;
    f.psnr = mse == 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(255.0 * 255.0 / mse);
    f.mssim = mssim / pixels;
  }
  return f;
}

Summary summarise(const std::vector<FrameSample>& frames) {
  Summary s;
  s.frames = frames.size();
  if (frames.empty()) return s;
  std::vector<double> t, fm, p, m, r;
  for (const auto& f : frames) {
    t.push_back(f.time_ms);
    fm.push_back(f.frame_ms);
    if (f.psnr) p.push_back(*f.psnr);
    if (f.mssim) m.push_back(*f.mssim);
    if (f.reference_ms) r.push_back(*f.reference_ms);
  }
  s.time_ms = median(t);
  s.frame_ms = median(fm);
  if (p.size() == frames.size()) {
    // median() interpolates the middle two; with +inf among them keep +inf.
    std::sort(p.begin(), p.end());
    const std::size_t n = p.size();
    s.psnr = n % 2 == 1 ? p[n / 2] : (std::isinf(p[n / 2 - 1]) ? p[n / 2 - 1] : median(p));
  }
  if (m.size() == frames.size()) s.mssim = median(m);
  if (!r.empty()) s.reference_ms = median(r);
  return s;
}

std::vector<std::vector<MetricRecord>> group_frames(const std::vector<MetricRecord>& records) {
  std::vector<std::vector<MetricRecord>> groups;
  std::map<std::uint64_t, std::size_t> in_session;  // frame id -> group
  std::map<std::string, std::uint64_t> last_frame;  // node -> last frame id in this session
  for (const auto& r : records) {
    const auto last = last_frame.find(r.node);
    if (last != last_frame.end() && r.frame_id <= last->second) {  // the head restarted
      in_session.clear();
      last_frame.clear();
    }
    last_frame[r.node] = r.frame_id;
    const auto [it, inserted] = in_session.try_emplace(r.frame_id, groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(r);
  }
  return groups;
}

Result<Plan> make_plan(const ViewsConfig& config, const Grid& grid, const std::vector<std::string>& node_ids) {
  Plan plan;
  plan.config = config;
  plan.grid = grid;
  plan.node_ids = node_ids;
  auto settings = grid_settings(grid, config.params);
  if (!settings) return settings.error();
  plan.settings = std::move(settings).value();
  auto box = volume_box(config.volume);
  if (!box) return box.error();
  for (const auto& v : config.views) plan.cameras.push_back(camera_at(v.orbit, *box));
  return plan;
}

Indexed index_frames(const Plan& plan, const std::vector<MetricRecord>& records) {
  Indexed out;
  const std::size_t nv = plan.cameras.size();
  out.reference.assign(nv, {});
  out.frames.assign(nv, std::vector<std::vector<FrameSample>>(plan.settings.size()));
  const std::vector<RenderParams>& params = plan.settings;
  const std::set<std::string> nodes(plan.node_ids.begin(), plan.node_ids.end());
  for (const auto& group : group_frames(records)) {
    ++out.frames_total;
    const MetricRecord& first = group.front();
    if (first.volume != plan.config.volume || first.transfer_function != plan.config.transfer_function.name) {
      ++out.frames_foreign;
      continue;
    }
    std::optional<std::size_t> view;
    for (std::size_t v = 0; v < nv && !view; ++v) {
      if (same_camera(first.camera, plan.cameras[v])) view = v;
    }
    const bool is_reference = same_params(first.params, plan.config.reference_params);
    std::optional<std::size_t> setting;
    for (std::size_t k = 0; k < params.size() && !setting; ++k) {
      if (same_params(first.params, params[k])) setting = k;
    }
    if (!view || (!is_reference && !setting)) {
      ++out.frames_foreign;
      continue;
    }
    std::set<std::string> seen;
    bool complete = group.size() == nodes.size();
    bool quality = true;
    for (const auto& r : group) {
      complete = complete && nodes.count(r.node) == 1 && seen.insert(r.node).second &&
                 same_camera(r.camera, first.camera) && same_params(r.params, first.params);
      quality = quality && r.psnr && r.mssim;
    }
    if (!complete) {
      ++out.frames_incomplete;
      continue;
    }
    const FrameSample sample = summarise_frame(group);
    if (is_reference) out.reference[*view].push_back(sample);
    if (setting) {
      if (quality) {
        out.frames[*view][*setting].push_back(sample);
      } else if (!is_reference) {
        ++out.frames_incomplete;
      }
    }
  }
  return out;
}

bool Todo::view_needed(std::size_t view) const {
  if (reference[view] > 0) return true;
  return std::any_of(frames[view].begin(), frames[view].end(), [](std::uint32_t n) { return n > 0; });
}

Todo todo(const Plan& plan, const Indexed& have) {
  Todo t;
  const std::uint32_t fps = plan.config.frames_per_setting;
  const std::uint32_t rf = plan.config.reference_frames;
  for (std::size_t v = 0; v < plan.cameras.size(); ++v) {
    const auto have_ref = static_cast<std::uint32_t>(std::min<std::size_t>(have.reference[v].size(), rf));
    t.reference.push_back(rf - have_ref);
    t.total += rf - have_ref;
    std::vector<std::uint32_t> per;
    for (std::size_t k = 0; k < plan.settings.size(); ++k) {
      const auto n = static_cast<std::uint32_t>(std::min<std::size_t>(have.frames[v][k].size(), fps));
      per.push_back(fps - n);
      t.total += fps - n;
    }
    t.frames.push_back(std::move(per));
  }
  return t;
}

Table make_table(const Plan& plan, const Indexed& have) {
  Table table;
  const std::size_t ns = plan.grid.sample_dists.size(), nf = plan.grid.image_factors.size();
  const std::size_t combos = ns * nf == 0 ? 0 : plan.settings.size() / (ns * nf);
  std::vector<double> all_errors;
  for (std::size_t v = 0; v < plan.cameras.size(); ++v) {
    const Summary ref = summarise(have.reference[v]);
    if (ref.frames > 0) {
      Row r;
      r.view = v;
      r.reference = true;
      r.setting = plan.config.reference_params;
      r.summary = ref;
      r.rel_perf = 1.0;
      table.rows.push_back(r);
    }
    std::vector<Summary> sums;
    for (std::size_t k = 0; k < plan.settings.size(); ++k) sums.push_back(summarise(have.frames[v][k]));
    // Multiplicative model per toggle combination.
    std::vector<std::optional<double>> predicted(plan.settings.size());
    std::vector<double> errors;
    for (std::size_t c = 0; c < combos; ++c) {
      const auto at = [&](std::size_t si, std::size_t fi) { return (c * ns + si) * nf + fi; };
      const Summary& anchor = sums[at(0, 0)];
      if (anchor.frames == 0 || !(anchor.time_ms > 0.0)) continue;
      for (std::size_t si = 1; si < ns; ++si) {
        for (std::size_t fi = 1; fi < nf; ++fi) {
          const Summary& s_axis = sums[at(si, 0)];
          const Summary& f_axis = sums[at(0, fi)];
          if (s_axis.frames == 0 || f_axis.frames == 0) continue;
          const double p = s_axis.time_ms * f_axis.time_ms / anchor.time_ms;
          predicted[at(si, fi)] = p;
          if (sums[at(si, fi)].frames > 0 && p > 0.0) errors.push_back(std::abs(sums[at(si, fi)].time_ms - p) / p);
        }
      }
    }
    ViewCheck check;
    check.points = errors.size();
    if (!errors.empty()) {
      check.median_abs_rel_error = median(errors);
      check.max_abs_rel_error = *std::max_element(errors.begin(), errors.end());
    }
    table.checks.push_back(check);
    all_errors.insert(all_errors.end(), errors.begin(), errors.end());

    const std::size_t first = table.rows.size();
    std::vector<ParetoPoint> by_mssim, by_psnr;
    for (std::size_t k = 0; k < plan.settings.size(); ++k) {
      if (sums[k].frames == 0) continue;
      Row r;
      r.view = v;
      r.order = k;
      r.setting = plan.settings[k];
      r.summary = sums[k];
      if (ref.frames > 0 && sums[k].time_ms > 0.0) r.rel_perf = ref.time_ms / sums[k].time_ms;
      r.predicted_ms = predicted[k];
      table.rows.push_back(r);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      by_mssim.push_back({sums[k].time_ms, sums[k].mssim.value_or(nan)});
      by_psnr.push_back({sums[k].time_ms, sums[k].psnr.value_or(nan)});
    }
    for (std::size_t i : pareto_front(by_mssim)) table.rows[first + i].pareto_mssim = true;
    for (std::size_t i : pareto_front(by_psnr)) table.rows[first + i].pareto_psnr = true;
  }
  table.check.points = all_errors.size();
  if (!all_errors.empty()) {
    table.check.median_abs_rel_error = median(all_errors);
    table.check.max_abs_rel_error = *std::max_element(all_errors.begin(), all_errors.end());
  }
  return table;
}

namespace {

// The toggles' columns as version 1 wrote them; toggles added since go at the
// end of the line, so readers that count columns find every v1 column where it was.
constexpr std::string_view kV1Toggles[] = {"ert", "ess", "adaptive", "shading", "essGrid", "pregrad"};

bool in_v1(Toggle t) {
  return std::find(std::begin(kV1Toggles), std::end(kV1Toggles), t->toggle_name()) != std::end(kV1Toggles);
}

}  // namespace

Status write_table_csv(const std::string& path, const Plan& plan, const Table& table) {
  std::ofstream out(path);
  if (!out) return make_error("cannot write '" + path + "'");
  // The sweepable parameters' columns come from the table: ranged ones by
  // value, toggles 0/1 under their toggle names.
  out << "view,view_index,kind,order";
  for (const auto& row : render_param_table()) {
    if (row.sweep == SweepUse::Range) out << ',' << row.key;
  }
  for (Toggle t : all_toggles()) {
    if (in_v1(t)) out << ',' << t->toggle_name();
  }
  out << ",frames,time_ms,frame_ms,relPerf,psnr,mssim,reference_ms,predicted_ms,pareto_mssim,pareto_psnr";
  for (Toggle t : all_toggles()) {
    if (!in_v1(t)) out << ',' << t->toggle_name();
  }
  out << '\n';
  for (const auto& r : table.rows) {
    const auto b = [](bool x) { return x ? "1" : "0"; };
    out << plan.config.views[r.view].name << ',' << r.view << ',' << (r.reference ? "reference" : "setting") << ','
        << r.order;
    for (const auto& row : render_param_table()) {
      if (row.sweep == SweepUse::Range) out << ',' << num(row.get(r.setting, 0));
    }
    for (Toggle t : all_toggles()) {
      if (in_v1(t)) out << ',' << b(toggle_state(*t, r.setting));
    }
    out << ',' << r.summary.frames << ',' << fmt(r.summary.time_ms, 4) << ','
        << fmt(r.summary.frame_ms, 4) << ',' << fmt(r.rel_perf, 4) << ',' << fmt(r.summary.psnr, 4) << ','
        << fmt(r.summary.mssim, 6) << ',' << fmt(r.summary.reference_ms, 2) << ',' << fmt(r.predicted_ms, 4) << ','
        << b(r.pareto_mssim) << ',' << b(r.pareto_psnr);
    for (Toggle t : all_toggles()) {
      if (!in_v1(t)) out << ',' << b(toggle_state(*t, r.setting));
    }
    out << '\n';
  }
  if (!out) return make_error("cannot write '" + path + "'");
  return ok_status();
}

std::string table_markdown(const Plan& plan, const Table& table) {
  std::ostringstream md;
  md << "| view | # | sampleDist | imageFactor | toggles | frames | time_ms | frame_ms | relPerf | PSNR dB | MS-SSIM "
        "| front |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : table.rows) {
    std::string front;
    if (r.pareto_mssim) front += "mssim";
    if (r.pareto_psnr) front += front.empty() ? "psnr" : " psnr";
    md << "| " << plan.config.views[r.view].name << " | " << (r.reference ? std::string("ref") : std::to_string(r.order))
       << " | " << num(r.setting.sample_dist) << " | " << num(r.setting.image_factor) << " | "
       << toggles_text(r.setting) << " | " << r.summary.frames << " | " << fmt(r.summary.time_ms, 2) << " | "
       << fmt(r.summary.frame_ms, 2) << " | " << fmt(r.rel_perf, 2) << " | " << fmt(r.summary.psnr, 2) << " | "
       << fmt(r.summary.mssim, 5) << " | " << front << " |\n";
  }
  md << "\n";
  for (std::size_t v = 0; v < table.checks.size(); ++v) {
    const auto& c = table.checks[v];
    md << "- " << plan.config.views[v].name << ": ";
    for (const auto& r : table.rows) {
      if (r.view == v && r.reference) {
        md << "reference " << fmt(r.summary.time_ms, 2) << " ms (slowest node, median of " << r.summary.frames
           << " frames)";
        if (r.summary.reference_ms) md << ", daemons' own reference render " << fmt(*r.summary.reference_ms, 1) << " ms";
        md << "; ";
      }
    }
    if (c.points > 0) {
      md << "multiplicative model t(s,f) = t(s,f0) t(s0,f) / t(s0,f0): median |error| "
         << fmt(100.0 * c.median_abs_rel_error, 1) << " %, max " << fmt(100.0 * c.max_abs_rel_error, 1) << " % over "
         << c.points << " settings\n";
    } else {
      md << "multiplicative model: not enough of the grid measured to check\n";
    }
  }
  return md.str();
}

GridChoice best_under_budget(const Plan& plan, const Table& table, double budget_ms, bool use_mssim) {
  GridChoice best;
  const std::size_t nv = plan.cameras.size();
  for (std::size_t k = 0; k < plan.settings.size(); ++k) {
    std::size_t views = 0;
    double worst_t = 0.0, worst_q = std::numeric_limits<double>::infinity();
    for (const auto& r : table.rows) {
      if (r.reference || r.order != k) continue;
      const auto& q = use_mssim ? r.summary.mssim : r.summary.psnr;
      if (!q) continue;
      ++views;
      worst_t = std::max(worst_t, r.summary.time_ms);
      worst_q = std::min(worst_q, *q);
    }
    if (views != nv || worst_t > budget_ms) continue;
    if (!best.found || worst_q > best.worst_quality || (worst_q == best.worst_quality && worst_t < best.worst_time_ms)) {
      best = {true, k, plan.settings[k], worst_q, worst_t};
    }
  }
  return best;
}

}  // namespace voltune::sweep
