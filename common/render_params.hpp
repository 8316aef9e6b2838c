#pragma once
// The knobs of the ray caster, as the paper names them, and the one table
// that describes each of them (render_param_table()): every place that lists
// parameters (JSON, the strict reader, CSV columns, plot axes, GUI widgets,
// command-line flags, sweep toggles, comparisons) reads the table instead of
// spelling the list again. Adding a parameter: docs/architecture.md.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "common/result.hpp"

namespace voltune {

class JsonReader;

struct Lighting {
  double ambient = 0.25;
  double diffuse = 0.7;
  double specular = 0.35;
  double shininess = 32.0;
  bool operator==(const Lighting&) const = default;
};

// Where the shading gradient comes from. Central: six extra trilinear fetches
// per shaded sample (the paper's method). Precomputed: central differences at
// the voxels, stored beside the value in one RGBA texture (one fetch gives
// value and gradient; costs 4 or 8 bytes per voxel). Auto: precomputed when
// shading is on and the texture fits the device's memory budget.
enum class GradientSource { Auto, Central, Precomputed };
const char* to_string(GradientSource g);
Result<GradientSource> parse_gradient_source(std::string_view text);

// The defaults are these initialisers; the table below describes each field.
struct RenderParams {
  double sample_dist = 0.5;     // step length in voxels of the smallest spacing
  double image_factor = 1.0;    // render at ceil(W/f) x ceil(H/f), upscale bilinearly
  bool ert = true;              // early ray termination
  double ert_threshold = 0.99;  // accumulated opacity that stops a ray
  bool ess = true;              // empty-space skipping
  std::uint32_t ess_factor = 6; // steps advanced at once while transparent
  bool adaptive = true;         // step back ess_factor - 1 and resample on a hit
  bool shading = true;          // Blinn-Phong with central-difference gradients
  bool ess_grid = true;         // skip bricks the transfer function makes empty (occupancy grid)
  GradientSource gradients = GradientSource::Auto;
  glm::dvec3 background{0.0, 0.0, 0.0};
  Lighting lighting;
  bool opacity_table = true;    // TF table baked for the step's opacity (no per-sample exp2/log2)
  bool preintegrated = false;   // segments looked up pre-integrated over (front, back) values

  bool operator==(const RenderParams&) const = default;
  nlohmann::json to_json() const;
};

// ---- the table ----------------------------------------------------------------

enum class ParamKind : std::uint8_t { Bool, Number, Unsigned, Choice, Colour };
// What sweeps and the tuner may do with it: range over values (--sample-dist
// LIST) or switch it on and off (--toggle NAME).
enum class SweepUse : std::uint8_t { None, Range, Toggle };
// How the plot shows it: a continuous axis, an on/off axis, or not at all.
enum class PlotUse : std::uint8_t { None, Continuous, Toggle };
// How it reaches the shader: a field of the frame's uniforms, a
// specialization constant (a variant compiled without the effect when off),
// or the host alone (image size, which variant or texture to use).
enum class ShaderPath : std::uint8_t { Uniform, SpecConstant, Host };

struct ParamRow {
  std::string_view key;    // the one name: JSON key ("lighting.ambient" nests), plot axis, CSV column
  std::string_view label;  // what it is, in words (GUI tooltip, --help, docs)
  std::string_view unit;   // "" when dimensionless
  ParamKind kind = ParamKind::Number;
  double lo = 0.0, hi = 0.0;          // valid range (Number, Unsigned; each channel of a Colour)
  double gui_lo = 0.0, gui_hi = 0.0;  // the GUI widget's range; gui_lo == gui_hi: not in the GUI
  bool gui_log = false;               // logarithmic slider
  std::string_view gui_enabled_by;    // a Bool key the widget is greyed out without ("" none)
  // A full params object (protocol, records) must have it; false for keys
  // added within a version, which default when absent.
  bool required = true;
  // A full params object without the key (written before the row existed):
  // the value those writers rendered with; nothing: the default.
  std::optional<double> absent;
  // What the high-quality reference renders with (reference_params());
  // nothing: the value of the frame it is the reference of.
  std::optional<double> reference;
  SweepUse sweep = SweepUse::None;
  std::string_view sweep_name;  // --toggle name and sweep CSV column ("" = key)
  PlotUse plot = PlotUse::None;
  std::string_view plot_name;   // axis key ("" = key)
  bool plot_shown = false;      // among the axes a new plot shows
  ShaderPath shader = ShaderPath::Uniform;
  std::span<const std::string_view> choices;  // Choice: the names, value = index
  // Choice under --toggle: off is toggle_off; on is any other choice, and
  // switching on from toggle_off picks toggle_on.
  int toggle_off = 0, toggle_on = 1;
  // The value as a double: Bool 0/1, Number, Unsigned, Choice index; a
  // Colour's channel 0..2.
  double (*get)(const RenderParams&, int channel) = nullptr;
  void (*set)(RenderParams&, int channel, double value) = nullptr;
  // The plot's value when it is not get(): what ran rather than what was
  // asked (a record's variant names the effects that ran).
  double (*plot_value)(const RenderParams&, std::string_view variant) = nullptr;

