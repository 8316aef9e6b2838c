#!/usr/bin/python3
"""The refinement study's table (scripts/refine_study.sh): per rest, the
stride, passes within the budget, MS-SSIM before and the time from the rest's
start to MS-SSIM >= 0.99, >= 0.999 and to the reference image, against the
time of one reference frame on the wall (calibration: the slowest node's
time_ms, and that plus the frame lock's overhead = the head's frame time)."""
import json
import statistics
import sys

out = sys.argv[1]
cal = json.load(open(f"{out}/calibrate/summary.json"))
run = json.load(open(f"{out}/refine/summary.json"))
ref = {st["name"]: (st["wall_time_ms_median"], st["wall_time_ms_median"] + st["lock_overhead_ms_median"])
       for st in cal["steps"]}
refs = list(ref.values())
print("| rest | stride (passes) | budget | passes within 1.15 x budget | slowest pass | MS-SSIM before | "
      "to 0.99 | to 0.999 | to the reference | reference frame (time_ms / head) | ratio |")
print("|---|---|---|---|---|---|---|---|---|---|---|")


def ms(v):
    return "n/a" if v is None else f"{v:.0f} ms"


for i, rest in enumerate(run["refinement"] or []):
    t_ref, t_head = refs[min(i, len(refs) - 1)]
    slowest = max((p.get("slowest_ms", 0.0) for p in rest["pass_list"]), default=0.0)
    to_ref = rest["ms_to_reference"]
    ratio = "n/a" if to_ref is None else f"{to_ref / t_ref:.2f}x / {to_ref / t_head:.2f}x"
    before = rest["mssim_before"]
    print(f"| {i + 1} | {rest['first_stride']} → {rest['stride']} ({rest['passes']}) | {rest['budget_ms']:.1f} ms | "
          f"{rest['passes_within_budget']} of {rest['passes_measured']} | {slowest:.0f} ms | "
          f"{'n/a' if before is None else f'{before:.5f}'} | {ms(rest['ms_to_mssim_0_99'])} | "
          f"{ms(rest['ms_to_mssim_0_999'])} | {ms(to_ref)} | {t_ref:.0f} / {t_head:.0f} ms | {ratio} |")
print()
print(f"controlled frames: {run['control']['frames']}, within ±15 % of the budget "
      f"{100 * run['control']['within_15pct']:.1f} %")
