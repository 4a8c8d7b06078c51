"""Magnetometer calibration fits (thesis section 5.2): min/max and best ellipse. The
result, quality figures and verdict every fit returns are in quality.py, the 3-D fits
(sphere, ellipsoid) in fit3d.py, the fixed-point parameter struct of the C in kernel.py.

Model. A raw reading is  raw = offset + W u  where u is the field in the body frame,
offset the hard-iron field and W the soft-iron (and scale-factor) distortion. Every fit
returns the correction

    corrected = M (raw - offset)

with M symmetric positive definite. From magnetic data alone M is known only up to a
rotation (any R M also maps the ellipse onto a circle); the symmetric choice is the one
that adds no rotation of its own, so a symmetric distortion W (which soft iron is, to
first order) is undone exactly: M W = (radius / |u|) I.

The thesis's equations, and where this module departs from them:

- (5-2), (5-3) min/max: x_sf = max(1, (y_max - y_min) / (x_max - x_min)), y_sf likewise,
  x_off = ((x_max - x_min)/2 - x_max) x_sf, corrected x' = x x_sf + x_off. That is
  M = diag(x_sf, y_sf), offset = the box centre, exactly what `fit_minmax` returns with
  the thesis scale (radius=None). It cannot undo a rotated ellipse (an off-diagonal W).
- (5-4) conic x^2 + A xy + B y^2 + C x + D y + E = 0 by least squares: the on-device fit
  in C uses exactly this estimator (`algorithm="thesis-ls"`). The design-time default is
  the ellipse-specific, numerically stable fit of Halir & Flusser (1998) on centred,
  scaled data (`algorithm="halir-flusser"`): it always returns an ellipse.
- (5-6) centre and axes: the printed closed forms have typos; here they come from the
  conic's matrix form. With Q = [[a, b/2], [b/2, c]] the centre is p0 = -Q^-1 [d, e] / 2,
  k = p0' Q p0 - f, and the ellipse is (p - p0)' (Q/k) (p - p0) = 1: semi-axes
  1/sqrt(eig(Q/k)), tilt alpha = angle of the eigenvector of the smaller eigenvalue
  (the major axis), in [0, pi), counter-clockwise from +x in the (x, y) plane of the data.
- (5-7), (5-8) map ellipse -> circle: (5-7) as printed, R(alpha) diag(1/x_sf, 1/y_sf), maps
  the circle onto the ellipse; its inverse diag(x_sf, y_sf) R(alpha)^T lands in the
  ellipse's principal frame, i.e. rotates every heading by alpha. We use the symmetric
  M = R(alpha) diag(x_sf, y_sf) R(alpha)^T (= radius * sqrtm(Q/k)), with the thesis's
  gains (5-8) x_sf = max(1, b/a), y_sf = max(1, a/b) when radius=None.

Scale (`radius`): None keeps the thesis's scale (the major semi-axis; every gain >= 1);
a number maps the fitted ellipse onto a circle of that radius (in output counts, e.g.
8192 so that the corrected field uses a quarter of the int16 range, whatever the raw
sensitivity).

Level 2-D fits calibrate x and y only. z is not observed by a level turn: it gets the
geometric-mean gain sqrt(det M_xy), so a z axis whose sensitivity matches the x/y average
stays consistent for tilt compensation (the C does the same), and the offset `z_offset`
(0 unless known: half the sum of the mean z of an upright and an upside-down turn, or the
middle of the z range of a tumble; docs/calibration.md).

Scale at any inclination: with the turn's raw z values given (`z`), `radius` is the TOTAL
field's output magnitude, as in the C: V = the turn's z level (ellipse: the mean, min/max:
the middle of the range) minus z_offset, and the horizontal circle gets radius
radius / sqrt(1 + det(U) V^2) (U the unit map, ellipse -> unit circle), so that
|corrected| = radius however steep the field; without z the radius is the horizontal one.
The z values also check that the turn lies in the sensor's x-y plane (`check_level_plane`).

Heading convention (body x forward, y right, z down; heading clockwise from magnetic
north seen from above, 0 = north): a level sensor at heading psi measures the
horizontal field as (x, y) = H (cos psi, -sin psi), so psi = atan2(-y, x) mod 360.
`level_heading_deg` implements it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .quality import Calibration, CalibrationError, as_points, check_radius, finish

ELLIPSE_ALGORITHMS = ("halir-flusser", "thesis-ls")
PLANE_TILT_MAX_DEG = 30.0      # a level turn's plane may be tilted this much from the sensor's x-y plane


def level_plane_tilt_deg(points_xyz) -> float:
    """Angle between the sensor's z axis and the normal of the plane the (x, y, z) samples
    of a level turn lie in (least squares: the smallest principal axis)."""
    arr = np.asarray(points_xyz, float)
    _, _, vt = np.linalg.svd(arr - arr.mean(axis=0), full_matrices=False)
    return float(np.degrees(np.arccos(min(1.0, abs(vt[-1, 2])))))


def check_level_plane(points_xyz, method: str) -> float:
    """CalibrationError when a level turn's samples do not lie in the sensor's x-y plane
    (a mount whose z axis is not vertical, or no level turn at all); else the tilt."""
    tilt = level_plane_tilt_deg(points_xyz)
    if tilt > PLANE_TILT_MAX_DEG:
        raise CalibrationError(f"{method}: the samples lie in a plane tilted {tilt:.0f} degrees from the sensor's x-y "
                               f"plane (at most {PLANE_TILT_MAX_DEG:.0f}): a 2-D fit needs a level turn with the "
                               "sensor's z axis vertical; for another mount use a 3-D fit (sphere, ellipsoid)")
    return tilt


def _level_z(z, points_xy, method: str, how) -> float | None:
    """The turn's z level (how: np.mean or the midrange), after the plane check."""
    if z is None:
        return None
    zs = np.asarray(z, float).ravel()
    if zs.shape[0] != points_xy.shape[0] or not np.all(np.isfinite(zs)):
        raise CalibrationError(f"{method}: z must hold one finite value per sample")
    check_level_plane(np.column_stack([points_xy, zs]), method)
    return float(how(zs))


