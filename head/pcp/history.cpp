#include "head/pcp/history.hpp"

#include <algorithm>
#include <queue>
#include <cassert>
#include <cmath>

namespace voltune::pcp {

namespace {

constexpr double kPeak2 = 255.0 * 255.0;

double at(const HistoryEntry& e, AxisId id) { return e.values[index_of(id)]; }

double sum_of(std::span<const HistoryEntry* const> es, AxisId id) {
  double s = 0.0;
  bool any = false;
  for (const auto* e : es) {
    const double v = at(*e, id);
    if (std::isnan(v)) continue;
    s += v;
    any = true;
  }
  return any ? s : kMissing;
}

double max_of(std::span<const HistoryEntry* const> es, AxisId id) {
  double m = kMissing;
  for (const auto* e : es) {
    const double v = at(*e, id);
    if (!std::isnan(v) && !(v <= m)) m = v;
  }
  return m;
}

// Weighted mean over the entries that have the value; weights are the tile
// pixels when every such entry knows its tile, else 1.
template <class Map>
double pooled(std::span<const HistoryEntry* const> es, AxisId id, Map map) {
  bool all_sized = true;
  for (const auto* e : es)
    if (!std::isnan(at(*e, id)) && e->tile_pixels == 0) all_sized = false;
  double s = 0.0, w = 0.0;
  for (const auto* e : es) {
    const double v = at(*e, id);
    if (std::isnan(v)) continue;
    const double wi = all_sized ? static_cast<double>(e->tile_pixels) : 1.0;
    s += wi * map(v);
    w += wi;
  }
  return w > 0.0 ? s / w : kMissing;
}

double mean_of(std::span<const HistoryEntry* const> es, AxisId id) {
  double s = 0.0;
  int n = 0;
  for (const auto* e : es) {
    const double v = at(*e, id);
    if (std::isnan(v)) continue;
    s += v;
    ++n;
  }
  return n > 0 ? s / static_cast<double>(n) : kMissing;
}

}  // namespace

HistoryEntry make_entry(const MetricRecord& record, std::size_t node_index) {
  HistoryEntry e;
  e.node = node_index;
  e.frame_id = record.frame_id;
  e.values = extract_values(record, node_index);
  e.params = record.params;
  if (record.ert_rays) e.ert_rays = static_cast<double>(*record.ert_rays);
  e.tile_pixels = static_cast<std::uint64_t>(record.view.tile.width) * record.view.tile.height;
  e.reference_pending = record.reference_pending;
  return e;
}

PcpLine aggregate_frame(std::span<const HistoryEntry* const> es) {
  assert(!es.empty());
  PcpLine line;
  const HistoryEntry& first = *es.front();
  line.node = kNoNode;
  line.frame_id = first.frame_id;
  line.params = first.params;
  line.node_count = es.size();
  line.refinement = is_refinement(first);
  line.values = first.values;  // the parameter axes; the rest is overwritten
  for (const auto* e : es)
    if (!same_params(e->params, first.params)) line.mixed = true;

  auto set = [&](AxisId id, double v) { line.values[index_of(id)] = v; };
  set(AxisId::Node, kMissing);
  set(AxisId::Frame, static_cast<double>(first.frame_id));
  for (AxisId id : {AxisId::Samples, AxisId::NonEmpty, AxisId::Rays, AxisId::Td, AxisId::Iterations})
    set(id, sum_of(es, id));
  set(AxisId::TimeMs, max_of(es, AxisId::TimeMs));
  set(AxisId::FrameMs, max_of(es, AxisId::FrameMs));
  set(AxisId::Util, mean_of(es, AxisId::Util));

  const bool counted = std::all_of(es.begin(), es.end(), [](const HistoryEntry* e) {
    return !std::isnan(e->ert_rays) && !std::isnan(at(*e, AxisId::Rays));
  });
  if (counted) {
    double rays = 0.0, ert = 0.0;
    for (const auto* e : es) {
      rays += at(*e, AxisId::Rays);
      ert += e->ert_rays;
    }
    set(AxisId::ErtPercent, rays > 0.0 ? 100.0 * ert / rays : 0.0);
  } else {
    set(AxisId::ErtPercent, mean_of(es, AxisId::ErtPercent));
  }

  const double mse = pooled(es, AxisId::Psnr, [](double psnr) { return kPeak2 / std::pow(10.0, psnr / 10.0); });
  if (std::isnan(mse)) set(AxisId::Psnr, kMissing);
  else if (mse == 0.0) set(AxisId::Psnr, std::numeric_limits<double>::infinity());
  else set(AxisId::Psnr, 10.0 * std::log10(kPeak2 / mse));
  set(AxisId::Mssim, pooled(es, AxisId::Mssim, [](double v) { return v; }));
  set(AxisId::Ssim, pooled(es, AxisId::Ssim, [](double v) { return v; }));
  return line;
}

PcpHistory::PcpHistory(std::size_t frames) : frames_(std::max<std::size_t>(1, frames)) {}

bool is_refinement(const HistoryEntry& entry) { return !std::isnan(at(entry, AxisId::RefinePass)); }

AddOutcome PcpHistory::add(const HistoryEntry& entry) {
  return add_to(is_refinement(entry) ? refine_ : nodes_, entry);
}

AddOutcome PcpHistory::add_to(PerNode& lists, const HistoryEntry& entry) {
  if (entry.node >= lists.size()) lists.resize(entry.node + 1);
  auto& list = lists[entry.node];
  auto it = std::lower_bound(list.begin(), list.end(), entry.frame_id,
                             [](const HistoryEntry& e, std::uint64_t f) { return e.frame_id < f; });
  if (it != list.end() && it->frame_id == entry.frame_id) {
    *it = entry;
    ++replaced_;
    return AddOutcome::Replaced;
  }
  if (list.size() >= frames_ && it == list.begin()) {
    ++dropped_old_;
    return AddOutcome::DroppedOld;
  }
  list.insert(it, entry);
  if (list.size() > frames_) list.erase(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(list.size() - frames_));
  return AddOutcome::Inserted;
}

void PcpHistory::set_frames(std::size_t n) {
  frames_ = std::max<std::size_t>(1, n);
  for (PerNode* lists : {&nodes_, &refine_})
    for (auto& list : *lists)
      if (list.size() > frames_) list.erase(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(list.size() - frames_));
}

void PcpHistory::clear() {
  nodes_.clear();
  refine_.clear();
  dropped_old_ = 0;
  replaced_ = 0;
}

std::size_t PcpHistory::size() const {
  std::size_t n = refinement_size();
  for (const auto& list : nodes_) n += list.size();
  return n;
}

std::size_t PcpHistory::refinement_size() const {
  std::size_t n = 0;
  for (const auto& list : refine_) n += list.size();
  return n;
}

std::span<const HistoryEntry> PcpHistory::node_entries(std::size_t node) const {
  if (node >= nodes_.size()) return {};
  return nodes_[node];
}

std::span<const HistoryEntry> PcpHistory::refinement_entries(std::size_t node) const {
  if (node >= refine_.size()) return {};
  return refine_[node];
}

std::size_t PcpHistory::reference_pending_nodes() const {
  return static_cast<std::size_t>(std::count_if(nodes_.begin(), nodes_.end(), [](const std::vector<HistoryEntry>& list) {
    return !list.empty() && list.back().reference_pending;
  }));
}

std::vector<PcpLine> PcpHistory::per_node_lines(bool with_refinement) const {
  std::vector<PcpLine> lines;
  per_node_lines_into(lines, with_refinement);
  return lines;
}

namespace {

// Each node's list is sorted by frame: a k-way merge by (frame, node)
// costs n log(nodes), a sort of all n log n (at 1e5 lines: 7 vs 17).
void merge_by_frame(const std::vector<std::vector<HistoryEntry>>& nodes, std::vector<const HistoryEntry*>& all) {
  using Head = std::pair<std::uint64_t, std::size_t>;  // (frame, node): the order of the lines
  std::priority_queue<Head, std::vector<Head>, std::greater<>> heads;
  std::vector<std::size_t> next(nodes.size(), 0);
  for (std::size_t n = 0; n < nodes.size(); ++n)
    if (!nodes[n].empty()) heads.push({nodes[n][0].frame_id, n});
  while (!heads.empty()) {
    const std::size_t n = heads.top().second;
    heads.pop();
    all.push_back(&nodes[n][next[n]]);
    if (++next[n] < nodes[n].size()) heads.push({nodes[n][next[n]].frame_id, n});
  }
}

// One wall line per frame of `nodes`, the newest `frames` of them, oldest first.
void append_wall_lines(const std::vector<std::vector<HistoryEntry>>& nodes, std::size_t frames,
                       std::vector<PcpLine>& out) {
  std::vector<const HistoryEntry*> all;
  for (const auto& list : nodes)  // node order, so a frame's entries stay in node order
    for (const auto& e : list) all.push_back(&e);
  std::stable_sort(all.begin(), all.end(),
                   [](const HistoryEntry* a, const HistoryEntry* b) { return a->frame_id < b->frame_id; });
  std::vector<PcpLine> lines;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    while (j < all.size() && all[j]->frame_id == all[i]->frame_id) ++j;
    lines.push_back(aggregate_frame(std::span<const HistoryEntry* const>(all.data() + i, j - i)));
    i = j;
  }
  const std::size_t skip = lines.size() > frames ? lines.size() - frames : 0;
  out.insert(out.end(), std::make_move_iterator(lines.begin() + static_cast<std::ptrdiff_t>(skip)),
             std::make_move_iterator(lines.end()));
}

}  // namespace

