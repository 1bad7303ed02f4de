#!/usr/bin/env python3
"""fj-sweep with the collision monitor in its trials (docs/interaction.md, thresholds).

  sweep_interaction_test.py FJ_SWEEP

Three 1 s trials of iiwa14-free-space (the iiwa on the firmware path, +-10 % mismatch, 2^14-count
link encoders, 500 us latency, nothing touching the arm, reaction none):
1. at generous thresholds (50 / 100 N m): no contact or collision event, and a largest |r| per
   joint that is finite, below the contact level and not zero on every joint;
2. at thresholds below the measured largest |r| (per joint, half and three quarters of the
   smallest over the trials): every trial has contact and collision events, and the same
   largest |r| as in 1. (reaction none: the monitor does not change the run);
3. without the monitor the rows have none of the monitor's keys, and every other key equals 1.'s;
4. thresholds of the wrong length, or contact above collision: exit status 2 and a message.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

sweep = sys.argv[1]
failures = []
MONITOR_KEYS = {"observer_gain_per_s", "contact_threshold_Nm", "collision_threshold_Nm", "contact_events",
                "collision_events", "max_abs_residual_Nm"}


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(tmp, name, *extra):
    out = os.path.join(tmp, name + ".jsonl")
    args = [sweep, "--scenarios", "iiwa14-free-space", "--levels", "0.1", "--counts-per-rev", "16384",
            "--latencies-us", "500", "--losses", "0", "--trials-per-cell", "3", "--duration", "1",
            "--settle", "0.5", "--seed", "3", "--out", out, *extra]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stderr)
        return p, []
    return p, [json.loads(line) for line in open(out) if line.strip()]


with tempfile.TemporaryDirectory() as tmp:
    p, wide = run(tmp, "wide", "--contact-threshold-Nm", "50", "--collision-threshold-Nm", "100")
    check(p.returncode == 0 and len(wide) == 3, "3 trials with the monitor at 50 / 100 N m")
    if wide:
        check(all(not r["failed"] for r in wide), "no trial failed")
        check(all(r["contact_events"] == 0 and r["collision_events"] == 0 for r in wide),
              "no event at 50 / 100 N m in free space")
        m = [r["max_abs_residual_Nm"] for r in wide]
        print("largest |r| per joint [N m]:", [[round(x, 3) for x in row] for row in m])
        check(all(len(row) == 7 and all(math.isfinite(x) and 0 < x < 50 for x in row) for row in m),
              "largest |r| finite, in (0, 50) N m on every joint of every trial")
        check(all(r["scenario"] == "iiwa14-free-space" and r["trajectory"] == "iiwa14-free-space"
                  and r["controller"] == "passivity_based" for r in wide), "scenario, cell and law in the rows")
        check(all(r["contact_threshold_Nm"] == [50.0] * 7 and r["observer_gain_per_s"] == [200.0] * 7 for r in wide),
              "thresholds of the options, K_O of the scenario")
        low_m = [min(row[j] for row in m) for j in range(7)]
        contact = ",".join(f"{0.5 * x:.9g}" for x in low_m)
        collision = ",".join(f"{0.75 * x:.9g}" for x in low_m)
        p, low = run(tmp, "low", "--contact-threshold-Nm", contact, "--collision-threshold-Nm", collision)
        check(p.returncode == 0 and len(low) == 3, "3 trials at thresholds below the measured |r|")
        if low:
            print("events (contact, collision):", [(r["contact_events"], r["collision_events"]) for r in low])
            check(all(r["contact_events"] >= 7 and r["collision_events"] >= 7 for r in low),
                  "at least 7 contact and 7 collision events in every trial (each joint passes both levels)")
            check([r["max_abs_residual_Nm"] for r in low] == m, "same largest |r| (reaction none)")
        p, plain = run(tmp, "plain")
        check(p.returncode == 0 and len(plain) == 3, "3 trials without the monitor")
        if plain:
            check(all(not (MONITOR_KEYS & set(r)) for r in plain), "no monitor key without the monitor")
            check(all({k: v for k, v in w.items() if k not in MONITOR_KEYS} == r for w, r in zip(wide, plain)),
                  "every other key as with the monitor")
    for bad, msg in [(["--contact-threshold-Nm", "1,2", "--collision-threshold-Nm", "5"], "expected 1 or 7 values"),
                     (["--contact-threshold-Nm", "6", "--collision-threshold-Nm", "5"], "at most the collision threshold")]:
        p, _ = run(tmp, "bad", *bad)
        check(p.returncode == 2 and msg in p.stderr, f"{' '.join(bad)}: exit 2, '{msg}' (got {p.returncode}: {p.stderr.strip()})")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
