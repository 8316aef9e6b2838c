// "Did you mean": the nearest flag or subcommand after a rejected parse.
#include <catch2/catch.hpp>

#include "common/cli_suggestions.hpp"

namespace {

struct Cli {
  CLI::App app{"test"};
  std::string volume;
  double sample_dist = 0.5;
  bool no_ert = false;
  Cli() {
    app.require_subcommand(1);
    CLI::App* render = app.add_subcommand("render", "one frame");
    render->add_option("--volume", volume, "volume");
    render->add_option("--sample-dist", sample_dist, "step");
    render->add_flag("--no-ert", no_ert, "ert off");
    app.add_subcommand("bench", "effects");
    app.add_subcommand("export-tf", "a TF");
  }
  std::vector<std::string> suggest(std::vector<const char*> args) {
    args.insert(args.begin(), "voltune-display");
    try {
      app.parse(static_cast<int>(args.size()), args.data());
    } catch (const CLI::ParseError&) {
      return voltune::cli_suggestions(app, static_cast<int>(args.size()), args.data());
    }
    return {"parsed"};
  }
};

}  // namespace

TEST_CASE("edit distance counts insertions, deletions and substitutions", "[common.cli]") {
  CHECK(voltune::edit_distance("", "") == 0);
  CHECK(voltune::edit_distance("render", "render") == 0);
  CHECK(voltune::edit_distance("renderr", "render") == 1);
  CHECK(voltune::edit_distance("--sample-dst", "--sample-dist") == 1);
  CHECK(voltune::edit_distance("kitten", "sitting") == 3);
  CHECK(voltune::edit_distance("abc", "") == 3);
}

TEST_CASE("a mistyped flag gets the nearest flag of its subcommand", "[common.cli]") {
  Cli cli;
  const auto lines = cli.suggest({"render", "--sample-dst", "1"});
  REQUIRE(lines.size() == 1);
  CHECK(lines[0] == "'--sample-dst' is not a flag of render; did you mean '--sample-dist'?");
  Cli eq;
  const auto with_value = eq.suggest({"render", "--volum=ml:8"});
  REQUIRE(with_value.size() == 1);
  CHECK(with_value[0].find("did you mean '--volume'?") != std::string::npos);
}

TEST_CASE("a mistyped subcommand gets the nearest subcommand", "[common.cli]") {
  Cli cli;
  const auto lines = cli.suggest({"renderr"});
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("'renderr' is not a command") != std::string::npos);
  CHECK(lines[0].find("did you mean 'render'?") != std::string::npos);
  Cli other;
  CHECK(other.suggest({"export-ft"}).at(0).find("'export-tf'") != std::string::npos);
}

TEST_CASE("nothing near: no suggestion, and known words are not flagged", "[common.cli]") {
  Cli cli;
  CHECK(cli.suggest({"render", "--colour-map", "x"}).empty());
  Cli far;
  CHECK(far.suggest({"zzzzzz"}).empty());
  CHECK(voltune::nearest_name("--no-ertt", {"--no-ert", "--no-ess"}) == std::optional<std::string>("--no-ert"));
  CHECK_FALSE(voltune::nearest_name("--ert", {"--no-ert"}));  // three edits on an eight-letter name: no slip
  CHECK_FALSE(voltune::nearest_name("--volume", {"--volume"}));  // the same name is no slip
}
