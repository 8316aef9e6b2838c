#include "head/gui/bookmarks.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"

namespace voltune::gui {

const Bookmark& Bookmarks::save(std::string name, const CameraPose& pose) {
  if (name.empty()) name = "view " + std::to_string(list_.size() + 1);
  for (auto& b : list_) {
    if (b.name == name) {
      b.pose = pose;
      return b;
    }
  }
  list_.push_back({std::move(name), pose});
  return list_.back();
}

bool Bookmarks::remove(std::size_t index) {
  if (index >= list_.size()) return false;
  list_.erase(list_.begin() + static_cast<std::ptrdiff_t>(index));
  return true;
}

std::optional<CameraPose> Bookmarks::recall(std::size_t index) const {
  if (index >= list_.size()) return std::nullopt;
  return list_[index].pose;
}

std::optional<CameraPose> Bookmarks::recall(const std::string& name) const {
  for (const auto& b : list_) {
    if (b.name == name) return b.pose;
  }
  return std::nullopt;
}

nlohmann::json Bookmarks::to_json() const {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& b : list_) {
    arr.push_back({{"name", b.name},
                   {"orbit", {b.pose.orbit.azimuth, b.pose.orbit.elevation, b.pose.orbit.distance}},
                   {"pan", {b.pose.pan.x, b.pose.pan.y, b.pose.pan.z}}});
  }
  return {{"bookmarks", arr}};
}

namespace {
Result<std::vector<double>> numbers(const nlohmann::json& j, std::size_t n, const std::string& what) {
  if (!j.is_array() || j.size() != n) return make_error(what + ": expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const auto& v : j) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) return make_error(what + ": expected finite numbers");
    out.push_back(v.get<double>());
  }
  return out;
}
}  // namespace

Result<Bookmarks> Bookmarks::from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object() || !j.contains("bookmarks") || !j["bookmarks"].is_array() || j.size() != 1) {
    return make_error(what + ": expected {\"bookmarks\": [...]}");
  }
  Bookmarks out;
  for (std::size_t i = 0; i < j["bookmarks"].size(); ++i) {
    const auto& b = j["bookmarks"][i];
    const std::string at = what + ": bookmarks[" + std::to_string(i) + "]";
    if (!b.is_object()) return make_error(at + ": expected an object");
    for (const auto& [key, value] : b.items()) {
      if (key != "name" && key != "orbit" && key != "pan") return make_error(at + ": unknown key '" + key + "'");
    }
    if (!b.contains("name") || !b["name"].is_string()) return make_error(at + ".name: expected a string");
    if (!b.contains("orbit")) return make_error(at + ".orbit: missing");
    auto orbit = numbers(b["orbit"], 3, at + ".orbit");
    if (!orbit) return orbit.error();
    CameraPose pose;
    pose.orbit = {(*orbit)[0], (*orbit)[1], (*orbit)[2]};
    if (pose.orbit.distance <= 0.0) return make_error(at + ".orbit: the distance must be > 0");
    if (b.contains("pan")) {
      auto pan = numbers(b["pan"], 3, at + ".pan");
      if (!pan) return pan.error();
      pose.pan = {(*pan)[0], (*pan)[1], (*pan)[2]};
    }
    out.list_.push_back({b["name"].get<std::string>(), pose});
  }
  return out;
}

Result<Bookmarks> Bookmarks::load(const std::string& path) {
  if (path_missing(path)) return Bookmarks{};  // none saved yet
  auto j = read_json_file(path);
  if (!j) return j.error();
  return from_json(*j, path);
}

Status Bookmarks::write(const std::string& path) const {
  std::error_code ec;
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  std::ofstream out(path);
  if (!out) return make_error("cannot write " + path);
  out << to_json().dump(2) << "\n";
  if (!out) return make_error("cannot write " + path);
  return ok_status();
}

}  // namespace voltune::gui
