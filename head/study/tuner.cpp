#include "head/study/tuner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <nlohmann/json.hpp>

#include "common/metric_record.hpp"
#include "common/statistics.hpp"

namespace voltune::tune {

std::string_view to_string(Metric m) { return m == Metric::Mssim ? "mssim" : "psnr"; }

Result<Metric> parse_metric(std::string_view text) {
  if (text == "mssim") return Metric::Mssim;
  if (text == "psnr") return Metric::Psnr;
  return make_error("--metric: '" + std::string(text) + "' is not mssim or psnr");
}

ModelCheck model_check(const std::vector<std::pair<double, double>>& pm) {
  ModelCheck c;
  std::vector<double> abs_err, err;
  for (const auto& [predicted, measured] : pm) {
    if (!(predicted > 0.0) || !std::isfinite(measured)) continue;
    const double e = (measured - predicted) / predicted;
    err.push_back(e);
    abs_err.push_back(std::abs(e));
  }
  c.points = err.size();
  if (c.points == 0) return c;
  c.median_abs_rel_error = median(abs_err);
  c.max_abs_rel_error = *std::max_element(abs_err.begin(), abs_err.end());
  c.median_rel_error = median(err);
  return c;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

enum class RowState { Open, Processed, Pruned };

class Search {
 public:
  Search(const Space& space, const Options& options, const MeasureFn& measure, const ProgressFn& progress)
      : opt_(options), measure_(measure), progress_(progress) {
    s_ = space.sample_dists;
    f_ = space.image_factors;
    std::sort(s_.begin(), s_.end());
    std::sort(f_.begin(), f_.end());
    g_ = sweep::toggle_combinations(space.base, space.toggles);
    ns_ = s_.size();
    nf_ = f_.size();
    ng_ = g_.size();
    nv_ = options.views;
  }

  Result<TuneResult> run();

 private:
  std::size_t id(std::size_t gi, std::size_t si, std::size_t fi) const { return (gi * ns_ + si) * nf_ + fi; }
  std::size_t gi_of(std::size_t p) const { return p / (ns_ * nf_); }
  std::size_t si_of(std::size_t p) const { return (p / nf_) % ns_; }
  std::size_t fi_of(std::size_t p) const { return p % nf_; }
  RenderParams setting(std::size_t p) const {
    RenderParams x = g_[gi_of(p)];
    x.sample_dist = s_[si_of(p)];
    x.image_factor = f_[fi_of(p)];
    return x;
  }
  double q(const Measurement& m) const { return m.quality(opt_.metric); }

  // The multiplicative model, uncorrected.
  double predict(std::size_t v, std::size_t p) const {
    return t_anchor_[v] * r_s_[si_of(p)] * r_f_[fi_of(p)] * r_g_[gi_of(p)];
  }
  double predict_max(std::size_t p) const {
    double t = 0.0;
    for (std::size_t v = 0; v < nv_; ++v) t = std::max(t, predict(v, p));
    return t * correction(gi_of(p));
  }
  double correction(std::size_t gi) const { return ratios_[gi].empty() ? 1.0 : median(ratios_[gi]); }

  Status measure_references();
  Status measure_anchor_and_axes();
  Result<std::size_t> search_and_verify();
  Status settle_choice(std::size_t verifications);
  void summarise_choice();
  Result<Measurement> call(std::size_t v, const std::optional<RenderParams>& s, const std::string& phase,
                           std::optional<double> predicted);
  // Measures what is missing of point p, slowest predicted view first, and
  // stops at the first view over budget. true: every view within budget.
  Result<bool> evaluate(std::size_t p);
  Status measure_all(std::size_t p, const std::string& phase);
  bool measured_everywhere(std::size_t p) const {
    for (std::size_t v = 0; v < nv_; ++v) {
      if (!known_[p][v]) return false;
    }
    return true;
  }
  bool over_budget(std::size_t p) const {
    if (failed_[p]) return true;
    for (std::size_t v = 0; v < nv_; ++v) {
      if (known_[p][v] && known_[p][v]->time_ms > opt_.budget_ms) return true;
    }
    return false;
  }
  bool inferred_over_budget(std::size_t p) const {
    const std::size_t gi = gi_of(p), si = si_of(p), fi = fi_of(p);
    for (std::size_t o : infeasible_) {
      if (gi_of(o) == gi && si_of(o) >= si && fi_of(o) >= fi) return true;
    }
    return false;
  }
  double worst_quality(std::size_t p) const {
    double w = kInf;
    for (std::size_t v = 0; v < nv_; ++v) w = std::min(w, q(*known_[p][v]));
    return w;
  }
  double worst_time(std::size_t p) const {
    double w = 0.0;
    for (std::size_t v = 0; v < nv_; ++v) w = std::max(w, known_[p][v]->time_ms);
    return w;
  }
  void consider(std::size_t p);
  void recompute_incumbent();
  double row_bound(std::size_t gi, std::size_t si) const;
  Status process_row(std::size_t gi, std::size_t si);
  Status branch_and_bound();
  std::size_t open_rows() const {
    return static_cast<std::size_t>(std::count(rows_.begin(), rows_.end(), RowState::Open));
  }

  Options opt_;
  const MeasureFn& measure_;
  const ProgressFn& progress_;
  std::vector<double> s_, f_;
  std::vector<RenderParams> g_;
  std::size_t ns_ = 0, nf_ = 0, ng_ = 0, nv_ = 0;
  std::size_t critical_ = 0;  // the slowest view at the anchor
  double t_ref_ = 0.0;        // the slowest view's reference time
  std::vector<double> t_anchor_, r_s_, r_f_, r_g_;
  std::vector<std::vector<double>> ratios_;  // per toggle combination: measured / predicted
  std::vector<std::vector<std::optional<Measurement>>> known_;  // [point][view]
  std::vector<char> failed_;                 // [point]: missed the budget at verification
  std::vector<char> rechecked_;              // [point * views + view]
  std::vector<std::size_t> infeasible_;      // points measured over budget
  std::vector<RowState> rows_;               // [gi * ns + si]
  std::optional<std::size_t> incumbent_;
  bool stop_ = false;
  TuneResult result_;
  std::vector<std::pair<double, double>> model_pairs_;
};

Result<Measurement> Search::call(std::size_t v, const std::optional<RenderParams>& s, const std::string& phase,
                                 std::optional<double> predicted) {
  if (stop_) return make_error("stopped");
  if (opt_.max_evaluations > 0 && result_.evaluations >= opt_.max_evaluations) {
    stop_ = true;
    result_.note = "stopped after " + std::to_string(opt_.max_evaluations) + " evaluations (max_evaluations)";
    return make_error("stopped");
  }
  auto m = measure_(v, s);
  if (!m) return m.error();
  ++result_.evaluations;
  result_.frames += m->frames;
  result_.log.push_back({v, s, *m, phase, predicted});
  if (predicted) model_pairs_.emplace_back(*predicted, m->time_ms);
  if (progress_) {
    Progress p;
    p.phase = phase;
    p.evaluations = result_.evaluations;
    p.frames = result_.frames;
    p.estimated_evaluations = result_.evaluations + (open_rows() * 3 / 2 + 1) * nv_ + (opt_.verify ? nv_ : 0);
    p.detail = (s ? params_label(*s) : std::string("reference")) + " @ view " + std::to_string(v);
    if (!progress_(p)) {
      stop_ = true;
      result_.cancelled = true;
      result_.note = "cancelled";
    }
  }
  return m;
}

Result<bool> Search::evaluate(std::size_t p) {
  std::vector<std::size_t> order(nv_);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return predict(a, p) > predict(b, p); });
  for (std::size_t v : order) {
    if (!known_[p][v]) {
      const double predicted = predict(v, p);
      auto m = call(v, setting(p), "search", predicted);
      if (!m) return m.error();
      known_[p][v] = *m;
      if (predicted > 0.0) ratios_[gi_of(p)].push_back(m->time_ms / predicted);
    }
    if (known_[p][v]->time_ms > opt_.budget_ms && known_[p][v]->time_ms <= opt_.budget_ms * (1.0 + opt_.recheck_margin) &&
        !rechecked_[p * nv_ + v]) {
      rechecked_[p * nv_ + v] = 1;
      auto m = call(v, setting(p), "recheck", predict(v, p));
      if (!m) return m.error();
      if (m->time_ms < known_[p][v]->time_ms) known_[p][v] = *m;
    }
    if (known_[p][v]->time_ms > opt_.budget_ms) {
      if (std::find(infeasible_.begin(), infeasible_.end(), p) == infeasible_.end()) infeasible_.push_back(p);
      return false;
    }
  }
  if (failed_[p]) return false;
  consider(p);
  return true;
}

