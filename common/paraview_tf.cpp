#include "common/paraview_tf.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"

namespace voltune {

namespace {

using nlohmann::json;
using Rgb = glm::dvec3;

// ---------------------------------------------------------------------------
// Colour conversions as VTK (vtkMath) does them: sRGB with D65 white, the
// 4-digit sRGB matrices, CIE L*a*b* with the reference white (0.9505, 1,
// 1.089), and HSV with hue in [0, 1). ParaView's colour spaces are built on
// these, so the same formulas reproduce what it shows.

double srgb_to_linear(double c) { return c > 0.04045 ? std::pow((c + 0.055) / 1.055, 2.4) : c / 12.92; }
double linear_to_srgb(double c) { return c > 0.0031308 ? 1.055 * std::pow(c, 1.0 / 2.4) - 0.055 : 12.92 * c; }

glm::dvec3 rgb_to_lab(const Rgb& c) {
  const double r = srgb_to_linear(c.r), g = srgb_to_linear(c.g), b = srgb_to_linear(c.b);
  const glm::dvec3 xyz{0.4124 * r + 0.3576 * g + 0.1805 * b, 0.2126 * r + 0.7152 * g + 0.0722 * b,
                       0.0193 * r + 0.1192 * g + 0.9505 * b};
  const glm::dvec3 white{0.9505, 1.0, 1.089};
  glm::dvec3 f;
  for (int i = 0; i < 3; ++i) {
    const double t = xyz[i] / white[i];
    f[i] = t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0;
  }
  return {116.0 * f.y - 16.0, 500.0 * (f.x - f.y), 200.0 * (f.y - f.z)};
}

Rgb lab_to_rgb(const glm::dvec3& lab) {
  const double fy = (lab.x + 16.0) / 116.0;
  const glm::dvec3 f{lab.y / 500.0 + fy, fy, fy - lab.z / 200.0};
  const glm::dvec3 white{0.9505, 1.0, 1.089};
  glm::dvec3 xyz;
  for (int i = 0; i < 3; ++i) {
    const double cube = f[i] * f[i] * f[i];
    xyz[i] = white[i] * (cube > 0.008856 ? cube : (f[i] - 16.0 / 116.0) / 7.787);
  }
  Rgb c{linear_to_srgb(3.2406 * xyz.x - 1.5372 * xyz.y - 0.4986 * xyz.z),
        linear_to_srgb(-0.9689 * xyz.x + 1.8758 * xyz.y + 0.0415 * xyz.z),
        linear_to_srgb(0.0557 * xyz.x - 0.2040 * xyz.y + 1.0570 * xyz.z)};
  // Out of gamut: scale down by the largest channel, then clip below 0 (as VTK does).
  const double top = std::max({c.r, c.g, c.b});
  if (top > 1.0) c /= top;
  return glm::max(c, Rgb(0.0));
}

glm::dvec3 rgb_to_hsv(const Rgb& c) {
  const double hi = std::max({c.r, c.g, c.b});
  const double lo = std::min({c.r, c.g, c.b});
  const double s = hi > 0.0 ? (hi - lo) / hi : 0.0;
  double h = 0.0;
  if (s > 0.0) {
    const double d = hi - lo;
    if (c.r == hi) {
      h = (c.g - c.b) / d / 6.0;
    } else if (c.g == hi) {
      h = 1.0 / 3.0 + (c.b - c.r) / d / 6.0;
    } else {
      h = 2.0 / 3.0 + (c.r - c.g) / d / 6.0;
    }
    if (h < 0.0) h += 1.0;
  }
  return {h, s, hi};
}

Rgb hsv_to_rgb(const glm::dvec3& hsv) {
  const double h6 = std::clamp(hsv.x, 0.0, 1.0) * 6.0;
  const double s = hsv.y, v = hsv.z;
  // The RGB of full saturation and value at this hue, then mixed with grey.
  Rgb pure{std::clamp(std::abs(h6 - 3.0) - 1.0, 0.0, 1.0), std::clamp(2.0 - std::abs(h6 - 2.0), 0.0, 1.0),
           std::clamp(2.0 - std::abs(h6 - 4.0), 0.0, 1.0)};
  return v * (Rgb(1.0 - s) + s * pure);
}

// Moreland's Msh: polar CIELAB ("Diverging Color Maps for Scientific
// Visualization", 2009), with ParaView's thresholds.
glm::dvec3 lab_to_msh(const glm::dvec3& lab) {
  const double m = glm::length(lab);
  const double s = m > 0.001 ? std::acos(lab.x / m) : 0.0;
  const double h = s > 0.001 ? std::atan2(lab.z, lab.y) : 0.0;
  return {m, s, h};
}

glm::dvec3 msh_to_lab(const glm::dvec3& msh) {
  return {msh.x * std::cos(msh.y), msh.x * std::sin(msh.y) * std::cos(msh.z), msh.x * std::sin(msh.y) * std::sin(msh.z)};
}

double angle_between(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2.0 * std::numbers::pi);
  return d > std::numbers::pi ? 2.0 * std::numbers::pi - d : d;
}

// The hue an unsaturated end takes when the other end (`sat`) is saturated,
// so that the perceived change stays close to constant along the segment.
double adjusted_hue(const glm::dvec3& sat, double unsat_m) {
  if (sat.x >= unsat_m - 0.1) return sat.z;
  const double spin = sat.y * std::sqrt(unsat_m * unsat_m - sat.x * sat.x) / (sat.x * std::sin(sat.y));
  return sat.z > -0.3 * std::numbers::pi ? sat.z + spin : sat.z - spin;
}

Rgb diverging(const Rgb& c1, const Rgb& c2, double t) {
  glm::dvec3 m1 = lab_to_msh(rgb_to_lab(c1));
  glm::dvec3 m2 = lab_to_msh(rgb_to_lab(c2));
  // Two distinct saturated ends: white (or the brighter end's M) in between.
  if (m1.y > 0.05 && m2.y > 0.05 && angle_between(m1.z, m2.z) > 0.33 * std::numbers::pi) {
    const double mid = std::max({m1.x, m2.x, 88.0});
    if (t < 0.5) {
      m2 = {mid, 0.0, 0.0};
      t = 2.0 * t;
    } else {
      m1 = {mid, 0.0, 0.0};
      t = 2.0 * t - 1.0;
    }
  }
  if (m1.y < 0.05 && m2.y > 0.05) {
    m1.z = adjusted_hue(m2, m1.x);
  } else if (m2.y < 0.05 && m1.y > 0.05) {
    m2.z = adjusted_hue(m1, m2.x);
  }
  return lab_to_rgb(msh_to_lab((1.0 - t) * m1 + t * m2));
}

Rgb interpolate(ParaViewColorSpace space, bool hsv_wrap, const Rgb& c1, const Rgb& c2, double t) {
  switch (space) {
    case ParaViewColorSpace::RGB:
      return (1.0 - t) * c1 + t * c2;
    case ParaViewColorSpace::Step:
      return t > 0.0 ? c2 : c1;
    case ParaViewColorSpace::Lab:
      return lab_to_rgb((1.0 - t) * rgb_to_lab(c1) + t * rgb_to_lab(c2));
    case ParaViewColorSpace::Diverging:
      return diverging(c1, c2, t);
    case ParaViewColorSpace::HSV:
      break;
  }
  glm::dvec3 h1 = rgb_to_hsv(c1), h2 = rgb_to_hsv(c2);
  if (hsv_wrap && std::abs(h1.x - h2.x) > 0.5) {
    // The short way round the hue circle.
    (h1.x > h2.x ? h1.x : h2.x) -= 1.0;
  }
  glm::dvec3 h = (1.0 - t) * h1 + t * h2;
  if (h.x < 0.0) h.x += 1.0;
  return hsv_to_rgb(h);
}

// vtkPiecewiseFunction's segment shape: the midpoint m is where the curve
// reaches the mean of the two values (a linear remap of t either side of
// it); sharpness 0 is linear, above 0.99 a step at m, in between a Hermite
// curve whose tangents shrink and whose ends flatten as sharpness grows.
double opacity_segment(double y1, double y2, double m, double sharpness, double t) {
  m = std::clamp(m, 1e-5, 1.0 - 1e-5);
  double u = t < m ? 0.5 * t / m : 0.5 + 0.5 * (t - m) / (1.0 - m);
  if (sharpness > 0.99) return u < 0.5 ? y1 : y2;
  if (sharpness < 0.01) return (1.0 - u) * y1 + u * y2;
  if (u < 0.5) {
    u = 0.5 * std::pow(2.0 * u, 1.0 + 10.0 * sharpness);
  } else if (u > 0.5) {
    u = 1.0 - 0.5 * std::pow(2.0 * (1.0 - u), 1.0 + 10.0 * sharpness);
  }
  const double u2 = u * u, u3 = u2 * u;
  const double tangent = (1.0 - sharpness) * (y2 - y1);
  const double y = (2.0 * u3 - 3.0 * u2 + 1.0) * y1 + (-2.0 * u3 + 3.0 * u2) * y2 + (u3 - 2.0 * u2 + u) * tangent +
                   (u3 - u2) * tangent;
  return std::clamp(y, std::min(y1, y2), std::max(y1, y2));
}

// ---------------------------------------------------------------------------
// Piecewise-linear curves with jumps: positions non-decreasing, two equal
// positions hold the values left and right of a jump.

double distance(double a, double b) { return std::abs(a - b); }
double distance(const Rgb& a, const Rgb& b) {
  const Rgb d = glm::abs(a - b);
  return std::max({d.r, d.g, d.b});
}

template <class V>
struct Polyline {
  std::vector<double> x;
  std::vector<V> v;

