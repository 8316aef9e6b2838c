#!/usr/bin/env bash
# The jet's whole 10800x4096 wall on one GPU (issue 14), prepared for a session
# that is lent a device: one short run, figures printed and kept in --out.
#   1. bench: the whole wall as one image at the reference settings (sampleDist
#      0.5, imageFactor 1), default levers against the paper's ray caster;
#   2. tune: the offline tuner on a one-node wall whose tile is the whole wall,
#      for --budget-ms (the paper's target: 50 ms), both views of
#      configs/views-jet.json; it prints the reference and the tuned setting's ms;
#   3. bench: the tuned setting as in 1.
# The paper: 2.82 s per frame on five Quadro 6000 at its reference settings.
#   scripts/gpu-wall-bench.sh [--scale N] [--budget-ms MS] [--device NAME] [--repeat N] [--out DIR]
# --scale N: the wall divided by N in each direction (a check of this script
# on lavapipe: --scale 10 is 1080x410). --device: a Vulkan device's index or a
# substring of its name (VOLTUNE_DEVICE for the daemon the tuner starts).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
scale=1 budget=50 device="" repeat=5 out="$here/out/gpu-wall"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scale) scale="$2"; shift 2 ;;
    --budget-ms) budget="$2"; shift 2 ;;
    --device) device="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) echo "scripts/gpu-wall-bench.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$scale" =~ ^[1-9][0-9]*$ ]] || { echo "scripts/gpu-wall-bench.sh: --scale must be a whole number >= 1" >&2; exit 2; }
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "scripts/gpu-wall-bench.sh: --repeat must be a whole number >= 1" >&2; exit 2; }
[[ "$budget" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "scripts/gpu-wall-bench.sh: --budget-ms must be a positive number" >&2; exit 2; }
build="${VOLTUNE_BUILD_DIR:-$here/build}"
display="$build/display/voltune-display" head="$build/head/voltune-head"
[[ -x "$display" && -x "$head" ]] || "$here/scripts/build.sh"
width=$((10800 / scale)) height=$((4096 / scale))
mkdir -p "$out"
dev_args=()
if [[ -n "$device" ]]; then
  dev_args=(--device "$device")
  export VOLTUNE_DEVICE="$device"
fi
volume="jet:720x320x320" camera="orbit:0,5,0.5"  # the side view of configs/views-jet.json

echo "== 1. the whole wall (${width}x${height}) as one image, reference settings" >&2
"$display" bench "${dev_args[@]}" --volume "$volume" --tf jet --width "$width" --height "$height" --camera "$camera" \
  --sample-dist 0.5 --image-factor 1 --variants all,paper --repeat "$repeat" --json "$out/reference.json" \
  | tee "$out/reference.md"

echo "== 2. the tuner on one node holding the whole wall, budget $budget ms" >&2
cfg="$out/gpu-1x1.json"
cat >"$cfg" <<EOF
{
  "name": "gpu-1x1",
  "description": "The whole ${width}x${height} wall on one node (scripts/gpu-wall-bench.sh).",
  "wall": {"width": $width, "height": $height},
  "head": {"host": "127.0.0.1", "bind": "127.0.0.1", "event_port": 5592, "record_port": 5593},
  "timeouts": {"node_lost_ms": 60000, "heartbeat_ms": 500},
  "nodes": [
    {"id": "wall", "host": "127.0.0.1", "bind": "127.0.0.1", "tile": [0, 0, $width, $height],
     "blend": {"left": 0, "right": 0, "top": 0, "bottom": 0}, "monitor": 0}
  ]
}
EOF
set +e
"$head" tune --wall "$cfg" --views "$here/configs/views-jet.json" --budget-ms "$budget" --local --quit-nodes \
  --out "$out/tune" | tee "$out/tune.md"
tune_rc=${PIPESTATUS[0]}
set -e
# Exit 3: no setting meets the budget; the fastest one is still reported and benched.
[[ $tune_rc == 0 || $tune_rc == 3 ]] || { echo "scripts/gpu-wall-bench.sh: tune failed (exit $tune_rc)" >&2; exit 1; }

py=/usr/bin/python3; [[ -x $py ]] || py=python3  # plain JSON: any Python 3
read -r sd factor < <("$py" -c '
import json, sys
c = json.load(open(sys.argv[1]))["choice"]
print(c["sampleDist"], c["imageFactor"])' "$out/tune/tune.json")
echo "== 3. the tuned setting (sampleDist $sd, imageFactor $factor), as in 1" >&2
"$display" bench "${dev_args[@]}" --volume "$volume" --tf jet --width "$width" --height "$height" --camera "$camera" \
  --sample-dist "$sd" --image-factor "$factor" --variants all --repeat "$repeat" --json "$out/tuned.json" \
  | tee "$out/tuned.md"
echo "scripts/gpu-wall-bench.sh: figures in $out (reference.md, tune.md, tuned.md); the paper: 2.82 s per frame on five Quadro 6000, target 50 ms" >&2
