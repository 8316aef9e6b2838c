#!/usr/bin/env bash
# ctest arch.head-binary: the head program does not link the display
# program's ray caster (docs/architecture.md, "The shared GPU core").
#   1. voltune-head's link closure (every library it links, all the way down,
#      as CMake computed it at configure time) holds none of display/'s
#      libraries, and does hold the shared core;
#   2. the built voltune-head defines none of the functions libvoltune_display.a
#      defines (its strong global symbols: the ray caster, occupancy grid,
#      gradients, variants, reference cache, GPU clock, utilisation sampler);
#   3. and, by name, no voltune::RayCaster and no daemon; the GUI renderer and
#      the shared swapchain are there, so a stripped binary cannot pass.
# Usage: check_head_binary.sh VOLTUNE_HEAD LIBVOLTUNE_DISPLAY.a LINK_CLOSURE
#        (LINK_CLOSURE: target names separated by commas)
set -euo pipefail
bin=$1
display_lib=$2
closure=$3
fail() { echo "arch.head-binary: FAIL: $*" >&2; status=1; }
status=0
if ! command -v nm >/dev/null 2>&1; then
  echo "arch.head-binary: FAIL: nm (binutils) is missing" >&2
  exit 1
fi

# 1. The link closure.
IFS=, read -r -a links <<<"$closure"
has_link() { local l; for l in "${links[@]}"; do [ "$l" = "$1" ] && return 0; done; return 1; }
for absent in voltune_display voltune_daemon voltune_shaders; do
  if has_link "$absent"; then fail "voltune-head links $absent (its link closure: $closure)"; fi
done
for present in voltune_gpu voltune_gpu_window voltune_common; do
  if ! has_link "$present"; then fail "voltune-head's link closure lacks $present: $closure"; fi
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
nm -C "$bin" >"$work/head.txt"
nm --defined-only --format=posix "$bin" | awk '{print $1}' | sort -u >"$work/head.defined"
nm --defined-only -g --format=posix "$display_lib" 2>/dev/null | awk 'NF >= 2 && $2 ~ /^[TDBR]$/ {print $1}' |
  sort -u >"$work/display.defined"

# 3 (first: is there anything to read?).
for present in 'voltune::gui::GuiRenderer::render' 'voltune::vk::Swapchain::Swapchain'; do
  if ! grep -qF "$present" "$work/head.txt"; then
    echo "arch.head-binary: FAIL: $bin has no symbol '$present' (stripped, or not the head?)" >&2
    exit 1
  fi
done
if [ "$(wc -l <"$work/display.defined")" -lt 10 ]; then
  echo "arch.head-binary: FAIL: $display_lib defines almost nothing: not the ray caster's library?" >&2
  exit 1
fi

# 2. Nothing the display library defines.
comm -12 "$work/display.defined" "$work/head.defined" >"$work/shared"
if [ -s "$work/shared" ]; then
  fail "$bin defines $(wc -l <"$work/shared") function(s) of $display_lib, e.g.:"
  head -5 "$work/shared" | c++filt >&2
fi

# 3. By name.
for absent in 'voltune::RayCaster' 'voltune::DisplayDaemon' 'voltune::ReferenceCache' 'voltune::choose_variant'; do
  if grep -qF "$absent" "$work/head.txt"; then
    fail "$bin holds '$absent' of display/, e.g.:"
    grep -F "$absent" "$work/head.txt" | head -3 >&2
  fi
done

if [ $status -eq 0 ]; then
  echo "arch.head-binary: voltune-head links no library of display/ and holds none of the" \
       "$(wc -l <"$work/display.defined") functions libvoltune_display.a defines"
fi
exit $status