  void add(double at, const V& value) {
    const std::size_t n = x.size();
    if (n == 0 || x.back() != at) {
      x.push_back(at);
      v.push_back(value);
    } else if (n >= 2 && x[n - 2] == at) {
      // Already a jump here: this is its new right side (or no jump after all).
      v.back() = value;
      if (distance(v[n - 2], value) <= 1e-12) {
        x.pop_back();
        v.pop_back();
      }
    } else if (distance(v.back(), value) > 1e-12) {
      x.push_back(at);  // a jump
      v.push_back(value);
    }
  }

  // Values just left and just right of `at` (in [x.front(), x.back()]).
  std::pair<V, V> at(double u) const {
    const auto lo = std::lower_bound(x.begin(), x.end(), u);
    const auto hi = std::upper_bound(x.begin(), x.end(), u);
    const auto i = static_cast<std::size_t>(lo - x.begin());
    const auto j = static_cast<std::size_t>(hi - x.begin());
    if (i != j) return {v[i], v[j - 1]};
    if (j == 0) return {v.front(), v.front()};
    if (j == x.size()) return {v.back(), v.back()};
    const double t = (u - x[j - 1]) / (x[j] - x[j - 1]);
    const V value = (1.0 - t) * v[j - 1] + t * v[j];
    return {value, value};
  }
};

// Appends samples of f over (t0, t1] (f(t0) = v0 is already there) until
// the chord is within half the tolerance of f at its midpoint and quarters.
template <class V, class F>
void refine(const F& f, double t0, double t1, const V& v0, const V& v1, double span,
            std::vector<std::pair<double, V>>& out) {
  const double tm = 0.5 * (t0 + t1);
  const V vm = f(tm);
  const double err = std::max({distance(vm, 0.5 * (v0 + v1)), distance(f(0.75 * t0 + 0.25 * t1), 0.75 * v0 + 0.25 * v1),
                               distance(f(0.25 * t0 + 0.75 * t1), 0.25 * v0 + 0.75 * v1)});
  // Pieces narrower than 1e-10 of the value range are as fine as it gets.
  if (err > 0.5 * kParaViewResampleTolerance && (t1 - t0) * span > 1e-10) {
    refine(f, t0, tm, v0, vm, span, out);
    refine(f, tm, t1, vm, v1, span, out);
  } else {
    out.emplace_back(t1, v1);
  }
}

// Samples f over [0, 1] (pieces split at `breaks`, each continuous) onto
// positions x0 + t (x1 - x0) of `line`, which already ends at x0; f(0) is
// added there too when `with_start` (after a jump).
template <class V, class F>
void sample(const F& f, double x0, double x1, std::vector<double> breaks, bool with_start, Polyline<V>& line) {
  breaks.insert(breaks.begin(), 0.0);
  breaks.push_back(1.0);
  std::vector<std::pair<double, V>> out;
  V va = f(0.0);
  if (with_start) out.emplace_back(0.0, va);
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
    const double a = breaks[k], b = breaks[k + 1];
    if (!(b > a)) continue;
    const V vb = f(b);
    refine(f, a, b, va, vb, x1 - x0, out);
    va = vb;
  }
  for (const auto& [t, value] : out) {
    line.add(t >= 1.0 ? x1 : (t <= 0.0 ? x0 : x0 + t * (x1 - x0)), value);
  }
}

