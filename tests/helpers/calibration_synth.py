"""Synthetic magnetometer data for the calibration tests, built from the thesis's own
ellipses (docs/thesis.md, Tables 5-2 and 5-6) and written independently of the code
under test: the distortion is applied forward here (circle -> ellipse), the fits must
undo it.

Conventions (docs/calibration.md): body x forward, y right, z down; heading psi
clockwise from magnetic north, so a level sensor at heading psi sees the horizontal
field (x, y) = H (cos psi, -sin psi), and psi = atan2(-y, x).

Thesis ellipses: "major" and "minor" are taken as semi-axes in ADC counts, the offsets
as the centre, the rotation (radians, unit not stated; radians fits the fit routine's
output best, as the thesis summary says) as the angle of the major axis from +x. The
distortion is the symmetric W = R diag(a, b) R' / sqrt(ab) (soft iron is symmetric to
first order) applied to a circle of radius sqrt(ab), so det W = 1.

Noise "like the thesis's repeated readings": the thesis reports at each of its 15-degree
positions the mean of repeated readings, not their spread. We model each sample as the
mean of REPEATS = 10 readings, each the true value plus Gaussian noise of
READING_NOISE = 1.5 counts per axis, rounded to whole ADC counts (about 0.27 degrees of
heading per reading at the Table 5-2 radius), so a sample's noise is about 0.5 counts.
"""
from __future__ import annotations

import math

import numpy as np

THESIS_ELLIPSES = {
    # name: (semi-major, semi-minor, centre x, centre y, rotation rad)
    "table_5_2": (334.4595, 316.1164, -185.5492, -10.2168, 1.8814),
    "table_5_6": (306.6696, 193.0893, -309.3336, -61.5721, 1.5880),
}
THESIS_MEAN_ERROR_DEG = 1.9        # Table 5-3: mean error after the best-ellipse correction
STEP_DEG = 15.0                    # the thesis's sampling of one level turn: 24 samples
REPEATS = 10
READING_NOISE = 1.5                # counts per axis, per reading
INCLINATION_DEG = 45.0             # Chengdu (the thesis's site): dip about 45 degrees
Z_OFFSET = 50.0                    # counts; the thesis gives no z figures, any value will do


def headings_deg(step: float = STEP_DEG) -> np.ndarray:
    return np.arange(0.0, 360.0, step)


def distortion(name: str):
    """(centre (2,), W (2x2, symmetric, det 1), radius of the undistorted circle)."""
    a, b, cx, cy, angle = THESIS_ELLIPSES[name]
    r = math.sqrt(a * b)
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s], [s, c]])
    W = R @ np.diag([a / r, b / r]) @ R.T
    return np.array([cx, cy]), W, r


def level_field(psi_deg, radius: float) -> np.ndarray:
    psi = np.radians(np.asarray(psi_deg, float))
    return radius * np.column_stack([np.cos(psi), -np.sin(psi)])


def heading_of(x, y) -> np.ndarray:
    return np.mod(np.degrees(np.arctan2(-np.asarray(y, float), np.asarray(x, float))), 360.0)


def heading_error_deg(xy, psi_deg) -> np.ndarray:
    """Signed heading error of level (x, y) samples against the true headings."""
    xy = np.asarray(xy, float)
    return np.mod(heading_of(xy[:, 0], xy[:, 1]) - np.asarray(psi_deg, float) + 180.0, 360.0) - 180.0


def rms(v) -> float:
    v = np.asarray(v, float)
    return float(np.sqrt(np.mean(v * v)))


def readings(clean: np.ndarray, rng, repeats: int = REPEATS, sigma: float = READING_NOISE) -> np.ndarray:
    """repeats x N x d integer readings: clean + N(0, sigma^2), rounded to whole counts."""
    return np.round(clean[None, :, :] + rng.normal(0.0, sigma, (repeats,) + clean.shape))


def noisy(clean: np.ndarray, rng, repeats: int = REPEATS, sigma: float = READING_NOISE) -> np.ndarray:
    """Mean of `repeats` readings (see `readings`): the thesis's averaged sample."""
    return readings(clean, rng, repeats, sigma).mean(axis=0)


def level_turn_clean(name: str, step: float = STEP_DEG):
    centre, W, r = distortion(name)
    psi = headings_deg(step)
    return psi, centre + level_field(psi, r) @ W.T


def level_turn(name: str, rng=None, step: float = STEP_DEG):
    """(psi_deg, raw (N x 2)) for one level turn; rng=None: exact (no noise, no rounding)."""
    psi, clean = level_turn_clean(name, step)
    return psi, (clean if rng is None else noisy(clean, rng))


def distortion_3d(name: str):
    """The thesis ellipse extended to 3-D: z has unit gain (the xy geometric mean) and
    offset Z_OFFSET; (offset (3,), W (3x3), horizontal radius, vertical component)."""
    centre, W2, r = distortion(name)
    W = np.eye(3)
    W[:2, :2] = W2
    vertical = r * math.tan(math.radians(INCLINATION_DEG))
    return np.r_[centre, Z_OFFSET], W, r, vertical


def random_rotations(n: int, rng) -> np.ndarray:
    """n uniformly random rotation matrices (from unit quaternions)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], 1)


def tumble(name: str, n: int, rng, noise: bool):
    """n raw 3-D samples over uniformly random orientations (a full calibration tumble)."""
    offset, W, r, vertical = distortion_3d(name)
    earth = np.array([r, 0.0, vertical])                  # NED: north, east, down
    body = np.einsum("nji,j->ni", random_rotations(n, rng), earth)   # R' m for each R
    clean = offset + body @ W.T
    return clean if not noise else noisy(clean, rng)


def level_turn_3d(name: str, rng=None, step: float = STEP_DEG):
    """(psi_deg, raw (N x 3)) of a level turn with the 3-D distortion."""
    offset, W, r, vertical = distortion_3d(name)
    psi = headings_deg(step)
    body = np.column_stack([level_field(psi, r), np.full(len(psi), vertical)])
    clean = offset + body @ W.T
    return psi, (clean if rng is None else noisy(clean, rng))
