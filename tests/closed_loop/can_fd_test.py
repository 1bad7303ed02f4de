#!/usr/bin/python3
"""The link encoders on CAN FD frames, on the simulated serialised bus.

  can_fd_test.py FJ_SIM SCENARIO_DIR

paper-case1-streamed (two joints and the waypoint stream on one bus) at 1 Mbit/s, 20 s, with the
link encoders' state in classic frames and in CAN FD frames with bit-rate switch (5 Mbit/s data
phase). Checks: both runs stay in Run with nothing rejected or lost; the measured wire time drops
from the classic run's to the FD run's by what the frame lengths say (135 us -> 56 us per link
frame, two per millisecond: about 16 points; measured 75.96 % -> 60.16 %); the tracking is the
same to the last digit (the link frames arrive within the same period either way).
"""
import json
import os
import subprocess
import sys
import tempfile

import yaml

SIM, SCENARIOS = sys.argv[1], sys.argv[2]
failures = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if not ok:
        failures.append(what)


def run(tmp, name, **hardware):
    with open(os.path.join(SCENARIOS, "paper-case1-streamed.yaml"), encoding="utf-8") as f:
        sc = yaml.safe_load(f)
    sc["name"] = name
    sc["hardware"].update(hardware)
    path = os.path.join(tmp, name + ".yaml")
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(sc, f)
    out = os.path.join(tmp, name)
    subprocess.run([SIM, "--scenario", path, "--out", out, "--duration", "20"], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
        return json.load(f)


with tempfile.TemporaryDirectory() as tmp:
    classic = run(tmp, "classic", bus_bitrate_bps=1000000)
    fd = run(tmp, "fd", bus_bitrate_bps=1000000, link_encoder_frames="can_fd",
             bus_data_bitrate_bps=5000000)
    loads = [s["firmware"]["buses"][0]["load_percent"] for s in (classic, fd)]
    print(f"wire time: classic {loads[0]:.2f} %, link encoders on CAN FD {loads[1]:.2f} %")
    print(f"rms: classic {classic['rms_error_rad']}, FD {fd['rms_error_rad']}")
    for name, s in (("classic", classic), ("FD", fd)):
        fw = s["firmware"]
        check(not s["diverged"] and fw["final_state"] == "Run", f"{name}: the loop runs to the end")
        check(fw["frames_rejected"] == 0 and fw["link_frames_lost"] == 0,
              f"{name}: nothing rejected, no link frame lost")
    # Two link frames per ms, each 135 - 56 = 79 us shorter: 15.8 points of a 1 Mbit/s bus.
    check(15.0 < loads[0] - loads[1] < 16.5, f"the FD link frames free {loads[0] - loads[1]:.2f} points of wire time")
    check(classic["rms_error_rad"] == fd["rms_error_rad"], "the same tracking, to the last digit")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
