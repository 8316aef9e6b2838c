#!/usr/bin/python3
"""The cost model's prediction error on a run (issue 15, docs/study.md).

    scripts/costmodel_report.py DIR/metrics.jsonl [--json OUT.json] [--label NAME]

Reads the records of `voltune-head run` (each node's record carries
`predicted_ms`, the head's prediction made when the frame was asked) and
prints, as Markdown:

- the error |predicted_ms - t| / t (t = time_ms, else frame_ms) over every
  predicted record: median and p90, and by what changed since the node's
  previous frame (nothing, the camera only, sampleDist/imageFactor, a toggle,
  the transfer function);
- the same for a naive predictor, the node's previous time, for comparison;
- the noise floor measured the same way: in every run of >= 5 consecutive
  frames of one node with one unchanged setting (camera, parameters, TF),
  |t - median| / median over the run's frames.

Standard library only.
"""
import argparse
import json
import statistics
import sys


def pct(values, p):
    if not values:
        return float("nan")
    v = sorted(values)
    x = (len(v) - 1) * p / 100.0
    i = int(x)
    j = min(i + 1, len(v) - 1)
    return v[i] + (v[j] - v[i]) * (x - i)


def time_of(r):
    t = r.get("time_ms")
    return float(t) if t is not None else float(r["frame_ms"])


def what_changed(prev, r):
    if prev is None:
        return "first"
    if prev["transfer_function"] != r["transfer_function"] or prev["volume"] != r["volume"]:
        return "transfer function"
    p, q = dict(prev["params"]), dict(r["params"])
    sf = (p.pop("sampleDist"), p.pop("imageFactor")) != (q.pop("sampleDist"), q.pop("imageFactor"))
    if p != q:
        return "toggle"
    if sf:
        return "sampleDist/imageFactor"
    if prev["camera"] != r["camera"]:
        return "camera only"
    return "nothing"


def summarise(errors):
    return {"frames": len(errors), "median": statistics.median(errors) if errors else None,
            "p90": pct(errors, 90) if errors else None}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("metrics")
    ap.add_argument("--json", help="write the numbers here too")
    ap.add_argument("--label", default="")
    a = ap.parse_args()
    records = []
    with open(a.metrics) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                records.append(json.loads(line))
            except ValueError:
                print(f"{a.metrics}:{n}: skipped (not JSON)", file=sys.stderr)
    by_node = {}
    for r in records:
        by_node.setdefault(r["node"], []).append(r)
    model, naive = {}, {}
    floor = []
    for node, rs in by_node.items():
        # File order: a node's records arrive in frame order, and frame ids
        # restart with every head session (several sessions may be concatenated).
        prev = None
        for r in rs:
            t = time_of(r)
            kind = what_changed(prev, r)
            if r.get("predicted_ms") is not None and t > 0:
                e = abs(float(r["predicted_ms"]) - t) / t
                model.setdefault(kind, []).append(e)
                model.setdefault("all", []).append(e)
            if prev is not None and t > 0:
                e = abs(time_of(prev) - t) / t
                naive.setdefault(kind, []).append(e)
                naive.setdefault("all", []).append(e)
            prev = r
        # Runs of one unchanged setting.
        run = []
        for r in rs + [None]:
            if run and (r is None or what_changed(run[-1], r) != "nothing"):
                if len(run) >= 5:
                    ts = [time_of(x) for x in run]
                    m = statistics.median(ts)
                    floor += [abs(t - m) / m for t in ts]
                run = []
            if r is not None:
                run.append(r)
    kinds = ["all", "nothing", "camera only", "sampleDist/imageFactor", "toggle", "transfer function"]
    out = {"label": a.label, "records": len(records), "nodes": len(by_node),
           "model": {k: summarise(model.get(k, [])) for k in kinds},
           "previous_time": {k: summarise(naive.get(k, [])) for k in kinds},
           "noise_floor": summarise(floor)}

    def cell(s):
        if not s["frames"]:
            return "–"
        return f"{100 * s['median']:.1f} % / {100 * s['p90']:.1f} % ({s['frames']})"

    print(f"### {a.label or a.metrics}: {len(records)} records, {len(by_node)} nodes\n")
    print("| frames (what changed since the node's previous frame) | cost model: median / p90 (n) | previous frame's time: median / p90 (n) |")
    print("|---|---|---|")
    for k in kinds:
        print(f"| {k} | {cell(out['model'][k])} | {cell(out['previous_time'][k])} |")
    print(f"\nnoise floor (|t - median| / median in runs of >= 5 unchanged frames): {cell(out['noise_floor'])}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
