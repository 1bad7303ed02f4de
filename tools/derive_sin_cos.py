#!/usr/bin/env python3
"""The coefficients of fj/math/sin_cos.hpp's float kernel: near-minimax polynomials on [0, pi/4]
(weighted least squares on Chebyshev nodes, then Lawson's reweighting towards equal ripple), and
the Cody-Waite split of pi/2 into two 12-bit parts and a float remainder.
    /usr/bin/python3 tools/derive_sin_cos.py
"""
import math

import numpy as np

R = math.pi / 4
x = np.cos(np.linspace(0, math.pi / 2, 20001)) * R
x = x[x > 1e-4]


def lawson(target, basis):
    """Coefficients c minimising max |basis c - target| (Lawson's iteration), and that maximum."""
    w = np.ones_like(target)
    for _ in range(200):
        sw = np.sqrt(w)
        c, *_ = np.linalg.lstsq(basis * sw[:, None], target * sw, rcond=None)
        e = np.abs(basis @ c - target)
        w = w * e
        w /= w.sum()
    return c, e.max()


# sin r = r + r^3 (S1 + S2 r^2 + S3 r^4), fitted in relative error: (sin r - r) / r against r^2, r^4, r^6.
s, s_err = lawson((np.sin(x) - x) / x, np.stack([x**2, x**4, x**6], 1))
# cos r = 1 - r^2/2 + r^4 (K1 + K2 r^2 + K3 r^4), fitted in absolute error.
k, k_err = lawson(np.cos(x) - 1 + x * x / 2, np.stack([x**4, x**6, x**8], 1))
f32 = lambda v: repr(float(np.float32(v)))
print("sin S1..S3:", ", ".join(f32(v) for v in s), f"(relative error {s_err:.2g})")
print("cos K1..K3:", ", ".join(f32(v) for v in k), f"(absolute error {k_err:.2g})")


def leading_bits(v, bits):
    m, e = math.frexp(v)
    return math.floor(m * 2**bits) / 2**bits * 2.0**e


half_pi = math.pi / 2
c1 = leading_bits(half_pi, 12)
c2 = leading_bits(half_pi - c1, 12)
c3 = float(np.float32(half_pi - c1 - c2))
print("pi/2 = C1 + C2 + C3:", repr(c1), repr(c2), repr(c3), f"(residual {c1 + c2 + c3 - half_pi:.2g})")
print("2/pi:", f32(2 / math.pi))
