// The transfer-function editor's model: edits keep the points valid, undo /
// redo restore exactly, hit testing, the histogram, the edited TF's name.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <set>

#include "common/transfer_function.hpp"
#include "common/volume_io.hpp"
#include "head/gui/gui_script.hpp"
#include "head/gui/tf_editor_model.hpp"

using namespace voltune;
using namespace voltune::gui;

namespace {

TransferFunction jet() { return preset_transfer_function("jet").value(); }

void check_valid(const TfEditorModel& m) {
  INFO(m.tf().to_json().dump());
  REQUIRE(validate(m.tf(), "editor"));
  for (std::size_t i = 1; i < m.points().size(); ++i) {
    CHECK(m.points()[i].value - m.points()[i - 1].value >= TfEditorModel::kMinGap * (1.0 - 1e-12));
  }
}

}  // namespace

TEST_CASE("Adding, moving and deleting points keep them sorted and valid", "[gui.tf]") {
  TfEditorModel m(jet());
  CHECK(m.tf().name == "jet");
  CHECK_FALSE(m.edited());
  const std::size_t n = m.points().size();

  // Add between points: the colour the TF has there, selected, sorted.
  const glm::dvec4 at = jet().evaluate(0.45);
  auto i = m.add_point(0.45, 0.9);
  REQUIRE(i);
  CHECK(*i == 3);
  CHECK(m.selected() == i);
  CHECK(m.points().size() == n + 1);
  CHECK(m.points()[3].value == 0.45);
  CHECK(m.points()[3].rgba.a == 0.9);
  CHECK(m.points()[3].rgba.r == Approx(at.r));
  check_valid(m);
  // Too close to an existing point: refused, nothing changes.
  const auto revision = m.revision();
  CHECK_FALSE(m.add_point(0.45 + TfEditorModel::kMinGap / 2.0, 0.1));
  CHECK_FALSE(m.add_point(0.0, 0.5));
  CHECK(m.revision() == revision);
  // Out of range: clamped into [0, 1].
  CHECK_FALSE(m.add_point(-3.0, 2.0));  // clamps onto 0, where a point is
  auto top = m.add_point(TfPoint{0.999, {2.0, -1.0, 0.5, 7.0}});
  REQUIRE(top);
  CHECK(m.points()[*top].rgba == glm::dvec4(1.0, 0.0, 0.5, 1.0));
  check_valid(m);

  // Move: kept between the neighbours, kMinGap away; alpha clamped.
  REQUIRE(m.move_point(3, 0.95, 1.5));  // past its right neighbour (0.6)
  CHECK(m.points()[3].value == Approx(0.6 - TfEditorModel::kMinGap));
  CHECK(m.points()[3].rgba.a == 1.0);
  REQUIRE(m.move_point(3, 0.0, -1.0));  // past its left neighbour (0.3)
  CHECK(m.points()[3].value == Approx(0.3 + TfEditorModel::kMinGap));
  CHECK(m.points()[3].rgba.a == 0.0);
  check_valid(m);
  CHECK_FALSE(m.move_point(3, 0.0, -1.0));  // no change: not an edit
  CHECK_FALSE(m.move_point(99, 0.5, 0.5));
  // The end points move too (the TF is constant beyond them), within [0, 1].
  REQUIRE(m.move_point(0, -0.5, 0.2));
  CHECK(m.points()[0].value == 0.0);
  check_valid(m);

  // Delete: the selection follows; the last point is never deleted.
  m.select(4);
  REQUIRE(m.remove_point(2));
  CHECK(m.selected() == std::size_t{3});
  REQUIRE(m.remove_point(3));
  CHECK_FALSE(m.selected());
  while (m.points().size() > 1) REQUIRE(m.remove_point(0));
  CHECK_FALSE(m.remove_point(0));
  check_valid(m);

  // Colours clamp; NaN is refused.
  REQUIRE(m.set_colour(0, {0.5, 2.0, -1.0}));
  CHECK(m.points()[0].rgba.g == 1.0);
  CHECK(m.points()[0].rgba.b == 0.0);
  CHECK_FALSE(m.set_colour(0, {std::nan(""), 0.0, 0.0}));
  CHECK_FALSE(m.move_point(0, std::nan(""), 0.0));
  CHECK_FALSE(m.add_point(std::nan(""), 0.0));
  check_valid(m);

  // A whole set: validated.
  CHECK_FALSE(m.set_points({{0.5, {0, 0, 0, 0}}, {0.4, {0, 0, 0, 0}}}));
  CHECK_FALSE(m.set_points({}));
  REQUIRE(m.set_points({{0.0, {0, 0, 0, 0}}, {1.0, {1, 1, 1, 1}}}).value());
  CHECK(m.points().size() == 2);
}

