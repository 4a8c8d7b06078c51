"""What every magnetometer calibration fit returns and how it is judged: the result
(Calibration), the input checks, the quality figures (residual, magnitude spread,
coverage of the circle or sphere of directions, conditioning), the verdict and its
thresholds (documented in docs/calibration.md), and `finish`, which assembles all of
them for a fit's offset and matrix. The fits are in fit2d.py and fit3d.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# --- thresholds of the verdict (documented in docs/calibration.md) ---------------------
MIN_POINTS = {"minmax": 4, "ellipse": 6, "sphere": 6, "ellipsoid": 12, "six-position": 6}
SECTORS_2D = 24                 # the thesis's 15-degree sampling
MAX_GAP_DEG_2D = 60.0           # largest angular hole a 2-D fit may bridge
MAX_RESIDUAL_RMS = 0.05         # radial residual (relative): above it the data are no ellipse
MAX_CONDITION = 1.0e3           # of the geometric residual Jacobian, normalised parameters
MAX_OFFSET_STD = 0.005          # standard error of the offset / radius (0.005 ~ 0.3 degrees)
# Relative size of the smallest singular value of the centred points below which they
# are taken to lie on a line (2-D) or in a plane (3-D).
FLAT_TOLERANCE = 1.0e-9
# 3-D coverage: the corrected directions against a Fibonacci sphere.
COVERAGE_DIRECTIONS = 200          # evenly spread test directions (Fibonacci sphere)
COVERAGE_CAP_DEG = 30.0            # a direction is covered by a sample within this angle
MAX_GAP_DEG_3D = {"sphere": 90.0, "ellipsoid": 45.0}

METHODS = ("minmax", "ellipse", "sphere", "ellipsoid")


class CalibrationError(ValueError):
    """The input cannot be calibrated at all (too few points, NaN/inf, constant data,
    points on a line, no ellipse through them). The message says what and why."""


@dataclass(frozen=True)
class Quality:
    """Figures of merit of one fit, all computed from the corrected samples.

    residual_rms            rms of |corrected| / radius - 1 (the geometric radial residual)
    magnitude_spread_before std/mean of the raw magnitude (2-D: of |(x, y)|)
    magnitude_spread_after  std/mean of |corrected| (2-D: of the corrected (x, y))
    coverage                2-D: fraction of the 24 15-degree sectors (centred on multiples
                            of 15 degrees) of the corrected direction holding a sample;
                            3-D: fraction of 200 evenly spread directions within 30
                            degrees of a corrected sample
    largest_gap_deg         2-D: largest angular hole between corrected samples; 3-D:
                            angular radius of the largest empty cap (max over the 200
                            directions of the angle to the nearest sample)
    condition               sigma_max / sigma_min of the Jacobian of the radial residuals
                            |M (raw - offset)| / radius - 1 with respect to the offset and
                            the symmetric matrix at the solution, in coordinates scaled to
                            the data (so every parameter is of order one); None for min/max
                            (it solves nothing)
    offset_std              standard error of the offset relative to the radius, from the
                            same Jacobian and the residual variance (1 % ~ 0.6 degrees of
                            heading); None for min/max
    """

    samples: int
    residual_rms: float
    magnitude_spread_before: float
    magnitude_spread_after: float
    coverage: float
    largest_gap_deg: float
    condition: float | None
    offset_std: float | None = None

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class Verdict:
    """ok is True when no reason was found; reasons say what is wrong and what to do."""

    ok: bool
    reasons: tuple[str, ...] = ()

    @property
    def summary(self) -> str:
        if self.ok:
            return "good"
        kinds = []
        for r in self.reasons:
            kind = r.split(":", 1)[0]
            if kind not in kinds:
                kinds.append(kind)
        return ", ".join(kinds)


@dataclass(frozen=True)
class Calibration:
    """One fit: corrected = matrix @ (raw - offset), in 3-D (2-D fits pass z through)."""

    method: str                               # minmax | ellipse | sphere | ellipsoid | identity
    dims: int                                 # 2: level x, y calibrated; 3: x, y, z
    offset: tuple[float, float, float]
    matrix: tuple[tuple[float, float, float], ...]
    radius: float                             # |corrected| the fit aims at
    quality: Quality
    verdict: Verdict
    geometry: dict = field(default_factory=dict)   # centre, semi-axes, angle/axes, conic
    algorithm: str = ""

    @property
    def M(self) -> np.ndarray:
        return np.array(self.matrix, dtype=float)

    @property
    def b(self) -> np.ndarray:
        return np.array(self.offset, dtype=float)

    def apply(self, raw) -> np.ndarray:
        """Correct raw samples (N x 2 or N x 3, or one sample); float64."""
        raw = np.asarray(raw, dtype=float)
        single = raw.ndim == 1
        pts = np.atleast_2d(raw)
        n = pts.shape[1]
        out = (pts - self.b[:n]) @ self.M[:n, :n].T
        return out[0] if single else out


def identity_calibration() -> Calibration:
    """The thesis's "defaults zero when never calibrated": zero offset, unit matrix."""
    q = Quality(0, float("nan"), float("nan"), float("nan"), 0.0, 360.0, None)
    return Calibration("identity", 3, (0.0, 0.0, 0.0), tuple(tuple(r) for r in np.eye(3)), float("nan"),
                       q, Verdict(False, ("uncalibrated: identity parameters",)))


