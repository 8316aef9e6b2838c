#!/usr/bin/env bash
# A wall whose record port lies in the kernel's local port range (issue 22):
# in a network namespace of this test whose net.ipv4.ip_local_port_range is a
# few ports around the record port, a daemon's records socket that connects
# while no head listens can be given that very port as its source and be
# connected to itself. In 10 such namespaces, two daemons started by
# scripts/launch-wall.sh are kept across two `voltune-head run` sessions
# with pauses between them (when nothing listens); each of the 20 sessions
# must have both nodes within its 5 s --join-timeout and every record.
# Traffic stays on the namespaces' loopback.
# Exit 77 (skipped) where a namespace cannot be made.
#   port_range_join_test.sh VOLTUNE_HEAD BUILD_DIR SOURCE_DIR
set -uo pipefail
head_bin=$(realpath "$1")
build=$(realpath "$2")
src=$(realpath "$3")
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root for a network namespace (uid $(id -u))"
command -v ip >/dev/null || skip "no 'ip' command (iproute2)"

work=$(mktemp -d "${TMPDIR:-/tmp}/voltune-port-range.XXXXXX")
export VOLTUNE_BUILD_DIR=$build VOLTUNE_WALL_START_TIMEOUT=60
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
ns=""
drop_ns() {
  local p
  [ -n "$ns" ] || return 0
  for p in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$p" 2>/dev/null; done
  ip netns del "$ns" 2>/dev/null
  ns=""
}
cleanup() { drop_ns; rm -rf "$work"; }
trap cleanup EXIT
trap 'exit 130' INT TERM HUP
in_ns() { ip netns exec "$ns" "$@"; }

# Inside a namespace nothing else uses ports: the events port below the
# range, the record port inside it with a few neighbours. A socket bound to
# port 0 before it connects (the daemons name their source address) is given
# the ports of the parity opposite to the range's start first (measured on
# Linux 6.x): the range starts one below the record port. A connection to
# itself leaves its port in TIME_WAIT for a minute, where no later bind(0)
# gets it: each pair of sessions has a namespace of its own.
event_port=40100 record_port=40103
sed "s/5570/$event_port/; s/5571/$record_port/" "$src/configs/local-2x1.json" >"$work/wall.json"
cat >"$work/s.json" <<'EOF'
{"volume": "sphere:32", "transfer_function": "grey", "camera": "orbit:20,15", "params": {"sampleDist": 1},
 "steps": [{"name": "a", "frames": 2}]}
EOF

failed=0
fail() { echo "FAIL: $*"; failed=1; }
slowest=0 bad_rounds=0 self=0 round=0
for pair in $(seq 1 10); do
  ns=vtpr$$-$pair
  err=$(ip netns add "$ns" 2>&1) || { ns=""; skip "cannot make a network namespace: $err"; }
  in_ns ip link set lo up || skip "cannot bring up lo in $ns"
  in_ns sysctl -qw net.ipv4.ip_local_port_range="$((record_port - 1)) $((record_port + 4))" ||
    skip "cannot set net.ipv4.ip_local_port_range in $ns"
  run="$work/run$pair"
  VOLTUNE_WALL_RUN_DIR=$run in_ns "$src/scripts/launch-wall.sh" "$work/wall.json" start -- --exit-with $$ \
    --reference-cache none >"$work/start$pair.log" 2>&1 || { fail "launch-wall start exited $?"; cat "$work/start$pair.log"; }
  # The wall file's ports lie in the range: the daemon says so at start.
  grep -q "local port range" "$run/left.log" || fail "no warning about the local port range in $run/left.log"
  for session in 1 2; do  # daemons kept across sessions, nothing listening between them
    round=$((round + 1))
    sleep 1
    start=$(date +%s.%N)
    in_ns timeout 60 "$head_bin" run --wall "$work/wall.json" --script "$work/s.json" --out "$work/r$round" \
      --join-timeout 5 >"$work/r$round.log" 2>&1
    rc=$?
    took=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$start" "$(date +%s.%N)")
    slowest=$(python3 -c "import sys; print(max(float(sys.argv[1]), float(sys.argv[2])))" "$slowest" "$took")
    records=$(wc -l <"$work/r$round/metrics.jsonl" 2>/dev/null || echo 0)
    if [ $rc != 0 ] || [ "$records" != 4 ]; then
      bad_rounds=$((bad_rounds + 1))
      fail "session $round (pair $pair, session $session): exit $rc, $records of 4 records"
      tail -n 15 "$work/r$round.log" | sed 's/^/    /'
      for f in "$run/"*.log; do echo "    --- $f"; grep -E "records|itself|joined" "$f" | tail -n 8 | sed 's/^/    /'; done
    fi
  done
  VOLTUNE_WALL_RUN_DIR=$run in_ns "$src/scripts/launch-wall.sh" "$work/wall.json" stop >/dev/null || fail "launch-wall stop exited $?"
  self=$((self + $(cat "$run/"*.log | grep -c "connected to itself")))
  drop_ns
done
echo "port range: $((20 - bad_rounds)) of 20 sessions had both nodes and every record (slowest session ${slowest} s," \
  "--join-timeout 5); the daemons' logs name $self records connections to themselves"
[ "$self" -ge 1 ] || fail "no daemon's records socket connected to itself: the test did not exercise the fault"
[ $failed = 0 ] && echo "PASS: port-range join" && exit 0
exit 1