Status Search::measure_all(std::size_t p, const std::string& phase) {
  for (std::size_t v = 0; v < nv_; ++v) {
    if (known_[p][v]) continue;
    auto m = call(v, setting(p), phase, predict(v, p));
    if (!m) return m.error();
    known_[p][v] = *m;
  }
  return ok_status();
}

void Search::consider(std::size_t p) {
  if (failed_[p] || !measured_everywhere(p) || over_budget(p)) return;
  if (!incumbent_) {
    incumbent_ = p;
    return;
  }
  const double wq = worst_quality(p), iq = worst_quality(*incumbent_);
  if (wq > iq || (wq == iq && worst_time(p) < worst_time(*incumbent_))) incumbent_ = p;
}

void Search::recompute_incumbent() {
  incumbent_.reset();
  for (std::size_t p = 0; p < known_.size(); ++p) consider(p);
}

// Quality falls with sampleDist and imageFactor on every view, so no point of
// row (gi, si) is better on any view than a point (gi, s' <= si, smallest f).
double Search::row_bound(std::size_t gi, std::size_t si) const {
  double ub = kInf;
  for (std::size_t s = 0; s <= si; ++s) {
    for (const auto& m : known_[id(gi, s, 0)]) {
      if (m) ub = std::min(ub, q(*m));
    }
  }
  return ub;
}

