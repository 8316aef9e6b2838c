#!/usr/bin/env bash
# The figures of README.md and docs/gui.md, made again on this machine:
#   docs/images/jet.png  the README's first render (the jet stand-in, 720x320x320)
#   docs/images/gui.png  `voltune-head gui --demo` on the local five-node wall
#                        after configs/gui-figure-script.json's settings
# (under xvfb-run where there is no display). Each caption in the docs names
# this script; the date is the commit's.
#   scripts/doc_figures.sh [OUT_DIR]     # default docs/images
# Env: VOLTUNE_BUILD_DIR (build/), FIGURE_JET (jet:720x320x320),
# FIGURE_FRAMES (22: wall frames before the screenshot).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${VOLTUNE_BUILD_DIR:-$root/build}
out=${1:-docs/images}
jet=${FIGURE_JET:-jet:720x320x320}
frames=${FIGURE_FRAMES:-22}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
[ -x "$build/head/voltune-head" ] && [ -x "$build/display/voltune-display" ] ||
  { echo "doc_figures: build first (scripts/build.sh)" >&2; exit 2; }
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$build/display/voltune-display" render --volume "$jet" --camera orbit:30,20 --width 1024 --height 1024 \
  --sample-dist 0.5 --out "$out/jet.png" --metrics "$work/jet.json"
echo "doc_figures: wrote $out/jet.png"

display_run=()
[ -n "${DISPLAY:-}" ] || display_run=(xvfb-run -a -s "-screen 0 1600x900x24")
VOLTUNE_DISPLAY="$build/display/voltune-display" "${display_run[@]}" "$build/head/voltune-head" gui --demo \
  --volume jet:360x160x160 --size 1280x720 --script configs/gui-figure-script.json --frames "$frames" \
  --screenshot "$out/gui.png" --out "$work/gui" --bookmarks "$work/bookmarks.json" --join-timeout 120 --timeout 280
rm -f "$out/gui.png.json"
echo "doc_figures: wrote $out/gui.png"
