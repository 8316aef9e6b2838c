#pragma once
// The name a slip of the keyboard probably meant: the nearest of a list by
// edit distance, if it is near enough. Used for flags and subcommands
// (common/cli_suggestions) and for the keys of JSON files (strict_json).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace voltune {

// Levenshtein distance (insertions, deletions, substitutions).
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate nearest to `word`, if it is close enough to be a slip
// (distance at most a third of the longer name, and at least 1 allowed).
std::optional<std::string> nearest_name(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace voltune