// ---------------------------------------------------------------------------
// Reading.

// The shortest text that reads back as x: "1", "0.35", "1e+300".
std::string number_text(double x) {
  if (x == std::floor(x) && std::abs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  return json(x).dump();
}

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

struct Tuples {
  std::vector<std::array<double, 4>> rows;
};

// A flat list of 4-tuples (x, ...) whose positions never decrease (at most
// two points share one), the other three checked by `check_row`.
template <class CheckRow>
Result<Tuples> read_tuples(const json& preset, const char* key, const std::string& at, const CheckRow& check_row) {
  const json& list = preset.at(key);
  const std::string field = at + key;
  if (!list.is_array()) return make_error(field + " must be an array of numbers, not " + json_excerpt(list));
  if (list.empty()) return make_error(field + " is empty");
  if (list.size() % 4 != 0) {
    return make_error(field + " holds " + std::to_string(list.size()) +
                      " numbers, not a multiple of 4 (" + (std::string_view(key) == "RGBPoints" ? "x, r, g, b" : "x, alpha, midpoint, sharpness") +
                      " per point)");
  }
  Tuples t;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& e = list[i];
    if (!e.is_number()) return make_error(field + "[" + std::to_string(i) + "] is " + json_excerpt(e) + ", not a number");
    const double x = e.get<double>();
    if (!std::isfinite(x)) return make_error(field + "[" + std::to_string(i) + "] is not a finite number");
    if (i % 4 == 0) t.rows.emplace_back();
    t.rows.back()[i % 4] = x;
  }
  for (std::size_t p = 0; p < t.rows.size(); ++p) {
    const auto& row = t.rows[p];
    const std::string point = field + " point " + std::to_string(p) + " (x = " + number_text(row[0]) + ")";
    if (auto s = check_row(row, point); !s) return s.error();
    if (p > 0 && row[0] < t.rows[p - 1][0]) {
      return make_error(point + ": positions must not decrease, and point " + std::to_string(p - 1) + " is at x = " +
                        number_text(t.rows[p - 1][0]));
    }
    if (p > 1 && row[0] == t.rows[p - 1][0] && row[0] == t.rows[p - 2][0]) {
      return make_error(point + ": three points share this position; at most two may (a jump)");
    }
  }
  if (t.rows.size() > 1 && t.rows.front()[0] == t.rows.back()[0]) {
    return make_error(field + ": every point is at x = " + number_text(t.rows.front()[0]) +
                      "; the points must span a range (or be a single point)");
  }
  return t;
}

