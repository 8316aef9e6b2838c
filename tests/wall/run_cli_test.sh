#!/usr/bin/env bash
# `voltune-head run` and `voltune-display serve` as a user runs them (issue 12):
#   a) no daemon up: run ends after --join-timeout naming the nodes that never
#      joined and how to start them (exit 1), fast
#   b) --local runs the script; a second run into the same --out is refused
#      (exit 2) and --overwrite replaces the earlier files
#   c) SIGTERM mid-run: exit 143 soon, summary.json says "interrupted", every
#      record of the frames rendered is in metrics.jsonl
#   d) a relative volume path is resolved where the head runs; a file outside
#      the wall's data_dirs is refused before any node is asked (exit 2)
#   e) walls beyond loopback without CURVE keys: run and serve refuse (exit 2)
#      unless --insecure
#   f) serve on a bind address this host lacks: exit 2 at once; SIGTERM on a
#      waiting daemon: exit 0 within 2 s, "stopped by signal"
#   g) plot_on / plot_rect: the assembled wall.png shows the plot inside the
#      rectangle on the listed node's tile only; an unknown node is exit 2
#   h) a FIFO as the volume, a 300-byte TF name, a TF of 3000 points, an eye
#      at 1e308: exit 2 at load within 5 s, no daemon started
#   i) a budget with one of two nodes down: the controller counts and moves
#      on the live node's frames; the summary counts the records never rendered
#   j) a full disk (tmpfs in a mount namespace): exit non-zero naming the file,
#      the reason and the disk; only whole lines; no 0-byte or temporary files
#   k) keygen over existing keys: exit 2 without --force, keys untouched
# (e also: bench-lock, sweep and tune refuse a wall beyond loopback, exit 2,
#  and a run that cannot bind leaves no metrics.jsonl)
# Usage: run_cli_test.sh VOLTUNE_HEAD VOLTUNE_DISPLAY
set -uo pipefail
head_bin=$1
display=$2
export VOLTUNE_DISPLAY=$display
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/voltune-run-cli.XXXXXX")
pids=()
cleanup() {
  local p
  for p in ${pids[@]+"${pids[@]}"}; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
failed=0
fail() { echo "FAIL: $*"; failed=1; }
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }
lines() { if [ -f "$1" ]; then wc -l <"$1"; else echo 0; fi; }

# A 2-node loopback wall on free ports, with a data folder beside it.
read -r ev rec < <(python3 "$(dirname "$(realpath "$0")")/../support/free_ports.py" 2)
mkdir -p "$tmp/data" "$tmp/elsewhere"
wall_file() {  # FILE HEAD_BIND NODE_BIND
  cat >"$1" <<EOF
{"name": "run-cli", "wall": {"width": 120, "height": 48},
 "head": {"host": "$2", "bind": "$2", "event_port": $ev, "record_port": $rec},
 "timeouts": {"node_lost_ms": 10000, "heartbeat_ms": 200},
 "data_dirs": ["data"],
 "nodes": [
  {"id": "a", "host": "127.0.0.1", "bind": "$3", "tile": [0, 0, 64, 48], "blend": {"right": 8}},
  {"id": "b", "host": "127.0.0.1", "bind": "$3", "tile": [56, 0, 64, 48], "blend": {"left": 8}}]}
EOF
}
wall="$tmp/wall.json"
wall_file "$wall" 127.0.0.1 127.0.0.1
script() {  # FILE VOLUME FRAMES
  cat >"$1" <<EOF
{"volume": "$2", "transfer_function": "grey", "camera": "orbit:20,10",
 "steps": [{"name": "s", "frames": $3}]}
EOF
}
script "$tmp/short.json" "sphere:16" 3
head -c 4096 /dev/zero | tr '\0' '\200' >"$tmp/data/cube.raw"
echo '{"dims": [16, 16, 16], "type": "uint8"}' >"$tmp/data/cube.raw.json"
cp "$tmp/data/cube.raw" "$tmp/data/cube.raw.json" "$tmp/elsewhere/"

