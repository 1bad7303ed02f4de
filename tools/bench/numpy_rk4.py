#!/usr/bin/env python3
"""The numpy reference of the simulator's speed goal: paper-case1 written as a plain numpy script.

The same work as `fj-sim --scenario paper-case1 --path direct`: the paper's two-link arm (the
scenario's parameters, read with PyYAML), the nonadaptive law (7)-(8) with the energy form of k
(docs/derivation.md), 1 kHz, the torque held over the period, classic RK4 with the scenario's
plant_substeps, and the same trace (its 26 columns, written as CSV at the end). W_d's time
derivatives come from second-order Taylor jets, as in the firmware (fj/math/jet.hpp), so the
two runs agree to rounding; `sim_speed.py --numpy` checks that before it reports a ratio.

Vectors are numpy arrays and M's solve is numpy's; nothing is vectorised across time, because
the loop is a closed loop. Used by tools/bench/sim_speed.py; a user can run it alone:
    numpy_rk4.py --scenario host_sim/scenarios/paper-case1.yaml --out DIR [--duration S]
"""
import argparse
import math
import os
import sys
import time

import numpy as np
import yaml


class Jet:
    """Taylor coefficients (c0, c1, c2) of a function of time: value, d/dt, (d2/dt2)/2."""
    __slots__ = ("c0", "c1", "c2")

    def __init__(self, c0, c1=0.0, c2=0.0):
        self.c0, self.c1, self.c2 = c0, c1, c2

    def __add__(self, o):
        if isinstance(o, Jet):
            return Jet(self.c0 + o.c0, self.c1 + o.c1, self.c2 + o.c2)
        return Jet(self.c0 + o, self.c1, self.c2)

    __radd__ = __add__

    def __sub__(self, o):
        return Jet(self.c0 - o.c0, self.c1 - o.c1, self.c2 - o.c2)

    def __mul__(self, o):
        if isinstance(o, Jet):
            return Jet(self.c0 * o.c0, self.c0 * o.c1 + self.c1 * o.c0,
                       self.c0 * o.c2 + self.c1 * o.c1 + self.c2 * o.c0)
        return Jet(self.c0 * o, self.c1 * o, self.c2 * o)

    __rmul__ = __mul__


def jet_sin_cos(x):
    s, c = math.sin(x.c0), math.cos(x.c0)
    return (Jet(s, c * x.c1, c * x.c2 - 0.5 * s * x.c1 * x.c1),
            Jet(c, -s * x.c1, -s * x.c2 - 0.5 * c * x.c1 * x.c1))


def arm_theta(model):
    (l1, l2) = model["links"]
    m1, a1 = l1["mass_kg"], l1["length_m"]
    m2, a2 = l2["mass_kg"], l2["length_m"]
    g = model["gravity_m_s2"]
    lc1, lc2 = a1 / 2, a2 / 2
    i1, i2 = m1 * a1 * a1 / 12, m2 * a2 * a2 / 12
    return np.array([m1 * lc1 * lc1 + m2 * (a1 * a1 + lc2 * lc2) + i1 + i2, m2 * a1 * lc2,
                     m2 * lc2 * lc2 + i2, (m1 * lc1 + m2 * a1) * g, m2 * lc2 * g])


def inertia(th, q):
    c2 = math.cos(q[1])
    return np.array([[th[0] + 2 * th[1] * c2, th[2] + th[1] * c2], [th[2] + th[1] * c2, th[2]]])


def coriolis(th, q, dq):
    h = th[1] * math.sin(q[1])
    return np.array([[-h * dq[1], -h * (dq[0] + dq[1])], [h * dq[0], 0.0]])


def gravity(th, q):
    c12 = math.cos(q[0] + q[1])
    return np.array([th[3] * math.cos(q[0]) + th[4] * c12, th[4] * c12])


def regressor_times(th, q, dq, v, a, sin_cos, gravity_scale=1.0):
    """Y(q, dq, v, a) th on floats or jets (the arm's regressor, fj/model/two_link_planar_arm.hpp)."""
    s1, c1 = sin_cos(q[0])
    s2, c2 = sin_cos(q[1])
    _, c12 = sin_cos(q[0] + q[1])
    y01 = c2 * (2 * a[0] + a[1]) - s2 * (dq[1] * v[0] + (dq[0] + dq[1]) * v[1])
    y11 = c2 * a[0] + s2 * dq[0] * v[0]
    r0 = a[0] * th[0] + y01 * th[1] + a[1] * th[2] + (c1 * th[3] + c12 * th[4]) * gravity_scale
    r1 = y11 * th[1] + (a[0] + a[1]) * th[2] + c12 * (th[4] * gravity_scale)
    return r0, r1