Status Search::process_row(std::size_t gi, std::size_t si) {
  std::size_t lo = 0;
  while (lo < nf_ && inferred_over_budget(id(gi, si, lo))) ++lo;
  if (lo == nf_) return ok_status();  // slower everywhere than a point already over budget
  std::size_t k = nf_ - 1;
  for (std::size_t fi = lo; fi < nf_; ++fi) {
    if (predict_max(id(gi, si, fi)) <= opt_.budget_ms) {
      k = fi;
      break;
    }
  }
  auto r = evaluate(id(gi, si, k));
  if (!r) return r.error();
  if (*r) {
    while (k > lo) {  // walk down to the true boundary
      auto below = evaluate(id(gi, si, k - 1));
      if (!below) return below.error();
      if (!*below) break;
      --k;
    }
    return ok_status();
  }
  for (++k; k < nf_; ++k) {  // walk up until it fits
    auto up = evaluate(id(gi, si, k));
    if (!up) return up.error();
    if (*up) break;
  }
  return ok_status();
}

Status Search::branch_and_bound() {
  while (!stop_) {
    // The open row with the best bound.
    std::optional<std::size_t> best;
    double best_ub = -kInf;
    for (std::size_t row = 0; row < rows_.size(); ++row) {
      if (rows_[row] != RowState::Open) continue;
      const double ub = row_bound(row / ns_, row % ns_);
      if (!best || ub > best_ub) {
        best = row;
        best_ub = ub;
      }
    }
    if (!best) return ok_status();
    const std::size_t gi = *best / ns_, si = *best % ns_;
    if (incumbent_ && best_ub <= worst_quality(*incumbent_)) {
      for (auto& r : rows_) {
        if (r == RowState::Open) r = RowState::Pruned;
      }
      return ok_status();
    }
    // A bound inherited from a smaller sampleDist: measure the row's own best
    // point on the slowest view first, it may prune the row for one measurement.
    const std::size_t head = id(gi, si, 0);
    bool own = false;
    for (const auto& m : known_[head]) own = own || m.has_value();
    if (!own && incumbent_) {
      auto m = call(critical_, setting(head), "bound", predict(critical_, head));
      if (!m) return m.error();
      known_[head][critical_] = *m;
      if (m->time_ms > opt_.budget_ms * (1.0 + opt_.recheck_margin) &&
          std::find(infeasible_.begin(), infeasible_.end(), head) == infeasible_.end()) {
        infeasible_.push_back(head);
      }
      continue;  // re-rank with the tighter bound
    }
    rows_[*best] = RowState::Processed;
    if (auto s = process_row(gi, si); !s) return s;
  }
  return ok_status();
}