# --- input checks ---------------------------------------------------------------------

def as_points(points, dims: int, method: str) -> np.ndarray:
    """A finite float64 N x dims array, or CalibrationError naming the problem."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise CalibrationError(f"{method}: samples are not numbers ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] != dims:
        raise CalibrationError(f"{method}: expected an N x {dims} array of samples, got shape {arr.shape}")
    need = MIN_POINTS[method]
    if arr.shape[0] < need:
        raise CalibrationError(f"{method}: too few samples: {arr.shape[0]} given, at least {need} needed")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        shown = ", ".join(str(int(i)) for i in bad[:10])
        raise CalibrationError(f"{method}: {bad.size} sample(s) are NaN or infinite (rows {shown}"
                               f"{', ...' if bad.size > 10 else ''})")
    spans = np.ptp(arr, axis=0)
    if np.all(spans == 0):
        raise CalibrationError(f"{method}: constant data: all {arr.shape[0]} samples are equal")
    centred = arr - arr.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if sv[-1] <= FLAT_TOLERANCE * sv[0]:
        where = "on a line" if dims == 2 or sv[1] <= FLAT_TOLERANCE * sv[0] else "in a plane"
        raise CalibrationError(f"{method}: the samples lie {where} (singular values {sv.tolist()}): "
                               "turn the device so that the field sweeps a full "
                               + ("circle" if dims == 2 else "sphere"))
    return arr


# --- quality figures ------------------------------------------------------------------

def magnitude_spread(v: np.ndarray) -> float:
    m = np.linalg.norm(v, axis=1)
    mean = float(m.mean())
    return float(m.std() / mean) if mean > 0 else math.inf


def angular_gap_deg(xy: np.ndarray) -> tuple[float, float]:
    """(fraction of the 24 15-degree sectors holding a sample, largest gap in degrees)
    of the directions of 2-D vectors."""
    ang = np.sort(np.mod(np.degrees(np.arctan2(xy[:, 1], xy[:, 0])), 360.0))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 360.0]]))
    width = 360.0 / SECTORS_2D
    # Sectors centred on multiples of 15 degrees, where the thesis's samples sit.
    sectors = np.unique(np.floor((ang + width / 2.0) / width).astype(int) % SECTORS_2D)
    return float(sectors.size / SECTORS_2D), float(gaps.max())


def fibonacci_directions(n: int = COVERAGE_DIRECTIONS) -> np.ndarray:
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = math.pi * (1.0 + math.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def sphere_coverage(corrected: np.ndarray) -> tuple[float, float]:
    """(fraction of the test directions within 30 degrees of a sample, largest empty cap
    radius in degrees) of the directions of 3-D vectors."""
    u = corrected / np.linalg.norm(corrected, axis=1, keepdims=True)
    grid = fibonacci_directions()
    best = np.full(len(grid), -1.0)
    for start in range(0, len(u), 4096):
        best = np.maximum(best, (grid @ u[start:start + 4096].T).max(axis=1))
    angle = np.degrees(np.arccos(np.clip(best, -1.0, 1.0)))
    return float(np.mean(angle <= COVERAGE_CAP_DEG)), float(angle.max())


def geometric_uncertainty(arr: np.ndarray, centre, M: np.ndarray, radius: float,
                          model: str = "symmetric") -> tuple[float, float]:
    """(condition, offset_std) of the radial residual model at a solution (see Quality).

    Coordinates are scaled by s = rms |raw - centre| (so the offset is in units of about
    one radius and the unit map Mn = M s / radius is of order one); the parameters are
    the offset (n) and the upper triangle of the symmetric Mn (n(n+1)/2), or for the
    "isotropic" model (sphere fit) the offset and one scale."""
    n = arr.shape[1]
    d0 = arr - np.asarray(centre, float)
    s = float(np.sqrt(np.mean(np.sum(d0 * d0, axis=1))))
    q = d0 / s
    Mn = np.asarray(M, float) * s / radius
    y = q @ Mn.T
    norm = np.linalg.norm(y, axis=1)
    r = norm - 1.0
    cols = [-(y @ Mn) / norm[:, None]]                          # d r / d offset
    if model == "isotropic":
        cols.append((norm / Mn[0, 0])[:, None])
    for j in range(n if model == "symmetric" else 0):
        for k in range(j, n):
            g = y[:, j] * q[:, k] + (y[:, k] * q[:, j] if k != j else 0.0)
            cols.append((g / norm)[:, None])
    J = np.hstack(cols)
    sv = np.linalg.svd(J, compute_uv=False)
    condition = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
    dof = max(len(r) - J.shape[1], 1)
    sigma2 = float(r @ r) / dof
    try:
        cov = sigma2 * np.linalg.inv(J.T @ J)
        offset_std = float(np.sqrt(np.max(np.diag(cov)[:n]))) * s / float(np.mean(1.0 / np.linalg.eigvalsh(Mn / s)))
    except np.linalg.LinAlgError:
        offset_std = math.inf
    return condition, offset_std


# --- the result ---------------------------------------------------------------------

def check_radius(radius) -> float:
    r = float(radius)
    if not (math.isfinite(r) and r > 0):
        raise CalibrationError(f"radius must be a positive number, got {radius!r}")
    return r


def _coverage_reason(method: str, dims: int, gap: float) -> str | None:
    """The verdict's complaint about the largest hole between corrected directions, if any."""
    if dims == 2:
        limit = MAX_GAP_DEG_2D
        reason = (f"poor coverage: the samples leave a {gap:.0f} degree hole round the fitted centre "
                  f"(at most {limit:.0f} allowed): turn the device through a full level circle")
    else:
        # 3-D min/max needs the extremes of every axis: the whole sphere, as the ellipsoid.
        limit = MAX_GAP_DEG_3D["ellipsoid" if method == "minmax" else method]
        reason = (f"poor coverage: an empty cap of {gap:.0f} degrees radius on the sphere of field directions "
                  + (f"(at most {limit:.0f} allowed): 3-D min/max needs the extremes of every axis"
                     if method == "minmax" else
                     f"(at most {limit:.0f} allowed for a {method} fit): rotate the device through all orientations"))
    return reason if gap > limit else None


