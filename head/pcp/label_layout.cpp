#include "head/pcp/label_layout.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace voltune::pcp {

namespace {

constexpr std::string_view kBandNames[] = {"NaN", "+inf", "-inf", ">max", "<min"};

// Accepts a box only inside the area and clear of every box accepted before
// it (what is placed first wins the room): `gap` apart side by side; one
// above the other they may touch, a line's height holds its own leading.
struct Placer {
  LabelArea area;
  float gap;
  std::vector<LabelBox>& boxes;

  bool inside(const LabelBox& b) const {
    return b.x >= area.x0 && b.y >= area.y0 && b.x + b.w <= area.x1 && b.y + b.h <= area.y1;
  }
  bool clear_of_others(const LabelBox& b) const {
    return std::none_of(boxes.begin(), boxes.end(), [&](const LabelBox& o) {
      return b.x < o.x + o.w + gap && o.x < b.x + b.w + gap && b.y < o.y + o.h && o.y < b.y + b.h;
    });
  }
  bool place(LabelBox b) {
    if (!(b.w > 0.0f) || !inside(b) || !clear_of_others(b)) return false;
    boxes.push_back(std::move(b));
    return true;
  }
};

// Words of a label: split where a lower-case letter meets an upper-case one
// ("sampleDist") and at '_', ' ', '-' (kept as separators).
struct Words {
  std::vector<std::string> words;
  std::vector<std::string> separators;  // separators[i] goes before words[i + 1]
};

Words split_words(std::string_view s) {
  Words w;
  std::string cur, sep;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '_' || c == ' ' || c == '-') {
      sep += c;
      continue;
    }
    const bool boundary = !sep.empty() ||
                          (i > 0 && std::isupper(static_cast<unsigned char>(c)) &&
                           std::islower(static_cast<unsigned char>(s[i - 1])));
    if (boundary && !cur.empty()) {
      w.words.push_back(cur);
      w.separators.push_back(sep);
      cur.clear();
    }
    sep.clear();
    cur += c;
  }
  if (!cur.empty()) w.words.push_back(cur);
  return w;
}

float width_of(const TextMeasure& m, std::string_view s) { return m.width ? m.width(s) : 0.0f; }

float widest(const TextMeasure& m, const std::vector<std::string>& texts) {
  float w = 0.0f;
  for (const auto& t : texts) w = std::max(w, width_of(m, t));
  return w;
}

// The first of `candidates` no wider than `room` (nullptr when none is).
const std::string* first_fitting(const std::vector<std::string>& candidates, const TextMeasure& m, float room) {
  for (const auto& c : candidates)
    if (width_of(m, c) <= room) return &c;
  return nullptr;
}

}  // namespace

std::string axis_name_text(const AxisGeometry& a) {
  std::string s(a.label);
  if (a.settings.scale == Scale::Log) s += " (log)";
  if (a.settings.inverted) s += " ^v";
  return s;
}

std::vector<std::string> abbreviations(std::string_view label) {
  std::vector<std::string> out{std::string(label)};
  const auto add = [&](std::string s) {
    if (!s.empty() && std::find(out.begin(), out.end(), s) == out.end()) out.push_back(std::move(s));
  };
  const Words w = split_words(label);
  if (w.words.size() > 1) {
    // From four letters a word down: "imageFacto" reads worse than "imagFact".
    for (std::size_t k = 4; k >= 1; --k) {
      std::string s;
      for (std::size_t i = 0; i < w.words.size(); ++i) {
        if (i > 0) s += w.separators[i - 1];
        s += w.words[i].substr(0, k);
      }
      add(std::move(s));
    }
  } else if (label.size() > 3) {
    for (std::size_t n = label.size() - 1; n >= 2; --n) add(std::string(label.substr(0, n)) + ".");
  }
  return out;
}

PlotLabels layout_plot_labels(const PcpModel& model, float width, float height, const TextMeasure& measure,
                              const LabelStyle& style) {
  return layout_plot_labels(model, width, height, measure, LabelArea{0.0f, 0.0f, width, height}, style);
}