def float_sin_cos(x):
    return math.sin(x), math.cos(x)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--duration", type=float)
    a = ap.parse_args()
    started = time.perf_counter()
    sc = yaml.safe_load(open(a.scenario))
    if sc["model"]["type"] != "two_link_planar_arm" or sc["controller"]["type"] != "nonadaptive" \
            or sc["trajectory"]["type"] != "sinusoid":
        sys.exit("numpy_rk4.py: only a two_link_planar_arm, nonadaptive, sinusoid scenario")
    th = arm_theta(sc["model"])
    J = np.array(sc["model"]["motor_inertia_kgm2"], float)
    K = np.array(sc["model"]["stiffness_Nm_per_rad"], float)
    tr, g = sc["trajectory"], sc["controller"]
    off, amp, w = (np.array(tr[k], float) for k in ("offset_rad", "amplitude_rad", "frequency_rad_s"))
    Ll, Lm, Kl, Km = (np.array(g[k], float) for k in ("Lambda_l", "Lambda_m", "K_l", "K_m"))
    eps, delta, k = g["epsilon"], g["delta"], g["k0"]
    T = sc["control"]["period_s"]
    n_sub = sc["control"]["plant_substeps"]
    h = T / n_sub
    duration = a.duration if a.duration else sc["duration_s"]
    init = sc["initial_state"]
    ql = np.array(init["ql_rad"], float)
    x = np.concatenate([ql, init["dql_rad_s"],
                        ql + gravity(th, ql) / K if init["qm_rad"] == "static" else init["qm_rad"],
                        init["dqm_rad_s"]])

    def deriv(x, tau):
        q, dq, qm, dqm = x[0:2], x[2:4], x[4:6], x[6:8]
        spring = K * (qm - q)
        ddq = np.linalg.solve(inertia(th, q), spring - coriolis(th, q, dq) @ dq - gravity(th, q))
        return np.concatenate([dq, ddq, dqm, (tau - spring) / J])

    def energy(x):
        q, dq, qm, dqm = x[0:2], x[2:4], x[4:6], x[6:8]
        d = qm - q
        return (0.5 * dq @ inertia(th, q) @ dq + 0.5 * dqm @ (J * dqm) + 0.5 * d @ (K * d)
                + th[3] * math.sin(q[0]) + th[4] * math.sin(q[0] + q[1]))

    rows = []
    ticks = int(round(duration / T))
    for i in range(ticks):
        t = i * T
        arg = w * t
        s, c = np.sin(arg), np.cos(arg)
        qd, dqd, ddqd = off + amp * s, amp * w * c, -amp * w * w * s
        d3, d4 = -amp * w ** 3 * c, amp * w ** 4 * s
        jq = [Jet(qd[j], dqd[j], 0.5 * ddqd[j]) for j in range(2)]
        jdq = [Jet(dqd[j], ddqd[j], 0.5 * d3[j]) for j in range(2)]
        jddq = [Jet(ddqd[j], d3[j], 0.5 * d4[j]) for j in range(2)]
        wd = regressor_times(th, jq, jdq, jdq, jddq, jet_sin_cos)
        q_md = np.array([wd[0].c0, wd[1].c0]) / K + qd
        dq_md = np.array([wd[0].c1, wd[1].c1]) / K + dqd
        ddq_md = np.array([2 * wd[0].c2, 2 * wd[1].c2]) / K + ddqd

        q, dq, qm, dqm = x[0:2], x[2:4], x[4:6], x[6:8]
        e_l, de_l = q - qd, dq - dqd
        e_m, de_m = qm - q_md, dqm - dq_md
        s_l, s_m = de_l + Ll * e_l, de_m + Lm * e_m
        dq_rl, ddq_rl = -dqd + Ll * e_l, -ddqd + Ll * de_l
        wl = np.array(regressor_times(th, q, dq, dq_rl, ddq_rl, float_sin_cos, -1.0))
        spring = K * (qm - q)
        tau_m = J * (-ddq_md + Lm * de_m) - spring + Km * s_m
        tau_l = s_l @ wl + s_l @ (Kl * s_l) + s_l @ spring
        ns = s_m @ s_m
        tau = -tau_m - ((1 + k) * tau_l / (ns + eps)) * s_m
        rate = tau_l * (k * ns - eps) / (ns + eps)
        v = 0.5 * s_l @ inertia(th, q) @ s_l + 0.5 * s_m @ (J * s_m) + 0.5 * k * k
        vdot = -s_l @ (Kl * s_l) - s_m @ (Km * s_m)
        rows.append(np.concatenate([[t], qd, q, dq, qm, dqm, q_md, tau, s_l, s_m, [k], e_l,
                                    [tau_l, v, vdot, energy(x)]]))
        # k over the period, energy form (fj/control/k_state.hpp)
        if k == 0.0:
            k = delta * T
        else:
            z = 0.5 * k * k + T * rate
            k = math.copysign(math.sqrt(2 * z), k) if z > 0 else delta * T
        for _ in range(n_sub):
            k1 = deriv(x, tau)
            k2 = deriv(x + k1 * (h / 2), tau)
            k3 = deriv(x + k2 * (h / 2), tau)
            k4 = deriv(x + k3 * h, tau)
            x = x + (k1 + k2 * 2 + k3 * 2 + k4) * (h / 6)

    cols = ["t"] + [f"{b}_{j}" for b in ("qld", "ql", "dql", "qm", "dqm", "qmd", "tau", "sl", "sm")
                    for j in (1, 2)] + ["k", "el_1", "el_2", "tau_l", "V", "Vdot_claimed", "energy_J"]
    os.makedirs(a.out, exist_ok=True)
    np.savetxt(os.path.join(a.out, "trace.csv"), np.array(rows), delimiter=",", fmt="%.17g",
               header=",".join(cols), comments="")
    print(f"numpy_rk4: {duration:g} s simulated in {time.perf_counter() - started:.2f} s")


if __name__ == "__main__":
    main()
