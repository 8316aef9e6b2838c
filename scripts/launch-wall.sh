#!/usr/bin/env bash
# Starts, stops or lists the display daemons of a wall: one
# `voltune-display serve --wall WALL --node ID` per node, on the node's host
# (locally when the host is this machine or a loopback address, otherwise
# over ssh, with the same checkout path on the remote machine).
#
#   scripts/launch-wall.sh WALL.json [start|stop|status] [-- extra serve flags]
#
# start   starts every node's daemon that is not running yet (detached: its own
#         session, stdin from /dev/null, stdout and stderr into its log), then
#         waits until each logs "[voltune-display ID] tile ..." (at most
#         VOLTUNE_WALL_START_TIMEOUT seconds, default 10). A daemon that exits
#         meanwhile has its log's last lines printed; exit code 1.
# stop    SIGTERM to every node's daemon, up to VOLTUNE_WALL_STOP_TIMEOUT seconds
#         (default 10) for it to exit, then SIGKILL; exit code 1 if a daemon
#         could not be stopped.
# status  exit code 0 when every node's daemon runs, else 1.
# A daemon is this launch's only through its run folder's pid file
# ("PID STARTTIME UID NETNS"): while /proc/PID/cmdline is that node's
# `voltune-display serve --wall WALL --node ID`, with that start time, and the
# process is this user's and in this network namespace. Nothing else is ever
# adopted or signalled: a stale pid file (dead pid, or a pid now used by
# another process) is reported and removed; one naming another user's or
# namespace's daemon is reported and left alone (start refuses that folder).
# Bad input (wall file, node id, host) exits 2.
#
# Environment:
#   VOLTUNE_WALL_RUN_DIR  folder of the pid files and logs (ID.pid, ID.log), on
#                         every node's host; default out/wall-logs/<wall file name>/
#                         in the checkout, with "@uidN" appended for a user who does
#                         not own the checkout and "@netINODE" inside a network
#                         namespace other than pid 1's
#   VOLTUNE_BUILD_DIR     build folder holding display/voltune-display (default build/)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage() { echo "usage: $0 WALL.json [start|stop|status] [-- extra voltune-display serve flags]" >&2; exit 2; }
die() { echo "launch-wall: $*" >&2; exit 2; }
[ $# -ge 1 ] || usage
case "$1" in -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;; -*) usage ;; esac
[ -f "$1" ] || die "no wall file '$1'"
wall_arg=$1
wall=$(realpath "$1"); shift
action=${1:-start}; [ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
extra=("$@")
case "$action" in start|stop|status) ;; *) usage ;; esac
start_timeout=${VOLTUNE_WALL_START_TIMEOUT:-10}
stop_timeout=${VOLTUNE_WALL_STOP_TIMEOUT:-10}
[[ $start_timeout =~ ^[0-9]+$ ]] || die "VOLTUNE_WALL_START_TIMEOUT '$start_timeout' is not a whole number of seconds"
[[ $stop_timeout =~ ^[0-9]+$ ]] || die "VOLTUNE_WALL_STOP_TIMEOUT '$stop_timeout' is not a whole number of seconds"

