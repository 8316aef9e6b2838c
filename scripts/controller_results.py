#!/usr/bin/env python3
"""Tables of the controller study (scripts/controller_study.sh) from its runs:
per controller the summary's control figures (overall and per step), the
median slowest-node time, and the calibration's noise floor.
Usage: controller_results.py OUT_DIR BUDGET_MS -> OUT_DIR/results.{json,md}"""
import json
import os
import statistics
import sys
from collections import defaultdict


def slowest_times(path):
    frames = defaultdict(list)
    for line in open(path):
        r = json.loads(line)
        frames[r["frame_id"]].append(r["time_ms"] if r["time_ms"] is not None else r["frame_ms"])
    return [max(v) for _, v in sorted(frames.items())]


def main():
    out, budget = sys.argv[1], float(sys.argv[2])
    floor = json.load(open(os.path.join(out, "calibrate.json")))
    res = {"budget_ms": budget, "calibration": floor, "controllers": {}}
    for c in ("voltune", "vtk", "dfr"):
        p = os.path.join(out, c, "summary.json")
        if not os.path.exists(p):
            continue
        s = json.load(open(p))
        t = slowest_times(os.path.join(out, c, "metrics.jsonl"))
        res["controllers"][c] = {"control": s["control"], "steps": {st["name"]: st["control"] for st in s["steps"]},
                                 "slowest_ms_median": statistics.median(t), "slowest_ms_mean": statistics.mean(t)}
    json.dump(res, open(os.path.join(out, "results.json"), "w"), indent=2)
    lines = [f"budget {budget} ms (reference {floor['reference']['slowest_ms_median']:.0f} ms / 20)", "",
             "| controller | frames | within ±15 % | over | under | slowest ms (median) | mean MS-SSIM | switches |",
             "|---|---|---|---|---|---|---|---|"]
    for c, r in res["controllers"].items():
        k = r["control"]
        lines.append(f"| {c} | {k['frames']} | {100 * k['within_15pct']:.1f} % | {100 * k['over_15pct']:.1f} % | "
                     f"{100 * k['under_15pct']:.1f} % | {r['slowest_ms_median']:.1f} | "
                     f"{k['mean_mssim']:.5f} | {k['switches']} |")
    lines += ["", "| controller | step | within ±15 % | mean MS-SSIM | switches |", "|---|---|---|---|---|"]
    for c, r in res["controllers"].items():
        for name, k in r["steps"].items():
            if k:
                lines.append(f"| {c} | {name} | {100 * k['within_15pct']:.1f} % | {k['mean_mssim']:.5f} | {k['switches']} |")
    st = floor["steady"]
    lines += ["", f"noise floor (one setting, one view, {st['frames']} frames, median {st['slowest_ms_median']:.1f} ms): "
              f"|t - median| / median median {100 * st['spread_median']:.1f} %, p90 {100 * st['spread_p90']:.1f} %; "
              f"{100 * st['within_15pct_of_median']:.1f} % of frames within ±15 % of the median"]
    open(os.path.join(out, "results.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
