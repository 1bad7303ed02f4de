#!/usr/bin/env python3
"""A long run of the paper's arm in float and in double: does the tracking decay with run time?

Runs `fj-sim --scenario paper-case1 --controller passivity_based --path firmware` with
`--scalar float` and `--scalar double` for about --duration seconds (default 24 h), thinning
trace.csv and keeping windows.csv (rms of e_l per 5 s over every tick). The duration is
20 s + a whole number of reference periods (2 pi s), so that the run's last 5 s sit at the same
phase of the sinusoid as its 15-20 s: the two windows are then comparable (windows at other
phases differ by up to +-30 % in double too).

Writes OUT/long_run.json and OUT/long_run.md:
  - rms of e_l over the last 5 s against 15-20 s, per joint, float and double;
  - the median window rms of the first and the last hour;
  - float / double per window (median, min, max): float decaying would grow it with time.
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import time


def windows(path):
    with open(os.path.join(path, "windows.csv")) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fj-sim", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--duration", type=float, default=86400.0)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    k = max(1, round((a.duration - 20.0) / (2 * math.pi)))
    duration = round(20.0 + 2 * math.pi * k, 3)
    runs = {}
    procs = {}
    t0 = time.time()
    for scalar in ("float", "double"):
        d = os.path.join(a.out, "long_" + scalar)
        cmd = [a.fj_sim, "--scenario", "paper-case1", "--controller", "passivity_based", "--path",
               "firmware", "--scalar", scalar, "--duration", str(duration), "--trace-every", "100000",
               "--out", d]
        procs[scalar] = (subprocess.Popen(cmd, stdout=subprocess.DEVNULL), d, cmd)
    for scalar, (p, d, cmd) in procs.items():
        if p.wait() != 0:
            sys.exit("long_run: %s failed" % " ".join(cmd))
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        if s["firmware"]["final_state"] != "Run":
            sys.exit("long_run: %s left Run: %s" % (scalar, s["diverged_reason"]))
        w = windows(d)
        early = [r for r in w if abs(r["t_start"] - 15.0) < 1e-9][0]
        joints = sorted(int(c.split("_")[-1]) for c in w[0] if c.startswith("rms_el_"))
        runs[scalar] = {
            "command": "fj-sim " + " ".join(cmd[1:-2]),
            "wall_time_s": s["wall_time_s"],
            "simulated_s": s["simulated_s"],
            "rms_last_5s_rad": s["rms_error_rad"],
            "rms_15_20s_rad": [early["rms_el_%d" % j] for j in joints],
            "median_window_rms_first_hour_rad": [
                statistics.median(r["rms_el_%d" % j] for r in w if 15 <= r["t_start"] < 3600) for j in joints],
            "median_window_rms_last_hour_rad": [
                statistics.median(r["rms_el_%d" % j] for r in w if r["t_start"] >= duration - 3600) for j in joints],
            "windows": w,
        }
    f, d = runs["float"]["windows"], runs["double"]["windows"]
    ratio = {}
    for j in (1, 2):
        r = [x["rms_el_%d" % j] / y["rms_el_%d" % j] for x, y in zip(f[3:], d[3:]) if y["rms_el_%d" % j] > 0]
        ratio[j] = {"median": statistics.median(r), "min": min(r), "max": max(r)}
    result = {"duration_s": duration, "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t0)),
              "float_over_double_window_rms": ratio}
    for scalar in runs:
        result[scalar] = {k: v for k, v in runs[scalar].items() if k != "windows"}
    with open(os.path.join(a.out, "long_run.json"), "w") as fh:
        json.dump(result, fh, indent=2)
    lines = ["# Long run: paper-case1, passivity_based, firmware path, %.0f s (%.1f h)" % (duration, duration / 3600),
             "", "| scalar | joint | rms 15-20 s [rad] | rms last 5 s [rad] | last / 15-20 | median window rms, first hour | last hour |",
             "|---|---|---|---|---|---|---|"]
    for scalar in ("float", "double"):
        r = result[scalar]
        for i in range(2):
            lines.append("| %s | %d | %.3g | %.3g | %.3f | %.3g | %.3g |" % (
                scalar, i + 1, r["rms_15_20s_rad"][i], r["rms_last_5s_rad"][i],
                r["rms_last_5s_rad"][i] / r["rms_15_20s_rad"][i], r["median_window_rms_first_hour_rad"][i],
                r["median_window_rms_last_hour_rad"][i]))
    lines.append("")
    for j in (1, 2):
        lines.append("float / double window rms, joint %d: median %.4f (min %.3f, max %.3f)" % (
            j, ratio[j]["median"], ratio[j]["min"], ratio[j]["max"]))
    lines.append("wall time: float %.0f s, double %.0f s" % (result["float"]["wall_time_s"], result["double"]["wall_time_s"]))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "long_run.md"), "w") as fh:
        fh.write(text)
    print(text)


if __name__ == "__main__":
    main()