void PcpHistory::per_node_lines_into(std::vector<PcpLine>& lines, bool with_refinement) const {
  std::vector<const HistoryEntry*> all;
  all.reserve(with_refinement ? size() : size() - refinement_size());
  if (with_refinement) merge_by_frame(refine_, all);
  merge_by_frame(nodes_, all);
  lines.resize(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const HistoryEntry& e = *all[i];
    lines[i] = {e.node, e.frame_id, e.values, e.params, false, 1, is_refinement(e)};
  }
}

std::vector<PcpLine> PcpHistory::global_lines(bool with_refinement) const {
  std::vector<PcpLine> lines;
  if (with_refinement) append_wall_lines(refine_, frames_, lines);
  append_wall_lines(nodes_, frames_, lines);
  return lines;
}

void PcpHistory::renumber_nodes(std::span<const std::size_t> new_index) {
  for (PerNode* lists : {&nodes_, &refine_}) {
    PerNode out;
    for (std::size_t old = 0; old < lists->size(); ++old) {
      const std::size_t to = old < new_index.size() ? new_index[old] : old;
      if (to >= out.size()) out.resize(to + 1);
      out[to] = std::move((*lists)[old]);
      for (auto& e : out[to]) {
        e.node = to;
        e.values[index_of(AxisId::Node)] = static_cast<double>(to);
      }
    }
    *lists = std::move(out);
  }
}

}  // namespace voltune::pcp
