#!/usr/bin/env bash
# ctest gui.tf_editor: the transfer-function editor end to end. `voltune-head
# gui --demo` on the local five-node wall under Xvfb (lavapipe, validation
# layer), a GUI script with a burst of TF edits (add, move, colour, delete,
# undo, redo over several wall frames, several within one), then a last edit
# that makes the TF fully transparent. Checks: the records before the burst
# name the preset and show the volume (non_empty > 0 on the wall); every node's records
# after the burst name the head's final TF (the name the head exported,
# BASE*HASH with HASH recomputed here from the points) with non_empty = 0;
# the screenshot's preview shows only the background; the head saw each
# edit on the wall (its tf_edits figures) within three wall frames of its
# own (possibly one frame stale) count. Usage: tf_editor_test.sh HEAD DISPLAY SRC
set -euo pipefail
head_bin=$1
display_bin=$2
src=$3

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.tf_editor "$src"
# jet's points: 0, 0.08, 0.3, 0.6, 1. No outlier bands: a slow node's red tint on the
# preview (a loaded machine makes one) is not the volume the check looks for.
cat > "$work/script.json" <<JSON
[{"frame": 0, "params": {"sampleDist": 1.0, "imageFactor": 2}, "history": 40, "node_bands": false},
 {"frame": 4, "export_csv": "$work/out/before.csv"},
 {"frame": 5, "tf_point": {"add": [0.45, 1.0, 0.0, 0.0, 0.9]}},
 {"frame": 5, "tf_point": {"move": [3, 0.47, 0.8]}},
 {"frame": 5, "tf_point": {"move": [3, 0.5, 0.7]}},
 {"frame": 6, "tf_point": {"colour": [4, 0.0, 1.0, 0.0]}},
 {"frame": 6, "tf_point": {"delete": 1}},
 {"frame": 7, "tf_undo": 2},
 {"frame": 7, "tf_redo": 1},
 {"frame": 8, "tf_point": {"move": [2, 0.35, 0.4]}, "export_tf": "$work/out/mid.json"},
 {"frame": 9, "tf_points": [[0.0, 1.0, 1.0, 1.0, 0.0], [1.0, 1.0, 1.0, 1.0, 0.0]]},
 {"frame": 10, "export_tf": "$work/out/final.json", "export_tf_paraview": "$work/out/final-paraview.json"},
 {"frame": 13, "export_csv": "$work/out/after.csv"}]
JSON

start=$(date +%s)
VOLTUNE_DISPLAY="$display_bin" timeout 170 xvfb-run -a -s "-screen 0 1600x900x24" \
  "$head_bin" gui --demo --wall "$work/wall.json" --volume jet:180x80x80 --size 1280x720 \
  --script "$work/script.json" --frames 14 --screenshot "$work/gui.png" --out "$work/out" \
  --bookmarks "$work/out/bookmarks.json" --stats "$work/out/stats.json" --validate \
  --join-timeout 90 --timeout 160 2> >(tee "$work/gui.err" >&2)
echo "gui.tf_editor: the GUI ran $(( $(date +%s) - start )) s"

/usr/bin/python3 "$src/tests/gui/check_screenshot.py" "$work/gui.png" --empty-preview
/usr/bin/python3 - "$work" <<'PY'
import csv, json, re, sys
work = sys.argv[1]
fail = []
def rows(name):
    return list(csv.DictReader(open(f"{work}/out/{name}")))
def fnv1a64(text):
    h = 0xcbf29ce484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h

final = json.load(open(f"{work}/out/final.json"))
mid = json.load(open(f"{work}/out/mid.json"))
pv = json.load(open(f"{work}/out/final-paraview.json"))
name = final["name"]
# The hash of the points as nlohmann::json dumps them ([[0.0,1.0,...]]: the same text here).
points_text = json.dumps(final["points"], separators=(",", ":"))
expect = "jet*%016x" % fnv1a64(points_text)
expect = expect[:len("jet*") + 8]
print(f"gui.tf_editor: head's final TF '{name}' (expected '{expect}'), mid-burst '{mid['name']}'")
if name != expect: fail.append(f"final TF name '{name}', expected '{expect}' from its points")
if not re.fullmatch(r"jet\*[0-9a-f]{8}", mid["name"]) or mid["name"] == name:
    fail.append(f"mid-burst name '{mid['name']}' is not an edited name distinct from the final one")
if not (isinstance(pv, list) and pv and "RGBPoints" in pv[0]): fail.append("the ParaView export has no RGBPoints")

before = rows("before.csv")
if not before: fail.append("no records before the burst")
shown, nodes_of = {}, {}
for r in before:
    if r["transfer_function"] != "jet": fail.append(f"before the burst: node {r['node']} frame {r['frame_id']} names '{r['transfer_function']}'")
    shown[r["frame_id"]] = shown.get(r["frame_id"], 0) + int(r["non_empty"] or 0)
    nodes_of.setdefault(r["frame_id"], set()).add(r["node"])
# Only frames whose five records had all arrived by the export (on a busy
# machine the newest frame may hold just the left node's, whose tile the jet misses).
complete = {f: n for f, n in shown.items() if len(nodes_of[f]) == 5}
if not complete: fail.append("before the burst: no frame with all five nodes' records")
for frame, n in sorted(complete.items()):  # a node's tile may be empty (the jet misses the left one), the wall's not
    if n <= 0: fail.append(f"before the burst: frame {frame} has non_empty = 0 on every node")

after = rows("after.csv")
last = {}
for r in after:
    if r["node"] not in last or int(r["frame_id"]) > int(last[r["node"]]["frame_id"]): last[r["node"]] = r
if len(last) != 5: fail.append(f"after the burst: records of {len(last)} nodes, expected 5")
for node, r in sorted(last.items()):
    print(f"  node {node}: frame {r['frame_id']} '{r['transfer_function']}' non_empty {r['non_empty']}")
    if r["transfer_function"] != name: fail.append(f"node {node}'s last record names '{r['transfer_function']}', the head '{name}'")
    if r["non_empty"] != "0": fail.append(f"node {node}'s last record has non_empty = {r['non_empty']}, expected 0 (transparent)")
names = {r["transfer_function"] for r in after}
print(f"  TF names in the records after the burst: {sorted(names)}")
if len(names) < 3: fail.append(f"the records tell only {len(names)} TFs apart: {sorted(names)}")

stats = json.load(open(f"{work}/out/stats.json"))["tf_edits"]
print(f"  head: {stats.get('sent_and_seen')} edits seen on the wall, {stats.get('superseded')} superseded, "
      f"latency ms {stats.get('latency_ms', {}).get('all')}, wall frames {stats.get('latency_wall_frames', {}).get('all')}")
if stats.get("sent_and_seen", 0) < 3: fail.append(f"the head saw {stats.get('sent_and_seen')} edits on the wall")
elif stats["latency_wall_frames"]["max"] > 3: fail.append(f"an edit took {stats['latency_wall_frames']['max']} wall frames")
for f in fail: print(f"gui.tf_editor: FAIL: {f}")
sys.exit(1 if fail else 0)
PY
echo "gui.tf_editor: ok"
