#!/usr/bin/env bash
# The study of docs/study.md in one command: what accuracy costs in time on
# the local five-projector wall (configs/local-5x1.json, five display daemons
# on this machine), for the jet (configs/views-jet.json) and a real CT scan
# (configs/views-headsq.json):
#   1. a full sweep of sampleDist x imageFactor (x toggles for the scan) on
#      every view: tables, Pareto fronts, the multiplicative-speedup check;
#   2. the frame budget, scaled to this machine: the slowest reference / SPEEDUP
#      (the paper's 20 fps asked for a 20x speedup of a ~1 fps reference);
#   3. the grid's best setting for that budget (from the sweep) and the tuner's
#      choice (a fresh search), jointly over both views and view by view;
#   4. figures into docs/images/study_*.png, numbers into out/study/results.{md,json}.
# Runs ~20-30 min on a 2-core lavapipe machine. Resumable: a sweep picks up
# its metrics.jsonl (delete out/study to start over).
#
#   scripts/study.sh                     # everything
#   STUDY_SCENES=headsq scripts/study.sh # one scene
# Environment: VOLTUNE_BUILD_DIR (default build/), STUDY_OUT (out/study),
# STUDY_SPEEDUP (20), STUDY_FIGURES (docs/images; "none" to skip), and for a
# quick look at the same study: STUDY_SD_GRID (0.5,0.75,1,1.5,2,3,4),
# STUDY_F_GRID (1,1.5,2,2.5,3,4), STUDY_TOGGLES (the scan's: ert,shading).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${VOLTUNE_BUILD_DIR:-$root/build}
out=${STUDY_OUT:-$root/out/study}
speedup=${STUDY_SPEEDUP:-20}
figures=${STUDY_FIGURES:-$root/docs/images}
scenes=${STUDY_SCENES:-jet headsq}
head_bin="$build/head/voltune-head"
export VOLTUNE_DISPLAY="$build/display/voltune-display"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
py=/usr/bin/python3
[ -x "$head_bin" ] && [ -x "$VOLTUNE_DISPLAY" ] || { echo "study: build first (cmake --build $build)" >&2; exit 2; }
$py -c 'import matplotlib, numpy' || { echo "study: needs /usr/bin/python3 with numpy and matplotlib" >&2; exit 2; }
mkdir -p "$out"

# The local 5x1 wall with ports of its own (a demo or the tests may hold
# 5560/5561) and a silence limit above the longest reference frame (the
# jet's reference takes 5-20 s per frame here; heartbeats pause while a
# daemon renders a frame).
$py - configs/local-5x1.json "$out/wall-5x1.json" <<'PYEOF'
import json, os, sys
src, dst = sys.argv[1], sys.argv[2]
wall = json.load(open(src))
wall["name"] = "local-5x1-study"
wall["head"]["event_port"], wall["head"]["record_port"] = 5586, 5587
wall["timeouts"]["node_lost_ms"] = 180000
# The copy lives elsewhere: its data folders stay the ones the shipped file names.
base = os.path.dirname(os.path.abspath(src))
wall["data_dirs"] = [os.path.normpath(os.path.join(base, d)) for d in wall.get("data_dirs", [])]
json.dump(wall, open(dst, "w"), indent=1)
PYEOF
wall="$out/wall-5x1.json"

sd_grid=${STUDY_SD_GRID:-0.5,0.75,1,1.5,2,3,4}
f_grid=${STUDY_F_GRID:-1,1.5,2,2.5,3,4}
scan_toggles=${STUDY_TOGGLES-ert,shading}
log() { echo "[study $(date +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)] $*" | tee -a "$out/study.log"; }

