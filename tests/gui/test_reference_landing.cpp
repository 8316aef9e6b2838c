#include <catch2/catch.hpp>

#include "head/gui/reference_landing.hpp"

using namespace voltune;

namespace {
MetricRecord record(const std::string& node, std::uint64_t frame, bool pending, bool quality,
                    std::string tf = "00000000000000aa", std::string reference_tf = "00000000000000aa") {
  MetricRecord r;
  r.node = node;
  r.frame_id = frame;
  r.tf_fingerprint = std::move(tf);
  r.reference_pending = pending;
  if (quality) {
    r.psnr = 40.0;
    r.reference_tf = std::move(reference_tf);
  }
  return r;
}
}  // namespace

TEST_CASE("A landing is the first record with quality after a node's pending ones, in wall frames", "[gui]") {
  ReferenceLanding l;
  l.plotted(record("a", 1, false, true), 1);  // the captured reference: no landing
  CHECK(l.landings().empty());
  l.plotted(record("a", 2, true, false), 2);
  l.plotted(record("b", 2, true, false), 2);
  l.plotted(record("a", 3, true, false), 3);
  l.plotted(record("a", 2, false, false), 3);  // neither: ignored
  l.plotted(record("a", 4, false, true), 5);   // landed after frame 3, on the plot when frame 5 was done
  REQUIRE(l.landings().size() == 1);
  CHECK(l.landings()[0].node == "a");
  CHECK(l.landings()[0].last_pending_frame == 3);
  CHECK(l.landings()[0].first_quality_frame == 4);
  CHECK(l.landings()[0].wall_frames() == 2);
  l.plotted(record("a", 5, false, true), 5);  // later quality: no second landing
  CHECK(l.landings().size() == 1);
  const auto s = l.stats();
  CHECK(s["still_pending"] == 1);  // b
  CHECK(s["max_wall_frames"] == 2);
  CHECK(s["pending_records"] == 3);
  CHECK(s["quality_records"] == 3);
  CHECK(s["foreign_reference_records"] == 0);
}

TEST_CASE("Quality against another TF's reference is counted", "[gui]") {
  ReferenceLanding l;
  l.plotted(record("a", 1, false, true, "00000000000000aa", "00000000000000bb"), 1);
  CHECK(l.foreign_reference_records() == 1);
  l.plotted(record("a", 2, false, true, "00000000000000aa", ""), 2);  // a file reference: its TF unknown
  CHECK(l.foreign_reference_records() == 1);
}
