#!/usr/bin/python3
"""Checks of the HIL runs made by hil_runs.sh (one check per ctest test).

  check_hil.py --runs DIR --check NAME [--fj-sim PATH] [--fj-replay PATH]

Exit 0: the check passed; 1: it failed (the reason is printed); 77: it cannot run (SKIPPED, with
the reason) - the runs are missing because the guest could not boot, for instance.
"""
import argparse
import json
import os
import subprocess
import sys

SKIP = 77
WRONG_DLC = 4  # fj::protocol::RejectReason::kWrongDlc
OUT_OF_RANGE = 6  # kOutOfRange


def load(path):
    with open(path) as f:
        return json.load(f)


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def skip(msg):
    print("SKIPPED: " + msg)
    sys.exit(SKIP)


def loop_line(s):
    l = s["loop"]
    return ("period error p50/p99/max %.0f/%.0f/%.0f us, execution p50/p99/max %.0f/%.0f/%.0f us, "
            "%d overruns (%d periods skipped), frames sent %d received %d rejected %d dropped %d, "
            "link frames lost %d, final %s fault %d" % (
                l["period_error"]["p50_us"], l["period_error"]["p99_us"], l["period_error"]["max_us"],
                l["execution_time"]["p50_us"], l["execution_time"]["p99_us"], l["execution_time"]["max_us"],
                l["overruns"], l["skipped_periods"], l["frames_sent"], l["frames_received"],
                l["frames_rejected"], l["frames_dropped"], l["link_frames_lost"], l["final_state"],
                l["latched_fault"]))


def tracking_tolerance(where):
    # rms/max link error over the last 5 s, per joint: |hil - fj-sim| <= abs + rel * fj-sim.
    # What differs from fj-sim's firmware path: the controller acts on measurements up to one
    # period plus the bus/scheduling delay old (fj-sim: the state at the tick), and late wakes
    # hold a torque longer than a period. Measured (docs/hil.md, runs of 2026-12-13): on the
    # host at 1 kHz see the doc; in the UML guest at 100 Hz, with wakes up to ~180 ms late,
    # the rms error differed from fj-sim's by up to ~40 % (table in docs/hil.md). The bounds
    # leave about 2x margin over what was measured; a controller that lost tracking (rms of
    # the order of the 0.5 rad amplitude) still fails.
    if where == "guest":
        return 0.01, 0.4
    return 0.002, 0.25