for scene in $scenes; do
  views="configs/views-$scene.json"
  toggles=""
  [ "$scene" = headsq ] && [ -n "$scan_toggles" ] && toggles="--toggle $scan_toggles"
  sweep_dir="$out/$scene-sweep"
  log "$scene: sweep $sd_grid x $f_grid $toggles"
  start=$(date +%s)
  # shellcheck disable=SC2086
  "$head_bin" sweep --wall "$wall" --views "$views" --sample-dist "$sd_grid" --image-factor "$f_grid" $toggles \
    --out "$sweep_dir" --local --no-plots > "$out/$scene-sweep.log"
  # Wall-clock seconds of the runs that rendered something (a resumed sweep adds up).
  if ! grep -q '"frames_rendered": 0,' "$sweep_dir/sweep.json"; then
    echo $(( $(cat "$sweep_dir/seconds" 2>/dev/null || echo 0) + $(date +%s) - start )) > "$sweep_dir/seconds"
  fi
  budget=$($py - "$sweep_dir/sweep.json" "$speedup" <<'EOF'
import json, math, sys
d = json.load(open(sys.argv[1]))
lacking = [v["name"] for v in d["views"] if "reference_time_ms" not in v]
if lacking:
    sys.exit(f"study: {sys.argv[1]} has no reference time for view(s) {', '.join(lacking)}: "
             "the sweep measured no reference frames there (see its log)")
t = max(v["reference_time_ms"] for v in d["views"]) / float(sys.argv[2])
print(float(f"{t:.2g}"))  # two significant digits
EOF
)
  echo "$budget" > "$out/$scene-budget"
  log "$scene: budget $budget ms (slowest reference / $speedup); the grid's best for it"
  # Resumes with everything there: renders nothing, adds the budget's best setting.
  # shellcheck disable=SC2086
  "$head_bin" sweep --wall "$wall" --views "$views" --sample-dist "$sd_grid" --image-factor "$f_grid" $toggles \
    --out "$sweep_dir" --budget-ms "$budget" --no-plots > "$out/$scene-grid-best.log"
  if [ "$figures" != none ]; then
    $py scripts/plot_sweep.py "$sweep_dir" --out-dir "$figures" --prefix "study_${scene}_" --budget-ms "$budget"
  fi
  names=$($py -c "import json; print(' '.join(v['name'] for v in json.load(open('$views'))['views']))")
  for target in all $names; do
    view_args=()
    [ "$target" != all ] && view_args=(--view "$target")
    if [ -s "$out/$scene-tune-$target/tune.json" ]; then
      log "$scene: tune for $target: done before ($out/$scene-tune-$target/tune.json)"
      continue
    fi
    log "$scene: tune for $target within $budget ms"
    start=$(date +%s)
    set +e
    # shellcheck disable=SC2086
    "$head_bin" tune --wall "$wall" --views "$views" --budget-ms "$budget" --sample-dist "$sd_grid" \
      --image-factor "$f_grid" $toggles "${view_args[@]}" --out "$out/$scene-tune-$target" --local \
      > "$out/$scene-tune-$target.log"
    rc=$?
    set -e
    [ $rc -eq 0 ] || [ $rc -eq 3 ] || { echo "study: tune failed ($rc), see $out/$scene-tune-$target.log" >&2; exit 1; }
    echo $(( $(date +%s) - start )) > "$out/$scene-tune-$target/seconds"
  done
  # The same searches replayed on the sweep's own records: the tuner and the
  # grid judged on identical measurements (no drift between two runs).
  for target in all $names; do
    view_args=()
    [ "$target" != all ] && view_args=(--view "$target")
    set +e
    # shellcheck disable=SC2086
    "$head_bin" tune --wall "$wall" --views "$views" --budget-ms "$budget" --sample-dist "$sd_grid" \
      --image-factor "$f_grid" $toggles "${view_args[@]}" --replay "$sweep_dir" --out "$out/$scene-replay-$target" \
      > "$out/$scene-replay-$target.log" 2>&1
    rc=$?
    set -e
    [ $rc -eq 0 ] || [ $rc -eq 3 ] || { echo "study: replay failed ($rc), see $out/$scene-replay-$target.log" >&2; exit 1; }
  done
  # Head to head: the grid's best and the tuner's choice (both views) measured
  # again back to back, 5 frames each (the 2x2 grid their values span; the
  # references come from the sweep's cache, their timing is skipped).
  ab=$($py - "$sweep_dir/sweep.json" "$out/$scene-tune-all/tune.json" <<'PYEOF'
import json, sys
g = json.load(open(sys.argv[1])).get("budget", {})
t = json.load(open(sys.argv[2]))
if g.get("found"):
    a, b = g["setting"], t["choice"]
    sd = sorted({a["sampleDist"], b["sampleDist"]})
    f = sorted({a["imageFactor"], b["imageFactor"]})
    toggles = [k for k in ("ert", "shading") if a[k] != b[k]]
    print(",".join(f"{x:g}" for x in sd), ",".join(f"{x:g}" for x in f), ",".join(toggles))
PYEOF
)
  # What the choice looks like: each view as one image (not tiled), the
  # reference beside the tuner's joint choice.
  if [ "$figures" != none ] && [ ! -s "$figures/study_${scene}_views.png" ]; then
    log "$scene: images of the views, reference and choice"
    mkdir -p "$out/$scene-images"
    $py - "$views" "$out/$scene-tune-all/tune.json" <<'PYEOF' > "$out/$scene-images/commands"
