#!/usr/bin/env bash
# Starts, stops or lists the display daemons of a wall: one
# `voltune-display serve --wall WALL --node ID` per node, on the node's host
# (locally when the host is this machine or a loopback address, otherwise
# over ssh, with the same checkout path on the remote machine), with one log
# per node under out/wall-logs/<wall>/.
#
#   scripts/launch-wall.sh WALL.json [start|stop|status] [-- extra serve flags]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage() { echo "usage: $0 WALL.json [start|stop|status] [-- extra voltune-display serve flags]" >&2; exit 2; }
[ $# -ge 1 ] || usage
case "$1" in -h|--help) sed -n 2,8p "$0"; exit 0 ;; -*) usage ;; esac
[ -f "$1" ] || { echo "launch-wall: no wall file '$1'" >&2; exit 2; }
wall=$(realpath "$1"); shift
action=${1:-start}; [ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
extra=("$@")
[ -f "$wall" ] || { echo "launch-wall: no wall file '$wall'" >&2; exit 2; }
case "$action" in start|stop|status) ;; *) usage ;; esac

build_dir=${VOLTUNE_BUILD_DIR:-$root/build}
display="$build_dir/display/voltune-display"
name=$(basename "$wall" .json)
logs="$root/out/wall-logs/$name"
mkdir -p "$logs"

# "id host" per node, read with the interpreter every Debian has.
nodes=$(python3 -c '
import json, sys
w = json.load(open(sys.argv[1]))
for n in w["nodes"]:
    print(n["id"], n["host"])
' "$wall") || { echo "launch-wall: cannot read nodes from $wall" >&2; exit 2; }

is_local() {
  case "$1" in
    localhost|127.*|::1|"$(hostname)"|"$(hostname -f 2>/dev/null || true)") return 0 ;;
  esac
  hostname -I 2>/dev/null | tr ' ' '\n' | grep -qx "$1"
}

run_on() {  # host command...
  local host=$1; shift
  if is_local "$host"; then bash -c "$*"; else ssh -o BatchMode=yes "$host" "$*"; fi
}

rc=0
while read -r id host; do
  pidfile="$logs/$id.pid"
  log="$logs/$id.log"
  case "$action" in
    start)
      if run_on "$host" "[ -f '$pidfile' ] && kill -0 \$(cat '$pidfile') 2>/dev/null"; then
        echo "$id: already running on $host (pid $(run_on "$host" "cat '$pidfile'"))"
        continue
      fi
      run_on "$host" "cd '$root' && XDG_RUNTIME_DIR=\${XDG_RUNTIME_DIR:-/tmp} nohup '$display' serve --wall '$wall' --node '$id' ${extra[*]:-} >>'$log' 2>&1 </dev/null & echo \$! >'$pidfile'"
      echo "$id: started on $host (pid $(run_on "$host" "cat '$pidfile'"), log $log)"
      ;;
    stop)
      if run_on "$host" "[ -f '$pidfile' ] && kill \$(cat '$pidfile') 2>/dev/null"; then
        run_on "$host" "for i in \$(seq 50); do kill -0 \$(cat '$pidfile') 2>/dev/null || break; sleep 0.1; done; kill -9 \$(cat '$pidfile') 2>/dev/null; rm -f '$pidfile'" || true
        echo "$id: stopped on $host"
      else
        echo "$id: not running on $host"
        run_on "$host" "rm -f '$pidfile'" || true
      fi
      ;;
    status)
      if run_on "$host" "[ -f '$pidfile' ] && kill -0 \$(cat '$pidfile') 2>/dev/null"; then
        echo "$id: running on $host (pid $(run_on "$host" "cat '$pidfile'"))"
      else
        echo "$id: not running on $host"
        rc=1
      fi
      ;;
  esac
done <<<"$nodes"
exit $rc
