#include "display/shader_variant.hpp"

#include <cstdio>

namespace voltune {

std::string ShaderVariant::name() const {
  std::string n;
  const auto add = [&n](bool on, const char* effect) {
    if (!on) return;
    if (!n.empty()) n += '+';
    n += effect;
  };
  add(shading, "shading");
  add(pregrad, "pregrad");
  add(ert, "ert");
  add(ess, "ess");
  add(adaptive, "adaptive");
  add(ess_grid, "essGrid");
  add(opacity_table, "opacityTable");
  add(preintegrated, "preintegrated");
  add(counters, "counters");
  return n.empty() ? "plain" : n;
}

namespace {
std::string mib(std::size_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}
}  // namespace

VariantChoice choose_variant(const RenderParams& params, const TransferFunction& tf, const VariantContext& context) {
  VariantChoice c;
  ShaderVariant& v = c.variant;
  v.shading = params.shading;
  v.ert = params.ert;
  v.ess = params.ess;
  v.adaptive = params.ess && params.adaptive;
  v.counters = context.counters;
  v.ess_grid = params.ess_grid;
  // Pre-integrated segments read their own table: the baked 1D one would go unused.
  v.preintegrated = params.preintegrated;
  v.opacity_table = params.opacity_table && !params.preintegrated;
  const bool fits = context.gradient_bytes > 0 && context.gradient_bytes <= context.gradient_budget;
  v.pregrad = params.shading && params.gradients != GradientSource::Central && fits;
  if (params.shading && params.gradients == GradientSource::Precomputed && !fits) {
    c.notes.push_back("central gradients: precomputed ones need " + mib(context.gradient_bytes) +
                      ", over the budget of " + mib(context.gradient_budget));
  }
  const bool invisible = tf.max_opacity() <= 0.0;
  if (invisible && v.shading) {
    v.shading = false;
    v.pregrad = false;
    c.notes.push_back("shading off: the transfer function is fully transparent");
  }
  if (invisible && v.ert) {
    v.ert = false;
    c.notes.push_back("ERT off: a fully transparent transfer function never terminates a ray");
  }
  if (v.ess && !tf.has_transparent_range()) {
    v.ess = false;
    v.adaptive = false;
    c.notes.push_back("ESS off: the transfer function has no transparent range to skip");
  }
  if (v.ess_grid && !tf.has_transparent_range()) {
    v.ess_grid = false;
    c.notes.push_back("essGrid off: the transfer function has no transparent range to skip");
  }
  return c;
}

std::int32_t shininess_squarings(double shininess) {
  double power = 1.0;
  for (std::int32_t k = 0; k <= 8; ++k, power *= 2.0) {
    if (shininess == power) return k;
  }
  return -1;
}

}  // namespace voltune