def total_field_radius(radius: float, unit: np.ndarray, vertical: float) -> float:
    """The horizontal radius that puts the total field at `radius`: radius / sqrt(1 +
    det(U) V^2), U the 2 x 2 unit map (the z gain is sqrt(det) of the x, y map)."""
    return radius / math.sqrt(1.0 + float(np.linalg.det(unit)) * vertical * vertical)


def _midrange(v: np.ndarray) -> float:
    return float((v.min() + v.max()) / 2.0)


def level_heading_deg(x, y) -> np.ndarray:
    """Heading in [0, 360) from level body-frame field components (x forward, y right):
    psi = atan2(-y, x), clockwise from north seen from above."""
    return np.mod(np.degrees(np.arctan2(-np.asarray(y, float), np.asarray(x, float))), 360.0)


def wrap_deg(angle) -> np.ndarray:
    """Angle difference wrapped to [-180, 180)."""
    return np.mod(np.asarray(angle, float) + 180.0, 360.0) - 180.0


# --- min/max (thesis 5-2, 5-3) --------------------------------------------------------

def fit_minmax(points, radius: float | None = None, z=None, z_offset: float = 0.0) -> Calibration:
    """The thesis's min/max method on level (x, y) samples (N x 2) or, as its 3-D
    extension, on (x, y, z) samples (N x 3): offset = the centre of the bounding box,
    M = diag(radius / half-range). radius=None: the thesis's gains (5-2), the largest
    half-range kept (every gain >= 1). z, z_offset (2-D only): the module doc."""
    shape = np.shape(points)
    dims = shape[1] if len(shape) == 2 and shape[1] in (2, 3) else 2
    arr = as_points(points, dims, "minmax")
    level = _level_z(z, arr, "minmax", _midrange) if dims == 2 else None
    lo, hi = arr.min(axis=0), arr.max(axis=0)
    half = (hi - lo) / 2.0
    zero = np.flatnonzero(half == 0)
    if zero.size:
        names = ", ".join("xyz"[i] for i in zero)
        raise CalibrationError(f"minmax: no spread on axis {names}: min == max")
    centre = (hi + lo) / 2.0
    r = float(half.max()) if radius is None else check_radius(radius)
    geometry = {"min": lo.tolist(), "max": hi.tolist(), "centre": centre.tolist(), "half_range": half.tolist(),
                "thesis_scale_factors": (half.max() / half).tolist()}
    if level is not None and radius is not None:
        geometry["vertical_raw"] = level - z_offset
        r = total_field_radius(r, np.diag(1.0 / half), level - z_offset)
    gains = r / half
    M = np.diag(gains)
    algorithm = "bounding box" if dims == 2 else "bounding box (3-D)"
    return finish(arr, "minmax", centre, M, r, geometry, model=None, algorithm=algorithm, z_offset=z_offset)


