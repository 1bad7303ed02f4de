#!/usr/bin/env python3
"""Renders the paper's Fig. 1-4 and the supporting plots from fj-sim output.

Usage: plot_figures.py DEMO_DIR
DEMO_DIR holds paper-case1/ and paper-case2/, each with trace.csv and summary.json written by
fj-sim. Writes PNGs into DEMO_DIR. Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(case_dir):
    with open(os.path.join(case_dir, "trace.csv"), newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    cols = {name: [float(r[i]) for r in data] for i, name in enumerate(header)}
    with open(os.path.join(case_dir, "summary.json")) as f:
        summary = json.load(f)
    return cols, summary


def save(fig, out_dir, name):
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)


def error_figure(cols, summary, joint, number, out_dir):
    fig, ax = plt.subplots(figsize=(6.4, 3.2))
    ax.plot(cols["t"], cols[f"el_{joint}"], lw=0.9)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"e_l{joint} = q_l{joint} - q_ld{joint} [rad]")
    rms = summary["rms_error_rad"][joint - 1]
    ax.set_title(f"Fig. {number}: {summary['scenario']} ({summary['controller']}), link {joint}"
                 f" - rms over last 5 s {rms:.3g} rad", fontsize=9)
    ax.grid(alpha=0.3)
    save(fig, out_dir, f"fig{number}_{summary['scenario']}_link{joint}_error.png")


def k_figure(cols, summary, out_dir):
    fig, ax = plt.subplots(figsize=(6.4, 3.2))
    ax.plot(cols["t"], cols["k"], lw=0.9)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("k")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_title(f"{summary['scenario']}: k(t) - min |k| {summary['min_abs_k']:.2g}, "
                 f"k = 0 rule fired {summary['k_zero_events']} times", fontsize=9)
    ax.grid(alpha=0.3)
    save(fig, out_dir, f"{summary['scenario']}_k.png")


def torque_figure(cols, summary, out_dir):
    fig, ax = plt.subplots(figsize=(6.4, 3.2))
    for j in (1, 2):
        ax.plot(cols["t"], cols[f"tau_{j}"], lw=0.8, label=f"tau_{j}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tau [N m]")
    ax.legend(fontsize=8)
    ax.set_title(f"{summary['scenario']}: commanded torques", fontsize=9)
    ax.grid(alpha=0.3)
    save(fig, out_dir, f"{summary['scenario']}_torque.png")


def estimates_figure(cols, summary, out_dir):
    params = summary["params"]
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.2))
    for i in range(1, 6):
        axes[0].plot(cols["t"], cols[f"theta_hat_{i}"], lw=0.8, label=f"theta_hat_{i}")
    for j in (1, 2):
        axes[1].plot(cols["t"], cols[f"J_hat_{j}"], lw=0.8, label=f"J_hat_{j}")
        axes[1].axhline(params["model"]["motor_inertia_kgm2"][j - 1], ls="--", lw=0.6, color=f"C{j-1}")
        axes[2].plot(cols["t"], cols[f"K_hat_{j}"], lw=0.8, label=f"K_hat_{j}")
        axes[2].axhline(params["model"]["stiffness_Nm_per_rad"][j - 1], ls="--", lw=0.6, color=f"C{j-1}")
    for ax, title in zip(axes, ["theta_hat", "J_hat [kg m^2] (dashed: true)", "K_hat [N m/rad] (dashed: true)"]):
        ax.set_xlabel("t [s]")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[2].set_yscale("symlog", linthresh=1.0)
    save(fig, out_dir, f"{summary['scenario']}_estimates.png")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    number = 1
    for case in ("paper-case1", "paper-case2"):
        cols, summary = load(os.path.join(out, case))
        for joint in (1, 2):
            error_figure(cols, summary, joint, number, out)
            number += 1
        k_figure(cols, summary, out)
        torque_figure(cols, summary, out)
        if "theta_hat_1" in cols:
            estimates_figure(cols, summary, out)


if __name__ == "__main__":
    main()