echo "== a: no daemon up"
t0=$SECONDS
out=$("$head_bin" run --wall "$wall" --script "$tmp/short.json" --out "$tmp/a" --join-timeout 2 2>&1); rc=$?
[ $rc = 1 ] || fail "a: exit $rc, expected 1"
[ $((SECONDS - t0)) -le 15 ] || fail "a: took $((SECONDS - t0)) s"
grep -q "node(s) a, b never joined" <<<"$out" || fail "a: the nodes that never joined are not named: $out"
grep -q "launch-wall.sh" <<<"$out" || fail "a: no hint how to start them"
[ "$(json "$tmp/a/summary.json" 'd["never_joined"]')" = "['a', 'b']" ] || fail "a: summary.json never_joined"

echo "== b: --local, then the same --out again"
"$head_bin" run --wall "$wall" --script "$tmp/short.json" --out "$tmp/b" --local >"$tmp/b.log" 2>&1 \
  || { cat "$tmp/b.log"; fail "b: first run exit $?"; }
[ "$(lines "$tmp/b/metrics.jsonl")" = 6 ] || fail "b: expected 6 records"
out=$("$head_bin" run --wall "$wall" --script "$tmp/short.json" --out "$tmp/b" --local 2>&1); rc=$?
[ $rc = 2 ] || fail "b: second run into the same --out: exit $rc, expected 2"
grep -q "holds an earlier run" <<<"$out" || fail "b: message: $out"
[ "$(lines "$tmp/b/metrics.jsonl")" = 6 ] || fail "b: the earlier records were touched"
script "$tmp/two.json" "sphere:16" 2
"$head_bin" run --wall "$wall" --script "$tmp/two.json" --out "$tmp/b" --local --overwrite >"$tmp/b2.log" 2>&1 \
  || { cat "$tmp/b2.log"; fail "b: --overwrite run exit $?"; }
[ "$(lines "$tmp/b/metrics.jsonl")" = 4 ] || fail "b: --overwrite should leave only the new run's 4 records"
[ "$(json "$tmp/b/summary.json" 'd["frames"]')" = 2 ] || fail "b: summary.json is not the new run's"

echo "== c: SIGTERM mid-run"
script "$tmp/long.json" "sphere:16" 400
"$head_bin" run --wall "$wall" --script "$tmp/long.json" --out "$tmp/c" --local >"$tmp/c.log" 2>&1 &
run_pid=$!
pids+=("$run_pid")
for _ in $(seq 600); do [ "$(lines "$tmp/c/metrics.jsonl")" -ge 4 ] && break; sleep 0.1; done
[ "$(lines "$tmp/c/metrics.jsonl")" -ge 4 ] || fail "c: no records after 60 s"
kill -TERM "$run_pid"
t0=$SECONDS
wait "$run_pid"; rc=$?
[ $rc = 143 ] || { cat "$tmp/c.log"; fail "c: exit $rc, expected 143"; }
[ $((SECONDS - t0)) -le 15 ] || fail "c: took $((SECONDS - t0)) s to stop"
[ "$(json "$tmp/c/summary.json" 'd["interrupted"]')" = SIGTERM ] || fail "c: summary.json does not say SIGTERM"
frames=$(json "$tmp/c/summary.json" 'd["frames"]')
[ "$frames" -lt 400 ] || fail "c: all frames ran"
missing=$(json "$tmp/c/summary.json" 'd["records_missing"]')
[ "$(lines "$tmp/c/metrics.jsonl")" = $((2 * frames - missing)) ] || fail "c: metrics.jsonl disagrees with the summary"
[ "$missing" = 0 ] || echo "   (c: $missing records of the last frame did not arrive within the short drain)"
grep -q "stopped by SIGTERM after" "$tmp/c.log" || fail "c: no stop line"

