#!/usr/bin/env bash
# scripts/gpu-wall-bench.sh as a session lent a GPU runs it, on lavapipe at
# --scale 40 (270x102): the three steps run, their figures land in --out, the
# tuner's choice for a budget below the reference settings' time is the setting
# step 3 benches; bad options exit 2.
# A plumbing test: no timing is asserted.
# Usage: gpu_wall_bench_cli.sh PROJECT_SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1
build=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
script="$src/scripts/gpu-wall-bench.sh"

for bad in "--scale 0" "--scale x" "--repeat 0" "--budget-ms -3" "--bogus"; do
  # shellcheck disable=SC2086
  set +e; VOLTUNE_BUILD_DIR="$build" "$script" $bad --out "$tmp/bad" >"$tmp/bad.log" 2>&1; rc=$?; set -e
  [[ $rc == 2 ]] || fail "'$bad' exited $rc, not 2: $(cat "$tmp/bad.log")"
  grep -q "scripts/gpu-wall-bench.sh: " "$tmp/bad.log" || fail "'$bad' gave no clear error: $(cat "$tmp/bad.log")"
done
[[ ! -e "$tmp/bad" ]] || fail "a refused run wrote its --out"

VOLTUNE_BUILD_DIR="$build" "$script" --scale 40 --repeat 1 --budget-ms 12 --out "$tmp/gw" >"$tmp/run.log" 2>&1 \
  || fail "the run failed: $(tail -20 "$tmp/run.log")"
for f in reference.md reference.json tune.md tune/tune.json tuned.md tuned.json gpu-1x1.json; do
  [[ -s "$tmp/gw/$f" ]] || fail "$f missing"
done
grep -q "^# voltune-display bench: jet:720x320x320, 270x102, orbit:0,5,0.5, sampleDist 0.5, imageFactor 1$" \
  "$tmp/gw/reference.md" || fail "step 1 is not the whole wall at the reference settings: $(head -3 "$tmp/gw/reference.md")"
grep -q "^| paper | shading+ert+ess+adaptive+counters |" "$tmp/gw/reference.md" || fail "step 1 has no paper row"
python3 - "$tmp/gw" <<'PY'
import json, re, sys
d = sys.argv[1]
t = json.load(open(f"{d}/tune/tune.json"))
assert t["found"], t  # under load it may miss the budget on verification: the fastest is still benched
assert (c := t["choice"]) and (c["sampleDist"], c["imageFactor"]) != (0.5, 1.0), c  # the budget asks for less than the reference
assert len(t["reference_ms"]) == 2 and all(x > 0 for x in t["reference_ms"]), t["reference_ms"]
c = t["choice"]
head = open(f"{d}/tuned.md").readline()
want = f"sampleDist {c['sampleDist']:g}, imageFactor {c['imageFactor']:g}"
assert head.rstrip().endswith(want), (head, want)
b = json.load(open(f"{d}/tuned.json"))
assert b["variants"][0]["name"] == "all" and b["variants"][0]["time_ms"] > 0, b["variants"][0]
PY
echo "gpu-wall-bench: ok"
