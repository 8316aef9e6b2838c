#!/usr/bin/env bash
# ctest gui.wall_plot: the plot on the wall from the GUI (issue 16).
# `voltune-head gui --demo --plot-on left` on the local five-node wall under
# Xvfb (lavapipe, validation layer); a GUI script moves and scales the wall's
# plot, hides it and shows it again. Checks: the head sent the plot each
# time (--stats: wall_plot), the last one visible at the moved rectangle,
# and the screenshot's wall preview (tiles as the nodes drew them) has the
# plot's light axes inside the moved rectangle on the left tile and none
# where the default rectangle was. Usage: wall_plot_test.sh HEAD DISPLAY SRC
set -euo pipefail
head_bin=$1
display_bin=$2
src=$3

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.wall_plot "$src"
cat > "$work/script.json" <<JSON
[{"frame": 0, "params": {"sampleDist": 1.0, "imageFactor": 2}},
 {"frame": 2, "wall_plot": {"rect": [0, 0, 200, 120], "opacity": 1.0}},
 {"frame": 3, "wall_plot": {"shown": false}},
 {"frame": 4, "wall_plot": {"shown": true}}]
JSON
VOLTUNE_DISPLAY="$display_bin" timeout 170 xvfb-run -a -s "-screen 0 1600x900x24" \
  "$head_bin" gui --demo --wall "$work/wall.json" --volume jet:180x80x80 --size 1280x720 --plot-on left \
  --script "$work/script.json" --frames 7 --screenshot "$work/gui.png" --out "$work/out" \
  --bookmarks "$work/out/bookmarks.json" --stats "$work/out/stats.json" --validate \
  --join-timeout 90 --timeout 160 2> >(tee "$work/gui.err" >&2)

/usr/bin/python3 - "$work" "$src/tests/gui" <<'PY'
import json, sys
work = sys.argv[1]
sys.path.insert(0, sys.argv[2])
from check_screenshot import read_png
fail = []
stats = json.load(open(f"{work}/out/stats.json"))["wall_plot"]
last = stats["last"]
print(f"gui.wall_plot: sent {stats['sent']} times, last {last}")
if stats["sent"] < 4: fail.append(f"the plot was sent {stats['sent']} times, expected at least 4 (start, move, hide, show)")
if not last.get("visible") or last.get("rect") != [0, 0, 200, 120] or last.get("nodes") != ["left"]:
    fail.append(f"the last plot sent is not the moved, shown one on left: {last}")
img = read_png(f"{work}/gui.png")
layout = json.load(open(f"{work}/gui.png.json"))
px, py, pw, ph = layout["preview"]
wall = json.load(open(f"{work}/wall.json"))
s = pw / wall["wall"]["width"]
def light(x0, y0, x1, y1):  # light grey pixels (the plot's axes and labels) in a wall rectangle
    r = img[int(py + y0 * s):int(py + y1 * s), int(px + x0 * s):int(px + x1 * s), :3].astype(int)
    return int(((r.min(axis=-1) > 150) & (r.max(axis=-1) - r.min(axis=-1) < 40)).sum())
inside, old = light(0, 0, 200, 120), light(0, 160, 200, 290)
print(f"gui.wall_plot: light pixels inside the moved rectangle {inside}, where the default one was {old}")
if inside < 20: fail.append(f"only {inside} light pixels inside the moved rectangle: the plot is not drawn there")
if old > inside // 10: fail.append(f"{old} light pixels where the default rectangle was: the plot did not move")
for f in fail: print("FAIL:", f)
sys.exit(1 if fail else 0)
PY
if grep -q "validation" "$work/gui.err" && grep -qi "vulkan validation" "$work/gui.err"; then
  echo "FAIL: validation messages"; exit 1
fi
echo "gui.wall_plot: passed"
