// ParaView JSON colour-map presets (common/paraview_tf.hpp): import through
// load_transfer_function, export with to_paraview_json, and bad files.
//
// Reference colours and opacities marked "VTK 9.1" are what Debian 12's
// python3-vtk9 returns from vtkColorTransferFunction::GetColor and
// vtkPiecewiseFunction::GetValue for the same points (positions already
// rescaled onto [0, 1], AllowDuplicateScalars on, HSVWrap as the preset says,
// 0 when it says nothing, as ParaView applies presets): the curves ParaView
// shows. The exact curves (ParaViewPreset::color/opacity) agree with them to
// 1e-12; voltune's resampled control points to kParaViewResampleTolerance.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "common/paraview_tf.hpp"
#include "common/transfer_function.hpp"

using namespace voltune;
using nlohmann::json;

namespace {

namespace fs = std::filesystem;

// One folder per process: ctest runs the test cases of this file in parallel.
fs::path test_dir() {
  const auto dir = fs::temp_directory_path() / ("voltune_paraview_tf_test." + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  const auto path = (test_dir() / name).string();
  std::ofstream(path) << text;
  return path;
}

TransferFunction load(const std::string& text, const std::string& suffix = "") {
  const auto path = write("preset.json", text);
  auto tf = load_transfer_function(path + suffix);
  INFO(text);
  if (!tf.ok()) FAIL(tf.error().message);
  return *tf;
}

ParaViewPreset exact(const std::string& text, std::optional<std::string_view> name = std::nullopt) {
  auto p = read_paraview_preset(json::parse(text), "t", name);
  if (!p.ok()) FAIL(p.error().message);
  return *p;
}

struct ColourAt {
  double x;
  glm::dvec3 rgb;
};

// Checks the exact curve (1e-12) and the resampled TF (the tolerance) at each
// position against the reference.
void check_colours(const std::string& text, const std::vector<ColourAt>& reference) {
  const ParaViewPreset p = exact(text);
  const TransferFunction tf = load(text);
  for (const auto& r : reference) {
    INFO("x = " << r.x);
    for (int c = 0; c < 3; ++c) {
      CHECK(p.color(r.x)[c] == Approx(r.rgb[c]).margin(1e-12));
      CHECK(tf.evaluate(r.x)[c] == Approx(r.rgb[c]).margin(kParaViewResampleTolerance));
    }
  }
}

// The largest difference between the resampled TF and the exact curves over
// `n` positions, leaving out 1e-6 either side of the jumps given.
double resampling_error(const std::string& text, const std::vector<double>& jumps = {}, int n = 20001) {
  const ParaViewPreset p = exact(text);
  const TransferFunction tf = load(text);
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = static_cast<double>(i) / (n - 1);
    if (std::any_of(jumps.begin(), jumps.end(), [&](double j) { return std::abs(v - j) < 1e-6; })) continue;
    const glm::dvec4 want(p.color(v), p.opacity(v));
    const glm::dvec4 got = tf.evaluate(v);
    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(got[c] - want[c]));
  }
  return worst;
}

// ParaView's own "Cool to Warm" (Remoting/Views/ColorMaps.json), its default map.
const std::string kCoolToWarm = R"([
  {
    "ColorSpace": "Diverging",
    "Name": "Cool to Warm",
    "NanColor": [1, 1, 0],
    "DefaultMap": true,
    "RGBPoints": [0, 0.23137254902, 0.298039215686, 0.752941176471,
                  0.5, 0.865, 0.865, 0.865,
                  1, 0.705882352941, 0.0156862745098, 0.149019607843]
  }
])";

}  // namespace

