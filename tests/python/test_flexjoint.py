"""The flexjoint package gives what the tools give: fj-sim's trace bit for bit, fj-dynamics'
numbers, fj-sweep's rows, and their error messages as exceptions."""
import csv
import json
import os
import subprocess

import numpy as np
import pytest

import flexjoint as fj


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    data = np.array([[float(x) for x in r] for r in body])
    return {c: data[:, i] for i, c in enumerate(header)}


def fj_sim(tools, out, *args):
    d = os.path.join(tools["work"], out)
    subprocess.run([tools["fj_sim"], "--out", d, *args], check=True)
    return read_csv(os.path.join(d, "trace.csv")), json.load(open(os.path.join(d, "summary.json")))


def assert_same_trace(py, tool):
    assert list(py) == list(tool)
    for c in tool:
        # Bit for bit: trace.csv prints every double so that it reads back to the same double.
        assert np.array_equal(py[c], tool[c], equal_nan=True), c


@pytest.mark.parametrize("scenario,extra", [
    ("paper-case1", ["--path", "firmware"]),
    ("paper-case2", []),
    ("three_joint-move", ["--controller", "torque_feedback"]),
])
def test_simulate_gives_fj_sims_trace_bit_for_bit(tools, scenario, extra):
    trace, summary = fj_sim(tools, scenario + "-tool", "--scenario", scenario, "--duration", "0.5", *extra)
    kw = {"duration": 0.5}
    if "--path" in extra:
        kw["path"] = extra[extra.index("--path") + 1]
    if "--controller" in extra:
        kw["controller"] = extra[extra.index("--controller") + 1]
    run = fj.simulate(scenario, **kw)
    assert_same_trace(run.trace, trace)
    for k in ("rms_error_rad", "max_abs_error_rad", "ticks", "controller"):
        assert run.summary[k] == summary[k], k


def test_a_dict_and_overrides_are_the_file_with_those_keys(tools, source_dir):
    import yaml
    path = os.path.join(source_dir, "host_sim", "scenarios", "paper-case1.yaml")
    data = yaml.safe_load(open(path))
    data["controller"]["K_l"] = [14, 12]            # one gain changed: what overrides merges
    data["hardware"] = dict(data.get("hardware") or {}, bus_latency_us=250)
    edited = os.path.join(tools["work"], "edited.yaml")
    with open(edited, "w") as f:
        yaml.safe_dump(data, f)
    trace, _ = fj_sim(tools, "edited-tool", "--scenario", edited, "--duration", "0.3")
    by_dict = fj.simulate(data, duration=0.3)
    by_overrides = fj.simulate("paper-case1", duration=0.3,
                               overrides={"controller": {"K_l": [14, 12]}, "hardware": {"bus_latency_us": 250}})
    assert_same_trace(by_dict.trace, trace)
    assert_same_trace(by_overrides.trace, trace)
    unchanged = fj.simulate("paper-case1", duration=0.3)
    assert not np.array_equal(unchanged.trace["tau_1"], by_overrides.trace["tau_1"])


