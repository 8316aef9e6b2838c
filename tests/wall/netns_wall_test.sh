#!/usr/bin/env bash
# Multi-host test (issue 12): the head and two display daemons each in a
# network namespace of their own, joined by veth pairs to a bridge in the
# head's namespace (10.213.0.0/24, addresses inside the namespaces only), with
# CURVE keys from `voltune-head keygen`. The same session on a loopback wall
# of the same geometry (127.0.0.1 inside one more namespace of this test, so
# its ports collide with nothing) must give the same wall image, pixel for
# pixel; both runs exit 0 with every record; the node namespaces route only
# the bridge subnet and their veth counters grow by at least the tile images.
# Traffic goes only between namespaces this test made (and their lo).
# Exit 77 (skipped) where namespaces or veth pairs cannot be made.
# VOLTUNE_KEEP_TEST_DIR=1 keeps the logs, walls and sessions.
#   netns_wall_test.sh VOLTUNE_HEAD VOLTUNE_DISPLAY
set -uo pipefail
head_bin=$(realpath "$1")
display_bin=$(realpath "$2")

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*" >&2; failed=1; }

[ "$(id -u)" = 0 ] || skip "needs root for network namespaces (running as uid $(id -u))"
command -v ip >/dev/null || skip "no 'ip' command (iproute2)"

tag=vtnetns$$
ns_head=$tag-head
ns_nodes=("$tag-n0" "$tag-n1")
ns_lo=$tag-lo
made_ns=()
pids=()
work=$(mktemp -d "${TMPDIR:-/tmp}/voltune-netns.XXXXXX")
failed=0