import json, os, shlex, sys
v = json.load(open(sys.argv[1]))
# A views file names its volume relative to itself; the renders run in another folder.
beside = os.path.join(os.path.dirname(os.path.abspath(sys.argv[1])), v["volume"])
volume = os.path.abspath(beside) if os.path.exists(beside) else v["volume"]
c = json.load(open(sys.argv[2]))["choice"]
flags = [f"--no-{k}" for k in ("ert", "ess", "adaptive", "shading") if not c[k]]
for view in v["views"]:
    args = ["--volume", volume, *(["--tf", v["transfer_function"]] if "transfer_function" in v else []),
            "--width", "1080", "--height", "410",
            "--camera", view["camera"], "--sample-dist", f"{c['sampleDist']:g}", "--image-factor", f"{c['imageFactor']:g}",
            *flags, "--with-reference", "--out", f"{view['name']}-choice.png", "--reference-out", f"{view['name']}-ref.png",
            "--metrics", f"{view['name']}.json", "--reference-cache", "cache"]
    print(" ".join(shlex.quote(a) for a in args))
PYEOF
    (cd "$out/$scene-images" && while read -r line; do
       eval "\"$VOLTUNE_DISPLAY\" render $line" > /dev/null
     done < commands)
    $py - "$views" "$out/$scene-tune-all/tune.json" "$out/$scene-images" "$figures/study_${scene}_views.png" <<'PYEOF'
import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt, matplotlib.image as mpimg
v = json.load(open(sys.argv[1])); c = json.load(open(sys.argv[2]))["choice"]; d = sys.argv[3]
names = [x["name"] for x in v["views"]]
fig, axes = plt.subplots(len(names), 2, figsize=(12, 2.6 * len(names)), squeeze=False)
for row, name in enumerate(names):
    m = json.load(open(f"{d}/{name}.json"))
    for col, (img, title) in enumerate([(f"{name}-ref.png", f"{name}: reference (sampleDist 0.5, imageFactor 1, no ERT/ESS)"),
                                        (f"{name}-choice.png", f"{name}: choice sampleDist {c['sampleDist']:g}, imageFactor {c['imageFactor']:g}"
                                         f" - MS-SSIM {m['mssim']:.4f}, PSNR {m['psnr']:.1f} dB")]):
        axes[row][col].imshow(mpimg.imread(f"{d}/{img}"))
        axes[row][col].set_title(title, fontsize=8)
        axes[row][col].axis("off")
fig.suptitle("the whole wall rendered as one image (1080x410)", fontsize=9)
fig.tight_layout()
fig.savefig(sys.argv[4], dpi=100)
PYEOF
  fi
  if [ -n "$ab" ] && [ ! -s "$out/$scene-ab/sweep.json" ]; then
    read -r ab_sd ab_f ab_toggles <<< "$ab"
    mkdir -p "$out/$scene-ab"
    [ -d "$sweep_dir/reference-cache" ] && cp -r "$sweep_dir/reference-cache" "$out/$scene-ab/"
    log "$scene: head to head, sampleDist $ab_sd x imageFactor $ab_f ${ab_toggles:+toggles $ab_toggles}, 5 frames each"
    "$head_bin" sweep --wall "$wall" --views "$views" --sample-dist "$ab_sd" --image-factor "$ab_f" \
      ${ab_toggles:+--toggle "$ab_toggles"} --frames 5 --reference-frames 0 --out "$out/$scene-ab" --local --no-plots \
      > "$out/$scene-ab.log"
  fi
done

log "summary"
$py - "$out" "$speedup" $scenes <<'EOF'
import csv, json, math, os, sys

out, speedup, scenes = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
md, summary = [], {}

def q(v, digits):
    return "inf" if v in ("inf", math.inf) else f"{float(v):.{digits}f}"