# --- best ellipse (thesis 5-4 .. 5-8) -------------------------------------------------

@dataclass(frozen=True)
class EllipseGeometry:
    centre: tuple[float, float]
    semi_major: float
    semi_minor: float
    angle_rad: float                  # major axis from +x, counter-clockwise, [0, pi)
    unit_map: tuple[tuple[float, float], tuple[float, float]]   # sqrtm(Q/k): ellipse -> unit circle
    conic: tuple[float, ...]          # (a, b, c, d, e, f) normalised to a = 1

    def as_dict(self) -> dict:
        return {"centre": list(self.centre), "semi_major": self.semi_major, "semi_minor": self.semi_minor,
                "angle_rad": self.angle_rad, "angle_deg": math.degrees(self.angle_rad),
                "conic_x2_xy_y2_x_y_1": list(self.conic)}


def conic_to_ellipse(conic) -> EllipseGeometry:
    """Centre, semi-axes and tilt of a x^2 + b xy + c y^2 + d x + e y + f = 0.

    Raises CalibrationError for a conic that is not a real ellipse (b^2 - 4ac >= 0:
    hyperbola or parabola; or k <= 0: an imaginary ellipse or a single point)."""
    a, b, c, d, e, f = (float(v) for v in conic)
    Q = np.array([[a, b / 2.0], [b / 2.0, c]])
    disc = b * b - 4.0 * a * c
    if not disc < 0.0:
        kind = "hyperbola" if disc > 0 else "parabola"
        raise CalibrationError(f"ellipse: the fitted conic is a {kind} (b^2 - 4ac = {disc:.6g} >= 0), not an "
                               "ellipse: the samples do not go round the field (too short an arc, or a line)")
    p0 = -0.5 * np.linalg.solve(Q, np.array([d, e]))
    k = float(p0 @ Q @ p0 - f)
    Qn = Q / k if k != 0.0 else Q * np.inf
    w, V = np.linalg.eigh(Qn)
    if not (np.all(np.isfinite(w)) and w.min() > 0.0):
        raise CalibrationError(f"ellipse: the fitted conic is an imaginary ellipse or a point (k = {k:.6g})")
    semi = 1.0 / np.sqrt(w)                        # ascending w -> semi[0] is the major
    major = V[:, 0]
    angle = math.atan2(major[1], major[0]) % math.pi
    unit = V @ np.diag(np.sqrt(w)) @ V.T
    scale = a if a != 0 else 1.0
    return EllipseGeometry((float(p0[0]), float(p0[1])), float(semi[0]), float(semi[1]), float(angle),
                           tuple(tuple(float(v) for v in row) for row in unit),
                           tuple(float(v) / scale for v in (a, b, c, d, e, f)))


def ellipse_from_geometry(centre, semi_major: float, semi_minor: float, angle_rad: float):
    """The symmetric distortion W and centre of an ellipse: points centre + W u for
    |u| = sqrt(semi_major * semi_minor) (area-preserving; det W = 1) lie on it."""
    r = math.sqrt(semi_major * semi_minor)
    R = rotation2(angle_rad)
    W = R @ np.diag([semi_major / r, semi_minor / r]) @ R.T
    return np.asarray(centre, float), W, r


