#pragma once
// The outlier nodes (head/pcp/node_summary.hpp) on the wall preview: a thick
// outline in the plot's outlier colour around each one's tile and its
// median next to the id, so the slow node shows on the wall and in the plot
// alike. Clipped away where the plot window covers the preview.
#include <imgui.h>

#include "common/wall_config.hpp"
#include "head/gui/gui_renderer.hpp"
#include "head/pcp/model.hpp"
#include "head/pcp/node_summary.hpp"

namespace voltune::gui {

void draw_outlier_tiles(ImDrawList* dl, ScreenRect preview, const WallConfig& wall, const pcp::PcpModel& model,
                        const pcp::OutlierReport& report, ScreenRect covered);

}  // namespace voltune::gui
