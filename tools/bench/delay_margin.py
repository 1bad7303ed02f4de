#!/usr/bin/python3
"""Stability margin of the firmware loop against its transport delay: the largest gain scale
that stays stable, with and without delay compensation (docs/delay.md).

  delay_margin.py FJ_SIM [--arms paper,paper_pb,iiwa] [--wires ideal,cansimple,cia402] [--duration S]
                  [--scales 0.25,0.5,...] [--out FILE.json]

For each arm, wire and mode it runs fj-sim (5 s, firmware path) at every gain scale of the list
in increasing order and reports the largest scale before the first unstable one. A run is
stable when it reaches the end in Run (no fault, no divergence) with every joint's rms link
error under 0.1 rad (a run that starts 0.1 rad off and tracks; an unstable one grows
far past it or faults). A gain scale s multiplies every gain of the law that is a rate or a
feedback gain: the paper's Lambda_l, Lambda_m, K_l, K_m (arm paper: paper-case1, nonadaptive),
passivity_based's Lambda_per_s, Kv_link, Kv_motor (arm paper_pb: passivity_based-paper; arm
iiwa: iiwa14-move's, the rule at 20 s^-1 * s).
Wires: ideal (no serialisation), cansimple (1 Mbit/s, two joints per bus: the paper's arm on one
bus, the iiwa as iiwa14-four-buses), cia402 (CiA 402 drives; ideal wire for the paper's arm as
paper-case1-cia402, the iiwa on the same four 1 Mbit/s buses). Bad arguments: exit status 2.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIOS = os.path.join(HERE, "..", "..", "host_sim", "scenarios")
GAINS = {"paper": ["Lambda_l", "Lambda_m", "K_l", "K_m"],
         "paper_pb": ["Lambda_per_s", "Kv_link_Nms_per_rad", "Kv_motor_Nms_per_rad"],
         "iiwa": ["Lambda_per_s", "Kv_link_Nms_per_rad", "Kv_motor_Nms_per_rad"]}
STABLE_RMS_RAD = 0.1


def scenario(arm, wire):
    if arm in ("paper", "paper_pb"):
        name = "paper-case1.yaml" if arm == "paper" else "passivity_based-paper.yaml"
        sc = yaml.safe_load(open(os.path.join(SCENARIOS, name), encoding="utf-8"))
        if wire == "cansimple":
            sc["hardware"]["bus_bitrate_bps"] = 1000000
        elif wire == "cia402":
            cia = yaml.safe_load(open(os.path.join(SCENARIOS, "paper-case1-cia402.yaml"), encoding="utf-8"))
            sc["hardware"] = cia["hardware"]
        return sc
    move = yaml.safe_load(open(os.path.join(SCENARIOS, "iiwa14-move.yaml"), encoding="utf-8"))
    sc = yaml.safe_load(open(os.path.join(SCENARIOS, "iiwa14-four-buses.yaml"), encoding="utf-8"))
    sc["controller"] = move["controller"]
    if wire == "ideal":
        for k in ("bus_bitrate_bps", "bus_of_joint"):
            sc["hardware"].pop(k, None)
    elif wire == "cia402":
        sc["hardware"]["drive_protocol"] = "cia402"
        # CiA 402's default rated torque (0.5 N m motor side) would cap the iiwa's joints: the
        # rated torque is each joint's limit through the 100:1 gear, in mN m.
        sc["hardware"]["cia402_rated_torque_mNm"] = 3200
    return sc


def run(sim, sc, out, mode, duration):
    path = out + ".yaml"
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(sc, f)
    r = subprocess.run([sim, "--scenario", path, "--out", out, "--duration", str(duration),
                        "--delay-compensation", mode], capture_output=True, text=True, check=False)
    if r.returncode != 0:
        sys.exit(f"delay_margin.py: fj-sim failed: {r.stderr.strip()}")
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        s = json.load(f)
    stable = (not s["diverged"]) and max(s["rms_error_rad"]) < STABLE_RMS_RAD
    return stable, s


def main():
    p = argparse.ArgumentParser()
    p.add_argument("sim")
    p.add_argument("--arms", default="paper,paper_pb,iiwa")
    p.add_argument("--wires", default="ideal,cansimple,cia402")
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--scales", default="0.25,0.35,0.5,0.7,1,1.4,2,2.8,4,5.6,8,11,16,23,32,45,64")
    p.add_argument("--out")
    try:
        a = p.parse_args()
        scales = [float(x) for x in a.scales.split(",")]
    except (SystemExit, ValueError):
        sys.exit(2)
    arms, wires = a.arms.split(","), a.wires.split(",")
    if any(x not in GAINS for x in arms) or any(w not in ("ideal", "cansimple", "cia402") for w in wires):
        print("delay_margin.py: arms are paper, paper_pb, iiwa; wires ideal, cansimple, cia402", file=sys.stderr)
        sys.exit(2)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for arm in arms:
            for wire in wires:
                row = {"arm": arm, "wire": wire}
                for mode in ("none", "predict"):
                    largest, rms_at_1 = None, None
                    for s_ in sorted(scales):
                        sc = scenario(arm, wire)
                        for g in GAINS[arm]:
                            sc["controller"][g] = [s_ * v for v in sc["controller"][g]]
                        sc["name"] = f"{arm}-{wire}-{mode}-{s_}"
                        ok, summ = run(a.sim, sc, os.path.join(tmp, sc["name"]), mode, a.duration)
                        if s_ == 1.0:
                            rms_at_1 = summ["rms_error_rad"] if ok else None
                        if not ok:
                            break
                        largest = s_
                    row[mode] = {"largest_stable_scale": largest, "rms_at_scale_1_rad": rms_at_1}
                print(json.dumps(row), flush=True)
                rows.append(row)
    if a.out:
        with open(a.out, "w", encoding="utf-8") as f:
            json.dump({"scales": scales, "duration_s": a.duration, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
