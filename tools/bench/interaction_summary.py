#!/usr/bin/env python3
"""Summarises tools/bench/interaction_false_positives.sh's sweeps into summary.json and summary.md.

Per sweep (DIR/NAME.jsonl, rows of fj-sweep with the monitor on): the trial count, failed trials,
and the largest |r| per joint in free space (max_abs_residual_Nm) as median, 99th and 99.9th
percentile (nearest rank) and maximum over the trials. For the check sweep also the thresholds
of its rows and the number of trials with a false positive: any contact or collision event, or a
failed trial (its residual is not free-space evidence). From the calibration sweep, the rule of
docs/interaction.md: contact = 1.5 x its largest |r|, rounded up to 0.5 N m, collision = 2 x contact,
per joint (`derived_thresholds`), to compare with the scenario's. Bad input: a message and exit
status 2.
"""
import argparse
import json
import math
import os
import sys

SWEEPS = ["budget_ideal", "budget_quantisation", "budget_latency", "budget_mismatch", "budget_estimator",
          "calibration", "check"]
MARGIN = 1.5  # contact level / the calibration's largest free-space |r|


def fail(msg):
    print(f"interaction_summary.py: {msg}", file=sys.stderr)
    sys.exit(2)


def nearest_rank(sorted_values, p):
    k = max(1, math.ceil(p * len(sorted_values) / 100.0 - 1e-9))  # 99.9 / 100 * 1000 is 999.0000000000001
    return sorted_values[k - 1]


def read_rows(path):
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError as e:
                fail(f"{path}:{n}: not JSON: {e}")
    if not rows:
        fail(f"{path}: no rows")
    for n, r in enumerate(rows, 1):
        if "max_abs_residual_Nm" not in r:
            fail(f"{path}:{n}: no max_abs_residual_Nm (was the monitor on?)")
    return rows


def summarise(rows):
    ok = [r for r in rows if not r["failed"] and r["max_abs_residual_Nm"] is not None]
    dof = len(ok[0]["max_abs_residual_Nm"]) if ok else 0
    per_joint = []
    for j in range(dof):
        v = sorted(r["max_abs_residual_Nm"][j] for r in ok)
        per_joint.append({"median": nearest_rank(v, 50), "p99": nearest_rank(v, 99), "p99_9": nearest_rank(v, 99.9),
                          "max": v[-1]})
    fp = [r["trial"] for r in rows if r["failed"] or (r["contact_events"] or 0) + (r["collision_events"] or 0) > 0]
    return {"trials": len(rows), "failed": sum(1 for r in rows if r["failed"]),
            "trials_with_event_or_failure": len(fp), "first_such_trials": fp[:20],
            "contact_events": sum(r["contact_events"] or 0 for r in rows),
            "collision_events": sum(r["collision_events"] or 0 for r in rows),
            "max_abs_residual_Nm": per_joint,
            "contact_threshold_Nm": rows[0].get("contact_threshold_Nm"),
            "collision_threshold_Nm": rows[0].get("collision_threshold_Nm"),
            "observer_gain_per_s": rows[0].get("observer_gain_per_s"),
            "seed": rows[0]["sweep_seed"], "mismatch_level": rows[0]["mismatch_level"],
            "link_encoder_counts_per_rev": sorted({r["link_encoder_counts_per_rev"] for r in rows}),
            "bus_latency_us": sorted({r["bus_latency_us"] for r in rows})}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--wall-s", type=float, default=None)
    a = ap.parse_args()
    out = {"scenario": a.scenario, "wall_s": a.wall_s, "sweeps": {}}
    for name in SWEEPS:
        path = os.path.join(a.dir, name + ".jsonl")
        if os.path.exists(path):
            out["sweeps"][name] = summarise(read_rows(path))
    if not out["sweeps"]:
        fail(f"{a.dir}: none of {', '.join(s + '.jsonl' for s in SWEEPS)}")
    lines = ["# Collision monitor in free space: iiwa14-free-space", ""]
    cal = out["sweeps"].get("calibration")
    if cal:
        contact = [math.ceil(2 * MARGIN * p["max"]) / 2 for p in cal["max_abs_residual_Nm"]]
        out["derived_thresholds"] = {"margin": MARGIN, "contact_threshold_Nm": contact,
                                     "collision_threshold_Nm": [2 * c for c in contact]}
        lines += [f"Derived from the calibration ({MARGIN} x its largest |r|, up to 0.5 N m; collision 2 x contact):",
                  f"contact {contact}, collision {[2 * c for c in contact]}", ""]
    with open(os.path.join(a.dir, "summary.json"), "w") as f:
        json.dump(out, f, indent=1)
    for name, s in out["sweeps"].items():
        lines.append(f"## {name}: {s['trials']} trials (seed {s['seed']}, level {s['mismatch_level']}, "
                     f"counts {s['link_encoder_counts_per_rev']}, latency {s['bus_latency_us']} us), "
                     f"{s['failed']} failed, {s['trials_with_event_or_failure']} with an event or failure")
        lines.append("")
        lines.append("| joint | median max\\|r\\| | p99 | p99.9 | max | contact | collision |")
        lines.append("|---|---|---|---|---|---|---|")
        for j, p in enumerate(s["max_abs_residual_Nm"]):
            c = s["contact_threshold_Nm"][j] if s["contact_threshold_Nm"] else "-"
            d = s["collision_threshold_Nm"][j] if s["collision_threshold_Nm"] else "-"
            lines.append(f"| {j + 1} | {p['median']:.3f} | {p['p99']:.3f} | {p['p99_9']:.3f} | {p['max']:.3f} | {c} | {d} |")
        lines.append("")
    with open(os.path.join(a.dir, "summary.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
