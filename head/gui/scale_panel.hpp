#pragma once
// The side panel's "Plot at scale" section: density mode (auto above a
// number of lines, on, off) with what the counts cost, the node bands, the
// outlier rule and the list of outlier nodes (select one: a brush on the
// node axis). Applies what the user changes to the arguments.
#include "head/gui/pcp_view.hpp"
#include "head/pcp/model.hpp"
#include "head/pcp/node_summary.hpp"
#include "head/pcp/plot_summary.hpp"

namespace voltune::gui {

void scale_panel(pcp::PcpModel& model, PlotExtras& extras, pcp::OutlierRule& rule, const pcp::PlotSummary& summary,
                 const PcpView& view);

}  // namespace voltune::gui