Result<TuneResult> Search::run() {
  if (ns_ == 0 || nf_ == 0) return make_error("tune: the sample-distance and image-factor lists must not be empty");
  if (nv_ == 0) return make_error("tune: no views");
  if (!(opt_.budget_ms > 0.0) || !std::isfinite(opt_.budget_ms)) return make_error("--budget-ms: must be > 0");
  known_.assign(ng_ * ns_ * nf_, std::vector<std::optional<Measurement>>(nv_));
  failed_.assign(known_.size(), 0);
  rechecked_.assign(known_.size() * nv_, 0);
  rows_.assign(ng_ * ns_, RowState::Open);
  ratios_.assign(ng_, {});
  result_.full_grid_evaluations = nv_ * (1 + known_.size());
  result_.full_grid_frames = static_cast<std::uint64_t>(nv_) *
                             (opt_.reference_frames + static_cast<std::uint64_t>(known_.size()) * opt_.frames_per_setting);

  // A cancelled search returns what it has; any other error is the result.
  const auto finish_stopped = [&](const Error& e) -> Result<TuneResult> {
    if (!stop_) return e;
    result_.check = model_check(model_pairs_);
    return result_;
  };
  if (auto s = measure_references(); !s) return finish_stopped(s.error());
  if (auto s = measure_anchor_and_axes(); !s) return finish_stopped(s.error());
  auto verifications = search_and_verify();
  if (!verifications) return finish_stopped(verifications.error());
  if (auto s = settle_choice(*verifications); !s) return finish_stopped(s.error());
  summarise_choice();
  result_.check = model_check(model_pairs_);
  return result_;
}

// 1. The reference on every view.
Status Search::measure_references() {
  for (std::size_t v = 0; v < nv_; ++v) {
    auto m = call(v, std::nullopt, "reference", std::nullopt);
    if (!m) return m.error();
    result_.reference_ms.push_back(m->time_ms);
  }
  t_ref_ = *std::max_element(result_.reference_ms.begin(), result_.reference_ms.end());
  result_.required_speedup = t_ref_ / opt_.budget_ms;
  return ok_status();
}