echo "== d: volume paths"
(cd "$tmp" && script rel.json "data/cube.raw" 1 && "$head_bin" run --wall wall.json --script rel.json --out d --local) \
  >"$tmp/d.log" 2>&1 || { cat "$tmp/d.log"; fail "d: a relative path in the data folder did not render"; }
[ "$(json "$tmp/d/summary.json" 'd["volume"]')" = "$tmp/data/cube.raw" ] || fail "d: the volume is not sent as an absolute path"
script "$tmp/outside.json" "$tmp/elsewhere/cube.raw" 1
out=$("$head_bin" run --wall "$wall" --script "$tmp/outside.json" --out "$tmp/d2" --local 2>&1); rc=$?
[ $rc = 2 ] || fail "d: a file outside data_dirs: exit $rc, expected 2"
grep -q "outside the data folders" <<<"$out" || fail "d: message: $out"
[ ! -e "$tmp/d2/logs" ] || fail "d: daemons were started for a refused volume"

echo "== e: beyond loopback without keys"
wall_file "$tmp/remote.json" 10.254.254.254 127.0.0.1
out=$("$head_bin" run --wall "$tmp/remote.json" --script "$tmp/short.json" --out "$tmp/e" 2>&1); rc=$?
[ $rc = 2 ] || fail "e: run exit $rc, expected 2"
grep -q "beyond loopback" <<<"$out" && grep -q -- "--insecure" <<<"$out" || fail "e: run message: $out"
out=$("$display" serve --wall "$tmp/remote.json" --node a 2>&1); rc=$?
[ $rc = 2 ] || fail "e: serve exit $rc, expected 2"
grep -q "beyond loopback" <<<"$out" || fail "e: serve message: $out"
out=$("$head_bin" run --wall "$tmp/remote.json" --script "$tmp/short.json" --out "$tmp/e2" --insecure --join-timeout 1 2>&1); rc=$?
grep -q "beyond loopback" <<<"$out" && fail "e: --insecure still refused: $out"
grep -q "cannot bind" <<<"$out" || fail "e: with --insecure the head should get as far as binding: $out"
[ ! -e "$tmp/e2/metrics.jsonl" ] || fail "e: a run that could not bind left $(wc -c <"$tmp/e2/metrics.jsonl")-byte metrics.jsonl"
# The other commands that talk to a wall refuse it the same way: exit 2.
echo '{"volume": "sphere:16", "views": [{"name": "v", "camera": "orbit:0,0"}]}' >"$tmp/e-views.json"
for cmd in "bench-lock --wall $tmp/remote.json" \
           "sweep --wall $tmp/remote.json --views $tmp/e-views.json --sample-dist 1 --image-factor 1 --out $tmp/e-sweep" \
           "tune --wall $tmp/remote.json --views $tmp/e-views.json --sample-dist 1 --image-factor 1 --budget-ms 10 --out $tmp/e-tune"; do
  out=$($head_bin $cmd 2>&1); rc=$?
  [ $rc = 2 ] || fail "e: ${cmd%% *} on a wall beyond loopback: exit $rc, expected 2 ($out)"
  grep -q "beyond loopback" <<<"$out" || fail "e: ${cmd%% *} message: $out"
done
[ ! -e "$tmp/e-sweep/metrics.jsonl" ] || fail "e: the refused sweep left a metrics.jsonl"

