#!/usr/bin/python3
"""A CiA 402 run as a bus analyser sees it: fj-hil runs paper-case1-cia402 in lockstep over vcan0
(in a UML guest when the host has none) while `candump -L` records every frame; the log is decoded
on the host with docs/can/cia402.dbc and docs/can/flexjoint.dbc (python3-canmatrix, the
project's decoder tools/decode_candump.py), independently of the C++ codecs. Checked, per drive:
  - every frame of the drives' protocol decodes with its DBC size (no unknown id but the harness's
    own lockstep frames, no DLC mismatch);
  - the firmware configures each drive by SDO at boot (paper-case1-cia402: cia402_boot: sdo): an
    NMT reset communication (command 0x82) answered by a boot-up heartbeat (state 0), then
    SDO requests (0x600 + node) each answered by one response (0x580 + node), none an abort
    (command 0x80), the first an upload of the identity 0x1018:01; its NMT start after the last
    SDO answer and no SDO frame afterwards;
  - the firmware is NMT master: an NMT start (command 1) for the node before its first operational
    heartbeat (state 5), and SYNC producer: one CANopen SYNC (DLC 0) per RPDO1 to each drive;
  - the statusword walks switch on disabled -> ready to switch on -> switched on -> operation
    enabled (0x40, 0x21, 0x23, 0x27), the controlword the firmware sends shutdown -> switch on ->
    enable operation (0x06, 0x07, 0x0F), and the run ends with a disable voltage (0x00) that
    leaves the drive in switch on disabled (the plant's summary: its answer is not bridged);
  - the target torque the firmware sends and the torque the drive reports stay within the rated
    torque (|per mille| <= 1000: the loop's limit through the gear).
--phase capture makes only the run and its capture (into WORKDIR), --phase check only checks
them: make test captures in the hil tier's one guest boot (hil_runs.sh) and checks on the host.
The default, all, does both.
Exit 0: passed; 1: failed; 77: SKIPPED (no canmatrix, no guest), with the reason.
  cia402_candump_test.py --fj-hil BIN --scenarios DIR --with-vcan W --capture SH --decoder PY
                         --dbc-dir DIR --workdir DIR [--phase all|capture|check]
"""
import argparse
import json
import os
import subprocess
import sys


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
import capture_phases  # noqa: E402

SKIP = capture_phases.SKIP
IFACE = os.environ.get("FJ_TEST_CAN_IFACE", "vcan0")
NODES = (1, 2)        # paper-case1-cia402: CANopen nodes from 1
LOCKSTEP_IDS = (0x7F0,)  # fj-hil's lockstep report (host_sim/include/fj/sim/hil/lockstep.hpp)
MARKERS = (0x7FE, 0x7FD)  # the capture script's start and end markers


