#pragma once
// The parameter grid of `voltune-head sweep` and `tune`: value lists
// ("0.5,1,2" or "A:B:STEP"), the on/off toggles (the render-parameter
// table's sweepable switches), and the grid's points as RenderParams.
// Docs: docs/study.md.
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/render_params.hpp"
#include "common/result.hpp"

namespace voltune::sweep {

// Longest grid axis accepted.
inline constexpr std::size_t kMaxGridPoints = 10000;

// "0.5,1,2" (a list, kept in the order given, duplicates refused) or
// "A:B:STEP" (A, A+STEP, ... up to B inclusive: value i is A + i*STEP,
// computed without accumulation, the last one kept when it is <= B +
// STEP*1e-9). STEP must be > 0 and B >= A. Every value must be finite.
// `what` names the flag in errors ("--sample-dist: ...").
Result<std::vector<double>> parse_grid(std::string_view text, const std::string& what);

// The toggles a sweep may switch: the render-parameter table's rows with
// SweepUse::Toggle (ert, ess, adaptive, shading, essGrid, pregrad), in table order.
using Toggle = const ParamRow*;
std::vector<Toggle> all_toggles();
// A list of toggle names ("ert,essGrid"; any subset, any order, no
// duplicates); "" is the empty list.
Result<std::vector<Toggle>> parse_toggles(std::string_view text, const std::string& what);
// "ert,ess,adaptive,shading,essGrid,pregrad": the names --toggle takes.
std::string toggle_names();
// The flag of a ranged parameter as every command spells it ("--sample-dist").
std::string range_flag(std::string_view key);
// "ert ess -adaptive shading essGrid pregrad": every toggle's state ("-": off).
std::string toggles_text(const RenderParams& p);

// The toggle states of a grid: 2^toggles.size() combinations, the base's
// states first (then each named toggle flipped, binary counting with the
// first toggle as the lowest bit). With no toggles: {base}.
std::vector<RenderParams> toggle_combinations(const RenderParams& base, const std::vector<Toggle>& toggles);

// The grid's points, each a whole RenderParams: toggle combinations
// outermost (in the order above), then sample distances, then image
// factors, each in the order given (sampleDist and imageFactor are the
// table's SweepUse::Range rows, the tuner's model assumes these two).
// Validates each against the table's ranges.
struct Grid {
  std::vector<double> sample_dists;
  std::vector<double> image_factors;
  std::vector<Toggle> toggles;
};
Result<std::vector<RenderParams>> grid_settings(const Grid& grid, const RenderParams& base);

}  // namespace voltune::sweep