// Positions onto [0, 1] by their own [min, max] (in log10 when the preset
// says UseLogScale), as ParaView's rescaling of a preset does.
Status normalise(Tuples& t, bool log_scale, const std::string& field) {
  if (t.rows.size() == 1) {
    // One point: a constant over the whole range.
    const std::array<double, 4> only = t.rows.front();
    t.rows.assign(2, only);
    t.rows.front()[0] = 0.0;
    t.rows.back()[0] = 1.0;
    return ok_status();
  }
  if (log_scale) {
    for (auto& row : t.rows) {
      if (!(row[0] > 0.0)) {
        return make_error(field + ": UseLogScale needs positions above 0, and one is at x = " + number_text(row[0]));
      }
      row[0] = std::log10(row[0]);
    }
  }
  const double lo = t.rows.front()[0], hi = t.rows.back()[0];
  if (!(hi - lo > 0.0) || !std::isfinite(hi - lo)) {
    return make_error(field + ": the range [" + number_text(lo) + ", " + number_text(hi) + "] cannot be rescaled");
  }
  for (auto& row : t.rows) row[0] = (row[0] - lo) / (hi - lo);
  t.rows.front()[0] = 0.0;
  t.rows.back()[0] = 1.0;
  for (std::size_t i = 1; i < t.rows.size(); ++i) {
    // Rounding never reorders, but keep the invariant explicit.
    t.rows[i][0] = std::clamp(t.rows[i][0], t.rows[i - 1][0], 1.0);
  }
  return ok_status();
}

