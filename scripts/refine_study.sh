#!/usr/bin/env bash
# The refinement study (docs/study.md, "Refinement at rest", issue 15.3) on the
# local 5-node wall (configs/controller-5x1.json, daemons kept across runs):
#   1. calibration (configs/refine-calibrate.json): the reference setting on
#      the two rest views -> the time of one reference frame, and the budget
#      (that / 20, as docs/study.md scales the paper's 50 ms); the daemons
#      cache both references;
#   2. configs/refine-jet.json under the voltune controller with refine_at_rest;
#   3. $OUT/results.md (scripts/refine_results.py).
# Env: VOLTUNE_BUILD_DIR (build), STUDY_OUT (out/refine-study), STUDY_BUDGET_MS (skip 1's budget).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${VOLTUNE_BUILD_DIR:-build}
out=${STUDY_OUT:-out/refine-study}
wall=configs/controller-5x1.json
head_bin=$build/head/voltune-head
mkdir -p "$out"
rm -rf "$out/reference-cache"  # only what the calibration caches (the second rest has no reference)
export VOLTUNE_BUILD_DIR=$build VOLTUNE_WALL_RUN_DIR=$PWD/$out/wall-run
scripts/launch-wall.sh "$wall" start -- --headless --reference-cache "$PWD/$out/reference-cache"
trap 'scripts/launch-wall.sh "$wall" stop || true' EXIT
log() { echo "[refine_study $(date +%T) load $(cut -d' ' -f1-3 /proc/loadavg)] $*" | tee -a "$out/study.log"; }
run() {  # NAME SCRIPT [FLAGS...]
  local name=$1 script=$2
  shift 2
  log "$name: start"
  "$head_bin" run --wall "$wall" --script "$script" --out "$out/$name" --overwrite "$@" >"$out/$name.log" 2>&1 \
    || { tail -20 "$out/$name.log"; log "$name: exit $?"; exit 1; }
  grep -E '^(controller|refinement)' "$out/$name.log" | while read -r line; do log "$name: $line"; done || true
}
run calibrate configs/refine-calibrate.json
budget=${STUDY_BUDGET_MS:-$(/usr/bin/python3 -c "
import json, statistics
s = json.load(open('$out/calibrate/summary.json'))
print(round(max(st['wall_time_ms_median'] for st in s['steps']) / 20, 1))")}
log "budget $budget ms"
run refine configs/refine-jet.json --budget-ms "$budget"
/usr/bin/python3 scripts/refine_results.py "$out" | tee "$out/results.md"
