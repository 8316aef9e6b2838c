#!/usr/bin/env bash
# ctest gui.hold_budget: "hold budget" from the GUI (issue 15). `voltune-head
# gui --demo` on the local five-node wall under Xvfb; a GUI script holds a
# budget far below what the user's setting costs, then lets go. Checks: while
# held, the records carry a coarser setting than the user's (the controller
# chose it), frame times come down; then, still held, "refine at rest" on:
# the wall at rest refines (records of refinement passes, pass after pass,
# issue 15.3); after letting go the records carry the user's setting again.
# The plot shows the passes (refinement_passes: they are hidden by default),
# so the exported selection holds them.
# Usage: hold_budget_test.sh HEAD DISPLAY SRC
set -euo pipefail
head_bin=$1
display_bin=$2
src=$3

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.hold_budget "$src"
cat > "$work/script.json" <<JSON
[{"frame": 0, "params": {"sampleDist": 0.5, "imageFactor": 1}, "history": 60, "refine_at_rest": false,
  "refinement_passes": true},
 {"frame": 3, "hold_budget": 8},
 {"frame": 12, "refine_at_rest": true},
 {"frame": 24, "hold_budget": false},
 {"frame": 33, "export_csv": "$work/out/all.csv"}]
JSON
gui_test_demo "$head_bin" "$display_bin" 34

/usr/bin/python3 - "$work" <<'PY'
import csv, statistics, sys
work = sys.argv[1]
rows = list(csv.DictReader(open(f"{work}/out/all.csv")))
by_frame = {}
for r in rows: by_frame.setdefault(int(r["frame_id"]), []).append(r)
def setting(f): return {(float(r["params.sampleDist"]), float(r["params.imageFactor"])) for r in by_frame[f]}
def slowest(f): return max(float(r["time_ms"] or r["frame_ms"]) for r in by_frame[f])
def passes(f): return {(r["refine_pass"], r["refine_passes"]) for r in by_frame[f]}
def refining(f): return all(p != "" for p, _ in passes(f))
frames = sorted(f for f, rs in by_frame.items() if len(rs) == 5)
user = (0.5, 1.0)
before = [f for f in frames if f <= 3]
held = [f for f in frames if 7 <= f <= 12]
# Script frames count the wall frames the GUI has seen; the wall thread may
# have asked a few more by then, so the user's setting returns within a few
# frames of frame 24: from the first frame after 24 that has it, every one.
refined = [f for f in frames if 12 < f <= 24 + 6 and refining(f)]
back = [f for f in frames if f > 24 and setting(f) == {user} and not refining(f)]
after = [f for f in frames if back and f >= back[0]]
fail = []
if not before or not held or not after: fail.append(f"frames missing: before {before}, held {held}, after {after}")
else:
    coarser = [f for f in held if all(sd > user[0] or fct > user[1] for sd, fct in setting(f))]
    print(f"gui.hold_budget: held frames {held}: settings {[sorted(setting(f)) for f in held]}")
    print(f"gui.hold_budget: slowest time_ms before {statistics.median(slowest(f) for f in before):.1f}, "
          f"held {statistics.median(slowest(f) for f in held):.1f}, after {statistics.median(slowest(f) for f in after):.1f}")
    if len(coarser) < len(held) // 2: fail.append(f"only {len(coarser)} of {len(held)} held frames are coarser than the user's setting")
    if not statistics.median(slowest(f) for f in held) < statistics.median(slowest(f) for f in before):
        fail.append("holding the budget did not make the frames faster")
    print(f"gui.hold_budget: the user's setting back from frame {back[0] if back else None}")
    print(f"gui.hold_budget: refinement passes on frames {refined}: {[sorted(passes(f)) for f in refined]}")
    if len(refined) < 4: fail.append(f"only {len(refined)} refinement frames after 'refine at rest' at frame 12: {refined}")
    for a, b in zip(refined, refined[1:]):
        (pa, n), = passes(a)
        (pb, nb), = passes(b)
        # A pass over twice the budget (a loaded machine) makes the lattice
        # finer: the new stride starts from its first pass (next_refine_stride).
        want = (int(pa) + 1) % int(n) if nb == n else 0
        if b == a + 1 and int(pb) != want: fail.append(f"frames {a}, {b}: pass {pa} of {n} then {pb} of {nb}")
    if back and back[0] > 24 + 6: fail.append(f"the user's setting came back only at frame {back[0]}")
    if len(after) < 3: fail.append(f"only {len(after)} frames after letting go: {after}")
    for f in after:
        if setting(f) != {user} or refining(f): fail.append(f"frame {f} after letting go: {setting(f)} {passes(f)}, expected the user's {user}")
for f in fail: print("FAIL:", f)
sys.exit(1 if fail else 0)
PY
echo "gui.hold_budget: passed"
