#pragma once
// The parameter grid of `voltune-head sweep` and `tune`: value lists
// ("0.5,1,2" or "A:B:STEP"), the on/off toggles (ert, ess, adaptive,
// shading), and one point of the grid (a Setting) with its conversion to and
// from RenderParams. Docs: docs/study.md.
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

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

// essGrid: occupancy-grid leaps; pregrad: precomputed gradients (off: the
// paper's central differences) -- docs/raycaster.md.
enum class Toggle { Ert, Ess, Adaptive, Shading, EssGrid, Pregrad };
inline constexpr std::array<Toggle, 6> kAllToggles = {Toggle::Ert,     Toggle::Ess,     Toggle::Adaptive,
                                                      Toggle::Shading, Toggle::EssGrid, Toggle::Pregrad};
std::string_view to_string(Toggle t);
// "ert,ess,adaptive,shading,essGrid,pregrad" (any subset, any order, no duplicates); "" is
// the empty list.
Result<std::vector<Toggle>> parse_toggles(std::string_view text, const std::string& what);

// One point of the grid: the two continuous knobs and the four switches.
struct Setting {
  double sample_dist = 0.5;
  double image_factor = 1.0;
  bool ert = true, ess = true, adaptive = true, shading = true;
  bool ess_grid = true, pregrad = true;

  bool get(Toggle t) const;
  void set(Toggle t, bool on);
};

// Equal knobs within a relative 1e-9 and equal switches.
bool same_setting(const Setting& a, const Setting& b);
// "sd=0.5 f=1 ert ess adaptive shading" (switches off are prefixed "-").
std::string label(const Setting& s);
nlohmann::json to_json(const Setting& s);

Setting setting_of(const RenderParams& p);
// `base` with the setting's knobs and switches; every other field from base.
RenderParams apply_setting(const RenderParams& base, const Setting& s);
// Every field equal (doubles within a relative 1e-9): a record's params
// against the params a sweep sent.
bool same_params(const RenderParams& a, const RenderParams& b);

// The toggle states of a grid: 2^toggles.size() combinations, the base
// setting's states first (then each named toggle flipped, binary counting
// with the first toggle as the lowest bit). With no toggles: {base}.
std::vector<Setting> toggle_combinations(const Setting& base, const std::vector<Toggle>& toggles);

// Every combination in "setting order": toggle combinations outermost (in
// the order above), then sample distances, then image factors, each in the
// order given. Validates each against RenderParams' ranges.
struct Grid {
  std::vector<double> sample_dists;
  std::vector<double> image_factors;
  std::vector<Toggle> toggles;
};
Result<std::vector<Setting>> grid_settings(const Grid& grid, const RenderParams& base);

}  // namespace voltune::sweep
