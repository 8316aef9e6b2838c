#include "head/study/pareto.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace voltune {

namespace {
bool usable(const ParetoPoint& p) { return !std::isnan(p.time) && !std::isnan(p.quality) && !(std::isinf(p.time) && p.time > 0.0); }
}  // namespace

bool dominates(const ParetoPoint& a, const ParetoPoint& b) {
  if (!usable(a) || !usable(b)) return false;
  return a.time <= b.time && a.quality >= b.quality && (a.time < b.time || a.quality > b.quality);
}

std::vector<std::size_t> pareto_front(const std::vector<ParetoPoint>& points) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (usable(points[i])) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (points[a].time != points[b].time) return points[a].time < points[b].time;
    if (points[a].quality != points[b].quality) return points[a].quality > points[b].quality;
    return a < b;
  });
  std::vector<std::size_t> front;
  bool have_before = false;     // some point strictly faster than the current group
  double best_before = 0.0;     // the best quality among those
  std::size_t i = 0;
  while (i < order.size()) {
    // One group of equal time: its best quality comes first.
    std::size_t j = i;
    const double t = points[order[i]].time;
    const double top = points[order[i]].quality;
    while (j < order.size() && points[order[j]].time == t) {
      const double q = points[order[j]].quality;
      if (q == top && (!have_before || q > best_before)) front.push_back(order[j]);
      ++j;
    }
    if (!have_before || top > best_before) best_before = top;
    have_before = true;
    i = j;
  }
  return front;
}

}  // namespace voltune
