#!/usr/bin/env bash
# ctest gui.daemon-exit (issue 22): `voltune-head gui --demo` whose daemons
# end. a) one daemon killed (SIGKILL) mid-run: the scripted GUI run ends
# within seconds with exit 1 (not at its --timeout), its stderr names the node,
# the signal and the log's last lines; no daemon is left. b) daemons that
# exit at start (a device no machine has): exit 1 long before --join-timeout,
# naming the exit code and the log line that says why.
# Usage: daemon_exit_test.sh HEAD DISPLAY SRC
set -uo pipefail
head_bin=$1
display_bin=$2
src=$3

. "$src/tests/gui/gui_test_setup.sh"
gui_test_setup gui.daemon-exit "$src"
failed=0
fail() { echo "gui.daemon-exit: FAIL: $*" >&2; failed=1; }
echo '[{"frame": 0, "params": {"sampleDist": 1.0, "imageFactor": 2}}]' >"$work/script.json"
daemons() {  # pids of voltune-display processes of this test's folder
  local p
  for p in /proc/[0-9]*; do
    grep -q "voltune-display serve .*$work" <<< "$(tr '\0' ' ' 2>/dev/null <"$p/cmdline")" && echo "${p#/proc/}"
  done
  return 0
}
gui() {  # OUT_DIR DISPLAY_BINARY: the scripted GUI in the background, $gui_pid
  VOLTUNE_DISPLAY="$2" timeout 200 xvfb-run -a -s "-screen 0 1600x900x24" \
    "$head_bin" gui --demo --wall "$work/wall.json" --volume sphere:48 --size 800x480 \
    --script "$work/script.json" --frames 100000 --out "$1" --join-timeout 90 --timeout 180 \
    2>"$1.err" >"$1.out" &
  gui_pid=$!
}

echo "== a: a daemon killed mid-run"
mkdir -p "$work/a"
gui "$work/a" "$display_bin"
for _ in $(seq 900); do
  [ "$(cat "$work/a/logs/"*.log 2>/dev/null | grep -c 'joined head session')" -ge 5 ] && break
  kill -0 $gui_pid 2>/dev/null || break
  sleep 0.1
done
victim=""
for p in $(daemons); do
  grep -qx centre <<< "$(tr '\0' '\n' <"/proc/$p/cmdline")" && victim=$p
done
if [ -z "$victim" ]; then
  fail "a: no daemon of node 'centre' running (did the GUI start?)"
  cat "$work/a.err" >&2
else
  sleep 1  # a few wall frames
  kill -KILL "$victim"
  t0=$(date +%s.%N)
  wait $gui_pid; rc=$?
  took=$(python3 -c "import sys,time; print(round(time.time() - float(sys.argv[1]), 1))" "$t0")
  echo "   the GUI exited $rc, $took s after the kill"
  sed 's/^/   | /' "$work/a.err" | grep -v "^   | \[voltune-head\]" | head -20
  [ $rc = 1 ] || fail "a: exit $rc, expected 1"
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 20 else 1)" "$took" || fail "a: took $took s"
  grep -q "display daemon 'centre' (pid $victim) killed by signal 9" "$work/a.err" || fail "a: stderr does not name the daemon and signal"
  grep -q "last lines of .*centre.log" "$work/a.err" || fail "a: no log tail"
  grep -q "ended during the scripted run" "$work/a.err" || fail "a: no word of ending the scripted run"
fi
sleep 1
[ -z "$(daemons)" ] || fail "a: daemons left running: $(daemons)"

echo "== b: daemons that exit at start"
cat >"$work/bad-display" <<EOF
#!/bin/sh
exec "$display_bin" "\$@" --device no-such-device
EOF
chmod +x "$work/bad-display"
mkdir -p "$work/b"
t0=$(date +%s)
gui "$work/b" "$work/bad-display"
wait $gui_pid; rc=$?
took=$(( $(date +%s) - t0 ))
echo "   the GUI exited $rc after $took s"
sed 's/^/   | /' "$work/b.err" | head -12
[ $rc = 1 ] || fail "b: exit $rc, expected 1"
[ $took -lt 60 ] || fail "b: took $took s (the join timeout is 90 s)"
grep -q "display daemon '.*' (pid [0-9]*) exited with code [1-9]" "$work/b.err" || fail "b: no daemon's exit code named"
grep -q "no Vulkan device matches 'no-such-device'" "$work/b.err" || fail "b: the log line saying why is not shown"
[ -z "$(daemons)" ] || fail "b: daemons left running: $(daemons)"

[ $failed = 0 ] && echo "gui.daemon-exit: ok"
exit $failed
