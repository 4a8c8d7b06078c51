"""The mounting alignment: the rotation R from the sensors' frame to the body frame,

    v_body = R (P v_sensor)

where v_sensor is a sensor's reading after its own calibration and P the spec's axis map
([heading] mag_axes / accel_axes, a signed permutation). One R for both sensors: they
sit on one board, and the board sits in the body at a small angle (the thesis measured
level zero offsets of roll +0.3 deg and pitch +3 deg of its ADXL345). The C stores R in
the calibration struct (method "alignment", shift 1: Q14 entries, offset 0) and applies
P^T R P to each sensor before the heading's axis map (design/frame.py).

R from the level zero offsets: the sensor frame is the body frame turned by yaw, pitch
and roll (ZYX, the heading's convention: pitch > 0 nose up, roll > 0 right side down), so
at rest and level the accelerometer reads R^T (0, 0, -1 g). Yaw about the vertical
cannot be seen by gravity (it takes a reference heading); it is 0 unless given.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from .kernel import METHOD_CODES, CalParams

ALIGNMENT_SHIFT = 1                       # Q14 entries: a rotation's |entries| <= 1
ONE = 1 << (15 - ALIGNMENT_SHIFT)


def alignment_from_angles(roll_deg: float, pitch_deg: float, yaw_deg: float = 0.0) -> np.ndarray:
    """R for a sensor frame turned from the body by ZYX yaw, pitch, roll (degrees)."""
    return Rotation.from_euler("ZYX", [yaw_deg, pitch_deg, roll_deg], degrees=True).as_matrix()


def level_angles(level_reading) -> tuple[float, float]:
    """(roll, pitch) in degrees (ZYX) of the sensor frame when the body is level: from the
    mean accelerometer reading at rest, calibrated and in axis-mapped axes."""
    a = np.asarray(level_reading, float)
    n = float(np.linalg.norm(a))
    if not n > 0:
        raise ValueError("the level reading is zero: no gravity to align to")
    down = -a / n                                  # = (-sin p, cos p sin r, cos p cos r)
    pitch = math.asin(max(-1.0, min(1.0, -down[0])))
    roll = math.atan2(down[1], down[2])
    return math.degrees(roll), math.degrees(pitch)


def alignment_from_level(level_reading, yaw_deg: float = 0.0) -> np.ndarray:
    """R that maps the level reading onto (0, 0, -|a|) (tilt only, plus the given yaw)."""
    roll, pitch = level_angles(level_reading)
    return alignment_from_angles(roll, pitch, yaw_deg)


def rotation_angle_deg(R) -> float:
    R = np.asarray(R, float)
    return math.degrees(math.acos(max(-1.0, min(1.0, (float(np.trace(R)) - 1.0) / 2.0))))


def quantize_alignment(R) -> CalParams:
    """The C struct of a rotation: Q14 entries, rounded to nearest."""
    R = np.asarray(R, float)
    if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) <= 0:
        raise ValueError("the alignment must be a rotation matrix")
    matrix = tuple(int(v) for v in np.floor(R.ravel() * ONE + 0.5))
    return CalParams(shift=ALIGNMENT_SHIFT, method=METHOD_CODES["alignment"], offset=(0, 0, 0), matrix=matrix)