def test_robot_gives_fj_dynamics_numbers(tools, source_dir):
    urdf = os.path.join(source_dir, "host_sim", "robots", "lbr_iiwa14.urdf")
    q = [0.1, 0.3, -0.2, -1.2, 0.4, 0.6, -0.5]
    dq = [0.5, -0.3, 0.2, 0.1, -0.4, 0.7, 0.3]
    v = [0.2, 0.1, -0.1, 0.3, 0.2, -0.2, 0.1]
    a = [1.0, -0.5, 0.3, 0.2, -0.1, 0.4, -0.6]
    arg = lambda x: ",".join(repr(t) for t in x)
    out = subprocess.run([tools["fj_dynamics"], "--robot", urdf, "--q", arg(q), "--dq", arg(dq),
                          "--v", arg(v), "--a", arg(a)], check=True, capture_output=True, text=True).stdout
    ref = json.loads(out)
    arm = fj.Robot.from_urdf(urdf)
    assert arm.dof == 7 and arm.joint_names == ref["joints"]
    assert np.array_equal(arm.mass_matrix(q), np.array(ref["M"]))
    assert np.array_equal(arm.gravity(q), np.array(ref["g"]))
    # fj-dynamics prints C dq as bias - g (one recursive pass); C(q, dq) dq is the same sum in
    # another order: equal to rounding.
    assert np.allclose(arm.coriolis(q, dq) @ np.array(dq), np.array(ref["Cdq"]), rtol=1e-12, atol=1e-12)
    assert np.array_equal(arm.theta, np.array(ref["theta"]))
    tau = arm.inverse_dynamics(q, dq, v, a)
    assert np.allclose(tau, np.array(ref["tau"]), rtol=1e-13, atol=1e-12)
    b = arm.base_parameters()
    assert b["count"] == ref["base_parameters"]
    y_theta = arm.base_regressor(q, dq, v, a) @ b["theta_base"]
    assert np.allclose(y_theta, np.array(ref["Ytheta"]), rtol=1e-12, atol=1e-12)
    # The full regressor reproduces the inverse dynamics: Y theta = M a + C v + g.
    assert np.allclose(arm.regressor(q, dq, v, a) @ arm.theta, tau, rtol=1e-10, atol=1e-9)


def test_sweep_rows_are_fj_sweeps(tools):
    out = os.path.join(tools["work"], "sweep.jsonl")
    subprocess.run([tools["fj_sweep"], "--controllers", "passivity_based", "--trajectories", "paper",
                    "--levels", "0.3", "--trials-per-cell", "2", "--duration", "0.5", "--out", out],
                   check=True, capture_output=True)
    table = fj.sweep(controllers=["passivity_based"], trajectories=["paper"], mismatch_levels=[0.3],
                     trials_per_cell=2, duration_s=0.5)
    rows = sorted((json.loads(l) for l in open(out)), key=lambda r: r["trial"])
    assert len(rows) == 2 and len(table["trial"]) == 2
    # fj-sweep's rows also carry the sweep's size (trials_total); every column of the table is theirs.
    assert set(table) <= set(rows[0]) and set(rows[0]) - set(table) <= {"trials_total"}
    for k in table:
        for i, r in enumerate(rows):
            got = table[k][i]
            assert (float(got) == r[k]) if isinstance(r[k], (int, float)) and not isinstance(r[k], bool) \
                else (got == r[k]), k


@pytest.mark.parametrize("call,message", [
    (lambda: fj.simulate("no-such-scenario"), "no-such-scenario"),
    (lambda: fj.simulate("paper-case1", controller="no_such_law"), "no_such_law"),
    (lambda: fj.simulate("paper-case1", overrides={"control": {"period_s": -1}}), "period_s"),
    (lambda: fj.Robot.from_urdf("/nonexistent.urdf"), "/nonexistent.urdf"),
])
def test_errors_are_exceptions_with_the_tools_message(tools, call, message):
    with pytest.raises(ValueError) as e:
        call()
    assert message in str(e.value)


def test_bad_scenario_message_equals_fj_sims(tools):
    p = subprocess.run([tools["fj_sim"], "--scenario", "paper-case1", "--controller", "passivity_based",
                        "--robot", "/nonexistent.urdf", "--out", os.path.join(tools["work"], "bad")],
                       capture_output=True, text=True)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        fj.simulate("paper-case1", controller="passivity_based", robot="/nonexistent.urdf")
    assert p.stderr.strip() == "fj-sim: " + str(e.value)


def test_robot_rejects_wrong_lengths_and_nan():
    import math
    arm = fj.Robot.from_urdf(os.path.join(os.environ.get("FJ_SOURCE_DIR", "."), "host_sim", "robots",
                                          "three_joint_arm.urdf"))
    with pytest.raises(ValueError, match="q: 2 values for 3 joints"):
        arm.mass_matrix([0, 0])
    with pytest.raises(ValueError, match="not finite"):
        arm.gravity([0, math.nan, 0])