TEST_CASE("Undo and redo restore the points, the selection and the name exactly", "[gui.tf]") {
  TfEditorModel m(jet());
  std::vector<TransferFunction> history{m.tf()};
  const auto record = [&] { history.push_back(m.tf()); };
  REQUIRE(m.add_point(0.45, 0.9));
  record();
  REQUIRE(m.move_point(1, 0.1, 0.33));
  record();
  REQUIRE(m.set_colour(2, {0.1, 0.2, 0.3}));
  REQUIRE(m.set_colour(2, {0.4, 0.5, 0.6}));  // a picker's run on one point: one step
  record();
  REQUIRE(m.set_colour(1, {0.9, 0.9, 0.9}));  // another point: a step of its own
  record();
  REQUIRE(m.remove_point(0));
  record();
  REQUIRE(m.set_points({{0.2, {1, 0, 0, 0.5}}, {0.8, {0, 0, 1, 0.1}}}).value());
  record();
  REQUIRE(m.load(preset_transfer_function("ml").value()));
  CHECK(m.tf().name == "ml");
  CHECK(m.base_name() == "ml");
  record();
  REQUIRE(m.undo_depth() == history.size() - 1);

  for (std::size_t k = history.size() - 1; k-- > 0;) {
    REQUIRE(m.undo());
    CHECK(m.tf().to_json() == history[k].to_json());  // bit-exact: doubles compared by their JSON
    CHECK(same_points(m.points(), history[k].points));
  }
  CHECK_FALSE(m.undo());
  CHECK(m.tf().name == "jet");
  CHECK_FALSE(m.edited());
  for (std::size_t k = 1; k < history.size(); ++k) {
    REQUIRE(m.redo());
    CHECK(m.tf().to_json() == history[k].to_json());
  }
  CHECK_FALSE(m.redo());
  // A new edit drops the redo steps.
  REQUIRE(m.undo());
  REQUIRE(m.add_point(0.77, 0.5));
  CHECK_FALSE(m.can_redo());
}

TEST_CASE("A gesture (a drag) is one undo step and an empty one is none", "[gui.tf]") {
  TfEditorModel m(jet());
  const TransferFunction before = m.tf();
  m.begin_gesture();
  for (int k = 1; k <= 30; ++k) REQUIRE(m.move_point(2, 0.3 + 0.005 * k, 0.01 * k));
  m.end_gesture();
  CHECK(m.undo_depth() == 1);
  const TransferFunction after = m.tf();
  REQUIRE(m.undo());
  CHECK(m.tf().to_json() == before.to_json());
  REQUIRE(m.redo());
  CHECK(m.tf().to_json() == after.to_json());
  m.begin_gesture();
  m.end_gesture();
  CHECK(m.undo_depth() == 1);
  // Click to add, drag it: one step back to the TF before the click.
  m.begin_gesture();
  const auto i = m.add_point(0.5, 0.5);
  REQUIRE(i);
  REQUIRE(m.move_point(*i, 0.52, 0.7));
  m.end_gesture();
  CHECK(m.undo_depth() == 2);
  REQUIRE(m.undo());
  CHECK(m.tf().to_json() == after.to_json());
  // The stack is bounded.
  for (std::size_t k = 0; k < TfEditorModel::kMaxUndo + 20; ++k) {
    REQUIRE(m.move_point(1, 0.1, (k % 2 == 0) ? 0.2 : 0.3));
  }
  CHECK(m.undo_depth() == TfEditorModel::kMaxUndo);
}

TEST_CASE("Hit testing picks the nearest point within the radius", "[gui.tf]") {
  TfEditorModel m(TransferFunction{"t", {{0.0, {0, 0, 0, 0}}, {0.5, {1, 1, 1, 0.5}}, {0.52, {1, 1, 1, 0.5}}, {1.0, {1, 1, 1, 1}}}});
  // Radius 0.02 in x, 0.05 in y (e.g. 8 px on a 400 x 160 canvas).
  CHECK(m.hit(0.0, 0.0, 0.02, 0.05) == std::size_t{0});
  CHECK(m.hit(0.015, 0.0, 0.02, 0.05) == std::size_t{0});
  CHECK_FALSE(m.hit(0.025, 0.0, 0.02, 0.05));
  CHECK(m.hit(0.0, 0.04, 0.02, 0.05) == std::size_t{0});
  CHECK_FALSE(m.hit(0.015, 0.04, 0.02, 0.05));  // inside each radius, outside the ellipse
  CHECK(m.hit(0.509, 0.5, 0.02, 0.05) == std::size_t{1});
  CHECK(m.hit(0.512, 0.5, 0.02, 0.05) == std::size_t{2});
  CHECK(m.hit(1.0, 0.97, 0.02, 0.05) == std::size_t{3});
  CHECK_FALSE(m.hit(0.75, 0.75, 0.02, 0.05));
  CHECK_FALSE(m.hit(0.0, 0.0, 0.0, 0.05));
}

