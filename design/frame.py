"""From sensor axes to the body frame (docs/frames.md): what `<prefix>_frame.c` checks and
computes, with bit-exact models.

    sensor axes --(per-sensor calibration)--> --(axis map P and mounting rotation R)--> body frame
                  magnetometer: hard/soft iron      P: the spec's [heading] mag_axes /
                  accelerometer: offset, gain,         accel_axes (signed permutation,
                  cross-axis (K symmetric)             compile time); R: the alignment
                                                       struct (run time), both sensors

All three are the checksummed calibration struct (design/calibration/kernel.py), told
apart by their method code; `<prefix>_frame_check(params, kind)` accepts a struct for one
use only:

- MAG: <prefix>_cal_params_check, and a magnetometer method (identity, min/max, ellipse,
  ellipsoid, sphere): ERR_PARAMS otherwise.
- ACCEL: <prefix>_cal_params_check, an accelerometer method (identity, six-position,
  tumble), and unless identity the spec's [accelerometer] limits (ERR_RANGE): every
  diagonal entry d > 0 with d 2^shift in [GAIN_LO, GAIN_HI] (the gain d / 2^(15 - shift)
  within max_gain_error of corrected_counts_per_g / counts_per_g), every off-diagonal
  |m| 2^16 <= CROSS_Q d (cross-axis at most max_cross_axis of its row's gain). uint32:
  d 2^shift < 2^30, |m| 2^16 <= 2^31, CROSS_Q d < 2^30.
- ALIGNMENT: <prefix>_cal_params_check, method identity or alignment, shift 1 and zero
  offsets (ERR_PARAMS); a rotation within quantisation (ERR_RANGE): |entries| <= 2^14 + 1,
  every column dot product within ORTHO_TOL (2^15 in Q28) of 0 or 2^28 (the rounding of
  the entries to Q14 moves them by at most 2^14 sqrt(3) + 1), det > 0 (int64), trace >=
  TRACE_MIN (the angle at most max_alignment_deg: trace = 1 + 2 cos(angle)). int32 dot
  products: 3 (2^14 + 1)^2 < 2^31.

`<prefix>_frame_alignment_sensor(R, sensor, out)` writes P^T R P for the sensor's axis map
(out[index(i)][index(j)] = sign(i) sign(j) R[i][j], exact), offset 0, sealed: applied in
sensor axes before the heading's axis map, it is R applied after it (P P^T R P = R P).
`<prefix>_frame_is_identity(params)` is 1 when the correction returns its input unchanged
(zero offsets, diagonal 2^(15 - shift), shift 1..15): the step skips those.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .calibration.kernel import METHOD_CODES, CalParams, check_model, correct_model
from .heading import AxisMap
from .spec import AccelerometerSpec

KINDS = {"MAG": 0, "ACCEL": 1, "ALIGNMENT": 2}           # C macros <PREFIX>_FRAME_*
KIND_METHODS = {
    "MAG": ("identity", "minmax", "ellipse", "ellipsoid", "sphere"),
    "ACCEL": ("identity", "accel_six_position", "accel_tumble"),
    "ALIGNMENT": ("identity", "alignment"),
}
ALIGNMENT_SHIFT = 1
ROT_ONE = 1 << (15 - ALIGNMENT_SHIFT)                    # 1.0 in Q14
ROT_ENTRY_MAX = ROT_ONE + 1
ORTHO_ONE = ROT_ONE * ROT_ONE                            # 1.0 in Q28
ORTHO_TOL = 1 << 15
CROSS_BITS = 16
UINT32_MAX = 2**32 - 1


@dataclass(frozen=True)
class FrameDesign:
    mag_map: AxisMap
    accel_map: AxisMap
    accel: AccelerometerSpec
    gain_lo: int                     # bounds of d 2^shift (uint32)
    gain_hi: int
    cross_q: int                     # round(max_cross_axis 2^16)
    trace_min: int                   # Q14

    @property
    def kinds(self) -> dict:
        return dict(KINDS)

    @property
    def nominal_gain(self) -> float:
        return self.accel.corrected_counts_per_g / self.accel.counts_per_g

    def kind_methods(self, kind: str) -> tuple[int, ...]:
        return tuple(METHOD_CODES[m] for m in KIND_METHODS[kind])

    def proofs(self) -> dict:
        return {
            "gain": "d 2^shift <= 32767 * 2^15 < 2^30 (uint32)",
            "cross_axis": f"|m| 2^{CROSS_BITS} <= 2^31 and {self.cross_q} d < 2^30 (uint32)",
            "orthonormality": f"entries checked <= {ROT_ENTRY_MAX} first: dot products <= 3 * {ROT_ENTRY_MAX}^2 "
                              f"= {3 * ROT_ENTRY_MAX**2} < 2^31 (int32)",
            "determinant": "products of three entries <= 2^43 (int64)",
            "conjugation": "signed permutation of the entries (negation through int32 and saturation)",
        }


def design_frame(mag_map: AxisMap, accel_map: AxisMap, accel: AccelerometerSpec) -> FrameDesign:
    """The frame kernel for the spec's axis maps ([heading]) and [accelerometer] limits."""
    g = accel.corrected_counts_per_g / accel.counts_per_g
    lo = math.ceil((1.0 - accel.max_gain_error) * g * 2**15)
    hi = math.floor((1.0 + accel.max_gain_error) * g * 2**15)
    cross_q = int(math.floor(accel.max_cross_axis * (1 << CROSS_BITS) + 0.5))
    # Accept every rounded rotation of at most max_alignment_deg: each diagonal entry moves by
    # <= 1/2 LSB, so the integer trace is >= the exact one - 3/2 (and so >= its ceiling).
    trace_min = math.ceil((1.0 + 2.0 * math.cos(math.radians(accel.max_alignment_deg))) * ROT_ONE - 1.5)
    return FrameDesign(mag_map=mag_map, accel_map=accel_map, accel=accel,
                       gain_lo=min(max(lo, 0), UINT32_MAX), gain_hi=min(max(hi, 0), UINT32_MAX),
                       cross_q=cross_q, trace_min=trace_min)


