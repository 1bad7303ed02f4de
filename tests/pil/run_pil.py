#!/usr/bin/python3
"""PIL test: runs a closed-loop image under QEMU and compares it with fj-sim (host, double).

Both run the firmware path: FirmwareLoop over CANSimple against simulated drives, link encoders
and the plant on the ideal wire. First the structure must agree exactly: the number of boot
ticks to Run, the loop's frame counts (received, accepted, sent; none rejected, lost, missed or
overrun), the loop's final state. Then two numeric comparisons, with the limits of pil_tolerances.json (which says why they are what they
are):
  - close: the first ticks of the trace, tick by tick (el_j, tau_j for each joint, k), where
    float and double runs must agree to accumulated rounding;
  - loose: the summary statistics of the whole run (rms and max |e_l| per joint, max |tau|,
    min |k|, k zero events), which stay close even where individual ticks around the k = 0
    events differ.
Writes OUT/comparison.json with every measured difference. --fj-sim is the host simulator to
compare with (CMake's FJ_HOST_SIM); a missing one is a failure, not a skip.
"""
import argparse
import csv
import json
import os
import subprocess

import armtools


def parse_image_output(text):
    summary, trace = None, []
    for line in text.splitlines():
        if line.startswith("PIL_SUMMARY "):
            summary = json.loads(line[len("PIL_SUMMARY "):])
        elif line.startswith("PIL_TRACE "):
            trace.append([float(v) for v in line.split()[1:]])
    return summary, trace