TEST_CASE("The histogram bins a known volume's normalised values with log heights", "[gui.tf]") {
  // uint8, value range 0..255: normalised = stored / 255.
  Volume v;
  v.dims = {10, 10, 1};
  v.type = VoxelType::UInt8;
  v.value_min = 0.0;
  v.value_max = 255.0;
  std::vector<std::uint8_t> raw(100, 0);  // 90 zeros
  for (int i = 0; i < 9; ++i) raw[static_cast<std::size_t>(i)] = 128;  // 9 in the middle
  raw[99] = 255;                                                         // 1 at the top
  v.voxels.resize(raw.size());
  std::memcpy(v.voxels.data(), raw.data(), raw.size());
  const Histogram h = histogram_of(v, 4);
  REQUIRE(h.counts.size() == 4);
  CHECK(h.total == 100);
  CHECK(h.counts == std::vector<std::uint64_t>{90, 0, 9, 1});  // 128/255 = 0.502 -> bin 2; 1.0 -> the last
  const auto lh = h.log_heights();
  CHECK(lh[0] == 1.0f);
  CHECK(lh[1] == 0.0f);
  CHECK(lh[2] == Approx(std::log(10.0) / std::log(91.0)));
  CHECK(lh[3] == Approx(std::log(2.0) / std::log(91.0)));

  // float32 with its own range: normalised = (x - min) / (max - min).
  Volume f;
  f.dims = {4, 1, 1};
  f.type = VoxelType::Float32;
  f.value_min = -1.0;
  f.value_max = 3.0;
  const float vals[4] = {-1.0f, 0.0f, 1.0f, 3.0f};  // 0, 0.25, 0.5, 1
  f.voxels.resize(sizeof(vals));
  std::memcpy(f.voxels.data(), vals, sizeof(vals));
  CHECK(histogram_of(f, 4).counts == std::vector<std::uint64_t>{1, 1, 1, 1});
  CHECK(histogram_of(f, 2).counts == std::vector<std::uint64_t>{2, 2});  // 0.5 opens the upper bin

  // The procedural jet: every voxel counted, empty surroundings in bin 0.
  auto jv = make_procedural_volume("jet:36x16x16");
  REQUIRE(jv);
  const Histogram hj = histogram_of(*jv);
  CHECK(hj.total == 36u * 16u * 16u);
  CHECK(std::accumulate(hj.counts.begin(), hj.counts.end(), std::uint64_t{0}) == hj.total);
  CHECK(hj.counts[0] == *std::max_element(hj.counts.begin(), hj.counts.end()));
  CHECK(Histogram{}.log_heights().empty());
}

TEST_CASE("The edited name changes with every edit and with nothing else", "[gui.tf]") {
  const TransferFunction base = jet();
  CHECK(tf_fingerprint(base) == tf_fingerprint(TransferFunction{"another name", base.points}));
  TfEditorModel m(base);
  std::set<std::string> names{m.tf().name};
  REQUIRE(m.add_point(0.45, 0.9));
  CHECK(m.tf().name.starts_with("jet*"));
  CHECK(m.tf().name.size() == 4 + 8);
  CHECK(names.insert(m.tf().name).second);
  REQUIRE(m.move_point(3, 0.46, 0.9));
  CHECK(names.insert(m.tf().name).second);
  REQUIRE(m.move_point(3, 0.46, 0.9 + 1e-12));  // the smallest change is an edit
  CHECK(names.insert(m.tf().name).second);
  REQUIRE(m.set_colour(3, {0.0, 0.0, 1.0}));
  CHECK(names.insert(m.tf().name).second);
  const std::string now = m.tf().name;
  // Not an edit: the name stays.
  CHECK_FALSE(m.move_point(3, m.points()[3].value, m.points()[3].rgba.a));
  m.select(1);
  m.begin_gesture();
  m.end_gesture();
  CHECK(m.tf().name == now);
  // The same points give the same name; back at the loaded points, the loaded name.
  REQUIRE(m.undo());
  REQUIRE(m.redo());
  CHECK(m.tf().name == now);
  while (m.undo()) {
  }
  CHECK(m.tf().name == "jet");
  // A name that already carries a hash is not stacked; long bases are cut.
  CHECK(edited_tf_name("jet*0123abcd", base) == edited_tf_name("jet", base));
  CHECK(edited_tf_name(std::string(300, 'x'), base).size() == 200 + 1 + 8);
  // The fingerprint is FNV-1a/64 of the points' JSON: fixed for a fixed TF.
  const TransferFunction one{"x", {{0.0, {0, 0, 0, 0}}}};
  CHECK(tf_fingerprint(one) == tf_fingerprint(TransferFunction{"y", {{0.0, {0, 0, 0, 0}}}}));
  CHECK(tf_fingerprint(one) != tf_fingerprint(TransferFunction{"x", {{0.0, {0, 0, 0, 1e-9}}}}));
}

