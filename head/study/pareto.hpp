#pragma once
// The quality/time Pareto front: points (time, quality) where no other point
// is at least as fast and at least as good and strictly better in one of the
// two. Minimise time, maximise quality.
#include <cstddef>
#include <vector>

namespace voltune {

struct ParetoPoint {
  double time = 0.0;     // smaller is better
  double quality = 0.0;  // larger is better; +inf allowed (a PSNR of identical images)
};

// True when a is at least as good as b in both and strictly better in one.
bool dominates(const ParetoPoint& a, const ParetoPoint& b);

// Indices of the non-dominated points, sorted by time ascending (and by
// index for equal points). Exact duplicates do not dominate each other, so
// all copies of a front point are kept. Points with a NaN coordinate or a
// time of +inf take no part (never on the front, never dominate).
std::vector<std::size_t> pareto_front(const std::vector<ParetoPoint>& points);

}  // namespace voltune
