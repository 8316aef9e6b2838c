// The one list of specialization constants per shader (display/shader_variant.hpp)
// against what the shaders declare: every constant_id the source declares is
// in the list, under the same name, and nothing else is.
#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "display/shader_variant.hpp"

using namespace voltune;

namespace {

std::map<std::uint32_t, std::string> declared(const std::string& shader) {
  std::ifstream in(std::string(VOLTUNE_SOURCE_DIR) + "/shaders/" + shader);
  REQUIRE(in);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  std::map<std::uint32_t, std::string> out;
  const std::regex decl(R"(layout\s*\(\s*constant_id\s*=\s*(\d+)\s*\)\s*const\s+(?:bool|int)\s+(\w+))");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), decl); it != std::sregex_iterator(); ++it) {
    out[static_cast<std::uint32_t>(std::stoul((*it)[1]))] = (*it)[2];
  }
  return out;
}

template <class Key, std::size_t N>
void check(const SpecConstant<Key> (&list)[N], const std::string& shader) {
  const auto in_shader = declared(shader);
  INFO(shader);
  CHECK(in_shader.size() == N);
  for (const auto& c : list) {
    INFO("constant_id " << c.id << " " << c.name);
    REQUIRE(in_shader.count(c.id) == 1);
    CHECK(in_shader.at(c.id) == c.name);
  }
}

}  // namespace

TEST_CASE("The specialization-constant lists match the shaders' declarations", "[display.variant]") {
  check(kRaycastConstants, "raycast.comp");
  check(kUpscaleConstants, "upscale.comp");
  // Values follow the key, one word per constant in list order.
  RaycastKey k;
  k.variant.ess_grid = false;
  k.direct = true;
  const auto v = spec_values(kRaycastConstants, k);
  REQUIRE(v.size() == std::size(kRaycastConstants));
  CHECK(v[5] == 0u);
  CHECK(v[9] == 1u);
  CHECK(v[12] == 0xffffffffu);  // int -1: pow
  k.shininess_squarings = 5;
  CHECK(spec_values(kRaycastConstants, k)[12] == 5u);
  CHECK(spec_ids(kUpscaleConstants) == std::vector<std::uint32_t>{0, 1, 2, 3});
}

TEST_CASE("A power-of-two shininess compiles to squarings, any other to pow", "[display.variant]") {
  CHECK(shininess_squarings(1.0) == 0);
  CHECK(shininess_squarings(2.0) == 1);
  CHECK(shininess_squarings(32.0) == 5);
  CHECK(shininess_squarings(256.0) == 8);
  CHECK(shininess_squarings(512.0) == -1);  // past the unrolled limit
  CHECK(shininess_squarings(1.5) == -1);
  CHECK(shininess_squarings(30.0) == -1);
  CHECK(shininess_squarings(32.000001) == -1);
  CHECK(shininess_squarings(1000.0) == -1);
}