  constexpr int channels() const { return kind == ParamKind::Colour ? 3 : 1; }
  constexpr std::string_view toggle_name() const { return sweep_name.empty() ? key : sweep_name; }
  constexpr std::string_view axis_name() const { return plot_name.empty() ? key : plot_name; }
  constexpr bool in_gui() const { return gui_lo != gui_hi || kind == ParamKind::Bool || kind == ParamKind::Choice; }
};

namespace detail {
inline constexpr std::string_view kGradientNames[] = {"auto", "central", "precomputed"};
}  // namespace detail

// Whether the '+'-joined variant name ("shading+pregrad+ert") has `effect`.
bool variant_has(std::string_view variant, std::string_view effect);

// One row per parameter, in the order of the v1 formats (CSV columns, plot
// axes). New parameters go at the end.
inline constexpr std::array<ParamRow, 17> kRenderParamTable{{
    {.key = "sampleDist", .label = "step length in voxels of the smallest spacing", .unit = "voxels",
     .kind = ParamKind::Number, .lo = 0.001, .hi = 1000.0, .gui_lo = 0.05, .gui_hi = 4.0, .gui_log = true,
     .reference = 0.5, .sweep = SweepUse::Range, .plot = PlotUse::Continuous, .plot_shown = true, .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int) { return p.sample_dist; },
     .set = [](RenderParams& p, int, double v) { p.sample_dist = v; }},
    {.key = "imageFactor", .label = "render at 1/F of the tile's resolution and upscale bilinearly",
     .kind = ParamKind::Number, .lo = 1.0, .hi = 64.0, .gui_lo = 1.0, .gui_hi = 8.0, .reference = 1.0,
     .sweep = SweepUse::Range,
     .plot = PlotUse::Continuous, .plot_shown = true, .shader = ShaderPath::Host,
     .get = [](const RenderParams& p, int) { return p.image_factor; },
     .set = [](RenderParams& p, int, double v) { p.image_factor = v; }},
    {.key = "ert", .label = "early ray termination", .kind = ParamKind::Bool, .reference = 0.0, .sweep = SweepUse::Toggle,
     .plot = PlotUse::Toggle, .plot_shown = true, .shader = ShaderPath::SpecConstant,
     .get = [](const RenderParams& p, int) { return p.ert ? 1.0 : 0.0; },
     .set = [](RenderParams& p, int, double v) { p.ert = v != 0.0; }},
    {.key = "ertThreshold", .label = "accumulated opacity that ends a ray", .kind = ParamKind::Number, .lo = 0.0,
     .hi = 1.0, .gui_lo = 0.5, .gui_hi = 1.0, .gui_enabled_by = "ert", .plot = PlotUse::Continuous,
     .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int) { return p.ert_threshold; },
     .set = [](RenderParams& p, int, double v) { p.ert_threshold = v; }},
    {.key = "ess", .label = "empty-space skipping: n steps at once while transparent", .kind = ParamKind::Bool,
     .reference = 0.0, .sweep = SweepUse::Toggle, .plot = PlotUse::Toggle, .plot_shown = true, .shader = ShaderPath::SpecConstant,
     .get = [](const RenderParams& p, int) { return p.ess ? 1.0 : 0.0; },
     .set = [](RenderParams& p, int, double v) { p.ess = v != 0.0; }},
    {.key = "essFactor", .label = "steps advanced at once through empty space (n)", .unit = "steps",
     .kind = ParamKind::Unsigned, .lo = 1, .hi = 4096, .gui_lo = 1, .gui_hi = 32, .gui_enabled_by = "ess",
     .plot = PlotUse::Continuous, .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int) { return static_cast<double>(p.ess_factor); },
     .set = [](RenderParams& p, int, double v) { p.ess_factor = static_cast<std::uint32_t>(v); }},
    {.key = "adaptive", .label = "after a skip lands in data, step back n-1 and resample at the normal step",
     .kind = ParamKind::Bool, .reference = 0.0, .sweep = SweepUse::Toggle, .plot = PlotUse::Toggle,
     .plot_shown = true, .shader = ShaderPath::SpecConstant,
     .get = [](const RenderParams& p, int) { return p.adaptive ? 1.0 : 0.0; },
     .set = [](RenderParams& p, int, double v) { p.adaptive = v != 0.0; }},
    {.key = "shading", .label = "Blinn-Phong shading with gradients", .kind = ParamKind::Bool,
     .sweep = SweepUse::Toggle, .plot = PlotUse::Toggle, .shader = ShaderPath::SpecConstant,
     .get = [](const RenderParams& p, int) { return p.shading ? 1.0 : 0.0; },
     .set = [](RenderParams& p, int, double v) { p.shading = v != 0.0; }},
    {.key = "essGrid", .label = "leap over bricks the transfer function makes empty (occupancy grid)",
     // It only skips samples of opacity exactly 0, so the image does not change
     // (tests/display checks it bit for bit): the reference keeps it on.
     .kind = ParamKind::Bool, .required = false, .reference = 1.0, .sweep = SweepUse::Toggle,
     .plot = PlotUse::Toggle, .shader = ShaderPath::SpecConstant,
     .get = [](const RenderParams& p, int) { return p.ess_grid ? 1.0 : 0.0; },
     .set = [](RenderParams& p, int, double v) { p.ess_grid = v != 0.0; }},
    // Toggled and plotted as "pregrad": whether precomputed gradients ran
    // (auto resolves per scene), read off the variant.
    {.key = "gradients", .label = "shading gradients: central differences per sample, or precomputed at the voxels",
     .kind = ParamKind::Choice, .lo = 0, .hi = 2, .required = false, .reference = 1.0 /* central */,
     .sweep = SweepUse::Toggle,
     .sweep_name = "pregrad", .plot = PlotUse::Toggle, .plot_name = "pregrad", .shader = ShaderPath::SpecConstant,
     .choices = detail::kGradientNames, .toggle_off = 1, .toggle_on = 0,
     .get = [](const RenderParams& p, int) { return static_cast<double>(p.gradients); },
     .set = [](RenderParams& p, int, double v) { p.gradients = static_cast<GradientSource>(static_cast<int>(v)); },
     .plot_value = [](const RenderParams&, std::string_view variant) { return variant_has(variant, "pregrad") ? 1.0 : 0.0; }},
    {.key = "background", .label = "background colour (linear RGB)", .kind = ParamKind::Colour, .lo = 0.0, .hi = 1.0,
     .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int c) { return p.background[c]; },
     .set = [](RenderParams& p, int c, double v) { p.background[c] = v; }},
    {.key = "lighting.ambient", .label = "ambient term of Blinn-Phong", .kind = ParamKind::Number, .lo = 0.0, .hi = 10.0,
     .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int) { return p.lighting.ambient; },
     .set = [](RenderParams& p, int, double v) { p.lighting.ambient = v; }},
    {.key = "lighting.diffuse", .label = "diffuse term of Blinn-Phong", .kind = ParamKind::Number, .lo = 0.0, .hi = 10.0,
     .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int) { return p.lighting.diffuse; },
     .set = [](RenderParams& p, int, double v) { p.lighting.diffuse = v; }},
    {.key = "lighting.specular", .label = "specular term of Blinn-Phong", .kind = ParamKind::Number, .lo = 0.0,
     .hi = 10.0, .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int) { return p.lighting.specular; },
     .set = [](RenderParams& p, int, double v) { p.lighting.specular = v; }},
    // At least 1: |n.l|^0 would need pow(0, 0), which GLSL leaves undefined.
    {.key = "lighting.shininess", .label = "specular exponent of Blinn-Phong", .kind = ParamKind::Number, .lo = 1.0,
     .hi = 1000.0, .shader = ShaderPath::Uniform,
     .get = [](const RenderParams& p, int) { return p.lighting.shininess; },
     .set = [](RenderParams& p, int, double v) { p.lighting.shininess = v; }},
    // The reference keeps the exact per-sample formula (docs/raycaster.md: the bound between the two).
    {.key = "opacityTable", .label = "opacity correction baked into the TF table for the step (exact formula per sample when off)",
     .kind = ParamKind::Bool, .required = false, .absent = 0.0, .reference = 0.0, .sweep = SweepUse::Toggle,
     .plot = PlotUse::Toggle, .shader = ShaderPath::SpecConstant,
     .get = [](const RenderParams& p, int) { return p.opacity_table ? 1.0 : 0.0; },
     .set = [](RenderParams& p, int, double v) { p.opacity_table = v != 0.0; }},
    {.key = "preintegrated", .label = "pre-integrated transfer function: each segment from its front and back values",
     .kind = ParamKind::Bool, .required = false, .absent = 0.0, .reference = 0.0, .sweep = SweepUse::Toggle,
     .plot = PlotUse::Toggle, .shader = ShaderPath::SpecConstant,
     .get = [](const RenderParams& p, int) { return p.preintegrated ? 1.0 : 0.0; },
     .set = [](RenderParams& p, int, double v) { p.preintegrated = v != 0.0; }},
}};

