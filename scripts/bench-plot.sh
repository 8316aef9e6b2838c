#!/usr/bin/env bash
# The plot's cost at scale (issue 16.2), medians of RUNS runs, figures printed:
#   1. the model alone: voltune-pcp-bench (100 nodes x 20 frames lines; density at 1e5 rows)
#   2. the GUI under Xvfb on lavapipe at 1280x720 (--stats): a synthetic 100-node wall
#      (100 x 20 x 12 axes), then 1e5 rows in density mode.
# Usage: scripts/bench-plot.sh [BUILD_DIR] [RUNS]   (default build, 3)
set -euo pipefail
build=${1:-build}
runs=${2:-3}
head_bin="$build/head/voltune-head"
pcp_bench="$build/head/pcp/voltune-pcp-bench"
for f in "$head_bin" "$pcp_bench"; do [ -x "$f" ] || { echo "bench-plot: $f is missing (build first)" >&2; exit 2; }; done
command -v xvfb-run >/dev/null || { echo "bench-plot: xvfb-run is missing" >&2; exit 2; }
work=$(mktemp -d /tmp/voltune-bench-plot.XXXXXX)
trap 'rm -rf "$work"' EXIT
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$work}
echo "bench-plot: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $runs runs each"

echo "== model: voltune-pcp-bench 100 20 (lines), then density at 1e5 rows"
"$pcp_bench" 100 20 2000 | sed -n '1,4p'
"$pcp_bench" density 100000 100 20

gui_run() {  # NAME ARGS...: one GUI run's stats JSON at $work/NAME-N.json
  local name=$1; shift
  for i in $(seq 1 "$runs"); do
    timeout 300 xvfb-run -a -s "-screen 0 1600x900x24" "$head_bin" gui --size 1280x720 "$@" \
      --out "$work/out" --bookmarks "$work/bm.json" --stats "$work/$name-$i.json" --timeout 280 >/dev/null 2>&1 ||
      { echo "bench-plot: the GUI run $name $i failed" >&2; exit 1; }
  done
}
gui_run wall100 --synthetic 100 --frames 40
gui_run wall100-lines --synthetic 100 --frames 40 --density off
gui_run rows1e5 --synthetic 100 --synthetic-rows 100000 --frames 60

/usr/bin/python3 - "$work" "$runs" <<'PY'
import json, statistics, sys
work, runs = sys.argv[1], int(sys.argv[2])
def fig(name, group, key, stat):
    vals = [json.load(open(f"{work}/{name}-{i}.json"))[group][key][stat] for i in range(1, runs + 1)]
    return statistics.median(vals), vals
print("== GUI, 1280x720, lavapipe under Xvfb (median over runs of each run's figure; the runs in brackets)")
for name, what in [("wall100", "100 nodes x 20 frames x 12 axes, density (auto)"),
                   ("wall100-lines", "100 nodes x 20 frames x 12 axes, lines (--density off)"),
                   ("rows1e5", "1e5 rows, density")]:
    s = json.load(open(f"{work}/{name}-1.json"))
    print(f"{what}: {s['plot_scale']['rows']} rows, density {s['plot_scale']['density']}")
    for key, label in [("head_ms", "head ms per GUI frame"), ("plot_ms", "  of which plot ms"),
                       ("render_ms", "render + present ms"), ("frame_interval_ms", "frame interval ms")]:
        for stat in ("median", "p99"):
            m, vals = fig(name, "full_plot_frames", key, stat)
            print(f"  {label:24s} {stat:6s} {m:9.3f}   [{', '.join(f'{v:.3f}' for v in vals)}]")
    print(f"  last refresh (plot + layer) ms: {s['plot_scale'].get('last_refresh_ms', 0):.1f}, "
          f"density binning ms: {s['plot_scale']['density_bin_ms_last']:.2f}, outliers: "
          f"{[o['node'] for o in s['plot_scale'].get('outliers', [])]}")
PY