build_dir=$(realpath -m "${VOLTUNE_BUILD_DIR:-$root/build}")
display="$build_dir/display/voltune-display"
name=$(basename "$wall" .json)
# The default run folder is this user's and network namespace's own: another
# user of the checkout, or a launch inside another namespace, gets another.
default_run="$root/out/wall-logs/$name"
[ "$(id -u)" = "$(stat -c %u "$root")" ] || default_run+="@uid$(id -u)"
netns=$(readlink /proc/self/ns/net 2>/dev/null || true)
if [ -n "$netns" ] && [ "$netns" != "$(readlink /proc/1/ns/net 2>/dev/null || true)" ]; then
  netns=${netns#net:[}; default_run+="@net${netns%]}"
fi
run_dir=$(realpath -m "${VOLTUNE_WALL_RUN_DIR:-$default_run}")

# Node ids are what the binaries accept (1..64 of A-Z a-z 0-9 . _ -, not
# "all"); hosts are DNS names, IP addresses or ssh aliases, optionally user@.
id_re='^[A-Za-z0-9._-]{1,64}$'
host_re='^([A-Za-z0-9_][A-Za-z0-9._-]{0,63}@)?[A-Za-z0-9_:][A-Za-z0-9._:-]{0,252}$'

# "id host" per node, read with the interpreter every Debian has.
nodes=$(python3 - "$wall" "$id_re" "$host_re" <<'EOF'
import json, re, sys
path, id_re, host_re = sys.argv[1], sys.argv[2], sys.argv[3]
def fail(msg):
    print(f"launch-wall: {path}: {msg}", file=sys.stderr)
    sys.exit(2)
try:
    with open(path, encoding="utf-8") as f:
        w = json.load(f)
except (OSError, ValueError) as e:
    fail(f"cannot read JSON: {e}")
nodes = w.get("nodes") if isinstance(w, dict) else None
if not isinstance(nodes, list) or not nodes:
    fail("nodes: expected a non-empty list")
seen = set()
for i, n in enumerate(nodes):
    if not isinstance(n, dict):
        fail(f"nodes[{i}]: expected an object")
    nid, host = n.get("id"), n.get("host")
    if not isinstance(nid, str) or not re.fullmatch(id_re[1:-1], nid, re.ASCII) or nid == "all":
        fail(f"nodes[{i}].id: {nid!r} is not a node id (1..64 of A-Z a-z 0-9 . _ -, not 'all')")
    if nid in seen:
        fail(f"nodes[{i}].id: {nid!r} is not unique")
    seen.add(nid)
    if not isinstance(host, str) or not re.fullmatch(host_re[1:-1], host, re.ASCII):
        fail(f"nodes[{i}].host: {host!r} is not a host name or address ([user@]host of A-Z a-z 0-9 . _ : -)")
    print(nid, host)
EOF
) || exit 2

# What runs on a node's host, with its arguments as argv (never pasted into
# the script text): locally `bash -c "$node_ops" launch-wall OP ARGS...`, over
# ssh the same with every word quoted for the remote shell.
read -r -d '' node_ops <<'OPS' || true
set -u
alive() {  # PID: exists and is not a zombie (no fork: /proc is scanned with it)
  local k v rest
  while read -r k v rest; do
    [ "$k" = State: ] || continue
    [ "$v" != Z ] && [ "$v" != X ]; return
  done 2>/dev/null < "/proc/$1/status"
  return 1
}
is_daemon() {  # PID WALL ID: PID is `voltune-display serve ... --wall WALL ... --node ID ...`
  local pid=$1 wall=$2 id=$3 i w=0 n=0 args=()
  [[ $pid =~ ^[1-9][0-9]{0,9}$ ]] || return 1
  mapfile -d '' args 2>/dev/null < "/proc/$pid/cmdline" || return 1
  [ ${#args[@]} -ge 6 ] && [ "${args[0]##*/}" = voltune-display ] && [ "${args[1]}" = serve ] || return 1
  alive "$pid" || return 1
  for ((i = 2; i + 1 < ${#args[@]}; i++)); do
    [ "${args[i]}" = --wall ] && [ "${args[i+1]}" = "$wall" ] && w=1
    [ "${args[i]}" = --node ] && [ "${args[i+1]}" = "$id" ] && n=1
  done
  [ $w = 1 ] && [ $n = 1 ]
}
# A process's identity beyond its pid (pids are reused, and /proc shows other
# users' and other network namespaces' processes): "STARTTIME UID NETNS".
identity() {  # PID
  local stat rest f uid="" k v netns
  read -r stat 2>/dev/null < "/proc/$1/stat" || return 1
  rest=${stat##*) }
  read -r -a f <<<"$rest"
  while read -r k v _; do [ "$k" = Uid: ] && uid=$v && break; done 2>/dev/null < "/proc/$1/status"
  netns=$(readlink "/proc/$1/ns/net" 2>/dev/null) || netns=unreadable
  [ -n "${f[19]:-}" ] && [ -n "$uid" ] || return 1
  echo "${f[19]} $uid $netns"
}
me=$(identity $$)
my_uid=${me#* }; my_uid=${my_uid%% *}
my_netns=${me##* }
describe() {  # PID: what that pid is now
  if ! alive "$1"; then echo "no such process"; return; fi
  local c; c=$(tr '\0' ' ' 2>/dev/null < "/proc/$1/cmdline" | cut -c1-80)
  echo "another process: ${c:-?}"
}
# Sets `daemons` to the pid of this node's daemon started from this run
# folder: the pid file's ("PID STARTTIME UID NETNS") while that process is
# this node's daemon with the same start time, and this user's and network
# namespace's. No other process is ever adopted. A pid file of a dead or
# reused pid is removed; one naming a live daemon of another user or
# namespace is left alone and reported (`foreign` set).
find_daemons() {  # LABEL PIDFILE WALL ID
  local label=$1 pidfile=$2 wall=$3 id=$4 line pid start uid netns now
  daemons=() foreign=""
  [ -f "$pidfile" ] || return 0
  line=$(head -c 256 "$pidfile" 2>/dev/null | head -n 1)
  read -r pid start uid netns _ <<<"$line"
  if ! [[ ${pid:-} =~ ^[1-9][0-9]{0,9}$ && ${start:-} =~ ^[0-9]+$ && ${uid:-} =~ ^[0-9]+$ && -n ${netns:-} ]]; then
    echo "$label: unreadable pid file $pidfile ('${line:0:60}'); removed, nothing signalled"
    rm -f "$pidfile"; return 0
  fi
  now=$(identity "$pid") || now=""
  if ! is_daemon "$pid" "$wall" "$id"; then
    echo "$label: stale pid file $pidfile (pid $pid: $(describe "$pid")); removed, nothing signalled"
    rm -f "$pidfile"; return 0
  fi
  if [ "${now%% *}" != "$start" ]; then
    echo "$label: stale pid file $pidfile (pid $pid: a daemon started later than the one of that file); removed, nothing signalled"
    rm -f "$pidfile"; return 0
  fi
  if [ "$now" != "$start $my_uid $my_netns" ]; then
    foreign="pid $pid, of uid ${now#* }"
    foreign="${foreign% *} in network namespace ${now##* } (this is uid $my_uid in $my_netns)"
    return 0
  fi
  daemons+=("$pid")
}
write_pidfile() {  # PIDFILE PID
  local who; who=$(identity "$2") || return 1
  echo "$2 $who" >"$1.tmp" && mv -f "$1.tmp" "$1"
}
marker() { printf -- '--- launch-wall: start of %s' "$1"; }
op=$1; shift
case "$op" in
  status)  # LABEL RUN WALL ID
    label=$1 run=$2 wall=$3 id=$4
    find_daemons "$label" "$run/$id.pid" "$wall" "$id"
    if [ -n "$foreign" ]; then echo "$label: not running here ($run/$id.pid names a daemon not ours: $foreign; left alone)"; exit 1; fi
    if [ ${#daemons[@]} = 0 ]; then echo "$label: not running"; exit 1; fi
    echo "$label: running (pid ${daemons[*]})"
    ;;
  start)  # LABEL RUN WALL ID ROOT DISPLAY [serve flags...]; exit 3: already running
    label=$1 run=$2 wall=$3 id=$4 root=$5 bin=$6; shift 6
    pidfile="$run/$id.pid" log="$run/$id.log"
    find_daemons "$label" "$pidfile" "$wall" "$id"
    if [ -n "$foreign" ]; then
      echo "$label: not started: the run folder $run is in use by a daemon not ours ($foreign); nothing signalled (give this wall its own VOLTUNE_WALL_RUN_DIR)"
      exit 1
    fi
    if [ ${#daemons[@]} != 0 ]; then echo "$label: already running (pid ${daemons[*]})"; exit 3; fi
    [ -x "$bin" ] || { echo "$label: no executable $bin (build first)"; exit 1; }
    mkdir -p "$run" && cd "$root" || exit 1
    printf '%s at %s\n' "$(marker "$id")" "$(date '+%F %T')" >>"$log" || exit 1
    export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
    # Not a process group leader (no job control here), so setsid execs
    # without forking: $! is the daemon itself.
    if command -v setsid >/dev/null; then
      setsid nohup "$bin" serve --wall "$wall" --node "$id" --token-file "$run/$id.token" "$@" </dev/null >>"$log" 2>&1 &
    else
      nohup "$bin" serve --wall "$wall" --node "$id" --token-file "$run/$id.token" "$@" </dev/null >>"$log" 2>&1 &
    fi
    pid=$!
    write_pidfile "$pidfile" "$pid" || { echo "$label: cannot write $pidfile (or pid $pid exited at once; log $log)"; exit 1; }
    echo "$label: started (pid $pid, log $log)"
    ;;
  check)  # LABEL RUN WALL ID: 0 up, 10 still starting, 1 exited (log's last lines printed)
    label=$1 run=$2 wall=$3 id=$4
    pidfile="$run/$id.pid" log="$run/$id.log"
    read -r pid start _ 2>/dev/null <"$pidfile"
    since=$(awk -v m="$(marker "$id")" 'index($0, m) == 1 { s = "" } { s = s $0 "\n" } END { printf "%s", s }' "$log" 2>/dev/null)
    if [[ ${pid:-} =~ ^[1-9][0-9]{0,9}$ ]] && [ "$(identity "$pid")" = "${start:-} $my_uid $my_netns" ] &&
       is_daemon "$pid" "$wall" "$id"; then
      if awk -v p="[voltune-display $id] tile " 'index($0, p) == 1 { f = 1 } END { exit !f }' <<<"$since"; then
        echo "$label: up (pid $pid)"; exit 0
      fi
      exit 10
    fi
    echo "$label: exited at start; last lines of $log:"
    tail -n 15 <<<"$since" | sed 's/^/    /'
    rm -f "$pidfile"
    exit 1
    ;;
  stop)  # LABEL RUN WALL ID TIMEOUT_S
    label=$1 run=$2 wall=$3 id=$4 timeout=$5
    pidfile="$run/$id.pid"
    find_daemons "$label" "$pidfile" "$wall" "$id"
    if [ -n "$foreign" ]; then echo "$label: not running here ($pidfile names a daemon not ours: $foreign; left alone)"; exit 0; fi
    if [ ${#daemons[@]} = 0 ]; then echo "$label: not running"; rm -f "$pidfile"; exit 0; fi
    ours=$(identity "${daemons[0]}")
    left() { remaining=(); is_daemon "${daemons[0]}" "$wall" "$id" && [ "$(identity "${daemons[0]}")" = "$ours" ] && remaining+=("${daemons[0]}"); return 0; }
    kill -TERM "${daemons[@]}" 2>/dev/null
    how=SIGTERM
    for ((i = 0; i < timeout * 10; i++)); do left; [ ${#remaining[@]} = 0 ] && break; sleep 0.1; done
    left
    if [ ${#remaining[@]} != 0 ]; then
      how="SIGKILL after ${timeout} s"
      kill -KILL "${remaining[@]}" 2>/dev/null
      for ((i = 0; i < 50; i++)); do left; [ ${#remaining[@]} = 0 ] && break; sleep 0.1; done
    fi
    if [ ${#remaining[@]} != 0 ]; then echo "$label: could not stop pid ${remaining[*]}"; exit 1; fi
    rm -f "$pidfile"
    echo "$label: stopped (pid ${daemons[*]}, $how)"
    ;;
  *) echo "launch-wall: unknown node operation '$op'" >&2; exit 2 ;;
esac
OPS

local_names=()
is_local() {
  case "$1" in localhost|127.*|::1) return 0 ;; *@*) return 1 ;; esac
  if [ ${#local_names[@]} = 0 ]; then
    local_names=("$(hostname)" "$(hostname -f 2>/dev/null || true)")
    read -r -a addrs <<<"$(hostname -I 2>/dev/null || true)"
    local_names+=("${addrs[@]}")
  fi
  local n
  for n in "${local_names[@]}"; do [ -n "$n" ] && [ "$n" = "$1" ] && return 0; done
  return 1
}
shq() { printf "'%s'" "${1//\'/\'\\\'\'}"; }  # one word for any POSIX shell
on_node() {  # HOST OP ARGS...: runs node_ops there
  local host=$1; shift
  if is_local "$host"; then
    bash -c "$node_ops" launch-wall "$@"
  else
    local cmd="bash -c $(shq "$node_ops") launch-wall" a
    for a in "$@"; do cmd+=" $(shq "$a")"; done
    ssh -n -o BatchMode=yes -- "$host" "$cmd"
  fi
}

ids=() hosts=()
while read -r id host; do
  # Checked again here, right before use.
  [[ $id =~ $id_re && $id != all ]] || die "$wall: node id '$id' refused"
  [[ $host =~ $host_re ]] || die "$wall: host '$host' of node '$id' refused"
  ids+=("$id") hosts+=("$host")
done <<<"$nodes"

rc=0
case "$action" in
  status)
    for i in "${!ids[@]}"; do
      on_node "${hosts[i]}" status "${ids[i]} on ${hosts[i]}" "$run_dir" "$wall" "${ids[i]}" || rc=1
    done
    ;;
  stop)  # all nodes at once (a daemon may take seconds to exit), reported in order
    tmp=$(mktemp -d "${TMPDIR:-/tmp}/launch-wall.XXXXXX")
    trap 'rm -rf "$tmp"' EXIT
    pids=()
    for i in "${!ids[@]}"; do
      on_node "${hosts[i]}" stop "${ids[i]} on ${hosts[i]}" "$run_dir" "$wall" "${ids[i]}" "$stop_timeout" \
        >"$tmp/$i" 2>&1 &
      pids+=($!)
    done
    for i in "${!ids[@]}"; do
      wait "${pids[i]}" || rc=1
      cat "$tmp/$i"
    done
    ;;
  start)
    mkdir -p "$run_dir"
    started=()
    for i in "${!ids[@]}"; do
      r=0
      on_node "${hosts[i]}" start "${ids[i]} on ${hosts[i]}" "$run_dir" "$wall" "${ids[i]}" "$root" "$display" \
        ${extra[@]+"${extra[@]}"} || r=$?
      case $r in 0) started+=("$i") ;; 3) ;; *) rc=1 ;; esac
    done
    deadline=$((SECONDS + start_timeout))
    while [ ${#started[@]} != 0 ]; do
      pending=()
      for i in "${started[@]}"; do
        r=0
        on_node "${hosts[i]}" check "${ids[i]} on ${hosts[i]}" "$run_dir" "$wall" "${ids[i]}" || r=$?
        case $r in 0) ;; 10) pending+=("$i") ;; *) rc=1 ;; esac
      done
      started=(${pending[@]+"${pending[@]}"})
      [ ${#started[@]} = 0 ] && break
      if [ $SECONDS -ge $deadline ]; then
        for i in "${started[@]}"; do
          echo "${ids[i]} on ${hosts[i]}: still starting after ${start_timeout} s (log $run_dir/${ids[i]}.log)"
        done
        break
      fi
      sleep 0.2
    done
    [ $rc = 0 ] || echo "launch-wall: not every daemon started (any still running: $0 $wall_arg status; stop)" >&2
    ;;
esac
exit $rc
