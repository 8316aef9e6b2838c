#include "head/study/sweep_grid.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

namespace voltune::sweep {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

Result<double> parse_number(std::string_view text, const std::string& what) {
  const std::string_view t = trim(text);
  double v = 0.0;
  const char* end = t.data() + t.size();
  const auto [ptr, ec] = std::from_chars(t.data(), end, v);
  if (t.empty() || ec != std::errc{} || ptr != end) {
    return make_error(what + ": '" + std::string(text) + "' is not a number");
  }
  if (!std::isfinite(v)) return make_error(what + ": '" + std::string(text) + "' is not finite");
  return v;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t at = s.find(sep, start);
    if (at == std::string_view::npos) {
      out.push_back(s.substr(start));
      return out;
    }
    out.push_back(s.substr(start, at - start));
    start = at + 1;
  }
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

Result<std::vector<double>> parse_grid(std::string_view text, const std::string& what) {
  const std::string_view t = trim(text);
  if (t.empty()) return make_error(what + ": empty; give a list '0.5,1,2' or a range 'A:B:STEP'");
  std::vector<double> values;
  if (t.find(':') != std::string_view::npos) {
    const auto parts = split(t, ':');
    if (parts.size() != 3) return make_error(what + ": a range is A:B:STEP, got '" + std::string(t) + "'");
    auto a = parse_number(parts[0], what + " (A of A:B:STEP)");
    if (!a) return a.error();
    auto b = parse_number(parts[1], what + " (B of A:B:STEP)");
    if (!b) return b.error();
    auto step = parse_number(parts[2], what + " (STEP of A:B:STEP)");
    if (!step) return step.error();
    if (!(*step > 0.0)) return make_error(what + ": STEP must be > 0, got " + number_text(*step));
    if (*b < *a) return make_error(what + ": B (" + number_text(*b) + ") is below A (" + number_text(*a) + ")");
    const double count = std::floor((*b - *a) / *step + 1e-9) + 1.0;
    if (!(count <= static_cast<double>(kMaxGridPoints))) {
      return make_error(what + ": " + std::string(t) + " has more than " + std::to_string(kMaxGridPoints) + " points");
    }
    const double limit = *b + *step * 1e-9;
    for (std::size_t i = 0;; ++i) {
      const double v = *a + static_cast<double>(i) * *step;
      if (v > limit) break;
      values.push_back(v);
    }
    return values;
  }
  const auto parts = split(t, ',');
  if (parts.size() > kMaxGridPoints) {
    return make_error(what + ": more than " + std::to_string(kMaxGridPoints) + " values");
  }
  for (std::size_t i = 0; i < parts.size(); ++i) {
    auto v = parse_number(parts[i], what + " (value " + std::to_string(i + 1) + ")");
    if (!v) return v.error();
    for (double seen : values) {
      if (close(seen, *v)) return make_error(what + ": " + number_text(*v) + " is listed twice");
    }
    values.push_back(*v);
  }
  return values;
}

std::string_view to_string(Toggle t) {
  switch (t) {
    case Toggle::Ert: return "ert";
    case Toggle::Ess: return "ess";
    case Toggle::Adaptive: return "adaptive";
    case Toggle::Shading: return "shading";
    case Toggle::EssGrid: return "essGrid";
    case Toggle::Pregrad: return "pregrad";
  }
  return "?";
}

Result<std::vector<Toggle>> parse_toggles(std::string_view text, const std::string& what) {
  std::vector<Toggle> out;
  if (trim(text).empty()) return out;
  for (const auto part : split(text, ',')) {
    const std::string_view name = trim(part);
    bool found = false;
    for (Toggle t : kAllToggles) {
      if (name != to_string(t)) continue;
      if (std::find(out.begin(), out.end(), t) != out.end()) {
        return make_error(what + ": '" + std::string(name) + "' is listed twice");
      }
      out.push_back(t);
      found = true;
    }
    if (!found) {
      return make_error(what + ": unknown toggle '" + std::string(name) + "' (ert, ess, adaptive, shading, essGrid, pregrad)");
    }
  }
  return out;
}

bool Setting::get(Toggle t) const {
  switch (t) {
    case Toggle::Ert: return ert;
    case Toggle::Ess: return ess;
    case Toggle::Adaptive: return adaptive;
    case Toggle::Shading: return shading;
    case Toggle::EssGrid: return ess_grid;
    case Toggle::Pregrad: return pregrad;
  }
  return false;
}

void Setting::set(Toggle t, bool on) {
  switch (t) {
    case Toggle::Ert: ert = on; break;
    case Toggle::Ess: ess = on; break;
    case Toggle::Adaptive: adaptive = on; break;
    case Toggle::Shading: shading = on; break;
    case Toggle::EssGrid: ess_grid = on; break;
    case Toggle::Pregrad: pregrad = on; break;
  }
}

bool same_setting(const Setting& a, const Setting& b) {
  return close(a.sample_dist, b.sample_dist) && close(a.image_factor, b.image_factor) && a.ert == b.ert &&
         a.ess == b.ess && a.adaptive == b.adaptive && a.shading == b.shading && a.ess_grid == b.ess_grid &&
         a.pregrad == b.pregrad;
}

std::string label(const Setting& s) {
  std::string out = "sd=" + number_text(s.sample_dist) + " f=" + number_text(s.image_factor);
  for (Toggle t : kAllToggles) {
    out += s.get(t) ? " " : " -";
    out += to_string(t);
  }
  return out;
}

nlohmann::json to_json(const Setting& s) {
  return {{"sampleDist", s.sample_dist}, {"imageFactor", s.image_factor}, {"ert", s.ert},
          {"ess", s.ess},                {"adaptive", s.adaptive},        {"shading", s.shading},
          {"essGrid", s.ess_grid},       {"pregrad", s.pregrad}};
}

Setting setting_of(const RenderParams& p) {
  return {p.sample_dist, p.image_factor, p.ert, p.ess, p.adaptive, p.shading, p.ess_grid,
          p.gradients != GradientSource::Central};
}

RenderParams apply_setting(const RenderParams& base, const Setting& s) {
  RenderParams p = base;
  p.sample_dist = s.sample_dist;
  p.image_factor = s.image_factor;
  p.ert = s.ert;
  p.ess = s.ess;
  p.adaptive = s.adaptive;
  p.shading = s.shading;
  p.ess_grid = s.ess_grid;
  // pregrad on keeps what the base asked (auto or precomputed); off is the paper's central differences.
  if (!s.pregrad) p.gradients = GradientSource::Central;
  else if (base.gradients == GradientSource::Central) p.gradients = GradientSource::Auto;
  return p;
}

bool same_params(const RenderParams& a, const RenderParams& b) {
  return same_setting(setting_of(a), setting_of(b)) && close(a.ert_threshold, b.ert_threshold) &&
         a.ess_factor == b.ess_factor && close(a.background.x, b.background.x) &&
         close(a.background.y, b.background.y) && close(a.background.z, b.background.z) &&
         close(a.lighting.ambient, b.lighting.ambient) && close(a.lighting.diffuse, b.lighting.diffuse) &&
         close(a.lighting.specular, b.lighting.specular) && close(a.lighting.shininess, b.lighting.shininess);
}

std::vector<Setting> toggle_combinations(const Setting& base, const std::vector<Toggle>& toggles) {
  std::vector<Setting> out;
  const std::size_t n = std::size_t{1} << toggles.size();
  out.reserve(n);
  for (std::size_t mask = 0; mask < n; ++mask) {
    Setting s = base;
    for (std::size_t i = 0; i < toggles.size(); ++i) {
      if ((mask >> i) & 1U) s.set(toggles[i], !base.get(toggles[i]));
    }
    out.push_back(s);
  }
  return out;
}

Result<std::vector<Setting>> grid_settings(const Grid& grid, const RenderParams& base) {
  if (grid.sample_dists.empty()) return make_error("--sample-dist: no values");
  if (grid.image_factors.empty()) return make_error("--image-factor: no values");
  for (double v : grid.sample_dists) {
    RenderParams p = base;
    p.sample_dist = v;
    if (auto s = validate(p); !s) return make_error("--sample-dist: " + s.error().message);
  }
  for (double v : grid.image_factors) {
    RenderParams p = base;
    p.image_factor = v;
    if (auto s = validate(p); !s) return make_error("--image-factor: " + s.error().message);
  }
  const std::size_t total = grid.sample_dists.size() * grid.image_factors.size() * (std::size_t{1} << grid.toggles.size());
  if (total > kMaxGridPoints) {
    return make_error("the grid has " + std::to_string(total) + " settings, more than " +
                      std::to_string(kMaxGridPoints));
  }
  std::vector<Setting> out;
  out.reserve(total);
  for (const Setting& combo : toggle_combinations(setting_of(base), grid.toggles)) {
    for (double sd : grid.sample_dists) {
      for (double f : grid.image_factors) {
        Setting s = combo;
        s.sample_dist = sd;
        s.image_factor = f;
        out.push_back(s);
      }
    }
  }
  return out;
}

}  // namespace voltune::sweep
