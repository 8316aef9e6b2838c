#pragma once
// Command-line flags of the render parameters, from the table: every command
// that takes parameters (render, bench, gui) spells them the same way.
//   Number, Unsigned: --KEY VALUE      (KEY in kebab case: --sample-dist)
//   Bool:             --no-KEY         (the default is on)  or --KEY (off)
//   Choice:           --KEY NAME       (--gradients central)
//   Colour:           --KEY R,G,B      (--background 0,0,0.2)
// "lighting.ambient" becomes --lighting-ambient.
#include <array>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "common/render_params.hpp"
#include "common/result.hpp"

namespace voltune {

// "sampleDist" -> "--sample-dist"; a Bool that defaults on -> "--no-ert".
std::string param_flag(const ParamRow& row);

class ParamFlags {
 public:
  // Declares one flag per row on `cmd` (the values stay here, so this object
  // must outlive the parse). `what`: which rows (all, or only the ones a
  // sweep does not range: sweeps give those as lists).
  enum class Rows { All, NotRanged };
  void add_to(CLI::App& cmd, Rows rows = Rows::All);
  // `base` with the flags given applied, validated; an error names the flag.
  Result<RenderParams> apply(const RenderParams& base) const;

 private:
  std::array<std::string, kRenderParamTable.size()> text_{};
  std::array<bool, kRenderParamTable.size()> flag_{};
  std::array<CLI::Option*, kRenderParamTable.size()> option_{};
};

}  // namespace voltune
