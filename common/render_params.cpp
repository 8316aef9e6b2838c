#include "common/render_params.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"

namespace voltune {

using nlohmann::json;

namespace {

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// "lighting.ambient" -> {"lighting", "ambient"}; "sampleDist" -> {"", "sampleDist"}.
std::pair<std::string_view, std::string_view> split_key(std::string_view key) {
  const auto dot = key.find('.');
  if (dot == std::string_view::npos) return {{}, key};
  return {key.substr(0, dot), key.substr(dot + 1)};
}

// The keys of the top-level object, and of the object named `group`.
std::vector<std::string_view> keys_of(std::string_view group) {
  std::vector<std::string_view> out;
  for (const auto& row : render_param_table()) {
    const auto [g, leaf] = split_key(row.key);
    const std::string_view k = group.empty() ? (g.empty() ? leaf : g) : (g == group ? leaf : std::string_view{});
    if (!k.empty() && std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
  }
  return out;
}

Status check_range(std::string_view name, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return ok_status();
  return make_error(std::string(name) + " = " + number_text(value) + " is out of range [" + number_text(lo) + ", " +
                    number_text(hi) + "]");
}

}  // namespace

const char* to_string(GradientSource g) {
  const auto i = static_cast<std::size_t>(g);
  return i < std::size(detail::kGradientNames) ? detail::kGradientNames[i].data() : "auto";
}

Result<GradientSource> parse_gradient_source(std::string_view text) {
  for (std::size_t i = 0; i < std::size(detail::kGradientNames); ++i) {
    if (text == detail::kGradientNames[i]) return static_cast<GradientSource>(i);
  }
  return make_error("gradients = '" + std::string(text) + "' is not one of auto, central, precomputed");
}

bool variant_has(std::string_view variant, std::string_view effect) {
  std::size_t start = 0;
  while (start <= variant.size()) {
    const std::size_t end = std::min(variant.find('+', start), variant.size());
    if (variant.substr(start, end - start) == effect) return true;
    start = end + 1;
  }
  return false;
}

const ParamRow* find_param(std::string_view key) {
  for (const auto& row : render_param_table()) {
    if (row.key == key || (row.sweep != SweepUse::None && row.toggle_name() == key) ||
        (row.plot != PlotUse::None && row.axis_name() == key)) {
      return &row;
    }
  }
  return nullptr;
}

bool toggle_state(const ParamRow& row, const RenderParams& p) {
  const double v = row.get(p, 0);
  return row.kind == ParamKind::Choice ? static_cast<int>(v) != row.toggle_off : v != 0.0;
}

void set_toggle(const ParamRow& row, RenderParams& p, bool on) {
  if (row.kind != ParamKind::Choice) {
    row.set(p, 0, on ? 1.0 : 0.0);
  } else if (!on) {
    row.set(p, 0, row.toggle_off);
  } else if (!toggle_state(row, p)) {
    row.set(p, 0, row.toggle_on);  // on keeps any other choice it had
  }
}

json sweep_json(const RenderParams& p) {
  json j = json::object();
  for (const auto& row : render_param_table()) {
    if (row.sweep == SweepUse::Range) j[std::string(row.key)] = row.get(p, 0);
    if (row.sweep == SweepUse::Toggle) j[std::string(row.toggle_name())] = toggle_state(row, p);
  }
  return j;
}

json param_json(const ParamRow& row, const RenderParams& p) {
  switch (row.kind) {
    case ParamKind::Bool: return row.get(p, 0) != 0.0;
    case ParamKind::Number: return row.get(p, 0);
    case ParamKind::Unsigned: return static_cast<std::uint64_t>(row.get(p, 0));
    case ParamKind::Choice: return std::string(row.choices[static_cast<std::size_t>(row.get(p, 0))]);
    case ParamKind::Colour: return json::array({row.get(p, 0), row.get(p, 1), row.get(p, 2)});
  }
  return nullptr;
}

json RenderParams::to_json() const {
  json j = json::object();
  for (const auto& row : render_param_table()) {
    const auto [group, leaf] = split_key(row.key);
    (group.empty() ? j : j[std::string(group)])[std::string(leaf)] = param_json(row, *this);
  }
  return j;
}

bool read_param(JsonReader& r, std::string_view leaf, const ParamRow& row, RenderParams& p) {
  switch (row.kind) {
    case ParamKind::Bool: {
      const bool v = r.boolean(leaf);
      if (r.ok()) row.set(p, 0, v ? 1.0 : 0.0);
      break;
    }
    case ParamKind::Number: {
      // The range is validate()'s, so its message names the parameter.
      const double v = r.number(leaf, -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
      if (r.ok()) row.set(p, 0, v);
      break;
    }
    case ParamKind::Unsigned: {
      const auto v = r.uint(leaf, static_cast<std::uint64_t>(row.lo), static_cast<std::uint64_t>(row.hi));
      if (r.ok()) row.set(p, 0, static_cast<double>(v));
      break;
    }
    case ParamKind::Choice: {
      const std::string text = r.string(leaf, 1, 64);
      if (!r.ok()) break;
      const auto it = std::find(row.choices.begin(), row.choices.end(), text);
      if (it == row.choices.end()) {
        std::string list;
        for (const auto c : row.choices) list += (list.empty() ? "" : ", ") + std::string(c);
        r.fail(r.path(leaf), "'" + text + "' is not one of " + list);
      } else {
        row.set(p, 0, static_cast<double>(it - row.choices.begin()));
      }
      break;
    }
    case ParamKind::Colour: {
      const json* a = r.value(leaf, json::value_t::array);
      if (a && a->size() != 3) r.fail(r.path(leaf), "must be [r, g, b]");
      for (int c = 0; a && r.ok() && c < 3; ++c) {
        const double v = r.number_at((*a)[static_cast<std::size_t>(c)], r.path(leaf) + "[" + std::to_string(c) + "]",
                                     -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
        if (r.ok()) row.set(p, c, v);
      }
      break;
    }
  }
  return r.ok();
}

namespace {

void read_params_from(JsonReader r, RenderParams& p, ParamsForm form, bool extra_keys_ok) {
  std::vector<std::string_view> groups;
  for (const auto& row : render_param_table()) {
    const auto [group, leaf] = split_key(row.key);
    if (group.empty()) {
      if (form == ParamsForm::Full ? row.required || r.has(leaf) : r.has(leaf)) {
        read_param(r, leaf, row, p);
      } else if (form == ParamsForm::Full && row.absent) {
        row.set(p, 0, *row.absent);
      }
    } else if (std::find(groups.begin(), groups.end(), group) == groups.end()) {
      groups.push_back(group);
    }
    if (!r.ok()) return;
  }
  for (const auto group : groups) {
    if (form == ParamsForm::Partial && !r.has(group)) continue;
    const std::vector<std::string_view> keys = keys_of(group);
    JsonReader g = r.object(group, extra_keys_ok ? JsonReader::Keys(JsonReader::kAnyKey) : JsonReader::Keys(keys));
    for (const auto& row : render_param_table()) {
      const auto [row_group, leaf] = split_key(row.key);
      if (row_group != group) continue;
      if (form == ParamsForm::Full ? row.required || g.has(leaf) : g.has(leaf)) {
        read_param(g, leaf, row, p);
      } else if (form == ParamsForm::Full && row.absent) {
        row.set(p, 0, *row.absent);
      }
      if (!g.ok()) return;
    }
  }
  if (auto s = validate(p); !s) r.fail(r.path(""), s.error().message);
}

}  // namespace

void read_params(JsonReader& parent, std::string_view key, RenderParams& p, ParamsForm form, bool extra_keys_ok) {
  const std::vector<std::string_view> keys = keys_of("");
  read_params_from(parent.object(key, extra_keys_ok ? JsonReader::Keys(JsonReader::kAnyKey) : JsonReader::Keys(keys)),
                   p, form, extra_keys_ok);
}

Result<RenderParams> apply_params(const RenderParams& base, const json& overrides, const std::string& what) {
  if (overrides.is_null()) return base;
  if (!overrides.is_object()) return make_error(what + ": params must be an object");
  const std::vector<std::string_view> keys = keys_of("");
  RenderParams p = base;
  JsonReader r(overrides, "", what, keys);
  read_params_from(r, p, ParamsForm::Partial, false);
  if (!r.ok()) return r.error();
  return p;
}

Status validate(const RenderParams& p) {
  for (const auto& row : render_param_table()) {
    if (row.kind != ParamKind::Number && row.kind != ParamKind::Unsigned && row.kind != ParamKind::Colour) continue;
    for (int c = 0; c < row.channels(); ++c) {
      // Colours name their channel; a nested key names its last part ("shininess").
      std::string name(split_key(row.key).second);
      if (row.kind == ParamKind::Colour) name += std::string(".") + "rgb"[c];
      if (auto s = check_range(name, row.get(p, c), row.lo, row.hi); !s) return s;
    }
  }
  return ok_status();
}

bool same_params(const RenderParams& a, const RenderParams& b, double tolerance) {
  for (const auto& row : render_param_table()) {
    for (int c = 0; c < row.channels(); ++c) {
      const double x = row.get(a, c), y = row.get(b, c);
      if (row.kind == ParamKind::Number || row.kind == ParamKind::Colour) {
        if (!(std::abs(x - y) <= tolerance * std::max({1.0, std::abs(x), std::abs(y)}))) return false;
      } else if (x != y) {
        return false;
      }
    }
  }
  return true;
}

std::string params_label(const RenderParams& p) {
  std::string out;
  for (const auto& row : render_param_table()) {
    if (row.sweep == SweepUse::None) continue;
    if (!out.empty()) out += ' ';
    if (row.sweep == SweepUse::Range) {
      out += std::string(row.key) + "=" + number_text(row.get(p, 0));
    } else {
      if (!toggle_state(row, p)) out += '-';
      out += row.toggle_name();
    }
  }
  return out;
}

RenderParams reference_params(const RenderParams& base) {
  RenderParams r = base;
  for (const auto& row : render_param_table()) {
    if (row.reference) row.set(r, 0, *row.reference);
  }
  return r;
}

}  // namespace voltune