Result<bool> read_flag(const json& preset, const char* key, const std::string& at) {
  const auto it = preset.find(key);
  if (it == preset.end()) return false;
  if (it->is_boolean()) return it->get<bool>();
  if (it->is_number()) {
    const double v = it->get<double>();
    if (v == 0.0 || v == 1.0) return v == 1.0;
  }
  return make_error(at + key + " must be true, false, 0 or 1, not " + json_excerpt(*it));
}

std::string preset_label(const json& preset, std::size_t index) {
  const auto name = preset.find("Name");
  if (name != preset.end() && name->is_string()) return "preset '" + name->get<std::string>() + "'";
  return "preset [" + std::to_string(index) + "]";
}

Result<std::size_t> choose(const json& j, const std::string& what, std::optional<std::string_view> name) {
  if (j.empty()) return make_error(what + ": a ParaView preset file must hold at least one preset, and this array is empty");
  if (!name) {
    if (!j[0].is_object()) return make_error(what + ": preset [0] is " + json_excerpt(j[0]) + ", not an object");
    return std::size_t{0};
  }
  if (name->empty()) return make_error(what + ": no preset name after '#'");
  std::string names;
  std::size_t listed = 0;
  std::optional<std::string> near;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_object()) return make_error(what + ": preset [" + std::to_string(i) + "] is " + json_excerpt(j[i]) + ", not an object");
    const auto n = j[i].find("Name");
    if (n == j[i].end() || !n->is_string()) continue;
    const auto& text = n->get_ref<const std::string&>();
    if (text == *name) return i;
    if (!near && equals_ignoring_case(text, *name)) near = text;
    if (listed < 12) names += (listed ? "', '" : "'") + text;
    ++listed;
  }
  std::string message = what + ": no preset named '" + std::string(*name) + "'";
  if (near) message += " (did you mean '" + *near + "'?)";
  if (listed == 0) return make_error(message + "; no preset in it has a \"Name\"");
  message += "; presets: " + names + "'";
  if (listed > 12) message += " and " + std::to_string(listed - 12) + " more";
  return make_error(message);
}

}  // namespace

bool is_paraview_preset_json(const nlohmann::json& j) { return j.is_array(); }

