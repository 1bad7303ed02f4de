#!/usr/bin/env python3
"""fj-replay end to end: a candump -L log written from the DBC, through the firmware loop.

The log is what a robot at rest at q = REST_RAD would put on the bus of paper-case1 (both
drives in closed loop, their encoder estimates and the link encoders every millisecond, the
heartbeats every 10 ms; each millisecond's frames stamped with its tick's time, which fj-replay
feeds to that tick), encoded signal by signal from docs/can/flexjoint.dbc with Debian's
python3-canmatrix, so the DBC and the firmware's decoder are checked against each other too.
Three commands a host sent (Set_Input_Torque) are in it as well. Checked:
  - fj-replay exits 0; the loop reaches Run and stays there to the end of the log;
  - every logged frame is counted: the host's three not fed, all others fed;
  - at every row of trace.csv the measured link angles are the logged counts (to 1e-12 rad);
  - a log with a malformed line, and one with only host frames, exit 2 and say why (the file
    and line for the first).
With --cia402-dbc the same log is written a second time with CiA 402 servo drives (scenario
paper-case1-cia402; docs/can/cia402.dbc): heartbeats in NMT operational, TPDO1 (statusword
"operation enabled") and TPDO2 every millisecond, and the host's frames are two RPDO1 and a SYNC.
Exit 77 (SKIPPED) without python3-canmatrix.
  replay_test.py --fj-replay BIN --dbc FILE [--cia402-dbc FILE] --workdir DIR
"""
import argparse
import csv
import json
import logging
import math
import os
import re
import subprocess
import sys

REST_RAD = [1.0, 1.2]      # paper-case1's q_d(0): the law's error stays small
GEAR = 100                 # paper-case1's hardware.gear_ratio
COUNTS_PER_REV = 1048576   # paper-case1's hardware.link_encoder_counts_per_rev
MOTOR_COUNTS_PER_REV = 131072  # paper-case1-cia402's hardware.cia402_counts_per_rev
TICKS = 500                # 0.5 s at 1 kHz
HOST_FRAMES = 3


def frame_line(t_us, frame, signals):
    data = bytes(frame.encode(signals))
    return f"({t_us // 1_000_000}.{t_us % 1_000_000:06d}) vcan0 {frame.arbitration_id.id:03X}#{data.hex().upper()}"


def write_log(db, path, cia=None):
    # Single-turn counts with the joint's zero at half a turn (firmware_path_config.hpp).
    counts = [COUNTS_PER_REV // 2 + round(q / (2 * math.pi) * COUNTS_PER_REV) for q in REST_RAD]
    lines = []
    t0 = 1_700_000_000_000_000
    for k in range(TICKS):
        t = t0 + 1000 * k
        for j in range(2):
            motor_rev = REST_RAD[j] * GEAR / (2 * math.pi)
            if cia is not None:  # CANopen nodes 1 and 2
                if k % 10 == 0:
                    lines.append(frame_line(t, cia.frame_by_name(f"Drive{j + 1}_Heartbeat"), {"NMT_State": 5}))
                lines.append(frame_line(t, cia.frame_by_name(f"Drive{j + 1}_TPDO1"), {
                    "Statusword": 0x0027, "Torque_Actual": 0}))
                lines.append(frame_line(t, cia.frame_by_name(f"Drive{j + 1}_TPDO2"), {
                    "Position_Actual": round(motor_rev * MOTOR_COUNTS_PER_REV), "Velocity_Actual": 0}))
            else:
                if k % 10 == 0:
                    lines.append(frame_line(t, db.frame_by_name(f"Drive{j}_Heartbeat"), {
                        "Axis_Error": 0, "Axis_State": 8, "Motor_Error_Flag": 0, "Encoder_Error_Flag": 0,
                        "Controller_Error_Flag": 0, "Trajectory_Done_Flag": 0}))
                lines.append(frame_line(t, db.frame_by_name(f"Drive{j}_Get_Encoder_Estimates"), {
                    "Pos_Estimate": motor_rev, "Vel_Estimate": 0.0}))
            lines.append(frame_line(t, db.frame_by_name(f"LinkEnc{j}_State"), {
                "Position_Counts": counts[j], "Velocity": 0.0, "Sequence": k % 256, "Sensor_Error": 0,
                "Status_Reserved": 0}))
        if k in (100, 200, 300):
            if cia is not None and k == 300:
                lines.append(frame_line(t, cia.frame_by_name("SYNC"), {}))
            elif cia is not None:
                lines.append(frame_line(t, cia.frame_by_name(f"Drive{k // 100}_RPDO1"), {
                    "Controlword": 0x000F, "Target_Torque": 10}))
            else:
                lines.append(frame_line(t, db.frame_by_name("Drive0_Set_Input_Torque"), {"Input_Torque": 1.5}))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return len(lines), counts


def stored_cia402_scenario(workdir):
    """paper-case1-cia402 with cia402_boot: none: the log starts with drives already configured
    and operational (no boot by SDO in it; fj-replay does not feed the host's SDO requests)."""
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "host_sim", "scenarios",
                       "paper-case1-cia402.yaml")
    text = open(src, encoding="utf-8").read().replace("\n  cia402_boot: sdo", "\n  cia402_boot: none", 1)
    text = re.sub(r"\n  cia402_boot_bus: .*", "", text, count=1)  # no boot, no bus file to boot from
    if "\n  cia402_boot: none" not in text:
        raise SystemExit(f"FAIL: {src} has no hardware.cia402_boot: sdo line to replace")
    path = os.path.join(workdir, "paper-case1-cia402-stored.yaml")
    open(path, "w", encoding="utf-8").write(text)
    return path


