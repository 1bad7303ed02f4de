#!/usr/bin/python3
"""Checks of the HIL runs made by hil_runs.sh (one check per ctest test).

  check_hil.py --runs DIR --check NAME --fj-sim PATH

Lockstep checks compare a run with fj-sim's firmware path on the same scenario file: every
common trace column at every tick to <= 1e-9 (the runs are meant to be bit-identical; the bound
only absorbs nothing but printing), the same frame counts, and for a fault the same stop (tick,
state, fault code). Real-time checks assert only what the machine's speed cannot change.

Exit 0: passed; 1: failed (the reason is printed); 77: SKIPPED (the run is missing because the
guest could not start, for instance), with the reason.
"""
import argparse
import csv
import filecmp
import json
import math
import os
import subprocess
import sys

SKIP = 77
TOL_RAD = 1e-9
WRONG_DLC = 4  # fj::protocol::RejectReason::kWrongDlc
FIRMWARE_KEYS = ("boot_ticks", "frames_received", "frames_accepted", "frames_rejected", "frames_sent",
                 "link_frames_lost", "missed_ticks", "torque_saturated_ticks", "torque_slew_limited_ticks",
                 "bridged_samples", "max_bridged_age_ticks",
                 "bus_frames_dropped")
AXIS_IDLE = 1  # ODrive AxisState::kIdle


def load(path):
    with open(path) as f:
        return json.load(f)


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def skip(msg):
    print("SKIPPED: " + msg)
    sys.exit(SKIP)


