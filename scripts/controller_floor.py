#!/usr/bin/env python3
"""The controller study's calibration (docs/study.md, "A live controller"): from
a run's metrics.jsonl, per step the slowest node's time_ms per wall frame, its
median, and for a steady step (one setting, one view) the noise floor: the
spread |t - median| / median and the fraction of frames within ±15 % of the
step's own median (the most any controller can hold at one setting).
Usage: controller_floor.py DIR/metrics.jsonl [--steps N]  (prints JSON)"""
import json
import statistics
import sys
from collections import defaultdict


def main():
    path = sys.argv[1]
    frames = defaultdict(list)
    for line in open(path):
        r = json.loads(line)
        t = r["time_ms"] if r["time_ms"] is not None else r["frame_ms"]
        frames[r["frame_id"]].append(t)
    summary = json.load(open(path.rsplit("/", 1)[0] + "/summary.json"))
    out, first = {}, 1
    for step in summary["steps"]:
        ids = range(first, first + step["frames_rendered"])
        first += step["frames_rendered"]
        slowest = [max(frames[i]) for i in ids if i in frames]
        if not slowest:
            continue
        med = statistics.median(slowest)
        dev = sorted(abs(t - med) / med for t in slowest)
        out[step["name"]] = {
            "frames": len(slowest),
            "slowest_ms_median": med,
            "spread_median": statistics.median(dev),
            "spread_p90": dev[min(len(dev) - 1, int(0.9 * len(dev)))],
            "within_15pct_of_median": sum(d <= 0.15 for d in dev) / len(dev),
        }
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
