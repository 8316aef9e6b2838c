#!/usr/bin/env bash
# ctest gui.demo: `voltune-head gui --demo` on the local five-node wall under
# Xvfb with lavapipe and the validation layer, driven by a script (parameters,
# a brush-free export of the plot and the records), screenshot checked for
# the plot's poly-lines and the volume. Usage: gui_demo_test.sh HEAD DISPLAY SRC
set -euo pipefail
head_bin=$1
display_bin=$2
src=$3

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.demo "$src"
cat > "$work/script.json" <<JSON
[{"frame": 0, "params": {"sampleDist": 1.0, "imageFactor": 2}},
 {"frame": 2, "camera": "orbit:25,15,0.5", "bookmark": "test view"},
 {"frame": 3, "export_csv": "$work/out/selected.csv", "export_plot": "$work/out/plot.png"}]
JSON

start=$(date +%s)
VOLTUNE_DISPLAY="$display_bin" timeout 150 xvfb-run -a -s "-screen 0 1600x900x24" \
  "$head_bin" gui --demo --wall "$work/wall.json" --volume jet:180x80x80 --size 1280x720 \
  --script "$work/script.json" --frames 5 --screenshot "$work/gui.png" --out "$work/out" \
  --bookmarks "$work/out/bookmarks.json" --stats "$work/out/stats.json" --validate \
  --join-timeout 90 --timeout 140
echo "gui.demo: the GUI ran $(( $(date +%s) - start )) s"

/usr/bin/python3 "$src/tests/gui/check_screenshot.py" "$work/gui.png"
# The script's exports: the plot as PNG, the (all selected) records as CSV, the bookmark.
test -s "$work/out/plot.png" || { echo "gui.demo: FAIL: no plot export" >&2; exit 1; }
rows=$(wc -l < "$work/out/selected.csv")
if [ "$rows" -lt 6 ]; then echo "gui.demo: FAIL: selected.csv has $rows lines" >&2; exit 1; fi
grep -q '"test view"' "$work/out/bookmarks.json" || { echo "gui.demo: FAIL: bookmark not saved" >&2; exit 1; }
echo "gui.demo: ok"
