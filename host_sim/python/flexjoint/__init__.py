"""flexjoint from Python: the simulator, URDF dynamics and the controller sweep, numpy in and out.

From the build tree (docs/python.md):

    PYTHONPATH=build/host-release/python python3 -c "import flexjoint"

    import flexjoint as fj
    arm = fj.Robot.from_urdf("host_sim/robots/lbr_iiwa14.urdf")
    M = arm.mass_matrix([0, 0.3, 0, -1.2, 0, 0.6, 0])
    run = fj.simulate("paper-case1", duration=5, overrides={"controller": {"type": "passivity_based"}})
    run.trace["el_1"], run.summary["rms_error_rad"]

The runs are fj-sim's, bit for bit; errors are ValueError (what the tools exit 2 on) or
RuntimeError, with the tools' messages.
"""
import copy
import os

import numpy as np

from ._flexjoint import Robot, controller_types, resolve_scenario_path  # noqa: F401
from . import _flexjoint

__all__ = ["Robot", "Run", "simulate", "sweep", "controller_types", "load_scenario_dict"]


class Run:
    """One closed-loop run: `trace` {column: array} (trace.csv's columns), `summary` (summary.json's
    content without timing), `windows` {column: array} (windows.csv)."""

    def __init__(self, trace, summary, windows):
        self.trace = trace
        self.summary = summary
        self.windows = windows

    @property
    def columns(self):
        return list(self.trace)

    def array(self, *columns):
        """The named columns (all by default) as one 2-D float64 array, rows = ticks."""
        names = columns or tuple(self.trace)
        return np.column_stack([self.trace[c] for c in names])

    def __repr__(self):
        n = len(next(iter(self.trace.values()))) if self.trace else 0
        return "Run(%s, %d rows, %d columns)" % (self.summary.get("scenario", "?"), n, len(self.trace))


def _merge(base, over, where="overrides"):
    """`over` merged into `base` key by key (dicts recursively; any other value replaces)."""
    if not isinstance(over, dict):
        raise ValueError("%s: must be a dict, got %s" % (where, type(over).__name__))
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v, "%s.%s" % (where, k))
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_scenario_dict(scenario):
    """The scenario (a name of host_sim/scenarios/, a file, or a dict) as (dict, origin path)."""
    if isinstance(scenario, dict):
        return copy.deepcopy(scenario), os.path.join(os.getcwd(), "<dict>.yaml")
    if not isinstance(scenario, (str, os.PathLike)):
        raise ValueError("scenario: a name, a file or a dict, got %s" % type(scenario).__name__)
    import yaml  # python3-yaml: only to merge overrides into a file's content
    path = resolve_scenario_path(os.fspath(scenario))
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise ValueError("%s: %s" % (path, e.strerror)) from None
    except yaml.YAMLError as e:
        raise ValueError("%s: %s" % (path, e)) from None
    if not isinstance(data, dict):
        raise ValueError("%s: not a scenario (a YAML mapping)" % path)
    return data, path


def simulate(scenario, controller=None, path=None, duration=None, overrides=None, robot=None,
             scalar=None, trace_every=1, window_s=None):
    """Runs a scenario as `fj-sim` does and returns a Run.

    scenario: a name (host_sim/scenarios/NAME.yaml), a file, or a dict in the file's schema.
    controller, path, duration, robot, scalar, trace_every, window_s: fj-sim's --controller,
    --path, --duration, --robot, --scalar, --trace-every, --window-s.
    overrides: a dict merged into the scenario before it is parsed, e.g.
    {"controller": {"Lambda_per_s": [30, 30]}, "hardware": {"bus_latency_us": 250}}.
    """
    if overrides is None and not isinstance(scenario, dict):
        # The file itself, as fj-sim reads it (its own text and origin).
        p = resolve_scenario_path(os.fspath(scenario)) if isinstance(scenario, (str, os.PathLike)) else None
        if p is None:
            raise ValueError("scenario: a name, a file or a dict, got %s" % type(scenario).__name__)
        try:
            with open(p, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise ValueError("%s: %s" % (p, e.strerror)) from None
        origin = p
    else:
        data, origin = load_scenario_dict(scenario)
        if overrides:
            data = _merge(data, overrides)
        import json
        text = json.dumps(data)  # JSON is YAML: the scenario parser reads it
    trace, summary, windows = _flexjoint.simulate_text(
        text, origin, controller or "", robot or "", path or "", float(duration or 0),
        scalar or "", int(trace_every), float(window_s or 0))
    return Run(trace, summary, windows)


def sweep(trials=None, **config):
    """fj-sweep's Monte Carlo study, or part of it, as a table: a dict {column: numpy array} with
    one row per trial (the columns of fj-sweep's results rows; lists are kept as object arrays).

    config: SweepConfig's fields (controllers, trajectories, mismatch_levels, trials_per_cell,
    duration_s, seed, counts_per_rev_choices, latency_us_choices, drop_probability_choices,
    settle_s, fail_error_rad); trials: the trial indices to run (default all).
    """
    n = _flexjoint.sweep_trial_count(config)
    indices = list(range(n)) if trials is None else [int(i) for i in trials]
    rows = _flexjoint.sweep_trials(config, indices)
    keys = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    table = {}
    for k in keys:
        vals = [r.get(k) for r in rows]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            table[k] = np.asarray(vals, dtype=float)
        else:
            arr = np.empty(len(vals), dtype=object)
            arr[:] = vals
            table[k] = arr
    return table