TEST_CASE("GUI script transfer-function actions parse strictly", "[gui.tf][gui.script]") {
  using nlohmann::json;
  auto s = gui_script_from_json(json::parse(R"([
    {"frame": 1, "tf": "ml", "tf_points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 0.5]]},
    {"frame": 2, "tf_point": {"add": [0.5, 1, 0, 0, 0.8]}},
    {"frame": 2, "tf_point": {"move": [1, 0.6, 0.2]}},
    {"frame": 2, "tf_point": {"delete": 0}},
    {"frame": 2, "tf_point": {"colour": [0, 0.1, 0.2, 0.3]}, "tf_undo": 2, "tf_redo": 1},
    {"frame": 3, "export_tf": "out/tf.json", "export_tf_paraview": "out/tf-pv.json"}
  ])"), "s.json");
  REQUIRE(s);
  REQUIRE(s->size() == 6);
  CHECK(*(*s)[0].tf == "ml");
  CHECK((*s)[0].tf_points->size() == 2);
  CHECK((*s)[1].tf_point->kind == TfPointEdit::Kind::Add);
  CHECK((*s)[1].tf_point->alpha == 0.8);
  CHECK((*s)[1].tf_point->rgb.r == 1.0);
  CHECK((*s)[2].tf_point->kind == TfPointEdit::Kind::Move);
  CHECK((*s)[2].tf_point->index == 1);
  CHECK((*s)[3].tf_point->kind == TfPointEdit::Kind::Delete);
  CHECK((*s)[4].tf_point->kind == TfPointEdit::Kind::Colour);
  CHECK((*s)[4].tf_undo == 2);
  CHECK((*s)[4].tf_redo == 1);
  CHECK(*(*s)[5].export_tf == "out/tf.json");
  CHECK(*(*s)[5].export_tf_paraview == "out/tf-pv.json");

  const auto err = [](const char* text) {
    auto r = gui_script_from_json(json::parse(text), "s.json");
    REQUIRE_FALSE(r);
    return r.error().message;
  };
  CHECK_THAT(err(R"([{"frame": 0, "tf_points": [[0.5, 0, 0, 0, 0], [0.4, 0, 0, 0, 0]]}])"),
             Catch::Contains("tf_points") && Catch::Contains("increasing"));
  CHECK_THAT(err(R"([{"frame": 0, "tf_points": []}])"), Catch::Contains("tf_points"));
  CHECK_THAT(err(R"([{"frame": 0, "tf_point": {"add": [0.5, 1, 0, 0]}}])"), Catch::Contains("actions[0].tf_point"));
  CHECK_THAT(err(R"([{"frame": 0, "tf_point": {"add": [1.5, 1, 0, 0, 1]}}])"), Catch::Contains("tf_point"));
  CHECK_THAT(err(R"([{"frame": 0, "tf_point": {"move": [-1, 0.5, 0.5]}}])"), Catch::Contains("tf_point"));
  CHECK_THAT(err(R"([{"frame": 0, "tf_point": {"delete": 0, "move": [0, 0, 0]}}])"), Catch::Contains("tf_point"));
  CHECK_THAT(err(R"([{"frame": 0, "tf_point": {"spin": 0}}])"), Catch::Contains("tf_point"));
  CHECK_THAT(err(R"([{"frame": 0, "tf_undo": 0}])"), Catch::Contains("tf_undo"));
  CHECK_THAT(err(R"([{"frame": 0, "export_tf": ""}])"), Catch::Contains("export_tf"));
  CHECK_THAT(err(R"([{"frame": 0, "tf": "no-such-preset"}])"), Catch::Contains("tf"));
}
