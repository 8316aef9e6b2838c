#include "common/render_params.hpp"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

namespace voltune {

namespace {
Status check_range(const char* name, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return ok_status();
  std::ostringstream s;
  s << name << " = " << value << " is out of range [" << lo << ", " << hi << "]";
  return make_error(s.str());
}
}  // namespace

const char* to_string(GradientSource g) {
  switch (g) {
    case GradientSource::Auto: return "auto";
    case GradientSource::Central: return "central";
    case GradientSource::Precomputed: return "precomputed";
  }
  return "auto";
}

Result<GradientSource> parse_gradient_source(std::string_view text) {
  for (auto g : {GradientSource::Auto, GradientSource::Central, GradientSource::Precomputed}) {
    if (text == to_string(g)) return g;
  }
  return make_error("gradients = '" + std::string(text) + "' is not one of auto, central, precomputed");
}

nlohmann::json RenderParams::to_json() const {
  return {{"sampleDist", sample_dist},
          {"imageFactor", image_factor},
          {"ert", ert},
          {"ertThreshold", ert_threshold},
          {"ess", ess},
          {"essFactor", ess_factor},
          {"adaptive", adaptive},
          {"essGrid", ess_grid},
          {"gradients", to_string(gradients)},
          {"shading", shading},
          {"background", {background.x, background.y, background.z}},
          {"lighting",
           {{"ambient", lighting.ambient},
            {"diffuse", lighting.diffuse},
            {"specular", lighting.specular},
            {"shininess", lighting.shininess}}}};
}

Status validate(const RenderParams& p) {
  for (auto s : {check_range("sampleDist", p.sample_dist, 0.001, 1000.0),
                 check_range("imageFactor", p.image_factor, 1.0, 64.0),
                 check_range("ertThreshold", p.ert_threshold, 0.0, 1.0),
                 check_range("essFactor", p.ess_factor, 1.0, 4096.0),
                 check_range("background.r", p.background.x, 0.0, 1.0),
                 check_range("background.g", p.background.y, 0.0, 1.0),
                 check_range("background.b", p.background.z, 0.0, 1.0),
                 check_range("ambient", p.lighting.ambient, 0.0, 10.0),
                 check_range("diffuse", p.lighting.diffuse, 0.0, 10.0),
                 check_range("specular", p.lighting.specular, 0.0, 10.0),
                 check_range("shininess", p.lighting.shininess, 1.0, 1000.0)}) {
    if (!s) return s;
  }
  return ok_status();
}

RenderParams reference_params(const RenderParams& base) {
  RenderParams r = base;
  r.sample_dist = 0.5;
  r.image_factor = 1.0;
  r.ert = false;
  r.ess = false;
  r.adaptive = false;
  // The occupancy grid only skips samples whose opacity is exactly 0, so it
  // leaves the image unchanged (tests/test_display checks this bit for bit)
  // and stays on; gradients are the paper's central differences.
  r.ess_grid = true;
  r.gradients = GradientSource::Central;
  return r;
}

}  // namespace voltune