echo "== f: serve's bind address and SIGTERM"
wall_file "$tmp/badbind.json" 127.0.0.1 10.254.254.253
t0=$SECONDS
out=$("$display" serve --wall "$tmp/badbind.json" --node a --insecure 2>&1); rc=$?
[ $rc = 2 ] || fail "f: serve on a foreign address: exit $rc, expected 2"
grep -q "is not an address of this host" <<<"$out" || fail "f: message: $out"
[ $((SECONDS - t0)) -le 5 ] || fail "f: took $((SECONDS - t0)) s"
"$display" serve --wall "$wall" --node a --exit-with $$ >"$tmp/f.log" 2>&1 &
serve_pid=$!
pids+=("$serve_pid")
for _ in $(seq 300); do grep -q "\] tile " "$tmp/f.log" && break; sleep 0.1; done
grep -q "\] tile " "$tmp/f.log" || fail "f: the daemon did not come up"
kill -TERM "$serve_pid"
t_stop=$(date +%s.%N)
wait "$serve_pid"; rc=$?
took=$(python3 -c "import time; print(round(time.time() - $t_stop, 2))")
[ $rc = 0 ] || fail "f: SIGTERM exit $rc, expected 0"
python3 -c "import sys; sys.exit(0 if $took < 2.0 else 1)" || fail "f: SIGTERM took $took s"
grep -q "stopped by signal" "$tmp/f.log" || fail "f: no 'stopped by signal'"
grep -q "Interrupted system call" "$tmp/f.log" && fail "f: 'Interrupted system call'"
echo "   (serve stopped $took s after SIGTERM)"

echo "== g: the plot on the wall in run's wall.png"
cat >"$tmp/plot.json" <<EOF
{"volume": "sphere:16", "transfer_function": "grey", "camera": "orbit:20,10",
 "plot_on": ["a"], "plot_rect": [4, 6, 44, 30], "plot_opacity": 1.0,
 "steps": [{"name": "s", "frames": 3}]}
EOF
"$head_bin" run --wall "$wall" --script "$tmp/short.json" --out "$tmp/g0" --local >"$tmp/g0.log" 2>&1 \
  || { cat "$tmp/g0.log"; fail "g: the run without the plot: exit $?"; }
"$head_bin" run --wall "$wall" --script "$tmp/plot.json" --out "$tmp/g1" --local >"$tmp/g1.log" 2>&1 \
  || { cat "$tmp/g1.log"; fail "g: the run with the plot: exit $?"; }
/usr/bin/python3 - "$(dirname "$0")/../gui" "$tmp/g0/wall.png" "$tmp/g1/wall.png" <<'PY' || fail "g: wall.png"
import sys
sys.path.insert(0, sys.argv[1])
from check_screenshot import read_png
a, b = read_png(sys.argv[2]), read_png(sys.argv[3])
diff = (a[..., :3] != b[..., :3]).any(axis=-1)
ys, xs = diff.nonzero()
print(f"   (g: {diff.sum()} pixels differ, x {xs.min()}..{xs.max()}, y {ys.min()}..{ys.max()})")
# Inside the rectangle [4, 48) x [6, 36), on node a's tile (x < 64) only.
ok = diff.sum() > 300 and xs.min() >= 4 and xs.max() < 48 and ys.min() >= 6 and ys.max() < 36
sys.exit(0 if ok else 1)
PY
sed 's/"plot_on": \["a"\]/"plot_on": ["zz"]/' "$tmp/plot.json" >"$tmp/plot-bad.json"
out=$("$head_bin" run --wall "$wall" --script "$tmp/plot-bad.json" --out "$tmp/g2" --local 2>&1); rc=$?
[ $rc = 2 ] || fail "g: an unknown plot_on node: exit $rc, expected 2"
grep -q "plot_on: no node 'zz'" <<<"$out" || fail "g: message: $out"

