#!/usr/bin/env python3
"""Each law on paper-case1 with motor Coulomb friction: no friction, friction without
compensation, with the model's feed-forward exact and 30 % off (x0.7, x1.3), and torque_feedback
with its friction observer. Direct path, 1 kHz, 20 s, rms link error over the last 5 s (the
worse joint). Prints a Markdown table (docs/friction.md, docs/comparison.md "Friction").

Usage: friction_table.py FJ_SIM SCENARIO_DIR [--duration S] [--observer-rad-s W]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import yaml

# 3 % of the peak torque the frictionless passivity_based run commands on paper-case1 after its
# start transient (t >= 5 s): 6.32 N m (joint 1), 1.63 N m (joint 2).
COULOMB_NM = [0.19, 0.049]
LAWS = ["nonadaptive", "adaptive", "rigid_ct", "motor_pd", "singular_perturbation",
        "feedback_linearization", "passivity_based", "torque_feedback", "adaptive_passivity"]
PAPER_LAWS = ("nonadaptive", "adaptive")  # no feed-forward: their own classes


def run(fj_sim, doc, law, workdir, tag, duration):
    path = os.path.join(workdir, f"{law}-{tag}.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(doc, f)
    out = os.path.join(workdir, f"{law}-{tag}")
    cmd = [fj_sim, "--scenario", path, "--path", "direct", "--controller", law, "--out", out]
    if duration:
        cmd += ["--duration", str(duration)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    if s["diverged"]:
        return math.inf
    return max(s["rms_error_rad"])


def variant(base, law, friction, comp_scale=None, observer=0.0):
    doc = json.loads(json.dumps(base))
    if law == "adaptive":  # the paper's adaptive law needs its adaptation section
        adaptive = yaml.safe_load(open(os.path.join(SCENARIO_DIR, "paper-case2.yaml")))
        doc["controller"] = adaptive["controller"]
    if friction:
        doc.setdefault("plant", {})["motor_coulomb_Nm"] = COULOMB_NM
    ctl = doc["controller"]
    if comp_scale is not None:
        ctl["friction_compensation"] = {"motor_coulomb_Nm": [comp_scale * c for c in COULOMB_NM]}
    if observer > 0:
        ctl["friction_observer_rad_s"] = [observer, observer]
    return doc


def main():
    global SCENARIO_DIR
    ap = argparse.ArgumentParser()
    ap.add_argument("fj_sim")
    ap.add_argument("scenario_dir")
    ap.add_argument("--duration", type=float, default=0)
    ap.add_argument("--observer-rad-s", type=float, default=50)
    ap.add_argument("--laws", default=",".join(LAWS))
    a = ap.parse_args()
    SCENARIO_DIR = a.scenario_dir
    base = yaml.safe_load(open(os.path.join(a.scenario_dir, "paper-case1.yaml")))
    fmt = lambda v: "diverged" if math.isinf(v) else f"{v:.3g}"
    print("| law | no friction | friction, no compensation | feed-forward exact | feed-forward ×0.7 "
          "| feed-forward ×1.3 | feed-forward exact / no friction |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        rows = []
        for law in a.laws.split(","):
            r0 = run(a.fj_sim, variant(base, law, False), law, work, "none", a.duration)
            r1 = run(a.fj_sim, variant(base, law, True), law, work, "friction", a.duration)
            cells = [fmt(r0), fmt(r1)]
            best = math.inf  # the exact feed-forward's
            if law in PAPER_LAWS:
                cells += ["-", "-", "-"]
            else:
                for k in (1.0, 0.7, 1.3):
                    r = run(a.fj_sim, variant(base, law, True, k), law, work, f"ff{k}", a.duration)
                    best = min(best, r) if k == 1.0 else best
                    cells.append(fmt(r))
            ratio = "-" if math.isinf(best) else f"{best / r0:.2f}"
            print(f"| {law} | " + " | ".join(cells) + f" | {ratio} |", flush=True)
            if law == "torque_feedback" and a.observer_rad_s > 0:
                w = a.observer_rad_s
                ro0 = run(a.fj_sim, variant(base, law, False, None, w), law, work, "obs-none", a.duration)
                ro = run(a.fj_sim, variant(base, law, True, None, w), law, work, "obs", a.duration)
                cells = [fmt(ro0), fmt(ro)]
                rs = [run(a.fj_sim, variant(base, law, True, k, w), law, work, f"obs{k}", a.duration)
                      for k in (1.0, 0.7, 1.3)]
                cells += [fmt(r) for r in rs]
                print(f"| torque_feedback + observer {w:g} rad/s | " + " | ".join(cells) +
                      f" | {rs[0] / r0:.2f} (observer alone {ro / r0:.2f}, ff ×0.7 / ×1.3 "
                      f"{max(rs[1], rs[2]) / r0:.2f}) |", flush=True)

if __name__ == "__main__":
    main()
