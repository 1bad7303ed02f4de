#!/usr/bin/env python3
"""What a run costs from Python against the same run of fj-sim (docs/python.md).

paper-case1 for 20 s on the direct and the firmware path, REPEATS times each, alternating:
  - fj-sim: the whole process (start, YAML, run, trace.csv and summary.json written, exit);
  - python: a whole `python3 -c` process that imports flexjoint and calls simulate() (the trace
    handed over as numpy arrays), timed the same way from outside;
  - in_process: simulate() alone, timed inside that process.
Medians are kept; ratio = python / fj-sim. Writes OUT/python_cost.json.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

SNIPPET = r"""
import json, sys, time
import flexjoint as fj
t = time.perf_counter()
run = fj.simulate("paper-case1", path=sys.argv[1], duration=float(sys.argv[2]))
print(json.dumps({"in_process_s": time.perf_counter() - t, "rows": len(run.trace["t"])}))
"""


def timed(cmd, env=None):
    t = time.perf_counter()
    p = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env)
    return time.perf_counter() - t, p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fj-sim", required=True)
    ap.add_argument("--python-dir", required=True, help="the build tree's python/ (PYTHONPATH)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--duration", type=float, default=20.0)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    env = dict(os.environ, PYTHONPATH=a.python_dir)
    result = {"scenario": "paper-case1", "duration_s": a.duration, "repeats": a.repeats, "paths": {}}
    for path in ("direct", "firmware"):
        tool, py, inproc = [], [], []
        for i in range(a.repeats):
            w, _ = timed([a.fj_sim, "--scenario", "paper-case1", "--path", path, "--duration", str(a.duration),
                          "--out", os.path.join(a.out, "fj-sim-" + path)])
            tool.append(w)
            w, out = timed(["/usr/bin/python3", "-c", SNIPPET, path, str(a.duration)], env)
            py.append(w)
            r = json.loads(out)
            inproc.append(r["in_process_s"])
        m = {"fj_sim_process_s": statistics.median(tool), "python_process_s": statistics.median(py),
             "python_in_process_s": statistics.median(inproc), "rows": r["rows"]}
        m["ratio_process"] = m["python_process_s"] / m["fj_sim_process_s"]
        m["ratio_in_process"] = m["python_in_process_s"] / m["fj_sim_process_s"]
        result["paths"][path] = m
        print("%-8s fj-sim %.3f s, python %.3f s (simulate() %.3f s): %.2fx (%.2fx)" % (
            path, m["fj_sim_process_s"], m["python_process_s"], m["python_in_process_s"],
            m["ratio_process"], m["ratio_in_process"]))
    with open(os.path.join(a.out, "python_cost.json"), "w") as f:
        json.dump(result, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