// 2. The anchor everywhere, then the axes on the slowest view.
Status Search::measure_anchor_and_axes() {
  const std::size_t anchor = id(0, 0, 0);
  t_anchor_.assign(nv_, 0.0);
  for (std::size_t v = 0; v < nv_; ++v) {
    auto m = call(v, setting(anchor), "anchor", std::nullopt);
    if (!m) return m.error();
    known_[anchor][v] = *m;
    t_anchor_[v] = m->time_ms;
  }
  critical_ = static_cast<std::size_t>(std::max_element(t_anchor_.begin(), t_anchor_.end()) - t_anchor_.begin());
  const double tc = t_anchor_[critical_];
  const auto ratio = [&](double t) { return tc > 0.0 ? t / tc : 1.0; };
  r_s_.assign(ns_, 1.0);
  r_f_.assign(nf_, 1.0);
  r_g_.assign(ng_, 1.0);
  // Each axis stops at its first point within budget on the slowest view:
  // rows with a larger sampleDist then fit at the smallest imageFactor, and no
  // row of the base toggles needs a larger imageFactor than the smallest
  // sampleDist does. Ratios past the last point measured are extrapolated
  // (a power law through the last two points; t ~ 1/s and t ~ 1/f^2 before).
  const auto extrapolate = [](std::vector<double>& r, const std::vector<double>& x, std::size_t last,
                              double exponent) {
    if (last >= 1 && r[last] > 0.0 && r[last - 1] > 0.0 && x[last] != x[last - 1]) {
      const double e = std::log(r[last] / r[last - 1]) / std::log(x[last] / x[last - 1]);
      if (std::isfinite(e) && e < 0.0) exponent = e;
    }
    for (std::size_t i = last + 1; i < r.size(); ++i) r[i] = r[last] * std::pow(x[i] / x[last], exponent);
  };
  bool fits = tc <= opt_.budget_ms;
  std::size_t last = 0;
  for (std::size_t si = 1; si < ns_ && !fits; ++si) {
    auto m = call(critical_, setting(id(0, si, 0)), "axis", std::nullopt);
    if (!m) return m.error();
    known_[id(0, si, 0)][critical_] = *m;
    r_s_[si] = ratio(m->time_ms);
    last = si;
    fits = m->time_ms <= opt_.budget_ms;
  }
  extrapolate(r_s_, s_, last, -1.0);
  fits = tc <= opt_.budget_ms;
  last = 0;
  for (std::size_t fi = 1; fi < nf_ && !fits; ++fi) {
    auto m = call(critical_, setting(id(0, 0, fi)), "axis", std::nullopt);
    if (!m) return m.error();
    known_[id(0, 0, fi)][critical_] = *m;
    r_f_[fi] = ratio(m->time_ms);
    last = fi;
    fits = m->time_ms <= opt_.budget_ms;
  }
  extrapolate(r_f_, f_, last, -2.0);
  for (std::size_t gi = 1; gi < ng_; ++gi) {
    auto m = call(critical_, setting(id(gi, 0, 0)), "axis", std::nullopt);
    if (!m) return m.error();
    known_[id(gi, 0, 0)][critical_] = *m;
    r_g_[gi] = ratio(m->time_ms);
  }
  // Clearly over budget; a point just over it gets its recheck when searched.
  for (std::size_t p = 0; p < known_.size(); ++p) {
    for (const auto& m : known_[p]) {
      if (m && m->time_ms > opt_.budget_ms * (1.0 + opt_.recheck_margin)) {
        infeasible_.push_back(p);
        break;
      }
    }
  }
  consider(anchor);
  return ok_status();
}

// 3.-5. Search, verify, search on if the choice missed the budget; returns
// how many candidates were verified.
Result<std::size_t> Search::search_and_verify() {
  std::size_t verifications = 0;
  while (true) {
    if (auto s = branch_and_bound(); !s) return s.error();
    if (!incumbent_ || !opt_.verify || verifications >= opt_.max_verifications) break;
    const std::size_t p = *incumbent_;
    ++verifications;
    std::vector<Measurement> fresh;
    for (std::size_t v = 0; v < nv_; ++v) {
      auto m = call(v, setting(p), "verify", predict(v, p));
      if (!m) return m.error();
      fresh.push_back(*m);
    }
    double worst = 0.0;
    for (const auto& m : fresh) worst = std::max(worst, m.time_ms);
    if (worst <= opt_.budget_ms) {
      result_.verified = true;
      result_.per_view = fresh;
      break;
    }
    // It missed the budget this time: infeasible; reopen the rows the old
    // incumbent pruned and the row of p (its boundary moves up).
    failed_[p] = 1;
    for (std::size_t v = 0; v < nv_; ++v) known_[p][v] = fresh[v];
    infeasible_.push_back(p);
    for (auto& r : rows_) {
      if (r == RowState::Pruned) r = RowState::Open;
    }
    rows_[gi_of(p) * ns_ + si_of(p)] = RowState::Open;
    recompute_incumbent();
  }

  return verifications;
}

