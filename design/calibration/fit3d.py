"""3-D magnetometer calibration: hard-iron sphere fit and full ellipsoid fit (hard iron
plus a symmetric soft-iron matrix), each an algebraic start refined by a geometric
nonlinear least-squares problem solved with casadi (ipopt).

Geometric problem (normalised coordinates q = (p - mean) / scale, so every parameter is
of order one):

    ellipsoid: minimise sum_i (|M (q_i - o)| - 1)^2   over o (3) and symmetric M (6)
    sphere:    minimise sum_i (|q_i - o| - rho)^2       over o (3) and rho

The residual |M (q - o)| - 1 is the radial distance of the corrected sample from the unit
sphere: the quantity heading and tilt compensation actually depend on. The algebraic
starts: the sphere from the linear |q|^2 = 2 o.q + (rho^2 - |o|^2); the ellipsoid from
the general quadric q' A q + 2 b.q = 1 (origin = data mean, inside any ellipsoid the data
surround), centre -A^-1 b, shape A / (1 + b' A^-1 b); when that quadric is not an
ellipsoid (partial coverage), the sphere fit starts it instead.

algorithm="algebraic" is the on-device estimator in float64 (kernel3d.py states it): the
quadric (p - c)' Q (p - c) = k with trace Q = 3 by linear least squares, the target
r^2 = x^2 + y^2 + z^2 and the unknowns of the deviations of Q from I (none for the sphere;
x^2 - z^2 and y^2 - z^2 for the diagonal, NXP's 7-parameter model; all five for the
full, 10-parameter one), the linear terms and the constant. It is Euclidean-invariant
(translating or rotating the data moves the fit with them) and has no iteration; the C
agrees with it to 1 LSB. On full-sphere data it lies close to the geometric fit (the
HamaguRe recording: offsets within 7 counts, gains within 0.3 %); with partial coverage
or much noise the geometric fit is the better estimate.

Quality and verdict as for the 2-D fits (quality.py): the condition number and offset
standard error of the radial-residual model at the solution, and the coverage of the
sphere by the corrected directions (an ellipsoid needs the whole sphere; a sphere fit,
with 4 parameters, tolerates a larger empty cap).
"""
from __future__ import annotations

import math

import numpy as np

from .quality import Calibration, CalibrationError, as_points, check_radius, finish

ALGORITHM = "algebraic start + geometric refinement (casadi/ipopt)"   # both fits' Calibration.algorithm
ALGEBRAIC = "algebraic least squares, trace Q = 3 (the on-device estimator)"
ALGORITHMS = ("geometric", "algebraic")
SOFT_IRON = {"full": 5, "diagonal": 2}     # deviations of Q from I the ellipsoid fits
IPOPT_OPTIONS = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                 "ipopt.tol": 1e-12, "ipopt.max_iter": 200}


def _normalise(arr: np.ndarray):
    mean = arr.mean(axis=0)
    scale = float(np.sqrt(np.mean(np.sum((arr - mean) ** 2, axis=1))))
    return (arr - mean) / scale, mean, scale


def _solve(residual_fn, x0: np.ndarray, nvar: int):
    """Minimise |r(x)|^2 with ipopt; returns (x, converged)."""
    import casadi as ca

    x = ca.MX.sym("x", nvar)
    r = residual_fn(x)
    nlp = {"x": x, "f": ca.sumsqr(r)}
    solver = ca.nlpsol("calibration", "ipopt", nlp, IPOPT_OPTIONS)
    sol = solver(x0=ca.DM(x0))
    converged = bool(solver.stats().get("success", False))
    xs = np.asarray(sol["x"], dtype=float).ravel()
    return xs, converged


def _sphere_algebraic(q: np.ndarray) -> tuple[np.ndarray, float]:
    A = np.column_stack([2.0 * q, np.ones(len(q))])
    sol, *_ = np.linalg.lstsq(A, np.sum(q * q, axis=1), rcond=None)
    o = sol[:3]
    rho2 = sol[3] + o @ o
    rho = math.sqrt(rho2) if rho2 > 0 else float(np.mean(np.linalg.norm(q - o, axis=1)))
    return o, rho


def _check_algorithm(algorithm: str) -> None:
    if algorithm not in ALGORITHMS:
        raise CalibrationError(f"unknown algorithm {algorithm!r}: one of {', '.join(ALGORITHMS)}")