Result<ParaViewPreset> read_paraview_preset(const nlohmann::json& j, const std::string& what,
                                            std::optional<std::string_view> name) {
  if (!j.is_array()) return make_error(what + ": a ParaView preset file is a JSON array of presets");
  auto index = choose(j, what, name);
  if (!index) return index.error();
  const json& p = j[*index];
  const std::string at = what + ": " + preset_label(p, *index) + ": ";

  ParaViewPreset preset;
  preset.name = what;
  if (const auto n = p.find("Name"); n != p.end()) {
    if (!n->is_string() || n->get_ref<const std::string&>().size() > 4096) {
      return make_error(at + "\"Name\" must be a string of at most 4096 bytes");
    }
    preset.name = n->get<std::string>();
  }
  if (p.contains("IndexedColors")) {
    return make_error(at + "a categorical preset (IndexedColors): voltune's transfer functions are continuous; "
                           "choose a preset with RGBPoints");
  }
  if (const auto cs = p.find("ColorSpace"); cs != p.end()) {
    if (!cs->is_string()) return make_error(at + "ColorSpace must be a string, not " + json_excerpt(*cs));
    const auto& text = cs->get_ref<const std::string&>();
    static constexpr std::pair<std::string_view, ParaViewColorSpace> kSpaces[] = {
        {"RGB", ParaViewColorSpace::RGB}, {"HSV", ParaViewColorSpace::HSV}, {"Lab", ParaViewColorSpace::Lab},
        {"Diverging", ParaViewColorSpace::Diverging}, {"Step", ParaViewColorSpace::Step}};
    const auto it = std::find_if(std::begin(kSpaces), std::end(kSpaces),
                                 [&](const auto& s) { return equals_ignoring_case(s.first, text); });
    if (it == std::end(kSpaces)) {
      return make_error(at + "ColorSpace '" + text + "' is not supported (voltune reads RGB, Diverging, Lab, HSV "
                             "and Step" + (equals_ignoring_case(text, "Lab/CIEDE2000") ? "; Lab/CIEDE2000's path "
                             "through colour space is not reproduced: save the preset with ColorSpace Lab" : "") + ")");
    }
    preset.color_space = it->second;
  }
  auto wrap = read_flag(p, "HSVWrap", at);
  if (!wrap) return wrap.error();
  preset.hsv_wrap = *wrap;
  auto log_scale = read_flag(p, "UseLogScale", at);
  if (!log_scale) return log_scale.error();

  if (!p.contains("RGBPoints")) return make_error(at + "no RGBPoints (x, r, g, b, ...)");
  auto colours = read_tuples(p, "RGBPoints", at, [](const std::array<double, 4>& row, const std::string& point) -> Status {
    static constexpr const char* kNames[] = {"r", "g", "b"};
    for (int c = 1; c < 4; ++c) {
      if (row[c] < 0.0 || row[c] > 1.0) {
        return make_error(point + ": " + kNames[c - 1] + " = " + number_text(row[c]) + " is outside [0, 1]");
      }
    }
    return ok_status();
  });
  if (!colours) return colours.error();
  if (auto s = normalise(*colours, *log_scale, at + "RGBPoints"); !s) return s.error();
  for (const auto& row : colours->rows) preset.colors.push_back({row[0], {row[1], row[2], row[3]}});

  if (p.contains("Points")) {
    auto opacities = read_tuples(p, "Points", at, [](const std::array<double, 4>& row, const std::string& point) -> Status {
      static constexpr const char* kNames[] = {"alpha", "midpoint", "sharpness"};
      for (int c = 1; c < 4; ++c) {
        if (row[c] < 0.0 || row[c] > 1.0) {
          return make_error(point + ": " + kNames[c - 1] + " = " + number_text(row[c]) + " is outside [0, 1]");
        }
      }
      return ok_status();
    });
    if (!opacities) return opacities.error();
    if (auto s = normalise(*opacities, *log_scale, at + "Points"); !s) return s.error();
    for (const auto& row : opacities->rows) preset.opacities.push_back({row[0], row[1], row[2], row[3]});
  } else {
    // ParaView's default opacity map: a linear ramp from 0 to 1 over the range.
    preset.opacities = {{0.0, 0.0, 0.5, 0.0}, {1.0, 1.0, 0.5, 0.0}};
    preset.default_opacity = true;
  }
  return preset;
}