// The best point found, or (nothing fits) the fastest one, measured everywhere.
Status Search::settle_choice(std::size_t verifications) {
  if (incumbent_) {
    result_.found = true;
    result_.feasible = !opt_.verify || result_.verified;
    if (opt_.verify && !result_.verified && result_.note.empty()) {
      result_.note = "the choice is not verified: fresh frames of " + std::to_string(verifications) +
                     " candidates missed the budget (did the wall get slower during the search?)";
    }
    result_.choice = setting(*incumbent_);
    if (result_.per_view.empty()) {
      for (std::size_t v = 0; v < nv_; ++v) result_.per_view.push_back(*known_[*incumbent_][v]);
    }
  } else if (!stop_) {
    // Nothing fits: report the fastest setting (predicted), measured everywhere.
    std::size_t fastest = 0;
    double best = kInf;
    for (std::size_t p = 0; p < known_.size(); ++p) {
      double t = 0.0;
      if (measured_everywhere(p)) {
        t = worst_time(p);
      } else {
        t = predict_max(p) * 1.0000001;  // a measured point wins a tie
      }
      if (t < best) {
        best = t;
        fastest = p;
      }
    }
    if (auto s = measure_all(fastest, "fastest"); !s) return s;
    result_.choice = setting(fastest);
    for (std::size_t v = 0; v < nv_; ++v) result_.per_view.push_back(*known_[fastest][v]);
    result_.note = "no setting of the grid meets the budget of " + std::to_string(opt_.budget_ms) +
                   " ms on every view; the choice is the fastest setting";
  }
  return ok_status();
}

void Search::summarise_choice() {
  if (!result_.per_view.empty()) {
    result_.worst_quality = kInf;
    result_.worst_time_ms = 0.0;
    for (const auto& m : result_.per_view) {
      result_.worst_quality = std::min(result_.worst_quality, q(m));
      result_.worst_time_ms = std::max(result_.worst_time_ms, m.time_ms);
    }
    result_.achieved_speedup = result_.worst_time_ms > 0.0 ? t_ref_ / result_.worst_time_ms : 0.0;
  }
}

}  // namespace

Result<TuneResult> run_tuner(const Space& space, const Options& options, const MeasureFn& measure,
                        const ProgressFn& progress) {
  Search search(space, options, measure, progress);
  return search.run();
}

nlohmann::json to_json(const TuneResult& r, Metric metric) {
  nlohmann::json per_view = nlohmann::json::array();
  for (const auto& m : r.per_view) {
    per_view.push_back({{"time_ms", m.time_ms}, {"psnr", number_or_inf(m.psnr)}, {"mssim", m.mssim}, {"frames", m.frames}});
  }
  nlohmann::json log = nlohmann::json::array();
  for (const auto& e : r.log) {
    log.push_back({{"view", e.view},
                   {"setting", e.setting ? sweep_json(*e.setting) : nlohmann::json("reference")},
                   {"phase", e.phase},
                   {"time_ms", e.measured.time_ms},
                   {"predicted_ms", e.predicted_ms ? nlohmann::json(*e.predicted_ms) : nlohmann::json(nullptr)},
                   {"psnr", number_or_inf(e.measured.psnr)},
                   {"mssim", e.measured.mssim},
                   {"frames", e.measured.frames}});
  }
  return {{"metric", std::string(to_string(metric))},
          {"found", r.found},
          {"feasible", r.feasible},
          {"verified", r.verified},
          {"cancelled", r.cancelled},
          {"choice", sweep_json(r.choice)},
          {"per_view", per_view},
          {"worst_quality", number_or_inf(r.worst_quality)},
          {"worst_time_ms", r.worst_time_ms},
          {"reference_ms", r.reference_ms},
          {"required_speedup", r.required_speedup},
          {"achieved_speedup", r.achieved_speedup},
          {"frames", r.frames},
          {"full_grid_frames", r.full_grid_frames},
          {"evaluations", r.evaluations},
          {"full_grid_evaluations", r.full_grid_evaluations},
          {"model_check",
           {{"points", r.check.points},
            {"median_abs_rel_error", r.check.median_abs_rel_error},
            {"max_abs_rel_error", r.check.max_abs_rel_error},
            {"median_rel_error", r.check.median_rel_error}}},
          {"note", r.note},
          {"log", log}};
}

}  // namespace voltune::tune