TEST_CASE("ParaView RGB presets: positions rescaled, colours linear, opacity a default ramp", "[common.tf][paraview]") {
  const auto tf = load(R"([{"Name": "two", "ColorSpace": "RGB", "Creator": "me", "AboveRangeColor": [1, 1, 1],
                            "RGBPoints": [-1, 0, 0, 0, 0.5, 1, 0.5, 0, 1, 1, 1, 1]}])");
  CHECK(tf.name == "two");
  REQUIRE(tf.points.size() == 3);  // nothing resampled in RGB
  CHECK(tf.points[0].value == 0.0);
  CHECK(tf.points[1].value == Approx(0.75).margin(1e-15));
  CHECK(tf.points[2].value == 1.0);
  CHECK(tf.points[1].rgba.r == 1.0);
  CHECK(tf.points[1].rgba.g == 0.5);
  // No "Points": ParaView's default opacity, a ramp from 0 to 1 over the range.
  CHECK(tf.points[0].rgba.a == 0.0);
  CHECK(tf.points[1].rgba.a == Approx(0.75).margin(1e-15));
  CHECK(tf.points[2].rgba.a == 1.0);
  CHECK(tf.evaluate(0.375).r == Approx(0.5).margin(1e-15));
  CHECK(tf.evaluate(0.375).g == Approx(0.25).margin(1e-15));

  // One colour point: a constant over the range.
  const auto one = load(R"([{"Name": "c", "ColorSpace": "RGB", "RGBPoints": [42, 0.2, 0.4, 0.6]}])");
  CHECK(one.evaluate(0.0).g == 0.4);
  CHECK(one.evaluate(1.0).b == 0.6);
  CHECK(one.evaluate(0.5).a == 0.5);
  // No ColorSpace: read as RGB.
  const auto plain = load(R"([{"Name": "p", "RGBPoints": [0, 0, 0, 0, 1, 1, 0, 0]}])");
  CHECK(plain.points.size() == 2);
  CHECK(plain.evaluate(0.5).r == 0.5);
}

TEST_CASE("ParaView's Cool to Warm (Diverging, Moreland's Msh) as ParaView shows it", "[common.tf][paraview]") {
  // VTK 9.1 at these positions (0.5: the grey node as ParaView shows it, its
  // colour through Lab and back with VTK's 4-digit sRGB matrices).
  check_colours(kCoolToWarm, {{0.0, {0.23137254902, 0.298039215686, 0.752941176471}},
                              {0.1, {0.35195725039101133, 0.4684197150115413, 0.8902509743954675}},
                              {0.25, {0.5535242812881254, 0.6884073924766466, 0.9949151135935986}},
                              {0.4, {0.7537304168841361, 0.8301732236652254, 0.9609557591372208}},
                              {0.5, {0.865005711641845, 0.8650207188400469, 0.8650060758052455}},
                              {0.6, {0.9478076223273516, 0.7948776114910922, 0.716996086611058}},
                              {0.75, {0.958278756669391, 0.6029209175597244, 0.4817269474055517}},
                              {0.9, {0.8422077212755318, 0.3265502373379146, 0.26668592577872924}},
                              {1.0, {0.705880046046505, 0.01581270295995763, 0.14902073375592256}}});
  const auto tf = load(kCoolToWarm);
  CHECK(tf.name == "Cool to Warm");
  CHECK(tf.points.size() > 3);    // resampled
  CHECK(tf.points.size() < 200);  // but frugally (the wall protocol's 64 KiB messages)
  CHECK(resampling_error(kCoolToWarm) <= kParaViewResampleTolerance);
  // Not only VTK's word for it: the preset is Moreland's cool-warm map, whose
  // two ends alone make the Diverging space insert the white (M = 88) middle;
  // ParaView's middle node, grey 0.865 (L* = 87.9), is that white.
  const ParaViewPreset three = exact(kCoolToWarm);
  const ParaViewPreset two = exact(R"([{"ColorSpace": "Diverging", "Name": "ends",
      "RGBPoints": [0, 0.23137254902, 0.298039215686, 0.752941176471, 1, 0.705882352941, 0.0156862745098, 0.149019607843]}])");
  for (int i = 0; i <= 100; ++i) {
    const double v = i / 100.0;
    for (int c = 0; c < 3; ++c) CHECK(two.color(v)[c] == Approx(three.color(v)[c]).margin(4e-4));
  }
  // The middle is a neutral grey, lighter than both ends.
  const glm::dvec3 mid = tf.evaluate(0.5);
  CHECK(mid.r == Approx(0.865).margin(5e-5));
  CHECK(mid.g == Approx(0.865).margin(5e-5));
  CHECK(mid.b == Approx(0.865).margin(5e-5));
}

