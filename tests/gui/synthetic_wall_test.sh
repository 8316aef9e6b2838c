#!/usr/bin/env bash
# ctest gui.synthetic: `voltune-head gui --synthetic 100` under Xvfb with
# lavapipe and the validation layer, density mode forced on by a script.
# Checks: the screenshot's JSON lists exactly the planted slow nodes as
# outliers and says the plot drew densities; the outlier colour shows in the
# plot (their bands and lines) and on the preview (their tiles); bad
# synthetic options exit 2 naming the option. Usage: synthetic_wall_test.sh HEAD SRC
set -euo pipefail
head_bin=$1
src=$2

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.synthetic "$src"
cat > "$work/script.json" <<JSON
[{"frame": 0, "density": "on", "node_bands": true}]
JSON

# Bad synthetic options: exit 2, the message naming the option.
check_bad() {
  local want=$1; shift
  set +e
  out=$("$head_bin" gui "$@" 2>&1)
  rc=$?
  set -e
  if [ $rc -ne 2 ]; then echo "gui.synthetic: FAIL: '$*' exited $rc, not 2: $out" >&2; exit 1; fi
  grep -q -- "$want" <<< "$out" || { echo "gui.synthetic: FAIL: '$*' does not name $want: $out" >&2; exit 1; }
}
check_bad --synthetic --synthetic 0
check_bad --synthetic-slow --synthetic 5 --synthetic-slow 6
check_bad --synthetic-rows --synthetic-rows 10
check_bad --density --synthetic 5 --density sometimes
check_bad --synthetic --synthetic 5 --demo

start=$(date +%s)
timeout 150 xvfb-run -a -s "-screen 0 1600x900x24" \
  "$head_bin" gui --synthetic 100 --synthetic-seed 1 --size 1280x720 --script "$work/script.json" \
  --frames 12 --screenshot "$work/gui.png" --out "$work/out" --bookmarks "$work/out/bookmarks.json" \
  --stats "$work/out/stats.json" --validate --timeout 140
echo "gui.synthetic: the GUI ran $(( $(date +%s) - start )) s"

/usr/bin/python3 - "$work/gui.png" "$src/tests/gui" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[2])
from check_screenshot import read_png
meta = json.load(open(sys.argv[1] + ".json"))
fail = []
if sorted(meta["outliers"]) != sorted(meta["synthetic_slow_nodes"]):
    fail.append(f"outliers {meta['outliers']} are not the planted slow nodes {meta['synthetic_slow_nodes']}")
if not meta["density"]:
    fail.append("the plot did not draw densities")
if meta["lines"] < 100 * 12:
    fail.append(f"only {meta['lines']} rows in the plot")
img = read_png(sys.argv[1])[:, :, :3].astype(int)
red = meta["outlier_colour"]
def count(rect):
    x, y, w, h = rect
    part = img[y:y + h, x:x + w]
    d = abs(part[:, :, 0] - red[0]) + abs(part[:, :, 1] - red[1]) + abs(part[:, :, 2] - red[2])
    return int((d < 90).sum())
px, py, pw, ph = meta["preview"]
wx, wy, ww, wh = meta["plot_window"]
in_plot = count(meta["plot"])
above_plot = count([px, py, pw, max(0, wy - py)])
print(f"gui.synthetic: outlier-coloured pixels: {in_plot} in the plot, {above_plot} on the visible preview")
if in_plot < 300: fail.append(f"{in_plot} outlier-coloured pixels in the plot (< 300)")
# A slow tile may lie under the plot window (seed 1 puts them above it).
if above_plot < 100: fail.append(f"{above_plot} outlier-coloured pixels on the preview (< 100)")
if fail:
    print("gui.synthetic: FAIL: " + "; ".join(fail), file=sys.stderr); sys.exit(1)
PY
echo "gui.synthetic: ok"
