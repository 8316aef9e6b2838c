// The quality/time Pareto front on known point sets.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "head/study/pareto.hpp"

using namespace voltune;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// O(n^2) definition, for comparison.
std::vector<std::size_t> brute_front(const std::vector<ParetoPoint>& p) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::isnan(p[i].time) || std::isnan(p[i].quality) || p[i].time == kInf) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < p.size() && !dominated; ++j) dominated = dominates(p[j], p[i]);
    if (!dominated) out.push_back(i);
  }
  std::sort(out.begin(), out.end(), [&](std::size_t a, std::size_t b) {
    return p[a].time != p[b].time ? p[a].time < p[b].time : a < b;
  });
  return out;
}
}  // namespace

TEST_CASE("pareto: dominance", "[head.pareto]") {
  CHECK(dominates({1, 0.9}, {2, 0.8}));
  CHECK(dominates({1, 0.9}, {1, 0.8}));   // as fast, better
  CHECK(dominates({1, 0.9}, {2, 0.9}));   // as good, faster
  CHECK_FALSE(dominates({1, 0.9}, {1, 0.9}));  // equal points do not dominate each other
  CHECK_FALSE(dominates({1, 0.8}, {2, 0.9}));  // a trade-off
  CHECK_FALSE(dominates({kNaN, 1.0}, {2, 0.5}));
  CHECK(dominates({5, kInf}, {6, 40.0}));  // PSNR of identical images
}

TEST_CASE("pareto: a known set", "[head.pareto]") {
  //  quality
  //   1.0 |            e
  //   0.9 |       c  d
  //   0.8 |   b         f
  //   0.5 | a    g
  //        ---------------- time
  const std::vector<ParetoPoint> p = {
      {1, 0.5},   // a: fastest
      {2, 0.8},   // b
      {4, 0.9},   // c
      {5, 0.9},   // d: dominated by c (slower, as good)
      {6, 1.0},   // e: best
      {7, 0.8},   // f: dominated
      {3, 0.5},   // g: dominated by b
  };
  CHECK(pareto_front(p) == std::vector<std::size_t>{0, 1, 2, 4});
}

TEST_CASE("pareto: ties and duplicates", "[head.pareto]") {
  // Same time: only the best quality survives. Duplicates of a front point all stay.
  const std::vector<ParetoPoint> p = {{2, 0.7}, {2, 0.9}, {1, 0.5}, {2, 0.9}, {3, 0.9}, {1, 0.5}};
  CHECK(pareto_front(p) == std::vector<std::size_t>{2, 5, 1, 3});
  CHECK(pareto_front({}).empty());
  CHECK(pareto_front({{1, 1}}) == std::vector<std::size_t>{0});
  // All equal.
  CHECK(pareto_front({{1, 1}, {1, 1}, {1, 1}}) == std::vector<std::size_t>{0, 1, 2});
}

TEST_CASE("pareto: NaN, infinities", "[head.pareto]") {
  const std::vector<ParetoPoint> p = {{1, kNaN}, {kNaN, 1}, {kInf, 1}, {2, 0.5}, {3, kInf}, {4, kInf}, {0.5, -kInf}};
  // -inf quality at the fastest time is still a (poor) trade-off.
  CHECK(pareto_front(p) == std::vector<std::size_t>{6, 3, 4});
}

TEST_CASE("pareto: agrees with the definition on random sets", "[head.pareto]") {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coarse(0, 6);  // coarse values: many ties
  std::uniform_real_distribution<double> fine(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<ParetoPoint> p;
    const int n = 1 + trial % 25;
    for (int i = 0; i < n; ++i) {
      if (trial % 2 == 0) {
        p.push_back({static_cast<double>(coarse(rng)), static_cast<double>(coarse(rng))});
      } else {
        p.push_back({fine(rng), fine(rng)});
      }
    }
    INFO("trial " << trial);
    CHECK(pareto_front(p) == brute_front(p));
  }
}