TEST_CASE("ParaView Lab, HSV and Step colour spaces", "[common.tf][paraview]") {
  // Lab with colours out of gamut on the way (VTK scales them back).
  const std::string lab = R"([{"ColorSpace": "Lab", "Name": "by", "RGBPoints": [0, 0, 0, 1, 1, 1, 1, 0]}])";
  check_colours(lab, {{0.25, {0.5954356182600624, 0.3130807020457941, 0.8371470337193178}},
                      {0.5, {0.7912780760873875, 0.5426009022220484, 0.6654658630851458}},
                      {0.75, {0.9165117699584263, 0.7695818446571294, 0.46356053730528884}}});
  CHECK(resampling_error(lab) <= kParaViewResampleTolerance);
  // Two points at 0.5: a jump (as in ParaView's "Cool to Warm (Extended)").
  const std::string jump = R"([{"ColorSpace": "Lab", "Name": "jump", "RGBPoints": [0, 0.0, 0.0, 0.34902,
      0.5, 0.988235, 0.960784, 0.901961, 0.5, 0.941176, 0.984314, 0.988235, 1, 0.34902, 0.070588, 0.211765]}])";
  check_colours(jump, {{0.25, {0.5368297850488628, 0.44632070135098484, 0.6229784313495561}},
                       {0.5, {0.9882395930072513, 0.9608079303336216, 0.9019680863559322}},
                       {0.75, {0.6520183380434942, 0.5154986331678895, 0.5748899028131135}}});
  CHECK(resampling_error(jump, {0.5}) <= kParaViewResampleTolerance);
  const auto jumped = load(jump);
  CHECK(jumped.evaluate(0.5 + 2e-9).b == Approx(0.988235).margin(kParaViewResampleTolerance));

  // HSV without HSVWrap (ParaView's default for presets): blue to red the
  // long way, through cyan, green and yellow; with it, through magenta.
  const std::string hsv = R"([{"ColorSpace": "HSV", "Name": "h", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}])";
  check_colours(hsv, {{0.25, {0.0, 1.0, 1.0}}, {0.5, {0.0, 1.0, 0.0}}, {0.75, {1.0, 1.0, 0.0}}});
  CHECK(resampling_error(hsv) <= kParaViewResampleTolerance);
  const std::string wrap = R"([{"ColorSpace": "HSV", "HSVWrap": 1, "Name": "w", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}])";
  check_colours(wrap, {{0.25, {0.5, 0.0, 1.0}}, {0.5, {1.0, 0.0, 1.0}}, {0.75, {1.0, 0.0, 0.5}}});
  CHECK(resampling_error(wrap) <= kParaViewResampleTolerance);

  // Step: a node's colour holds on (previous node, node].
  const std::string step = R"([{"ColorSpace": "Step", "Name": "s",
      "RGBPoints": [0, 1, 0, 0, 0.3, 0, 0, 1, 0.7, 0, 1, 0, 1, 1, 1, 1]}])";
  check_colours(step, {{0.0, {1, 0, 0}}, {0.1, {0, 0, 1}}, {0.3, {0, 0, 1}}, {0.31, {0, 1, 0}},
                       {0.7, {0, 1, 0}}, {0.71, {1, 1, 1}}, {1.0, {1, 1, 1}}});
  CHECK(resampling_error(step, {0.0, 0.3, 0.7}) <= 1e-12);
  CHECK(load(step).points.size() == 7);  // 0 and three jumps of two points, and 1
  // Case does not matter in ColorSpace.
  CHECK(load(R"([{"ColorSpace": "diverging", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}])").points.size() > 2);
}