echo "== h: inputs no daemon could take: exit 2 at load, fast, no daemon started"
mkfifo "$tmp/data/pipe.raw"
echo '{"dims": [16, 16, 16], "type": "uint8"}' >"$tmp/data/pipe.raw.json"
script "$tmp/h-fifo.json" "$tmp/data/pipe.raw" 1
long=$(printf 'x%.0s' $(seq 300))
cat >"$tmp/h-name.json" <<EOF
{"volume": "sphere:16", "transfer_function": {"name": "$long", "points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 0.5]]},
 "camera": "orbit:20,10", "steps": [{"name": "s", "frames": 1}]}
EOF
/usr/bin/python3 - "$tmp/h-points.json" <<'PY'
import json, sys
pts = [[i / 2999, 0.5, 0.5, 0.5, 0.1] for i in range(3000)]
json.dump({"volume": "sphere:16", "transfer_function": {"name": "many", "points": pts}, "camera": "orbit:20,10",
           "steps": [{"name": "s", "frames": 1}]}, open(sys.argv[1], "w"))
PY
sed 's/"orbit:20,10"/"orbit:0,0,1e308"/' "$tmp/short.json" >"$tmp/h-far.json"
for c in "fifo:is a FIFO (named pipe), not a file" "name:transfer_function.name" "points:exceeds the limit" "far:camera"; do
  name=${c%%:*} want=${c#*:}
  t0=$(date +%s.%N)
  out=$(timeout 60 "$head_bin" run --wall "$wall" --script "$tmp/h-$name.json" --out "$tmp/h-$name" --local 2>&1); rc=$?
  took=$(python3 -c "import sys,time; print(round(time.time() - float(sys.argv[1]), 2))" "$t0")
  echo "   | $name: exit $rc after $took s: $(tail -n 1 <<<"$out" | cut -c1-160)"
  [ $rc = 2 ] || fail "h: $name: exit $rc, expected 2"
  grep -qF -- "$want" <<<"$out" || fail "h: $name: the message does not say '$want'"
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 5 else 1)" "$took" || fail "h: $name took $took s"
  [ ! -e "$tmp/h-$name/logs" ] || fail "h: $name: daemons were started for a refused input"
done

out=$("$head_bin" run --wall "$wall" --script "$wall" --out "$tmp/h-kind" 2>&1); rc=$?
[ $rc = 2 ] || fail "h: a wall file as --script: exit $rc, expected 2"
grep -q "this is a wall file, not a session script" <<<"$out" || fail "h: a wall file as --script: $out"

echo "== i: a budget with one of two nodes down"
"$display" serve --wall "$wall" --node a --exit-with $$ >"$tmp/i-a.log" 2>&1 &
pids+=($!)
cat >"$tmp/i.json" <<EOF
{"volume": "sphere:16", "transfer_function": "grey", "camera": "orbit:20,10", "params": {"sampleDist": 0.25},
 "budget_ms": 0.001, "controller": "vtk", "steps": [{"name": "s", "frames": 8}]}
EOF
t0=$SECONDS
"$head_bin" run --wall "$wall" --script "$tmp/i.json" --out "$tmp/i" --join-timeout 3 >"$tmp/i.log" 2>&1; rc=$?
took=$((SECONDS - t0))
grep -E "^records:|control" "$tmp/i.log" | sed 's/^/   | /'
[ $rc = 1 ] || fail "i: exit $rc, expected 1 (node b never joined)"
[ $took -le 30 ] || fail "i: took $took s (refused or missing records must cost no waits)"
msg=$(/usr/bin/python3 - "$tmp/i/summary.json" "$tmp/i/metrics.jsonl" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
recs = [json.loads(l) for l in open(sys.argv[2])]
sds = sorted({r["params"]["sampleDist"] for r in recs})
bad = []
if s["never_joined"] != ["b"]: bad.append(f"never_joined {s['never_joined']}")
if s["control"]["frames"] < 6: bad.append(f"the controller counted {s['control']['frames']} frames of 8")
if s["control"]["switches"] < 1 or len(sds) < 2: bad.append(f"sampleDist never moved: {sds}")
if s["records_expected"] != 16 or s["records_received"] != 8 or s["records_never_rendered"] != 8:
    bad.append(f"records expected/received/never rendered {s['records_expected']}/{s['records_received']}/{s['records_never_rendered']}")
print("; ".join(bad))
PY
) || msg="cannot read $tmp/i"
[ -z "$msg" ] || fail "i: $msg"
grep -q "^records: 8 of 16; records missing: 0; never rendered: 8" "$tmp/i.log" || fail "i: the summary line does not count the records never rendered"

echo "== j: a full disk (a 256 KiB tmpfs in a mount namespace of this test's own)"
mkdir -p "$tmp/full"
script "$tmp/j.json" "sphere:16" 2000
cat >"$tmp/j-inner.sh" <<'EOF'
# In its own mount namespace: a small tmpfs as the run's --out, the run, then
# what it left there (checked before the namespace and its tmpfs go).
full=$1 head_bin=$2 wall=$3 script=$4 tmp=$5
mount -t tmpfs -o size=256k tmpfs "$full" || exit 77
timeout 120 "$head_bin" run --wall "$wall" --script "$script" --out "$full/out" --local >"$tmp/j.log" 2>&1
echo $? >"$tmp/j.rc"
/usr/bin/python3 - "$full/out" >"$tmp/j.check" 2>&1 <<'PY'
import json, os, sys
out = sys.argv[1]
data = open(out + "/metrics.jsonl", "rb").read()
lines = data.split(b"\n")
assert lines[-1] == b"", "metrics.jsonl ends in a partial line"
for l in lines[:-1]: json.loads(l)
for name in ("summary.json", "wall.png"):
    p = os.path.join(out, name)
    if os.path.exists(p):
        assert os.path.getsize(p) > 0, name + " is a 0-byte file"
        if name.endswith(".json"): json.load(open(p))
left = [f for f in os.listdir(out) if ".tmp" in f]
assert not left, f"temporary files left: {left}"
print(f"{len(lines) - 1} whole lines in metrics.jsonl; summary.json there: {os.path.exists(out + '/summary.json')}")
PY
EOF
if [ "$(id -u)" != 0 ] || ! unshare -m true 2>/dev/null; then
  echo "   (j: skipped: needs root for a mount namespace)"
else
  unshare -m bash "$tmp/j-inner.sh" "$tmp/full" "$head_bin" "$wall" "$tmp/j.json" "$tmp"; r=$?
  if [ $r = 77 ]; then
    echo "   (j: skipped: cannot mount a tmpfs)"
  else
    grep -E "No space|the run stops|summary.json|wall.png" "$tmp/j.log" | head -5 | sed 's/^/   | /'
    sed 's/^/   (j: /; s/$/)/' "$tmp/j.check"
    [ "$(cat "$tmp/j.rc")" != 0 ] || fail "j: a full disk: exit 0"
    grep -q "metrics.jsonl: cannot append a record: No space left on device (the disk holding .* has .* MiB free); the run stops" "$tmp/j.log" ||
      fail "j: no message naming metrics.jsonl, the reason and the disk"
    grep -q "whole lines in metrics.jsonl" "$tmp/j.check" || fail "j: the files left on the full disk: $(cat "$tmp/j.check")"
  fi
fi

echo "== k: keygen twice: refused without --force, keys kept"
"$head_bin" keygen --wall "$wall" --dir "$tmp/k/keys" --out "$tmp/k/secure.json" >"$tmp/k1.log" 2>&1 || fail "k: first keygen exit $?"
[ "$(stat -c %a "$tmp/k/keys/a.secret")" = 600 ] || fail "k: a.secret has mode $(stat -c %a "$tmp/k/keys/a.secret")"
first=$(cat "$tmp/k/keys/a.secret")
out=$("$head_bin" keygen --wall "$wall" --dir "$tmp/k/keys" --out "$tmp/k/secure.json" 2>&1); rc=$?
[ $rc = 2 ] || fail "k: second keygen exit $rc, expected 2"
grep -q "not replaced (pass --force" <<<"$out" || fail "k: message: $out"
[ "$(cat "$tmp/k/keys/a.secret")" = "$first" ] || fail "k: the refused keygen changed a.secret"
"$head_bin" keygen --wall "$wall" --dir "$tmp/k/keys" --out "$tmp/k/secure.json" --force >"$tmp/k3.log" 2>&1 || fail "k: --force exit $?"
[ "$(cat "$tmp/k/keys/a.secret")" != "$first" ] || fail "k: --force did not make a new key"

[ $failed = 0 ] && echo "run-cli: all cases passed"
exit $failed
