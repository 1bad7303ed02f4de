#!/usr/bin/env python3
"""fj-collision against the loop's own monitor (docs/interaction.md, fj-collision).

  fj_collision_test.py FJ_SIM FJ_COLLISION SCENARIO_DIR ROBOT_DIR

1. fj-sim runs three_joint-collision (the shoulder meets a wall, the observer in the loop);
   fj-collision replays its trace.csv with the scenario's K and thresholds. Its first collision
   event is on the loop's joint, within 1 ms of the loop's event with central-difference
   velocities and within 6 ms with the loop's velocity estimator (measured: 0 and 5 ms). Started
   at --start-s 0.5 it sees the same collision. The same K from a model.json
   gives the same events.
   The paper's arm (paper-case1-collision) likewise, with central differences.
2. A free-space log (three_joint-move, 2 s, no wall) gives no event at the same thresholds.
3. Bad input exits 2 with a message naming the problem.
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

fj_sim, fj_collision, scenarios, robots = sys.argv[1:5]
urdf = os.path.join(robots, "three_joint_arm.urdf")
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(args):
    return subprocess.run(args, capture_output=True, text=True)


def events(path):
    with open(path) as f:
        return [(float(r["t_s"]), int(r["joint"]), r["level"]) for r in csv.DictReader(f)]


with tempfile.TemporaryDirectory() as tmp:
    scenario = os.path.join(scenarios, "three_joint-collision.yaml")
    sim = run([fj_sim, "--scenario", scenario, "--out", os.path.join(tmp, "hit")])
    check(sim.returncode == 0, "fj-sim three_joint-collision runs: " + sim.stderr.strip()[-200:])
    log = os.path.join(tmp, "hit", "trace.csv")
    with open(os.path.join(tmp, "hit", "summary.json")) as f:
        loop_events = json.load(f)["interaction"]["events"]
    loop_hit = next(e for e in loop_events if e["level"] == "collision")
    print(f"loop: first collision at {loop_hit['t_s']} s on joint {loop_hit['joint']}")

    # Tolerances in ticks of 1 ms. Measured: central 0 (it may see an impact one row early),
    # estimator +5 (its lag at the impact).
    for velocity, tol_ticks in (("central", 1), ("estimator", 6)):
        ev = os.path.join(tmp, f"ev_{velocity}.csv")
        res = run([fj_collision, "--robot", urdf, "--scenario", scenario, "--log", log, "--velocity", velocity,
                   "--out", os.path.join(tmp, f"r_{velocity}.csv"), "--events", ev])
        check(res.returncode == 0, f"fj-collision --velocity {velocity} runs: {res.stderr.strip()}")
        hit = next((e for e in events(ev) if e[2] == "collision"), None)
        check(hit is not None, f"{velocity}: a collision event")
        if hit:
            dt = hit[0] - loop_hit["t_s"]
            print(f"{velocity}: first collision at {hit[0]} s on joint {hit[1]} ({dt * 1e3:+.1f} ms from the loop's)")
            check(hit[1] == loop_hit["joint"], f"{velocity}: the loop's joint")
            check(abs(round(dt / 1e-3)) <= tol_ticks, f"{velocity}: within {tol_ticks} ms of the loop's event")
        if velocity == "central":
            # r against the loop's r column before the collision (the reaction changes nothing in r).
            with open(log) as f:
                loop_rows = list(csv.DictReader(f))
            with open(os.path.join(tmp, "r_central.csv")) as f:
                rows = list(csv.DictReader(f))
            check(len(rows) == len(loop_rows), "one r row per log row")
            # Free motion: up to two rows before the wall's torque appears (central differences
            # look one row ahead).
            onset = next(k for k, r in enumerate(loop_rows) if float(r["tau_ext_2"]) != 0.0)
            worst = max(abs(float(rows[k][f"r_{i}"]) - float(loop_rows[k][f"r_{i}"]))
                        for k in range(onset - 1) for i in (1, 2, 3))
            print(f"central: max |r - loop's r| in free motion (to {loop_rows[onset - 2]['t']} s) {worst:.3g} N m")
            check(worst < 1e-3, "central: r within 1e-3 N m of the loop's in free motion")

    # --start-s: the observer started mid-move (the arm free there) sees the same collision.
    ev = os.path.join(tmp, "ev_start.csv")
    res = run([fj_collision, "--robot", urdf, "--scenario", scenario, "--log", log, "--velocity", "central",
               "--start-s", "0.5", "--out", os.path.join(tmp, "r_start.csv"), "--events", ev])
    hit = next((e for e in events(ev) if e[2] == "collision"), None) if res.returncode == 0 else None
    check(hit is not None and hit[1] == loop_hit["joint"] and abs(round((hit[0] - loop_hit["t_s"]) / 1e-3)) <= 1,
          f"--start-s 0.5: the loop's collision ({hit})")
    with open(os.path.join(tmp, "r_start.csv")) as f:
        early = [r for r in csv.DictReader(f) if float(r["t"]) < 0.5]
    check(all(float(r["r_2"]) == 0.0 for r in early), "--start-s 0.5: r = 0 before the start")

    # The paper's arm (the two-link model in the loop, its URDF offline): the same event.
    paper = os.path.join(scenarios, "paper-case1-collision.yaml")
    sim = run([fj_sim, "--scenario", paper, "--out", os.path.join(tmp, "paper")])
    check(sim.returncode == 0, "fj-sim paper-case1-collision runs")
    with open(os.path.join(tmp, "paper", "summary.json")) as f:
        paper_hit = next(e for e in json.load(f)["interaction"]["events"] if e["level"] == "collision")
    ev = os.path.join(tmp, "ev_paper.csv")
    res = run([fj_collision, "--robot", os.path.join(robots, "paper_arm.urdf"), "--scenario", paper, "--log",
               os.path.join(tmp, "paper", "trace.csv"), "--velocity", "central", "--out",
               os.path.join(tmp, "r_paper.csv"), "--events", ev])
    hit = next((e for e in events(ev) if e[2] == "collision"), None) if res.returncode == 0 else None
    print(f"paper arm: loop {paper_hit}, fj-collision {hit}")
    check(hit is not None and hit[1] == paper_hit["joint"] and abs(hit[0] - paper_hit["t_s"]) <= 1e-3,
          "paper arm, central: the loop's joint, within 1 ms of its event")

    # The same K from a model.json (as fj-identify writes it) and explicit thresholds.
    model = os.path.join(tmp, "model.json")
    with open(model, "w") as f:
        json.dump({"joints": 3, "stiffness_Nm_per_rad": [3000, 5000, 2000], "gravity_m_s2": 9.81}, f)
    thresholds = ["--observer-gain-per-s", "50", "--contact-threshold-Nm", "2", "--collision-threshold-Nm", "5"]
    res = run([fj_collision, "--robot", urdf, "--model", model, "--log", log, "--events",
               os.path.join(tmp, "ev_model.csv"), "--out", os.path.join(tmp, "r_model.csv")] + thresholds)
    check(res.returncode == 0 and events(os.path.join(tmp, "ev_model.csv")) == events(os.path.join(tmp, "ev_estimator.csv")),
          "--model model.json: the events of --scenario")

    # Free space: no wall, the same thresholds, no event.
    free = run([fj_sim, "--scenario", os.path.join(scenarios, "three_joint-move.yaml"), "--duration", "2", "--out",
                os.path.join(tmp, "free")])
    check(free.returncode == 0, "fj-sim three_joint-move runs")
    for velocity in ("estimator", "central"):
        ev = os.path.join(tmp, f"free_{velocity}.csv")
        res = run([fj_collision, "--robot", urdf, "--scenario", scenario, "--log",
                   os.path.join(tmp, "free", "trace.csv"), "--velocity", velocity, "--out",
                   os.path.join(tmp, f"free_r_{velocity}.csv"), "--events", ev])
        with open(os.path.join(tmp, f"free_r_{velocity}.csv")) as f:
            peak = max(abs(float(r[f"r_{i}"])) for r in csv.DictReader(f) for i in (1, 2, 3))
        print(f"free space, {velocity}: max |r| {peak:.3g} N m")
        check(res.returncode == 0 and events(ev) == [], f"free space, {velocity}: no event")

    # Bad input: exit 2 and the problem named.
    with open(log) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")

    def variant(name, edit):
        path = os.path.join(tmp, name + ".csv")
        rows = [l.split(",") for l in lines[:300]]
        edit(rows)
        with open(path, "w") as f:
            f.write("\n".join(",".join(r) for r in rows) + "\n")
        return path

    qm2 = header.index("qm_2")
    t = header.index("t")

    def set_cell(r, c, v):
        def edit(rows):
            rows[r][c] = v
        return edit

    def drop_col(c):
        def edit(rows):
            for row in rows:
                del row[c]
        return edit

    def add_joint(rows):
        rows[0].append("ql_4")
        for row in rows[1:]:
            row.append("0")

    cases = [
        ("a missing log", os.path.join(tmp, "none.csv"), [], "cannot open the log"),
        ("a missing column", variant("nocol", drop_col(qm2)), [], "no column 'qm_2'"),
        ("NaN", variant("nan", set_cell(50, qm2, "nan")), [], "not finite"),
        ("t not increasing", variant("back", set_cell(80, t, "0")), [], "time not strictly increasing"),
        ("a joint too many", variant("four", add_joint), [], "has a column ql_4 but the robot has 3 joints"),
        ("a missing model", log, ["--model", os.path.join(tmp, "none.json")], "cannot open the model"),
        ("a wrong threshold count", log, ["--collision-threshold-Nm", "5,5"], "2 values for a robot of 3 joints"),
        ("no stiffness", log, [], "no joint stiffness"),
    ]
    for what, path, extra, message in cases:
        args = [fj_collision, "--robot", urdf, "--log", path] + extra
        if what not in ("no stiffness", "a missing model"):
            args += ["--scenario", scenario]
        res = run(args)
        check(res.returncode == 2 and message in res.stderr,
              f"{what}: exit 2 ({res.returncode}) with '{message}' ({res.stderr.strip()})")
    res = run([fj_collision, "--robot", os.path.join(tmp, "none.urdf"), "--log", log, "--scenario", scenario])
    check(res.returncode == 2 and "none.urdf" in res.stderr, f"a missing URDF: exit 2 ({res.stderr.strip()})")

sys.exit(1 if failures else 0)
