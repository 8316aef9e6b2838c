#include "common/param_flags.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "common/text_values.hpp"

namespace voltune {

namespace {

std::string kebab(std::string_view key) {
  std::string out;
  for (const char ch : key) {
    if (ch == '.') {
      out += '-';
    } else if (std::isupper(static_cast<unsigned char>(ch))) {
      out += '-';
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    } else {
      out += ch;
    }
  }
  return out;
}

bool on_by_default(const ParamRow& row) { return row.get(RenderParams{}, 0) != 0.0; }

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

// What RenderParams{} holds, as the flag takes it ("1", "central", "0,0,0").
std::string default_text(const ParamRow& row) {
  const RenderParams defaults;
  switch (row.kind) {
    case ParamKind::Choice: {
      const auto index = static_cast<std::size_t>(row.get(defaults, 0));
      return index < row.choices.size() ? std::string(row.choices[index]) : number_text(row.get(defaults, 0));
    }
    case ParamKind::Colour:
      return number_text(row.get(defaults, 0)) + "," + number_text(row.get(defaults, 1)) + "," +
             number_text(row.get(defaults, 2));
    default: {
      std::string text = number_text(row.get(defaults, 0));
      if (row.hi > row.lo) text += ", range " + number_text(row.lo) + " to " + number_text(row.hi);
      return text;
    }
  }
}

std::string help_of(const ParamRow& row) {
  std::string help(row.label);
  if (!row.unit.empty()) help += " (" + std::string(row.unit) + ")";
  if (row.kind == ParamKind::Bool) return (on_by_default(row) ? "Off: " : "On: ") + help;
  if (row.kind == ParamKind::Choice) {
    std::string names;
    for (const auto c : row.choices) names += (names.empty() ? "" : " | ") + std::string(c);
    help += ": " + names;
  }
  return help + "; default " + default_text(row) + "; the JSON key " + std::string(row.key);
}

}  // namespace

std::string param_flag(const ParamRow& row) {
  if (row.kind == ParamKind::Bool) return (on_by_default(row) ? "--no-" : "--") + kebab(row.key);
  return "--" + kebab(row.key);
}

void ParamFlags::add_to(CLI::App& cmd, Rows rows) {
  const auto table = render_param_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    const ParamRow& row = table[i];
    if (rows == Rows::NotRanged && row.sweep == SweepUse::Range) continue;
    if (row.kind == ParamKind::Bool) {
      option_[i] = cmd.add_flag(param_flag(row), flag_[i], help_of(row));
    } else {
      option_[i] = cmd.add_option(param_flag(row), text_[i], help_of(row));
    }
    option_[i]->group("Render parameters");
  }
}

Result<RenderParams> ParamFlags::apply(const RenderParams& base) const {
  RenderParams p = base;
  const auto table = render_param_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (option_[i] == nullptr || option_[i]->count() == 0) continue;
    const ParamRow& row = table[i];
    const std::string flag = param_flag(row);
    switch (row.kind) {
      case ParamKind::Bool: row.set(p, 0, on_by_default(row) ? 0.0 : 1.0); break;
      case ParamKind::Number:
      case ParamKind::Unsigned: {
        auto v = parse_doubles(text_[i], ',', 1, flag);
        if (!v) return v.error();
        if (row.kind == ParamKind::Unsigned && !((*v)[0] >= 0.0 && (*v)[0] == std::floor((*v)[0]))) {
          return make_error(flag + ": '" + text_[i] + "' is not a whole number");
        }
        row.set(p, 0, (*v)[0]);
        break;
      }
      case ParamKind::Choice: {
        std::size_t k = 0;
        while (k < row.choices.size() && row.choices[k] != text_[i]) ++k;
        if (k == row.choices.size()) {
          std::string names;
          for (const auto c : row.choices) names += (names.empty() ? "" : ", ") + std::string(c);
          return make_error(flag + ": '" + text_[i] + "' is not one of " + names);
        }
        row.set(p, 0, static_cast<double>(k));
        break;
      }
      case ParamKind::Colour: {
        auto v = parse_doubles(text_[i], ',', 3, flag);
        if (!v) return v.error();
        for (int c = 0; c < 3; ++c) row.set(p, c, (*v)[static_cast<std::size_t>(c)]);
        break;
      }
    }
  }
  if (auto s = validate(p); !s) return s.error();
  return p;
}

}  // namespace voltune
