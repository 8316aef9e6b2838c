#!/usr/bin/env bash
# End to end: `voltune-head sweep` and `tune` on a 2-node wall whose display
# daemons the head starts here (--local), on a small jet; then an interrupted
# sweep (records cut off, a truncated last line) resumes and renders only what
# is missing; bad input exits 2 naming the flag or field.
#   e2e_sweep.sh VOLTUNE_HEAD VOLTUNE_DISPLAY SOURCE_DIR
set -euo pipefail
head_bin=$1
export VOLTUNE_DISPLAY=$2
src=$3
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
export VOLTUNE_PLOT_SCRIPT="$src/scripts/plot_sweep.py"
work=$(mktemp -d "${TMPDIR:-/tmp}/voltune-sweep-e2e.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# local-2x1 on ports of its own, so this test runs beside the other wall tests.
read -r ev rec < <(python3 "$src/tests/support/free_ports.py" 2)
sed "s/5570/$ev/; s/5571/$rec/; s/\"local-2x1\"/\"sweep-e2e-2x1\"/" "$src/configs/local-2x1.json" > "$work/wall.json"
cat > "$work/views.json" <<'EOF'
{"volume": "jet:64x32x32", "transfer_function": "jet",
 "views": [{"name": "side", "camera": "orbit:0,5,0.5"}, {"name": "oblique", "camera": "orbit:60,30,0.5"}],
 "frames_per_setting": 2, "reference_frames": 1}
EOF
sweep() { "$head_bin" sweep --wall "$work/wall.json" --views "$work/views.json" --sample-dist 0.5,1 \
            --image-factor 1:2:1 --out "$work/out" --local "$@"; }
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open('$work/out/sweep.json')); print($1)"; }

echo "== full sweep: 2 views x (reference + 2x2 settings)"
sweep --budget-ms 100000 > "$work/first.log" 2>&1 || { cat "$work/first.log"; fail "sweep exited $?"; }
cat "$work/first.log"
for f in metrics.jsonl sweep.csv sweep.md sweep.json; do [ -s "$work/out/$f" ] || fail "no $f"; done
[ "$(wc -l < "$work/out/sweep.csv")" -eq 11 ] || fail "sweep.csv should have a header and 10 rows"
# 2 nodes x (2 views x (1 + 4 x 2)) frames = 36 records
[ "$(wc -l < "$work/out/metrics.jsonl")" -eq 36 ] || fail "expected 36 records"
[ "$(json 'd["frames_rendered"]')" -eq 18 ] || fail "frames_rendered"
[ "$(json 'sum(1 for r in d["rows"] if r["kind"] == "setting" and r["frames"] == 2)')" -eq 8 ] || fail "rows"
[ "$(json 'all(r["mssim"] is not None and r["psnr"] is not None for r in d["rows"])')" = True ] || fail "quality"
[ "$(json 'sum(r["pareto_mssim"] for r in d["rows"]) >= 2')" = True ] || fail "Pareto front"
[ "$(json 'd["views"][0]["reference_time_ms"] > 0')" = True ] || fail "reference time"
[ "$(json 'd["budget"]["found"]')" = True ] || fail "best under budget"
[ "$(json 'd["multiplicative_check"]["points"]')" -eq 2 ] || fail "multiplicative check"
grep -q '| side | ref |' "$work/out/sweep.md" || fail "markdown table"
if /usr/bin/python3 -c 'import matplotlib, numpy' 2>/dev/null; then
  for f in sweep_pcp.png sweep_front_side.png sweep_front_oblique.png; do [ -s "$work/out/$f" ] || fail "no $f"; done
fi

echo "== interrupted: keep frames 1..10 but one record of frame 10, add a truncated line, resume"
/usr/bin/python3 - "$work/out/metrics.jsonl" <<'EOF'
import json, sys
lines = [l for l in open(sys.argv[1]) if json.loads(l)["frame_id"] <= 10]
last10 = max(i for i, l in enumerate(lines) if json.loads(l)["frame_id"] == 10)
del lines[last10]
open(sys.argv[1], "w").write("".join(lines) + '{"record_version": 1, "node": "le')
EOF
rm -f "$work/out/sweep.csv"
sweep --no-plots > "$work/resume.log" 2>&1 || { cat "$work/resume.log"; fail "resume exited $?"; }
cat "$work/resume.log"
grep -q '^resuming: 9 of 18 frames already.* 1 incomplete)' "$work/resume.log" || fail "resume message"
grep -q 'skipped' "$work/resume.log" || fail "the truncated line should be reported"
[ "$(json 'd["frames_rendered"]')" -eq 9 ] || fail "resume should render the 9 missing frames"
[ "$(json 'sum(1 for r in d["rows"] if r["kind"] == "setting" and r["frames"] == 2)')" -eq 8 ] || fail "rows after resume"
[ "$(wc -l < "$work/out/sweep.csv")" -eq 11 ] || fail "sweep.csv after resume"

echo "== nothing left: no daemons started"
sweep --no-plots > "$work/again.log" 2>&1 || { cat "$work/again.log"; fail "third run exited $?"; }
[ "$(json 'd["frames_rendered"]')" -eq 0 ] || fail "nothing should be rendered"
grep -q 'started' "$work/again.log" && fail "no daemons should start"