constexpr std::span<const ParamRow> render_param_table() { return kRenderParamTable; }

// The row of `key` ("sampleDist", or a toggle or axis name), or nullptr.
const ParamRow* find_param(std::string_view key);
// How many rows the plot shows (its parameter axes, in table order).
constexpr std::size_t plotted_param_count() {
  std::size_t n = 0;
  for (const auto& r : render_param_table()) n += r.plot != PlotUse::None ? 1 : 0;
  return n;
}
inline constexpr std::size_t kPlottedParams = plotted_param_count();

// ---- what the table gives ---------------------------------------------------

// A Toggle row's state (Bool: the flag; Choice: not toggle_off) and its switch.
bool toggle_state(const ParamRow& row, const RenderParams& p);
void set_toggle(const ParamRow& row, RenderParams& p, bool on);
// The sweepable rows' values by name: {"sampleDist": 0.5, ..., "pregrad": true}.
nlohmann::json sweep_json(const RenderParams& p);

// The value's text as it appears in JSON: 0.5, true, "central".
nlohmann::json param_json(const ParamRow& row, const RenderParams& p);
// Reads one row's value from `r` (the object holding the key's last part);
// the row's ranges are checked. false when it failed (r holds the error).
bool read_param(JsonReader& r, std::string_view leaf, const ParamRow& row, RenderParams& p);