def finish(arr, method, centre, M_n, radius, geometry, model, algorithm, extra_reasons=()) -> Calibration:
    """Quality, verdict and the 3-D parameters of a fit on N x n points (n = 2 or 3).
    model: None (min/max: nothing solved) or the residual model of the geometric figures
    ("symmetric" matrix, or "isotropic": one scale, the sphere fit)."""
    n = arr.shape[1]
    centre = np.asarray(centre, float)
    M_n = np.asarray(M_n, float)
    condition = offset_std = None
    if model is not None:
        condition, offset_std = geometric_uncertainty(arr, centre, M_n, radius, model)
    corrected = (arr - centre) @ M_n.T
    rel = np.linalg.norm(corrected, axis=1) / radius - 1.0
    coverage, gap = angular_gap_deg(corrected[:, :2]) if n == 2 else sphere_coverage(corrected)
    quality = Quality(
        samples=int(arr.shape[0]),
        residual_rms=float(np.sqrt(np.mean(rel**2))),
        magnitude_spread_before=magnitude_spread(arr),
        magnitude_spread_after=magnitude_spread(corrected),
        coverage=coverage,
        largest_gap_deg=gap,
        condition=condition,
        offset_std=offset_std,
    )
    coverage_reason = _coverage_reason(method, n, gap)
    reasons = ([coverage_reason] if coverage_reason else []) + list(extra_reasons)
    if quality.residual_rms > MAX_RESIDUAL_RMS:
        reasons.append(f"poor fit: radial residual {100 * quality.residual_rms:.1f} % rms (more than "
                       f"{100 * MAX_RESIDUAL_RMS:.0f} %): the samples are not on one ellipse (tilt during the "
                       "turn, a moving disturbance, or too few points)")
    if condition is not None and condition > MAX_CONDITION:
        reasons.append(f"ill-conditioned: the {method} fit's condition number is {condition:.3g} (more than "
                       f"{MAX_CONDITION:.0e}): the samples do not determine every parameter"
                       + ("; a hard-iron sphere fit needs less coverage" if method == "ellipsoid" else ""))
    if offset_std is not None and offset_std > MAX_OFFSET_STD:
        reasons.append(f"uncertain: the offset's standard error is {100 * offset_std:.2g} % of the radius (more "
                       f"than {100 * MAX_OFFSET_STD:.1f} %): more samples, less noise or a wider sweep needed")
    if n == 2:
        M3 = np.eye(3)
        M3[:2, :2] = M_n
        M3[2, 2] = math.sqrt(max(np.linalg.det(M_n), 0.0))
        offset = (float(centre[0]), float(centre[1]), 0.0)
    else:
        M3 = M_n
        offset = tuple(float(v) for v in centre)
    return Calibration(method, n, offset, tuple(tuple(float(v) for v in row) for row in M3), float(radius),
                       quality, Verdict(not reasons, tuple(reasons)), geometry, algorithm)
