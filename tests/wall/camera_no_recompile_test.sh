#!/usr/bin/env bash
# Flying compiles nothing: two `voltune-head run --local` sessions on a 2-node
# wall share one Mesa shader cache; the first renders a fixed view (every
# pipeline it needs is compiled and cached), the second flies through cameras
# the first never saw. lavapipe compiles a shader variant per set of inlined
# uniform-buffer values; with the camera in the uniform buffer every new
# camera position was a compile (shaders/raycast_interface.glsl). The second
# session must add nothing to the cache.
#   camera_no_recompile_test.sh VOLTUNE_HEAD VOLTUNE_DISPLAY SOURCE_DIR
set -euo pipefail
head_bin=$1
export VOLTUNE_DISPLAY=$2
src=$3
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
work=$(mktemp -d "${TMPDIR:-/tmp}/voltune-no-recompile.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[[ -z "${MESA_SHADER_CACHE_DISABLE:-}" && -z "${MESA_DISK_CACHE_DISABLE:-}" ]] ||
  fail "the Mesa shader cache is disabled in this environment: this test observes compiles through it"
export MESA_SHADER_CACHE_DIR="$work/cache"

# local-2x1 on ports of its own, so this test runs beside the other wall tests.
read -r ev rec < <(python3 "$src/tests/support/free_ports.py" 2)
sed "s/5570/$ev/; s/5571/$rec/; s/\"local-2x1\"/\"no-recompile-2x1\"/" "$src/configs/local-2x1.json" >"$work/wall.json"
session() {  # name, steps (JSON)
  cat >"$work/$1.json" <<JSON
{"volume": "jet:64x32x32", "transfer_function": "jet", "camera": "orbit:30,20",
 "params": {"sampleDist": 0.5, "imageFactor": 1}, "steps": $2}
JSON
  "$head_bin" run --wall "$work/wall.json" --script "$work/$1.json" --out "$work/$1" --local >"$work/$1.log" 2>&1 ||
    { cat "$work/$1.log"; fail "session $1 exited $?"; }
}
entries() { find "$work/cache" -type f 2>/dev/null | wc -l; }

session fixed '[{"name": "fixed", "frames": 3}]'
after_fixed=$(entries)
[[ $after_fixed -gt 0 ]] || fail "the first session left no shader-cache entries: compiles cannot be observed"
session fly '[{"name": "fly", "camera_path": ["orbit:41,23", "orbit:97,38"], "frames": 6}]'
after_fly=$(entries)
echo "shader-cache entries: $after_fixed after the fixed view, $after_fly after flying through 6 new cameras"
[[ $after_fly -eq $after_fixed ]] || fail "flying compiled $((after_fly - after_fixed)) shader variants"
grep -q "records missing: 0" "$work/fly.log" || fail "the fly session lost records: $(tail -5 "$work/fly.log")"
echo "camera-no-recompile: ok"