# --- bit-exact models ------------------------------------------------------------------

def frame_check_model(design: FrameDesign, params: CalParams, kind: str, checksum: int | None = None) -> str:
    """What <prefix>_frame_check returns, as a status name (kind a KINDS name or a number)."""
    status = check_model(params, params.checksum if checksum is None else checksum)
    if status != "OK":
        return status
    names = {v: k for k, v in KINDS.items()}
    kind = names.get(kind, kind) if isinstance(kind, int) else kind
    if kind not in KINDS or params.method not in design.kind_methods(kind):
        return "ERR_PARAMS"
    m = list(params.matrix)
    if kind == "ACCEL" and params.method != METHOD_CODES["identity"]:
        for i in range(3):
            d = m[4 * i]
            if d <= 0 or not design.gain_lo <= d << params.shift <= design.gain_hi:
                return "ERR_RANGE"
            for j in range(3):
                if j != i and abs(m[3 * i + j]) << CROSS_BITS > design.cross_q * d:
                    return "ERR_RANGE"
    if kind == "ALIGNMENT":
        if params.shift != ALIGNMENT_SHIFT or any(params.offset):
            return "ERR_PARAMS"
        if any(abs(v) > ROT_ENTRY_MAX for v in m):
            return "ERR_RANGE"
        for i in range(3):
            for j in range(i, 3):
                dot = sum(m[3 * k + i] * m[3 * k + j] for k in range(3))
                if abs(dot - (ORTHO_ONE if i == j else 0)) > ORTHO_TOL:
                    return "ERR_RANGE"
        if determinant(m) <= 0 or m[0] + m[4] + m[8] < design.trace_min:
            return "ERR_RANGE"
    return "OK"


def accel_limit_violations(design: FrameDesign, matrix) -> list[str]:
    """What the ACCEL check refuses in a float calibration matrix, in words."""
    M = np.asarray(matrix, float)
    a = design.accel
    out = []
    for i in range(3):
        rel = M[i, i] / design.nominal_gain - 1.0
        if abs(rel) > a.max_gain_error:
            out.append(f"gain of {'xyz'[i]} is {100 * rel:+.2f} % off the nominal {design.nominal_gain:.6g} "
                       f"(at most {100 * a.max_gain_error:.3g} %: [accelerometer] counts_per_g or the sensor's range?)")
        for j in range(3):
            if j != i and abs(M[i, j]) > a.max_cross_axis * abs(M[i, i]):
                out.append(f"cross-axis term {'xyz'[i]}{'xyz'[j]} is {100 * M[i, j] / M[i, i]:+.2f} % of the gain "
                           f"(at most {100 * a.max_cross_axis:.3g} %)")
    return out


def determinant(m) -> int:
    return (m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
            + m[2] * (m[3] * m[7] - m[4] * m[6]))


def conjugation(axis_map: AxisMap) -> list[tuple[int, int, int]]:
    """(destination entry, source entry, sign) of P^T R P for the axis map P."""
    out = []
    for i, (ai, si) in enumerate(zip(axis_map.index, axis_map.sign)):
        for j, (aj, sj) in enumerate(zip(axis_map.index, axis_map.sign)):
            out.append((3 * ai + aj, 3 * i + j, si * sj))
    return sorted(out)


def alignment_sensor_model(design: FrameDesign, params: CalParams, sensor: str) -> CalParams:
    """<prefix>_frame_alignment_sensor: P^T R P for "MAG" (any other: the accelerometer's map)."""
    axis_map = design.mag_map if sensor == "MAG" else design.accel_map
    matrix = [0] * 9
    for dst, src, sign in conjugation(axis_map):
        matrix[dst] = max(-32768, min(32767, sign * params.matrix[src]))
    return CalParams(shift=params.shift, method=params.method, offset=(0, 0, 0), matrix=tuple(matrix))


def is_identity_model(params: CalParams) -> bool:
    """<prefix>_frame_is_identity."""
    if any(params.offset) or not 1 <= params.shift <= 15:
        return False
    one = 1 << (15 - params.shift)
    return all(v == (one if k in (0, 4, 8) else 0) for k, v in enumerate(params.matrix))


def aligned_model(design: FrameDesign, alignment: CalParams, sensor: str, vectors) -> np.ndarray:
    """A sensor's vectors through its copy of the alignment (the step's second correction)."""
    return correct_model(alignment_sensor_model(design, alignment, sensor), vectors)