PlotLabels layout_plot_labels(const PcpModel& model, float width, float height, const TextMeasure& measure,
                              const LabelArea& area_in, const LabelStyle& style) {
  PlotLabels out;
  LabelArea area{std::max(0.0f, area_in.x0), std::max(0.0f, area_in.y0), std::min(width, area_in.x1),
                 std::min(height, area_in.y1)};
  if (area.x1 < area.x0) area.x1 = area.x0;
  if (area.y1 < area.y0) area.y1 = area.y0;
  const float area_w = area.x1 - area.x0, area_h = area.y1 - area.y0;
  const float lh = measure.line_height, gap = style.gap;
  const std::vector<AxisId> visible = model.visible_axes();

  // Room left of the first axis for its tick labels and the band names, and
  // right of the last for half its name; a quarter of the width at most.
  std::vector<std::string> left_texts(std::begin(kBandNames), std::end(kBandNames));
  std::vector<std::string> names;
  if (!visible.empty()) {
    for (const Tick& t : model.ticks(visible.front())) left_texts.push_back(t.label);
  }
  Margins& m = out.margins;
  // Within [lo, hi], hi winning where the room is smaller than lo.
  const auto bounded = [](float v, float lo, float hi) { return std::min(std::max(v, lo), std::max(0.0f, hi)); };
  m.left = area.x0 + bounded(widest(measure, left_texts) + style.tick_length + 2.0f * gap, lh, 0.25f * area_w);
  m.right = (width - area.x1) + bounded(lh, lh, 0.12f * area_w);
  if (!visible.empty()) {
    AxisGeometry last;
    last.label = axis_def(visible.back()).label;
    last.settings = model.settings(visible.back());
    m.right = (width - area.x1) + bounded(0.5f * width_of(measure, axis_name_text(last)), lh, 0.12f * area_w);
  }

  // Name rows: the fewest in which every name fits between its row's
  // neighbours, at most a third of the height.
  const std::size_t n = visible.size();
  const float span = std::max(0.0f, width - m.left - m.right);
  const float dx = n > 1 ? span / static_cast<float>(n - 1) : area_w;
  m.top = 0.0f;  // names are measured on the laid-out axes below
  out.axes = model.axes_layout(width, height, m, 5);
  for (const auto& a : out.axes) names.push_back(axis_name_text(a));
  const auto rows_by_height = static_cast<std::size_t>(std::max(1.0f, std::floor(area_h / (3.0f * (lh + gap)))));
  const std::size_t max_rows = std::max<std::size_t>(1, std::min(style.max_name_rows, rows_by_height));
  std::size_t rows = max_rows;
  for (std::size_t r = 1; r <= max_rows; ++r) {
    if (n <= 1 || widest(measure, names) <= static_cast<float>(r) * dx - gap) {
      rows = r;
      break;
    }
  }
  out.name_rows = rows;
  m.top = area.y0 + static_cast<float>(rows) * (lh + gap) + gap;
  m.bottom = (height - area.y1) + 0.5f * lh + gap;

  // As many ticks as the axis has room for, two line heights apart or more.
  out.axes = model.axes_layout(width, height, m, 5);
  if (!out.axes.empty()) {
    const float len = out.axes.front().y_bottom - out.axes.front().y_top;
    const int target = std::clamp(static_cast<int>(len / (2.2f * lh)), 2, 5);
    if (target != 5) out.axes = model.axes_layout(width, height, m, target);
  }

  Placer placer{area, gap, out.labels};
  std::size_t wanted = 0;
  // 1. The axis names: the one thing every axis must show.
  const float slot = n > 1 ? static_cast<float>(rows) * dx - gap : area_w;
  for (std::size_t i = 0; i < out.axes.size(); ++i) {
    ++wanted;
    const std::vector<std::string> forms = abbreviations(names[i]);
    bool placed = false;
    for (std::size_t k = 0; k < rows && !placed; ++k) {
      const std::size_t row = (i + k) % rows;
      for (const auto& form : forms) {
        const float w = width_of(measure, form);
        // Wider than its slot it would crowd the next name of its row; the
        // shortest form is tried anyway, where the room may still be free.
        if (w > slot && &form != &forms.back()) continue;
        const float x = std::clamp(out.axes[i].x - 0.5f * w, area.x0, std::max(area.x0, area.x1 - w));
        const float y = area.y0 + gap + static_cast<float>(row) * (lh + gap);
        if (placer.place({LabelBox::Role::AxisName, i, form, x, y, w, lh})) {
          placed = true;
          break;
        }
      }
    }
  }
  if (out.axes.empty()) return out;

  // 2. Band names left of the first axis, the NaN band's first; 3. tick
  // labels left of their axis, never across the axis before.
  const AxisGeometry& first = out.axes.front();
  const float band_right = first.x - style.tick_length - gap;
  const auto band = [&](std::string_view name, float yc) {
    ++wanted;
    const float w = width_of(measure, name);
    placer.place({LabelBox::Role::Band, 0, std::string(name), band_right - w, yc - 0.5f * lh, w, lh});
  };
  band(kBandNames[0], first.y_missing);
  for (std::size_t i = 0; i < out.axes.size(); ++i) {
    const AxisGeometry& a = out.axes[i];
    const float left_bound = i == 0 ? area.x0 : out.axes[i - 1].x + gap;
    const float right = a.x - style.tick_length - 1.0f;
    const bool names_as_ticks = axis_def(a.id).kind == AxisKind::Categorical;
    for (const TickGeometry& t : a.ticks) {
      ++wanted;
      const std::vector<std::string> forms = names_as_ticks ? abbreviations(t.label) : std::vector{t.label};
      if (const std::string* form = first_fitting(forms, measure, right - left_bound)) {
        const float w = width_of(measure, *form);
        placer.place({LabelBox::Role::Tick, i, *form, right - w, t.y - 0.5f * lh, w, lh});
      }
    }
  }
  band(kBandNames[1], first.y_pos_infinite);
  band(kBandNames[2], first.y_neg_infinite);
  band(kBandNames[3], first.y_above);
  band(kBandNames[4], first.y_below);
  out.dropped = wanted - out.labels.size();
  return out;
}

}  // namespace voltune::pcp