// Reads the params object at parent[key] into `p`. Full: every required
// key (the others default when absent). Partial: only the keys present
// override `p`. Unknown keys are errors naming the known ones, unless
// extra_keys_ok (metric records stay readable when a later minor version
// adds a parameter). The result is validate()d either way.
enum class ParamsForm { Full, Partial };
void read_params(JsonReader& parent, std::string_view key, RenderParams& p, ParamsForm form,
                 bool extra_keys_ok = false);
// `base` with the keys of a partial params object replaced; validated.
// Errors name `what.key` ("steps[2].params.sampleDist: ...").
Result<RenderParams> apply_params(const RenderParams& base, const nlohmann::json& overrides, const std::string& what);

// Every field within the table's ranges (the message names the parameter,
// its value and the range: "sampleDist = 0 is out of range [0.001, 1000]").
Status validate(const RenderParams& params);

// Equal within a relative tolerance on numbers, exactly otherwise: a
// record's params against the params that were asked (the JSON round trip
// is exact; 1e-9 covers what any text form keeps).
bool same_params(const RenderParams& a, const RenderParams& b, double relative_tolerance = 1e-9);

// The sweepable knobs in a line: "sampleDist=0.5 imageFactor=1 ert -ess ...
// pregrad" (ranged ones with their value, toggles by name, "-" when off).
std::string params_label(const RenderParams& p);

// The high-quality settings a reference image is rendered with: `base` with
// each row's reference value (the paper's: sampleDist 0.5, imageFactor 1, no
// ERT, ESS or backtracking, central gradients).
RenderParams reference_params(const RenderParams& base);

}  // namespace voltune