def main():
    ap = argparse.ArgumentParser()
    for k in ("--fj-hil", "--scenarios", "--with-vcan", "--capture", "--decoder", "--dbc-dir", "--workdir"):
        ap.add_argument(k, required=True)
    capture_phases.add_phase_argument(ap)
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    log = os.path.join(a.workdir, "cia402.log")
    run_dir = os.path.join(a.workdir, "run")
    done = os.path.join(a.workdir, "captured")

    def capture():
        cap = subprocess.run([a.with_vcan, "--iface", IFACE, a.capture, IFACE, log, "--exec", a.fj_hil,
                              "--scenario", os.path.join(a.scenarios, "paper-case1-cia402.yaml"),
                              "--duration", "0.3", "--out", run_dir, "--interface", IFACE],
                             capture_output=True, text=True)
        if cap.returncode == 0:
            open(done, "w").write("ok\n")
        return cap.returncode, cap.stdout + cap.stderr, (
            f"capture of the fj-hil run exited {cap.returncode}" if cap.returncode else None)

    status = capture_phases.capture_phase(a.phase, a.workdir, (log, log + ".out", done), capture, done,
                                          f"captured the fj-hil run into {log}",
                                          "; hil_runs' extra.log has its output")
    if status is not None:
        return status
    missing = capture_phases.canmatrix_missing()
    if missing:
        print(missing)
        return SKIP
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    if summary.get("hil_error") or summary["loop"]["final_state"] != "Run":
        print(f"FAIL: the run itself failed: {summary.get('hil_error')!r}, loop {summary['loop']['final_state']}")
        return 1
    out = subprocess.run([sys.executable, a.decoder, "--dbc", os.path.join(a.dbc_dir, "cia402.dbc"),
                          "--dbc", os.path.join(a.dbc_dir, "flexjoint.dbc"), "--json", log],
                         capture_output=True, text=True)
    if out.returncode != 0:
        print(f"FAIL: decoder exit {out.returncode}\n{out.stderr}")
        return 1
    frames = [json.loads(x) for x in out.stdout.splitlines()]
    frames = [d for d in frames if d["id"] not in MARKERS]
    errors = []
    # fj-hil's lockstep SYNC shares CANopen's id 0x080 but carries the tick (DLC > 0).
    bus = [d for d in frames if d["id"] not in LOCKSTEP_IDS and not (d["id"] == 0x080 and d["dlc"] > 0)]
    bad = [d for d in bus if d["problem"] is not None]
    if bad:
        errors.append(f"{len(bad)} frames the DBCs do not decode, e.g. {bad[:3]}")
    by = {}
    for d in bus:
        by.setdefault(d["message"], []).append(d)
    syncs = len(by.get("SYNC", []))
    for n in NODES:
        name = f"Drive{n}"
        rpdo = by.get(f"{name}_RPDO1", [])
        tpdo1 = by.get(f"{name}_TPDO1", [])
        hb = by.get(f"{name}_Heartbeat", [])
        # Boot by SDO: reset communication, boot-up, one answer per request, then the NMT start.
        req, resp = by.get(f"{name}_SDO_Request", []), by.get(f"{name}_SDO_Response", [])
        reset = [d for d in by.get("NMT", []) if d["signals"]["Node_Id"] == n and d["signals"]["Command"] == 0x82]
        # The drive's boot-up answering the reset (it sent one at power-on too).
        bootup = next((d["t"] for d in hb if d["signals"]["NMT_State"] == 0 and reset and d["t"] > reset[0]["t"]), None)
        start = next((d["t"] for d in by.get("NMT", []) if d["signals"]["Node_Id"] == n and d["signals"]["Command"] == 1), None)
        aborts = [d for d in req + resp if d["signals"]["Command"] == 0x80]
        if not reset or bootup is None:
            errors.append(f"{name}: NMT reset communication {len(reset)}x, no boot-up heartbeat after it")
        if not req or len(req) != len(resp) or aborts:
            errors.append(f"{name}: {len(req)} SDO requests, {len(resp)} responses, {len(aborts)} aborts")
        elif (req[0]["signals"]["Command"] >> 5, req[0]["signals"]["Index"], req[0]["signals"]["Subindex"]) != (2, 0x1018, 1):
            errors.append(f"{name}: first SDO request {req[0]['signals']} (want the upload of 0x1018:01)")
        elif start is None or start < resp[-1]["t"] or req[0]["t"] < bootup:
            errors.append(f"{name}: SDO from {req[0]['t']} to {resp[-1]['t']}, boot-up {bootup}, NMT start {start}")
        # From its NMT start on (a drive being configured gets no PDO).
        syncs_started = sum(1 for d in by.get("SYNC", []) if start is not None and d["t"] >= start)
        if len(rpdo) != syncs_started or syncs_started < 300:
            errors.append(f"{name}: {len(rpdo)} RPDO1 for {syncs_started} SYNC after its NMT start "
                          f"(one each per tick, >= 300 ticks)")
        nmt = [d for d in by.get("NMT", []) if d["signals"]["Node_Id"] == n and d["signals"]["Command"] == 1]
        first_op = next((d["t"] for d in hb if d["signals"]["NMT_State"] == 5), None)
        if not nmt or first_op is None or nmt[0]["t"] > first_op:
            errors.append(f"{name}: NMT start {len(nmt)}x, first operational heartbeat at {first_op}")

        def walk(values):
            out = []
            for v in values:
                if not out or out[-1] != v:
                    out.append(v)
            return out
        status = walk([d["signals"]["Statusword"] & 0x6F for d in tpdo1])
        control = walk([d["signals"]["Controlword"] for d in rpdo])
        want_up = [0x40, 0x21, 0x23, 0x27]
        pos = [status.index(v) if v in status else -1 for v in want_up]
        if -1 in pos or pos != sorted(pos):
            errors.append(f"{name}: statusword walk {[hex(v) for v in status]} (want {[hex(v) for v in want_up]} "
                          f"in order)")
        # The drive's answer to the parting SYNC stays on the plant's side (it stops bridging at
        # the controller's BYE): its final state is in the plant's summary.
        left = summary["plant"]["drives"][NODES.index(n)]["cia402_state"]
        if left != "switch on disabled":
            errors.append(f"{name}: left in {left!r}")
        cpos = [control.index(v) if v in control else -1 for v in (0x06, 0x07, 0x0F)]
        if -1 in cpos or cpos != sorted(cpos) or control[-1] != 0x00:
            errors.append(f"{name}: controlword walk {[hex(v) for v in control]} (want 0x6, 0x7, 0xf, ending 0x0)")
        worst = max([abs(d["signals"]["Target_Torque"]) for d in rpdo] +
                    [abs(d["signals"]["Torque_Actual"]) for d in tpdo1] + [0])
        if worst > 1000:
            errors.append(f"{name}: a torque of {worst} per mille of the rated torque")
        print(f"{name}: {len(req)} SDO requests and {len(resp)} responses between the boot-up and the NMT start; "
              f"{len(rpdo)} RPDO1, {len(tpdo1)} TPDO1, {len(by.get(f'{name}_TPDO2', []))} TPDO2, "
              f"{len(hb)} heartbeats; statusword {[hex(v) for v in status]}, controlword "
              f"{[hex(v) for v in control]}; largest torque {worst} per mille")
    if errors:
        for e in errors:
            print("FAIL:", e)
        return 1
    print(f"PASS: a {len(frames)}-frame candump of paper-case1-cia402 over {IFACE} decoded by the DBCs: "
          f"the boot by SDO, NMT start, {syncs} SYNC, the CiA 402 state machine up and back down, torques within rating")
    return 0


if __name__ == "__main__":
    sys.exit(main())
