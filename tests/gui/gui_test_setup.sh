# Sourced by the GUI end-to-end tests: gui_test_setup NAME SRC checks the
# tools they need, makes $work (kept with its logs when the test fails) and
# writes $work/wall.json: the shipped local five-node wall on ports nobody
# else holds (tests run in parallel).
gui_test_setup() {
  local name=$1 src=$2
  if ! command -v xvfb-run >/dev/null 2>&1; then
    echo "$name: FAIL: xvfb-run is missing (scripts/install-deps.sh installs xvfb and xauth)" >&2
    exit 1
  fi
  if ! /usr/bin/python3 -c "import numpy" 2>/dev/null; then
    echo "$name: FAIL: /usr/bin/python3 with numpy is missing (scripts/install-deps.sh installs python3-numpy)" >&2
    exit 1
  fi
  export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
  work=$(mktemp -d "/tmp/voltune-$name.XXXXXX")
  gui_test_name=$name
  trap gui_test_cleanup EXIT
  /usr/bin/python3 - "$src/configs/local-5x1.json" "$work/wall.json" $(python3 "$src/tests/support/free_ports.py" 2) <<'PY'
import json, sys
wall = json.load(open(sys.argv[1]))
ports = [int(sys.argv[3]), int(sys.argv[4])]  # outside the local port range (tests/support/free_ports.py)
wall["head"]["event_port"], wall["head"]["record_port"] = ports
json.dump(wall, open(sys.argv[2], "w"), indent=1)
PY
}

gui_test_cleanup() {
  local rc=$?
  if [ $rc -eq 0 ]; then rm -rf "$work"; else echo "$gui_test_name: kept $work (logs in $work/out/logs)" >&2; fi
}

# gui_test_demo HEAD DISPLAY FRAMES: `voltune-head gui --demo` of jet:180x80x80
# on $work/wall.json under Xvfb, driven by $work/script.json for FRAMES wall
# frames, writing $work/out (stats, bookmarks, logs) and $work/gui.err.
gui_test_demo() {
  local head_bin=$1 display_bin=$2 frames=$3
  VOLTUNE_DISPLAY="$display_bin" timeout 250 xvfb-run -a -s "-screen 0 1600x900x24" \
    "$head_bin" gui --demo --wall "$work/wall.json" --volume jet:180x80x80 --size 1280x720 \
    --script "$work/script.json" --frames "$frames" --out "$work/out" \
    --bookmarks "$work/out/bookmarks.json" --stats "$work/out/stats.json" --validate \
    --join-timeout 90 --timeout 240 2> >(tee "$work/gui.err" >&2)
}
