#!/usr/bin/env bash
# Two display daemons presenting in windows (X server: Xvfb) under a head
# batch session: every frame presented, no validation message, clean exits.
# Usage: windowed_wall_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
command -v xvfb-run >/dev/null || { echo "FAIL: xvfb-run missing (scripts/install-deps.sh installs xvfb)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$tmp}
cat >"$tmp/run.sh" <<INNER
set -u
"$build/display/voltune-display" serve --wall "$src/configs/local-2x1.json" --node 0 --windowed --validate --reference-cache none --exit-with $$ >"$tmp/n0.log" 2>&1 &
p0=\$!
"$build/display/voltune-display" serve --wall "$src/configs/local-2x1.json" --node 1 --windowed --validate --reference-cache none --exit-with $$ >"$tmp/n1.log" 2>&1 &
p1=\$!
"$build/head/voltune-head" run --wall "$src/configs/local-2x1.json" --script "$src/configs/demo-session.json" --out "$tmp/out" --quit-nodes >"$tmp/head.log" 2>&1
head_rc=\$?
wait \$p0; r0=\$?
wait \$p1; r1=\$?
echo "\$head_rc \$r0 \$r1" >"$tmp/rc"
INNER
timeout 240 xvfb-run -a -s "-screen 0 800x600x24" bash "$tmp/run.sh"
read -r head_rc r0 r1 <"$tmp/rc"
frames=$(python3 -c "import json; print(sum(s['frames'] for s in json.load(open('$src/configs/demo-session.json'))['steps']))")
fail=0
[ "$head_rc" = 0 ] || { echo "FAIL: head exited $head_rc"; cat "$tmp/head.log"; fail=1; }
for n in 0 1; do
  log="$tmp/n$n.log"
  rc_var="r$n"
  [ "${!rc_var}" = 0 ] || { echo "FAIL: daemon $n exited ${!rc_var}"; fail=1; }
  if grep -q "vulkan validation" "$log"; then echo "FAIL: validation messages from daemon $n"; fail=1; fi
  grep -q "presented $frames frames" "$log" || { echo "FAIL: daemon $n did not present $frames frames"; fail=1; }
  [ $fail = 0 ] || cat "$log"
done
[ $fail = 0 ] && echo "windowed wall: $frames frames presented by both daemons"
exit $fail
