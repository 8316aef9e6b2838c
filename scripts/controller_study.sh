#!/usr/bin/env bash
# The controller study (docs/study.md, "A live controller", issue 15.5): the
# voltune controller and the VTK and Equalizer DFR baselines on the same
# 200-frame fly-through (configs/controller-jet.json) of the local 5-node wall.
#   1. calibration (configs/controller-calibrate.json): the reference setting's
#      slowest-node time on the first view -> budget = that / 20 (as docs/study.md
#      scales the paper's 50 ms), and the noise floor of one steady setting;
#   2. a pre-pass of the fly-through that makes every daemon render and cache
#      the reference of every frame (so no reference render runs beside a
#      timed frame in the measured runs);
#   3. the three controllers, one run each, on the same daemons;
#   4. $OUT/results.json and results.md (scripts/controller_results.py).
# Resumable: a step whose summary.json exists is skipped; rm -rf $OUT starts over.
# Env: VOLTUNE_BUILD_DIR (build), STUDY_OUT (out/controller-study), STUDY_BUDGET_MS (skip 1's budget),
# STUDY_FRAME_SCALE (1; e.g. 0.1: every step a tenth of its frames, a quick look at the same runs).
# A run that fails ends the study with exit 1 (its log's tail printed).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${VOLTUNE_BUILD_DIR:-build}
out=${STUDY_OUT:-out/controller-study}
wall=configs/controller-5x1.json
head_bin=$build/head/voltune-head
frame_scale=${STUDY_FRAME_SCALE:-1}
mkdir -p "$out"
export VOLTUNE_BUILD_DIR=$build VOLTUNE_WALL_RUN_DIR=$PWD/$out/wall-run
scripts/launch-wall.sh "$wall" start -- --headless --reference-cache "$PWD/$out/reference-cache"
trap 'scripts/launch-wall.sh "$wall" stop || true' EXIT
log() { echo "[controller_study $(date +%T) load $(cut -d' ' -f1-3 /proc/loadavg)] $*" | tee -a "$out/study.log"; }
run() {  # NAME SCRIPT [FLAGS...]
  local name=$1 script=$2
  shift 2
  if [ -f "$out/$name/summary.json" ]; then log "$name: done before, kept"; return; fi
  log "$name: start"
  local rc=0
  "$head_bin" run --wall "$wall" --script "$script" --out "$out/$name" --overwrite --frame-scale "$frame_scale" "$@" \
    >"$out/$name.log" 2>&1 || rc=$?
  if [ $rc -ne 0 ]; then
    tail -20 "$out/$name.log" >&2
    log "$name: exit $rc; the study stops (see $out/$name.log)"
    exit 1
  fi
  log "$name: $(grep '^controller' "$out/$name.log" || echo 'no controller')"
}
run calibrate configs/controller-calibrate.json
python3 scripts/controller_floor.py "$out/calibrate/metrics.jsonl" >"$out/calibrate.json"
budget=${STUDY_BUDGET_MS:-$(python3 -c "import json; print(round(json.load(open('$out/calibrate.json'))['reference']['slowest_ms_median'] / 20, 1))")}
log "budget $budget ms"
run prepass configs/controller-jet.json --budget-ms "$budget" --controller dfr
for c in voltune vtk dfr; do
  run "$c" configs/controller-jet.json --budget-ms "$budget" --controller "$c"
done
python3 scripts/controller_results.py "$out" "$budget"