def read_trace(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    cols = rows[0]
    return cols, [[float(v) for v in r] for r in rows[1:]]


def run_dir(runs, name):
    d = os.path.join(runs, name)
    if not os.path.exists(os.path.join(d, "summary.json")):
        skip("no HIL run '%s' in %s (the hil_runs test did not run or could not start the guest)" % (name, runs))
    rc = int(open(d + ".rc").read().strip())
    return d, load(os.path.join(d, "summary.json")), rc


def fj_sim(fj_sim_exe, runs, scenario, duration, tag):
    out = os.path.join(runs, "fj-sim", tag)
    subprocess.run([fj_sim_exe, "--scenario", os.path.join(runs, "scenarios", scenario + ".yaml"),
                    "--path", "firmware", "--duration", str(duration), "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    return out, load(os.path.join(out, "summary.json"))


def compare_traces(hil_dir, sim_dir, rows=None):
    """Max |difference| over the columns both traces have, row by row; returns (rows compared, worst, column)."""
    hc, hr = read_trace(os.path.join(hil_dir, "trace.csv"))
    sc, sr = read_trace(os.path.join(sim_dir, "trace.csv"))
    common = [c for c in hc if c in sc]
    if len(common) < 10:
        fail("the traces share only %s" % common)
    n = len(sr) if rows is None else rows
    if len(hr) < n:
        fail("the HIL trace has %d rows, fj-sim's %d" % (len(hr), n))
    worst, where = 0.0, None
    hi = {c: hc.index(c) for c in common}
    si = {c: sc.index(c) for c in common}
    for r in range(n):
        for c in common:
            h, f = hr[r][hi[c]], sr[r][si[c]]
            # A column a law lacks is NaN in both (fj-sim's convention); NaN in one only differs.
            if math.isnan(h) or math.isnan(f):
                if math.isnan(h) != math.isnan(f):
                    fail("row %d, column %s: HIL %r, fj-sim %r (NaN in one only)" % (r, c, h, f))
                continue
            d = abs(h - f)
            if d > worst:
                worst, where = d, (r, c)
    print("compared %d rows x %d columns (%s): max |HIL - fj-sim| = %.3g%s" % (
        n, len(common), ",".join(common), worst, " at row %d, %s" % where if where else ""))
    if worst > TOL_RAD:
        fail("the HIL trace differs from fj-sim's firmware path by %.3g (> %g) at row %d, column %s" % (
            worst, TOL_RAD, where[0], where[1]))
    return n


def check_counts(s, ref):
    bad = {k: (s["firmware"][k], ref["firmware"][k]) for k in FIRMWARE_KEYS if s["firmware"][k] != ref["firmware"][k]}
    if bad:
        fail("counts differ (HIL, fj-sim): %s" % bad)
    print("the same counts as fj-sim: %s" % {k: s["firmware"][k] for k in FIRMWARE_KEYS})


def check_lockstep(a, name, scenario, duration, must_stop=None, expect_codes=None):
    """The run against fj-sim's firmware path on the same file. fj-sim stops at the tick its loop
    leaves Run; then the HIL loop must leave Run on that tick, in the same state, with the same
    fault. Otherwise the whole trace and every count must be the same. must_stop: True/False
    asserts which of the two the scenario is meant to show."""
    d, s, rc = run_dir(a.runs, name)
    if rc != 0:
        fail("fj-hil exited %d: %s" % (rc, s.get("hil_error")))
    if s["path"] != "hil-lockstep":
        fail("path is %s" % s["path"])
    sim_dir, ref = fj_sim(a.fj_sim, a.runs, scenario, duration, name.replace("/", "-"))
    injected = s["plant"]["faults_injected"]
    ref_injected = ref["firmware"].get("faults_injected", [])
    if [(f["fault"], f["run_tick"]) for f in injected] != [(f["fault"], f["run_tick"]) for f in ref_injected]:
        fail("injected %s, fj-sim injected %s" % (injected, ref_injected))
    if must_stop is not None and ref["diverged"] != must_stop:
        fail("fj-sim's firmware path %s (%s)" % ("ran through" if must_stop else "stopped: " + ref["diverged_reason"],
                                                 ref["firmware"]))
    n = compare_traces(d, sim_dir)
    if ref["diverged"]:
        stop = first_stop(s)
        if stop is None:
            fail("fj-sim stopped (%s) but the HIL loop never left Run; faults %s" % (
                ref["diverged_reason"], s["loop"]["faults"]))
        ref_code, ref_state = ref["firmware"]["latched_fault"], ref["firmware"]["final_state"]
        hil_tick = stop["tick"] - s["loop"]["run_start_tick"]
        print("injected %s; fj-sim: %s fault %d at run tick %d; HIL: %s fault %d at run tick %d" % (
            injected, ref_state, ref_code, n, stop["state"], stop["fault"], hil_tick))
        if (stop["state"], stop["fault"], hil_tick) != (ref_state, ref_code, n):
            fail("the HIL stopped differently from fj-sim")
        if expect_codes and ref_code not in expect_codes:
            fail("fault %d, expected one of %s" % (ref_code, expect_codes))
    else:
        if n != s["ticks"]:
            fail("HIL trace has %d rows, fj-sim's %d" % (s["ticks"], n))
        check_counts(s, ref)
        if s["loop"]["final_state"] != "Run":
            fail("the loop ended in %s" % s["loop"]["final_state"])
        print("rms link error over the last 5 s: HIL %s, fj-sim %s rad; %d ticks in %.1f s wall" % (
            s["rms_error_rad"], ref["rms_error_rad"], n, s["wall_time_s"]))
    return s


def check_law_arm(s, law, joints, buses):
    """The run was made with `law` on an arm of `joints` joints over `buses` interfaces."""
    ifaces = s["hil"]["iface"].split(",")
    got = (s["controller"], s["params"]["model"].get("type"), len(s["rms_error_rad"]), s["loop"]["buses"],
           len(ifaces), s["plant"]["buses"], s["loop"]["misrouted_frames"])
    if got != (law, got[1], joints, buses, buses, buses, 0):
        fail("expected %s on %d joints over %d buses, no frame misrouted; got (law, model, joints, controller "
             "buses, interfaces, plant buses, misrouted) %s" % (law, joints, buses, got))
    print("%s on a %d-joint %s over %d interface(s) %s" % (law, joints, got[1], buses, ifaces))


def first_stop(s):
    for f in s["loop"]["faults"]:
        if f["state"] in ("SafeStop", "Fault"):
            return f
    return None


def check_sigint(a):
    d, s, rc = run_dir(a.runs, "lockstep/sigint")
    if rc != 0:
        fail("fj-hil exited %d after SIGINT: %s" % (rc, s.get("hil_error")))
    if not s["loop"]["interrupted"] or not s["hil"]["interrupt_sent"]:
        fail("the controller did not record the interruption: %s" % s["loop"])
    drives = s["plant"]["drives"]
    if any(dr["axis_state"] != AXIS_IDLE or dr["axis_error"] != 0 for dr in drives):
        fail("drives not left idle without error: %s" % drives)
    if not s["plant"].get("controller_said_bye"):
        fail("the plant did not receive the controller's BYE")
    if s["ticks"] < 1500:
        fail("interrupted after %d ticks of Run; fj-hil was to wait for 1500" % s["ticks"])
    sim_dir, _ = fj_sim(a.fj_sim, a.runs, "case1", s["ticks"] * 0.001, "sigint")
    compare_traces(d, sim_dir, rows=s["ticks"])
    print("SIGINT after %d ticks of Run: exit 0, drives idle, the trace so far equals fj-sim's" % s["ticks"])


def check_dead_peer(a, who):
    """The survivor of a peer that died gives up with exit 3, saying the peer stopped answering."""
    d = os.path.join(a.runs, "lockstep", "dead-" + who)
    if not os.path.exists(os.path.join(d, "summary.json")):
        skip("no run %s (the hil_runs test did not run or could not start the guest)" % d)
    s = load(os.path.join(d, "summary.json"))
    rc = int(open(d + ".rc").read().strip())
    survivor = "controller" if who == "plant" else "plant"
    h = s["hil"]
    log = open(os.path.join(d, survivor + ".log")).read()
    print("fj-hil exit %d; fj-%s exit %d, fj-%s exit %d; %s said: %s; %.1f s wall" % (
        rc, who, h[who + "_exit"], survivor, h[survivor + "_exit"], survivor, log.strip(), s["wall_time_s"]))
    if rc != 1 or not s["hil_error"]:
        fail("fj-hil should fail and say why (exit %d, hil_error %r)" % (rc, s["hil_error"]))
    if h[who + "_exit"] != 9:
        fail("the crash hook did not fire (fj-%s exit %d)" % (who, h[who + "_exit"]))
    if h[survivor + "_exit"] != 3 or "stopped answering" not in log:
        fail("fj-%s should exit 3 saying fj-%s stopped answering" % (survivor, who))


def check_realtime(a, name):
    d, s, rc = run_dir(a.runs, name)
    l, p = s["loop"], s["plant"]
    print("%s: run ticks %d, %d overruns (%d periods skipped), period error p99 %.0f us; "
          "final %s fault %d; frames sent %d received %d" % (
              name, l["run_ticks"], l["overruns"], l["skipped_periods"], l["period_error"]["p99_us"],
              l["final_state"], l["latched_fault"], l["socket_frames_sent"], l["socket_frames_received"]))
    if rc != 0:
        fail("fj-hil exited %d: %s" % (rc, s.get("hil_error")))
    if l["run_ticks"] == 0:
        fail("the loop never reached Run")
    if l["frames_received"] != l["frames_accepted"] + l["frames_rejected"]:
        fail("frames received != accepted + rejected: %s" % l)
    if p["frames_from_can"] + p["socket_rx_overruns"] != l["socket_frames_sent"]:
        fail("the plant read %d frames (+%d lost in its socket), the controller sent %d" % (
            p["frames_from_can"], p["socket_rx_overruns"], l["socket_frames_sent"]))
    if name == "realtime/clean" and any(dr["axis_state"] != AXIS_IDLE for dr in p["drives"]):
        fail("drives not left idle: %s" % p["drives"])
    if name == "realtime/silence":
        # The parting idle frames were sent into the silence: each drive must have stopped by
        # itself (its command watchdog expired), or got the idle command after the silence.
        if any(dr["axis_state"] != AXIS_IDLE and dr["watchdog_expiries"] == 0 for dr in p["drives"]):
            fail("a drive neither went idle nor stopped on its watchdog: %s" % p["drives"])
        # A 3 s silence is longer than every staleness and heartbeat limit, however the machine
        # schedules: the loop must have stopped. Which fault stops it first depends on the guest's
        # speed, not on the firmware: feedback stale (200) or a drive lost (300, 301, 305, 306) in
        # the silence; or, on a guest that skips hundreds of periods (a CI run: 251 skipped, p99
        # period error 2.2 s), a deadline overrun (201) or a deflection out of range (202) before
        # it, because the plant ran seconds of wall time on one stale command. Each is a safe stop.
        # A non-finite state or command (302, 303) is a bug, whatever the machine.
        code = l["latched_fault"]
        safe_stops = (200, 201, 202, 300, 301, 304, 305, 306)
        if l["final_state"] not in ("SafeStop", "Fault") or code not in safe_stops:
            fail("after the silence the loop is in %s with fault %d (a safe stop is one of %s)" % (
                l["final_state"], code, safe_stops))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", required=True)
    ap.add_argument("--check", required=True)
    ap.add_argument("--fj-sim", required=True)
    a = ap.parse_args()
    c = a.check
    if c == "case1":
        check_lockstep(a, "lockstep/case1", "case1", 6, must_stop=False)
    elif c == "repeat":
        check_lockstep(a, "lockstep/case1-2s-a", "case1", 2, must_stop=False)
        d1, _, _ = run_dir(a.runs, "lockstep/case1-2s-a")
        d2, _, _ = run_dir(a.runs, "lockstep/case1-2s-b")
        for f in ("trace.csv", "plant/plant_trace.csv", "controller/trace.csv"):
            if not filecmp.cmp(os.path.join(d1, f), os.path.join(d2, f), shallow=False):
                fail("%s differs between two lockstep runs of the same scenario" % f)
        print("two 2 s lockstep runs of paper-case1: trace.csv, plant_trace.csv and the controller's trace.csv byte-identical")
    elif c == "case2":
        check_lockstep(a, "lockstep/case2", "case2", 6, must_stop=False)
    elif c == "cia402":
        s = check_lockstep(a, "lockstep/cia402", "cia402", 2, must_stop=False)
        # Boot by SDO over vcan0: each drive's boot as fj-sim's (phase, ticks, retries, SDO frames).
        ref = load(os.path.join(a.runs, "fj-sim", "lockstep-cia402", "summary.json"))  # check_lockstep's run
        hil_boot, sim_boot = s["firmware"].get("cia402_boot"), ref["firmware"].get("cia402_boot")
        if hil_boot is None or hil_boot != sim_boot:
            fail("the boots by SDO differ (HIL %s, fj-sim %s)" % (hil_boot, sim_boot))
        if any(b["phase"] != "done" or b["fault"] or b["sdo_frames_received"] == 0 for b in hil_boot):
            fail("a drive was not configured by SDO: %s" % hil_boot)
        print("every drive configured by SDO over vcan0 as in fj-sim: %s" % [
            {k: b[k] for k in ("node", "boot_ticks", "sdo_frames_sent", "sdo_frames_received", "retries")}
            for b in hil_boot])
        states = [d["cia402_state"] for d in s["plant"]["drives"]]
        # fj-controller's parting RPDOs (disable voltage, zero torque) and SYNC leave them off.
        if states != ["switch on disabled"] * len(states):
            fail("the CiA 402 drives were left in %s" % states)
        print("the CiA 402 drives were left in %s" % states)
    elif c == "iiwa14_cia402":
        # Seven CiA 402 drives booted over vcan0 from the bus file's EDS-derived tables: each
        # drive's boot as fj-sim's, every one configured, then the run (delay prediction on)
        # equals fj-sim's.
        s = check_lockstep(a, "lockstep/iiwa14-cia402", "iiwa14-cia402", 0.3, must_stop=False)
        check_law_arm(s, "adaptive", 7, 1)
        ref = load(os.path.join(a.runs, "fj-sim", "lockstep-iiwa14-cia402", "summary.json"))  # check_lockstep's run
        hil_boot, sim_boot = s["firmware"].get("cia402_boot"), ref["firmware"].get("cia402_boot")
        if hil_boot is None or hil_boot != sim_boot:
            fail("the boots by SDO differ (HIL %s, fj-sim %s)" % (hil_boot, sim_boot))
        if len(hil_boot) != 7 or any(b["phase"] != "done" or b["fault"] or b["sdo_frames_received"] == 0 for b in hil_boot):
            fail("not every drive was configured by SDO: %s" % hil_boot)
        print("seven drives configured by SDO over vcan0 as in fj-sim: %s" % [
            {k: b[k] for k in ("node", "boot_ticks", "sdo_frames_sent", "retries")} for b in hil_boot])
        # The motor feedback one SYNC old, predicted over as fj-sim's firmware path does.
        hil_d, sim_d = s.get("delay_compensation"), ref.get("delay_compensation")
        if hil_d is None or hil_d != sim_d or hil_d["mode"] != "predict" or hil_d["motor_age_ticks"] != 1:
            fail("the delay compensation differs or is off (HIL %s, fj-sim %s)" % (hil_d, sim_d))
    elif c == "cia402_stored":
        # cia402_boot: none: drives that stored the mapping; no SDO on either side.
        s = check_lockstep(a, "lockstep/cia402-stored", "cia402-stored", 0.3, must_stop=False)
        ref = load(os.path.join(a.runs, "fj-sim", "lockstep-cia402-stored", "summary.json"))  # check_lockstep's
        if "cia402_boot" in s["firmware"] or "cia402_boot" in ref["firmware"]:
            fail("a boot by SDO ran with cia402_boot: none (HIL %s, fj-sim %s)" % (
                s["firmware"].get("cia402_boot"), ref["firmware"].get("cia402_boot")))
        print("stored configuration: no boot by SDO, Run at tick %d in both" % s["firmware"]["boot_ticks"])
    elif c == "streamed":
        s = check_lockstep(a, "lockstep/streamed", "streamed", 2, must_stop=False)
        _, ref = fj_sim(a.fj_sim, a.runs, "streamed", 2, "lockstep-streamed")
        keys = ("accepted", "held", "late", "duplicate", "too_early", "frames_taken", "incomplete", "stale", "repeated")
        hil_st, sim_st = s.get("stream", {}), ref.get("stream", {})
        if not hil_st.get("over_bus") or any(hil_st.get(k) != sim_st.get(k) for k in keys):
            fail("stream counters differ (HIL %s, fj-sim %s)" % (hil_st, sim_st))
        if hil_st["accepted"] < 190 or hil_st["held"] != 0:
            fail("the stream did not arrive whole: %s" % hil_st)
        print("the waypoints came over vcan0 as over fj-sim's bus: %s" % {k: hil_st[k] for k in keys})
    elif c == "canfd":
        # The link encoders speak CAN FD: their frames cross vcan0 as FD frames (a classic socket
        # would not receive them, and the loop would never reach Run).
        check_lockstep(a, "lockstep/canfd", "canfd", 2, must_stop=False)
        print("paper-case1-streamed with CAN FD link-encoder frames: the HIL run equals fj-sim's")
    elif c == "iiwa14_torque_feedback":
        s = check_lockstep(a, "lockstep/iiwa14-tf", "iiwa14-tf", 1, must_stop=False)
        check_law_arm(s, "torque_feedback", 7, 1)
    elif c == "iiwa14_four_buses":
        s = check_lockstep(a, "lockstep/iiwa14-ap-4bus", "iiwa14-ap-4bus", 1, must_stop=False)
        check_law_arm(s, "adaptive_passivity", 7, 4)
        _, ref = fj_sim(a.fj_sim, a.runs, "iiwa14-ap-4bus", 1, "lockstep-iiwa14-ap-4bus")
        per_bus = [b["frames_transmitted"] for b in ref["firmware"]["buses"]]
        if len(per_bus) != 4 or min(per_bus) == 0:
            fail("fj-sim's firmware path did not use four buses: %s" % ref["firmware"]["buses"])
        print("fj-sim's four buses carried %s frames; the HIL run crossed %s" % (per_bus, s["hil"]["iface"]))
    elif c == "iiwa14_four_buses_predict":
        # delay_compensation: predict over the four buses: the controller predicted as fj-sim's
        # firmware path did (the same delays and horizon), and the run equals it at every tick.
        s = check_lockstep(a, "lockstep/iiwa14-predict", "iiwa14-predict", 0.5, must_stop=False)
        check_law_arm(s, "passivity_based", 7, 4)
        ref = load(os.path.join(a.runs, "fj-sim", "lockstep-iiwa14-predict", "summary.json"))  # check_lockstep's run
        hil_d, sim_d = s.get("delay_compensation"), ref.get("delay_compensation")
        if hil_d is None or hil_d != sim_d:
            fail("the delay compensation differs (HIL %s, fj-sim %s)" % (hil_d, sim_d))
        if hil_d["mode"] != "predict" or hil_d["horizon_substeps"] == 0 or min(hil_d["command_delay_s"]) <= 0:
            fail("nothing was predicted: %s" % hil_d)
        print("predicted as fj-sim: %s" % hil_d)
    elif c == "case2_adaptive_passivity":
        s = check_lockstep(a, "lockstep/case2-ap", "case2-ap", 3, must_stop=False)
        check_law_arm(s, "adaptive_passivity", 2, 1)
    elif c == "10khz":
        check_lockstep(a, "lockstep/case1-10khz", "case1-10khz", 0.5, must_stop=False)
    elif c == "silence":
        check_lockstep(a, "lockstep/silence", "silence", 2, must_stop=True, expect_codes=[200])
    elif c == "reboot":
        check_lockstep(a, "lockstep/reboot", "reboot", 2, must_stop=True)
    elif c == "glitch":
        check_lockstep(a, "lockstep/glitch", "glitch", 2, must_stop=True, expect_codes=[202])
    elif c in ("drop", "latency"):
        check_lockstep(a, "lockstep/" + c, c, 2)
        if c == "drop":
            _, s, _ = run_dir(a.runs, "lockstep/drop")
            dropped = s["plant"]["link_frames_dropped"]
            print("the plant's bus dropped %d link-encoder frames; the loop counted %d lost" % (
                dropped, s["loop"]["link_frames_lost"]))
            if dropped < 10 or s["loop"]["link_frames_lost"] == 0:
                fail("too few frames dropped to test (%d)" % dropped)
    elif c == "malformed":
        s = check_lockstep(a, "lockstep/malformed", "malformed", 2, must_stop=False)
        by = s["loop"]["frames_rejected_by_reason"]
        if s["loop"]["frames_rejected"] != 1 or by[WRONG_DLC] != 1:
            fail("expected exactly the one malformed frame rejected for its DLC: %d (%s)" % (
                s["loop"]["frames_rejected"], by))
        print("the malformed frame was rejected (wrong DLC), and nothing else")
    elif c == "sigint":
        check_sigint(a)
    elif c in ("dead_plant", "dead_controller"):
        check_dead_peer(a, c.split("_")[1])
    elif c in ("realtime_clean", "realtime_silence"):
        check_realtime(a, c.replace("_", "/"))
    else:
        fail("unknown check %s" % c)


if __name__ == "__main__":
    main()
