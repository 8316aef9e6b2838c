#!/usr/bin/python3
"""Markdown tables from `voltune-display bench --json` files, written between
<!-- bench:begin --> and <!-- bench:end --> in a document (scripts/bench.sh)."""
import argparse
import datetime
import json
import sys

BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"


def mib(b):
    return f"{b / 1048576:.1f} MiB"


def table(path):
    with open(path) as f:
        j = json.load(f)
    m = j.get("memory", {})
    lines = [
        f"### `{j['volume']}`, {j['width']}×{j['height']}, `{j['camera']}`",
        "",
        f"Memory: volume {mib(m.get('volume_bytes', 0))}, precomputed gradients "
        f"{mib(m.get('gradient_bytes', 0))} (built in {m.get('gradient_build_ms', 0):.0f} ms, once per volume), "
        f"occupancy grid {m.get('occupancy_bytes', 0) / 1024:.1f} KiB "
        f"({m.get('empty_bricks', 0)} of {m.get('bricks', 0)} bricks empty).",
        "",
        "| variant | compiled as | time_ms | min | max | frame_ms | × all | samples | non_empty | M samples/s | ns/sample |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for v in j["variants"]:
        t = v["time_ms"]
        s = v.get("samples")
        rate = f"{s / (t * 1e3):.1f}" if s else "-"
        ns = f"{t * 1e6 / s:.2f}" if s else "-"
        lines.append(
            f"| {v['name']} | {v['compiled']} | {t:.1f} | {v['time_ms_min']:.1f} | {v['time_ms_max']:.1f} | "
            f"{v['frame_ms']:.1f} | {v['ratio']:.3f} | {s if s is not None else '-'} | "
            f"{v.get('non_empty') if v.get('non_empty') is not None else '-'} | {rate} | {ns} |")
    return j["device"], "\n".join(lines)


def wall_table(path):
    with open(path) as f:
        j = json.load(f)
    lines = [
        f"### The whole wall: `{j['wall']}`, jet:720x320x320 (`configs/bench-jet-wall.json`)",
        "",
        "Five daemons on this machine share its two cores; a wall frame ends when the slowest tile's "
        f"record arrives. Records missing: {j['records_missing']}; every node joined: {j['all_nodes_joined']}.",
        "",
        "| step | frames | wall frame ms (median) | frames/s | lock overhead ms (median) |",
        "|---|---|---|---|---|",
    ]
    for st in j["steps"]:
        ms = st["wall_time_ms_median"]
        fps = f"{1000.0 / ms:.2f}" if ms else "-"
        lines.append(f"| {st['name']} | {st['frames']} | {ms:.0f} | {fps} | {st['lock_overhead_ms_median']:.1f} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--doc", required=True)
    ap.add_argument("--repeat", type=int, required=True)
    ap.add_argument("--wall", help="summary.json of the wall run (voltune-head run)")
    ap.add_argument("json", nargs="+")
    a = ap.parse_args()
    try:
        with open(a.doc) as f:
            doc = f.read()
    except OSError as e:
        sys.exit(f"bench_tables.py: cannot read {a.doc}: {e.strerror}")
    if BEGIN not in doc or END not in doc or doc.index(BEGIN) > doc.index(END):
        sys.exit(f"bench_tables.py: {a.doc} has no '{BEGIN}' ... '{END}' block")
    parts, device = [], ""
    for path in a.json:
        try:
            device, t = table(path)
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"bench_tables.py: {path}: {e}")
        parts.append(t)
    if a.wall:
        try:
            parts.append(wall_table(a.wall))
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"bench_tables.py: {a.wall}: {e}")
    head = (f"Written by `scripts/bench.sh` on {datetime.date.today().isoformat()}: {device}, medians of "
            f"{a.repeat} frames per variant after one warm-up, variants interleaved round by round; "
            "`× all` = time_ms / the first variant's, in the same run.")
    block = BEGIN + "\n" + head + "\n\n" + "\n\n".join(parts) + "\n" + END
    doc = doc[: doc.index(BEGIN)] + block + doc[doc.index(END) + len(END):]
    with open(a.doc, "w") as f:
        f.write(doc)


if __name__ == "__main__":
    main()