def replay(binary, log, out, scenario="paper-case1"):
    return subprocess.run([binary, "--log", log, "--scenario", scenario, "--out", out],
                          capture_output=True, text=True, timeout=120)


def check_rest(binary, db, cia, workdir, errors):
    """Replays the robot at rest; appends what is wrong to errors. Returns (log, lines, rows)."""
    tag = "cia402" if cia is not None else "cansimple"
    scenario = "paper-case1" if cia is None else stored_cia402_scenario(workdir)
    log = os.path.join(workdir, f"rest-{tag}.log")
    n_lines, counts = write_log(db, log, cia)
    out = os.path.join(workdir, f"rest-{tag}")
    r = replay(binary, log, out, scenario)
    if r.returncode != 0:
        errors.append(f"{tag}: fj-replay exit {r.returncode}: {r.stderr.strip()}")
        return log, n_lines, []
    s = json.load(open(os.path.join(out, "summary.json")))
    n_before = len(errors)
    rp, loop = s["replay"], s["loop"]
    if s.get("path") != "replay":
        errors.append(f"path {s.get('path')!r}")
    if rp["log_frames"] != n_lines:
        errors.append(f"log_frames {rp['log_frames']}, {n_lines} logged")
    if rp["host_frames_not_fed"] != HOST_FRAMES:
        errors.append(f"host_frames_not_fed {rp['host_frames_not_fed']}, {HOST_FRAMES} logged")
    if rp["frames_fed"] != n_lines - HOST_FRAMES:
        errors.append(f"frames_fed {rp['frames_fed']}, expected {n_lines - HOST_FRAMES}")
    if loop.get("frames_received") != n_lines - HOST_FRAMES:
        errors.append(f"the loop received {loop.get('frames_received')} frames, {n_lines - HOST_FRAMES} fed")
    if loop.get("final_state") != "Run":
        errors.append(f"the loop ended in {loop.get('final_state')!r}, not Run (fault {loop.get('latched_fault')})")
    for key in ("frames_rejected", "link_frames_lost", "missed_ticks"):
        if loop.get(key) != 0:
            errors.append(f"loop {key} = {loop.get(key)}, want 0")
    with open(os.path.join(out, "trace.csv")) as f:
        rows = list(csv.DictReader(f))
    # Boot takes a few ticks (heartbeats, then enable); every tick after it is a Run row.
    if len(rows) < TICKS - 50 or len(rows) != loop.get("run_ticks"):
        errors.append(f"{len(rows)} Run rows of {TICKS} ticks (run_ticks {loop.get('run_ticks')})")
    worst = 0.0
    for row in rows:
        for j in range(2):
            logged_rad = (counts[j] - COUNTS_PER_REV // 2) * 2 * math.pi / COUNTS_PER_REV
            worst = max(worst, abs(float(row[f"ql_{j + 1}"]) - logged_rad))
    if worst > 1e-12:
        errors.append(f"measured link angle off the logged counts by {worst:.3e} rad")

    for i in range(n_before, len(errors)):
        errors[i] = f"{tag}: {errors[i]}"
    return log, n_lines, rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fj-replay", required=True)
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--cia402-dbc")
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    logging.getLogger("canmatrix").setLevel(logging.ERROR)
    try:
        import canmatrix.formats
    except ImportError as e:
        print(f"SKIPPED: {e}; install python3-canmatrix (toolchain/setup.sh) and run with /usr/bin/python3")
        return 77
    db = canmatrix.formats.loadp_flat(a.dbc)
    os.makedirs(a.workdir, exist_ok=True)
    errors = []
    log, n_lines, rows = check_rest(a.fj_replay, db, None, a.workdir, errors)
    summary = f"{n_lines} logged frames replayed ({HOST_FRAMES} host frames not fed), {len(rows)} Run rows"
    if a.cia402_dbc:
        cia = canmatrix.formats.loadp_flat(a.cia402_dbc)
        _, n_cia, rows_cia = check_rest(a.fj_replay, db, cia, a.workdir, errors)
        summary += f"; CiA 402: {n_cia} frames, {len(rows_cia)} Run rows"
    bad = os.path.join(a.workdir, "malformed.log")
    with open(log) as f:
        first = f.readline()
    with open(bad, "w") as f:
        f.write(first + "(1700000000.001000) vcan0 0x29#GG\n")
    r = replay(a.fj_replay, bad, os.path.join(a.workdir, "malformed"))
    if r.returncode != 2 or f"{bad}:2:" not in r.stderr:
        errors.append(f"malformed log: exit {r.returncode}, stderr {r.stderr.strip()!r} (want 2 and '{bad}:2:')")

    host_only = os.path.join(a.workdir, "host_only.log")
    with open(host_only, "w") as f:
        f.write(frame_line(1_700_000_000_000_000, db.frame_by_name("Drive0_Set_Input_Torque"), {"Input_Torque": 0.0}) + "\n")
    r = replay(a.fj_replay, host_only, os.path.join(a.workdir, "host_only"))
    if r.returncode != 2 or "no frames to replay" not in r.stderr:
        errors.append(f"host-only log: exit {r.returncode}, stderr {r.stderr.strip()!r}")

    if errors:
        for e in errors:
            print("FAIL:", e)
        return 1
    print(f"PASS: {summary}; link angles exact; malformed and host-only logs refused")
    return 0


if __name__ == "__main__":
    sys.exit(main())
