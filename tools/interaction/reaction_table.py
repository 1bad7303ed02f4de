#!/usr/bin/env python3
"""The collision reactions side by side: one fj-sim run per reaction of a scenario whose arm runs
into a joint wall (scenario keys interaction and joint_walls, docs/interaction.md), and one
table of what each did: detection delay, peak and final contact torque, time to rest.

  tools/interaction/reaction_table.py --fj-sim build/host-release/host_sim/fj-sim \
      --scenario host_sim/scenarios/three_joint-collision.yaml --duration-s 4

Contact onset: the first row with a non-zero tau_ext on the wall's joint. Detection: the first
collision event of summary.json. Time to rest: from the onset to the last row where some
|dql_i| exceeds --rest-rad-s (the run must end at rest for the number to mean anything: the
table says "no" otherwise). Peak contact torque: summary.json peak_wall_torque_Nm (every plant
step). Exit status 2 on a bad argument or a failed run.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

import yaml


def run(fj_sim, scenario, reaction, out, duration_s):
    with open(scenario) as f:
        doc = yaml.safe_load(f)
    if duration_s is not None:
        doc["duration_s"] = duration_s
    if "interaction" not in doc or "joint_walls" not in doc:
        sys.exit(f"{scenario}: needs the keys interaction and joint_walls")
    doc["interaction"]["reaction"] = reaction
    # A relative URDF resolves against host_sim/robots/; keep the file's directory for it.
    path = os.path.join(out, f"{reaction}.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(doc, f)
    res = subprocess.run([fj_sim, "--scenario", path, "--out", os.path.join(out, reaction)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        print(res.stderr, file=sys.stderr)
        sys.exit(2)
    with open(os.path.join(out, reaction, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, reaction, "trace.csv")) as f:
        rows = list(csv.DictReader(f))
    return doc, summary, rows


def measure(doc, summary, rows, rest_rad_s):
    joint = doc["joint_walls"][0]["joint"] + 1
    n = sum(1 for c in rows[0] if c.startswith("dql_"))
    onset = next((float(r["t"]) for r in rows if float(r[f"tau_ext_{joint}"]) != 0.0), None)
    events = summary["interaction"]["events"]
    hit = next((e for e in events if e["level"] == "collision"), None)
    last_moving = None
    for r in rows:
        if max(abs(float(r[f"dql_{i}"])) for i in range(1, n + 1)) > rest_rad_s:
            last_moving = float(r["t"])
    end = float(rows[-1]["t"])
    at_rest = last_moving is not None and last_moving < end - 0.1
    return {
        "onset_s": onset,
        "delay_ms": None if hit is None or onset is None else 1e3 * (hit["t_s"] - onset),
        "joint": None if hit is None else hit["joint"],
        "peak_Nm": summary["peak_wall_torque_Nm"][joint - 1],
        "final_Nm": abs(float(rows[-1][f"tau_ext_{joint}"])),
        "rest_s": (last_moving - onset) if at_rest and onset is not None else None,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fj-sim", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--rest-rad-s", type=float, default=0.01)
    ap.add_argument("--reactions", default="none,stop,gravity,reflex")
    ap.add_argument("--duration-s", type=float, help="run length instead of the scenario's (time to rest needs room)")
    a = ap.parse_args()
    if not os.path.isfile(a.scenario) or not os.access(a.fj_sim, os.X_OK):
        print("reaction_table.py: --scenario must be a file and --fj-sim an executable", file=sys.stderr)
        sys.exit(2)
    print("| Reaction | Detected (after onset) | Joint | Peak contact torque | Contact torque at the end | Time to rest |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as out:
        for reaction in a.reactions.split(","):
            m = measure(*run(a.fj_sim, a.scenario, reaction, out, a.duration_s), a.rest_rad_s)
            delay = "-" if m["delay_ms"] is None else f"{m['delay_ms']:.0f} ms"
            rest = "no" if m["rest_s"] is None else f"{m['rest_s']:.2f} s"
            print(f"| {reaction} | {delay} | {m['joint']} | {m['peak_Nm']:.1f} N m | {m['final_Nm']:.1f} N m | {rest} |")


if __name__ == "__main__":
    main()
