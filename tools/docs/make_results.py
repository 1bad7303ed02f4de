#!/usr/bin/python3
"""Writes the results files of docs/results/ that come from short fj-sim runs (seconds each),
then tools/docs/fill_tables.py puts them into the docs.

    tools/docs/make_results.py [--bin build/host-release/host_sim] [--check] [NAME...]

NAME is one of the producers below (default: all): drives, delay, interaction, reproduction,
reactions, delay_margin, friction, robots, firmware_path, collision_replay,
adaptive_passivity_runs, friction_observer (fj-sim runs, 55 s in all); identify
(tools/bench/identify_proof.sh, 17 s); excite (fj-excite, 15 s); observer, impedance, mujoco and
candump (the lines tests print); codegen (fj-chain-codegen's operation counts); target (reads
the committed `make bench` results). Each runs its commands in a temporary directory and writes
docs/results/NAME.json with the commands, the values it took and the tables they fill. --check reruns the short ones and compares the tables as printed
(exit 1 when one moved). Exit status 2 when a run fails or its output lacks a value.
"""
import argparse
import csv
import json
import math
import os
import re
import shlex
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class RunFailed(Exception):
    pass


class Runner:
    def __init__(self, bin_dir, tmp):
        self.bin_dir, self.tmp, self.commands, self.n = bin_dir, tmp, [], 0

    def sim(self, *args):
        """Runs fj-sim with ARGS; returns (summary, out dir)."""
        self.n += 1
        out = os.path.join(self.tmp, f"run{self.n}")
        cmd = [os.path.join(self.bin_dir, "fj-sim"), *args, "--out", out]
        shown = "fj-sim " + " ".join(shlex.quote(a) for a in args).replace(self.tmp, "$TMP")
        self.commands.append(shown)
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if p.returncode != 0 or not os.path.exists(os.path.join(out, "summary.json")):
            raise RunFailed(f"{shown}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
        with open(os.path.join(out, "summary.json")) as f:
            return json.load(f), out


def rms(summary):
    return summary["rms_error_rad"]


def drives(r):
    runs = [("CANSimple (`paper-case1`, firmware path)", ["--scenario", "paper-case1", "--path", "firmware"]),
            ("CiA 402 (`paper-case1-cia402`)", ["--scenario", "paper-case1-cia402", "--path", "firmware"])]
    rows = []
    for label, args in runs:
        s, _ = r.sim(*args)
        rows.append([label, *rms(s)])
    return {"source": "summary.json rms_error_rad: link rms error over the last error_window_s (5 s) of 20 s",
            "tables": {"drives-measured": {
                "doc": "docs/drives.md",
                "columns": [{"header": "drives"}, {"header": "link 1", "format": "{:.6g} rad"},
                            {"header": "link 2", "format": "{:.6g} rad"}],
                "rows": rows}}}


def delay(r):
    laws = ["passivity_based", "torque_feedback", "adaptive_passivity"]
    rows = []
    for law in laws:
        row = [law]
        for args in (["--scenario", "iiwa14-move"],
                     ["--scenario", "iiwa14-four-buses-predict", "--delay-compensation", "none"],
                     ["--scenario", "iiwa14-four-buses-predict"]):
            s, _ = r.sim(*args, "--controller", law)
            fw = s.get("firmware") or {}
            if s["simulated_s"] < s["duration_s"]:
                row.append(f"stops at {s['simulated_s']:.2g} s (fault {fw.get('latched_fault')})")
            else:
                row.append(rms(s))
        rows.append(row)
    cia = []
    for label, args in (("direct path (`fj-sim --scenario paper-case1 --path direct`)",
                         ["--scenario", "paper-case1", "--path", "direct"]),
                        ("CiA 402 (`fj-sim --scenario paper-case1-cia402`)",
                         ["--scenario", "paper-case1-cia402"]),
                        ("CiA 402 with prediction (`... --delay-compensation predict`)",
                         ["--scenario", "paper-case1-cia402", "--delay-compensation", "predict"])):
        s, _ = r.sim(*args)
        cia.append([label, *rms(s)])
    seven = {"format": "{:.1e}"}
    return {"source": "summary.json rms_error_rad (last error_window_s, 5 s); a run that stopped: "
                      "simulated_s and firmware.latched_fault",
            "tables": {
                "delay-iiwa-four-buses": {
                    "doc": "docs/delay.md",
                    "columns": [{"header": "law"},
                                dict(seven, header="direct path (`iiwa14-move`)"),
                                dict(seven, header="four buses, no prediction"),
                                dict(seven, header="four buses, prediction")],
                    "rows": rows},
                "delay-paper-cia402": {
                    "doc": "docs/delay.md",
                    "columns": [{"header": ""}, {"header": "link 1", "format": "{:.2e}"},
                                {"header": "link 2", "format": "{:.2e}"}],
                    "rows": cia}}}


def same(v):
    """One per-joint setting as the docs give it: the value when every joint has it."""
    v = v if isinstance(v, list) else [v]
    if len(set(v)) != 1:
        return " / ".join(f"{x:g}" for x in v)
    return f"{v[0]:g}"


def interaction(r):
    described = [
        ("paper-case1-collision", "paper's arm, nonadaptive, direct (exact states)",
         "joint 0 meets a wall at 0.7 rad, at 1.13 rad/s"),
        ("three_joint-collision", "3-joint arm, direct", "joint 1 meets a wall"),
        ("iiwa14-collision", "iiwa, passivity_based, direct", "joint 1 meets a wall at 0.1 rad, at 0.40 rad/s"),
        ("iiwa14-impact", "iiwa, firmware path at 1 kHz, 2^17-count link encoders, reported link velocity",
         "10 N m step on joint 1 at 1.5 s, mid-move"),
    ]
    rows = []
    for name, arm, contact in described:
        s, out = r.sim("--scenario", name)
        inter = s.get("interaction") or {}
        ia = s["params"].get("interaction") or {}
        collisions = [e for e in inter.get("events", []) if e["level"] == "collision"]
        if not collisions:
            raise RunFailed(f"{name}: no collision event in summary.json")
        with open(os.path.join(out, "trace.csv")) as f:
            rd = csv.DictReader(f)
            ext = sorted(k for k in rd.fieldnames if k.startswith("tau_ext_"))
            res = sorted(k for k in rd.fieldnames if k.startswith("r_"))
            onset, largest = None, [0.0] * len(res)
            for row in rd:
                if any(float(row[k]) != 0.0 for k in ext):
                    onset = float(row["t"])
                    break
                largest = [max(m, abs(float(row[k]))) for m, k in zip(largest, res)]
        if onset is None:
            raise RunFailed(f"{name}: no row with a non-zero tau_ext")
        delay_ms = (collisions[0]["t_s"] - onset) * 1e3
        joint = collisions[0]["joint"]
        others = [v for i, v in enumerate(largest) if i != joint]
        worst = max(largest)
        gain = ia.get("observer_gain_per_s")
        levels = (ia.get("contact_threshold_Nm"), ia.get("collision_threshold_Nm"))
        k_o = f"{same(gain)} 1/s, " + " / ".join(same(v) for v in levels) + " N m"
        if name == "iiwa14-impact":  # a step, not a wall: the joint it hits carries the lead residual
            rows.append([f"`{name}`", arm, contact, k_o, {"value": delay_ms, "format": "**{:.0f} ms**"},
                         joint, {"value": largest[joint], "format": "{:.2f} N m (joint " + str(joint) + ")"}])
        else:
            rows.append([f"`{name}`", arm, contact, k_o, delay_ms, joint, worst])
        rows[-1].append(max(others) if others else None)
    table = {"doc": "docs/interaction.md",
             "columns": [{"header": "Scenario"}, {"header": "Arm, path, sensors"}, {"header": "Contact"},
                         {"header": "K_O, contact / collision"}, {"header": "Delay", "format": "{:.0f} ms"},
                         {"header": "Joint", "format": "{:d}"},
                         {"header": "Largest \\|r\\| before the onset", "format": "{:.1e} N m"}],
             "rows": [row[:-1] for row in rows]}
    return {"source": "summary.json interaction.events (the first collision) and trace.csv (the first row "
                      "with a non-zero tau_ext_i is the onset; |r_i| before it); observer gain and "
                      "thresholds from summary.json params.interaction",
            "other_joints_max_abs_r_before_onset_Nm": {row[0].strip("`"): row[-1] for row in rows},
            "tables": {"interaction-detection-delay": table}}


def reproduction(r):
    rows = []
    for case, label in ((1, "1, nonadaptive"), (2, "2, adaptive")):
        s, _ = r.sim("--scenario", f"paper-case{case}", "--path", "firmware")
        rows.append([label, s["rms_error_rad"], s["max_abs_error_rad"], s["max_abs_torque_Nm"], s["min_abs_k"],
                     [s["k_zero_events"], s["ticks"]], s["k_energy_deficit"], "yes" if s["diverged"] else "no"])
    vec = {"format": "{:.3g}", "template": "[{0}, {1}]"}
    return {"source": "summary.json of each run (20 s; errors over the last error_window_s, 5 s)",
            "tables": {"reproduction-results": {
                "doc": "docs/reproduction.md",
                "columns": [{"header": "case"}, dict(vec, header="rms e_l [rad]"),
                            dict(vec, header="max abs e_l [rad]"), dict(vec, header="max abs τ [N m]"),
                            {"header": "min abs k", "format": "{:.1e}"},
                            {"header": "ticks with the k = 0 rule", "format": "{:d}", "template": "{0} of {1}"},
                            {"header": "k energy deficit", "format": "{:.3g}"}, {"header": "diverged"}],
                "rows": rows}}}


def reactions(r):
    """tools/interaction/reaction_table.py's tables, kept verbatim (it prints Markdown)."""
    tables = {}
    for name in ("three_joint-collision", "iiwa14-collision"):
        tool = ["/usr/bin/python3", "tools/interaction/reaction_table.py", "--fj-sim",
                os.path.join(r.bin_dir, "fj-sim"), "--scenario", f"host_sim/scenarios/{name}.yaml",
                "--duration-s", "4"]
        shown = " ".join(tool[:3] + ["build/host-release/host_sim/fj-sim"] + tool[4:])
        r.commands.append(shown)
        p = subprocess.run(tool, capture_output=True, text=True, cwd=ROOT)
        if p.returncode != 0:
            raise RunFailed(f"{shown}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
        rel = f"docs/results/reactions/{name}.md"
        os.makedirs(os.path.join(ROOT, os.path.dirname(rel)), exist_ok=True)
        with open(os.path.join(ROOT, rel), "w") as f:
            f.write(p.stdout)
        tables[f"interaction-reactions-{name}"] = {"doc": "docs/interaction.md", "kind": "verbatim", "file": rel}
    return {"source": "reaction_table.py's Markdown, verbatim (one fj-sim run per reaction, 4 s)",
            "tables": tables}


def delay_margin(r):
    """tools/bench/delay_margin.py's largest stable gain scales (about 45 s of fj-sim runs)."""
    out = os.path.join(r.tmp, "margin.json")
    tool = ["/usr/bin/python3", "tools/bench/delay_margin.py", os.path.join(r.bin_dir, "fj-sim"), "--out", out]
    r.commands.append("/usr/bin/python3 tools/bench/delay_margin.py build/host-release/host_sim/fj-sim")
    p = subprocess.run(tool, capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        raise RunFailed(f"delay_margin.py: exit {p.returncode}: {p.stderr.strip()[-400:]}")
    with open(out) as f:
        data = json.load(f)
    top = max(data["scales"])
    arm_label = {"paper": "paper's, nonadaptive (paper-case1 gains)",
                 "paper_pb": "paper's, passivity_based (passivity_based-paper gains)",
                 "iiwa": "iiwa, passivity_based (iiwa14-move gains)"}
    wire_label = {"ideal": "ideal", "cansimple": "CANSimple", "cia402": "CiA 402"}

    def scale(v):
        s_ = v["largest_stable_scale"]
        if s_ is None:
            return f"< {min(data['scales']):g}"
        return f"≥ {s_:g}" if s_ == top else {"value": s_, "format": "{:g}"}

    rows, seen = [], set()
    for row in data["rows"]:
        first = row["arm"] not in seen
        seen.add(row["arm"])
        rows.append([arm_label[row["arm"]] if first else "", wire_label[row["wire"]],
                     scale(row["none"]), scale(row["predict"])])
    return {"source": "delay_margin.py --out: largest_stable_scale per arm, wire and mode (5 s runs at "
                      "scales " + ", ".join(f"{x:g}" for x in data["scales"]) + ")",
            "delay_margin": data,
            "tables": {"delay-margin": {
                "doc": "docs/delay.md",
                "columns": [{"header": "arm, law"}, {"header": "wire"}, {"header": "no prediction"},
                            {"header": "prediction"}],
                "rows": rows}}}


def friction(r):
    """tools/friction/friction_table.py's table, kept verbatim (it prints Markdown; 5 s)."""
    tool = ["/usr/bin/python3", "tools/friction/friction_table.py", os.path.join(r.bin_dir, "fj-sim"),
            "host_sim/scenarios", "--observer-rad-s", "200"]
    r.commands.append("/usr/bin/python3 tools/friction/friction_table.py build/host-release/host_sim/fj-sim "
                      "host_sim/scenarios --observer-rad-s 200")
    p = subprocess.run(tool, capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        raise RunFailed(f"friction_table.py: exit {p.returncode}: {p.stderr.strip()[-400:]}")
    rel = "docs/results/friction/table.md"
    os.makedirs(os.path.join(ROOT, os.path.dirname(rel)), exist_ok=True)
    with open(os.path.join(ROOT, rel), "w") as f:
        f.write(p.stdout)
    return {"source": "friction_table.py's Markdown, verbatim (paper-case1, direct path, 20 s, rms link "
                      "error over the last 5 s, the worse joint)",
            "tables": {"comparison-friction": {"doc": "docs/comparison.md", "kind": "verbatim", "file": rel}}}


def robots(r):
    """The worst joint's rms over 5 s per law on the two URDF arms (18 runs, about 6 s)."""
    laws = [("passivity_based, gains by the rule below", "move", []),
            ("torque_feedback, default gains", "move", ["--controller", "torque_feedback"]),
            ("adaptive_passivity, default gains, from θ̂ = 0 (K, J exact)", "move",
             ["--controller", "adaptive_passivity"]),
            ("nonadaptive (paper), Section 5 gains", "nonadaptive", []),
            ("adaptive (paper), Section 5 gains, r = 3000, firmware path (`*-adaptive`)", "adaptive", []),
            ("feedback_linearization, default gains", "move", ["--controller", "feedback_linearization"]),
            ("motor_pd, default gains", "move", ["--controller", "motor_pd"])]

    def worst(v):  # the docs' style: two digits, scientific below 0.1 rad
        return {"value": v, "format": "{:.2g} rad" if v >= 0.1 else "{:.1e} rad"}

    rows, raw = [], {}
    for label, suffix, extra in laws:
        row = [label]
        for arm in ("iiwa14", "three_joint"):
            s, _ = r.sim("--scenario", f"{arm}-{suffix}", *extra)
            if s["diverged"]:
                raise RunFailed(f"{arm}-{suffix} {' '.join(extra)}: diverged")
            raw[f"{arm}-{suffix} {' '.join(extra)}".strip()] = s["rms_error_rad"]
            row.append(worst(max(s["rms_error_rad"])))
        rows.append(row)
    row = ["rigid_ct, singular_perturbation, default gains"]
    for arm in ("iiwa14", "three_joint"):
        ends, limit = [], None
        for law in ("rigid_ct", "singular_perturbation"):
            s, _ = r.sim("--scenario", f"{arm}-move", "--controller", law)
            if not s["diverged"]:
                raise RunFailed(f"{arm}-move --controller {law}: did not diverge")
            ends.append(s["simulated_s"])
            limit = s["params"]["divergence_threshold_rad"]
        raw[f"{arm}-move rigid_ct, singular_perturbation: diverged at s"] = ends
        row.append(f"diverge (error above {limit:g} rad within {math.ceil(max(ends)):d} s)"
                   if arm == "iiwa14" else "diverge")
    rows.append(row)
    return {"source": "summary.json max(rms_error_rad) over the 5 s run; diverged and simulated_s",
            "rms_error_rad": raw,
            "tables": {"robots-laws": {
                "doc": "docs/robots.md",
                "columns": [{"header": "law"}, {"header": "iiwa14 (7 joints)"}, {"header": "three_joint (3 joints)"}],
                "rows": rows}}}


def target(r):
    """robots.md's target tables from the committed `make bench` results (no run of its own)."""
    src = "docs/results/bench/results.md"
    r.commands.append(f"(reads {src}, written by make bench and tools/bench/paste_results.py)")
    path = os.path.join(ROOT, src)
    try:
        cost = {(row["core (machine)"].split()[0], row["scenario"]): row
                for row in bench_rows(path, "Target cost")}
        image = {(row["core"], row["scenario"]): row for row in bench_rows(path, "The image against the host")}
        stack_key = "tick stack B, incl. the 108 B exception frame (budget)"
        stack = {(row["core"], row["image"]): row[stack_key]
                 for row in bench_rows(path, "Budgets") if stack_key in row}
    except (OSError, KeyError) as e:
        raise RunFailed(f"{src}: {e}")
    clock = {"cortex-m7": 400e6, "cortex-m4f": 168e6}
    core_label = {"cortex-m7": "M7, double", "cortex-m4f": "M4F, float"}

    def ins(core, scenario, key="instructions/tick mean"):
        try:
            return int(cost[(core, scenario)][key])
        except KeyError:
            raise RunFailed(f"{src}: no target cost row for {core} {scenario}")

    laws = []
    for core, arm, law, label in (("cortex-m7", "iiwa14 (7)", "lbr_iiwa14-adaptive", "adaptive (70 parameters)"),
                                  ("cortex-m7", "iiwa14 (7)", "lbr_iiwa14-passivity_based", "passivity_based"),
                                  ("cortex-m7", "iiwa14 (7)", "lbr_iiwa14-adaptive_passivity", "adaptive_passivity (70 parameters)"),
                                  ("cortex-m4f", "three_joint (3)", "three_joint_arm-adaptive", "adaptive"),
                                  ("cortex-m4f", "three_joint (3)", "three_joint_arm-passivity_based", "passivity_based"),
                                  ("cortex-m4f", "three_joint (3)", "three_joint_arm-adaptive_passivity", "adaptive_passivity")):
        n = ins(core, f"fj-chain-{law}")
        laws.append([core_label[core], arm, label, n,
                     {"value": n / clock[core] * 1e3, "format": "{:.2f} ms at " + f"{clock[core] / 1e6:.0f} MHz"}])
    n = ins("cortex-m7", "paper-case2")
    laws.append([core_label["cortex-m7"], "paper's two-link, hand-written model", "adaptive, whole firmware loop", n,
                 {"value": n / clock["cortex-m7"] * 1e6, "format": "{:.1f} µs"}])
    loops = []
    for core, arm, scenario, tol in (("cortex-m7", "iiwa14 (7)", "iiwa14-adaptive", ("{:.0e}", "{:.0e}")),
                                     ("cortex-m4f", "three_joint (3)", "three_joint-adaptive", ("{:.1e}", "{:.3f}"))):
        mean, worst = ins(core, scenario), ins(core, scenario, "max")
        st = stack[(core, f"fj-pil-{scenario}")]
        used, budget = (int(x) for x in st.replace("(", " ").replace(")", " ").split())
        im = image[(core, scenario)]
        link, torque = float(im["link error [rad]"]), float(im["torque [N m]"])
        against = ("≤ " + fill_number(link, tol[0]) + " rad, " + fill_number(torque, tol[1]) + " N m")
        loops.append([core_label[core], arm, [mean, worst],
                      {"value": clock[core] * 0.5 / worst, "format": "{:.0f} Hz at " + f"{clock[core] / 1e6:.0f} MHz"},
                      [used, budget], against])
    return {"source": f"{src}: the Target cost, Budgets and image-against-the-host tables of that run",
            "tables": {
                "robots-target-laws": {
                    "doc": "docs/robots.md",
                    "columns": [{"header": "core, scalar"}, {"header": "arm"}, {"header": "law"},
                                {"header": "instructions per tick", "format": "{:,}"},
                                {"header": "at 1 instruction per cycle"}],
                    "rows": laws},
                "robots-target-loop": {
                    "doc": "docs/robots.md",
                    "columns": [{"header": "core, scalar"}, {"header": "arm"},
                                {"header": "instructions per tick, mean (worst)", "format": "{:,}",
                                 "template": "{0} ({1})"},
                                {"header": "loop rate with 50 % headroom"},
                                {"header": "tick stack B (budget)", "format": "{:,}", "template": "{0} ({1})"},
                                {"header": "against the host"}],
                    "rows": loops}}}


def bench_rows(path, heading_prefix):
    """Every row of every table under the headings that start with HEADING_PREFIX."""
    rows, inside, header = [], False, None
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("### "):
                inside, header = line[4:].startswith(heading_prefix), None
            elif inside and line.startswith("|"):
                cells = [c.strip() for c in line.strip("|").split("|")]
                if header is None:
                    header = cells
                elif not set(line) <= set("|-"):
                    rows.append(dict(zip(header, cells)))
            else:
                header = None
    return rows


def fill_number(v, spec):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import fill_tables
    return fill_tables.fmt_number(v, spec)


def observer(r):
    """interaction.md's observer table from the test that prints it (fj_closed_loop_observer,
    MomentumObserver.*, 0.6 s)."""
    test = os.path.join(os.path.dirname(r.bin_dir), "tests", "closed_loop", "fj_closed_loop_observer")
    r.commands.append("build/host-release/tests/closed_loop/fj_closed_loop_observer --gtest_filter='MomentumObserver*'")
    p = subprocess.run([test, "--gtest_filter=MomentumObserver*"], capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        raise RunFailed(f"fj_closed_loop_observer: exit {p.returncode}: {(p.stdout + p.stderr).strip()[-400:]}")
    num = r"(-?[0-9.]+(?:e[-+]?[0-9]+)?)"
    printed = {}
    for key, pattern in (
            ("two-link", rf"^two-link: lag error {num} N m, steady error {num} N m, other joint {num} N m, "
                         rf"delay {num} s, float-double {num} N m$"),
            ("firmware", rf"^two-link firmware path: lag error {num} N m, steady error {num} N m$"),
            ("iiwa", rf"^iiwa: lag error {num} N m, steady error {num} N m, other joints {num} N m, "
                     rf"delay {num} s, float-double {num} N m$")):
        m = re.search(pattern, p.stdout, re.M)
        if not m:
            raise RunFailed(f"fj_closed_loop_observer printed no line '{key}: ...'")
        printed[key] = [float(x) for x in m.groups()]
    nm = {"format": "{:.1e} N m"}
    t, f, i = printed["two-link"], printed["firmware"], printed["iiwa"]
    ms = {"format": "{:.1f} ms"}
    rows = [["paper-case1, passivity_based, direct, pulse on joint 1", t[0], t[1], t[2],
             {"value": t[3] * 1e3, **ms}, t[4]],
            ["paper-case1, passivity_based, firmware path, pulse on joint 0", f[0], f[1], "–", "flagged joint 0", "–"],
            ["iiwa14-move (7 joints, passivity_based), direct, pulse on joint 3 during the move", i[0], i[1], i[2],
             {"value": i[3] * 1e3, **ms}, i[4]]]
    return {"source": "the lines MomentumObserver.* prints (tests/closed_loop/momentum_observer_test.cpp)",
            "printed": printed,
            "tables": {"interaction-observer": {
                "doc": "docs/interaction.md",
                "columns": [{"header": "Run"}, dict(nm, header="r vs ideal discrete lag"),
                            dict(nm, header="r − 5 N m at the pulse's end"),
                            dict(nm, header="max \\|r\\| on other joints"), {"header": "Detection delay"},
                            dict(nm, header="float − double")],
                "rows": rows}}}


def firmware_path(r):
    """firmware_path.md's measurements: the paper cases on the direct path, on the ideal rig and on
    realistic sensors, and 10 % frame loss (7 fj-sim runs of 10-20 s, about 1 CPU-s)."""
    import yaml

    def variant(case, **hardware):
        with open(os.path.join(ROOT, "host_sim", "scenarios", f"paper-case{case}.yaml")) as f:
            sc = yaml.safe_load(f)
        sc["hardware"].update(hardware)
        name = f"paper-case{case}-" + "-".join(f"{k}={v}" for k, v in hardware.items())
        path = os.path.join(r.tmp, f"case{case}-{len(hardware)}-{r.n}.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(sc, f)
        r.commands.append(f"(scenario {path.replace(r.tmp, '$TMP')}: paper-case{case}.yaml with hardware "
                          + ", ".join(f"{k}: {v}" for k, v in hardware.items()) + ")")
        return path

    def el(out):
        with open(os.path.join(out, "trace.csv")) as f:
            return [(float(row["t"]), float(row["el_1"]), float(row["el_2"])) for row in csv.DictReader(f)]

    def ok(s, what):
        if s["diverged"] or s["simulated_s"] < s["duration_s"]:
            raise RunFailed(f"{what}: stopped at {s['simulated_s']} s ({s.get('diverged_reason')})")
        return s

    rms4 = {"format": "{:#.4g}", "template": "[{0}, {1}]"}
    rows, raw = [], {}
    for case in (1, 2):
        d, dout = r.sim("--scenario", f"paper-case{case}", "--path", "direct")
        f, fout = r.sim("--scenario", f"paper-case{case}", "--path", "firmware")
        ok(d, f"paper-case{case} direct"), ok(f, f"paper-case{case} firmware")
        a, b = el(dout), el(fout)
        if len(a) != len(b):
            raise RunFailed(f"paper-case{case}: {len(a)} direct rows, {len(b)} firmware rows")
        # over the first 5 s (the test's run, tests/closed_loop/firmware_path_test.cpp) and the whole run
        gaps = [max(max(abs(x[1] - y[1]), abs(x[2] - y[2])) for x, y in zip(a, b) if x[0] < until)
                for until in (5.0, math.inf)]
        raw[f"paper-case{case} max |e_l| difference firmware - direct, rad, first 5 s and whole run"] = gaps
        e1 = {"format": "{:.1e}"}
        note = {"value": [dict(e1, value=gaps[0]), dict(e1, value=gaps[1]), d["k_zero_events"], f["k_zero_events"]],
                "template": "max trace difference to direct {0} rad over the first 5 s, {1} over " +
                            f"{d['duration_s']:g}" + " s; k = 0 events {2} direct, {3} firmware",
                "format": "{:d}"}
        if case == 1:
            rows.append(["direct path (reference)", "1", d["rms_error_rad"], d["max_abs_torque_Nm"], ""])
            rows.append(["ideal rig: ideal wire, 2^20-count link encoders, reported velocities", "1",
                         f["rms_error_rad"], f["max_abs_torque_Nm"], note])
        else:
            rows.append(["ideal rig", "2", f["rms_error_rad"], f["max_abs_torque_Nm"], note])
    realistic = dict(link_encoder_counts_per_rev=[16384, 16384], link_encoder_noise_counts=[0.5, 0.5],
                     link_velocity="estimated", bus_bitrate_bps=1000000, bus_latency_us=1000)
    for case in (1, 2):
        s, _ = r.sim("--scenario", variant(case, **realistic), "--path", "firmware")
        ok(s, f"paper-case{case} realistic")
        bw = s["params"]["hardware"]["estimator_bandwidth_rad_s"]
        label = ("14-bit link encoders, 0.5 count noise, estimated link velocity (" + same(bw) +
                 " rad/s tracking loop), 1 Mbit/s serialised bus, +1 ms latency") if case == 1 else "same"
        note = f"runs {s['simulated_s']:g} s" + ("; the noise on the estimated velocity shows in joint 2's torque"
                                                 if case == 1 else "")
        rows.append([label, str(case), s["rms_error_rad"], s["max_abs_torque_Nm"], note])
    s, _ = r.sim("--scenario", variant(1, bus_drop_probability=0.1), "--path", "firmware", "--duration", "10")
    ok(s, "paper-case1 10 % loss")
    fw = s["firmware"]
    expected = s["ticks"] * 2 * 0.1
    rows.append(["10 % random loss of every frame, default limits (lost samples bridged)", f"1 ({s['simulated_s']:g} s)",
                 s["rms_error_rad"], None,
                 {"value": [fw["bus_frames_dropped"], fw["link_frames_lost"], {"value": expected, "format": "{:.0f}"}],
                  "format": "{:d}", "template": "{0} frames dropped, {1} link-encoder frames seen lost by "
                                                "sequence number ({2} expected: 2 encoders x ticks x 0.1)"}])
    for row in rows:
        if row[3] is None:
            row[3] = ""
    return {"source": "summary.json rms_error_rad (last error_window_s, 5 s), max_abs_torque_Nm, k_zero_events, "
                      "firmware.bus_frames_dropped and link_frames_lost; trace.csv el_1, el_2 of both paths",
            "measured": raw,
            "tables": {"firmware-path-measurements": {
                "doc": "docs/firmware_path.md",
                "columns": [{"header": "configuration"}, {"header": "case"},
                            dict(rms4, header="rms e_l over the last 5 s [rad]"),
                            {"header": "max abs τ [N m]", "format": "{:.3g}", "template": "[{0}, {1}]"},
                            {"header": "notes"}],
                "rows": rows}}}


def identify(r):
    """identification.md's closed-loop proof tables from tools/bench/identify_proof.sh's proof.json
    (the paper arm and the iiwa; about 17 s, 11 CPU-s)."""
    out = os.path.join(r.tmp, "identify")
    tool = ["tools/bench/identify_proof.sh", "--bin", os.path.dirname(r.bin_dir), "--out", out]
    r.commands.append("tools/bench/identify_proof.sh --out build/bench/identify")
    p = subprocess.run(tool, capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        raise RunFailed(f"identify_proof.sh: exit {p.returncode}: {(p.stdout + p.stderr).strip()[-400:]}")

    def pct(v):  # "+0.32 % (2.3)": the error in % of the truth, in std in brackets
        if not v.get("identified"):
            return "not identified"
        e, sd = v["error_percent"], v["error_std"]
        return {"value": [{"value": e, "format": "{:+.0f}" if abs(e) >= 10 else "{:+.2f}"},
                          {"value": sd, "format": "{:.0f}" if abs(sd) >= 100 else "{:.1f}"}],
                "template": "{0} % ({1})"}

    def sig2(v):
        return {"value": v, "format": "{:.0f}" if abs(v) >= 10 else "{:.2g}"}

    def track(v):
        return {"value": v, "format": "{:.3g}" if v >= 1 else "{:.2e}"}

    tables, proofs = {}, {}
    for arm, name in (("paper", "identification-proof-paper"), ("iiwa14", "identification-proof-iiwa")):
        with open(os.path.join(out, arm, "proof.json")) as f:
            d = json.load(f)
        proofs[arm] = d
        rows = []
        for j, dfl in enumerate(d["deflection_rms_counts"]):
            tr = d["tracking_rms_rad"]
            ratio = tr["identified"][j] / tr["exact"][j]
            rows.append([j + 1, {"value": dfl, "format": "{:.0f}" if dfl >= 10 else "{:.1f}"},
                         pct(d["stiffness_Nm_per_rad"][j]), pct(d["motor_inertia_kgm2"][j]),
                         pct(d["motor_coulomb_friction_Nm"][j]), pct(d["motor_viscous_friction_Nms_per_rad"][j]),
                         {"value": [sig2(100 * d["validation_rigid_body_torque_rel_rms"][j]),
                                    {"value": 100 * d["validation_rigid_body_torque_rel_rms_prior"][j],
                                     "format": "{:.0f}"}], "template": "{0} % ({1} %)"},
                         {"value": [track(tr["exact"][j]), track(tr["identified"][j]),
                                    track(tr["model_30_percent_off"][j])], "template": "{0} / {1} / {2}"},
                         {"value": ratio, "format": "{:.2f}" if ratio < 10 else "{:.1f}" if ratio < 100 else "{:.0f}"}])
        tables[name] = {
            "doc": "docs/identification.md",
            "columns": [{"header": "joint", "format": "{:d}"}, {"header": "deflection [counts rms]"},
                        {"header": "K"}, {"header": "J"}, {"header": "Coulomb"}, {"header": "viscous"},
                        {"header": "rigid-body torque (prior)"},
                        {"header": "tracking exact / identified / 30 % off"}, {"header": "ratio"}],
            "rows": rows}
    return {"source": "proof.json of each arm (fj-identify-proof check): errors against the truth in % and "
                      "in std; validation_rigid_body_torque_rel_rms (and _prior); tracking_rms_rad; "
                      "ratio = identified / exact",
            "proof": proofs, "tables": tables}


def impedance(r):
    """interaction.md's joint-impedance and hand-guiding tables from the lines the tests print
    (fj_closed_loop_impedance, 2 s, and fj_impedance_iiwa, 2.4 s)."""
    tests = os.path.join(os.path.dirname(r.bin_dir), "tests", "closed_loop")
    printed = ""
    for test in ("fj_closed_loop_impedance", "fj_impedance_iiwa"):
        r.commands.append(f"build/host-release/tests/closed_loop/{test}")
        p = subprocess.run([os.path.join(tests, test)], capture_output=True, text=True, cwd=ROOT)
        if p.returncode != 0:
            raise RunFailed(f"{test}: exit {p.returncode}: {(p.stdout + p.stderr).strip()[-400:]}")
        printed += f"== {test}\n" + p.stdout
    num = r"([-+]?[0-9.]+(?:e[-+]?[0-9]+)?)"

    def lines(pattern, section=None, count=None):
        text = printed if section is None else printed.split(f"== {section}\n", 1)[1].split("\n== ", 1)[0]
        found = [[float(x) for x in m.groups()] for m in re.finditer(pattern, text, re.M)]
        if not found or (count is not None and len(found) != count):
            raise RunFailed(f"the tests printed {len(found)} lines like {pattern!r}")
        return found

    storage = lines(rf"^rho {num}, T {num} s: S from {num} J to {num} J in 1\.5 s; rise in the first tick "
                    rf"{num} J, largest later {num} J$", count=4)
    e2 = {"format": "{:.1e}"}
    srows = [[{"value": rho, "format": "{:g}"}, {"value": t * 1e3, "format": "{:g} ms"},
              {"value": [{"value": s0, "format": "{:.2f}"}, dict(e2, value=s1)], "template": "{0} J → {1} J"},
              {"value": first, "format": "{:.1e} J"},
              {"value": later, "format": "{:.1e} J"} if later > 0 else "none"]
             for rho, t, s0, s1, first, later in storage]
    stiff = r"^joint {}: commanded {} N m/rad, measured {} \({} %\)$".format("([0-9]+)", num, num, r"([-+][0-9.]+)")
    three = lines(stiff, "fj_closed_loop_impedance", 3)
    iiwa = lines(stiff, "fj_impedance_iiwa", 7)
    krows = [[int(j), {"value": c, "format": "{:g} N m/rad"},
              {"value": [{"value": m, "format": "{:.1f}"}, {"value": e, "format": "{:+.2f}", "minus": "−"}],
               "template": "{0} ({1} %)"}] for j, c, m, e in three]
    hg = lines(rf"^iiwa14-handguide: base moved {num} rad by 1 s, elbow {num} rad; base at rest at {num} rad "
               rf"\(max {num}\), predicted {num}, limit {num}; speed limit {num} \+ dv {num} = {num} rad/s: "
               rf"motor peak {num}, link 50 ms mean peak {num}, link peak {num} rad/s$", count=1)[0]
    base, elbow, rest, top, predicted, limit, vmax, dv, vlim, motor, mean50, peak = hg
    still = lines(rf"^iiwa14-handguide without the push, 2 s: max \|q - q0\| {num} rad, max \|q'\| {num} rad/s$",
                  count=1)[0]
    f4 = {"format": "{:.4f}"}
    hrows = [["base joint moved by 1 s", "along the push", {"value": base, "format": "{:+.3f} rad"}, "> 0.4 rad"],
             ["elbow moved by 1 s", "along the push", {"value": elbow, "format": "{:+.3f} rad", "minus": "−"}, "< −0.2 rad"],
             ["base joint at rest at the end",
              {"value": predicted, "format": "wall start 2.8671 + 15/1000 + 15/5000 = {:.4f} rad"},
              {"value": rest, "format": "{:.4f} rad"}, "± 1 mrad"],
             ["base joint's largest angle", {"value": predicted, "format": "{:.4f} rad"},
              {"value": [dict(f4, value=top), {"value": limit - top, "format": "{:.3f}"}],
               "template": "{0} rad ({1} rad short of the limit)"},
              "≤ predicted + 2 mrad, and ≥ 0.05 rad short of the limit"],
             ["base motor speed, peak",
              {"value": [{"value": vmax, "format": "{:g}"}, dict(f4, value=dv), dict(f4, value=vlim)],
               "template": "v_max + Δv = {0} + {1} = {2} rad/s"},
              {"value": motor, "format": "{:.4f} rad/s"}, "≤ 0.5257 rad/s"],
             ["base link speed, peak of 50 ms means", {"value": vlim, "format": "{:.4f} rad/s"},
              {"value": mean50, "format": "{:.4f} rad/s"}, "≤ 0.5257 rad/s"],
             ["base link speed, peak", "–",
              {"value": peak, "format": "{:.3f} rad/s (the spring ringing at the push's onset)"}, "not bounded"],
             ["with no push: max \\|q − q0\\|, max \\|q'\\| over 2 s, all joints", "0",
              {"value": still, "format": "{:.1e}", "template": "{0} rad, {1} rad/s"}, "< 1e-8"]]
    return {"source": "the lines fj_closed_loop_impedance (JointImpedance.*, HandGuiding.*) and fj_impedance_iiwa "
                      "print (tests/closed_loop/joint_impedance_test.cpp, hand_guiding_test.cpp); the test "
                      "bounds are the tests' constants",
            "printed": [l for l in printed.splitlines() if not l.startswith(("[", "Running main"))],
            "tables": {
                "interaction-impedance-storage": {
                    "doc": "docs/interaction.md",
                    "columns": [{"header": "ρ"}, {"header": "T"}, {"header": "S(0) → S(1.5 s)"},
                                {"header": "Rise in the first tick"}, {"header": "Largest rise after it"}],
                    "rows": srows},
                "interaction-impedance-stiffness": {
                    "doc": "docs/interaction.md",
                    "columns": [{"header": "Joint", "format": "{:d}"}, {"header": "Commanded"}, {"header": "Measured"}],
                    "rows": krows},
                "interaction-impedance-iiwa": {
                    "doc": "docs/interaction.md",
                    "columns": [{"header": "Joint"}] + [{"header": f"{int(j)}"} for j, *_ in iiwa],
                    "rows": [["Measured / commanded − 1"] + [{"value": e, "format": "{:+.2f} %", "minus": "−"}
                                                             for *_, e in iiwa]]},
                "interaction-handguide": {
                    "doc": "docs/interaction.md",
                    "columns": [{"header": "Quantity"}, {"header": "Predicted"}, {"header": "Measured"},
                                {"header": "Test bound"}],
                    "rows": hrows}}}


def mujoco(r):
    """robots.md's MuJoCo cross-check table from the lines fj_robots_mujoco prints (0.3 s)."""
    test = os.path.join(os.path.dirname(r.bin_dir), "tests", "robots", "fj_robots_mujoco")
    r.commands.append("build/host-release/tests/robots/fj_robots_mujoco")
    p = subprocess.run([test], capture_output=True, text=True, cwd=ROOT)
    if p.returncode != 0:
        raise RunFailed(f"fj_robots_mujoco: exit {p.returncode}: {(p.stdout + p.stderr).strip()[-400:]}")
    num = r"([-+]?[0-9.]+(?:e[-+]?[0-9]+)?)"
    got = {}
    for arm in ("three_joint_arm", "lbr_iiwa14"):
        found = []
        for pattern in (rf"^{arm}\.urdf: ([0-9]+) states, max relative difference to MuJoCo: M {num}, C dq \+ g {num}$",
                        rf"^{arm}\.urdf: ([0-9]+) base parameters of ([0-9]+) \(pivots \|R_ii\|/\|R_00\|: last kept "
                        rf"{num}, first dropped {num}\)$",
                        rf"^{arm}\.urdf: elastic open loop, ([0-9]+) RK4 steps of 1 ms, max \|q - q_MuJoCo\| = {num} rad$"):
            m = re.search(pattern, p.stdout, re.M)
            if not m:
                raise RunFailed(f"fj_robots_mujoco printed no line like {pattern!r}")
            found.append([float(x) for x in m.groups()])
        got[arm] = found
    e1 = {"format": "{:.1e}"}
    for arm, (mc, base, elastic) in got.items():
        if mc[0] != got["three_joint_arm"][0][0] or elastic[0] != 1000:
            raise RunFailed(f"fj_robots_mujoco: {arm}: {mc[0]:g} states, {elastic[0]:g} steps")
    states = int(got["three_joint_arm"][0][0])
    rows = [[f"M vs MuJoCo, {states} random states, max relative difference"] +
            [dict(e1, value=got[a][0][1]) for a in got],
            ["C q' + g vs MuJoCo, same states"] + [dict(e1, value=got[a][0][2]) for a in got],
            ["elastic plant, open loop 1 s at 1 ms RK4, vs MuJoCo RK4 (rotor hinges and stiff fixed tendons)"] +
            [{"value": got[a][2][1], "format": "{:.1e} rad"} for a in got],
            ["base parameters (full: 10 per link), pivot gap"] +
            [{"value": [{"value": int(got[a][1][0]), "format": "{:d}"}, {"value": int(got[a][1][1]), "format": "{:d}"},
                        dict(e1, value=got[a][1][2]), dict(e1, value=got[a][1][3])],
              "template": "{0} of {1}, {2} / {3}"} for a in got]]
    return {"source": "the lines fj_robots_mujoco prints (tests/robots/mujoco_crosscheck_test.cpp, "
                      "mujoco_elastic_plant_test.cpp)",
            "printed": [l for l in p.stdout.splitlines() if not l.startswith(("[", "Running main"))],
            "tables": {"robots-mujoco": {
                "doc": "docs/robots.md",
                "columns": [{"header": "check"}, {"header": "3-joint arm"}, {"header": "7-joint iiwa"}],
                "rows": rows}}}


def codegen(r):
    """robots.md's operation counts of the generated closed-form dynamics: fj-chain-codegen on the
    two shipped arms, the counts its header comments give (0.1 s)."""
    rows, raw = [], {}
    for arm, label in (("three_joint_arm", "three_joint (3)"), ("lbr_iiwa14", "iiwa14 (7)")):
        out = os.path.join(r.tmp, f"{arm}.hpp")
        args = ["--robot", f"host_sim/robots/{arm}.urdf", "--name", arm, "--out", out]
        r.commands.append("fj-chain-codegen " + " ".join(args).replace(r.tmp, "$TMP"))
        p = subprocess.run([os.path.join(r.bin_dir, "fj-chain-codegen"), *args], capture_output=True, text=True,
                           cwd=ROOT)
        if p.returncode != 0:
            raise RunFailed(f"fj-chain-codegen {arm}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
        with open(out) as f:
            text = f.read()
        counts = {}
        for key, pattern in (("M", r"// M\(q\), symmetric"), ("C dq", r"// C\(q, dq\) dq, "), ("g", r"// g\(q\) ")):
            m = re.search(pattern + r"[^\n]*\(([0-9]+) multiplications, ([0-9]+) additions, ([0-9]+) negations\)",
                          text)
            if not m:
                raise RunFailed(f"fj-chain-codegen {arm}: no operation count for {key} in its header")
            counts[key] = [int(x) for x in m.groups()]
        raw[arm] = counts
        rows.append([label] + [{"value": counts[k][:2], "format": "{:d}", "template": "{0} ×, {1} ±"}
                               for k in ("M", "C dq", "g")])
    return {"source": "the generated headers' comments: multiplications, additions (and negations) per function",
            "operations": raw,
            "tables": {"robots-codegen-operations": {
                "doc": "docs/robots.md",
                "columns": [{"header": "arm"}, {"header": "M(q)"}, {"header": "C q̇"}, {"header": "g(q)"}],
                "rows": rows}}}


def candump(r):
    """identification.md's table of K and J identified from a CANSimple candump: the lines
    IdentifyFromACanSimpleCandump prints (fj_identify_test, 0.3 CPU-s); the truth is the plant's,
    three_joint-excite-cia402.yaml's model."""
    import yaml
    test = os.path.join(os.path.dirname(r.bin_dir), "tests", "identify", "fj_identify_test")
    r.commands.append("build/host-release/tests/identify/fj_identify_test --gtest_filter='IdentifyFromACanSimpleCandump*'")
    p = subprocess.run([test, "--gtest_filter=IdentifyFromACanSimpleCandump*"], capture_output=True, text=True,
                       cwd=ROOT)
    if p.returncode != 0:
        raise RunFailed(f"fj_identify_test: exit {p.returncode}: {(p.stdout + p.stderr).strip()[-400:]}")
    num = r"([-+]?[0-9.]+(?:e[-+]?[0-9]+)?)"
    found = re.findall(rf"^joint ([0-9]+): K {num} \({num} %\), J {num} \({num} %\)$", p.stdout, re.M)
    with open(os.path.join(ROOT, "host_sim", "scenarios", "three_joint-excite-cia402.yaml")) as f:
        model = yaml.safe_load(f)["model"]
    truth_K, truth_J = model["stiffness_Nm_per_rad"], model["motor_inertia_kgm2"]
    if len(found) != len(truth_K):
        raise RunFailed(f"fj_identify_test printed {len(found)} joint lines, the arm has {len(truth_K)} joints")
    pct = {"format": "{:+.2g} %", "minus": "−"}
    rows = []
    for j, K, eK, J, eJ in found:
        i = int(j) - 1
        rows.append([int(j), {"value": [{"value": float(K), "format": "{:.6g}"}, {"value": truth_K[i], "format": "{:g}"}],
                              "template": "{0} ({1})"}, dict(pct, value=float(eK)),
                     {"value": [{"value": float(J), "format": "{:.6g}"}, {"value": truth_J[i], "format": "{:g}"}],
                      "template": "{0} ({1})"}, dict(pct, value=float(eJ))])
    return {"source": "the lines IdentifyFromACanSimpleCandump prints (tests/identify/cansimple_candump_test.cpp); "
                      "truth: three_joint-excite-cia402.yaml model",
            "printed": [l for l in p.stdout.splitlines() if not l.startswith(("[", "Running main", "Note:"))],
            "tables": {"identification-candump": {
                "doc": "docs/identification.md",
                "columns": [{"header": "joint", "format": "{:d}"}, {"header": "K [N m/rad] (truth)"},
                            {"header": "error"}, {"header": "J [kg m²] (truth)"}, {"header": "error"}],
                "rows": rows}}}


def collision_replay(r):
    """interaction.md's fj-collision replays against the loop's monitor: one fj-sim run per collision
    scenario, then fj-collision on its trace.csv with each velocity (9 runs, about 1 s)."""
    cases = (("three_joint-collision", "three_joint_arm.urdf", ""),
             ("paper-case1-collision", "paper_arm.urdf", " (`--robot host_sim/robots/paper_arm.urdf`)"),
             ("iiwa14-collision", "lbr_iiwa14.urdf", ""))

    def first_collision(events):
        c = [e for e in events if e["level"] == "collision"]
        if not c:
            raise RunFailed("no collision event")
        return c[0]

    rows, raw = [], {}
    for name, urdf, note in cases:
        s, out = r.sim("--scenario", name)
        loop = first_collision((s.get("interaction") or {}).get("events", []))
        with open(os.path.join(out, "trace.csv")) as f:
            trace = list(csv.DictReader(f))
        ext = [k for k in trace[0] if k.startswith("tau_ext_")]
        onset = next(float(row["t"]) for row in trace if any(float(row[k]) != 0.0 for k in ext))
        row = [{"value": [{"value": loop["t_s"], "format": "{:.3f}"}, {"value": loop["joint"], "format": "{:d}"}],
                "template": f"`{name}`{note}, loop: " + "collision at {0} s, joint {1}"}]
        for velocity in ("central", "estimator"):
            events_csv, r_csv = os.path.join(out, f"events_{velocity}.csv"), os.path.join(out, f"r_{velocity}.csv")
            args = ["--robot", f"host_sim/robots/{urdf}", "--scenario", f"host_sim/scenarios/{name}.yaml",
                    "--log", os.path.join(out, "trace.csv"), "--velocity", velocity, "--out", r_csv,
                    "--events", events_csv]
            r.commands.append("fj-collision " + " ".join(args).replace(r.tmp, "$TMP"))
            p = subprocess.run([os.path.join(r.bin_dir, "fj-collision"), *args], capture_output=True, text=True,
                               cwd=ROOT)
            if p.returncode != 0:
                raise RunFailed(f"fj-collision {name} {velocity}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
            with open(events_csv) as f:
                events = [{"t_s": float(e["t_s"]), "joint": int(e["joint"]), "level": e["level"]}
                          for e in csv.DictReader(f)]
            hit = first_collision(events)
            before = [e for e in events if e["t_s"] < hit["t_s"]]
            # a contact that ended (level none) before the first collision: a false one
            false = [e for k, e in enumerate(before) if e["level"] == "contact"
                     and any(x["level"] == "none" for x in before[k + 1:])]
            later = [e for e in events if e["level"] == "collision" and e["t_s"] > hit["t_s"]
                     and e["joint"] != hit["joint"]]
            parts = [{"value": hit["t_s"], "format": "{:.3f} s"}, {"value": hit["joint"], "format": "joint {:d}"}]
            template = "{0}, {1}"
            if velocity == "central":
                with open(r_csv) as f:
                    rr = list(csv.DictReader(f))
                cols = [k for k in rr[0] if k.startswith("r_")]
                # the rows whose central difference (t - T, t + T) ends before the onset
                dt = float(trace[1]["t"]) - float(trace[0]["t"])
                gap = max(abs(float(a[k]) - float(b[k])) for a, b in zip(rr, trace)
                          if float(b["t"]) + dt < onset - 1e-9 for k in cols)
                raw[f"{name} central: max |r - trace r_i| before the onset, N m"] = gap
                parts.append({"value": gap, "format": "{:.1e}"})
                template += "; r within {2} N m of the trace's `r_i` before the onset"
            if false:
                n = len(parts)
                parts.append({"value": [e["t_s"] for e in false], "format": "{:.3f} s", "join": ", "})
                template += ", and " + (f"{len(false)} false contacts" if len(false) > 1 else "a false contact") + \
                            " ({" + str(n) + "})"
            if later:
                n = len(parts)
                parts += [{"value": later[0]["joint"], "format": "{:d}"}, {"value": later[0]["t_s"], "format": "{:.3f}"}]
                template += ", then a collision on joint {" + str(n) + "} at {" + str(n + 1) + "} s"
            raw[f"{name} {velocity}: events"] = events
            row.append({"value": parts, "template": template})
        rows.append(row)
    return {"source": "summary.json interaction.events (the loop), fj-collision --events (the replay), "
                      "and r_i of fj-collision's --out against trace.csv before the first non-zero tau_ext",
            "measured": raw,
            "tables": {"interaction-collision-replay": {
                "doc": "docs/interaction.md",
                "columns": [{"header": "Run"}, {"header": "`--velocity central`"},
                            {"header": "`--velocity estimator`"}],
                "rows": rows}}}


def adaptive_passivity_runs(r):
    """derivation_adaptive_passivity.md's link rms over the last 5 s against run length
    (paper-case2, adaptive_passivity, 40-80 s: 5 fj-sim runs, about 2 CPU-s)."""
    lengths = (40, 50, 60, 70, 80)
    cells = []
    for t in lengths:
        s, _ = r.sim("--scenario", "paper-case2", "--controller", "adaptive_passivity", "--duration", str(t))
        if s["diverged"] or s["simulated_s"] < t:
            raise RunFailed(f"paper-case2 adaptive_passivity {t} s: stopped at {s['simulated_s']} s")
        cells.append(s["rms_error_rad"])
    return {"source": "summary.json rms_error_rad (the last error_window_s, 5 s) of each run",
            "tables": {"adaptive-passivity-run-length": {
                "doc": "docs/derivation_adaptive_passivity.md",
                "columns": [{"header": "run length"}] + [{"header": f"{t} s", "format": "{:.1e}"} for t in lengths],
                "rows": [["link rms [rad], joints 1 / 2"] + cells]}}}


def friction_observer(r):
    """derivation_passivity.md's friction observer against its bandwidth: torque_feedback on
    paper-case1 with friction_table.py's motor Coulomb friction, no feed-forward, the observer at
    each ω (direct path, 20 s, the worse joint's rms over the last 5 s; 4 runs, about 1 CPU-s)."""
    import yaml
    sys.path.insert(0, os.path.join(ROOT, "tools", "friction"))
    import friction_table
    with open(os.path.join(ROOT, "host_sim", "scenarios", "paper-case1.yaml")) as f:
        base = yaml.safe_load(f)
    omegas = (100, 150, 200, 400)
    cells = []
    for w in omegas:
        doc = json.loads(json.dumps(base))
        doc.setdefault("plant", {})["motor_coulomb_Nm"] = friction_table.COULOMB_NM
        doc["controller"]["friction_observer_rad_s"] = [w, w]
        path = os.path.join(r.tmp, f"observer-{w}.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(doc, f)
        r.commands.append(f"(scenario $TMP/observer-{w}.yaml: paper-case1.yaml with plant.motor_coulomb_Nm "
                          f"{friction_table.COULOMB_NM}, controller.friction_observer_rad_s [{w}, {w}])")
        s, _ = r.sim("--scenario", path, "--path", "direct", "--controller", "torque_feedback")
        if s["diverged"]:
            raise RunFailed(f"torque_feedback, observer {w} rad/s: diverged")
        cells.append(max(s["rms_error_rad"]))
    return {"source": "summary.json max(rms_error_rad) (the last error_window_s, 5 s, of 20 s)",
            "tables": {"passivity-friction-observer": {
                "doc": "docs/derivation_passivity.md",
                "columns": [{"header": "ω [rad/s]"}] + [{"header": f"{w}", "format": "{:.3g}"} for w in omegas],
                "rows": [["rms with friction, observer only [rad]"] + cells]}}}


def excite(r):
    """identification.md's fj-excite table: the optimised excitation's condition number against the
    start guess's, and the run's CPU time (5 runs, about 15 CPU-s)."""
    import resource
    base = "--period 10 --harmonics 5"
    iiwa = f"--robot host_sim/robots/lbr_iiwa14.urdf {base}"
    runs = (("7-joint iiwa", iiwa, f"`{iiwa}`"),
            ("same", f"{iiwa} --evaluations 5000", "`... --evaluations 5000`"),
            ("same", f"{iiwa} --max-effort-Nm 45", "`... --max-effort-Nm 45`"),
            ("3-joint arm", f"--robot host_sim/robots/three_joint_arm.urdf {base}",
             f"`--robot host_sim/robots/three_joint_arm.urdf {base}`"),
            ("paper arm", f"--robot host_sim/robots/paper_arm.urdf {base} --q0-rad 0,0 --max-effort-Nm 15",
             f"`--robot host_sim/robots/paper_arm.urdf {base} --q0-rad 0,0 --max-effort-Nm 15`"))

    def cond(v):
        return {"value": v, "format": "{:.0f}" if v >= 100 else "{:#.3g}"}

    rows, raw = [], []
    for arm, args, shown in runs:
        out = os.path.join(r.tmp, f"excite{len(rows)}.yaml")
        cmd = [os.path.join(r.bin_dir, "fj-excite"), *args.split(), "--out", out]
        r.commands.append(f"fj-excite {args}")
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            raise RunFailed(f"fj-excite {args}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
        d = json.loads(p.stdout)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        label = arm if arm == "same" else f"{arm}, {d['base_parameters']} base parameters"
        rows.append([label, shown, {"value": [cond(d["condition_number"]), cond(d["initial_condition_number"])],
                                    "template": "{0} ({1})"}, {"value": cpu, "format": "{:.1f} s"}])
        raw.append({"args": args, "condition_number": d["condition_number"],
                    "initial_condition_number": d["initial_condition_number"], "evaluations": d["evaluations"],
                    "cpu_s": cpu})
    return {"source": "fj-excite's JSON (condition_number, initial_condition_number); CPU time = the child's "
                      "user + system time (getrusage), host-release, on whatever else the machine ran",
            "runs_measured": raw,
            "tables": {"identification-excite": {
                "doc": "docs/identification.md",
                "columns": [{"header": "arm"}, {"header": "fj-excite options"},
                            {"header": "condition number (start guess)"}, {"header": "CPU time"}],
                "rows": rows}}}


PRODUCERS = {"drives": drives, "delay": delay, "interaction": interaction, "reproduction": reproduction,
             "reactions": reactions, "delay_margin": delay_margin,
             "friction": friction, "robots": robots,
             "target": target, "observer": observer, "firmware_path": firmware_path,
             "identify": identify, "impedance": impedance,
             "mujoco": mujoco, "codegen": codegen, "candump": candump,
             "collision_replay": collision_replay, "adaptive_passivity_runs": adaptive_passivity_runs,
             "friction_observer": friction_observer, "excite": excite}


# Producers whose runs take about a second: make test regenerates these (--check).
CHEAP = ("drives", "reproduction", "interaction", "target", "firmware_path")


def rendered(tables):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import fill_tables
    return {n: fill_tables.render(n, t) for n, t in tables.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "host-release", "host_sim"))
    ap.add_argument("--check", action="store_true",
                    help="rerun and compare the tables as printed with the committed results file "
                         "(exit 1 naming the first differing row); writes nothing. Producers: " + ", ".join(CHEAP))
    ap.add_argument("--results", default=os.path.join(ROOT, "docs", "results"),
                    help="the results directory (default docs/results)")
    ap.add_argument("names", nargs="*", help="of " + ", ".join(PRODUCERS) + " (default all; with --check "
                    + ", ".join(CHEAP) + ")")
    a = ap.parse_args()
    names = a.names or list(CHEAP if a.check else PRODUCERS)
    unknown = [n for n in names if n not in PRODUCERS]
    if unknown:
        print(f"make_results: unknown {', '.join(unknown)}; known: {', '.join(PRODUCERS)}", file=sys.stderr)
        return 2
    if a.check and any(n not in CHEAP for n in names):
        print(f"make_results: --check runs only {', '.join(CHEAP)}", file=sys.stderr)
        return 2
    differ = 0
    for name in names:
        with tempfile.TemporaryDirectory() as tmp:
            r = Runner(a.bin, tmp)
            try:
                data = PRODUCERS[name](r)
            except (RunFailed, KeyError, ValueError, OSError) as e:
                print(f"make_results: {name}: {e}", file=sys.stderr)
                return 2
        out = {"command": f"tools/docs/make_results.py {name}", "runs": r.commands, **data}
        path = os.path.join(a.results, f"{name}.json")
        if a.check:
            try:
                with open(path) as f:
                    committed = rendered(json.load(f)["tables"])
            except (OSError, ValueError, KeyError) as e:
                print(f"make_results: {path}: {e}", file=sys.stderr)
                return 2
            for table, lines in rendered(data["tables"]).items():
                old = committed.get(table, [])
                if lines != old:
                    k = next(k for k in range(max(len(lines), len(old)))
                             if k >= len(lines) or k >= len(old) or lines[k] != old[k])
                    print(f"make_results: {os.path.relpath(path, ROOT)}: table {table}, line {k + 1}:\n"
                          f"  committed: {old[k] if k < len(old) else '(end of table)'}\n"
                          f"  this run:  {lines[k] if k < len(lines) else '(end of table)'}", file=sys.stderr)
                    differ += 1
            continue
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            json.dump(out, f, indent=1, ensure_ascii=False)
            f.write("\n")
        print(f"make_results: {path} ({len(r.commands)} runs)")
    if differ:
        print(f"make_results: {differ} table(s) moved; rerun tools/docs/make_results.py "
              f"{' '.join(names)} and tools/docs/fill_tables.py", file=sys.stderr)
        return 1
    if a.check:
        print(f"make_results: {', '.join(names)}: the runs print the committed tables")
    return 0


if __name__ == "__main__":
    sys.exit(main())
