#!/usr/bin/python3
"""Instructions per loop tick on the target, measured under QEMU -icount (deterministic).

The PIL image reads SysTick (25 MHz core clock in QEMU's MPS2 models) at the start and end of
every tick and sums the counts. With -icount shift=N, virtual time advances 2^N ns per
executed instruction, so instructions = counts * (1e9 / 25e6) / 2^N = counts * 40 / 2^N
(resolution: 40 / 2^N instructions per reading; the mean over thousands of ticks is far finer).
The estimate of the loop rate assumes about one instruction per cycle at --clock-hz (an
estimate: real M4F/M7 cores stall on flash wait states and FPU/divide latencies, and the M7 can
dual-issue) and keeps --headroom of the period free:
    max_rate_hz = clock_hz * (1 - headroom) / instructions_per_tick_max.
The test fails if that rate is below the scenario's loop rate, and, with --budgets, if the
worst tick exceeds the image's `tick_instructions_max` in budgets.json (where it has one; the
counts are deterministic under -icount, so the bound does not depend on the machine). Writes the
numbers to --out (JSON, collected by `make bench`), with the worst tick's index in Run
(`worst_tick`) and the worst tick but Run's first (`instructions_per_tick_max_after_first`).
"""
import argparse
import json
import os

import armtools
from run_pil import parse_image_output

SYSTICK_HZ = 25_000_000


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--machine", required=True)
    ap.add_argument("--icount-shift", type=int, default=0)
    ap.add_argument("--image", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--core", required=True)
    ap.add_argument("--clock-hz", type=float, required=True)
    ap.add_argument("--headroom", type=float, default=0.5)
    ap.add_argument("--out", required=True)
    ap.add_argument("--record-only", action="store_true",
                    help="write and print the numbers and whether the rate fits, but do not fail "
                         "on the rate (a measurement whose goal is not met yet); a failed run still fails")
    ap.add_argument("--budgets", help="budgets.json: fail if the worst tick exceeds the image's "
                    "tick_instructions_max (images without one are not bounded here)")
    ap.add_argument("--budget-key", help="the image's key in --budgets")
    a = ap.parse_args()
    status, out = armtools.run_qemu(a.qemu, a.machine, a.icount_shift, a.image)
    summary, _ = parse_image_output(out)
    if summary is None or status != 0:
        armtools.fail(f"image failed (status {status}):\n{out[-2000:]}")
    cost = summary["tick_cost"]
    if cost["core_clock_hz"] != SYSTICK_HZ:
        armtools.fail(f"image reports SysTick at {cost['core_clock_hz']} Hz, expected {SYSTICK_HZ}")
    if cost.get("overruns", 0):
        armtools.fail(f"{cost['overruns']} ticks outlasted the SysTick period: their counts wrapped "
                      "and the instruction count is unknown")
    per_count = (1e9 / SYSTICK_HZ) / 2 ** a.icount_shift
    mean = cost["sum_counts"] / cost["samples"] * per_count
    worst = cost["max_counts"] * per_count
    loop_rate_hz = round(1 / summary["period_s"])
    max_rate = a.clock_hz * (1 - a.headroom) / worst
    result = {
        "scenario": a.scenario, "core": a.core, "machine": a.machine, "scalar": summary["scalar"],
        "method": f"QEMU -icount shift={a.icount_shift}, SysTick read around each tick",
        "ticks_measured": cost["samples"],
        "instructions_per_tick_mean": round(mean, 1),
        "instructions_per_tick_max": round(worst, 1),
        "instructions_per_tick_min": round(cost["min_counts"] * per_count, 1),
        "resolution_instructions": per_count,
        "stated_clock_hz": a.clock_hz, "headroom": a.headroom,
        "tick_time_us_at_clock_max": round(worst / a.clock_hz * 1e6, 2),
        "max_loop_rate_hz_with_headroom": round(max_rate),
        "scenario_loop_rate_hz": loop_rate_hz,
        "plant_late_ticks": summary.get("plant_late_ticks"),  # PIL images only
    }
    if "max_sample" in cost:  # the loop images (loop_image.hpp) report where the worst tick is
        result["worst_tick"] = cost["max_sample"]
        result["instructions_per_tick_max_after_first"] = round(cost["max_counts_after_first"] * per_count, 1)
    bound = None
    if a.budgets:
        with open(a.budgets, encoding="utf-8") as f:
            bound = json.load(f)["images"].get(a.core, {}).get(a.budget_key, {}).get("tick_instructions_max")
        if bound is not None:
            result["tick_instructions_max_budget"] = bound
    # The collision monitor's share of each tick, where the image measures it on its own.
    if "observer_cost" in summary:
        oc = summary["observer_cost"]
        if oc.get("overruns", 0) or oc["samples"] != cost["samples"]:
            armtools.fail(f"observer_cost: {oc}")
        result["observer_instructions_per_tick_mean"] = round(oc["sum_counts"] / oc["samples"] * per_count, 1)
        result["observer_instructions_per_tick_max"] = round(oc["max_counts"] * per_count, 1)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2)
    print(json.dumps(result, indent=2))
    result_fits = max_rate >= loop_rate_hz
    if bound is not None and worst > bound:
        armtools.fail(f"worst tick {worst:.0f} instructions (tick {result.get('worst_tick')} of Run) "
                      f"> tick_instructions_max {bound} ({a.budgets}, {a.core} {a.budget_key})")
    if a.record_only:
        print(f"recorded: {max_rate:.0f} Hz with {a.headroom:.0%} headroom "
              f"{'fits' if result_fits else 'does NOT fit'} the {loop_rate_hz} Hz loop")
        return
    if max_rate < loop_rate_hz:
        armtools.fail(f"{max_rate:.0f} Hz with {a.headroom:.0%} headroom < loop rate {loop_rate_hz} Hz")
    print("ok")


if __name__ == "__main__":
    main()
