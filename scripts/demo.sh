#!/usr/bin/env bash
# The README's demo command: installs dependencies, builds, and runs the
# default scene on the local five-projector wall (configs/local-5x1.json):
# five display daemons on this machine, the head driving
# configs/demo-session.json (the jet), records and the assembled wall written
# to out/demo/. With a display the head opens its GUI; without one (CI, ssh)
# it runs the session headless.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/install-deps.sh"
build_log=$(mktemp)
"$root/scripts/build.sh" > "$build_log" 2>&1 || { tail -40 "$build_log" >&2; echo "demo: the build failed (above)" >&2; exit 1; }
rm -f "$build_log"
build_dir=${VOLTUNE_BUILD_DIR:-$root/build}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
cd "$root"
"$build_dir/head/voltune-head" --demo --demo-out "$root/out/demo" "$@"
echo "demo: wrote $root/out/demo/ (wall.png, metrics.jsonl, summary.json, logs/)"
