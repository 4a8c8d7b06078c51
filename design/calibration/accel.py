"""Accelerometer calibration at design time: offset, gain and cross-axis per axis from
static readings, as `corrected = K (raw - offset)` with K symmetric positive definite
(gains on the diagonal, cross-axis terms off it), |corrected| = one g in the chosen
output counts. The same struct and correction as the magnetometer (kernel.py:
quantize, correct_model); the C checks the kind and the limits (design/frame.py).

Why K symmetric: from readings of gravity alone K is known only up to a rotation (Q K
maps every static reading onto the sphere as well). The symmetric K adds no rotation;
the rotation between the sensor and the body is the mounting alignment's business
(alignment.py), one rotation for both sensors.

Two fits, both least squares:

- six-position: the device at rest with each sensor axis pointing up and down (six
  orientations, found from the data: the axis and sign of each reading's largest
  component). The orientations are known, so the fit is linear: raw_i = A u_i + offset
  with u_i the unit vector of the axis pointing up (the specific force a resting
  accelerometer reads points up), by least squares over every reading (12 unknowns,
  3 per reading), K_full = A^-1 (scaled to `radius`). K_full = R S (polar
  decomposition): S symmetric is the calibration; R, the rotation between the
  positions' reference (a table, a fixture) and the sensor, is reported (geometry
  "fixture_rotation_deg"): with the device in its enclosure against a square reference
  it is the mounting rotation. Positions that are not square (held by hand) put their
  error into K: 1 deg off gives cross-axis terms of up to 1.7 %.
- tumble: static readings in many orientations, unknown: the geometric least squares
  min sum (|K (raw - offset)| - radius)^2 over offset and symmetric K (9 parameters) —
  the ellipsoid fit of fit3d.py, which needs the orientations spread over the sphere.

Verdict (besides the fits' own): residual above 1 % rms of 1 g (motion in the
"static" readings, a sensor beyond its range), and the limits of the spec's
[accelerometer] table that the C refuses (design/frame.py: gain, cross-axis).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .fit3d import fit_ellipsoid
from .quality import (MAX_GAP_DEG_3D, Calibration, CalibrationError, Quality, Verdict, as_points,
                      magnitude_spread, sphere_coverage)

MAX_ACCEL_RESIDUAL = 0.01          # |corrected| / 1 g - 1, rms over the static readings
SIX_POSITIONS = ("+x", "-x", "+y", "-y", "+z", "-z")
METHODS = ("six-position", "tumble")


def position_labels(points: np.ndarray) -> list[str]:
    """The axis pointing up in each static reading: sign and axis of its largest component."""
    idx = np.argmax(np.abs(points), axis=1)
    return [("+" if points[i, j] > 0 else "-") + "xyz"[j] for i, j in enumerate(idx)]


def polar_rotation(K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """K = R S with R a rotation and S symmetric positive definite (K non-singular)."""
    u, sv, vt = np.linalg.svd(K)
    R = u @ vt
    S = vt.T @ np.diag(sv) @ vt
    if np.linalg.det(R) < 0:
        raise CalibrationError("accelerometer: the fitted matrix mirrors the axes (det < 0): an axis sign is "
                               "wrong in the log")
    return R, S


def rotation_angle_deg(R: np.ndarray) -> float:
    return math.degrees(math.acos(max(-1.0, min(1.0, (float(np.trace(R)) - 1.0) / 2.0))))


def fit_accel_six_position(points, radius: float) -> Calibration:
    """Six-position calibration of (N, 3) static readings (every up/down orientation of
    every axis at least once; more readings per position average the noise)."""
    arr = as_points(points, 3, "six-position")
    labels = position_labels(arr)
    missing = [p for p in SIX_POSITIONS if p not in labels]
    if missing:
        raise CalibrationError(f"six-position: no reading with {', '.join(missing)} pointing up (found "
                               f"{', '.join(sorted(set(labels)))}): each axis up and down once, at rest")
    up = np.zeros_like(arr)
    for i, label in enumerate(labels):
        up[i, "xyz".index(label[1])] = 1.0 if label[0] == "+" else -1.0
    design = np.column_stack([up, np.ones(len(arr))])
    sol, *_ = np.linalg.lstsq(design, arr, rcond=None)        # raw = up @ A^T + offset
    A, offset = sol[:3].T, sol[3]
    K_full = np.linalg.inv(A) * radius
    R, S = polar_rotation(K_full / radius)
    geometry = {"positions": {p: int(labels.count(p)) for p in SIX_POSITIONS},
                "fixture_rotation_deg": rotation_angle_deg(R), "fixture_rotation": R.tolist()}
    return _finish(arr, "accel_six_position", "six-position, linear least squares on the known orientations",
                   offset, S * radius, radius, geometry, condition=float(np.linalg.cond(design)))


def fit_accel_tumble(points, radius: float) -> Calibration:
    """Free-orientation calibration of (N, 3) static readings spread over the sphere."""
    cal = fit_ellipsoid(points, radius)
    arr = np.asarray(points, float)
    return _finish(arr, "accel_tumble", "tumble: " + cal.algorithm, np.asarray(cal.offset), cal.M, radius,
                   cal.geometry, condition=cal.quality.condition, offset_std=cal.quality.offset_std,
                   extra=[r for r in cal.verdict.reasons if not r.startswith("poor fit")])


def fit_accel(points, method: str, radius: float) -> Calibration:
    if method == "six-position":
        return fit_accel_six_position(points, radius)
    if method == "tumble":
        return fit_accel_tumble(points, radius)
    raise ValueError(f"unknown accelerometer method {method!r} (known: {', '.join(METHODS)})")


def _finish(arr, method, algorithm, offset, K, radius, geometry, condition=None, offset_std=None,
            extra=()) -> Calibration:
    corrected = (arr - offset) @ np.asarray(K).T
    rel = np.linalg.norm(corrected, axis=1) / radius - 1.0
    coverage, gap = sphere_coverage(corrected)
    quality = Quality(samples=int(len(arr)), residual_rms=float(np.sqrt(np.mean(rel**2))),
                      magnitude_spread_before=magnitude_spread(arr), magnitude_spread_after=magnitude_spread(corrected),
                      coverage=coverage, largest_gap_deg=gap, condition=condition, offset_std=offset_std)
    reasons = list(extra)
    if quality.residual_rms > MAX_ACCEL_RESIDUAL:
        reasons.append(f"poor fit: |corrected| differs from 1 g by {100 * quality.residual_rms:.2f} % rms (more than "
                       f"{100 * MAX_ACCEL_RESIDUAL:.0f} %): motion during the static readings, or a reading beyond "
                       "the sensor's range")
    if method == "accel_tumble" and gap > MAX_GAP_DEG_3D["ellipsoid"] and not any(
            r.startswith("poor coverage") for r in reasons):
        reasons.append(f"poor coverage: an empty cap of {gap:.0f} degrees on the sphere of orientations")
    return Calibration(method, 3, tuple(float(v) for v in offset), tuple(tuple(float(v) for v in row) for row in K),
                       float(radius), quality, Verdict(not reasons, tuple(reasons)), geometry, algorithm)


def with_limits(cal: Calibration, violations: list[str]) -> Calibration:
    """The calibration with the C's refusals (design/frame.py) added to its verdict."""
    if not violations:
        return cal
    reasons = tuple(cal.verdict.reasons) + tuple(f"out of limits: {v}" for v in violations)
    return dataclasses.replace(cal, verdict=Verdict(False, reasons))