def label(s):
    t = " ".join(("" if s[k] else "-") + k for k in ("ert", "ess", "adaptive", "shading"))
    return f"sd={s['sampleDist']:g} f={s['imageFactor']:g} {t}"

def same(a, b):
    return all(abs(a[k] - b[k]) < 1e-9 if isinstance(a[k], float) else a[k] == b[k] for k in a)

for scene in scenes:
    sw = json.load(open(f"{out}/{scene}-sweep/sweep.json"))
    budget = float(open(f"{out}/{scene}-budget").read())
    rows = [r for r in sw["rows"] if r["kind"] == "setting"]
    views = [v["name"] for v in sw["views"]]
    s = {"budget_ms": budget, "sweep_seconds": int(open(f"{out}/{scene}-sweep/seconds").read()), "views": {}}
    md.append(f"## {scene}: {sw['volume']}, budget {budget:g} ms (slowest reference / {speedup:g})\n")
    md.append(f"Sweep: {sw['settings']} settings x {len(views)} views x {sw['frames_per_setting']} frames "
              f"in {s['sweep_seconds']} s; multiplicative model over the grid: median |error| "
              f"{100 * sw['multiplicative_check']['median_abs_rel_error']:.1f} %, max "
              f"{100 * sw['multiplicative_check']['max_abs_rel_error']:.1f} % ({sw['multiplicative_check']['points']} settings)\n")
    md.append("| view | reference time_ms (slowest node) | daemons' reference_ms | required speedup | grid check median / max error |")
    md.append("|---|---|---|---|---|")
    for v in sw["views"]:
        c = v["multiplicative_check"]
        md.append(f"| {v['name']} | {v['reference_time_ms']:.0f} | {v['daemon_reference_ms']:.0f} | "
                  f"{v['reference_time_ms'] / budget:.1f} | {100 * c['median_abs_rel_error']:.1f} % / {100 * c['max_abs_rel_error']:.1f} % |")
        s["views"][v["name"]] = {"reference_time_ms": v["reference_time_ms"], "daemon_reference_ms": v["daemon_reference_ms"],
                                 "required_speedup": v["reference_time_ms"] / budget, "check": c}
    md.append("")
    # The grid's best per target (all views jointly, or one view), by MS-SSIM.
    def grid_best(names):
        best = None
        for order in sorted({r["order"] for r in rows}):
            rs = [r for r in rows if r["order"] == order and r["view"] in names]
            if len(rs) != len(names) or max(r["time_ms"] for r in rs) > budget:
                continue
            key = (min(r["mssim"] for r in rs), -max(r["time_ms"] for r in rs))
            if best is None or key > best[0]:
                best = (key, rs)
        return best
    md.append("| target | who | setting | worst time_ms | worst MS-SSIM | worst PSNR | per view (time_ms / MS-SSIM / PSNR) | cost (frames) |")
    md.append("|---|---|---|---|---|---|---|---|")
    s["targets"] = {}
    full_frames = len(views) * (sw["reference_frames"] + sw["settings"] * sw["frames_per_setting"])
    for target in ["all"] + views:
        names = views if target == "all" else [target]
        g = grid_best(names)
        entry = {}
        if g:
            rs = g[1]
            per = "; ".join(f"{r['view']} {r['time_ms']:.0f} / {r['mssim']:.5f} / {q(r['psnr'], 2)}" for r in rs)
            md.append(f"| {target} | full grid | {label(rs[0]['setting'])} | {max(r['time_ms'] for r in rs):.0f} | "
                      f"{min(r['mssim'] for r in rs):.5f} | {q(min(float(r['psnr']) for r in rs), 2)} | {per} | "
                      f"{len(names) * (sw['reference_frames'] + sw['settings'] * sw['frames_per_setting'])} |")
            entry["grid"] = {"setting": rs[0]["setting"], "worst_time_ms": max(r["time_ms"] for r in rs),
                             "worst_mssim": min(r["mssim"] for r in rs)}
        else:
            md.append(f"| {target} | full grid | none within budget | | | | | |")
        path = f"{out}/{scene}-tune-{target}/tune.json"
        if os.path.exists(path):
            t = json.load(open(path))
            per = "; ".join(f"{n} {m['time_ms']:.0f} / {m['mssim']:.5f} / {q(m['psnr'], 2)}" for n, m in zip(names, t["per_view"]))
            worst_psnr = min(float(m["psnr"]) for m in t["per_view"])
            status = "" if t["verified"] else (" (not verified)" if t.get("found") else " (none fits: fastest)")
            md.append(f"| {target} | tuner{status} | {label(t['choice'])} | {t['worst_time_ms']:.0f} | "
                      f"{min(m['mssim'] for m in t['per_view']):.5f} | {q(worst_psnr, 2)} | {per} | "
                      f"{t['frames']} of {t['full_grid_frames']} ({100 * t['frames'] / t['full_grid_frames']:.0f} %) |")
            # The tuner's choice as the sweep measured it.
            srs = [r for r in rows if same(r["setting"], t["choice"]) and r["view"] in names]
            in_grid = ("; ".join(f"{r['view']} {r['time_ms']:.0f} / {r['mssim']:.5f}" for r in srs))
            entry["tuner"] = {"setting": t["choice"], "feasible": t["feasible"], "verified": t["verified"],
                              "worst_time_ms": t["worst_time_ms"], "worst_mssim": t["worst_quality"],
                              "required_speedup": t["required_speedup"], "achieved_speedup": t["achieved_speedup"],
                              "frames": t["frames"], "full_grid_frames": t["full_grid_frames"],
                              "evaluations": t["evaluations"], "full_grid_evaluations": t["full_grid_evaluations"],
                              "model_check": t["model_check"], "in_sweep": in_grid,
                              "seconds": int(open(f"{out}/{scene}-tune-{target}/seconds").read())}
            md.append(f"| | | tuner: required speedup {t['required_speedup']:.1f}, achieved {t['achieved_speedup']:.1f}; "
                      f"model median / max error {100 * t['model_check']['median_abs_rel_error']:.1f} / "
                      f"{100 * t['model_check']['max_abs_rel_error']:.1f} % ({t['model_check']['points']} points); "
                      f"the sweep measured this setting at: {in_grid} | | | | | |")
        path = f"{out}/{scene}-replay-{target}/tune.json"
        if os.path.exists(path):
            t = json.load(open(path))
            per = "; ".join(f"{n} {m['time_ms']:.0f} / {m['mssim']:.5f} / {q(m['psnr'], 2)}" for n, m in zip(names, t["per_view"]))
            matches = "grid" in entry and same(t["choice"], entry["grid"]["setting"])
            md.append(f"| {target} | tuner replayed on the sweep's records | {label(t['choice'])} | {t['worst_time_ms']:.0f} | "
                      f"{min(m['mssim'] for m in t['per_view']):.5f} | {q(min(float(m['psnr']) for m in t['per_view']), 2)} | "
                      f"{per}; {'the grid best' if matches else 'NOT the grid best'} | "
                      f"{t['evaluations']} of {t['full_grid_evaluations']} measurements "
                      f"({100 * t['evaluations'] / t['full_grid_evaluations']:.0f} %) |")
            entry["replay"] = {"setting": t["choice"], "matches_grid_best": matches, "evaluations": t["evaluations"],
                               "full_grid_evaluations": t["full_grid_evaluations"], "model_check": t["model_check"]}
        s["targets"][target] = entry
    md.append("")
    # Is the work multiplicative? Samples are counted exactly; times are noisy.
    frames, last, session = {}, {}, 0
    for line in open(f"{out}/{scene}-sweep/metrics.jsonl"):
        try:
            r = json.loads(line)
        except ValueError:
            continue  # a truncated line
        if r["frame_id"] <= last.get(r["node"], 0):  # frame ids restart with every head session
            session, last = session + 1, {}
        last[r["node"]] = r["frame_id"]
        frames.setdefault((session, r["frame_id"]), []).append(r)
    per = {}
    for rs in frames.values():
        p = rs[0]["params"]
        if not p["ess"]:
            continue  # the reference
        k = (tuple(rs[0]["camera"]["eye"]), p["ert"], p["shading"])
        per.setdefault(k, {}).setdefault((p["sampleDist"], p["imageFactor"]), []).append(
            (sum(r["samples"] for r in rs), max(r["time_ms"] for r in rs)))
    errs = {"samples": [], "time": []}
    spread = []
    for g in per.values():
        med = {sf: [sorted(x[i] for x in v)[len(v) // 2] for i in (0, 1)] for sf, v in g.items()}
        spread += [(max(x[1] for x in v) - min(x[1] for x in v)) / med[sf][1] for sf, v in g.items()]
        ss, ff = sorted({a for a, _ in g}), sorted({b for _, b in g})
        for s_ in ss[1:]:
            for f_ in ff[1:]:
                for i, name in enumerate(errs):
                    pred = med[s_, ff[0]][i] * med[ss[0], f_][i] / med[ss[0], ff[0]][i]
                    errs[name].append(abs(med[s_, f_][i] - pred) / pred)
    def stats(e):
        e = sorted(e)
        return {"median": e[len(e) // 2], "p90": e[int(0.9 * len(e))], "max": e[-1], "n": len(e)}
    s["multiplicative"] = {k: stats(v) for k, v in errs.items()}
    s["frame_spread"] = stats(spread)
    m = s["multiplicative"]
    md.append(f"Multiplicative model t(s,f) = t(s,f0) t(s0,f) / t(s0,f0) on the sweep: for the samples counted "
              f"(the work, exact) median |error| {100 * m['samples']['median']:.2f} %, max {100 * m['samples']['max']:.2f} %; "
              f"for the slowest node's time median {100 * m['time']['median']:.1f} %, p90 {100 * m['time']['p90']:.1f} %, "
              f"max {100 * m['time']['max']:.1f} % ({m['time']['n']} settings). The 3 frames of one setting spread by "
              f"(max - min) / median = {100 * s['frame_spread']['median']:.0f} % (median), {100 * s['frame_spread']['p90']:.0f} % (p90).\n")
    # The same (view, setting) measured by the sweep and again by the tuners.
    sweep_t = {(r["view"], json.dumps(r["setting"], sort_keys=True)): r["time_ms"] for r in rows}
    ratios = []
    for target in ["all"] + views:
        path = f"{out}/{scene}-tune-{target}/tune.json"
        if not os.path.exists(path):
            continue
        names = views if target == "all" else [target]
        for e in json.load(open(path))["log"]:
            if e["setting"] == "reference":
                continue
            k = (names[e["view"]], json.dumps(e["setting"], sort_keys=True))
            if k in sweep_t:
                ratios.append(e["time_ms"] / sweep_t[k])
    if ratios:
        ratios.sort()
        s["rerun_ratio"] = {"median": ratios[len(ratios) // 2], "p10": ratios[int(0.1 * len(ratios))],
                            "p90": ratios[int(0.9 * len(ratios))], "n": len(ratios)}
        md.append(f"Re-measured by the tuners minutes later, the same (view, setting) took {s['rerun_ratio']['median']:.2f}x "
                  f"the sweep's time (median; p10 {s['rerun_ratio']['p10']:.2f}x, p90 {s['rerun_ratio']['p90']:.2f}x, "
                  f"{len(ratios)} measurements).\n")
    ab_path = f"{out}/{scene}-ab/sweep.json"
    if os.path.exists(ab_path) and "grid" in s["targets"].get("all", {}) and "tuner" in s["targets"]["all"]:
        ab = json.load(open(ab_path))
        md.append("Head to head (back to back, 5 frames each, both views):\n")
        md.append("| who | setting | worst time_ms | worst MS-SSIM | within budget |")
        md.append("|---|---|---|---|---|")
        s["head_to_head"] = {}
        for who in ("grid", "tuner"):
            setting = s["targets"]["all"][who]["setting"]
            rs = [r for r in ab["rows"] if r["kind"] == "setting" and same(r["setting"], setting)]
            if len(rs) != len(views):
                continue
            wt, wq = max(r["time_ms"] for r in rs), min(r["mssim"] for r in rs)
            s["head_to_head"][who] = {"setting": setting, "worst_time_ms": wt, "worst_mssim": wq}
            md.append(f"| {'full grid' if who == 'grid' else 'tuner'} | {label(setting)} | {wt:.0f} | {wq:.5f} | "
                      f"{'yes' if wt <= budget else 'no'} |")
        md.append("")
    summary[scene] = s
open(f"{out}/results.md", "w").write("\n".join(md) + "\n")
json.dump(summary, open(f"{out}/results.json", "w"), indent=2)
print("\n".join(md))
EOF
log "done: $out/results.md"
