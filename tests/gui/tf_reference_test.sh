#!/usr/bin/env bash
# ctest gui.tf_reference: quality after a TF edit, end to end. `voltune-head
# gui --demo` on the local five-node wall under Xvfb (lavapipe, validation
# layer): capture the reference of a view, then edit the TF twice (the second
# edit while the first one's reference is still being rendered). Checks, from
# the records the plot took (CSV export) and the GUI's --stats: every record
# with quality names the reference TF it was measured against, equal to its
# own frame's TF (never another TF's reference); after the edit each node's
# records say "reference pending" (never a bare NaN) until its reference
# lands, then carry quality against the final TF; the plot had quality back
# for every node within 3 wall frames of its reference landing. Prints the
# median time_ms of frames rendered while references were rendered in the
# background against frames without. Usage: tf_reference_test.sh HEAD DISPLAY SRC
set -euo pipefail
head_bin=$1
display_bin=$2
src=$3

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.tf_reference "$src"
# A point position no earlier run used, so the edited TF's reference is in no
# disk cache: it must be rendered in the background.
move=$(/usr/bin/python3 -c "import random; print(round(random.uniform(0.31, 0.59), 6))")
frames=${TF_REFERENCE_FRAMES:-60}
cat > "$work/script.json" <<JSON
[{"frame": 0, "params": {"sampleDist": 1.0, "imageFactor": 2}, "history": 100, "node_bands": false},
 {"frame": 1, "capture_reference": true},
 {"frame": 6, "tf_point": {"move": [2, $move, 0.4]}},
 {"frame": 7, "export_tf": "$work/out/first.json"},
 {"frame": 8, "tf_point": {"move": [2, $move, 0.35]}},
 {"frame": 9, "export_tf": "$work/out/final.json"},
 {"frame": $((frames - 2)), "export_csv": "$work/out/records.csv"}]
JSON

start=$(date +%s)
gui_test_demo "$head_bin" "$display_bin" "$frames"
echo "gui.tf_reference: the GUI ran $(( $(date +%s) - start )) s"

/usr/bin/python3 - "$work" <<'PY'
import csv, json, statistics, sys
work = sys.argv[1]
fail = []
rows = list(csv.DictReader(open(f"{work}/out/records.csv")))
nodes = sorted({r["node"] for r in rows})
# The editor names an edited TF BASE*XXXXXXXX, the first 8 hex digits of its fingerprint:
# the records' tf_fingerprint must begin with them.
names = [json.load(open(f"{work}/out/{n}.json"))["name"] for n in ("first", "final")]
fingerprints = {r["transfer_function"]: r["tf_fingerprint"] for r in rows}
for n in names:
    if n not in fingerprints or not fingerprints[n].startswith(n.split("*")[-1]):
        fail.append(f"TF '{n}': records' tf_fingerprint {fingerprints.get(n)!r} does not match its name")
first, final = (fingerprints.get(n, n) for n in names)
print(f"gui.tf_reference: {len(rows)} records of {len(nodes)} nodes; TFs: first edit {names[0]} {first}, final {names[1]} {final}")
if len(nodes) != 5: fail.append(f"records of {len(nodes)} nodes, expected 5")
for r in rows:
    if r["psnr"] and r["reference_tf"] != r["tf_fingerprint"]:
        fail.append(f"node {r['node']} frame {r['frame_id']}: quality against reference TF '{r['reference_tf']}', "
                    f"the frame's TF is '{r['tf_fingerprint']}'")
    if not r["tf_fingerprint"]: fail.append(f"node {r['node']} frame {r['frame_id']}: no tf_fingerprint")
pending_ms, settled_ms = [], []
for node in nodes:
    mine = sorted((r for r in rows if r["node"] == node), key=lambda r: int(r["frame_id"]))
    before = [r for r in mine if 2 <= int(r["frame_id"]) and r["tf_fingerprint"] not in (first, final)]
    if not any(r["psnr"] for r in before): fail.append(f"node {node}: no quality against the captured reference")
    edited = [r for r in mine if r["tf_fingerprint"] in (first, final)]
    state = lambda r: "p" if r["reference_pending"] == "true" else "q" if r["psnr"] else "-"
    for tf, label in ((first, "first"), (final, "final")):
        states = "".join(state(r) for r in edited if r["tf_fingerprint"] == tf)
        print(f"  node {node}, {label} TF (p pending, q quality, - neither): {states}")
        if "-" in states: fail.append(f"node {node}: a record of the {label} TF with neither quality nor 'reference pending'")
        if "qp" in states: fail.append(f"node {node}: pending again after quality came ({label} TF)")
        if tf == final and not states.endswith("q"): fail.append(f"node {node}: the final TF's reference never landed ({states})")
    # Frames of the same view and parameters; the first frame of each TF is left out (it
    # re-bakes the TF tables whether or not a reference follows).
    firsts = {min((int(r["frame_id"]) for r in edited if r["tf_fingerprint"] == tf), default=0) for tf in (first, final)}
    for r in edited + before:
        if not r["time_ms"] or int(r["frame_id"]) in firsts: continue
        (pending_ms if r["reference_pending"] == "true" else settled_ms).append(
            (float(r["time_ms"]), float(r["frame_ms"]), float(r["breakdown.upload_ms"])))
stats = json.load(open(f"{work}/out/stats.json"))["reference_landings"]
print(f"  landings: {[(l['node'], l['last_pending_frame'], l['first_quality_frame'], l['wall_frames']) for l in stats['landings']]}")
print(f"  still pending {stats['still_pending']}, foreign-reference records {stats['foreign_reference_records']}, "
      f"max wall frames {stats['max_wall_frames']}")
if len({l["node"] for l in stats["landings"]}) != 5: fail.append(f"{len(stats['landings'])} nodes' references landed on the plot, expected 5")
if stats["max_wall_frames"] > 3: fail.append(f"quality came back {stats['max_wall_frames']} wall frames after a reference landed")
if stats["foreign_reference_records"] != 0: fail.append("a record on the plot has quality against another TF's reference")
def medians(frames):
    return " / ".join(f"{statistics.median(f[i] for f in frames):.2f}" for i in range(3))
if pending_ms and settled_ms:
    print(f"  median time_ms / frame_ms / upload_ms: {medians(pending_ms)} over {len(pending_ms)} frames rendered while "
          f"references were rendered in the background, {medians(settled_ms)} over {len(settled_ms)} frames without")
for f in fail: print(f"gui.tf_reference: FAIL: {f}")
sys.exit(1 if fail else 0)
PY
echo "gui.tf_reference: ok"
