#!/usr/bin/env bash
# The wall as an operator runs it: daemons started by scripts/launch-wall.sh and
# kept across several `voltune-head run` sessions, on a 2-node loopback wall of
# the test's own (free ports, own run folder).
#   a) start (captured with $(...): returns promptly), double start, status
#   b) two different sessions in a row on the same daemons: each renders its own
#      scene (records, and pixels equal to the same script on fresh daemons);
#      then a third under a budget that rests: refinement passes end on every
#      tile's reference (PSNR inf), and the next session renders its own scene
#   c) a head killed (SIGKILL) mid-run, then another scene: only its records
#   d) stop: no daemon left (by pid and by /proc cmdline), pid files removed
#   e) stale pid files (an unrelated live process, a dead pid): reported,
#      removed, never signalled; start and stop work (and on these fresh
#      daemons, b's pixel check: script B's wall.png equals the one after A)
#   f) a daemon failing at start: start exits non-zero with the log's last lines
#   g) node ids and hosts with shell metacharacters: refused (exit 2), nothing run
#   h) the ssh path (a stand-in ssh that runs the command with sh) with quotes,
#      spaces and $ in the wall's and run folder's paths
#   i) two network namespaces with one wall file: neither launch adopts,
#      reports or stops the other's daemons, even pointed at the same folder
# Every daemon is started with --exit-with this script's pid: none outlives
# it, even when ctest kills it on a timeout.
# Usage: launch_wall_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
launch="$src/scripts/launch-wall.sh"
head_bin="$build/head/voltune-head"
display="$build/display/voltune-display"
export VOLTUNE_BUILD_DIR="$build"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/voltune-launch-wall.XXXXXX")
export VOLTUNE_WALL_RUN_DIR="$tmp/run"
export VOLTUNE_WALL_START_TIMEOUT=60  # a loaded machine: wait for "tile ..." this long
wall="$tmp/wall.json"
t0=$SECONDS
# Daemons end with this script even when ctest kills it (no trap runs then).
bound=(--exit-with $$)
cd "$tmp"  # a stray file lands here, where the checks look

