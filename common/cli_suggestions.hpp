#pragma once
// "Did you mean" for the command line: after CLI11 rejects a parse, the
// argument that matches no subcommand or flag of where it stands, and the
// nearest name that does (edit distance), so `--sample-dst 1` points at
// --sample-dist and `renderr` at render. CLI11 itself only says what it did
// not expect.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/nearest_name.hpp"

namespace voltune {

// One line per unknown argument of argv that has a near name:
// "'--sample-dst' is not a flag of render; did you mean '--sample-dist'?".
// Empty when nothing is near.
std::vector<std::string> cli_suggestions(const CLI::App& app, int argc, const char* const* argv);

}  // namespace voltune