def algebraic_quadric(arr: np.ndarray, deviations: int) -> dict:
    """The on-device estimator in float64 (module doc): centre, Q (trace 3), k, the fit
    error sqrt(SSR / N) / (2 k) and the unknowns, for 0, 2 or 5 deviations of Q from I.
    The data are centred on the integer box centre, as the C centres its sums."""
    origin = np.floor((arr.min(axis=0) + arr.max(axis=0)) / 2.0)
    x, y, z = (arr - origin).T
    dev_columns = [x * x - z * z, y * y - z * z, x * y, x * z, y * z][:deviations]
    design = np.column_stack(dev_columns + [x, y, z, np.ones(len(x))])
    target = x * x + y * y + z * z
    sol, *_ = np.linalg.lstsq(design, -target, rcond=None)
    a, b, d, e, f = list(sol[:deviations]) + [0.0] * (5 - deviations)
    lin, g = sol[deviations:deviations + 3], sol[deviations + 3]
    Q = np.eye(3) + np.array([[a, d / 2, e / 2], [d / 2, b, f / 2], [e / 2, f / 2, -a - b]])
    w = np.linalg.eigvalsh(Q)
    if w.min() <= 0:
        raise CalibrationError("algebraic fit: the quadric is no ellipsoid (the samples do not surround the field)")
    c = -np.linalg.solve(Q, lin) / 2.0
    k = float(c @ Q @ c - g)
    if k <= 0:
        raise CalibrationError("algebraic fit: the quadric is no real ellipsoid (k <= 0)")
    residual = design @ sol + target
    return {"centre": origin + c, "Q": Q, "k": k, "unknowns": sol,
            "fit_error": float(np.sqrt(np.mean(residual**2)) / (2.0 * k))}


def _fit_algebraic(arr, method: str, deviations: int, radius: float | None) -> Calibration:
    fit = algebraic_quadric(arr, deviations)
    w, V = np.linalg.eigh(fit["Q"] / fit["k"])
    unit = V @ np.diag(np.sqrt(w)) @ V.T                   # sqrtm(Q / k): raw -> unit sphere
    semi_axes = 1.0 / np.sqrt(w)
    r = float(semi_axes.max()) if radius is None else check_radius(radius)
    geometry = {"centre": fit["centre"].tolist(), "semi_axes": semi_axes.tolist(), "axes": V.T.tolist(),
                "k": fit["k"], "field_raw": float(np.sqrt(fit["k"])), "fit_error": fit["fit_error"],
                "parameters": {0: 4, 2: 7, 5: 10}[deviations]}
    model = {0: "isotropic", 2: "diagonal", 5: "symmetric"}[deviations]
    return finish(arr, method, fit["centre"], r * unit, r, geometry, model=model, algorithm=ALGEBRAIC)


def fit_sphere(points, radius: float | None = None, algorithm: str = "geometric") -> Calibration:
    """Hard iron only: offset = the centre of the best sphere, M = (radius / rho) I.
    radius=None keeps the raw scale (M = I). algorithm: "geometric" (default) or
    "algebraic" (the on-device 4-parameter estimator)."""
    import casadi as ca

    _check_algorithm(algorithm)
    arr = as_points(points, 3, "sphere")
    if algorithm == "algebraic":
        if radius is None:
            radius = math.sqrt(algebraic_quadric(arr, 0)["k"])
        return _fit_algebraic(arr, "sphere", 0, radius)
    q, mean, scale = _normalise(arr)
    o0, rho0 = _sphere_algebraic(q)
    P = ca.DM(q)
    n = len(q)

    def residual(x):
        d = P - ca.repmat(x[:3].T, n, 1)
        return ca.sqrt(ca.sum2(d * d)) - x[3]

    xs, converged = _solve(residual, np.r_[o0, rho0], 4)
    centre = mean + scale * xs[:3]
    rho = abs(xs[3]) * scale
    r = rho if radius is None else check_radius(radius)
    reasons = [] if converged else ["not converged: the geometric refinement (ipopt) stopped early"]
    geometry = {"centre": centre.tolist(), "radius_raw": rho, "algebraic_centre": (mean + scale * o0).tolist()}
    return finish(arr, "sphere", centre, (r / rho) * np.eye(3), r, geometry, model="isotropic",
                  algorithm=ALGORITHM, extra_reasons=reasons)


