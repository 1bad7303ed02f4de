#!/usr/bin/python3
"""Generates docs/comparison.md and docs/figures/comparison_*.png from a merged fj-sweep table.

    /usr/bin/python3 tools/comparison/make_comparison.py --sweep sweep.jsonl \
        --run-date "2026-12-13 09:31 UTC" --run-command "fj-sweep --shard 0/2 ... && fj-sweep --merge ..."

The input is the JSON-lines table of `fj-sweep --merge` (one object per trial). Every number in
the document is computed here from that table; the advice paragraphs quote them.
"""
import argparse
import collections
import json
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CONTROLLERS = ["nonadaptive", "adaptive", "rigid_ct", "motor_pd", "singular_perturbation",
               "feedback_linearization", "passivity_based", "torque_feedback", "adaptive_passivity"]
LABEL = {
    "nonadaptive": "paper, nonadaptive (7)-(8)",
    "adaptive": "paper, adaptive (11)",
    "rigid_ct": "rigid computed torque",
    "motor_pd": "motor PD + gravity (Tomei)",
    "singular_perturbation": "singular perturbation (Spong)",
    "feedback_linearization": "feedback linearisation",
    "passivity_based": "passivity-based (Brogliato-Ortega-Lozano)",
    "torque_feedback": "torque feedback (DLR style)",
    "adaptive_passivity": "adaptive, position-only link layer (K, J known)",
}
SHORT = {  # plot tick labels
    "nonadaptive": "paper\nnonadaptive",
    "adaptive": "paper\nadaptive",
    "rigid_ct": "rigid\ncomputed\ntorque",
    "motor_pd": "motor PD\n(Tomei)",
    "singular_perturbation": "singular\nperturbation",
    "feedback_linearization": "feedback\nlinearisation",
    "passivity_based": "passivity\nbased",
    "torque_feedback": "torque\nfeedback",
    "adaptive_passivity": "adaptive\npassivity",
}
TRAJ = {"paper": "paper sinusoid", "p2p": "C4 point-to-point"}