// At a node x_k itself both curves take the end of the segment that ends
// there, (x_{k-1}, x_k], and at the first node that node's value, as VTK does.
glm::dvec3 ParaViewPreset::color(double v) const {
  assert(colors.size() >= 2);
  const auto hi = std::lower_bound(colors.begin(), colors.end(), v, [](const ColorNode& n, double x) { return n.x < x; });
  if (hi == colors.begin()) return colors.front().rgb;
  if (hi == colors.end()) return colors.back().rgb;
  const auto lo = hi - 1;
  return interpolate(color_space, hsv_wrap, lo->rgb, hi->rgb, (v - lo->x) / (hi->x - lo->x));
}

double ParaViewPreset::opacity(double v) const {
  assert(opacities.size() >= 2);
  const auto hi = std::lower_bound(opacities.begin(), opacities.end(), v,
                                   [](const OpacityNode& n, double x) { return n.x < x; });
  if (hi == opacities.begin()) return opacities.front().alpha;
  if (hi == opacities.end()) return opacities.back().alpha;
  const auto lo = hi - 1;
  return opacity_segment(lo->alpha, hi->alpha, lo->midpoint, lo->sharpness, (v - lo->x) / (hi->x - lo->x));
}

Result<TransferFunction> resample_paraview_preset(const ParaViewPreset& preset, const std::string& what) {
  // The colour curve. Each segment continues from the value the previous one
  // ended with (VTK takes the segment ending at a node there), except after
  // a jump (two points at one position), where it starts afresh.
  Polyline<Rgb> colour;
  colour.add(preset.colors.front().x, preset.colors.front().rgb);
  bool after_jump = false;
  for (std::size_t i = 0; i + 1 < preset.colors.size(); ++i) {
    const auto& a = preset.colors[i];
    const auto& b = preset.colors[i + 1];
    if (a.x == b.x) {
      after_jump = true;
      continue;
    }
    switch (preset.color_space) {
      case ParaViewColorSpace::RGB:
        colour.add(a.x, a.rgb);
        colour.add(b.x, b.rgb);
        break;
      case ParaViewColorSpace::Step:
        // a's colour at a.x only, b's on (a.x, b.x].
        colour.add(a.x, a.rgb);
        colour.add(a.x, b.rgb);
        colour.add(b.x, b.rgb);
        break;
      case ParaViewColorSpace::HSV:
      case ParaViewColorSpace::Lab:
      case ParaViewColorSpace::Diverging:
        sample<Rgb>([&](double t) { return interpolate(preset.color_space, preset.hsv_wrap, a.rgb, b.rgb, t); },
                    a.x, b.x, {0.5}, after_jump, colour);
        break;
    }
    after_jump = false;
  }
  if (after_jump) colour.add(preset.colors.back().x, preset.colors.back().rgb);

  // The opacity curve.
  Polyline<double> alpha;
  alpha.add(preset.opacities.front().x, preset.opacities.front().alpha);
  after_jump = false;
  for (std::size_t i = 0; i + 1 < preset.opacities.size(); ++i) {
    const auto& a = preset.opacities[i];
    const auto& b = preset.opacities[i + 1];
    if (a.x == b.x) {
      after_jump = true;
      continue;
    }
    const double m = std::clamp(a.midpoint, 1e-5, 1.0 - 1e-5);
    const double x_mid = a.x + m * (b.x - a.x);
    alpha.add(a.x, a.alpha);
    if (a.sharpness < 0.01) {
      // Exactly two linear pieces meeting at the midpoint.
      if (a.midpoint != 0.5) alpha.add(x_mid, 0.5 * (a.alpha + b.alpha));
      alpha.add(b.x, b.alpha);
    } else if (a.sharpness > 0.99) {
      // A step at the midpoint.
      alpha.add(x_mid, a.alpha);
      alpha.add(x_mid, b.alpha);
      alpha.add(b.x, b.alpha);
    } else {
      sample<double>([&](double t) { return opacity_segment(a.alpha, b.alpha, a.midpoint, a.sharpness, t); }, a.x,
                     b.x, {m}, false, alpha);
    }
    after_jump = false;
  }
  if (after_jump) alpha.add(preset.opacities.back().x, preset.opacities.back().alpha);

  // Both on the union of their positions; a jump in either becomes two
  // points 1e-9 apart (voltune's positions strictly increase), the other
  // curve taken at both.
  std::vector<double> at = colour.x;
  at.insert(at.end(), alpha.x.begin(), alpha.x.end());
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  const auto clamp01 = [](glm::dvec4 c) { return glm::clamp(c, glm::dvec4(0.0), glm::dvec4(1.0)); };
  TransferFunction tf;
  tf.name = preset.name;
  for (std::size_t i = 0; i < at.size(); ++i) {
    const double u = at[i];
    const auto [cl, cr] = colour.at(u);
    const auto [al, ar] = alpha.at(u);
    if (cl == cr && al == ar) {
      tf.points.push_back({u, clamp01(glm::dvec4(cl, al))});
      continue;
    }
    // The ramp goes right of u, or left of it at the end of the range.
    const bool right = i + 1 < at.size();
    const double gap = right ? at[i + 1] - u : (i > 0 ? u - at[i - 1] : 1.0);
    const double delta = std::min(1e-9, 0.25 * gap);
    if (right) {
      const Rgb c = cl == cr ? colour.at(u + delta).first : cr;
      const double a = al == ar ? alpha.at(u + delta).first : ar;
      tf.points.push_back({u, clamp01(glm::dvec4(cl, al))});
      tf.points.push_back({u + delta, clamp01(glm::dvec4(c, a))});
    } else {
      const Rgb c = cl == cr ? colour.at(u - delta).first : cl;
      const double a = al == ar ? alpha.at(u - delta).first : al;
      tf.points.push_back({u - delta, clamp01(glm::dvec4(c, a))});
      tf.points.push_back({u, clamp01(glm::dvec4(cr, ar))});
    }
  }
  if (auto s = validate(tf, what); !s) return s.error();
  return tf;
}