TEST_CASE("ParaView presets saved over a data range map onto [0, 1]", "[common.tf][paraview]") {
  // Saved over [-1000, 3000] (e.g. CT in Hounsfield units): -1000 -> 0,
  // 1000 -> 0.5, 3000 -> 1; Points on the same range.
  const std::string ct = R"([{"ColorSpace": "RGB", "Name": "ct",
      "RGBPoints": [-1000, 0, 0, 0, 200, 0.8, 0.5, 0.4, 3000, 1, 1, 1],
      "Points": [-1000, 0, 0.5, 0, 200, 0, 0.5, 0, 1000, 0.6, 0.5, 0, 3000, 0.9, 0.5, 0]}])";
  const auto tf = load(ct);
  REQUIRE(tf.points.size() == 4);
  CHECK(tf.points[0].value == 0.0);
  CHECK(tf.points[1].value == Approx(0.3).margin(1e-15));  // (200 + 1000) / 4000
  CHECK(tf.points[2].value == Approx(0.5).margin(1e-15));
  CHECK(tf.points[3].value == 1.0);
  CHECK(tf.points[1].rgba == glm::dvec4(0.8, 0.5, 0.4, 0.0));
  CHECK(tf.points[2].rgba.a == 0.6);
  CHECK(tf.points[2].rgba.r == Approx(0.8 + (1000.0 - 200.0) / 2800.0 * 0.2).margin(1e-15));
  // The same preset saved over [0, 1] is the same TF.
  const auto unit = load(R"([{"ColorSpace": "RGB", "Name": "ct",
      "RGBPoints": [0, 0, 0, 0, 0.3, 0.8, 0.5, 0.4, 1, 1, 1, 1],
      "Points": [0, 0, 0.5, 0, 0.3, 0, 0.5, 0, 0.5, 0.6, 0.5, 0, 1, 0.9, 0.5, 0]}])");
  for (int i = 0; i <= 50; ++i) {
    for (int c = 0; c < 4; ++c) CHECK(tf.evaluate(i / 50.0)[c] == Approx(unit.evaluate(i / 50.0)[c]).margin(1e-12));
  }
  // Each function of a preset rescales by its own range, as ParaView's
  // ApplyPreset does: Points over [0, 2000] still span the whole range.
  const auto own = load(R"([{"Name": "own", "RGBPoints": [-1000, 0, 0, 0, 3000, 1, 1, 1],
                             "Points": [0, 0, 0.5, 0, 2000, 1, 0.5, 0]}])");
  CHECK(own.evaluate(0.5).a == Approx(0.5).margin(1e-15));
  CHECK(own.evaluate(1.0).a == 1.0);
  // UseLogScale: positions rescaled in log10 (1, 10, 100 -> 0, 0.5, 1).
  const auto log = load(R"([{"Name": "log", "UseLogScale": true, "RGBPoints": [1, 0, 0, 0, 10, 1, 0, 0, 100, 1, 1, 1]}])");
  REQUIRE(log.points.size() == 3);
  CHECK(log.points[1].value == Approx(0.5).margin(1e-15));
  // A Diverging preset over [-1000, 3000] is Cool to Warm over [0, 1].
  const std::string ctw_ct = R"([{"ColorSpace": "Diverging", "Name": "c", "RGBPoints": [
      -1000, 0.23137254902, 0.298039215686, 0.752941176471, 1000, 0.865, 0.865, 0.865,
      3000, 0.705882352941, 0.0156862745098, 0.149019607843]}])";
  const auto a = load(ctw_ct), b = load(kCoolToWarm);
  REQUIRE(a.points.size() == b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    CHECK(a.points[i].value == Approx(b.points[i].value).margin(1e-12));
    for (int c = 0; c < 3; ++c) CHECK(a.points[i].rgba[c] == Approx(b.points[i].rgba[c]).margin(1e-12));
  }
}

