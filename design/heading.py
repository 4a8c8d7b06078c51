"""Tilt-compensated magnetic heading by vector algebra, in integers, with its error bound.

Convention (stated once, used everywhere):
    body axes x forward, y right, z down; heading = angle of the body x axis' horizontal
    projection, clockwise from magnetic north seen from above, binary angle 65536 = 360 deg.
    The accelerometer input is the specific force a MEMS accelerometer reports: at rest it
    points *up*, so a level device reads (0, 0, -1 g) in body axes. down = -accelerometer.
    The spec maps sensor axes to body axes (heading.mag_axes / accel_axes).

Algorithm (valid at any attitude, roll beyond +-90 deg and upside down included; no
Euler angles):
    d = down vector, m = magnetic field (body axes)
    e = d x m                          east, horizontal (|e| = |d| |m| cos(inclination))
    n = e x d                          north, horizontal, |n| = |e| |d|
    heading = atan2(e_x |d|, n_x)      (the x axis' components along east and north)
Heading is undefined (a status, heading 0) when d = 0 (no gravity), m = 0, e = 0 (field
parallel to gravity) or e_x = n_x = 0 (x axis vertical, pitch +-90 deg).

Integer arithmetic (the C; `heading_oracle` is its bit-exact model):
    1. d, m as int32 after the axis map (|v_i| <= 32768), each scaled by 2^k so that its
       largest |component| is in [2^14, 2^15]: a left shift, exact (k = 0 when already there).
    2. e_i = d_j m_k - d_k m_j: products |d_j m_k| <= 2^30 in int32, differences in int64
       (|e_i| <= 2^31), exact.
    3. |d|^2 <= 3 * 2^30 < 2^32 in uint32, exact; g = round(sqrt(|d|^2)) <= 56756.
    4. east = e_x g (|east| < 2^47), north = e_y d_z - e_z d_y (|north| <= 2^47), int64, exact.
    5. (east, north) magnitudes truncated to the top 16 bits (largest in [2^15, 2^16)), then
       the atan2 core (<prefix>_atan2_32).
Everything up to step 4 is exact, so the only differences from the float64 evaluation of
the same formula on the same int16 inputs are: the rounding of g (turns the angle by at most
atan(sqrt(r)) - atan(1/sqrt(r)), r = 1 + 2^-15, i.e. 2^-16 rad, because |d| >= 2^14), the
truncation of step 5 (< asin(2^-15) rad) and the atan2 core's proven error. None of them
depends on tilt, inclination or field magnitude, so the bound holds at every attitude where
heading is defined. This is the "int64" path.

The "int32" path (cheaper: no 64-bit products, no 64-bit reduction) replaces steps 4-5:
    4'. e reduced to 15 significant bits: e' = trunc(e / 2^s), s = max(0, bitlen(max|e_i|) - 15),
        so |e'_i| <= 2^15 - 1 and, when s > 0, max |e'_i| >= 2^14;
    5'. east = e'_x g (< 2^31), north = e'_y d_z - e'_z d_y (< 2^31), int32, exact; then the
        atan2 core (<prefix>_atan2_32) as before.
e / 2^s = e' + delta with |delta_i| < 1. Write Phi(v) = (g x.v, |d| u.v), u = d^ x x (the pair
the C forms from a vector v perpendicular to d; x = body x axis). x and u / |u| are orthonormal and
|u| = cos(pitch) <= 1, so |Phi(delta)| <= max(g, |d|) |delta| < max(g, |d|) sqrt(3), while e
(perpendicular to d) gives |Phi(e / 2^s)| >= min(g, |d|) cos(pitch) 2^14. The reduction turns the
pair by at most asin(rho), rho = (1 + eps) / (1 - eps) sqrt(3) / (2^14 cos(pitch)), eps = 2^-15
(|g - |d|| <= 1/2, |d| >= 2^14): tilt dependent (pitch = elevation of the body x axis, |pitch| <=
tilt, so cos(pitch) >= |cos(tilt)|), about 1.1 LSB / cos(pitch). The design proves both paths'
bounds at every tilt of heading.max_error_deg_by_tilt. Of the paths whose bound meets every
target it takes the most accurate, unless a less accurate one saves at least MIN_SAVING of its
estimated cycles on the target (PATH_CYCLES, measured): the int32 path's gain is the 64-bit
products, so it saves 0.4 % on a core with a 32 x 32 -> 64 multiply (Cortex-M3: 890 vs 894
est. cycles a call) and 9 % without one (Cortex-M0+: 2410 vs 2635). A bound three times
larger is not worth 0.4 %; the int64 path is also the only one for a spec that asks for more
(or for tilts up to 90 deg and beyond, where rho reaches 1).
In the int32 path the pair can truncate to (0, 0) only where rho >= 1 (pitch within ~0.4 deg
of +-90): the status is then AXIS_VERTICAL, as at exactly +-90.

Pitch and roll for display are the thesis's (2-5), with our signs (pitch > 0 nose up,
roll > 0 right side down), from the normalised down vector:
    pitch = atan(-d_x / sqrt(d_y^2 + d_z^2)),  roll = atan(d_y / sqrt(d_x^2 + d_z^2))
both in [-90, 90] deg (int16 binary angle, 16384 = 90 deg). (2-5) cannot tell roll 30 from
roll 150 deg: that is why the heading does not use them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import atan2 as at
from . import fixedpoint as fx
from .declination import DeclinationDesign
from .spec import HeadingSpec, SpecError

NORM_BITS = 15            # normalised vectors: largest |component| in [2^14, 2^15]
REDUCED_BITS = 15         # int32 path: e reduced to |e'_i| < 2^15
# Estimated Cortex-M3 cycles of one <prefix>_heading call per path (the timing model's worst
# case, -O2, one call on the benchmark's sample, benchmarks/ emulator, thesis library with
# either path): what the path choice compares. The gap is small on M3 (UMULL makes the int64
# products cheap; -Os: 965 vs 982) and large on M0+ (no 64-bit multiply: 2410 vs 2635).
PATHS = ("int32", "int64")
# Est. cycles of one lc_heading call by path (benchmarks' emulator and timing model, -O2),
# on a core with a 32 x 32 -> 64 multiply (Cortex-M3) and on one without (Cortex-M0+).
PATH_CYCLES = {True: {"int32": 890, "int64": 894}, False: {"int32": 2410, "int64": 2635}}
MIN_SAVING = 0.05           # the share of cycles a less accurate path must save to be taken
STATUS = {                 # C macro suffix -> value
    "OK": 0,
    "NO_GRAVITY": 1,       # accelerometer vector is zero
    "NO_FIELD": 2,         # magnetometer vector is zero
    "FIELD_VERTICAL": 3,   # field parallel to gravity: no horizontal component
    "AXIS_VERTICAL": 4,    # body x axis along gravity (pitch +-90 deg): heading of x undefined
}
STATUS_TEXT = {
    "OK": "heading valid",
    "NO_GRAVITY": "accelerometer vector is zero: heading, pitch and roll undefined (all 0)",
    "NO_FIELD": "magnetometer vector is zero: heading undefined (0); pitch and roll valid",
    "FIELD_VERTICAL": "field parallel to gravity (d x m = 0): heading undefined (0); pitch and roll valid",
    "AXIS_VERTICAL": "body x axis vertical (pitch +-90 deg): heading undefined (0); pitch and roll valid",
}


@dataclass(frozen=True)
class AxisMap:
    """body[i] = sign[i] * sensor[index[i]], from spec strings such as ("+x", "-y", "-z")."""
    axes: tuple[str, str, str]

    @property
    def index(self) -> tuple[int, int, int]:
        return tuple("xyz".index(a[1]) for a in self.axes)

    @property
    def sign(self) -> tuple[int, int, int]:
        return tuple(1 if a[0] == "+" else -1 for a in self.axes)

    @property
    def matrix(self) -> np.ndarray:
        m = np.zeros((3, 3), dtype=np.int64)
        for i, (j, s) in enumerate(zip(self.index, self.sign)):
            m[i, j] = s
        return m

    @property
    def determinant(self) -> int:
        return int(round(np.linalg.det(self.matrix)))

    def apply(self, v) -> np.ndarray:
        v = np.asarray(v, dtype=np.int64)
        return v[..., list(self.index)] * np.asarray(self.sign, dtype=np.int64)


@dataclass(frozen=True)
class HeadingDesign:
    spec: HeadingSpec
    atan2: at.Atan2Design
    mag_map: AxisMap
    accel_map: AxisMap
    declination: DeclinationDesign
    declination_lsb: int              # round(declination * 65536 / 360), signed
    declination_rounding_lsb: float   # |declination_lsb - exact| <= 0.5
    norm_bits: int
    path: str                         # "int32" | "int64" (see the module doc)
    path_choice: str                  # why (both paths' bounds at the spec's tilts, cycles)
    ranges: dict                      # intermediate |max| and their containers (the proofs)
    sqrt_term_lsb: float
    heading_bound_lsb: float          # |C - float64 same algorithm|, magnetic heading; int64: any
                                      # attitude, int32: tilt <= the spec's largest tilt
    true_heading_bound_lsb: float
    tilt_bound_lsb: float             # pitch and roll (2-5)
    targets: tuple[tuple[float, float, float], ...]   # (tilt deg, target deg, bound deg)

    @property
    def heading_bound_deg(self) -> float:
        return self.heading_bound_lsb * fx.LSB_DEG

    def bound_lsb_at_pitch(self, pitch_deg) -> np.ndarray:
        """The proven magnetic-heading bound (LSB) at the body x axis' elevation pitch_deg
        (element-wise; inf where the int32 path proves nothing, rho >= 1)."""
        pitch = np.asarray(pitch_deg, dtype=np.float64)
        base = self.atan2.bound32_lsb + self.sqrt_term_lsb
        if self.path == "int64":
            return np.full(pitch.shape, base)
        return base + reduction_term_lsb(np.cos(np.radians(pitch)))

    def bound_deg_at_pitch(self, pitch_deg) -> np.ndarray:
        return self.bound_lsb_at_pitch(pitch_deg) * fx.LSB_DEG

    def true_bound_deg_at_pitch(self, pitch_deg) -> np.ndarray:
        return (self.bound_lsb_at_pitch(pitch_deg) + self.declination_rounding_lsb) * fx.LSB_DEG

    @property
    def true_heading_bound_deg(self) -> float:
        return self.true_heading_bound_lsb * fx.LSB_DEG

    @property
    def tilt_bound_deg(self) -> float:
        return self.tilt_bound_lsb * fx.LSB_DEG

    @property
    def status_codes(self) -> dict:
        """Status name (C macro suffix) -> value, in C order."""
        return dict(STATUS)

    @property
    def status_text(self) -> dict:
        return dict(STATUS_TEXT)

    @property
    def declination_offset(self) -> int:
        """The uint16 constant the C adds (mod 65536)."""
        return self.declination_lsb % fx.TURN_LSB


def reduction_term_lsb(cos_pitch) -> np.ndarray:
    """int32 path: the angle (LSB) by which reducing e to 15 bits can turn the (east, north)
    pair, asin(rho) (module doc), as a function of cos(pitch) >= 0; inf where rho >= 1."""
    eps = 0.5 / (1 << (NORM_BITS - 1))
    c = np.abs(np.asarray(cos_pitch, dtype=np.float64))
    scale = (1 + eps) / (1 - eps) * math.sqrt(3.0) / (1 << (REDUCED_BITS - 1))
    with np.errstate(divide="ignore"):
        rho = np.where(c > 0, scale / np.where(c > 0, c, 1.0), np.inf)
    return np.where(rho < 1, np.arcsin(np.minimum(rho, 1.0)) * at.K_LSB_PER_RAD, np.inf)


def _ranges(path: str) -> dict:
    top = 1 << NORM_BITS                       # largest normalised |component|
    low = 1 << (NORM_BITS - 1)                 # smallest normalised max |component|
    g_max = int(math.floor(math.sqrt(3 * top * top) + 0.5))
    ranges = {
        "normalised_component": {"max_abs": top, "min_of_max_abs": low, "type": "int32_t"},
        "product": {"max_abs": top * top, "limit": 2**31 - 1, "type": "int32_t"},
        "cross_d_m": {"max_abs": 2 * top * top, "limit": 2**63 - 1, "type": "int64_t"},
        "gravity_squared": {"max": 3 * top * top, "limit": 2**32 - 1, "type": "uint32_t"},
        "gravity_norm": {"max": g_max, "type": "uint32_t"},
        "tilt_sum_of_two_squares": {"max": 2 * top * top, "limit": 2**32 - 1, "type": "uint32_t"},
    }
    if path == "int64":
        ranges["east"] = {"max_abs": 2 * top * top * g_max, "limit": 2**63 - 1, "type": "int64_t"}
        ranges["north"] = {"max_abs": 2 * (2 * top * top) * top, "limit": 2**63 - 1, "type": "int64_t"}
    else:
        reduced = (1 << REDUCED_BITS) - 1
        ranges["cross_magnitude"] = {"max": 2 * top * top, "limit": 2**32 - 1, "type": "uint32_t"}
        ranges["reduced_cross"] = {"max_abs": reduced, "type": "int32_t"}
        ranges["east"] = {"max_abs": reduced * g_max, "limit": 2**31 - 1, "type": "int32_t"}
        ranges["north"] = {"max_abs": 2 * reduced * top, "limit": 2**31 - 1, "type": "int32_t"}
    for name, r in ranges.items():
        value = r.get("max_abs", r.get("max"))
        if "limit" in r and value > r["limit"]:  # pragma: no cover - fixed by NORM_BITS
            raise AssertionError(f"heading: {name} {value} overflows {r['type']}")
    return ranges


def _path_bounds(path: str, base_lsb: float, tilts) -> list[float]:
    """The path's proven magnetic bound (LSB) for every tilt up to each of `tilts` (deg):
    cos(pitch) >= cos(tilt) below 90 deg, and no bound for a range reaching 90 deg."""
    if path == "int64":
        return [base_lsb for _ in tilts]
    return [base_lsb + float(reduction_term_lsb(math.cos(math.radians(t)))) if t < 90.0 else math.inf
            for t in tilts]


def design_heading(spec: HeadingSpec, atan2_design: at.Atan2Design,
                   declination: DeclinationDesign, long_multiply: bool = True) -> HeadingDesign:
    """long_multiply: the target multiplies 32 x 32 -> 64 in one instruction (the path's cost)."""
    low = 1 << (NORM_BITS - 1)                 # smallest normalised max |component|
    # Rounded sqrt: g = |d| r with |r - 1| <= 1/2 / 2^14; scaling east by r turns the angle
    # by at most atan(sqrt(r)) - atan(1/sqrt(r)) (the worst heading being 45 deg off-axis).
    eps = 0.5 / low
    sqrt_term = max(abs(math.atan(math.sqrt(r)) - math.atan(1 / math.sqrt(r))) for r in (1 + eps, 1 - eps))
    sqrt_term_lsb = sqrt_term * at.K_LSB_PER_RAD
    base_bound = atan2_design.bound32_lsb + sqrt_term_lsb

    # (2-5): the denominator is rounded by <= 1/2 on a vector of length >= 2^14; the
    # numerator is exact; magnitudes < 2^16 so the atan2 core sees them untruncated.
    tilt_term = math.asin(0.5 / (low - 0.5)) * at.K_LSB_PER_RAD
    tilt_bound = atan2_design.bound_lsb + tilt_term

    exact_decl = declination.degrees / fx.LSB_DEG
    decl_lsb = int(math.floor(exact_decl + 0.5))
    decl_rounding = abs(decl_lsb - exact_decl)

    # of the paths whose proven bound meets every (tilt, target) of the spec: the most
    # accurate, unless a less accurate one saves MIN_SAVING of its cycles on this core
    tilts = [t for t, _ in spec.max_error_deg_by_tilt]
    goals = [g for _, g in spec.max_error_deg_by_tilt]
    bounds = {p: _path_bounds(p, base_bound, tilts) for p in PATHS}
    meeting = [p for p in PATHS if all(b * fx.LSB_DEG <= g for b, g in zip(bounds[p], goals))]
    if not meeting:
        tilt, target, bound = next((t, g, b) for t, g, b in zip(tilts, goals, bounds["int64"])
                                   if b * fx.LSB_DEG > g)
        raise SpecError("heading.max_error_deg_by_tilt",
                        f"tilt {tilt} deg: the fixed-point heading is proven to {bound * fx.LSB_DEG:.5f} deg, "
                        f"above the target {target} deg")
    cycles = PATH_CYCLES[long_multiply]
    accurate = min(meeting, key=lambda p: max(bounds[p]))
    saving = [p for p in meeting if cycles[p] <= (1.0 - MIN_SAVING) * cycles[accurate]]
    path = min(saving, key=cycles.get) if saving else accurate
    compared = "; ".join(f"{p} (~{cycles[p]} cycles): "
                         + ", ".join(f"tilt {t:g} deg {b * fx.LSB_DEG:.5f} deg" for t, b in zip(tilts, bounds[p]))
                         for p in PATHS)
    core = "with" if long_multiply else "without"
    why = ("it saves at least {:.0%} of the most accurate path's cycles".format(MIN_SAVING) if path != accurate
           else "the most accurate; no path meeting the targets saves {:.0%} of its cycles".format(MIN_SAVING))
    path_choice = (f"{path}: of the paths whose proven bound meets every target of heading.max_error_deg_by_tilt, "
                   f"{why} (estimated cycles on a core {core} a 32 x 32 -> 64 multiply). Compared: {compared}.")
    targets = tuple((t, g, b * fx.LSB_DEG) for t, g, b in zip(tilts, goals, bounds[path]))
    heading_bound = max(bounds[path])

    return HeadingDesign(
        spec=spec, atan2=atan2_design, mag_map=AxisMap(spec.mag_axes), accel_map=AxisMap(spec.accel_axes),
        declination=declination, declination_lsb=decl_lsb, declination_rounding_lsb=decl_rounding,
        norm_bits=NORM_BITS, path=path, path_choice=path_choice, ranges=_ranges(path),
        sqrt_term_lsb=sqrt_term_lsb, heading_bound_lsb=heading_bound,
        true_heading_bound_lsb=heading_bound + decl_rounding, tilt_bound_lsb=tilt_bound,
        targets=targets,
    )


# --- integer models (bit-exact with the C) -------------------------------------------------

def _normalise(v: np.ndarray) -> np.ndarray:
    big = np.max(np.abs(v), axis=-1)
    shift = np.maximum(NORM_BITS - fx.bit_length(big), 0)
    shift = np.where(big == 0, 0, shift)
    return v << shift[..., None]


def _signed_angle(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=np.int64)
    return np.where(a > 32767, a - 65536, a).astype(np.int16)


def _as_vectors(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.int64)
    if v.shape[-1] != 3:
        raise ValueError(f"expected (..., 3) vectors, got shape {v.shape}")
    return v.reshape(-1, 3)


def body_vectors(design: HeadingDesign, mag, acc) -> tuple[np.ndarray, np.ndarray]:
    """(m, d) in body axes as int64: the field, and down = -(mapped accelerometer)."""
    return design.mag_map.apply(_as_vectors(mag)), -design.accel_map.apply(_as_vectors(acc))


def _final_pair(design: HeadingDesign, d: np.ndarray, m: np.ndarray) -> tuple:
    """(e, east, north) of the normalised down vector d and field m: e = d x m, exact in
    int64 (on the int32 path reduced toward zero to < 2^15), east = e_x |d|, north =
    (e x d)_x: the pair the final atan2 reduces to 16 bits."""
    e = np.cross(d, m)
    g = fx.sqrt_round(np.sum(d * d, axis=1))
    r = e
    if design.path == "int32":                           # e' = e / 2^s toward zero, < 2^15
        reduce = np.maximum(fx.bit_length(np.max(np.abs(e), axis=1)) - REDUCED_BITS, 0)
        r = fx.shift_toward_zero(e, reduce[:, None])
    return e, r[:, 0] * g, r[:, 1] * d[:, 2] - r[:, 2] * d[:, 1]


def final_pair(design: HeadingDesign, mag, acc) -> tuple[np.ndarray, np.ndarray]:
    """(east, north) before the final reduction, as <prefix>_heading computes them for int16
    (N, 3) inputs: boundary tests build inputs at the reduction's bit lengths with it."""
    m, d = body_vectors(design, mag, acc)
    _, east, north = _final_pair(design, _normalise(d), _normalise(m))
    return east, north


def heading_oracle(design: HeadingDesign, mag, acc, declination_lsb: int | None = None) -> dict:
    """Bit-exact model of <prefix>_heading for int16 (N, 3) inputs; declination_lsb: what
    <prefix>_heading_set_declination last set (None: the spec's)."""
    offset = design.declination_offset if declination_lsb is None else int(declination_lsb) % fx.TURN_LSB
    m, d = body_vectors(design, mag, acc)
    n_rows = len(m)
    status = np.full(n_rows, STATUS["OK"], dtype=np.int64)
    d_zero = np.all(d == 0, axis=1)
    m_zero = np.all(m == 0, axis=1)
    d = _normalise(d)
    m = _normalise(m)

    a = np.abs(d)
    sq = a * a
    pitch = at.atan2_32_oracle(design.atan2, -d[:, 0], fx.sqrt_round(sq[:, 1] + sq[:, 2]))
    roll = at.atan2_32_oracle(design.atan2, d[:, 1], fx.sqrt_round(sq[:, 0] + sq[:, 2]))

    e, east, north = _final_pair(design, d, m)
    big = np.maximum(np.abs(east), np.abs(north))
    shift = np.maximum(fx.bit_length(big) - at.CORE_MAG_BITS, 0)
    y16 = fx.shift_toward_zero(east, shift)
    x16 = fx.shift_toward_zero(north, shift)
    magnetic = at.atan2_32_oracle(design.atan2, y16, x16).astype(np.int64)

    e_zero = np.all(e == 0, axis=1)
    axis_vertical = (east == 0) & (north == 0)
    status = np.where(axis_vertical, STATUS["AXIS_VERTICAL"], status)
    status = np.where(e_zero, STATUS["FIELD_VERTICAL"], status)
    status = np.where(m_zero, STATUS["NO_FIELD"], status)
    status = np.where(d_zero, STATUS["NO_GRAVITY"], status)
    ok = status == STATUS["OK"]
    magnetic = np.where(ok, magnetic, 0)
    true = np.where(ok, (magnetic + offset) & 0xFFFF, 0)
    pitch = np.where(d_zero, 0, _signed_angle(pitch))
    roll = np.where(d_zero, 0, _signed_angle(roll))
    return {"magnetic": magnetic.astype(np.uint16), "true_heading": true.astype(np.uint16),
            "pitch": pitch.astype(np.int16), "roll": roll.astype(np.int16), "status": status.astype(np.uint8)}


# --- float64 evaluation of the same algorithm (the reference of the error bound) -----------

def heading_float64(design: HeadingDesign, mag, acc) -> dict:
    """The same vector algorithm in float64 on the same int16 inputs, in degrees.

    magnetic/true in [0, 360), pitch/roll (2-5) in [-90, 90]; `defined` is False where the
    C returns a status other than OK. All products of the integer inputs stay below 2^53,
    so e and n are exact here too; only |d| and atan2 round (to ~1e-16)."""
    m, d = body_vectors(design, mag, acc)
    m = m.astype(np.float64)
    d = d.astype(np.float64)
    e = np.cross(d, m)
    n = np.cross(e, d)
    norm_d = np.sqrt(np.sum(d * d, axis=1))
    east = e[:, 0] * norm_d
    north = n[:, 0]
    magnetic = np.mod(np.degrees(np.arctan2(east, north)), 360.0)
    pitch = np.degrees(np.arctan2(-d[:, 0], np.hypot(d[:, 1], d[:, 2])))
    roll = np.degrees(np.arctan2(d[:, 1], np.hypot(d[:, 0], d[:, 2])))
    defined = (norm_d > 0) & np.any(m != 0, axis=1) & np.any(e != 0, axis=1) & ((east != 0) | (north != 0))
    true = np.mod(magnetic + design.declination.degrees, 360.0)
    tilt = np.degrees(np.arccos(np.clip(d[:, 2] / np.where(norm_d > 0, norm_d, 1.0), -1.0, 1.0)))
    return {"magnetic": magnetic, "true_heading": true, "pitch": pitch, "roll": roll,
            "defined": defined, "tilt": tilt}


def angle_difference_deg(a, b) -> np.ndarray:
    """a - b wrapped to [-180, 180)."""
    return np.mod(np.asarray(a, float) - np.asarray(b, float) + 180.0, 360.0) - 180.0


def lsb_to_deg(v) -> np.ndarray:
    return np.asarray(v, dtype=np.float64) * fx.LSB_DEG