# shellcheck disable=SC2317  # called from the EXIT trap
cleanup() {
  local p ns
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for ns in "${made_ns[@]}"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$p" 2>/dev/null; done
  done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  for ns in "${made_ns[@]}"; do ip netns del "$ns" 2>/dev/null; done
  if [ -n "${VOLTUNE_KEEP_TEST_DIR:-}" ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP

# Namespaces left by an earlier run that was killed (SIGKILL skips the trap):
# vtnetnsPID-* whose PID is gone.
for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E '^vtnetns[0-9]+-(head|n0|n1|lo)$'); do
  owner=${ns#vtnetns}
  owner=${owner%%-*}
  kill -0 "$owner" 2>/dev/null && continue
  for p in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$p" 2>/dev/null; done
  ip netns del "$ns" 2>/dev/null && echo "removed stale namespace $ns"
done

mkns() {
  local err
  err=$(ip netns add "$1" 2>&1) || skip "cannot make a network namespace ('ip netns add $1': $err)"
  made_ns+=("$1")
  ip -n "$1" link set lo up || skip "cannot bring lo up in namespace $1"
}

# --- topology: bridge vtbr in the head namespace, one veth pair per node ---
subnet=10.213.0
head_addr=$subnet.1
node_addr=("$subnet.11" "$subnet.12")
mkns "$ns_head"
err=$(ip -n "$ns_head" link add vtprobe type veth peer name vtprobe1 2>&1) \
  || skip "cannot make a veth pair ('ip link add type veth': $err)"
ip -n "$ns_head" link del vtprobe
err=$(ip -n "$ns_head" link add vtbr type bridge 2>&1) || skip "cannot make a bridge: $err"
ip -n "$ns_head" addr add "$head_addr/24" dev vtbr
ip -n "$ns_head" link set vtbr up
for i in 0 1; do
  ns=${ns_nodes[$i]}
  mkns "$ns"
  # Made inside the head namespace, the node's end moved straight into its own.
  err=$(ip -n "$ns_head" link add vth$i type veth peer name eth0 netns "$ns" 2>&1) \
    || skip "cannot make a veth pair into $ns: $err"
  ip -n "$ns_head" link set vth$i master vtbr
  ip -n "$ns_head" link set vth$i up
  ip -n "$ns" addr add "${node_addr[$i]}/24" dev eth0
  ip -n "$ns" link set eth0 up
done
mkns "$ns_lo"
for i in 0 1; do
  grep -q " dev eth0 " <<< "$(ip -n "${ns_nodes[$i]}" route get "$head_addr" 2>/dev/null)" \
    || { echo "FAIL: ${ns_nodes[$i]} has no route to $head_addr over its veth"; exit 1; }
done

# --- the walls and the session ---
# make_wall NAME HEAD_ADDR NODE0_ADDR NODE1_ADDR OUT: local-2x1's geometry.
make_wall() {
  cat >"$5" <<EOF
{
  "name": "$1",
  "wall": {"width": 380, "height": 200},
  "head": {"host": "$2", "bind": "$2", "event_port": 5580, "record_port": 5581},
  "timeouts": {"node_lost_ms": 20000, "heartbeat_ms": 250},
  "nodes": [
    {"id": "left", "host": "$3", "bind": "$3", "tile": [0, 0, 200, 200], "blend": {"left": 0, "right": 20, "top": 0, "bottom": 0}},
    {"id": "right", "host": "$4", "bind": "$4", "tile": [180, 0, 200, 200], "blend": {"left": 20, "right": 0, "top": 0, "bottom": 0}}
  ]
}
EOF
}
make_wall netns-2x1 "$head_addr" "${node_addr[0]}" "${node_addr[1]}" "$work/netns.json"
make_wall netns-loopback-2x1 127.0.0.1 127.0.0.1 127.0.0.1 "$work/loopback.json"
cat >"$work/session.json" <<'EOF'
{"volume": "ml:64", "transfer_function": "ml", "camera": "orbit:20,15,0.5",
 "params": {"sampleDist": 1, "imageFactor": 1}, "preview_width": 190,
 "steps": [{"name": "side", "camera": "orbit:0,5,0.5", "capture_reference": true, "frames": 2},
           {"name": "fly", "camera_path": ["orbit:0,5,0.5", "orbit:40,20,0.5"], "frames": 3}]}
EOF
frames=5
nodes=2

# run_wall NAME WALL HEAD_NS NODE0_NS NODE1_NS [FLAGS...]: the daemons and a
# head session, each in its namespace; output in $work/NAME, exit codes checked.
run_wall() {
  local name=$1 wall=$2 hns=$3 n0=$4 n1=$5
  shift 5
  local out=$work/$name i ns pid head_rc rc
  mkdir -p "$out/xdg"
  chmod 700 "$out/xdg"
  local dpids=()
  for i in 0 1; do
    [ $i = 0 ] && ns=$n0 || ns=$n1
    XDG_RUNTIME_DIR=$out/xdg ip netns exec "$ns" timeout 90 "$display_bin" serve --wall "$wall" --node $i \
      --headless --reference-cache none --exit-with $$ "$@" >"$out/node$i.log" 2>&1 &
    pid=$!
    pids+=("$pid")
    dpids+=("$pid")
  done
  XDG_RUNTIME_DIR=$out/xdg ip netns exec "$hns" timeout 90 "$head_bin" run --wall "$wall" \
    --script "$work/session.json" --out "$out/session" --join-timeout 60 --quit-nodes "$@" \
    >"$out/head.log" 2>&1 &
  pid=$!
  pids+=("$pid")
  wait "$pid"  # in the background, so that a signal runs the trap at once
  head_rc=$?
  [ "$head_rc" = 0 ] || { fail "$name: head exited $head_rc"; cat "$out/head.log"; }
  for i in 0 1; do
    wait "${dpids[$i]}"
    rc=$?
    [ "$rc" = 0 ] || { fail "$name: daemon $i exited $rc"; cat "$out/node$i.log"; }
  done
  check_session "$name" "$out/session"
}

# check_session NAME DIR: every record of every node, a summary, a wall image.
check_session() {
  local name=$1 dir=$2 n
  [ -s "$dir/wall.png" ] || fail "$name: no wall.png"
  [ -s "$dir/summary.json" ] || fail "$name: no summary.json"
  n=$(wc -l <"$dir/metrics.jsonl" 2>/dev/null || echo 0)
  [ "$n" = $((frames * nodes)) ] || fail "$name: $n records in metrics.jsonl, expected $((frames * nodes))"
  /usr/bin/python3 - "$dir" $frames $nodes <<'EOF' || fail "$name: summary or records incomplete"
import json, sys
d, frames, nodes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
recs = [json.loads(l) for l in open(d + "/metrics.jsonl")]
seen = {(r["node"], r["frame_id"]) for r in recs}
assert len(seen) == frames * nodes, f"{len(seen)} distinct (node, frame) records"
assert {r["node"] for r in recs} == {"left", "right"}, "records name both nodes"
s = json.load(open(d + "/summary.json"))
assert s["all_nodes_joined"] is True, "not every node joined"
assert s["frames"] == frames, f'summary: {s["frames"]} frames'
assert s["records_missing"] == 0, f'summary: {s["records_missing"]} records missing'
assert sorted(n["id"] for n in s["nodes"]) == ["left", "right"], "summary: nodes"
for n in s["nodes"]:
    assert n["last_frame_done"] == frames and n["times_lost"] == 0 and n["rejected"]["rejected"] == 0, \
        f'summary: node {n["id"]}: {n}'
psnr = [st["quality"]["psnr"] for st in s["steps"] if st.get("quality")]
assert psnr and all(isinstance(p, (int, float)) and p > 10 for p in psnr), f"summary: quality {psnr}"
EOF
}

# rx+tx bytes of the node's end of its veth pair.
veth_bytes() {
  local ns=$1
  echo $(( $(ip netns exec "$ns" cat /sys/class/net/eth0/statistics/rx_bytes) \
         + $(ip netns exec "$ns" cat /sys/class/net/eth0/statistics/tx_bytes) ))
}

# --- cases: one function each ---
case_loopback() {
  run_wall loopback "$work/loopback.json" "$ns_lo" "$ns_lo" "$ns_lo"
}

case_netns_curve() {
  local i before=() after ns
  "$head_bin" keygen --wall "$work/netns.json" --dir "$work/keys" --out "$work/netns-secure.json" \
    >"$work/keygen.log" 2>&1 || { fail "keygen exited $?"; cat "$work/keygen.log"; return; }
  grep -q '"curve"' "$work/netns-secure.json" || { fail "keygen wrote no curve keys"; return; }
  for i in 0 1; do
    ns=${ns_nodes[$i]}
    # Nothing but the bridge subnet: traffic to the head can only cross the veth.
    routes=$(ip -n "$ns" route show)
    if [ -n "$routes" ] && grep -qv "^$subnet.0/24 " <<< "$routes"; then
      fail "$ns has routes beyond $subnet.0/24: $(ip -n "$ns" route show | tr '\n' ';')"
    fi
    before[i]=$(veth_bytes "$ns")
  done
  run_wall netns-curve "$work/netns-secure.json" "$ns_head" "${ns_nodes[0]}" "${ns_nodes[1]}"
  for i in 0 1; do
    after=$(veth_bytes "${ns_nodes[$i]}")
    # Tile images, records and events: far more than handshakes and heartbeats.
    [ $((after - before[i])) -gt 40000 ] \
      || fail "${ns_nodes[$i]}: only $((after - before[i])) bytes crossed its veth"
    echo "netns-curve: ${ns_nodes[$i]} veth carried $((after - before[i])) bytes"
  done
  compare_walls netns-curve
}

# compare_walls NAME: NAME's wall.png must equal the loopback run's.
compare_walls() {
  local a=$work/$1/session/wall.png b=$work/loopback/session/wall.png
  { [ -s "$a" ] && [ -s "$b" ]; } || { fail "$1: no wall images to compare"; return; }
  "$display_bin" compare "$a" "$b" --json "$work/$1-compare.json" >"$work/$1-compare.log" 2>&1 \
    || { fail "$1: compare exited $?"; cat "$work/$1-compare.log"; return; }
  /usr/bin/python3 -c "import json,sys; sys.exit(0 if json.load(open('$work/$1-compare.json'))['psnr'] == 'inf' else 1)" \
    || { fail "$1: wall.png differs from the loopback run's"; cat "$work/$1-compare.log"; return; }
  echo "$1: wall.png equals the loopback run's (PSNR inf)"
}

# Without keys: refused by the head and the daemons (exit 2, naming the
# address), then run as the user asked with --insecure.
case_netns_insecure() {
  local out rc
  out=$(ip netns exec "$ns_head" "$head_bin" run --wall "$work/netns.json" --script "$work/session.json" \
        --out "$work/refused" 2>&1); rc=$?
  [ $rc = 2 ] || fail "netns-insecure: the head ran a wall beyond loopback without keys (exit $rc)"
  grep -q "beyond loopback" <<<"$out" || fail "netns-insecure: head message: $out"
  out=$(ip netns exec "${ns_nodes[0]}" "$display_bin" serve --wall "$work/netns.json" --node 0 2>&1); rc=$?
  [ $rc = 2 ] || fail "netns-insecure: a daemon served a wall beyond loopback without keys (exit $rc)"
  run_wall netns-insecure "$work/netns.json" "$ns_head" "${ns_nodes[0]}" "${ns_nodes[1]}" --insecure
  compare_walls netns-insecure
}

start=$SECONDS
case_loopback
case_netns_curve
case_netns_insecure
echo "netns wall test: $((SECONDS - start)) s"
[ $failed = 0 ] && echo "PASS: multi-host (netns) wall" || echo "FAIL: multi-host (netns) wall"
exit $failed