Result<TransferFunction> transfer_function_from_paraview_json(const nlohmann::json& j, const std::string& what,
                                                              std::optional<std::string_view> name) {
  auto preset = read_paraview_preset(j, what, name);
  if (!preset) return preset.error();
  return resample_paraview_preset(*preset, what + ": preset '" + preset->name + "'");
}

Result<nlohmann::json> to_paraview_json(const TransferFunction& tf, const ParaViewExportOptions& options) {
  if (auto s = validate(tf, "transfer function '" + tf.name + "'"); !s) return s.error();
  double lo = 0.0, hi = 1.0;
  if (options.range) {
    std::tie(lo, hi) = *options.range;
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo) || !std::isfinite(hi - lo)) {
      return make_error("data range [" + number_text(lo) + ", " + number_text(hi) +
                        "] must be finite with LO < HI");
    }
  }
  std::vector<TfPoint> points = tf.points;
  // ParaView stretches a preset's first and last point onto the range; voltune
  // is constant beyond its ends: say so with points at 0 and 1.
  if (points.front().value > 0.0) points.insert(points.begin(), {0.0, points.front().rgba});
  if (points.back().value < 1.0) points.push_back({1.0, points.back().rgba});

  json rgb = json::array(), opacity = json::array();
  double previous = -std::numeric_limits<double>::infinity();
  for (const auto& p : points) {
    const double x = p.value == 0.0 ? lo : (p.value == 1.0 ? hi : lo + p.value * (hi - lo));
    if (!(x > previous)) {
      return make_error("data range [" + number_text(lo) + ", " + number_text(hi) +
                        "] cannot keep the control points at " + number_text(p.value) + " and below apart");
    }
    previous = x;
    rgb.insert(rgb.end(), {x, p.rgba.r, p.rgba.g, p.rgba.b});
    opacity.insert(opacity.end(), {x, p.rgba.a, 0.5, 0.0});
  }
  json preset = {{"Name", options.name.empty() ? tf.name : options.name},
                 {"Creator", "voltune"},
                 {"ColorSpace", "RGB"},
                 {"RGBPoints", std::move(rgb)},
                 {"Points", std::move(opacity)}};
  return json::array({std::move(preset)});
}

}  // namespace voltune