def load(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def pct(values, q):
    v = sorted(values)
    if not v:
        return math.nan
    k = (len(v) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


# A link error this large when a run stopped means the arm was diverging (the laws track to
# 1e-2 rad or better when they work).
DIVERGING_RAD = 0.4


def med(values):
    return statistics.median(values) if values else math.nan


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    if x == 0:
        return "0"
    if abs(x) >= 100:
        return f"{x:.0f}"
    return f"{x:.{digits}g}"


class Cell:
    """The trials of one controller, trajectory and mismatch level."""

    def __init__(self, rows):
        self.rows = rows
        self.n = len(rows)
        self.ok = [r for r in rows if not r["failed"]]
        self.fail_rate = 1 - len(self.ok) / self.n if self.n else math.nan
        self.causes = collections.Counter(r["failure"] for r in rows if r["failed"])
        lossless = [r for r in rows if r["bus_drop_probability"] == 0]
        self.fail_rate_lossless = (sum(r["failed"] for r in lossless) / len(lossless)
                                   if lossless else math.nan)

    def stat(self, key, f):
        return f([r[key] for r in self.ok])


def cells(rows):
    out = collections.defaultdict(list)
    for r in rows:
        out[(r["controller"], r["trajectory"], r["mismatch_level"])].append(r)
    return {k: Cell(v) for k, v in out.items()}


def main_table_results(cs, levels, trajectories):
    """The main table as tools/docs/fill_tables.py's results (docs/results/comparison.json): the
    same cells as main_table, unformatted."""
    def num(x):
        return None if x is None or (isinstance(x, float) and math.isnan(x)) else x

    sig3 = {"format": "sig3"}
    pair = {"format": "sig3", "template": "{0} ({1})"}
    columns = [{"header": "trajectory"}, {"header": "controller"}, {"header": "mismatch", "format": "±{:.0f} %"},
               {"header": "trials", "format": "{:d}"}, {"header": "failed", "format": "{:.0f} %"},
               {"header": "failed, no frame loss", "format": "{:.0f} %"},
               dict(pair, header="rms error [rad] median (p95)"),
               dict(pair, header="max error [rad] median (worst)"),
               dict(sig3, header="max torque [N m] median"), dict(sig3, header="max torque rate [N m/s] median")]
    rows = []
    for tj in trajectories:
        for c in CONTROLLERS:
            for lv in levels:
                cell = cs.get((c, tj, lv))
                if not cell:
                    continue
                rows.append([TRAJ[tj], LABEL[c], lv * 100, cell.n, cell.fail_rate * 100,
                             num(cell.fail_rate_lossless * 100),
                             [num(cell.stat("rms_error_rad", med)),
                              num(cell.stat("rms_error_rad", lambda v: pct(v, 0.95)))],
                             [num(cell.stat("max_abs_error_rad", med)),
                              num(cell.stat("max_abs_error_rad", lambda v: max(v) if v else math.nan))],
                             num(cell.stat("max_abs_torque_Nm", med)),
                             num(cell.stat("max_abs_torque_rate_Nm_per_s", med))])
    return {"doc": "docs/comparison.md", "columns": columns, "rows": rows}


def friction_table():
    """The friction table as tools/docs/make_results.py friction last wrote it (friction_table.py)."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "results", "friction", "table.md")
    with open(path) as f:
        return f.read().rstrip("\n")


def cause_table_results(rows):
    causes = ["feedback_stale", "heartbeat_lost", "diverged", "large_error", "rejected"]
    by = collections.defaultdict(collections.Counter)
    n = collections.Counter()
    for r in rows:
        n[r["controller"]] += 1
        if r["failed"]:
            by[r["controller"]][r["failure"]] += 1
    other = sorted({k for c in by.values() for k in c} - set(causes))
    cols = causes + other
    return {"doc": "docs/comparison.md",
            "columns": [{"header": "controller"}] + [{"header": h, "format": "{:d}"} for h in ["trials"] + cols],
            "rows": [[LABEL[c], n[c]] + [by[c][k] for k in cols] for c in CONTROLLERS if n[c]]}


def factor_table_results(rows, key, unit, values):
    """Failure rate and median rms error by one hardware factor (all levels, both trajectories)."""
    out = []
    for c in CONTROLLERS:
        cells_ = []
        for v in values:
            sel = [r for r in rows if r["controller"] == c and r[key] == v]
            if not sel:
                cells_.append(None)
                continue
            ok = [r["rms_error_rad"] for r in sel if not r["failed"]]
            fr = 1 - len(ok) / len(sel)
            cells_.append([{"value": fr * 100, "format": "{:.0f} %"}, med(ok) if ok else None])
        out.append([LABEL[c]] + cells_)
    return {"doc": "docs/comparison.md",
            "columns": [{"header": "controller"}] + [{"header": f"{fmt(v)} {unit}", "format": "sig3",
                                                      "template": "{0} / {1}"} for v in values],
            "rows": out}


def results_tables(rows, cs, levels, trajectories):
    """Every table of the page as tools/docs/fill_tables.py's results (docs/results/comparison.json)."""
    return {"comparison-main": main_table_results(cs, levels, trajectories),
            "comparison-causes": cause_table_results(rows),
            "comparison-encoders": factor_table_results(rows, "link_encoder_counts_per_rev", "cpr",
                                                        sorted({r["link_encoder_counts_per_rev"] for r in rows})),
            "comparison-latency": factor_table_results(rows, "bus_latency_us", "µs",
                                                       sorted({r["bus_latency_us"] for r in rows})),
            "comparison-loss": factor_table_results(rows, "bus_drop_probability", "",
                                                    sorted({r["bus_drop_probability"] for r in rows}))}


def table_text(tables, name):
    """NAME between its markers, rendered by fill_tables.py, so the page equals its results file."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs"))
    import fill_tables
    return "\n".join([f"<!-- table:{name} begin (docs/results/comparison.json; tools/comparison/make_comparison.py) -->"]
                     + fill_tables.render(name, tables[name]) + [f"<!-- table:{name} end -->"])


def plots(rows, cs, levels, trajectories, fig_dir):
    os.makedirs(fig_dir, exist_ok=True)
    names = []
    # 1. rms error distribution of the trials that did not fail.
    fig, axes = plt.subplots(1, len(trajectories), figsize=(6.5 * len(trajectories), 4.5), squeeze=False)
    for ax, tj in zip(axes[0], trajectories):
        data, labels, pos = [], [], []
        for i, c in enumerate(CONTROLLERS):
            for j, lv in enumerate(levels):
                cell = cs.get((c, tj, lv))
                vals = [r["rms_error_rad"] for r in cell.ok] if cell else []
                data.append(vals if vals else [math.nan])
                pos.append(i * (len(levels) + 1) + j)
                labels.append(f"±{lv * 100:.0f}")
        ax.boxplot(data, positions=pos, widths=0.7, showfliers=True)
        ax.set_yscale("log")
        ax.set_xticks([i * (len(levels) + 1) + (len(levels) - 1) / 2 for i in range(len(CONTROLLERS))])
        ax.set_xticklabels([SHORT[c] for c in CONTROLLERS],
                           fontsize=7)
        ax.set_ylabel("rms link error after 1 s [rad]")
        ax.set_title(f"{TRAJ[tj]}: trials that did not fail (boxes: ±0, ±10, ±30 %)")
        ax.grid(True, which="both", axis="y", alpha=0.3)
    fig.tight_layout()
    names.append("comparison_rms_error.png")
    fig.savefig(os.path.join(fig_dir, names[-1]), dpi=110)
    plt.close(fig)
    # 2. failure rate.
    fig, axes = plt.subplots(1, len(trajectories), figsize=(6.5 * len(trajectories), 4.0), squeeze=False)
    width = 0.8 / len(levels)
    for ax, tj in zip(axes[0], trajectories):
        for j, lv in enumerate(levels):
            ys = [100 * cs[(c, tj, lv)].fail_rate if (c, tj, lv) in cs else 0 for c in CONTROLLERS]
            ax.bar([i + (j - (len(levels) - 1) / 2) * width for i in range(len(CONTROLLERS))], ys, width,
                   label=f"mismatch ±{lv * 100:.0f} %")
        ax.set_xticks(range(len(CONTROLLERS)))
        ax.set_xticklabels([SHORT[c] for c in CONTROLLERS],
                           fontsize=7)
        ax.set_ylabel("failed trials [%]")
        ax.set_ylim(0, 105)
        ax.set_title(TRAJ[tj])
        ax.legend(fontsize=8)
        ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    names.append("comparison_failure_rate.png")
    fig.savefig(os.path.join(fig_dir, names[-1]), dpi=110)
    plt.close(fig)
    # 3. hardware factors: failure rate by encoder resolution, latency, loss.
    factors = [("link_encoder_counts_per_rev", "link encoder [counts/rev]", True),
               ("bus_latency_us", "CAN latency [µs]", False),
               ("bus_drop_probability", "frame loss probability", False)]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.0))
    for ax, (key, label, logx) in zip(axes, factors):
        values = sorted({r[key] for r in rows})
        for c in CONTROLLERS:
            ys = []
            for v in values:
                sel = [r for r in rows if r["controller"] == c and r[key] == v]
                ys.append(100 * sum(r["failed"] for r in sel) / len(sel) if sel else math.nan)
            ax.plot(values, ys, marker="o", label=LABEL[c])
        if logx:
            ax.set_xscale("log", base=2)
        ax.set_xlabel(label)
        ax.set_ylabel("failed trials [%]")
        ax.set_ylim(-3, 103)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    names.append("comparison_hardware_factors.png")
    fig.savefig(os.path.join(fig_dir, names[-1]), dpi=110)
    plt.close(fig)
    return names


def goal_point(goal5, goal20, command):
    """The issue's operating point, from two single-point sweeps (5 s and 20 s trials)."""
    def summary(rows, tj):
        rr = [r for r in rows if r["trajectory"] == tj]
        ok = [r["rms_error_rad"] for r in rr if not r["failed"]]
        return len(rr), sum(r["failed"] for r in rr), (med(ok) if ok else math.nan)
    points = {(n, tj): summary(rows, tj) for n, rows in (("5", goal5), ("20", goal20))
              for tj in ("paper", "p2p")}
    for rows in (goal5, goal20):
        if {(r["controller"], r["mismatch_level"], r["link_encoder_counts_per_rev"],
             r["bus_latency_us"], r["bus_drop_probability"]) for r in rows} != {
                ("torque_feedback", 0.3, 16384.0, 500.0, 0.01)}:
            raise SystemExit("make_comparison: a goal-point table is not torque feedback at the point")
    n5, f5p, m5p = points[("5", "paper")]
    _, f5m, m5m = points[("5", "p2p")]
    n20, f20p, m20p = points[("20", "paper")]
    _, f20m, m20m = points[("20", "p2p")]
    met = f20p == 0 and f20m == 0 and max(m20p, m20m) <= 1e-3
    return (
        f"- **At ±30 %, after it has learned: {'below' if met else 'not below'} 1e-3 rad.** With ±30 % "
        "mismatch, 2¹⁴-count link encoders, 500 µs of latency and 1 % frame loss, torque feedback "
        f"failed {f5p} and {f5m} of {n5} trials per trajectory in 5 s trials and {f20p} and {f20m} of "
        f"{n20} in 20 s trials. Its median rms was {fmt(m5p)} rad (sinusoid) and {fmt(m5m)} rad (move) "
        f"in the 5 s trials (t ≥ 1 s), and {fmt(m20p)} and {fmt(m20m)} rad over the last 5 s of the "
        f"20 s trials. Commands: {command}. The option values are the paper arm's: on the 7-joint "
        "iiwa they make the error worse or diverge (`derivation_passivity.md` §2.1).")


def advice(rows, cs, levels, goal=""):
    """Plain advice; every number is from the table."""
    def fr(c, tj, lv):
        return 100 * cs[(c, tj, lv)].fail_rate if (c, tj, lv) in cs else math.nan

    def rms(c, tj, lv):
        return cs[(c, tj, lv)].stat("rms_error_rad", med) if (c, tj, lv) in cs else math.nan

    lo, hi = levels[0], levels[-1]
    mid = levels[1] if len(levels) > 2 else hi
    bus_stops = collections.Counter(r["failure"] for r in rows if r["failed"])
    loss_rows = collections.defaultdict(list)
    for r in rows:
        if r["controller"] in ("nonadaptive", "singular_perturbation", "motor_pd"):
            loss_rows[r["bus_drop_probability"]].append(r)
    hb = {p: 100 * sum(r["failure"] == "heartbeat_lost" for r in v) / len(v) for p, v in sorted(loss_rows.items())}
    t = []
    tf_trials = sum(cs[("torque_feedback", tj, lv)].n for tj in ("paper", "p2p") for lv in levels
                    if ("torque_feedback", tj, lv) in cs)
    t.append(
        f"- **Recommendation.** On an arm whose parameters are known only to within ±{hi * 100:.0f} %: "
        f"`torque_feedback` (no failure in its {tf_trials} trials, at every mismatch level and "
        "hardware draw). On an identified arm: `passivity_based`, the most accurate on the paper's "
        "sinusoid, and the only "
        "tracking law here whose convergence proof is global. With the link parameters unknown but "
        "K and J measured: `adaptive_passivity`. The paper's laws are none of these.")
    t.append(
        f"- **Never use rigid computed torque on an elastic arm.** It failed {fr('rigid_ct', 'paper', lo):.0f} % "
        f"and {fr('rigid_ct', 'p2p', lo):.0f} % of the trials even with the exact model (paper and "
        "point-to-point runs), as `derivation_baselines.md` §2.2 predicts for any gains on a "
        "frictionless plant. It is in the table as the reason the others exist.")
    # The claims below are checked against the numbers; a sweep that contradicts one stops here.
    def claim(ok, what):
        if not ok:
            raise SystemExit(f"make_comparison: the data contradict the advice: {what}")

    others = [c for c in CONTROLLERS if c != "passivity_based"]
    claim(rms("passivity_based", "paper", lo) < min(rms(c, "paper", lo) for c in others),
          "passivity-based is the most accurate on the exact paper run")
    best_p2p = min(others, key=lambda c: rms(c, "p2p", lo))
    pb_p2p_best = rms("passivity_based", "p2p", lo) < 1.1 * rms(best_p2p, "p2p", lo)
    claim(all(fr("torque_feedback", tj, lv) == 0 for tj in ("paper", "p2p") for lv in levels),
          "torque feedback fails no trial at any mismatch level")
    no_fail_hi = [c for c in CONTROLLERS if c != "torque_feedback" and fr(c, "p2p", hi) == 0]
    claim(rms("torque_feedback", "p2p", hi) < min(rms(c, "p2p", hi) for c in no_fail_hi),
          "torque feedback is the most accurate on the point-to-point move at the highest mismatch "
          "among the laws that fail no trial there")
    claim(0 < fr("adaptive_passivity", "p2p", hi) < 5,
          "adaptive passivity fails a few point-to-point trials at the highest mismatch")
    claim(fr("feedback_linearization", "paper", mid) > 50 and fr("feedback_linearization", "p2p", mid) > 50,
          "feedback linearisation fails most trials at the middle mismatch level")
    claim(all(fr("singular_perturbation", tj, hi) < fr("nonadaptive", tj, hi) for tj in ("paper", "p2p")),
          "singular perturbation fails less often than the nonadaptive law at the highest mismatch")
    t.append(
        f"- **Exact model: the passivity-based law.** With no mismatch its median rms error is "
        f"{fmt(rms('passivity_based', 'paper', lo))} rad on the paper's sinusoid (started 0.1 rad off) and "
        f"{fmt(rms('passivity_based', 'p2p', lo))} rad on the move, against "
        f"{fmt(rms('singular_perturbation', 'paper', lo))} / {fmt(rms('singular_perturbation', 'p2p', lo))} "
        f"(singular perturbation), {fmt(rms('nonadaptive', 'paper', lo))} / {fmt(rms('nonadaptive', 'p2p', lo))} "
        f"(the paper's nonadaptive law) and {fmt(rms('torque_feedback', 'paper', lo))} / "
        f"{fmt(rms('torque_feedback', 'p2p', lo))} rad (torque feedback, whose links are damped only "
        "through the motor: it is slow to absorb the initial 0.1 rad)."
        + ("" if pb_p2p_best else
           f" On the move {LABEL[best_p2p]} is more accurate ({fmt(rms(best_p2p, 'p2p', lo))} rad): the "
           "passivity-based law's median torque rate there is "
           f"{fmt(cs[('passivity_based', 'p2p', lo)].stat('max_abs_torque_rate_Nm_per_s', med))} N m/s, "
           "at the loop's slew limit.")
        + " It is the only tracking law here whose convergence proof is global "
        "(`derivation_passivity.md`).")
    ap_failed = [r for r in rows if r["controller"] == "adaptive_passivity" and r["failed"]
                 and r["mismatch_level"] == hi]
    claim(len(ap_failed) > 0, "adaptive passivity fails some trial at the highest mismatch")
    t.append(
        f"- **Unknown link parameters, K and J known: adaptive passivity.** Started at the model's "
        f"θ it tracks at {fmt(rms('adaptive_passivity', 'paper', lo))} / "
        f"{fmt(rms('adaptive_passivity', 'p2p', lo))} rad (paper / move, exact K and J) in these 5 s "
        "trials; from no knowledge of θ it needs about a minute (6.7e-5 rad on paper-case2 after "
        "60 s, `derivation_adaptive_passivity.md`), and its proof is local. The sweep scales its K "
        f"and J too, which it assumes exact: at ±{hi * 100:.0f} % it fails "
        f"{fr('adaptive_passivity', 'paper', hi):.0f} % / {fr('adaptive_passivity', 'p2p', hi):.0f} % "
        f"with median rms {fmt(rms('adaptive_passivity', 'paper', hi))} / "
        f"{fmt(rms('adaptive_passivity', 'p2p', hi))} rad. Its {len(ap_failed)} failures there stopped "
        f"with link errors of {fmt(min(r['max_abs_error_all_rad'] for r in ap_failed))}–"
        f"{fmt(max(r['max_abs_error_all_rad'] for r in ap_failed))} rad, each with a spring "
        f"{100 * min(max(abs(k - 1) for k in r['K_scale']) for r in ap_failed):.0f} % or more off "
        "in the law's model: arms that stopped tracking.")
    t.append(
        f"- **Uncertain parameters: torque feedback.** It failed no trial at any mismatch level, and at "
        f"±{hi * 100:.0f} % its median rms is {fmt(rms('torque_feedback', 'paper', hi))} / "
        f"{fmt(rms('torque_feedback', 'p2p', hi))} rad (paper / point-to-point), against "
        f"{fmt(rms('passivity_based', 'paper', hi))} / {fmt(rms('passivity_based', 'p2p', hi))} rad for the "
        f"passivity-based law (which fails {fr('passivity_based', 'paper', hi):.0f} % / "
        f"{fr('passivity_based', 'p2p', hi):.0f} %). Its torque loop uses K only to turn the encoders' "
        "difference into a joint torque, and its motor PD does not depend on the link model at all. "
        "Its scenarios turn on its learned deflection offset (`offset_gain_per_s` 5/s, "
        "`link_damping_s` 0.03 s; `derivation_passivity.md` §2.1), which removes the model's error "
        "over some seconds: the 5 s trials here end before it has (next point).")
    t.append(
        f"- **Feedback linearisation needs the model to within a few per cent.** Its failure rate goes "
        f"from {fr('feedback_linearization', 'paper', lo):.0f} % (exact) to "
        f"{fr('feedback_linearization', 'paper', mid):.0f} % at ±{mid * 100:.0f} % and "
        f"{fr('feedback_linearization', 'paper', hi):.0f} % at ±{hi * 100:.0f} % on the paper trajectory "
        f"({fr('feedback_linearization', 'p2p', lo):.0f} / {fr('feedback_linearization', 'p2p', mid):.0f} / "
        f"{fr('feedback_linearization', 'p2p', hi):.0f} % point-to-point): it cancels the spring and "
        "differentiates the model twice, so a wrong K or J enters with gains of order 10⁴. It is also "
        "the law most sensitive to the link encoder and to latency (tables above). Use it only on an "
        "identified arm with a fine encoder.")
    t.append(
        f"- **Singular perturbation against the paper's nonadaptive law.** At ±{hi * 100:.0f} % mismatch Spong's law fails "
        f"{fr('singular_perturbation', 'paper', hi):.0f} % / {fr('singular_perturbation', 'p2p', hi):.0f} % "
        f"of the trials (paper / point-to-point; {cs[('singular_perturbation', 'paper', hi)].fail_rate_lossless * 100:.0f} % / "
        f"{cs[('singular_perturbation', 'p2p', hi)].fail_rate_lossless * 100:.0f} % without frame loss) with median rms "
        f"{fmt(rms('singular_perturbation', 'paper', hi))} / {fmt(rms('singular_perturbation', 'p2p', hi))} rad; "
        f"the paper's nonadaptive law fails {fr('nonadaptive', 'paper', hi):.0f} % / {fr('nonadaptive', 'p2p', hi):.0f} % "
        f"({cs[('nonadaptive', 'paper', hi)].fail_rate_lossless * 100:.0f} % / "
        f"{cs[('nonadaptive', 'p2p', hi)].fail_rate_lossless * 100:.0f} % without loss). The nonadaptive law's "
        "median error among the trials that survive is no worse, but it breaks more often (its failures "
        "at this level include settled errors above 0.5 rad); the singular-perturbation law's error grows "
        "with the mismatch (×" + f"{rms('singular_perturbation', 'p2p', hi) / rms('singular_perturbation', 'p2p', lo):.1f}"
        " on the move from exact to ±" + f"{hi * 100:.0f}" + " %) but it does not use K at all.")
    t.append(
        f"- **Set-point work with motor sensors only: Tomei's motor PD.** It never tracks (median rms "
        f"{fmt(rms('motor_pd', 'paper', lo))} rad on the sinusoid, {fmt(rms('motor_pd', 'p2p', lo))} rad "
        "on the move including the lag during it), but its failure rate hardly moves with the "
        f"mismatch ({fr('motor_pd', 'p2p', lo):.0f} → {fr('motor_pd', 'p2p', hi):.0f} % point-to-point) "
        "and it needs no link encoder at all, so encoder resolution cannot hurt it.")
    t.append(
        f"- **The paper's adaptive law, in 5 s, is not yet converged:** median rms "
        f"{fmt(rms('adaptive', 'paper', lo))} rad (paper) and {fmt(rms('adaptive', 'p2p', lo))} rad "
        "(move) from zero initial estimates — an order of magnitude above the model-based laws. It "
        "is the only law here that needs no model at all, and its mismatch levels are meaningless "
        "(its estimates start at zero in every trial): choose it when nothing about the arm is known "
        "and a slow start is acceptable.")
    steady = [r for r in rows if r["controller"] not in ("rigid_ct", "feedback_linearization")]
    hb_any = sum(r["failure"] == "heartbeat_lost" for r in rows)
    stale_steady = [r for r in steady if r["failure"] == "feedback_stale"]
    claim(hb_any == 0, "no trial lost a heartbeat")
    claim(all(r["max_abs_error_all_rad"] > DIVERGING_RAD for r in stale_steady),
          "every stale-feedback stop of a steady law came with a diverging error")
    t.append(
        "- **Frame loss no longer stops the loop.** With the loop's limits in time (feedback stale "
        "after 10 ms, bridged until then at each sample's velocity; heartbeat timeout 0.75 s), no "
        f"trial of any controller lost a heartbeat, and of the {len(steady)} trials of the laws that do "
        f"not diverge by themselves (all but rigid computed torque and feedback linearisation), "
        + (f"{len(stale_steady)} stopped on stale feedback, each with a link error above "
           f"{DIVERGING_RAD:.1f} rad when it stopped (a diverging arm: its speed leaves the wire's "
           "range), none by loss alone (loss probability of those: "
           + ", ".join(f"{r['bus_drop_probability']:g}" for r in stale_steady) + "). "
           if stale_steady else "none stopped on stale feedback. ")
        + 
        "`tests/comparison/lossy_bus_test.cpp` runs sweep trials at 5 % loss with the default limits "
        "and with the former tick limits (3 and 250 ticks), which the loss did stop.")
    if goal:
        t.insert(4, goal)
    return "\n".join(t)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", required=True, help="merged fj-sweep table (JSON lines)")
    ap.add_argument("--out", default="docs/comparison.md")
    ap.add_argument("--figures", default="docs/figures")
    ap.add_argument("--run-date", required=True)
    ap.add_argument("--run-command", required=True)
    ap.add_argument("--run-wall", default="", help="wall time of the run, free text")
    ap.add_argument("--results", help="also write the main table's numbers here "
                    "(docs/results/comparison.json, for tools/docs/fill_tables.py --check)")
    ap.add_argument("--goal5", help="fj-sweep table at the issue's point, 5 s trials")
    ap.add_argument("--goal20", help="the same point, 20 s trials, --settle 15")
    ap.add_argument("--goal-command", default="", help="the commands of the two goal tables")
    args = ap.parse_args()
    goal = (goal_point(load(args.goal5), load(args.goal20), args.goal_command)
            if args.goal5 and args.goal20 else "")

    rows = load(args.sweep)
    levels = sorted({r["mismatch_level"] for r in rows})
    trajectories = [t for t in ("paper", "p2p") if any(r["trajectory"] == t for r in rows)]
    cs = cells(rows)
    tables = results_tables(rows, cs, levels, trajectories)
    figs = plots(rows, cs, levels, trajectories, args.figures)
    rel = os.path.relpath(args.figures, os.path.dirname(args.out) or ".")
    first = rows[0]
    per_cell = len(next(iter(cs.values())).rows)
    cprs = sorted({r["link_encoder_counts_per_rev"] for r in rows})
    lats = sorted({r["bus_latency_us"] for r in rows})
    losses = sorted({r["bus_drop_probability"] for r in rows})
    if not all("fault 300" in r["reason"] for r in rows if r["failure"] == "rejected"):
        raise SystemExit("make_comparison: a rejected trial is not a boot fault 300; fix the text")
    ct_rows = [r for r in rows if r["controller"] == "rigid_ct"] or [{"failure": "", "simulated_s": 0}]
    ct_stale = sum(r["failure"] == "feedback_stale" for r in ct_rows)
    ct_end = max(r["simulated_s"] for r in ct_rows)

    doc = f"""# Comparison: the paper's two laws, the four standard ones and three with proofs

<!-- Generated by tools/comparison/make_comparison.py from a merged fj-sweep table. Do not edit by
     hand: rerun the sweep and the script (commands below). -->

Every controller of flexjoint on the same two-link elastic arm (the Section 5 arm of
`paper-case1.yaml`: J = [0.1, 0.05] kg m², K = [100, 80] N m/rad, frictionless), through the
firmware path (firmware loop, CANSimple over the simulated bus, simulated drives and link
encoders), under parameter mismatch, link-encoder quantisation, CAN latency and frame loss.
Laws and their derivations: `derivation.md` (the paper's), `derivation_baselines.md` (the four
baselines), `derivation_passivity.md` (passivity-based tracking and torque feedback),
`derivation_adaptive_passivity.md` (the adaptive law with K and J known).

## The run

- **Date:** {args.run_date}
- **Command:** `{args.run_command}`{(chr(10) + "- **Wall time:** " + args.run_wall) if args.run_wall else ""}
- **Trials:** {len(rows)} — {len(CONTROLLERS)} controllers × {len(trajectories)} trajectories × {len(levels)} mismatch levels × {per_cell} trials, {first['duration_s']:g} s each, base seed {first['sweep_seed']}.
- **Scenarios:** `host_sim/scenarios/<controller>-paper.yaml` (the paper's sinusoid from
  paper-case1's initial state, 0.1 rad off) and `<controller>-p2p.yaml` (the C⁴ rest-to-rest move
  [0.2, 0.3] → [1.2, 1.0] rad in 2 s, starting at rest on it), each law with its scenario's gains
  (its defaults, except torque feedback's learned offset, which its scenarios turn on).
- **Per trial** (independent, seeded from (base seed, trial index)):
  - mismatch: the controller's model has θ₁…θ₅, J₁, J₂, K₁, K₂ each multiplied by an independent
    factor uniform in [1 − l, 1 + l], l ∈ {{{", ".join(f"{lv:g}" for lv in levels)}}} (`controller.model_scale`; the
    plant keeps the truth). The paper's adaptive law has no model: its estimates start at zero
    in every trial, so its rows differ only in the hardware draws. `adaptive_passivity` starts
    its estimates at the scaled θ and uses the scaled J and K, which its proof assumes exact;
  - link encoder: {", ".join(f"{c:.0f}" for c in cprs)} counts/rev (uniform choice);
  - CAN latency: {", ".join(f"{v:g}" for v in lats)} µs; frame loss probability: {", ".join(f"{v:g}" for v in losses)}.
- **Metrics:** rms and max link error over t ≥ {first['settle_s']:g} s (after the initial
  transient), over both joints; max |τ| and max |Δτ|/T over the whole trial (the torque the
  firmware loop commands, after its 50 N m limit and its slew limit of 0.4 × the limit per
  tick, 2·10⁴ N m/s). **Failed**: the
  controller or boot rejected the configuration, the run stopped (the firmware loop left Run, or
  the error passed the divergence threshold), or the settled max error exceeded 0.5 rad. The
  error and torque columns summarise the trials that did not fail.

## The table

{table_text(tables, "comparison-main")}

![rms error]({rel}/{figs[0]})

![failure rate]({rel}/{figs[1]})

### Why trials failed

`feedback_stale`: the firmware loop's safe stop, fault 200 (joint feedback older than
`stale_after_s`, 10 ms).
It is the fault that ends {ct_stale} of the {len(ct_rows)} rigid-computed-torque runs, all within {ct_end:.1f} s,
so in this table it is mostly how a divergent run ends on the firmware path: the loop rejects
the diverging arm's samples (a velocity beyond the loop's plausibility bound, or one the
link-encoder frame cannot represent), bridges the joint for 10 ms, then stops
(`fj-sim --scenario rigid_ct-p2p`: 11 frames rejected, fault 200 at 1.35 s). `heartbeat_lost`: fault 300, no heartbeat from a
drive for `heartbeat_timeout_s`, 0.75 s;
`diverged`: the runner's divergence threshold; `large_error`: settled max error above 0.5 rad;
`rejected`: the controller's validation refused the configuration or the firmware loop did not
reach Run during boot (in the default sweep every one is a boot that latched fault 300 under 5 %
frame loss){"; `fault_202`: the firmware loop's safe stop on a spring deflection beyond `hardware.max_deflection_rad` (another way a diverging arm ends)" if any(r["failure"] == "fault_202" for r in rows) else ""}.

{table_text(tables, "comparison-causes")}

### The hardware factors

Failure rate / median rms error [rad] of the trials that did not fail, by one factor, pooled over
mismatch levels and trajectories.

Link encoder resolution:

{table_text(tables, "comparison-encoders")}

CAN latency:

{table_text(tables, "comparison-latency")}

Frame loss:

{table_text(tables, "comparison-loss")}

![hardware factors]({rel}/{figs[2]})

## Which controller to pick

{advice(rows, cs, levels, goal)}

## Friction

The same arm with motor Coulomb friction at 3 % of the peak torque: 0.19 / 0.049 N m, where the
peak, 6.32 / 1.63 N m, is that of the frictionless `passivity_based` run for t ≥ 5 s. The run:
paper-case1, direct path, 1 kHz, 20 s. Each cell is the rms link error over the last 5 s, worse
joint, in rad. The columns are:
- no friction;
- friction with no compensation;
- the law's feed-forward from the exact friction model (`controller.friction_compensation`,
  evaluated at the nominal motor velocity);
- the feed-forward with the model 30 % low (×0.7) and 30 % high (×1.3);
- the last column: feed-forward exact / no friction.

The model, its keys, the observer and the tests are described in `friction.md`.

<!-- table:comparison-friction begin (docs/results/friction/table.md; tools/docs/make_results.py friction) -->
{friction_table()}
<!-- table:comparison-friction end -->

- **The goal is met.** It was the best law with compensation within 2× of its own frictionless
  rms. `torque_feedback` with the exact feed-forward reaches 0.97×, and `passivity_based` 1.00×.
- **A model 30 % off leaves 37–40×** on `passivity_based` and `torque_feedback` with the
  feed-forward alone. `torque_feedback`'s friction observer needs no model: it reaches 1.00× on
  its own, and 0.45–0.74× together with the wrong model. In these runs the observer also halves
  the frictionless error (the "no friction" cell of its row). Its bandwidth is limited by the
  loop's delay: with 500 µs of CAN latency on the firmware path, 200 rad/s diverges and 150 rad/s
  runs (`derivation_passivity.md` §2.2).
- **The paper's two laws have no feed-forward.** Friction barely changes their (large) errors.
  Friction lowers `singular_perturbation`'s and `adaptive_passivity`'s errors, which are
  dominated by their own lag and adaptation.

Reproduce with
`python3 tools/friction/friction_table.py build/host-release/host_sim/fj-sim host_sim/scenarios --observer-rad-s 200`
(about 5 s).

## The controllers in scenario files and fj-sim

`controller.type` is one of `nonadaptive`, `adaptive` (the paper's laws, keys as in
`paper-case1.yaml` / `paper-case2.yaml`), `rigid_ct` (`Kp` [1/s²], `Kd` [1/s]), `motor_pd` (`Kp`
[N m/rad], `Kd` [N m s/rad], `gravity_gradient_bound_Nm_per_rad`), `singular_perturbation`
(`Kp`, `Kd`, `K_f_Nms_per_rad`), `feedback_linearization` (`k0_per_s4`, `k1_per_s3`,
`k2_per_s2`, `k3_per_s`), `passivity_based` (`Lambda_per_s`, `Kv_link_Nms_per_rad`,
`Kv_motor_Nms_per_rad`), `torque_feedback` (`inertia_ratio`, `Kp_Nm_per_rad`,
`Kd_Nms_per_rad`, `offset_gain_per_s`, `link_damping_s`) and `adaptive_passivity`
(`lead_corner_rad_s`, `spring_share`, `motor_bandwidth_rad_s` per joint; `cross_position_per_s`,
`cross_lead`, `estimate_filter_rad_s`; `adaptation_gain`, `theta_hat0` (a list or `model`),
`theta_min`, `theta_max` per parameter), per joint unless said. Matrices take a scalar, a diagonal list or a full matrix; a baseline's
missing keys take the defaults of the core's gains structs; keys are strict (a key another type
owns is an error). `controller.model_scale: {{theta_scale: [5], J_scale: [2], K_scale: [2]}}`
(each optional, default 1) multiplies the controller's model parameters — never the plant's —
for every law that has a model; the adaptive law rejects it (its estimates are
`theta_hat0`, `J_hat0`, `K_hat0`).

`fj-sim --scenario S --controller NAME` runs S with another law: the section may then hold the
keys of both types, the new type's required keys must be present (the baselines have none), and
`Kp`/`Kd` are not carried between `motor_pd` and the computed-torque laws (different units).
For the laws other than the paper's the trace columns `k` and `tau_l` are NaN (no meaning; never
0), and so are `sl_*`, `sm_*`, `V`, `Vdot_claimed` except for `passivity_based` (its own s_l,
s_m and Lyapunov function); `qmd_*` is motor_pd's q_m*, the motor reference of
`passivity_based`, `torque_feedback` and `adaptive_passivity`, and NaN for the other three; summary.json's
`min_abs_k`, `k_final`, `k_zero_events`, `k_energy_deficit` are null.

## Running the sweep

The default sweep (all nine controllers, both trajectories, levels 0, 0.1, 0.3, 50 trials per
cell, 5 s trials) takes about a minute on two cores as two shards:

```sh
B=build/host-release/host_sim
for i in 0 1; do $B/fj-sweep --shard $i/2 --out shard-$i-of-2.jsonl & done; wait
$B/fj-sweep --merge sweep.jsonl shard-0-of-2.jsonl shard-1-of-2.jsonl
/usr/bin/python3 tools/comparison/make_comparison.py --sweep sweep.jsonl \\
    --run-date "$(date -u '+%Y-%m-%d %H:%M UTC')" --run-command "..."
```

Each trial depends only on (`--seed`, trial index), so the shards can run anywhere, in any order,
and `--merge` checks that every trial is present exactly once and that all rows come from the
same sweep (seed, trial count). The same options must be given to every shard.

GNU parallel, 16 shards on the local cores:

```sh
parallel -j "$(nproc)" build/host-release/host_sim/fj-sweep --trials-per-cell 200 \\
    --shard {{}}/16 --out shard-{{}}.jsonl ::: $(seq 0 15)
build/host-release/host_sim/fj-sweep --merge sweep.jsonl shard-*.jsonl
```

Slurm job array, one shard per task (`sbatch sweep.sbatch`, then merge when the array is done,
e.g. `sbatch --dependency=afterok:<jobid> --wrap "fj-sweep --merge sweep.jsonl shard-*.jsonl"`):

```sh
#!/bin/bash
#SBATCH --job-name=fj-sweep
#SBATCH --array=0-63
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
build/host-release/host_sim/fj-sweep --trials-per-cell 500 \\
    --shard ${{SLURM_ARRAY_TASK_ID}}/${{SLURM_ARRAY_TASK_COUNT}} --out shard-${{SLURM_ARRAY_TASK_ID}}.jsonl
```

`tools/slurm/sweep_array.sh FJ_SWEEP TASKS OUTDIR [options]` does both steps: it submits the
array with `sbatch --wait` (a bounded wait) and merges. Without a cluster,
`tools/slurm/single_node.sh start DIR` starts one on this machine (root; Debian's slurm-wlm and
munge, own ports 16817/16818) and prints the `SLURM_CONF` to export; `stop DIR` ends it. The test
`fj_sweep_slurm_array` (label `cluster`) does exactly that: a 4-task array, merged,
byte-identical to the unsharded run.

Options: `--controllers`, `--trajectories paper,p2p`, `--levels`, `--trials-per-cell`,
`--duration`, `--seed`, `--settle`, `--fail-error`, and the hardware draws `--counts-per-rev`,
`--latencies-us`, `--losses`, the friction axis `--motor-coulomb-Nm` with
`--friction-compensation` (`friction.md`); `fj-sweep --help`. A progress bar goes to
stderr on a terminal. Tests: `fj_sweep_sharding` (two shards merged equal the unsharded run, byte
for byte; merge refuses missing or duplicated trials), `fj_sweep_slurm_array`, `fj_lossy_bus`, `fj_comparison` (scenario keys,
`--controller`, `model_scale`, trial seeding), `fj_sim_controller_option`, and
`fj_sim_scenario_<name>` (every shipped scenario runs 1 s; only rigid_ct may diverge).
"""
    with open(args.out, "w") as f:
        f.write(doc)
    if args.results:
        command = ("/usr/bin/python3 tools/comparison/make_comparison.py --sweep sweep.jsonl ... --results "
                   f"{args.results}, from: {args.run_command}")
        with open(args.results, "w") as f:
            json.dump({"command": command,
                       "source": f"the merged fj-sweep table of {len(rows)} trials, run {args.run_date}",
                       "tables": tables},
                      f, indent=1, ensure_ascii=False)
            f.write("\n")


if __name__ == "__main__":
    main()
