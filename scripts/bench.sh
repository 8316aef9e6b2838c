#!/usr/bin/env bash
# The standard performance scenes with every effect and lever on and off:
# `voltune-display bench` per scene (variants interleaved round by round,
# medians of --repeat frames after one warm-up each), the figures as JSON in
# --out; with --write-docs the tables between the bench markers of
# docs/performance.md are rewritten from them (a tracked file: only when asked).
#   scripts/bench.sh [--repeat N] [--quick] [--no-wall] [--write-docs] [--out DIR]
# --quick: 3 frames and the smaller scenes only (a smoke run, not figures).
# Unless --no-wall (or --quick): jet:720x320x320 on configs/local-5x1.json,
# five daemons on this machine, frames per second of the whole wall.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
repeat=5 quick=0 docs=0 wall=1 out="$here/out/bench"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --repeat) repeat="$2"; shift 2 ;;
    --quick) quick=1; repeat=3; wall=0; shift ;;
    --no-wall) wall=0; shift ;;
    --write-docs) docs=1; shift ;;
    --no-docs) docs=0; shift ;;  # the default now; kept for older command lines
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    *) echo "scripts/bench.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "scripts/bench.sh: --repeat must be a whole number >= 1" >&2; exit 2; }
bin="$here/build/display/voltune-display"
[[ -x "$bin" ]] || "$here/scripts/build.sh"
cd "$here"
data="../shared/data"
mkdir -p "$out"

# The frame of issue 8 and the full lever table.
levers="all,paper,no-shading,no-ert,no-ess,no-adaptive,no-ess-grid,no-skip,central,no-opacity-table,preintegrated,pow-shininess,no-counters,split-loop,row-lanes,no-balance,plain"
# Effects the scene drops must cost nothing: with an opaque transfer function
# ESS, backtracking and the grid compile out, so "all" and the variant that
# asks for none of them are the same pipeline.
dropped="all,no-ess+no-adaptive+no-ess-grid,no-shading"

run() {  # name, then bench arguments
  local name="$1"; shift
  echo "== $name" >&2
  "$bin" bench --repeat "$repeat" --json "$out/$name.json" "$@" >"$out/$name.md"
  cat "$out/$name.md" >&2
}

scenes=()
if [[ $quick == 1 ]]; then
  run ml128 --volume ml:128 --width 512 --height 512 --variants "$levers"; scenes+=(ml128)
else
  run ml256 --volume ml:256 --width 1024 --height 1024 --camera orbit:30,20 --sample-dist 0.5 --variants "$levers"
  run jet --volume jet:720x320x320 --width 1024 --height 1024 --camera orbit:30,20 --sample-dist 0.5 \
    --variants "all,paper,no-shading,no-ert,no-ess,no-ess-grid,no-skip,central,no-opacity-table,preintegrated,no-counters,plain"
  scenes+=(ml256 jet)
fi
if [[ -f "$data/headsq/quarter.nhdr" ]]; then
  run headsq --volume "$data/headsq/quarter.nhdr" --tf ct-bone --width 1024 --height 1024 --camera orbit:30,20 \
    --variants "all,paper,no-shading,no-ess,no-ess-grid,no-skip,central,no-opacity-table,preintegrated,plain"
  scenes+=(headsq)
else
  echo "scripts/bench.sh: $data/headsq/quarter.nhdr not found: headsq skipped" >&2
fi
run opaque --volume ml:128 --tf opaque --width 512 --height 512 --variants "$dropped"; scenes+=(opaque)

wall_args=()
if [[ $wall == 1 ]]; then
  echo "== wall: jet on local-5x1" >&2
  head="$here/build/head/voltune-head"
  cfg="$here/configs/local-5x1.json"
  "$here/scripts/launch-wall.sh" "$cfg" start -- --headless >&2
  trap '"$here/scripts/launch-wall.sh" "$cfg" stop >&2 || true' EXIT
  "$head" run --wall "$cfg" --script "$here/configs/bench-jet-wall.json" --out "$out/wall" --quit-nodes >&2
  wall_args=(--wall "$out/wall/summary.json")
fi

if [[ $docs == 1 ]]; then
  /usr/bin/python3 "$here/scripts/bench_tables.py" --doc "$here/docs/performance.md" --repeat "$repeat" "${wall_args[@]}" \
    $(for s in "${scenes[@]}"; do echo "$out/$s.json"; done)
  echo "docs/performance.md: tables rewritten from $out" >&2
else
  echo "scripts/bench.sh: figures in $out (pass --write-docs to put the tables into docs/performance.md)" >&2
fi