def rel_diff(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--machine", required=True)
    ap.add_argument("--icount-shift", type=int, default=0)
    ap.add_argument("--image", required=True)
    ap.add_argument("--fj-sim", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--duration", required=True)
    ap.add_argument("--tolerances", required=True)
    ap.add_argument("--tolerance-set", help="key in the tolerances file (default: the image's scalar)")
    ap.add_argument("--core", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    # The host reference is part of the test: without it nothing is compared, so that fails.
    if not (os.path.isfile(a.fj_sim) and os.access(a.fj_sim, os.X_OK)):
        armtools.fail(f"no host fj-sim at {a.fj_sim} to compare the image with. The cortex presets "
                      "compare against host-release's: build it first (`cmake --preset host-release "
                      "&& cmake --build --preset host-release --target fj-sim`; make test builds "
                      "the host presets before the cortex ones), or configure this preset with "
                      "-DFJ_HOST_SIM=/path/to/fj-sim")
    os.makedirs(a.out, exist_ok=True)
    status, out = armtools.run_qemu(a.qemu, a.machine, a.icount_shift, a.image)
    with open(os.path.join(a.out, "image_output.txt"), "w", encoding="utf-8") as f:
        f.write(out)
    summary, trace = parse_image_output(out)
    if summary is None:
        armtools.fail(f"no PIL_SUMMARY line (status {status}):\n{out[-3000:]}")
    if status != 0 or not summary["complete"]:
        armtools.fail(f"image run incomplete (status {status}): {summary.get('stop_reason')}")

    host_dir = os.path.join(a.out, "host")
    # The image runs the firmware path (FirmwareLoop, CAN, simulated drives and encoders), so the
    # host reference is fj-sim's firmware path, whatever path the scenario selects by default.
    subprocess.run([a.fj_sim, "--scenario", a.scenario, "--duration", a.duration, "--path", "firmware",
                    "--out", host_dir],
                   check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(host_dir, "summary.json"), encoding="utf-8") as f:
        host = json.load(f)
    with open(os.path.join(host_dir, "trace.csv"), encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    with open(a.tolerances, encoding="utf-8") as f:
        tol = json.load(f)[a.tolerance_set or summary["scalar"]]

    errors = []
    cmp = {"scenario": a.scenario, "core": a.core, "scalar": summary["scalar"],
           "image": summary, "host": {k: host[k] for k in (
               "ticks", "rms_error_rad", "max_abs_error_rad", "max_abs_torque_Nm", "min_abs_k",
               "k_zero_events")}}
    if summary["ticks"] != host["ticks"]:
        errors.append(f"ticks {summary['ticks']} != host {host['ticks']}")
    if host.get("path") != "firmware":
        errors.append(f"host ran path {host.get('path')!r}, not the firmware path")
    # Structure: the same boot and the same traffic, exactly. The image's counters cover the
    # whole run including the last tick; fj-sim's are read after the same number of ticks.
    fw, hfw = summary["firmware"], host.get("firmware", {})
    cmp["host"]["firmware"] = hfw
    for key in ("boot_ticks", "final_state", "latched_fault", "frames_received",
                "frames_accepted", "frames_sent"):
        if fw[key] != hfw.get(key):
            errors.append(f"firmware.{key}: image {fw[key]} != host {hfw.get(key)}")
    # Boot by SDO (hardware.cia402_boot: sdo): each drive's boot exactly as fj-sim's.
    if "cia402_boot" in hfw or "cia402_boot" in fw:
        if fw.get("cia402_boot") != hfw.get("cia402_boot"):
            errors.append(f"firmware.cia402_boot: image {fw.get('cia402_boot')} != host {hfw.get('cia402_boot')}")
    # The collision monitor in the loop (scenario interaction): the same events, tick for tick.
    if "interaction" in host or "interaction" in summary:
        hi, ii = host.get("interaction", {}), summary.get("interaction", {})
        cmp["host"]["interaction"] = hi
        for key in ("contact_events", "collision_events", "reactions", "events_dropped"):
            if ii.get(key) != hi.get(key):
                errors.append(f"interaction.{key}: image {ii.get(key)} != host {hi.get(key)}")
        # Every event's joint and level exactly, and a rising one (none -> contact -> collision)
        # at the same tick. A falling one may come tol["event_ticks"] ticks apart: the float
        # image's residual follows the host's within rounding amplified by the stiff arm, and a
        # release crosses a level at a slope where that is a tick.
        he, ie = hi.get("events", []), ii.get("events", [])
        order = {"none": 0, "contact": 1, "collision": 2}
        prev, bad = {}, len(he) != len(ie)
        for got, want in zip(ie, he):
            rising = order[want["level"]] > order[prev.get(want["joint"], "none")]
            prev[want["joint"]] = want["level"]
            slack = (0 if rising else tol.get("event_ticks", 0)) * summary["period_s"] + 1e-9
            bad = (bad or got["joint"] != want["joint"] or got["level"] != want["level"] or
                   abs(got["t_s"] - want["t_s"]) > slack)
        if bad:
            errors.append(f"interaction.events: image {ie} != host {he}")
    for key in ("frames_rejected", "send_busy", "send_error", "link_frames_lost", "missed_ticks",
                "bus_rx_overruns"):
        if fw[key] != 0:
            errors.append(f"firmware.{key} = {fw[key]} on the ideal wire, want 0")

    # Close: leading ticks.
    joints = summary.get("joints", 2)
    cols = [f"el_{j}" for j in range(1, joints + 1)] + [f"tau_{j}" for j in range(1, joints + 1)] + ["k"]
    n = min(len(trace), len(rows), tol["close_ticks"])
    worst = {c: 0.0 for c in cols}
    for i in range(n):
        if abs(trace[i][0] - float(rows[i]["t"])) > 1e-9:
            errors.append(f"trace row {i}: t {trace[i][0]} != host {rows[i]['t']}")
            break
        for j, c in enumerate(cols):
            worst[c] = max(worst[c], abs(trace[i][j + 1] - float(rows[i][c])))
    cmp["close_ticks"] = n
    cmp["close_max_abs_diff"] = worst
    if n < tol["close_ticks"]:
        errors.append(f"only {n} trace ticks to compare, want {tol['close_ticks']}")
    for c in cols:  # a limit per column, or one for every joint's ("el", "tau")
        limit = tol["close_abs"].get(c, tol["close_abs"].get(c.split("_")[0]))
        if worst[c] > limit:
            errors.append(f"first {n} ticks: max |diff| of {c} = {worst[c]:.3g} > {limit:.3g}")

    # Loose: summary statistics.
    loose = {}
    for key in ("rms_error_rad", "max_abs_error_rad", "max_abs_torque_Nm"):
        diffs = [rel_diff(x, y) for x, y in zip(summary[key], host[key])]
        loose[key] = diffs
        if max(diffs) > tol["summary_rel"][key]:
            errors.append(f"{key}: relative diff {max(diffs):.3g} > {tol['summary_rel'][key]:.3g} "
                          f"(image {summary[key]}, host {host[key]})")
    loose["min_abs_k"] = rel_diff(summary["min_abs_k"], host["min_abs_k"])
    if loose["min_abs_k"] > tol["summary_rel"]["min_abs_k"]:
        errors.append(f"min_abs_k: relative diff {loose['min_abs_k']:.3g}")
    dz = abs(summary["k_zero_events"] - host["k_zero_events"])
    loose["k_zero_events_abs"] = dz
    if dz > tol["k_zero_events_abs"]:
        errors.append(f"k_zero_events {summary['k_zero_events']} vs host {host['k_zero_events']}")
    cmp["summary_diff"] = loose
    cmp["plant_late_ticks"] = summary["plant_late_ticks"]
    cmp["passed"] = not errors
    with open(os.path.join(a.out, "comparison.json"), "w", encoding="utf-8") as f:
        json.dump(cmp, f, indent=2)
    print(json.dumps({k: cmp[k] for k in ("close_ticks", "close_max_abs_diff", "summary_diff",
                                          "plant_late_ticks")}, indent=2))
    if errors:
        armtools.fail("\n  ".join([f"{a.scenario} on {a.core} differs from the host:"] + errors))
    print(f"ok: {a.scenario} on {a.core} ({summary['scalar']}) matches the host run")


if __name__ == "__main__":
    main()