TEST_CASE("ParaView opacity midpoint and sharpness follow vtkPiecewiseFunction", "[common.tf][paraview]") {
  // VTK 9.1: a Hermite segment (midpoint 0.3, sharpness 0.6), then one with
  // midpoint 0.7 and sharpness 0.2.
  const std::string shaped = R"([{"Name": "shaped", "RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1],
      "Points": [0, 0.1, 0.3, 0.6, 0.5, 0.9, 0.7, 0.2, 1, 0.2, 0.5, 0]}])";
  const ParaViewPreset p = exact(shaped);
  const auto tf = load(shaped);
  const std::vector<std::pair<double, double>> vtk = {
      {0.05, 0.10007323483491747}, {0.1, 0.11057354332244532}, {0.15, 0.5},   {0.25, 0.8816843855910961},
      {0.4, 0.899975123142739},    {0.6, 0.893412712771872},   {0.85, 0.55}, {0.9, 0.29127063963826644}};
  for (const auto& [x, a] : vtk) {
    INFO("x = " << x);
    CHECK(p.opacity(x) == Approx(a).margin(1e-12));
    CHECK(tf.evaluate(x).a == Approx(a).margin(kParaViewResampleTolerance));
  }
  CHECK(resampling_error(shaped) <= kParaViewResampleTolerance);

  // Sharpness 0 with another midpoint: exactly two linear pieces (VTK 9.1:
  // 0.25 at 0.125, 0.5 at the midpoint 0.25, 0.75 at 0.625).
  const auto kink = load(R"([{"Name": "k", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],
                              "Points": [0, 0, 0.25, 0, 1, 1, 0.5, 0]}])");
  REQUIRE(kink.points.size() == 3);
  CHECK(kink.points[1].value == 0.25);
  CHECK(kink.points[1].rgba.a == 0.5);
  CHECK(kink.evaluate(0.125).a == Approx(0.25).margin(1e-15));
  CHECK(kink.evaluate(0.625).a == Approx(0.75).margin(1e-15));
  // Sharpness 1: a step at the midpoint (VTK 9.1: 0.2 at 0.3999, 0.7 at 0.4001).
  const std::string step = R"([{"Name": "s", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],
                                "Points": [0, 0.2, 0.4, 1.0, 1, 0.7, 0.5, 0]}])";
  const auto stepped = load(step);
  CHECK(stepped.evaluate(0.3999).a == 0.2);
  CHECK(stepped.evaluate(0.4001).a == 0.7);
  CHECK(resampling_error(step, {0.4}) <= 1e-12);
  // Midpoints 0 and 1 are steep ramps (VTK clamps them to [1e-5, 1 - 1e-5]);
  // sharpness near 1 a steep Hermite curve; repeated positions a jump.
  const std::string extreme = R"([{"Name": "e", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],
      "Points": [0, 0, 0.0, 0.5, 0.2, 1, 1.0, 0.5, 0.4, 0, 0.5, 0.98, 0.6, 1, 0.5, 0, 0.6, 0.3, 0.5, 0, 1, 0.8, 0.5, 0]}])";
  CHECK(resampling_error(extreme, {0.0, 0.2, 0.6}) <= kParaViewResampleTolerance);
  CHECK(load(extreme).points.size() < 400);
}