echo "== tune: a generous budget takes the best setting; an impossible one exits 3"
tune() { "$head_bin" tune --wall "$work/wall.json" --views "$work/views.json" --sample-dist 0.5,1 \
           --image-factor 1,2 --frames 1 --out "$work/tune" --local "$@"; }
tune --budget-ms 100000 > "$work/tune.log" 2>&1 || { cat "$work/tune.log"; fail "tune exited $?"; }
cat "$work/tune.log"
grep -q '^choice: sampleDist=0.5 imageFactor=1 ert ess adaptive shading essGrid pregrad opacityTable -preintegrated  (verified' "$work/tune.log" || fail "tune choice"
grep -q 'required speedup' "$work/tune.log" || fail "required speedup"
grep -q 'search cost: .* the full grid: 10 measurements' "$work/tune.log" || fail "search cost"
[ -s "$work/tune/tune.json" ] || fail "tune.json"
set +e
tune --budget-ms 0.001 > "$work/tune3.log" 2>&1
rc=$?
set -e
[ $rc -eq 3 ] || { cat "$work/tune3.log"; fail "impossible budget: exit $rc, expected 3"; }
grep -q 'no setting meets the budget; fastest: sampleDist=1 imageFactor=2' "$work/tune3.log" || fail "fastest setting"

echo "== tune --replay: the same search on the sweep's records picks the grid's best"
"$head_bin" tune --wall "$work/wall.json" --views "$work/views.json" --sample-dist 0.5,1 --image-factor 1,2 \
  --budget-ms 100000 --replay "$work/out" --out "$work/replay" > "$work/replay.log" 2>&1 \
  || { cat "$work/replay.log"; fail "replay exited $?"; }
grep -q '^choice: sampleDist=0.5 imageFactor=1 ert.*a replay renders no frames' "$work/replay.log" || { cat "$work/replay.log"; fail "replay choice"; }
set +e
"$head_bin" tune --wall "$work/wall.json" --views "$work/views.json" --sample-dist 0.5,3 --image-factor 1 \
  --budget-ms 1 --replay "$work/out" --out "$work/replay" > "$work/replay2.log" 2>&1
rc=$?
set -e
[ $rc -eq 2 ] && grep -q 'lacks 2 of the 6 measurements this grid needs (first: sampleDist=3' "$work/replay2.log" || { cat "$work/replay2.log"; fail "replay of a setting the sweep lacks: exit $rc (expected 2)"; }

echo "== bad input exits 2 and names the flag or field"
expect2() {
  local want=$1; shift
  set +e
  out=$("$head_bin" "$@" 2>&1)
  rc=$?
  set -e
  [ $rc -eq 2 ] || fail "exit $rc (expected 2) for: $*: $out"
  grep -q -- "$want" <<< "$out" || fail "'$want' not in: $out"
}
expect2 '--sample-dist: STEP must be > 0' sweep --wall "$work/wall.json" --views "$work/views.json" \
  --sample-dist 1:2:0 --image-factor 1 --out "$work/bad"
expect2 '--toggle: unknown toggle' sweep --wall "$work/wall.json" --views "$work/views.json" \
  --sample-dist 1 --image-factor 1 --toggle fog --out "$work/bad"
echo '{"volume": "jet:64x32x32", "views": [{"name": "a", "camera": "orbit:0"}]}' > "$work/badviews.json"
expect2 'views\[0\].camera' sweep --wall "$work/wall.json" --views "$work/badviews.json" \
  --sample-dist 1 --image-factor 1 --out "$work/bad"
expect2 '--metric' tune --wall "$work/wall.json" --views "$work/views.json" --budget-ms 5 --metric ssim
expect2 '--budget-ms' tune --wall "$work/wall.json" --views "$work/views.json" --budget-ms -5

echo "== the shipped study views (a relative volume path) from another folder: a table, not nothing"
if [ -e "$src/../shared/data/headsq/quarter.nhdr" ]; then
  /usr/bin/python3 - "$work/wall.json" "$src/../shared/data" "$work/headsq-wall.json" <<'PY'
import json, os, sys
w = json.load(open(sys.argv[1]))
w["data_dirs"] = [os.path.realpath(sys.argv[2])]
json.dump(w, open(sys.argv[3], "w"))
PY
  (cd "$work" && "$head_bin" sweep --wall "$work/headsq-wall.json" --views "$src/configs/views-headsq.json" \
    --sample-dist 2 --image-factor 1 --frames 1 --local --out "$work/headsq" --no-plots) >"$work/headsq.log" 2>&1 ||
    fail "the shipped headsq views: exit $? ($(tail -3 "$work/headsq.log"))"
  rows=$(/usr/bin/python3 -c "import csv,sys; print(len(list(csv.DictReader(open(sys.argv[1])))))" "$work/headsq/sweep.csv" 2>/dev/null || echo 0)
  [ "$rows" -ge 4 ] || fail "the shipped headsq views gave $rows table rows (want a reference and a setting per view)"
  echo "   $rows rows"
else
  echo "   (skipped: no ../shared/data beside the checkout)"
fi
echo "PASS"
