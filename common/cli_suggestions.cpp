#include "common/cli_suggestions.hpp"

#include <algorithm>

namespace voltune {

namespace {

std::vector<std::string> flag_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* a = &app; a != nullptr; a = a->get_parent()) {
    for (const CLI::Option* opt : a->get_options()) {
      for (const auto& l : opt->get_lnames()) names.push_back("--" + l);
      for (const auto& s : opt->get_snames()) names.push_back("-" + s);
    }
    if (!a->get_fallthrough()) break;  // a subcommand's parent flags count only where they fall through
  }
  return names;
}

std::vector<std::string> subcommand_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    names.push_back(sub->get_name());
  }
  return names;
}

const CLI::App* subcommand_named(const CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == name) return sub;
  }
  return nullptr;
}

bool known_flag(const std::vector<std::string>& names, const std::string& word) {
  return std::find(names.begin(), names.end(), word) != names.end();
}

std::string where(const CLI::App& app) {
  const std::string& name = app.get_name();
  if (name.empty()) return "the program";
  return app.get_parent() == nullptr ? name.substr(name.find_last_of('/') + 1) : name;  // argv[0] without its folder
}

}  // namespace

std::vector<std::string> cli_suggestions(const CLI::App& app, int argc, const char* const* argv) {
  std::vector<std::string> lines;
  const CLI::App* at = &app;
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word == "--") break;
    if (word.size() > 1 && word[0] == '-') {
      if (const auto eq = word.find('='); eq != std::string::npos) word.resize(eq);
      const auto names = flag_names(*at);
      if (known_flag(names, word)) continue;
      if (const auto near = nearest_name(word, names)) {
        lines.push_back("'" + word + "' is not a flag of " + where(*at) + "; did you mean '" + *near + "'?");
      }
      continue;
    }
    if (const CLI::App* sub = subcommand_named(*at, word)) {
      at = sub;
      continue;
    }
    // Only the first word can be a mistyped subcommand: later bare words
    // are values of flags.
    if (i == 1) {
      if (const auto near = nearest_name(word, subcommand_names(*at))) {
        lines.push_back("'" + word + "' is not a command of " + where(*at) + "; did you mean '" + *near + "'?");
      }
    }
  }
  return lines;
}

}  // namespace voltune