TEST_CASE("ParaView presets pick by name with FILE.json#Name", "[common.tf][paraview]") {
  const std::string file = R"([
    {"Name": "first", "ColorSpace": "RGB", "RGBPoints": [0, 1, 0, 0, 1, 1, 0, 0]},
    {"Name": "Second One", "ColorSpace": "RGB", "RGBPoints": [0, 0, 1, 0, 1, 0, 1, 0]},
    {"Name": "Second One", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 1, 1, 0, 0, 1]}])";
  CHECK(load(file).name == "first");
  CHECK(load(file).evaluate(0.5).r == 1.0);
  const auto second = load(file, "#Second One");
  CHECK(second.name == "Second One");
  CHECK(second.evaluate(0.5).g == 1.0);  // the first of that name, as ParaView
  // A '#' in the path itself.
  const auto hashed = write("with#hash.json", file);
  CHECK(load_transfer_function(hashed)->name == "first");
  CHECK(load_transfer_function(hashed + "#Second One")->name == "Second One");

  const auto path = write("named.json", file);
  const auto unknown = load_transfer_function(path + "#second one");
  REQUIRE_FALSE(unknown.ok());
  CHECK_THAT(unknown.error().message, Catch::Contains("named.json") && Catch::Contains("no preset named 'second one'") &&
                                          Catch::Contains("did you mean 'Second One'") && Catch::Contains("'first'"));
  const auto empty_name = load_transfer_function(path + "#");
  REQUIRE_FALSE(empty_name.ok());
  CHECK_THAT(empty_name.error().message, Catch::Contains("no preset name after '#'"));
  const auto own = write("own.json", R"({"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 1]]})");
  const auto own_named = load_transfer_function(own + "#x");
  REQUIRE_FALSE(own_named.ok());
  CHECK_THAT(own_named.error().message, Catch::Contains("own.json") && Catch::Contains("voltune's own"));
  const auto missing = load_transfer_function((test_dir() / "nope.json#x").string());
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.error().message, Catch::Contains("nope.json#x") && Catch::Contains("neither a readable file"));
  // A preset name longer than any file name (NAME_MAX 255) is still a name.
  const std::string long_name(300, 'L');
  const auto long_file = write("long.json", R"([{"Name": ")" + long_name + R"(", "RGBPoints": [0, 1, 0, 0, 1, 1, 0, 0]}])");
  const auto picked = load_transfer_function(long_file + "#" + long_name);
  INFO((picked ? "" : picked.error().message));
  REQUIRE(picked.ok());
  CHECK(picked->name == long_name);
}

