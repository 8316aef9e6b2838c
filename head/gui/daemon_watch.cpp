#include "head/gui/daemon_watch.hpp"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace voltune::gui {

bool DaemonWatch::poll() {
  if (daemons_ == nullptr) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_poll_ < std::chrono::milliseconds(250)) return false;
  last_poll_ = now;
  std::vector<DaemonExit> ended = daemons_->reap_exited();
  for (const DaemonExit& e : ended) {
    std::fprintf(stderr, "voltune-head gui: display daemon '%s' (pid %d) %s; last lines of %s:\n", e.node.c_str(),
                 static_cast<int>(e.pid), e.how.c_str(), e.log_path.c_str());
    for (const std::string& line : e.log_tail) std::fprintf(stderr, "    %s\n", line.c_str());
    exited_.push_back(e);
  }
  return !ended.empty();
}

void DaemonWatch::draw(ScreenRect preview) const {
  if (exited_.empty()) return;
  const float pad = 8.0f;
  ImGui::SetNextWindowPos(ImVec2(preview.x + pad, preview.y + pad));
  ImGui::SetNextWindowSizeConstraints(ImVec2(0.0f, 0.0f), ImVec2(std::max(200.0f, preview.w - 2 * pad),
                                                                  std::max(100.0f, preview.h - 2 * pad)));
  ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(0.35f, 0.05f, 0.05f, 0.92f));
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoFocusOnAppearing;
  if (ImGui::Begin("##daemons exited", nullptr, flags)) {
    ImGui::Text("%zu of the wall's display daemons ended; their tiles stay empty:", exited_.size());
    for (const DaemonExit& e : exited_) {
      ImGui::Separator();
      ImGui::Text("%s (pid %d) %s. Last lines of %s:", e.node.c_str(), static_cast<int>(e.pid), e.how.c_str(),
                  e.log_path.c_str());
      for (const std::string& line : e.log_tail) ImGui::TextUnformatted(("  " + line).c_str());
    }
  }
  ImGui::End();
  ImGui::PopStyleColor();
}

}  // namespace voltune::gui
