#include "head/gui/budget_panel.hpp"

#include <imgui.h>

namespace voltune::gui {

void BudgetPanel::hold(WallLink& link, std::optional<double> budget_ms, std::string& status) {
  if (auto s = link.set_budget(budget_ms); !s) {
    status = s.error().message;
    return;
  }
  holding_ = budget_ms.has_value();
  if (budget_ms) budget_ms_ = static_cast<float>(*budget_ms);
}

void BudgetPanel::set_refine_at_rest(WallLink& link, bool on) {
  refine_at_rest_ = on;
  link.set_refine_at_rest(on);
}

void BudgetPanel::start_tune(WallLink& link, double budget_ms) {
  budget_ms_ = static_cast<float>(budget_ms);
  link.start_tune(budget_ms);
}

void BudgetPanel::draw(WallLink& link, std::string& status) {
  bool hold_now = holding_;
  if (ImGui::Checkbox("hold budget", &hold_now)) {
    hold(link, hold_now ? std::optional<double>(budget_ms_) : std::nullopt, status);
  }
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("the controller (docs/study.md) picks sampleDist and imageFactor of every frame so the\n"
                      "slowest node's time_ms stays at the budget, with the best expected MS-SSIM");
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.5f);
  if (ImGui::DragFloat("ms##budget", &budget_ms_, 1.0f, 1.0f, 10000.0f, "%.0f") && holding_) {
    hold(link, static_cast<double>(budget_ms_), status);
  }
  tune_widgets(link);
  bool refine = refine_at_rest_;
  if (ImGui::Checkbox("refine at rest", &refine)) set_refine_at_rest(link, refine);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("while the budget is held and nothing changes, each frame renders the reference's rays\n"
                      "on one pixel lattice of a stride x stride interleave (each pass within the budget):\n"
                      "after stride^2 passes the wall shows the reference image; any change drops back at once");
  }
  if (const auto& st = link.stats(); st.held_budget_ms) {
    if (st.refined) {
      ImGui::TextDisabled("  refined: the wall shows the reference (idle until a change)");
    } else if (st.refine_pass) {
      ImGui::TextDisabled("  refining: pass %u of %u (stride %u)", st.refine_pass->pass + 1,
                          st.refine_pass->stride * st.refine_pass->stride, st.refine_pass->stride);
    } else {
      ImGui::TextDisabled("  held: sampleDist %.2f, imageFactor %.2f", st.held_sample_dist, st.held_image_factor);
    }
  }
}

void BudgetPanel::tune_widgets(WallLink& link) {
  const TuneStatus& t = link.tune_status();
  if (!t.running) {
    if (ImGui::Button("tune to budget")) start_tune(link, budget_ms_);
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("the tuner (docs/study.md) on this view: the setting with the best MS-SSIM whose slowest\n"
                        "node's time_ms stays within the budget, measured on the wall (a few frames per point)");
    }
  } else {
    if (ImGui::Button("cancel tune")) link.cancel_tune();
    ImGui::SameLine();
    ImGui::TextDisabled("%zu of ~%zu points, %llu frames: %s", t.evaluations, t.estimated_evaluations,
                        static_cast<unsigned long long>(t.frames), t.progress.c_str());
  }
  if (t.finished > 0 && !t.running) {
    if (!t.error.empty()) {
      ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.4f, 1.0f), "tune: %s", t.error.c_str());
    } else {
      ImGui::TextDisabled("tuned%s: sampleDist %.2f, imageFactor %.2f, %.1f ms, MS-SSIM %.5f%s",
                          t.cancelled ? " (cancelled)" : "", t.choice.sample_dist, t.choice.image_factor,
                          t.worst_time_ms, t.worst_mssim,
                          t.feasible ? (t.verified ? " (verified)" : "") : " (over the budget: not set)");
    }
  }
}

std::optional<RenderParams> BudgetPanel::take_tune_choice(const WallLink& link, std::string& status) {
  const TuneStatus& t = link.tune_status();
  if (t.finished == tunes_taken_ || t.running) return std::nullopt;
  tunes_taken_ = t.finished;
  if (!t.error.empty()) {
    status = "tune to budget: " + t.error;
    return std::nullopt;
  }
  if (!t.found) {
    status = "tune to budget: no setting met the budget" + (t.note.empty() ? std::string() : ": " + t.note);
    return std::nullopt;
  }
  status = "tuned: " + params_label(t.choice);
  return t.choice;
}

void BudgetPanel::add_stats(const WallLink& link, nlohmann::json& stats) const {
  stats["hold_budget"] = holding_ ? nlohmann::json(budget_ms_) : nlohmann::json(nullptr);
  stats["refine_at_rest"] = refine_at_rest_;
  const TuneStatus& t = link.tune_status();
  stats["tune"] = {{"finished", t.finished}, {"running", t.running}, {"found", t.found}, {"feasible", t.feasible},
                   {"verified", t.verified}, {"cancelled", t.cancelled}, {"choice", t.choice.to_json()},
                   {"worst_time_ms", t.worst_time_ms}, {"mssim", t.worst_mssim}, {"reference_ms", t.reference_ms},
                   {"evaluations", t.evaluations}, {"frames", t.frames}, {"note", t.note}, {"error", t.error}};
}

}  // namespace voltune::gui
