#!/usr/bin/python3
"""Plots of a `voltune-head sweep` folder (reads DIR/sweep.csv).

  DIR/sweep_pcp.png           parallel coordinates of the sweep, one polyline per
                              (view, setting), coloured by setting order
  DIR/sweep_front_VIEW.png    per view: time vs MS-SSIM and time vs PSNR of every
                              setting, the Pareto front (from the CSV's flags,
                              computed by the head), the reference, an optional budget

usage: /usr/bin/python3 scripts/plot_sweep.py DIR [--out-dir D] [--prefix P]
                                             [--budget-ms B] [--title T]
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""
import argparse
import csv
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

TOGGLES = ["ert", "ess", "adaptive", "shading", "essGrid", "pregrad"]


def number(text):
    if text == "":
        return math.nan
    if text == "inf":
        return math.inf
    return float(text)


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for key in ("view_index", "order", "frames"):
            r[key] = int(r[key])
        for key in ("sampleDist", "imageFactor", "time_ms", "frame_ms", "relPerf", "psnr", "mssim",
                    "reference_ms", "predicted_ms"):
            r[key] = number(r[key])
        for key in TOGGLES + ["pareto_mssim", "pareto_psnr"]:
            # essGrid and pregrad came later: older tables ran with both on.
            r[key] = r.get(key, "1" if key in ("essGrid", "pregrad") else "0") == "1"
    return rows


def safe_name(name):
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name)


def finite_psnr_top(rows):
    finite = [r["psnr"] for r in rows if math.isfinite(r["psnr"])]
    top = max(finite) if finite else 50.0
    return top + 5.0  # where +inf is drawn


def plot_pcp(rows, out_path, title):
    settings = [r for r in rows if r["kind"] == "setting"]
    if not settings:
        return False
    swept = [t for t in TOGGLES if len({r[t] for r in settings}) > 1]
    psnr_inf = finite_psnr_top(rows)
    axes = [("sampleDist", "sampleDist", False), ("imageFactor", "imageFactor", False)]
    axes += [(t, t, False) for t in swept]
    axes += [("time_ms", "time_ms", True), ("psnr", "PSNR dB", False), ("mssim", "MS-SSIM", False),
             ("relPerf", "relPerf", True)]

    def value(r, key):
        v = r[key]
        if isinstance(v, bool):
            return 1.0 if v else 0.0
        if key == "psnr" and math.isinf(v):
            return psnr_inf
        return v

    columns = []
    for key, _, log in axes:
        vals = np.array([value(r, key) for r in settings], dtype=float)
        ok = np.isfinite(vals)
        if log:
            ok &= vals > 0
        lo, hi = (np.min(vals[ok]), np.max(vals[ok])) if ok.any() else (0.0, 1.0)
        if log and lo > 0:
            norm = (np.log(vals) - np.log(lo)) / (np.log(hi) - np.log(lo) if hi > lo else 1.0)
        else:
            norm = (vals - lo) / (hi - lo if hi > lo else 1.0)
        norm[~ok] = np.nan
        columns.append((norm, lo, hi))
    data = np.stack([c[0] for c in columns], axis=1)
    order = np.array([r["order"] for r in settings], dtype=float)
    views = sorted({(r["view_index"], r["view"]) for r in settings})
    styles = ["-", "--", ":", "-."]
    cmap = plt.get_cmap("viridis")
    norm_order = (order - order.min()) / (order.max() - order.min() if order.max() > order.min() else 1.0)

    fig, ax = plt.subplots(figsize=(max(8.0, 1.25 * len(axes)), 4.8))
    x = np.arange(len(axes))
    for i, r in enumerate(settings):
        style = styles[[v[0] for v in views].index(r["view_index"]) % len(styles)]
        ax.plot(x, data[i], style, color=cmap(norm_order[i]), alpha=0.75, linewidth=1.2)
    for j, (key, label, log) in enumerate(axes):
        ax.axvline(j, color="0.3", linewidth=0.8)
        lo, hi = columns[j][1], columns[j][2]
        fmt = (lambda v: "on" if v >= 0.5 else "off") if key in TOGGLES else (lambda v: f"{v:.4g}")
        hi_text = "inf" if key == "psnr" and hi >= psnr_inf else fmt(hi)
        ax.text(j, 1.03, hi_text, ha="center", va="bottom", fontsize=8)
        ax.text(j, -0.03, fmt(lo), ha="center", va="top", fontsize=8)
    ax.set_xticks(x)
    ax.set_xticklabels([a[1] for a in axes], fontsize=9)
    ax.tick_params(axis="x", pad=16)
    ax.set_yticks([])
    ax.set_ylim(-0.08, 1.08)
    ax.set_xlim(-0.3, len(axes) - 0.7)
    for spine in ax.spines.values():
        spine.set_visible(False)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(order.min(), order.max()))
    cb = fig.colorbar(sm, ax=ax, pad=0.01, label="setting order")
    cb.locator = matplotlib.ticker.MaxNLocator(integer=True)
    cb.update_ticks()
    handles = [plt.Line2D([], [], color="0.2", linestyle=styles[k % len(styles)], label=name)
               for k, (_, name) in enumerate(views)]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=len(views), fontsize=8,
              frameon=False)
    ax.set_title(title or "sweep: parallel coordinates (time_ms: the slowest node's; log axes: time_ms, relPerf)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return True


def plot_front(rows, view_index, out_path, title, budget):
    view_rows = [r for r in rows if r["view_index"] == view_index]
    settings = [r for r in view_rows if r["kind"] == "setting"]
    refs = [r for r in view_rows if r["kind"] == "reference"]
    if not settings:
        return False
    name = view_rows[0]["view"]
    psnr_inf = finite_psnr_top(view_rows)
    order = np.array([r["order"] for r in settings], dtype=float)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    for ax, key, flag, label in ((axes[0], "mssim", "pareto_mssim", "MS-SSIM"),
                                 (axes[1], "psnr", "pareto_psnr", "PSNR dB")):
        t = np.array([r["time_ms"] for r in settings])
        q = np.array([psnr_inf if (key == "psnr" and math.isinf(r[key])) else r[key] for r in settings])
        sc = ax.scatter(t, q, c=order, cmap="viridis", s=26, zorder=3, edgecolors="none")
        front = sorted([r for r in settings if r[flag]], key=lambda r: r["time_ms"])
        if front:
            ft = [r["time_ms"] for r in front]
            fq = [psnr_inf if (key == "psnr" and math.isinf(r[key])) else r[key] for r in front]
            ax.step(ft, fq, where="post", color="crimson", linewidth=1.4, zorder=2, label="Pareto front")
            ax.scatter(ft, fq, facecolors="none", edgecolors="crimson", s=70, zorder=4)
            for r, x, y in zip(front, ft, fq):
                ax.annotate(f"{r['sampleDist']:g}/{r['imageFactor']:g}", (x, y), textcoords="offset points",
                            xytext=(4, -10), fontsize=7, color="crimson")
        for r in refs:
            ax.axvline(r["time_ms"], color="0.4", linestyle=":", linewidth=1.0)
            ax.text(r["time_ms"], ax.get_ylim()[1], "reference ", rotation=90, va="top", ha="right", fontsize=7,
                    color="0.3")
        if budget:
            ax.axvline(budget, color="darkorange", linestyle="--", linewidth=1.2, label=f"budget {budget:g} ms")
        ax.set_xscale("log")
        ax.set_xlabel("time_ms of the slowest node (median)")
        ax.set_ylabel(label + (" (inf drawn at top)" if key == "psnr" and np.any(np.isinf(
            [r["psnr"] for r in settings])) else ""))
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8, loc="lower right")
    cb = fig.colorbar(sc, ax=axes, pad=0.01, label="setting order")
    cb.locator = matplotlib.ticker.MaxNLocator(integer=True)
    cb.update_ticks()
    fig.suptitle(title or f"view '{name}': quality vs time (labels: sampleDist/imageFactor)", fontsize=10)
    fig.savefig(out_path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return True


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir")
    p.add_argument("--out-dir", default=None)
    p.add_argument("--prefix", default="sweep_")
    p.add_argument("--budget-ms", type=float, default=None)
    p.add_argument("--title", default=None)
    a = p.parse_args()
    csv_path = os.path.join(a.dir, "sweep.csv")
    if not os.path.exists(csv_path):
        print(f"plot_sweep.py: {csv_path} does not exist", file=sys.stderr)
        return 2
    rows = read_rows(csv_path)
    out_dir = a.out_dir or a.dir
    os.makedirs(out_dir, exist_ok=True)
    written = []
    pcp = os.path.join(out_dir, f"{a.prefix}pcp.png")
    if plot_pcp(rows, pcp, a.title):
        written.append(pcp)
    for index, name in sorted({(r["view_index"], r["view"]) for r in rows}):
        path = os.path.join(out_dir, f"{a.prefix}front_{safe_name(name)}.png")
        if plot_front(rows, index, path, None, a.budget_ms):
            written.append(path)
    print("plots: " + (", ".join(written) if written else "nothing to plot"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