def rotation2(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def fit_ellipse(points, radius: float | None = None, algorithm: str = "halir-flusser", z=None,
                z_offset: float = 0.0) -> Calibration:
    """Best-ellipse fit of level (x, y) samples (N x 2), mapped onto a circle (z,
    z_offset: the module doc).

    algorithm: "halir-flusser" (default; ellipse-specific, stable) or "thesis-ls" (the
    thesis's (5-4) least squares with the x^2 coefficient fixed to 1: the estimator of
    the on-device fit in C). Both run on centred, scaled data; the geometry is mapped
    back exactly (a conic's algebraic distances are invariant under translation, and
    both normalisations are invariant under uniform scaling)."""
    if algorithm not in ELLIPSE_ALGORITHMS:
        raise CalibrationError(f"ellipse: unknown algorithm {algorithm!r}; choose one of {ELLIPSE_ALGORITHMS}")
    arr = as_points(points, 2, "ellipse")
    level = _level_z(z, arr, "ellipse", np.mean)
    mean = arr.mean(axis=0)
    scale = float(np.sqrt(np.mean(np.sum((arr - mean) ** 2, axis=1))))
    xn, yn = ((arr - mean) / scale).T
    D = np.column_stack([xn * xn, xn * yn, yn * yn, xn, yn, np.ones_like(xn)])
    if algorithm == "halir-flusser":
        conic_n = _halir_flusser(D)
    else:
        conic_n = _thesis_least_squares(D)
    geo_n = conic_to_ellipse(conic_n)
    centre = mean + scale * np.asarray(geo_n.centre)
    unit = np.asarray(geo_n.unit_map) / scale
    semi_major, semi_minor = geo_n.semi_major * scale, geo_n.semi_minor * scale
    conic = _denormalise_conic(geo_n.conic, mean, scale)
    geo = EllipseGeometry((float(centre[0]), float(centre[1])), semi_major, semi_minor, geo_n.angle_rad,
                          tuple(tuple(float(v) for v in row) for row in unit), conic)
    r = semi_major if radius is None else check_radius(radius)
    geometry = geo.as_dict()
    geometry["thesis_scale_factors"] = [1.0, semi_major / semi_minor]   # (5-8) along major, minor
    if level is not None and radius is not None:
        geometry["vertical_raw"] = level - z_offset
        r = total_field_radius(r, unit, level - z_offset)
    M2 = r * unit
    return finish(arr, "ellipse", centre, M2, r, geometry, model="symmetric", algorithm=algorithm, z_offset=z_offset)


def _halir_flusser(D: np.ndarray) -> np.ndarray:
    """Halir & Flusser (1998), "Numerically stable direct least squares fitting of
    ellipses": minimise |D a|^2 subject to 4ac - b^2 = 1, via the reduced 3 x 3
    eigenproblem."""
    D1, D2 = D[:, :3], D[:, 3:]
    S1, S2, S3 = D1.T @ D1, D1.T @ D2, D2.T @ D2
    try:
        T = -np.linalg.solve(S3, S2.T)
    except np.linalg.LinAlgError:
        raise CalibrationError("ellipse: singular scatter matrix (the samples do not determine a conic)") from None
    Mr = S1 + S2 @ T
    Mr = np.array([Mr[2] / 2.0, -Mr[1], Mr[0] / 2.0])
    w, V = np.linalg.eig(Mr)
    V = np.real(V)
    cond = 4.0 * V[0] * V[2] - V[1] ** 2
    candidates = np.flatnonzero((cond > 0) & (np.abs(np.imag(w)) < 1e-12 * (1 + np.abs(w))))
    if candidates.size == 0:
        raise CalibrationError("ellipse: no ellipse fits the samples (no eigenvector with 4ac - b^2 > 0)")
    i = candidates[np.argmin(np.real(w[candidates]))]
    a1 = V[:, i]
    return np.concatenate([a1, T @ a1])


def _thesis_least_squares(D: np.ndarray) -> np.ndarray:
    """(5-4): x^2 + A xy + B y^2 + C x + D y + E = 0, least squares in A..E."""
    theta, *_ = np.linalg.lstsq(D[:, 1:], -D[:, 0], rcond=None)
    return np.concatenate([[1.0], theta])


def _denormalise_conic(conic_n, mean, scale: float) -> tuple[float, ...]:
    """Coefficients in raw coordinates of the conic given for (p - mean) / scale, a = 1."""
    a, b, c, d, e, f = conic_n
    Q = np.array([[a, b / 2], [b / 2, c]]) / scale**2
    lin = np.array([d, e]) / scale
    # q(p) = (p-m)' Q (p-m) + lin' (p-m) + f
    Qm = Q @ mean
    lin_raw = lin - 2 * Qm
    f_raw = float(mean @ Qm - lin @ mean + f)
    out = np.array([Q[0, 0], 2 * Q[0, 1], Q[1, 1], lin_raw[0], lin_raw[1], f_raw])
    return tuple(float(v) for v in out / out[0])