TEST_CASE("ParaView export and import round trip", "[common.tf][paraview]") {
  const auto check_round_trip = [](const TransferFunction& tf, const ParaViewExportOptions& options) {
    auto j = to_paraview_json(tf, options);
    REQUIRE(j.ok());
    REQUIRE(j->is_array());
    REQUIRE(j->size() == 1);
    const json& preset = (*j)[0];
    CHECK(preset["ColorSpace"] == "RGB");
    CHECK(preset["RGBPoints"].size() % 4 == 0);
    CHECK(preset["Points"].size() == preset["RGBPoints"].size());
    for (std::size_t i = 0; i < preset["Points"].size(); i += 4) {
      CHECK(preset["Points"][i] == preset["RGBPoints"][i]);
      CHECK(preset["Points"][i + 2] == 0.5);
      CHECK(preset["Points"][i + 3] == 0.0);
    }
    if (options.range) {
      CHECK(preset["RGBPoints"][0] == options.range->first);
      CHECK(preset["RGBPoints"][preset["RGBPoints"].size() - 4] == options.range->second);
    }
    // Through the file as the user has it.
    const auto path = write("round.json", j->dump(2));
    auto back = load_transfer_function(path);
    REQUIRE(back.ok());
    CHECK(back->name == preset["Name"].get<std::string>());
    // The TF's own points (plus 0 and 1 where it had none).
    std::vector<TfPoint> want = tf.points;
    if (want.front().value > 0.0) want.insert(want.begin(), {0.0, want.front().rgba});
    if (want.back().value < 1.0) want.push_back({1.0, want.back().rgba});
    REQUIRE(back->points.size() == want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      CHECK(std::abs(back->points[i].value - want[i].value) <= 1e-12);
      for (int c = 0; c < 4; ++c) CHECK(std::abs(back->points[i].rgba[c] - want[i].rgba[c]) <= 1e-9);
    }
    for (int i = 0; i <= 100; ++i) {
      for (int c = 0; c < 4; ++c) CHECK(std::abs(back->evaluate(i / 100.0)[c] - tf.evaluate(i / 100.0)[c]) <= 1e-9);
    }
  };
  // Imported from ParaView (Diverging resampled), out and in again.
  const auto ctw = load(kCoolToWarm);
  check_round_trip(ctw, {});
  check_round_trip(ctw, {"", std::pair{-1000.0, 3000.0}});
  check_round_trip(load(R"([{"Name": "shaped", "RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1],
      "Points": [0, 0.1, 0.3, 0.6, 0.5, 0.9, 0.7, 0.2, 1, 0.2, 0.5, 0]}])"),
                   {"renamed", std::pair{0.0, 4095.0}});
  // voltune's presets; ml and ct-bone start and end at 0 and 1, so the
  // ParaView file has exactly their points.
  for (const auto& name : transfer_function_presets()) {
    INFO(name);
    check_round_trip(*preset_transfer_function(name), {});
    check_round_trip(*preset_transfer_function(name), {"", std::pair{-1024.0, 3071.0}});
  }
  // A TF inside [0, 1] gains end points, so ParaView does not stretch it.
  const TransferFunction inner{"inner", {{0.2, {0, 0, 0, 0}}, {0.6, {1, 0.5, 0, 0.8}}}};
  check_round_trip(inner, {});
  auto j = to_paraview_json(inner, {"", std::pair{10.0, 20.0}});
  REQUIRE(j.ok());
  CHECK((*j)[0]["RGBPoints"] == json::array({10.0, 0.0, 0.0, 0.0, 12.0, 0.0, 0.0, 0.0, 16.0, 1.0, 0.5, 0.0,
                                             20.0, 1.0, 0.5, 0.0}));
  CHECK((*j)[0]["Name"] == "inner");
  check_round_trip(TransferFunction{"single", {{0.5, {0.1, 0.2, 0.3, 0.4}}}}, {});

  // Bad ranges and TFs.
  for (const auto& range : {std::pair{1.0, 1.0}, std::pair{2.0, 1.0}, std::pair{0.0, std::numeric_limits<double>::infinity()},
                            std::pair{-1e308, 1e308}, std::pair{1e15, 1e15 + 0.001}}) {
    auto bad = to_paraview_json(*preset_transfer_function("ml"), {"", range});
    REQUIRE_FALSE(bad.ok());
    CHECK_THAT(bad.error().message, Catch::Contains("data range"));
  }
  auto invalid = to_paraview_json(TransferFunction{"bad", {{0.5, {2, 0, 0, 0}}}});
  REQUIRE_FALSE(invalid.ok());
  CHECK_THAT(invalid.error().message, Catch::Contains("'bad'") && Catch::Contains("[0, 1]"));
}

