#include "common/camera.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"

namespace voltune {

namespace {
double radians(double deg) { return deg * std::numbers::pi / 180.0; }

nlohmann::json vec_json(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

Result<glm::dvec3> vec_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3 ||
      !std::all_of(j.begin(), j.end(), [](const auto& x) { return x.is_number(); })) {
    return make_error(what + ": expected an array of 3 numbers");
  }
  glm::dvec3 v{j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
    return make_error(what + ": components must be finite");
  }
  return v;
}

Status check_fovy(double fovy, const std::string& what) {
  if (!(fovy > 0.5 && fovy < 179.0)) return make_error(what + ": fovy must be in (0.5, 179) degrees");
  return ok_status();
}
}  // namespace

nlohmann::json Camera::to_json() const {
  return {{"eye", vec_json(eye)}, {"forward", vec_json(forward)}, {"up", vec_json(up)}, {"fovy", fovy_deg}};
}

double Box::bounding_radius() const { return 0.5 * glm::length(max - min); }

Box centred_box(const glm::dvec3& extent) { return Box{-0.5 * extent, 0.5 * extent}; }

Camera orbit_camera(const Box& box, double azimuth_deg, double elevation_deg,
                    double distance_factor, double fovy_deg) {
  const double az = radians(azimuth_deg);
  const double el = radians(elevation_deg);
  // Basis straight from the angles: no look-at degeneracy at the poles.
  const glm::dvec3 forward{-std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), -std::sin(el)};
  const glm::dvec3 right{std::cos(az), std::sin(az), 0.0};
  const glm::dvec3 up = glm::normalize(glm::cross(right, forward));
  const double fit = box.bounding_radius() / std::sin(radians(fovy_deg) * 0.5);
  Camera cam;
  cam.fovy_deg = fovy_deg;
  cam.forward = glm::normalize(forward);
  cam.up = up;
  cam.eye = box.centre() - cam.forward * (fit * distance_factor);
  return cam;
}

Camera look_at(const glm::dvec3& eye, const glm::dvec3& target, glm::dvec3 up, double fovy_deg) {
  Camera cam;
  cam.eye = eye;
  cam.fovy_deg = fovy_deg;
  cam.forward = glm::normalize(target - eye);
  // Fall back to another up when the given one is parallel to the view.
  if (glm::length(glm::cross(cam.forward, up)) < 1e-9 * glm::length(up)) {
    up = std::abs(cam.forward.z) < 0.9 ? glm::dvec3{0, 0, 1} : glm::dvec3{0, 1, 0};
  }
  const glm::dvec3 right = glm::normalize(glm::cross(cam.forward, up));
  cam.up = glm::cross(right, cam.forward);
  return cam;
}

Result<Camera> camera_from_json(const nlohmann::json& j, const Box& box, const std::string& what) {
  if (!j.is_object()) return make_error(what + ": camera must be a JSON object");
  // A misspelt key ("fov", "taget") must not fall back to a default silently.
  for (const auto& [key, value] : j.items()) {
    if (key != "eye" && key != "target" && key != "up" && key != "fovy" && key != "orbit") {
      return make_error(what + ": unknown key \"" + key + "\" (eye, target, up, fovy; or orbit, fovy)");
    }
  }
  double fovy = 30.0;
  if (j.contains("fovy")) {
    if (!j["fovy"].is_number()) return make_error(what + ": fovy must be a number of degrees");
    fovy = j["fovy"].get<double>();
  }
  if (auto s = check_fovy(fovy, what); !s) return s.error();
  if (j.contains("orbit")) {
    if (j.contains("eye") || j.contains("target") || j.contains("up")) {
      return make_error(what + ": \"orbit\" excludes \"eye\", \"target\" and \"up\"");
    }
    const auto& o = j["orbit"];
    if (!o.is_array() || o.size() < 2 || o.size() > 3 ||
        !std::all_of(o.begin(), o.end(), [](const auto& x) { return x.is_number(); })) {
      return make_error(what + ": \"orbit\" must be [azimuth, elevation] or [azimuth, elevation, distance]");
    }
    if (!std::isfinite(o[0].get<double>()) || !std::isfinite(o[1].get<double>())) {
      return make_error(what + ": orbit angles must be finite");
    }
    const double dist = o.size() == 3 ? o[2].get<double>() : 1.0;
    if (!(dist > 0.0) || !std::isfinite(dist)) return make_error(what + ": orbit distance must be > 0");
    return orbit_camera(box, o[0].get<double>(), o[1].get<double>(), dist, fovy);
  }
  if (!j.contains("eye") || !j.contains("target")) {
    return make_error(what + ": camera needs \"orbit\" or \"eye\" and \"target\"");
  }
  auto eye = vec_from_json(j["eye"], what + ": eye");
  if (!eye) return eye.error();
  auto target = vec_from_json(j["target"], what + ": target");
  if (!target) return target.error();
  glm::dvec3 up{0, 0, 1};
  if (j.contains("up")) {
    auto u = vec_from_json(j["up"], what + ": up");
    if (!u) return u.error();
    if (glm::length(*u) == 0.0) return make_error(what + ": up must not be zero");
    up = *u;
  }
  if (glm::length(*target - *eye) == 0.0) return make_error(what + ": eye and target coincide");
  return look_at(*eye, *target, up, fovy);
}

