#include "head/study/sweep_grid.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "common/param_flags.hpp"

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

std::vector<Toggle> all_toggles() {
  std::vector<Toggle> out;
  for (const auto& row : render_param_table()) {
    if (row.sweep == SweepUse::Toggle) out.push_back(&row);
  }
  return out;
}

Result<std::vector<Toggle>> parse_toggles(std::string_view text, const std::string& what) {
  std::vector<Toggle> out;
  if (trim(text).empty()) return out;
  const std::vector<Toggle> known = all_toggles();
  for (const auto part : split(text, ',')) {
    const std::string_view name = trim(part);
    const auto it = std::find_if(known.begin(), known.end(), [&](Toggle t) { return t->toggle_name() == name; });
    if (it == known.end()) {
      std::string list;
      for (Toggle t : known) list += (list.empty() ? "" : ", ") + std::string(t->toggle_name());
      return make_error(what + ": unknown toggle '" + std::string(name) + "' (" + list + ")");
    }
    if (std::find(out.begin(), out.end(), *it) != out.end()) {
      return make_error(what + ": '" + std::string(name) + "' is listed twice");
    }
    out.push_back(*it);
  }
  return out;
}

std::string toggle_names() {
  std::string out;
  for (Toggle t : all_toggles()) out += (out.empty() ? "" : ",") + std::string(t->toggle_name());
  return out;
}

std::string range_flag(std::string_view key) { return param_flag(*find_param(key)); }

std::string toggles_text(const RenderParams& p) {
  std::string out;
  for (Toggle t : all_toggles()) {
    if (!out.empty()) out += ' ';
    if (!toggle_state(*t, p)) out += '-';
    out += t->toggle_name();
  }
  return out;
}

std::vector<RenderParams> toggle_combinations(const RenderParams& base, const std::vector<Toggle>& toggles) {
  std::vector<RenderParams> out;
  const std::size_t n = std::size_t{1} << toggles.size();
  out.reserve(n);
  for (std::size_t mask = 0; mask < n; ++mask) {
    RenderParams s = base;
    for (std::size_t i = 0; i < toggles.size(); ++i) {
      if ((mask >> i) & 1U) set_toggle(*toggles[i], s, !toggle_state(*toggles[i], base));
    }
    out.push_back(s);
  }
  return out;
}

Result<std::vector<RenderParams>> grid_settings(const Grid& grid, const RenderParams& base) {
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
  std::vector<RenderParams> out;
  out.reserve(total);
  for (const RenderParams& combo : toggle_combinations(base, grid.toggles)) {
    for (double sd : grid.sample_dists) {
      for (double f : grid.image_factors) {
        RenderParams s = combo;
        s.sample_dist = sd;
        s.image_factor = f;
        out.push_back(s);
      }
    }
  }
  return out;
}

}  // namespace voltune::sweep