TEST_CASE("Bad ParaView presets name the file and the problem", "[common.tf][paraview][robust]") {
  const auto fails_with = [](const std::string& text, const std::string& expected) {
    INFO(text);
    auto r = load_transfer_function(write("bad.json", text));
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains(expected) && Catch::Contains("bad.json"));
  };
  const std::string ok_colours = R"("RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1])";
  fails_with("[{\"Name\": \"x\", " + ok_colours, "not valid JSON");
  fails_with("[]", "at least one preset, and this array is empty");
  fails_with("[3]", "preset [0] is 3, not an object");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, 1, 1]}])", "holds 7 numbers, not a multiple of 4");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.5]}])",
             "Points holds 3 numbers, not a multiple of 4 (x, alpha, midpoint, sharpness per point)");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, "1", 1, 1]}])", "RGBPoints[5] is \"1\", not a number");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, null, 1, 1]}])", "RGBPoints[5] is null, not a number");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, NaN, 1, 1, 1]}])", "not valid JSON");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1e400, 1, 1, 1]}])", "number overflow");
  fails_with(R"([{"Name": "a", "RGBPoints": "0 0 0 0"}])", "RGBPoints must be an array of numbers");
  fails_with(R"([{"Name": "a", "RGBPoints": []}])", "RGBPoints is empty");
  fails_with(R"([{"Name": "a"}])", "preset 'a': no RGBPoints");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1, 0.5, 1, 1, 1]}])",
             "preset 'a': RGBPoints point 2 (x = 0.5): positions must not decrease, and point 1 is at x = 1");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 0.5, 1, 1, 1, 0.5, 0, 0, 0, 0.5, 1, 1, 1]}])",
             "three points share this position");
  fails_with(R"([{"Name": "a", "RGBPoints": [2, 0, 0, 0, 2, 1, 1, 1]}])", "every point is at x = 2");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, 1, 1.5, 1]}])",
             "RGBPoints point 1 (x = 1): g = 1.5 is outside [0, 1]");
  fails_with(R"([{"Name": "a", "RGBPoints": [0, -0.1, 0, 0, 1, 1, 1, 1]}])", "r = -0.1 is outside [0, 1]");
  fails_with(R"([{"Name": "a", )" + ok_colours + R"(, "Points": [0, 1.2, 0.5, 0, 1, 1, 0.5, 0]}])",
             "Points point 0 (x = 0): alpha = 1.2 is outside [0, 1]");
  fails_with(R"([{"Name": "a", )" + ok_colours + R"(, "Points": [0, 1, 1.5, 0, 1, 1, 0.5, 0]}])",
             "midpoint = 1.5 is outside [0, 1]");
  fails_with(R"([{"Name": "a", )" + ok_colours + R"(, "Points": [0, 1, 0.5, -1, 1, 1, 0.5, 0]}])",
             "sharpness = -1 is outside [0, 1]");
  fails_with(R"([{"Name": "a", )" + ok_colours + R"(, "Points": [1, 1, 0.5, 0, 0, 1, 0.5, 0]}])",
             "Points point 1 (x = 0): positions must not decrease");
  fails_with(R"([{"Name": "a", )" + ok_colours + R"(, "Points": []}])", "Points is empty");
  fails_with(R"([{"Name": "a", "ColorSpace": "Lab/CIEDE2000", )" + ok_colours + "}]", "Lab/CIEDE2000");
  fails_with(R"([{"Name": "a", "ColorSpace": "CMYK", )" + ok_colours + "}]", "ColorSpace 'CMYK' is not supported");
  fails_with(R"([{"Name": "a", "ColorSpace": 3, )" + ok_colours + "}]", "ColorSpace must be a string");
  fails_with(R"([{"Name": "kaams", "IndexedColors": [1, 1, 1, 0, 0, 0], "Annotations": ["0", "zero"]}])",
             "preset 'kaams': a categorical preset (IndexedColors)");
  fails_with(R"([{"Name": "a", "HSVWrap": "yes", )" + ok_colours + "}]", "HSVWrap must be true, false, 0 or 1");
  fails_with(R"([{"Name": "a", "UseLogScale": true, "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}])",
             "UseLogScale needs positions above 0");
  fails_with(R"([{"Name": 5, )" + ok_colours + "}]", "preset [0]: \"Name\" must be a string");
  fails_with(R"([{"Name": "a", "RGBPoints": [-1e308, 0, 0, 0, 1e308, 1, 1, 1]}])", "cannot be rescaled");
  // The preset named is the one checked; others may be anything but objects.
  const auto path = write("mixed.json", R"([{"Name": "good", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
                                            {"Name": "bad", "RGBPoints": [0, 0, 0]}])");
  CHECK(load_transfer_function(path).ok());
  const auto bad = load_transfer_function(path + "#bad");
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.error().message, Catch::Contains("mixed.json: preset 'bad': RGBPoints holds 3 numbers"));
  const auto not_object = write("notobj.json", R"([{"Name": "good", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}, 7])");
  CHECK_THAT(load_transfer_function(not_object + "#other").error().message,
             Catch::Contains("notobj.json: preset [1] is 7, not an object"));
}