def check_tracking(a, s, where, fj_sim, runs, scenario=None, ref_name="fj-sim"):
    l = s["loop"]
    skipped_fraction = l["skipped_periods"] / max(1, l["run_ticks"])
    if where == "guest" and skipped_fraction > 0.02:
        # Measured: with 1.9 % of the periods skipped the guest run tracked within 20 % of
        # fj-sim; with 15 % skipped (the machine busier) the rms error was 3x fj-sim's. A run
        # whose loop did not hold its period says nothing about the controller.
        skip("the guest did not hold the loop period (%.1f %% of the periods skipped, period "
             "error p99 %.0f us): tracking not comparable; run on a host with vcan0" % (
                 100 * skipped_fraction, l["period_error"]["p99_us"]))
    if s["loop"]["final_state"] != "Run" or s["loop"]["latched_fault"] != 0 or s["loop"]["faults"]:
        fail("the run did not stay in Run: " + loop_line(s))
    ref_dir = os.path.join(runs, ref_name)
    scenario = scenario or os.path.join(runs, "scenario.yaml")
    subprocess.run([fj_sim, "--scenario", scenario, "--path", "firmware",
                    "--duration", str(s["duration_s"]), "--out", ref_dir], check=True)
    ref = load(os.path.join(ref_dir, "summary.json"))
    abs_tol, rel_tol = tracking_tolerance(where)
    print("where: %s; %s" % (where, loop_line(s)))
    ok = True
    # In the guest the 100 Hz loop chatters at the torque limits (docs/hil.md), and the peak of
    # that chatter depends on the guest's wake jitter: one CI run measured max |e_l| 0.585 rad
    # against fj-sim's 0.410 (+43 %) with the rms within 10 %. There the max is reported, and
    # only the rms is asserted; on a host both are.
    asserted = ("rms_error_rad",) if where == "guest" else ("rms_error_rad", "max_abs_error_rad")
    for key in ("rms_error_rad", "max_abs_error_rad"):
        for j, (h, r) in enumerate(zip(s[key], ref[key])):
            bound = abs_tol + rel_tol * r
            print("%s[%d]: hil %.6f fj-sim %.6f |diff| %.6f bound %.6f%s" % (
                key, j, h, r, abs(h - r), bound, "" if key in asserted else " (reported only)"))
            ok = ok and (abs(h - r) <= bound or key not in asserted)
    if not ok:
        fail("tracking differs from fj-sim's beyond the tolerance")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", required=True)
    ap.add_argument("--check", required=True,
                    choices=["tracking", "no_loss", "silence", "reboot", "drop", "malformed", "replay",
                             "latency", "glitch", "sigint"])
    ap.add_argument("--fj-sim")
    ap.add_argument("--fj-replay")
    a = ap.parse_args()
    run_name = {"tracking": "clean", "no_loss": "clean", "replay": "clean"}.get(a.check, a.check)
    d = os.path.join(a.runs, run_name)
    if not os.path.exists(os.path.join(d, "summary.json")):
        skip("no HIL run '%s' in %s (the hil_runs test did not run or could not start the guest)" % (run_name, a.runs))
    s = load(os.path.join(d, "summary.json"))
    p = load(os.path.join(d, "plant_summary.json"))
    where = open(os.path.join(a.runs, "where")).read().strip()
    l = s["loop"]
    print("%s run (%s): %s" % (run_name, where, loop_line(s)))

    if a.check == "tracking":
        check_tracking(a, s, where, a.fj_sim, a.runs)
    elif a.check == "no_loss":
        bad = {k: l[k] for k in ("frames_dropped", "send_busy", "send_error") if l[k] != 0}
        rejected = l["frames_rejected"]
        by = l["frames_rejected_by_reason"]
        if where == "guest" and rejected == by[OUT_OF_RANGE] and rejected <= 0.001 * l["frames_received"]:
            # The guest variant runs at 100 Hz with late wakes; the arm then briefly moves faster
            # than the link encoder's velocity field holds (|dql| > 32.767 rad/s, sent as
            # "invalid"), which the decoder rejects. Seen: 6 of 8232 frames. Reported, tolerated
            # up to 0.1 % there; on the host (1 kHz) no rejection is tolerated.
            print("tolerated in the guest: %d link frames rejected as out of range" % rejected)
        elif rejected != 0:
            bad["frames_rejected"] = (rejected, by)
        # A plant wake that skips periods publishes one encoder frame per joint for them, so
        # its sequence numbers jump: N gaps per skipped period, not frames lost in transport.
        joints = len(s["rms_error_rad"])
        if l["link_frames_lost"] > joints * p["skipped_periods"]:
            bad["link_frames_lost (beyond the plant's skipped periods x %d = %d)" % (
                joints, joints * p["skipped_periods"])] = l["link_frames_lost"]
        bad.update({"plant." + k: p[k] for k in ("frames_dropped", "frames_to_can_busy", "frames_to_can_error",
                                                  "frames_into_sim_busy", "socket_rx_overruns") if p[k] != 0})
        if l["frames_received"] < 1000:
            bad["frames_received (too few)"] = l["frames_received"]
        transport = {k: v for k, v in bad.items() if not k.startswith(("frames_rejected", "link_frames_lost"))}
        skipped_fraction = l["skipped_periods"] / max(1, l["run_ticks"])
        if bad and not transport and where == "guest" and skipped_fraction > 0.02 and \
                l["frames_rejected"] == l["frames_rejected_by_reason"][OUT_OF_RANGE]:
            skip("no frame lost in transport, but the guest did not hold the loop period (%.1f %% of "
                 "the periods skipped) and the arm outran the link encoder's velocity field: %s" % (
                     100 * skipped_fraction, bad))
        if bad:
            fail("losses or rejections without injection: %s" % bad)
    elif a.check == "silence":
        injected = p["faults_injected"]
        if not injected or injected[0]["fault"] != "silence":
            fail("the plant injected no silence: %s" % injected)
        first = l["faults"][0] if l["faults"] else {}
        if first.get("fault") != 200 or first.get("state") != "SafeStop":
            fail("expected SafeStop with fault 200 (feedback stale) first, got %s" % l["faults"])
        t = l["faults"][0]["t_s"]
        t0 = injected[0]["at_s"]
        if not (t0 - 0.05 <= t <= t0 + 0.5):
            fail("the safe stop came at %.3f s, the silence began at %.3f s" % (t, t0))
        print("silence at %.3f s -> SafeStop fault 200 at %.3f s" % (t0, t))
    elif a.check == "reboot":
        events = l["faults"]
        i3 = next((i for i, f in enumerate(events) if f["fault"] // 100 == 3), None)
        if i3 is None:
            fail("expected a drive fault (3xx) after the reboot, saw %s" % events)
        if l["recoveries_requested"] < 1 or not any(f["state"] == "Run" for f in events[i3 + 1:]):
            fail("expected the loop back in Run after the recovery: %s; %s" % (events, loop_line(s)))
        # Whether it stays in Run depends on how far the limp arm swung meanwhile (reported).
        print("faults %s, %d recovery requests, final state %s" % (l["faults"], l["recoveries_requested"], l["final_state"]))
    elif a.check == "drop":
        dropped = p["link_frames_dropped"]
        lost = l["link_frames_lost"]
        print("plant dropped %d frames (%d link encoder frames), skipped %d periods; controller counted "
              "%d link frames lost" % (p["frames_dropped"], dropped, p["skipped_periods"], lost))
        if dropped < 10:
            fail("the plant dropped too few frames to test (%d)" % dropped)
        # Link frames dropped before the controller's first ingest or after it stopped are not
        # seen as gaps: allow a few, and 10 % for drops of the same encoder in a row that a
        # 8-bit sequence counter still resolves - it does, so in practice they agree closely.
        joints = len(s["rms_error_rad"])
        if lost > dropped + joints * p["skipped_periods"] + 5 or lost < 0.9 * dropped - 5:
            fail("the controller's loss count %d does not match the plant's %d" % (lost, dropped))
    elif a.check == "malformed":
        by = l["frames_rejected_by_reason"]
        others = l["frames_rejected"] - by[WRONG_DLC]
        if where == "guest" and others == by[OUT_OF_RANGE] and others <= 0.001 * l["frames_received"]:
            print("tolerated in the guest: %d link frames rejected as out of range (see no_loss)" % others)
            others = 0
        if others != 0 or by[WRONG_DLC] != 1:
            fail("expected exactly the one cansend frame rejected for its DLC, got %d (%s)" % (l["frames_rejected"], by))
        print("the cansend frame 009#00000000 was rejected (wrong DLC), and nothing else")
    elif a.check == "replay":
        log = os.path.join(d, "run.log")
        if not os.path.exists(log) or os.path.getsize(log) == 0:
            fail("no candump log of the clean run")
        out = os.path.join(a.runs, "replay")
        subprocess.run([a.fj_replay, "--log", log, "--scenario", os.path.join(a.runs, "scenario.yaml"), "--out", out],
                       check=True)
        r = load(os.path.join(out, "summary.json"))
        print("replay: %s; frames fed %d of %d (%d host commands not fed)" % (
            r["path"], r["replay"]["frames_fed"], r["replay"]["log_frames"], r["replay"]["host_frames_not_fed"]))
        if r["path"] != "replay" or r["loop"]["run_ticks"] == 0:
            fail("the replay did not reach Run: %s" % r["loop"])
        # The same recorded frames get the same verdicts (candump may miss a frame or two).
        if abs(r["loop"]["frames_rejected"] - l["frames_rejected"]) > 2 + 0.005 * l["frames_rejected"]:
            fail("the replay rejected %d frames, the live run %d" % (r["loop"]["frames_rejected"], l["frames_rejected"]))
        # The replay sees the recorded link angles, ticking on the log's clock instead of the live
        # wakes: the measured tracking error must agree closely with the live run's - when the
        # live loop held its period. One that skipped periods has no trace rows (and no torque
        # updates) where the replay has them; measured in a loaded guest (2026-12-13 12:05):
        # 80 of 2000 periods skipped, max |e_l| of the replay beyond the bound. As in
        # `tracking`, such a run says nothing about this comparison.
        skipped_fraction = l["skipped_periods"] / max(1, l["run_ticks"])
        if where == "guest" and skipped_fraction > 0.02:
            skip("the replay reached Run and rejected the same frames, but the live guest loop "
                 "skipped %.1f %% of its periods: tracking not comparable" % (100 * skipped_fraction))
        # In the guest a live loop that skipped a few periods (< 2 %) lacks trace rows the
        # replay has; the rms barely moves, the max of a chattering loop can: there only the rms
        # is asserted (as in `tracking`).
        asserted = ("rms_error_rad",) if where == "guest" else ("rms_error_rad", "max_abs_error_rad")
        for key in ("rms_error_rad", "max_abs_error_rad"):
            for j, (h, q) in enumerate(zip(s[key], r[key])):
                bound = 0.002 + 0.1 * h
                print("%s[%d]: live %.6f replay %.6f bound %.6f%s" % (
                    key, j, h, q, bound, "" if key in asserted else " (reported only)"))
                if abs(h - q) > bound and key in asserted:
                    fail("replayed tracking differs from the live run's")
    elif a.check == "latency":
        injected_us = p["latency_us"]
        if injected_us <= 0:
            fail("the plant added no latency (latency_us %s)" % injected_us)
        # The reference is fj-sim's firmware path with the same latency on its simulated bus.
        # The paper's law is very sensitive to delay at low rates (docs/hil.md: at 100 Hz a
        # 2 ms latency already drives it into torque-limit chatter that the deflection check
        # stops): the HIL run must end the way the simulation does - both safe-stopped by the
        # deflection check, or both in Run with the tracking of `tracking`.
        text = open(os.path.join(a.runs, "scenario.yaml")).read()
        if "bus_latency_us: 0\n" not in text:
            fail("scenario.yaml has no 'bus_latency_us: 0' line to replace")
        text = text.replace("bus_latency_us: 0\n", "bus_latency_us: %d\n" % injected_us)
        scenario = os.path.join(a.runs, "scenario-latency.yaml")
        with open(scenario, "w") as f:
            f.write(text)
        print("latency %d us added to every frame (%.0f %% of the period)" % (
            injected_us, 100 * injected_us * 1e-6 / s["params"]["control"]["period_s"]))
        ref_dir = os.path.join(a.runs, "fj-sim-latency")
        subprocess.run([a.fj_sim, "--scenario", scenario, "--path", "firmware", "--duration",
                        str(s["duration_s"]), "--out", ref_dir], check=True)
        ref = load(os.path.join(ref_dir, "summary.json"))
        ref_fw = ref["firmware"]
        print("fj-sim with the latency: %d ticks, final %s, fault %d, rms %s" % (
            ref["ticks"], ref_fw["final_state"], ref_fw["latched_fault"], ref["rms_error_rad"]))
        if ref_fw["final_state"] == "Run":
            check_tracking(a, s, where, a.fj_sim, a.runs, scenario, "fj-sim-latency")
        else:
            # The HIL loop has the transport's delay on top, so it is at least as unstable: it
            # must be stopped too, by the deflection check or by what the same instability
            # causes first in a live run (link frames rejected for an out-of-range velocity
            # while the arm spins: stale feedback, 200).
            first = l["faults"][0] if l["faults"] else {}
            if ref_fw["latched_fault"] != 202 or first.get("fault") not in (202, 200) or \
                    first.get("state") != "SafeStop":
                fail("fj-sim stopped with fault %d, the HIL run's first fault is %s" % (
                    ref_fw["latched_fault"], l["faults"]))
            print("both stopped: HIL SafeStop %d at %.2f s, fj-sim SafeStop 202 at %.2f s" % (
                first["fault"], first["t_s"], ref["ticks"] * s["params"]["control"]["period_s"]))
    elif a.check == "glitch":
        injected = p["faults_injected"]
        if not injected or injected[0]["fault"] != "encoder_glitch":
            fail("the plant injected no encoder glitch: %s" % injected)
        first = l["faults"][0] if l["faults"] else {}
        if first.get("fault") != 202 or first.get("state") != "SafeStop":
            fail("expected SafeStop with fault 202 (deflection out of range) first, got %s" % l["faults"])
        t, t0 = first["t_s"], injected[0]["at_s"]
        # The glitched frame reaches the next tick: within a period plus the transport, and
        # the guest's wake-up delays (up to ~0.2 s measured, docs/hil.md).
        if not (t0 - 0.05 <= t <= t0 + 0.5):
            fail("the safe stop came at %.3f s, the glitch at %.3f s" % (t, t0))
        if l["final_state"] != "SafeStop":
            fail("expected the loop to stay in SafeStop (no resume requested), final %s" % l["final_state"])
        print("encoder glitch at %.3f s -> SafeStop fault 202 at %.3f s" % (t0, t))
    elif a.check == "sigint":
        if not l["interrupted"]:
            fail("fj-controller did not report the interruption: %s" % loop_line(s))
        run_s = l["run_ticks"] * s["params"]["control"]["period_s"]
        if not (0.5 < run_s < 10):
            fail("expected a run cut short by SIGINT 3 s after start, ran %.2f s of 30" % run_s)
        # The parting frames: zero torque and Set_Axis_State idle to every drive; the plant,
        # still running, shows the drives idle, without error and without a watchdog expiry.
        for j, dr in enumerate(p["drives"]):
            if dr["axis_state"] != 1 or dr["axis_error"] != 0 or dr["watchdog_expiries"] != 0:
                fail("drive %d left in axis_state %d, axis_error %#x, %d watchdog expiries" % (
                    j, dr["axis_state"], dr["axis_error"], dr["watchdog_expiries"]))
        if l["final_state"] != "Run" or l["faults"]:
            fail("the loop was not in Run when interrupted: %s" % loop_line(s))
        print("SIGINT after %.2f s of Run: summary written, both drives idle without error" % run_s)
    print("PASS")


if __name__ == "__main__":
    main()
