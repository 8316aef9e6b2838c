#!/usr/bin/env bash
# ctest gui.tune_budget: "tune to budget" from the GUI (issue 15.4).
# `voltune-head gui --demo` on the local five-node wall under Xvfb; the user's
# setting is coarse (sampleDist 2, imageFactor 2) and a GUI script asks the
# tuner for a budget every setting meets: the tuner measures the current view
# on the wall (its frames' records reach the plot), finds the finest setting of
# its grid (0.5 / 1, the best MS-SSIM), verifies it, and the GUI makes it the
# user's: the last frames render it. Usage: tune_budget_test.sh HEAD DISPLAY SRC
set -euo pipefail
head_bin=$1
display_bin=$2
src=$3

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.tune_budget "$src"
cat > "$work/script.json" <<JSON
[{"frame": 0, "params": {"sampleDist": 2, "imageFactor": 2}, "history": 200},
 {"frame": 3, "tune_budget": 1000000},
 {"frame": 60, "export_csv": "$work/out/all.csv"}]
JSON
gui_test_demo "$head_bin" "$display_bin" 61

/usr/bin/python3 - "$work" <<'PY'
import csv, json, sys
work = sys.argv[1]
stats = json.load(open(f"{work}/out/stats.json"))
t = stats["tune"]
rows = list(csv.DictReader(open(f"{work}/out/all.csv")))
by_frame = {}
for r in rows: by_frame.setdefault(int(r["frame_id"]), []).append(r)
def setting(f): return {(float(r["params.sampleDist"]), float(r["params.imageFactor"])) for r in by_frame[f]}
frames = sorted(f for f, rs in by_frame.items() if len(rs) == 5)
print(f"gui.tune_budget: tune {json.dumps({k: t[k] for k in ('finished', 'found', 'feasible', 'verified', 'evaluations', 'frames', 'worst_time_ms', 'mssim', 'error')})}")
print(f"gui.tune_budget: choice sampleDist {t['choice']['sampleDist']}, imageFactor {t['choice']['imageFactor']}")
fail = []
if t["finished"] != 1: fail.append(f"{t['finished']} tunes finished, expected 1")
if not (t["found"] and t["feasible"] and t["verified"]): fail.append("the tuner did not find and verify a setting")
if (t["choice"]["sampleDist"], t["choice"]["imageFactor"]) != (0.5, 1.0): fail.append("the choice is not the grid's finest")
if not t["mssim"] > 0.99: fail.append(f"the choice's MS-SSIM {t['mssim']}")
if t["frames"] < 6: fail.append(f"the tuner rendered only {t['frames']} frames")
coarse = [f for f in frames if setting(f) == {(2.0, 2.0)}]
tuned = [f for f in frames if setting(f) == {(0.5, 1.0)}]
print(f"gui.tune_budget: frames of the user's 2 / 2: {coarse[:3]}..{coarse[-3:]}, of 0.5 / 1: {tuned[:3]}..{tuned[-3:]}")
if not coarse or not tuned or coarse[0] > tuned[0]: fail.append("no frames of the user's setting before the tuned ones")
# The last frames: the choice, as the user's setting.
last = frames[-3:]
if not last or any(setting(f) != {(0.5, 1.0)} for f in last): fail.append(f"the last frames {last} are not the choice: {[setting(f) for f in last]}")
if stats.get("validation_messages", 0) != 0: fail.append(f"{stats['validation_messages']} validation messages")
for f in fail: print("FAIL:", f)
sys.exit(1 if fail else 0)
PY
echo "gui.tune_budget: passed"
