"""The coefficient term of the FIR's error bound, with the output's saturation counted.

For an int16 window x (x[n-k]), the C gives sat(round(hq . x)) and the reference is
clip(h . x) (h the float taps, hq the Q15 ones, both per unit input). Cases:

    |h . x| in range:   |C - ref| <= 1/2 + (+-(hq - h) . x)      (sat fixes in-range values)
    h . x >= 32767:     |C - ref| <= 1/2 + (32767 - hq . x)       (0 when C saturates too)
    h . x <= -32768:    |C - ref| <= 1/2 + (hq . x + 32768)

so the term is the largest of four linear programs over the int16 box with one or two
linear constraints. Their real relaxations bound the integer ones from above, and each
is bounded rigorously by weak duality: for multipliers l >= 0 (HiGHS's dual values),
max c.x <= max over the box of (c - l A) . x + l . b, a sum of signs (no solver
tolerance enters the bound). The unconstrained sup |(hq - h) . x| (fixedpoint.
sup_abs_linear_int16) is larger when that window's output saturates, as it does once the
taps are adjusted to sum to 2^15 (design/fir.py).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from . import fixedpoint as fx

# Float rounding of the dual sums (terms up to ~3e4, result ~1): a margin far above it.
SAFETY_LSB = 1e-9
# A vertex of a box with two constraints has at most two fractional coordinates.
MAX_FRACTIONAL = 4


def _box_max(g) -> float:
    """max over x in [-32768, 32767]^n of g . x."""
    g = np.asarray(g, float)
    return float(np.sum(np.where(g > 0, fx.INT16_MAX * g, fx.INT16_MIN * g)))


def _programs(h, hq):
    """(objective c, constant, A, b): the value is constant + max c . x, A x <= b."""
    d = hq - h
    in_range = (np.vstack([h, -h]), np.array([float(fx.INT16_MAX), -float(fx.INT16_MIN)]))
    return [(d, 0.0, *in_range), (-d, 0.0, *in_range),
            (-hq, float(fx.INT16_MAX), -h[None, :], np.array([-float(fx.INT16_MAX)])),
            (hq, -float(fx.INT16_MIN), h[None, :], np.array([float(fx.INT16_MIN)]))]


def coefficient_term(taps_float, taps_q) -> tuple[float, tuple[int, ...]]:
    """(bound in LSB, an int16 window x[n-k] that comes within max|hq - h| of it)."""
    h, hq = np.asarray(taps_float, float), np.asarray(taps_q, float)
    box = [(fx.INT16_MIN, fx.INT16_MAX)] * len(h)
    best, window, reached = 0.0, np.zeros(len(h), np.int64), -1.0
    for c, constant, a, b in _programs(h, hq):
        res = linprog(-c, A_ub=a, b_ub=b, bounds=box, method="highs")
        if res.status == 2:          # infeasible: the case cannot occur
            continue
        if res.status != 0:
            raise RuntimeError(f"FIR bound: linear program failed ({res.message})")
        multipliers = np.maximum(-np.asarray(res.ineqlin.marginals, float), 0.0)
        value = constant + _box_max(c - multipliers @ a) + float(multipliers @ b)
        best = max(best, value)
        # the window: the vertex whose int16 version realises the largest clipped error
        vertex = _integer_vertex(res.x, c, a, b)
        realised = abs(float(np.clip(hq @ vertex, fx.INT16_MIN, fx.INT16_MAX)
                             - np.clip(h @ vertex, fx.INT16_MIN, fx.INT16_MAX)))
        if realised > reached:
            window, reached = vertex, realised
    return best + SAFETY_LSB, tuple(int(v) for v in window)


def _integer_vertex(x, c, a, b) -> np.ndarray:
    """The LP vertex made int16: its few fractional coordinates rounded down or up, the
    combination inside the constraints (a large tap's coordinate moves h . x by up to
    h_k / 2, which plain rounding could push out of range) with the largest objective."""
    base = np.floor(x + 1e-9)
    fractional = np.flatnonzero(np.abs(x - np.round(x)) > 1e-6)[:MAX_FRACTIONAL]
    best, best_value = np.round(x), -np.inf
    for bits in range(1 << len(fractional)):
        trial = np.round(x).copy()
        for i, k in enumerate(fractional):
            trial[k] = base[k] + ((bits >> i) & 1)
        trial = np.clip(trial, fx.INT16_MIN, fx.INT16_MAX)
        if np.all(a @ trial <= b + 1e-9) and float(c @ trial) > best_value:
            best, best_value = trial, float(c @ trial)
    return best.astype(np.int64)
