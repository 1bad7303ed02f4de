#!/usr/bin/env python3
"""Simulation speed of fj-sim: real-time factor = simulated s / wall s.

Method: each configuration runs REPEATS times and the median of summary.json's wall_time_s is
kept (fj-sim times simulate() itself: scenario built, loop run, trace recorded; not process start
nor the CSV write). Three series: each paper case at its own duration; paper-case1 at several
simulated durations (does cost grow linearly?); paper-case1 at several plant_substeps (RK4
steps per 1 ms control period), via variant YAML files that differ from paper-case1.yaml only in
that one line.

And against numpy (the goal: 500x): whole processes, timed from outside (start, YAML,
run, trace CSV written, exit), of `fj-sim --scenario paper-case1` on the direct and the firmware
path and of numpy_rk4.py, the same arm, law, rate, substeps and trace in plain numpy. The ratio
is reported only if numpy's trace matches fj-sim's direct-path trace (link angles within
1e-9 rad at every tick): otherwise the two did not do the same work.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def run(fj_sim, scenario, duration_s, out_dir, repeats):
    walls, summary = [], None
    for i in range(repeats):
        d = os.path.join(out_dir, f"r{i}")
        cmd = [fj_sim, "--scenario", scenario, "--out", d]
        if duration_s:
            cmd += ["--duration", str(duration_s)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        summary = json.load(open(os.path.join(d, "summary.json")))
        walls.append(summary["wall_time_s"])
    wall = statistics.median(walls)
    sim_s = summary["simulated_s"]
    return {"simulated_s": sim_s, "wall_time_s_median": wall, "wall_time_s_all": walls,
            "real_time_factor": sim_s / wall, "wall_us_per_simulated_ms": wall / sim_s * 1e3,
            "path": summary.get("path"), "diverged": summary.get("diverged"),
            "plant_substeps": summary["params"]["control"]["plant_substeps"]}


def process_wall_s(cmd, repeats):
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls), walls


def versus_numpy(fj_sim, out_dir, repeats, numpy_repeats):
    scenario = os.path.join(ROOT, "host_sim/scenarios/paper-case1.yaml")
    res = {"scenario": "paper-case1", "repeats_fj_sim": repeats, "repeats_numpy": numpy_repeats}
    for path in ("direct", "firmware"):
        d = os.path.join(out_dir, f"fj-sim-{path}")
        med, walls = process_wall_s([fj_sim, "--scenario", scenario, "--path", path, "--out", d], repeats)
        res[f"fj_sim_{path}_s"], res[f"fj_sim_{path}_s_all"] = med, walls
    d = os.path.join(out_dir, "numpy")
    med, walls = process_wall_s([sys.executable, os.path.join(HERE, "numpy_rk4.py"), "--scenario", scenario,
                                 "--out", d], numpy_repeats)
    res["numpy_s"], res["numpy_s_all"] = med, walls
    cols = ("ql_1", "ql_2")
    a = np.genfromtxt(os.path.join(d, "trace.csv"), delimiter=",", names=True)
    b = np.genfromtxt(os.path.join(out_dir, "fj-sim-direct", "trace.csv"), delimiter=",", names=True)
    res["max_abs_link_difference_rad"] = (float(max(np.abs(a[c] - b[c]).max() for c in cols))
                                          if a.shape == b.shape else float("inf"))
    res["same_work"] = res["max_abs_link_difference_rad"] <= 1e-9
    for path in ("direct", "firmware"):
        res[f"ratio_{path}"] = res["numpy_s"] / res[f"fj_sim_{path}_s"] if res["same_work"] else None
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fj-sim", default=os.path.join(ROOT, "build/host-release/host_sim/fj-sim"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--durations", default="5,10,20,40")
    ap.add_argument("--substeps", default="1,5,10,20,50")
    ap.add_argument("--substeps-duration", type=float, default=10.0)
    ap.add_argument("--numpy-repeats", type=int, default=3, help="numpy_rk4.py runs (10-20 s each)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    res = {"method": "median of fj-sim summary.json wall_time_s over repeats; RTF = simulated_s / wall",
           "repeats": a.repeats,
           "cases": {}, "duration_series": [], "substeps_series": []}
    for case in ("paper-case1", "paper-case2"):
        res["cases"][case] = run(a.fj_sim, case, None, os.path.join(a.out, case), a.repeats)
    for d in [float(x) for x in a.durations.split(",")]:
        r = run(a.fj_sim, "paper-case1", d, os.path.join(a.out, f"dur{d:g}"), a.repeats)
        res["duration_series"].append(r)
    base = open(os.path.join(ROOT, "host_sim/scenarios/paper-case1.yaml")).read()
    for n in [int(x) for x in a.substeps.split(",")]:
        text, k = re.subn(r"(?m)^(\s*plant_substeps:\s*)\d+", rf"\g<1>{n}", base)
        assert k == 1, "paper-case1.yaml: plant_substeps line not found"
        path = os.path.join(a.out, f"paper-case1-substeps{n}.yaml")
        open(path, "w").write(text)
        r = run(a.fj_sim, path, a.substeps_duration, os.path.join(a.out, f"sub{n}"), a.repeats)
        res["substeps_series"].append(r)
    res["versus_numpy"] = versus_numpy(a.fj_sim, os.path.join(a.out, "numpy"), a.repeats, a.numpy_repeats)
    json.dump(res, open(os.path.join(a.out, "sim_speed.json"), "w"), indent=1)
    for case, r in res["cases"].items():
        print(f"{case}: {r['simulated_s']:g} s simulated in {r['wall_time_s_median']:.3f} s, RTF {r['real_time_factor']:.1f}")
    v = res["versus_numpy"]
    print(f"numpy {v['numpy_s']:.2f} s, fj-sim direct {v['fj_sim_direct_s']:.3f} s, firmware {v['fj_sim_firmware_s']:.3f} s, "
          f"traces differ by {v['max_abs_link_difference_rad']:.1e} rad")


if __name__ == "__main__":
    main()