# Every process whose command line names this test's folder (daemons, heads),
# and the helpers it started.
ours() {
  local p c
  for p in /proc/[0-9]*; do
    c=$(tr '\0' ' ' 2>/dev/null <"$p/cmdline") || continue
    [[ $c == *voltune-* && $c == *"$tmp"* ]] && echo "${p#/proc/}"
  done
  return 0
}
helpers=() made_ns=()
cleanup() {
  local p
  for p in ${helpers[@]+"${helpers[@]}"}; do kill -KILL "$p" 2>/dev/null; done
  for p in $(ours); do kill -KILL "$p" 2>/dev/null; done
  for p in ${made_ns[@]+"${made_ns[@]}"}; do ip netns del "$p" 2>/dev/null; done
  [ -n "${ns_wall_name:-}" ] && rm -rf "$src/out/wall-logs/$ns_wall_name"@*
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

failed=()
current=""
fail() { echo "FAIL [$current]: $*"; [[ " ${failed[*]-} " == *" $current "* ]] || failed+=("$current"); }
case_start() { current=$1; echo; echo "== $1: $2 ($((SECONDS - t0)) s)"; }
alive() {  # PID: exists and is not a zombie
  local s; s=$(sed -n 's/^State:[[:space:]]*\([A-Z]\).*/\1/p' "/proc/$1/status" 2>/dev/null)
  [ -n "$s" ] && [ "$s" != Z ] && [ "$s" != X ]
}
starttime() { local s; s=$(cat "/proc/$1/stat" 2>/dev/null) || return 0; s=${s##*) }; cut -d' ' -f20 <<<"$s"; }
# pids of live voltune-display daemons of wall file $1
daemons_of() {
  local p c
  for p in /proc/[0-9]*; do
    c=$(tr '\0' '\n' 2>/dev/null <"$p/cmdline") || continue
    [[ $c == *voltune-display* ]] && grep -qxF -- "$1" <<<"$c" && alive "${p#/proc/}" && echo "${p#/proc/}"
  done
  return 0
}
# launch-wall with its output in $out and exit code in $rc, bounded in time
# (through a file: a daemon holding a pipe must not hang the test; case a
# checks the captured form on its own).
lw() {
  local limit=$1; shift
  timeout "$limit" "$launch" "$@" >"$tmp/lw.out" 2>&1; rc=$?
  out=$(cat "$tmp/lw.out")
  sed 's/^/    | /' "$tmp/lw.out"
}
head_run() {  # SCRIPT OUTDIR
  timeout 120 "$head_bin" run --wall "$wall" --script "$1" --out "$2" --join-timeout 60 >"$2.log" 2>&1
  local r=$?
  [ $r = 0 ] || { fail "head run $(basename "$1") exited $r"; tail -n 20 "$2.log"; }
  return $r
}
# Every record of DIR/metrics.jsonl is SCRIPT's scene (volume, transfer function,
# sampleDist); FRAMES frames on both nodes when given.
check_records() {  # DIR SCRIPT [FRAMES]
  local msg
  msg=$(python3 - "$1/metrics.jsonl" "$2" "${3:-}" <<'EOF'
import json, sys
path, script, frames = sys.argv[1], sys.argv[2], sys.argv[3]
s = json.load(open(script))
want = (s["volume"], s["transfer_function"], float(s["params"]["sampleDist"]))
bad, n, seen = [], 0, set()
for line in open(path):
    r = json.loads(line)
    n += 1
    seen.add((r["node"], r["frame_id"]))
    got = (r["volume"], r["transfer_function"], float(r["params"]["sampleDist"]))
    if got != want:
        bad.append(f"{r['node']} frame {r['frame_id']}: {got}")
if n == 0:
    print(f"{path}: no records")
elif bad:
    print(f"{path}: {len(bad)} of {n} records are not {want}: " + "; ".join(bad[:4]))
elif frames and len(seen) != 2 * int(frames):
    print(f"{path}: {len(seen)} (node, frame) records, expected {2 * int(frames)}")
else:
    # Every session on kept daemons knows each node's device, and its events
    # are not a flood of repeated hellos.
    summary = json.load(open(path.replace("metrics.jsonl", "summary.json")))
    devices = {n["id"]: n["device"] for n in summary["nodes"]}
    hellos = [e for e in summary["events"] if "hello from" in e]
    if not all(devices.values()): print(f"summary.json: a node without its device: {devices}")
    elif len(hellos) > 2: print(f"summary.json: {len(hellos)} hello events: {hellos[:4]}")
EOF
) || msg="cannot read $1/metrics.jsonl"
  [ -z "$msg" ] || { fail "$msg"; return 1; }
}
pidfile_ok() {  # ID: its pid file names a live daemon of $wall for that node
  local pid start; read -r pid start _ 2>/dev/null <"$VOLTUNE_WALL_RUN_DIR/$1.pid" || { fail "no pid file for $1"; return 1; }
  [ "$start" = "$(starttime "$pid")" ] || { fail "$1.pid holds start time '$start', pid $pid started at $(starttime "$pid")"; return 1; }
  local c; c=$(tr '\0' ' ' 2>/dev/null <"/proc/$pid/cmdline")
  [[ $c == *voltune-display\ serve\ --wall\ "$wall"\ --node\ "$1"* ]] && alive "$pid" ||
    { fail "$1.pid holds $pid, which is not its daemon (cmdline: '$c')"; return 1; }
}

# The wall: local-2x1's geometry on two free loopback ports.
read -r p1 p2 < <(python3 "$src/tests/support/free_ports.py" 2)
sed "s/5570/$p1/; s/5571/$p2/; s/\"local-2x1\"/\"launch-wall-test\"/" "$src/configs/local-2x1.json" >"$wall"
grep -q "\"event_port\": $p1, \"record_port\": $p2" "$wall" || { echo "FAIL: could not make the wall file"; exit 1; }
cat >"$tmp/A.json" <<'EOF'
{"volume": "ml:64", "transfer_function": "grey", "camera": "orbit:20,15", "params": {"sampleDist": 1},
 "steps": [{"name": "a", "frames": 3}]}
EOF
cat >"$tmp/B.json" <<'EOF'
{"volume": "sphere:48", "transfer_function": "jet", "camera": "orbit:40,10", "params": {"sampleDist": 0.5},
 "steps": [{"name": "b", "frames": 3}]}
EOF
cat >"$tmp/C.json" <<'EOF'
{"volume": "ml:64", "transfer_function": "ct-bone", "camera": "orbit:0,5", "params": {"sampleDist": 1},
 "steps": [{"name": "long", "camera_path": ["orbit:0,5", "orbit:360,5"], "frames": 2000}]}
EOF
cat >"$tmp/E.json" <<'EOF'
{"volume": "jet:64x32x32", "transfer_function": "jet", "camera": "orbit:30,20", "params": {"sampleDist": 0.75},
 "steps": [{"name": "e", "frames": 3}]}
EOF
cat >"$tmp/R.json" <<'EOF'
{"volume": "ml:64", "transfer_function": "ct-bone", "camera": "orbit:25,15", "params": {"sampleDist": 1},
 "budget_ms": 0.001, "refine_at_rest": true,
 "steps": [{"name": "move", "camera_path": ["orbit:15,15", "orbit:25,15"], "frames": 2},
           {"name": "rest", "camera": "orbit:25,15", "capture_reference": "every_frame", "frames": 66}]}
EOF
echo "wall $wall (ports $p1/$p2), run folder $VOLTUNE_WALL_RUN_DIR"

case_start a "start captured with \$(...), double start, status"
t=$SECONDS
( captured=$("$launch" "$wall" start -- "${bound[@]}" 2>&1); echo $? >"$tmp/a.rc"; printf '%s\n' "$captured" >"$tmp/a.out" ) &
capturer=$!
for ((i = 0; i < 900; i++)); do kill -0 $capturer 2>/dev/null || break; sleep 0.1; done
if kill -0 $capturer 2>/dev/null; then
  fail "a captured start has not returned after 90 s (a daemon keeps the caller's stdout open?)"
  kill -KILL $capturer 2>/dev/null
else
  wait $capturer
  sed 's/^/    | /' "$tmp/a.out"
  [ "$(cat "$tmp/a.rc")" = 0 ] || fail "start exited $(cat "$tmp/a.rc")"
  grep -q '^left on 127.0.0.1: up' "$tmp/a.out" && grep -q '^right on 127.0.0.1: up' "$tmp/a.out" ||
    fail "start did not report both nodes up"
  echo "    captured start returned in $((SECONDS - t)) s"
fi
pidfile_ok left; pidfile_ok right
first=$(daemons_of "$wall" | sort | tr '\n' ' ')
[ "$(wc -w <<<"$first")" = 2 ] || fail "expected 2 daemons, found: $first"
lw 90 "$wall" start -- "${bound[@]}"
[ $rc = 0 ] || fail "double start exited $rc"
[ "$(grep -c 'already running' <<<"$out")" = 2 ] || fail "double start should say 'already running' for both"
[ "$(daemons_of "$wall" | sort | tr '\n' ' ')" = "$first" ] || fail "double start changed the daemons: $first -> $(daemons_of "$wall" | tr '\n' ' ')"
lw 30 "$wall" status
[ $rc = 0 ] || fail "status exited $rc"
[ "$(grep -c ': running (pid ' <<<"$out")" = 2 ] || fail "status should list both daemons running"

case_start b "sessions A then B on the same daemons (B's pixels are checked in e, on fresh daemons)"
head_run "$tmp/A.json" "$tmp/D1" && check_records "$tmp/D1" "$tmp/A.json" 3
head_run "$tmp/B.json" "$tmp/D2" && check_records "$tmp/D2" "$tmp/B.json" 3
if head_run "$tmp/R.json" "$tmp/D3"; then
  msg=$(python3 - "$tmp/D3/metrics.jsonl" <<'EOF'
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
passes = [r for r in recs if r["refine_pass"] is not None]
last = [r for r in passes if r["refine_pass"] == 63]
if len(passes) != 2 * 66: print(f"{len(passes)} refinement records, expected {2 * 66}")
elif sorted(r["node"] for r in last) != ["left", "right"]: print(f"no pass 63 on both nodes: {[r['node'] for r in last]}")
elif any(r["psnr"] != "inf" for r in last): print(f"after the last pass PSNR {[r['psnr'] for r in last]}, expected inf")
elif any(r["volume"] != "ml:64" or r["transfer_function"] != "ct-bone" for r in recs): print("records of another scene")
EOF
) || msg="cannot read $tmp/D3/metrics.jsonl"
  [ -z "$msg" ] && echo "    refinement at rest on the kept daemons: 66 passes, the reference after pass 63" || fail "$msg"
fi
[ "$(daemons_of "$wall" | sort | tr '\n' ' ')" = "$first" ] || fail "the daemons did not survive the sessions"

case_start c "a head killed mid-run, then a new session with another scene"
"$head_bin" run --wall "$wall" --script "$tmp/C.json" --out "$tmp/D4" --join-timeout 60 >"$tmp/D4.log" 2>&1 &
killed=$!
helpers+=("$killed")
for ((i = 0; i < 600; i++)); do
  [ "$(wc -l 2>/dev/null <"$tmp/D4/metrics.jsonl" || echo 0)" -ge 6 ] && break
  kill -0 $killed 2>/dev/null || break
  sleep 0.1
done
if kill -0 $killed 2>/dev/null; then
  kill -KILL $killed; wait $killed 2>/dev/null
  echo "    killed the head after $(wc -l 2>/dev/null <"$tmp/D4/metrics.jsonl" || echo 0) records"
else
  fail "the long session ended before it could be killed"
fi
head_run "$tmp/E.json" "$tmp/D5" && check_records "$tmp/D5" "$tmp/E.json" 3
[ "$(daemons_of "$wall" | sort | tr '\n' ' ')" = "$first" ] || fail "the daemons did not survive the killed head"

case_start d "stop"
t=$SECONDS
lw 40 "$wall" stop
echo "    stop took $((SECONDS - t)) s"
[ $rc = 0 ] || fail "stop exited $rc"
[ "$(grep -c ': stopped (pid ' <<<"$out")" = 2 ] || fail "stop should report both daemons stopped"
for p in $first; do alive "$p" && fail "daemon pid $p still alive after stop"; done
left_over=$(daemons_of "$wall")
[ -z "$left_over" ] || fail "voltune-display processes of the wall still running: $left_over"
ls "$VOLTUNE_WALL_RUN_DIR"/*.pid >/dev/null 2>&1 && fail "pid files left: $(ls "$VOLTUNE_WALL_RUN_DIR"/*.pid)"
lw 30 "$wall" status
[ $rc = 1 ] || fail "status after stop should exit 1, not $rc"
[ "$(grep -c ': not running' <<<"$out")" = 2 ] || fail "status after stop should say 'not running' for both"

case_start e "stale pid files: a live unrelated process and a dead pid"
sleep 300 &
sleeper=$!
helpers+=("$sleeper")
true & dead=$!; wait $dead
netns=$(readlink /proc/self/ns/net)
stale() {
  mkdir -p "$VOLTUNE_WALL_RUN_DIR"
  echo "$sleeper $(starttime "$sleeper") $(id -u) $netns" >"$VOLTUNE_WALL_RUN_DIR/left.pid"
  echo "$dead 12345 $(id -u) $netns" >"$VOLTUNE_WALL_RUN_DIR/right.pid"
}
stale
lw 30 "$wall" status
[ $rc = 1 ] || fail "status with stale pid files should exit 1, not $rc"
grep -q "^left on 127.0.0.1: stale pid file .*pid $sleeper: another process" <<<"$out" || fail "status did not call left's pid file stale"
grep -q "^right on 127.0.0.1: stale pid file .*pid $dead: no such process" <<<"$out" || fail "status did not call right's pid file stale"
[ "$(grep -c ': not running' <<<"$out")" = 2 ] || fail "status should say 'not running' for both"
[ -e "$VOLTUNE_WALL_RUN_DIR/left.pid" ] && fail "status left the stale pid file"
alive "$sleeper" || fail "status killed the unrelated process"
stale
lw 30 "$wall" stop
[ $rc = 0 ] || fail "stop with only stale pid files exited $rc"
alive "$sleeper" || fail "stop killed the unrelated process"
stale
lw 90 "$wall" start -- "${bound[@]}"
[ $rc = 0 ] || fail "start over stale pid files exited $rc"
[ "$(grep -c ': up (pid ' <<<"$out")" = 2 ] || fail "start over stale pid files should bring both up"
pidfile_ok left; pidfile_ok right
alive "$sleeper" || fail "start killed the unrelated process"
# The pid file of a live daemon of the node, but with another start time
# (a reused pid): stale, removed, the process is not signalled.
cp "$VOLTUNE_WALL_RUN_DIR/left.pid" "$tmp/left.pid.saved"
read -r lpid _ <"$tmp/left.pid.saved"
echo "$lpid 1 $(id -u) $netns" >"$VOLTUNE_WALL_RUN_DIR/left.pid"
lw 30 "$wall" status
grep -q "^left on 127.0.0.1: stale pid file .*a daemon started later" <<<"$out" || fail "a pid file with another start time was not called stale"
alive "$lpid" || fail "status signalled the process of a stale pid file"
cp "$tmp/left.pid.saved" "$VOLTUNE_WALL_RUN_DIR/left.pid"
current=b
echo "    b: B on these fresh daemons; its wall.png must equal D2's (B after A)"
if head_run "$tmp/B.json" "$tmp/fresh-B" && check_records "$tmp/fresh-B" "$tmp/B.json" 3 &&
   [ -s "$tmp/D2/wall.png" ]; then
  "$display" compare "$tmp/D2/wall.png" "$tmp/fresh-B/wall.png" --json "$tmp/q.json" >/dev/null 2>&1 ||
    fail "compare exited $?"
  psnr=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["psnr"])' "$tmp/q.json" 2>/dev/null)
  echo "    D2/wall.png against B on fresh daemons: psnr $psnr"
  [ "$psnr" = inf ] || fail "D2/wall.png differs from the same script on fresh daemons (psnr $psnr dB, want inf)"
else
  fail "no wall.png of B on fresh daemons, or none in D2, to compare"
fi
current=e
lw 40 "$wall" stop
[ $rc = 0 ] || fail "stop exited $rc"
[ -z "$(daemons_of "$wall")" ] || fail "daemons left after stop: $(daemons_of "$wall")"
stale
lw 30 "$wall" stop
alive "$sleeper" || fail "stop killed the unrelated process"
kill "$sleeper" 2>/dev/null

case_start f "a daemon failing at start (-- --device no-such-device)"
lw 90 "$wall" start -- "${bound[@]}" --device no-such-device
[ $rc != 0 ] || fail "start should exit non-zero when the daemons die at start"
[ "$(grep -c 'exited at start; last lines of' <<<"$out")" = 2 ] || fail "start should report both daemons exited"
grep -q "no Vulkan device matches 'no-such-device'" <<<"$out" || fail "start did not print the log's last lines"
[ -z "$(daemons_of "$wall")" ] || fail "daemons running after a failed start: $(daemons_of "$wall")"
ls "$VOLTUNE_WALL_RUN_DIR"/*.pid >/dev/null 2>&1 && fail "pid files left after a failed start"
lw 30 "$wall" status
[ $rc = 1 ] || fail "status after a failed start should exit 1"

case_start g "node ids and hosts with shell metacharacters"
mkdir -p "$tmp/g"
bad() {  # FILE FIELD VALUE
  python3 - "$wall" "$1" "$2" "$3" <<'EOF'
import json, sys
w = json.load(open(sys.argv[1]))
w["nodes"][0][sys.argv[3]] = sys.argv[4]
json.dump(w, open(sys.argv[2], "w"))
EOF
}
bad "$tmp/g/id.json" id "x';touch\${IFS}PWNED;'"
bad "$tmp/g/id2.json" id 'x$(touch PWNED)'
bad "$tmp/g/host.json" host "127.0.0.1';touch PWNED;'"
bad "$tmp/g/host2.json" host '-oProxyCommand=touch PWNED'
for f in id id2 host host2; do
  actions=(start); [ $f = id ] && actions=(start status stop)
  for action in "${actions[@]}"; do
    (cd "$tmp/g" && exec timeout 30 "$launch" "$f.json" $action >"$tmp/g.out" 2>&1); rc=$?
    out=$(cat "$tmp/g.out")
    [ $rc = 2 ] || fail "$f.json $action: exit $rc, expected 2 ($out)"
    grep -q "nodes\[0\]\.$( [[ $f == id* ]] && echo id || echo host )" <<<"$out" || fail "$f.json $action: the message does not name the field: $out"
  done
  echo "    | $out"
done
for d in "$tmp/g" "$tmp" "$src" "$build" /tmp "$HOME" "$VOLTUNE_WALL_RUN_DIR"; do
  [ -e "$d/PWNED" ] && fail "$d/PWNED was created"
done
[ -z "$(daemons_of "$tmp/g/id.json")$(daemons_of "$tmp/g/host.json")" ] || fail "a daemon was started from a refused wall"

case_start h "remote nodes over (a stand-in) ssh, awkward paths"
odd="$tmp/o'dd \$HOME \"q\" \`x\`"
mkdir -p "$odd/bin"
sed 's/"host": "127.0.0.1"/"host": "display-x"/g' "$wall" >"$odd/wall.json"
cat >"$odd/bin/ssh" <<EOF
#!/bin/sh
# ssh -n -o BatchMode=yes -- HOST COMMAND: the command through a POSIX sh, here
echo "\$@" >>"\$SSH_LOG"
while [ "\$1" != "--" ]; do shift; done
[ "\$2" = display-x ] || { echo "ssh stand-in: unexpected host \$2" >&2; exit 255; }
exec sh -c "\$3" </dev/null
EOF
chmod +x "$odd/bin/ssh"
export SSH_LOG="$tmp/ssh.log"
remote() { PATH="$odd/bin:$PATH" VOLTUNE_WALL_RUN_DIR="$odd/run \$x" lw "$@"; }
# Its head.host is no loopback address and it has no CURVE keys: --insecure.
remote 90 "$odd/wall.json" start -- "${bound[@]}" --insecure --reference-cache "$odd/cache 'c'"
[ $rc = 0 ] || fail "start over ssh exited $rc"
[ "$(grep -c ': up (pid ' <<<"$out")" = 2 ] || fail "start over ssh should bring both up"
[ "$(daemons_of "$odd/wall.json" | wc -l)" = 2 ] || fail "expected 2 daemons of $odd/wall.json"
for p in $(daemons_of "$odd/wall.json"); do
  grep -qxF "$odd/cache 'c'" <<< "$(tr '\0' '\n' <"/proc/$p/cmdline")" || fail "pid $p did not get the serve flag intact"
done
[ -f "$odd/run \$x/left.pid" ] || fail "no pid file in the awkward run folder"
remote 30 "$odd/wall.json" status
[ $rc = 0 ] || fail "status over ssh exited $rc"
remote 40 "$odd/wall.json" stop
[ $rc = 0 ] || fail "stop over ssh exited $rc"
[ -z "$(daemons_of "$odd/wall.json")" ] || fail "daemons left after stop over ssh"
grep -q -- '-- display-x' "$SSH_LOG" || fail "ssh was not used"
for d in "$tmp/g" "$tmp" "$odd" "$src" /tmp "$HOME"; do
  [ -e "$d/PWNED" ] && fail "$d/PWNED was created"
done

case_start i "two network namespaces, one wall file: each launch sees and stops only its own daemons"
if [ "$(id -u)" != 0 ] || ! command -v ip >/dev/null; then
  echo "    skipped: needs root and iproute2 for network namespaces"
else
  for ns in vtlw$$-a vtlw$$-b; do
    ip netns add "$ns" && made_ns+=("$ns") && ip -n "$ns" link set lo up || fail "cannot make namespace $ns"
  done
  ns_wall_name=lw-ns-$$
  nswall="$tmp/$ns_wall_name.json"
  cp "$wall" "$nswall"
  ina() { ip netns exec "vtlw$$-a" "$@"; }
  inb() { ip netns exec "vtlw$$-b" "$@"; }
  shared="$tmp/shared-run"
  # A: its daemons in a folder that B is then also pointed at.
  VOLTUNE_WALL_RUN_DIR=$shared ina timeout 90 "$launch" "$nswall" start -- "${bound[@]}" >"$tmp/i.out" 2>&1
  r=$?; sed 's/^/    | A /' "$tmp/i.out"
  [ $r = 0 ] || fail "start in namespace A exited $r"
  a_pids=$(daemons_of "$nswall" | sort | tr '\n' ' ')
  [ "$(wc -w <<<"$a_pids")" = 2 ] || fail "expected A's 2 daemons, found: $a_pids"
  # B, the same folder: not its daemons; never adopted, never stopped.
  VOLTUNE_WALL_RUN_DIR=$shared inb timeout 30 "$launch" "$nswall" status >"$tmp/i.out" 2>&1
  r=$?; sed 's/^/    | B /' "$tmp/i.out"
  [ $r = 1 ] || fail "status in B over A's run folder exited $r, expected 1"
  [ "$(grep -c 'not running here (.*not ours' "$tmp/i.out")" = 2 ] || fail "status in B did not call A's daemons not ours"
  VOLTUNE_WALL_RUN_DIR=$shared inb timeout 90 "$launch" "$nswall" start -- "${bound[@]}" >"$tmp/i.out" 2>&1
  r=$?; sed 's/^/    | B /' "$tmp/i.out"
  [ $r != 0 ] || fail "start in B over A's run folder exited 0"
  grep -q 'already running' "$tmp/i.out" && fail "start in B adopted A's daemons"
  [ "$(grep -c 'not started: the run folder .* in use by a daemon not ours' "$tmp/i.out")" = 2 ] || fail "start in B did not refuse A's folder"
  VOLTUNE_WALL_RUN_DIR=$shared inb timeout 30 "$launch" "$nswall" stop >"$tmp/i.out" 2>&1
  r=$?; sed 's/^/    | B /' "$tmp/i.out"
  [ $r = 0 ] || fail "stop in B over A's run folder exited $r"
  for p in $a_pids; do alive "$p" || fail "stop in B ended A's daemon $p"; done
  # B, its default folder (its own, for its namespace): its own daemons,
  # a session on them, then a stop that leaves A's running.
  (unset VOLTUNE_WALL_RUN_DIR; inb timeout 90 "$launch" "$nswall" start -- "${bound[@]}") >"$tmp/i.out" 2>&1
  r=$?; sed 's/^/    | B /' "$tmp/i.out"
  [ $r = 0 ] || fail "start in B in its own run folder exited $r"
  grep -q "log $src/out/wall-logs/$ns_wall_name@net[0-9]*/left.log" "$tmp/i.out" ||
    fail "B's default run folder is not out/wall-logs/$ns_wall_name@netINODE"
  all=$(daemons_of "$nswall" | sort | tr '\n' ' ')
  [ "$(wc -w <<<"$all")" = 4 ] || fail "expected 4 daemons (2 per namespace), found: $all"
  inb timeout 120 "$head_bin" run --wall "$nswall" --script "$tmp/A.json" --out "$tmp/DI" --join-timeout 60 >"$tmp/DI.log" 2>&1 ||
    { fail "a session in B exited $?"; tail -n 20 "$tmp/DI.log"; }
  [ -s "$tmp/DI/metrics.jsonl" ] && check_records "$tmp/DI" "$tmp/A.json" 3
  (unset VOLTUNE_WALL_RUN_DIR; inb timeout 40 "$launch" "$nswall" stop) >"$tmp/i.out" 2>&1
  r=$?; sed 's/^/    | B /' "$tmp/i.out"
  [ $r = 0 ] && [ "$(grep -c ': stopped (pid ' "$tmp/i.out")" = 2 ] || fail "stop in B did not stop B's two daemons (exit $r)"
  [ "$(daemons_of "$nswall" | sort | tr '\n' ' ')" = "$a_pids" ] || fail "after B's stop, expected only A's daemons ($a_pids): $(daemons_of "$nswall" | tr '\n' ' ')"
  VOLTUNE_WALL_RUN_DIR=$shared ina timeout 40 "$launch" "$nswall" stop >"$tmp/i.out" 2>&1
  r=$?; sed 's/^/    | A /' "$tmp/i.out"
  [ $r = 0 ] && [ -z "$(daemons_of "$nswall")" ] || fail "stop in A left: $(daemons_of "$nswall")"
fi

echo
left_over=$(ours)
[ -z "$left_over" ] || { current=end; fail "processes of this test still running: $left_over"; }
if [ ${#failed[@]} = 0 ]; then
  echo "launch-wall: all cases passed in $((SECONDS - t0)) s"
  exit 0
fi
echo "launch-wall: failed cases: ${failed[*]} ($((SECONDS - t0)) s)"
exit 1
