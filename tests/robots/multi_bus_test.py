#!/usr/bin/python3
"""A 7-joint arm at 1 kHz on the firmware path over several CAN buses.

  multi_bus_test.py FJ_SIM SCENARIO_DIR

1. iiwa14-four-buses (joints over four serialised 1 Mbit/s buses): the loop stays in Run to the
   end, no frame is rejected, lost or misrouted, each bus carries its joints' frames and its
   measured load is under 80 %, and every joint's link rms is under 1e-3 rad (measured 2.3e-4 ..
   6.2e-4; the direct path, without the bus's one-period delay, 1.3e-5 .. 1.2e-4: printed).
2. The same arm with every joint on one 1 Mbit/s bus does not run: the loop never reaches Run (the
   bus cannot carry 266 % of its capacity; docs/can/bus_load_7_joints.md).
3. On the ideal wire, four buses and one bus give byte-identical traces: the routing changes the
   wires, not what the firmware computes.
"""
import json
import os
import subprocess
import sys
import tempfile

import yaml

SIM, SCENARIOS = sys.argv[1], sys.argv[2]
DURATION = "5"  # the whole move (3 s) and 2 s of hold
failures = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        failures.append(what)


def run(scenario, out, *extra):
    subprocess.run([SIM, "--scenario", scenario, "--out", out, *extra], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        return json.load(f)


def variant(tmp, name, **hardware):
    with open(os.path.join(SCENARIOS, "iiwa14-four-buses.yaml"), encoding="utf-8") as f:
        sc = yaml.safe_load(f)
    sc["name"] = name
    for k, v in hardware.items():
        if v is None:
            sc["hardware"].pop(k, None)
        else:
            sc["hardware"][k] = v
    path = os.path.join(tmp, name + ".yaml")
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(sc, f)
    return path


with tempfile.TemporaryDirectory() as tmp:
    s = run("iiwa14-four-buses", os.path.join(tmp, "four"), "--duration", DURATION)
    fw = s["firmware"]
    print(f"four buses: final state {fw['final_state']}, rms {s['rms_error_rad']}, "
          f"loads {[round(b['load_percent'], 2) for b in fw['buses']]} %")
    check(not s["diverged"] and fw["final_state"] == "Run" and fw["latched_fault"] == 0,
          "four buses: the loop runs to the end")
    check(fw["frames_rejected"] == 0 and fw["link_frames_lost"] == 0 and fw["misrouted_frames"] == 0
          and fw["send_busy"] == 0 and fw["send_error"] == 0,
          "four buses: nothing rejected, lost, misrouted or refused")
    joints = [b["joints"] for b in fw["buses"]]
    check(joints == [[0, 1], [2, 3], [4, 5], [6]], f"four buses: joints per bus {joints}")
    check(all(0 < b["load_percent"] < 80 for b in fw["buses"]),
          "four buses: each bus's measured load in (0, 80) %")
    check(max(s["rms_error_rad"]) < 1e-3, "four buses: link rms under 1e-3 rad on every joint")
    direct = run("iiwa14-four-buses", os.path.join(tmp, "direct"), "--duration", DURATION,
                 "--path", "direct")
    worst = max(a / b for a, b in zip(s["rms_error_rad"], direct["rms_error_rad"]))
    print(f"direct path rms {direct['rms_error_rad']}; worst ratio four buses / direct {worst:.1f}")

    # One bus: the link encoders' frames (the lowest priorities) never get through, so the loop
    # never has fresh feedback and does not leave WaitForDrives: fj-sim refuses the run.
    one = subprocess.run([SIM, "--scenario", variant(tmp, "iiwa14-one-bus", bus_of_joint=None),
                          "--out", os.path.join(tmp, "one"), "--duration", DURATION],
                         capture_output=True, text=True, check=False)
    print(f"one bus: exit {one.returncode}: {one.stderr.strip()}")
    check(one.returncode == 2 and "did not reach Run" in one.stderr,
          "one bus: the loop cannot start 7 joints at 1 kHz on one 1 Mbit/s bus")

    ideal4 = variant(tmp, "ideal-four", bus_bitrate_bps=0)
    ideal1 = variant(tmp, "ideal-one", bus_bitrate_bps=0, bus_of_joint=None)
    run(ideal4, os.path.join(tmp, "i4"), "--duration", "1")
    run(ideal1, os.path.join(tmp, "i1"), "--duration", "1")
    with open(os.path.join(tmp, "i4", "trace.csv"), "rb") as a, \
         open(os.path.join(tmp, "i1", "trace.csv"), "rb") as b:
        check(a.read() == b.read(), "ideal wire: four buses and one bus give the same trace.csv")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