Result<Camera> parse_camera_spec(std::string_view spec, const Box& box) {
  const std::string text(spec);
  if (spec.starts_with("orbit:")) {
    std::string_view rest = spec.substr(6);
    double v[3] = {0.0, 0.0, 1.0};
    int n = 0;
    while (!rest.empty() && n < 3) {
      const auto comma = rest.find(',');
      const std::string_view part = rest.substr(0, comma);
      const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), v[n]);
      if (ec != std::errc{} || ptr != part.data() + part.size() || !std::isfinite(v[n])) {
        return make_error("camera '" + text + "': '" + std::string(part) + "' is not a number (expected orbit:AZ,EL[,DIST])");
      }
      ++n;
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      if (comma != std::string_view::npos && rest.empty()) n = -1;  // trailing comma
    }
    if (n < 2 || !rest.empty()) return make_error("camera '" + text + "': expected orbit:AZ,EL[,DIST]");
    if (!(v[2] > 0.0)) return make_error("camera '" + text + "': DIST must be > 0");
    return orbit_camera(box, v[0], v[1], v[2]);
  }
  if (path_missing(text)) {
    return make_error("camera '" + text + "': neither orbit:AZ,EL[,DIST] nor a readable JSON file");
  }
  auto j = read_json_file(text, JsonLimits{std::size_t{1} << 20, 16});  // a camera is a few lines
  if (!j) return make_error("camera " + j.error().message);
  return camera_from_json(*j, box, text);
}

Status validate(const TileView& view) {
  if (view.wall_width == 0 || view.wall_height == 0) return make_error("wall size must be at least 1x1");
  if (view.wall_width > 65536 || view.wall_height > 65536) return make_error("wall size must be at most 65536 per side");
  const auto& t = view.tile;
  if (t.width == 0 || t.height == 0) return make_error("tile size must be at least 1x1");
  if (std::uint64_t{t.x} + t.width > view.wall_width || std::uint64_t{t.y} + t.height > view.wall_height) {
    return make_error("tile " + std::to_string(t.x) + "," + std::to_string(t.y) + "," +
                      std::to_string(t.width) + "," + std::to_string(t.height) +
                      " does not fit in the wall of " + std::to_string(view.wall_width) + "x" +
                      std::to_string(view.wall_height));
  }
  return ok_status();
}

ImagePlane image_plane(const Camera& camera, std::uint32_t wall_width, std::uint32_t wall_height) {
  const double half_h = std::tan(radians(camera.fovy_deg) * 0.5);
  const double aspect = static_cast<double>(wall_width) / static_cast<double>(wall_height);
  const glm::dvec3 right = glm::normalize(glm::cross(camera.forward, camera.up));
  return {camera.forward, right * (half_h * aspect), camera.up * half_h};
}

Ray wall_ray(const Camera& camera, std::uint32_t wall_width, std::uint32_t wall_height,
             double px, double py) {
  const ImagePlane plane = image_plane(camera, wall_width, wall_height);
  const double ndc_x = 2.0 * px / wall_width - 1.0;
  const double ndc_y = 1.0 - 2.0 * py / wall_height;
  return {camera.eye, glm::normalize(plane.forward + ndc_x * plane.right + ndc_y * plane.up)};
}

LowResGrid low_res_grid(const TileView& view, double f) {
  LowResGrid g;
  g.grid_width = static_cast<std::uint32_t>(std::ceil(view.wall_width / f));
  g.grid_height = static_cast<std::uint32_t>(std::ceil(view.wall_height / f));
  // Samples between which the tile's pixel centres interpolate, with one
  // sample of margin: the shader computes the same floor() in float32, and
  // the margin keeps it inside the rendered range.
  const auto range = [f](std::uint32_t first_px, std::uint32_t count, std::uint32_t grid,
                         std::uint32_t& origin, std::uint32_t& size) {
    const double lo = std::floor((first_px + 0.5) / f - 0.5) - 1.0;
    const double hi = std::floor((first_px + count - 0.5) / f - 0.5) + 2.0;
    const double last = static_cast<double>(grid) - 1.0;
    const auto a = static_cast<std::uint32_t>(std::clamp(lo, 0.0, last));
    const auto b = static_cast<std::uint32_t>(std::clamp(hi, 0.0, last));
    origin = a;
    size = b - a + 1;
  };
  range(view.tile.x, view.tile.width, g.grid_width, g.origin_x, g.width);
  range(view.tile.y, view.tile.height, g.grid_height, g.origin_y, g.height);
  return g;
}

}  // namespace voltune