def fit_ellipsoid(points, radius: float | None = None, algorithm: str = "geometric",
                  soft_iron: str = "full") -> Calibration:
    """Hard iron + symmetric soft iron: corrected = M (raw - offset) lies on a sphere of
    the given radius (None: the largest semi-axis, every gain >= 1, as the thesis's
    2-D scale). Needs samples over the whole sphere of orientations. algorithm:
    "geometric" (default) or "algebraic" (the on-device estimator); soft_iron "diagonal"
    (algebraic only) fits axis gains without cross terms (NXP's 7 parameters)."""
    import casadi as ca

    _check_algorithm(algorithm)
    if soft_iron not in SOFT_IRON or (soft_iron == "diagonal" and algorithm != "algebraic"):
        raise CalibrationError(f"soft_iron {soft_iron!r}: 'full', or 'diagonal' with algorithm='algebraic'")
    arr = as_points(points, 3, "ellipsoid")
    if algorithm == "algebraic":
        return _fit_algebraic(arr, "ellipsoid", SOFT_IRON[soft_iron], radius)
    q, mean, scale = _normalise(arr)
    start, start_kind = _ellipsoid_algebraic(q)
    P = ca.DM(q)
    n = len(q)

    def residual(x):
        M = ca.vertcat(ca.horzcat(x[3], x[6], x[7]), ca.horzcat(x[6], x[4], x[8]), ca.horzcat(x[7], x[8], x[5]))
        d = P - ca.repmat(x[:3].T, n, 1)
        y = ca.mtimes(d, M)
        return ca.sqrt(ca.sum2(y * y)) - 1.0

    xs, converged = _solve(residual, start, 9)
    Mn = np.array([[xs[3], xs[6], xs[7]], [xs[6], xs[4], xs[8]], [xs[7], xs[8], xs[5]]])
    # |M d| = |sqrtm(M'M) d|: take the symmetric positive-definite representative.
    w, V = np.linalg.eigh(Mn.T @ Mn)
    if w.min() <= 0:
        raise CalibrationError("ellipsoid: the fit collapsed (a singular soft-iron matrix): "
                               "the samples do not surround the field")
    unit_n = V @ np.diag(np.sqrt(w)) @ V.T
    centre = mean + scale * xs[:3]
    unit = unit_n / scale                                  # raw -> unit sphere
    gains, axes = np.linalg.eigh(unit)
    semi_axes = 1.0 / gains                               # raw counts, ascending gain = descending axis
    r = float(semi_axes.max()) if radius is None else check_radius(radius)
    reasons = [] if converged else ["not converged: the geometric refinement (ipopt) stopped early"]
    geometry = {"centre": centre.tolist(), "semi_axes": semi_axes.tolist(), "axes": axes.T.tolist(),
                "start": start_kind}
    return finish(arr, "ellipsoid", centre, r * unit, r, geometry, model="symmetric",
                  algorithm=ALGORITHM, extra_reasons=reasons)


def _ellipsoid_algebraic(q: np.ndarray) -> tuple[np.ndarray, str]:
    """Start vector (o, m00, m11, m22, m01, m02, m12) in normalised coordinates."""
    x, y, z = q.T
    D = np.column_stack([x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, 2 * x, 2 * y, 2 * z])
    v, *_ = np.linalg.lstsq(D, np.ones(len(q)), rcond=None)
    A = np.array([[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]])
    b = v[6:9]
    try:
        centre = -np.linalg.solve(A, b)
        k = 1.0 + b @ np.linalg.solve(A, b)
        Qn = A / k
        w, V = np.linalg.eigh(Qn)
        if np.all(w > 0) and np.all(np.isfinite(w)):
            S = V @ np.diag(np.sqrt(w)) @ V.T
            return np.r_[centre, S[0, 0], S[1, 1], S[2, 2], S[0, 1], S[0, 2], S[1, 2]], "quadric"
    except np.linalg.LinAlgError:
        pass
    o, rho = _sphere_algebraic(q)
    return np.r_[o, 1 / rho, 1 / rho, 1 / rho, 0.0, 0.0, 0.0], "sphere (the quadric was no ellipsoid)"
