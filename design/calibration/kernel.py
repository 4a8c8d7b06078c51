"""The calibration kernel of the generated C: parameter struct, correction, on-device
fits. Every number the emitter writes is decided here, and the integer models below are
bit-exact descriptions of what the C computes (tests compare them with the compiled C).

Parameter struct (`<prefix>_cal_params_t`; CRC-32 over the fields, not over memory):

    version  uint16   PARAMS_VERSION
    shift    uint8    matrix entries are Q(15 - shift): gains up to 2^shift
    method   uint8    METHOD_CODES (informative; unknown codes are rejected)
    offset   int32[3] hard-iron offset, raw counts in Q8 (OFFSET_FRAC_BITS)
    matrix   int16[9] M, row-major
    reserved uint16   0
    checksum uint32   CRC-32 (IEEE 802.3, reflected, as zlib.crc32) of the 36 bytes
                      version..reserved serialised little-endian field by field

Correction, for raw int16 x, y, z:

    d_j   = 256 raw_j - offset_j                          (int64, |d| < 2^32)
    acc_i = sum_j matrix[3i + j] d_j                        (int64, |acc| < 2^49)
    out_i = sat16(round_shift(acc_i, 23 - shift))          (round half up)

so out = sat16(round(M_q (raw - offset_q))) exactly, for every int16 input and every
struct content (shift is taken modulo 16): no overflow anywhere; the output saturates
when |M (raw - offset)| exceeds 32767. Against the float calibration (M, offset):

    |out_i - (M (raw - offset))_i| <= 1/2 + sum_j |dM_ij| |raw_j - offset_j| + sum_j |M_ij| |doffset_j|
                                   <= 1/2 + 2^(shift-16) |raw - offset|_1 + 2^-9 |M_i|_1

(|dM| <= half an LSB of Q(15 - shift), |doffset| <= 2^-9 counts), unless it saturates.

On-device fits (the thesis's firmware calibration; the shared integer steps are in
intmath.py):

- min/max: per-axis running min and max of int16 samples; finish = the box centre
  (exact in Q8) and gains radius / half-range (radius 0: the thesis's (5-2) scale).
- ellipse: the 15 moment sums x^p y^q (p + q <= 4) of the raw samples in 128-bit words
  (every int16 sample accepted, up to 2^32 - 1 of them), the sum of z and the box of x,
  y, z. finish (see `ellipse_finish_model`): intmath.solve on the basis (xy, y^2, x, y,
  1 | x^2) about the integer box centre gives the thesis's (5-4) conic
  x^2 + A xy + B y^2 + C x + D y + E = 0 (least squares, the x^2 coefficient 1), mapped
  to the symmetric M = F (Q + sqrt(det Q) I) / sqrt(tr Q + 2 sqrt(det Q)) = F sqrtm(Q),
  Q = [[1, A/2], [A/2, B]], centre from the 2 x 2 system.

Scale of the 2-D fits (radius > 0): `radius` is the TOTAL field's output magnitude. The
z axis gets the geometric-mean gain g_z = sqrt(det M_xy) and offset z_offset (a state
field, 0 unless the firmware found it: an upside-down turn or a tumble, see
docs/calibration.md), so with V = z level - z_offset the vertical field of the turn
(ellipse: the mean z; min/max: the middle of the z range) the corrected field has
magnitude F sqrt(k + sqrt(det Q) V^2): F = radius / sqrt(k + sqrt(det Q) V^2) maps it to
`radius` whatever the inclination (min/max: the horizontal radius radius sqrt(hx hy) /
sqrt(hx hy + V^2)). radius 0 keeps the thesis's scale: F = 1 / sqrt(lambda_min(Q)).
Level check: a z range (max - min over the turn) above the horizontal radius in z counts
(sqrt(k / sqrt(det Q)); min/max: sqrt(hx hy)) is ERR_PLANE: the samples do not lie in
the sensor's x-y plane (a clean turn tilted by 30 degrees reaches that).
Integers only: 64-bit products and sums, the 128-bit moment words, one 128-bit product /
64-bit division helper (muldiv) and an integer square root.
"""
from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass

import numpy as np

from .. import fixedpoint as fx
from .intmath import (CHOL_LIMIT, MAX_SHIFT, PIVOT_MIN_BITS, Flagged, box_centre, ModelError, accumulate, gain_shift,
                      isqrt, moment_proofs, monomials, muldiv, solve, wrap64)

PARAMS_VERSION = 1
OFFSET_FRAC_BITS = 8
MATRIX_BITS = 16
PARAMS_FORMAT = "<HBB3i9hH"          # the checksummed fields, little-endian
PARAMS_CHECKED_BYTES = struct.calcsize(PARAMS_FORMAT)
# The same struct holds the magnetometer calibration (1..4), the accelerometer
# calibration (5, 6) and the mounting alignment (7, a rotation): <prefix>_frame_check
# tells which kinds a use accepts (design/frame.py).
METHOD_CODES = {"identity": 0, "minmax": 1, "ellipse": 2, "ellipsoid": 3, "sphere": 4,
                "accel_six_position": 5, "accel_tumble": 6, "alignment": 7}
METHOD_COUNT = len(METHOD_CODES)
# Valid offsets: the whole int16 range of raw counts, in Q8.
OFFSET_LIMIT = 32768 << OFFSET_FRAC_BITS

# Status codes of the C API (uint8_t).
STATUS = {
    "OK": 0,
    "ERR_VERSION": 1,      # params: unknown version
    "ERR_CHECKSUM": 2,     # params: checksum mismatch
    "ERR_PARAMS": 3,       # params field out of range, or a bad argument (axes, radius)
    "ERR_TOO_FEW": 4,      # fit: fewer samples than the minimum
    "ERR_RANGE": 5,        # sample refused (counter full) / a gain, centre or field out of range
    "ERR_DEGENERATE": 6,   # fit: no spread on an axis, or the normal equations are ill-conditioned
    "ERR_NOT_ELLIPSE": 7,  # fit: the conic is no (real) ellipse
    "ERR_COVERAGE": 8,     # fit: the samples do not go round the fitted ellipse (ellipsoid)
    "ERR_PLANE": 9,        # 2-D fit: the samples do not lie in the sensor's x-y plane
}
STATUS_NAMES = {v: k for k, v in STATUS.items()}

MAX_RADIUS = 16384                 # finish(radius): 1..16384 output counts, 0 = thesis scale
COUNTER_MAX = 2**32 - 1            # uint32 sample counters (saturating)
MINMAX_MIN_SAMPLES = 4
MINMAX_MIN_SPAN = 2                # counts between min and max on every calibrated axis
ELLIPSE_MIN_SAMPLES = 6
ELLIPSE_MAX_SAMPLES = COUNTER_MAX  # any int16 sample is summed exactly, up to 2^32 - 1 of them
ELLIPSE_MOMENTS = tuple((p, q) for p, q, _ in monomials(2))   # (p, q), 15
# Gram matrix order: xy, y^2, x, y, 1 | x^2 (the x^2 coefficient is fixed to 1).
ELLIPSE_BASIS = ((1, 1), (0, 2), (1, 0), (0, 1), (0, 0), (2, 0))
ELLIPSE_BASIS_TERMS = tuple((((p, q, 0), 1),) for p, q in ELLIPSE_BASIS)
COEF_Q = 24                        # A, B (dimensionless)
LIN_Q = 16                         # C, D (counts), centre (counts)
CONST_Q = 8                        # E (counts^2)
ELLIPSE_FORMATS = (COEF_Q, COEF_Q, LIN_Q, LIN_Q, CONST_Q)
A_LIMIT = 16 << COEF_Q             # |A| < 16 and 0 < B < 64: axis ratios up to 8:1
B_LIMIT = 64 << COEF_Q
LIN_LIMIT = 1 << 40                # |C|, |D| < 2^24 counts
CENTRE_LIMIT = 1 << 30             # |centre - box centre| < 2^14 counts
K_LIMIT = 1 << 46                  # k < 2^30 counts^2: an x semi-extent below 2^15 counts
K_TOTAL_LIMIT = 1 << 48            # k + sqrt(det Q) V^2 < 2^32 counts^2
E_LIMIT = 1 << 54                  # |E| < 2^46 counts^2 (so E 2^8 fits with room)
COVERAGE_NUM, COVERAGE_DEN = 8, 10  # observed extent >= 0.8 x fitted half-extent, all 4 sides


# --- the parameter struct -------------------------------------------------------------

@dataclass(frozen=True)
class CalParams:
    shift: int
    method: int
    offset: tuple[int, int, int]          # Q8 counts
    matrix: tuple[int, ...]               # 9 x int16, Q(15 - shift)
    version: int = PARAMS_VERSION
    reserved: int = 0

    def checked_bytes(self) -> bytes:
        return struct.pack(PARAMS_FORMAT, self.version, self.shift, self.method, *self.offset, *self.matrix,
                           self.reserved)

    @property
    def checksum(self) -> int:
        return zlib.crc32(self.checked_bytes()) & 0xFFFFFFFF

    @property
    def gains(self) -> np.ndarray:
        return np.array(self.matrix, float).reshape(3, 3) / float(1 << (15 - self.shift))

    @property
    def offset_counts(self) -> np.ndarray:
        return np.array(self.offset, float) / (1 << OFFSET_FRAC_BITS)

    def as_dict(self) -> dict:
        return {"version": self.version, "shift": self.shift, "method": self.method,
                "offset_q8": list(self.offset), "matrix": list(self.matrix), "reserved": self.reserved,
                "checksum": self.checksum}

    def correct(self, raw) -> np.ndarray:
        return correct_model(self, raw)


def identity_params() -> CalParams:
    return CalParams(shift=1, method=METHOD_CODES["identity"], offset=(0, 0, 0),
                     matrix=(16384, 0, 0, 0, 16384, 0, 0, 0, 16384))


def choose_shift(gains) -> int:
    """Smallest shift with every round(g 2^(15 - shift)) within int16 (as the C does)."""
    g = np.asarray(gains, float).ravel()
    for shift in range(MAX_SHIFT + 1):
        q = np.floor(g * (1 << (15 - shift)) + 0.5)
        if np.all(q <= 32767) and np.all(q >= -32768):
            return shift
    raise ValueError(f"a gain of {np.max(np.abs(g)):.6g} does not fit Q0 int16 (shift {MAX_SHIFT})")


def quantize(calibration) -> CalParams:
    """The C struct for a design-time Calibration (quality.Calibration)."""
    M = np.asarray(calibration.matrix, float)
    shift = choose_shift(M)
    matrix = tuple(int(v) for v in np.floor(M.ravel() * (1 << (15 - shift)) + 0.5))
    offset = tuple(int(v) for v in np.floor(np.asarray(calibration.offset, float) * (1 << OFFSET_FRAC_BITS) + 0.5))
    if any(abs(v) > OFFSET_LIMIT for v in offset):
        raise ValueError(f"offset {calibration.offset} outside the int16 range of raw counts")
    return CalParams(shift=shift, method=METHOD_CODES[calibration.method], offset=offset, matrix=matrix)


def correction_error_bound(params: CalParams, calibration, max_abs_input: float) -> float:
    """Largest |C output - float correction| (LSB of the output) for raw samples with
    |raw_j - offset_j| <= max_abs_input, when the output does not saturate."""
    M = np.asarray(calibration.matrix, float)
    dM = np.abs(params.gains - M)
    doff = np.abs(params.offset_counts - np.asarray(calibration.offset, float))
    rows = 0.5 + dM.sum(axis=1) * max_abs_input + np.abs(M) @ doff
    return float(rows.max())


def check_model(params: CalParams, checksum: int) -> str:
    """What lc_cal_params_check returns, as a status name."""
    if params.version != PARAMS_VERSION:
        return "ERR_VERSION"
    if checksum != params.checksum:
        return "ERR_CHECKSUM"
    if (params.shift > MAX_SHIFT or params.method >= METHOD_COUNT or params.reserved != 0
            or any(abs(v) > OFFSET_LIMIT for v in params.offset)):
        return "ERR_PARAMS"
    return "OK"


def correct_model(params: CalParams, raw) -> np.ndarray:
    """Bit-exact model of lc_cal_correct on N x 3 (or 3) int16 samples."""
    raw = np.asarray(raw, dtype=np.int64)
    single = raw.ndim == 1
    pts = np.atleast_2d(raw)
    d = pts * 256 - np.asarray(params.offset, np.int64)
    m = np.asarray(params.matrix, np.int64).reshape(3, 3)
    acc = d @ m.T
    out = fx.saturate16(fx.round_shift(acc, 23 - (params.shift & 15))).astype(np.int16)
    return out[0] if single else out


# --- on-device min/max -----------------------------------------------------------------

def _vertical_q8(z_mid_q8: int, z_offset: int) -> int:
    """The vertical field seen during a level turn, Q8 counts: z level - z offset."""
    return z_mid_q8 - z_offset


def minmax_finish_model(lo, hi, count: int, axes: int, radius: int, z_offset: int = 0):
    """(status name, CalParams or None) of lc_cal_minmax_finish. lo, hi: per-axis min and
    max (3 axes: z is tracked for the level check and the vertical field of axes = 2);
    z_offset: the state's z_offset field (Q8)."""
    if axes not in (2, 3) or not 0 <= radius <= MAX_RADIUS or abs(z_offset) > OFFSET_LIMIT:
        return "ERR_PARAMS", None
    if count < MINMAX_MIN_SAMPLES:
        return "ERR_TOO_FEW", None
    spans = [int(hi[j]) - int(lo[j]) for j in range(axes)]
    if min(spans) < MINMAX_MIN_SPAN:
        return "ERR_DEGENERATE", None
    num = (max(spans) if radius == 0 else 2 * radius) << 24            # Q24
    if axes == 2:
        z_range = int(hi[2]) - int(lo[2])
        if 4 * z_range * z_range > spans[0] * spans[1]:                # z range > sqrt(hx hy)
            return "ERR_PLANE", None
        if radius > 0:
            v = _vertical_q8((int(hi[2]) + int(lo[2])) * 128, z_offset)
            hh = (spans[0] * spans[1]) << 14                           # hx hy, Q16 counts^2
            ratio = isqrt(muldiv(hh, 1 << 48, hh + v * v))              # H / F, Q24
            num = 2 * radius * ratio
    gains = [muldiv(num, 1, s) for s in spans]
    if axes == 2:
        root = isqrt(spans[0] * spans[1] << 30)            # sqrt(sx sy) in Q15
        gains.append(muldiv(num, 1 << 15, root))
    shift, q = gain_shift(gains)
    if shift is None:
        return "ERR_RANGE", None
    matrix = [0] * 9
    for j in range(3):
        matrix[4 * j] = q[j]
    offset = [(int(hi[j]) + int(lo[j])) * 128 for j in range(axes)] + ([z_offset] if axes == 2 else [])
    return "OK", CalParams(shift=shift, method=METHOD_CODES["minmax"], offset=tuple(offset), matrix=tuple(matrix))


# --- on-device ellipse fit --------------------------------------------------------------

@dataclass
class EllipseState:
    """Model of lc_cal_ellipse_t (moments wrapped to signed 128 bits, as the C's words)."""

    moments: list
    lo: tuple[int, int, int] = (0, 0, 0)
    hi: tuple[int, int, int] = (0, 0, 0)
    sum_z: int = 0
    count: int = 0
    rejected: int = 0
    z_offset: int = 0


def ellipse_accumulate(samples, z_offset: int = 0) -> tuple[EllipseState, list[str]]:
    """Model of lc_cal_ellipse_init + lc_cal_ellipse_add over (x, y) or (x, y, z) int16
    samples (z = 0 when not given): the state and the status of each add."""
    st = EllipseState(moments=[0] * len(ELLIPSE_MOMENTS), z_offset=z_offset)
    arr = np.asarray(samples, dtype=np.int64)
    if arr.ndim == 2 and arr.shape[1] == 2:
        arr = np.column_stack([arr, np.zeros(len(arr), np.int64)])
    statuses = [ellipse_add_model(st, raw) for raw in arr.reshape(-1, 3).tolist()]
    return st, statuses


def ellipse_add_model(st: EllipseState, raw) -> str:
    """lc_cal_ellipse_add of one (x, y, z) sample to st (changed in place): its status."""
    x, y, z = (int(v) for v in raw)
    if st.count >= ELLIPSE_MAX_SAMPLES:
        st.rejected = min(st.rejected + 1, COUNTER_MAX)
        return "ERR_RANGE"
    if st.count == 0:
        st.lo, st.hi = (x, y, z), (x, y, z)
    accumulate(st.moments, (x, y), 2)
    st.sum_z = wrap64(st.sum_z + z)
    st.lo = tuple(min(a, b) for a, b in zip(st.lo, (x, y, z)))
    st.hi = tuple(max(a, b) for a, b in zip(st.hi, (x, y, z)))
    st.count += 1
    return "OK"


def ellipse_z_mean_model(st: EllipseState) -> int:
    """lc_cal_ellipse_z_mean: the mean z of the turn in Q8 counts (0 without samples)."""
    mean = muldiv(st.sum_z, 256, st.count) if st.count else 0
    return mean if mean is not None and abs(mean) <= OFFSET_LIMIT else 0


def ellipse_finish_model(st: EllipseState, radius: int, trace: dict | None = None):
    """(status name, CalParams or None) of lc_cal_ellipse_finish, bit-exact.
    `trace`, if given, receives the intermediate integers (for tests and docs)."""
    tr = trace if trace is not None else {}
    if not 0 <= radius <= MAX_RADIUS or abs(st.z_offset) > OFFSET_LIMIT:
        return "ERR_PARAMS", None
    n = st.count
    if n < ELLIPSE_MIN_SAMPLES:
        return "ERR_TOO_FEW", None
    cu, cv = box_centre(st.lo[0], st.hi[0]), box_centre(st.lo[1], st.hi[1])   # absolute counts
    status, coef, _, _ = solve(st.moments, (cu, cv), 2, ELLIPSE_BASIS_TERMS, ELLIPSE_FORMATS, tr)
    if status != "OK":
        return status, None
    box = (st.lo[0], st.hi[0], st.lo[1], st.hi[1], cu, cv)
    return fit_map_model(coef, box, st.hi[2] - st.lo[2], st, radius, tr)


def fit_map_model(coef, box, z_range: int, st: EllipseState, radius: int, trace: dict | None = None):
    """(status name, CalParams or None) of the C's static lc_cal_fit_map, bit-exact: the
    conic (A, B, C, D, E) about the box centre mapped to params. box = (x lo, x hi, y lo,
    y hi, cx, cy), the integer box centre last; z_range = z max - min; of st only sum_z,
    count and z_offset are read (the vertical field)."""
    tr = trace if trace is not None else {}
    n = st.count
    lo_x, hi_x, lo_y, hi_y, cu, cv = box
    A, B, C, D, E = coef
    tr["conic_q"] = list(coef)
    if B <= 0:
        return "ERR_NOT_ELLIPSE", None
    if (abs(A) >= A_LIMIT or B >= B_LIMIT or abs(C) >= LIN_LIMIT or abs(D) >= LIN_LIMIT
            or abs(E) >= E_LIMIT):
        return "ERR_RANGE", None
    q1 = 1 << COEF_Q
    det4 = 4 * B - fx.round_shift(A * A, COEF_Q)              # 4B - A^2 = 4 det Q, Q24
    if det4 <= 0:
        return "ERR_NOT_ELLIPSE", None
    trace2 = muldiv(q1 + B, q1 + B, q1)
    if trace2 is None or 256 * trace2 > 4225 * det4:           # axis ratio > 8
        return "ERR_RANGE", None
    f = Flagged()
    u0 = f.add(f.md(A, D, det4), -f.md(2 * B, C, det4))        # centre - box centre, Q16 counts
    v0 = f.add(f.md(A, C, det4), -f.md(2 * q1, D, det4))
    if not f.ok or abs(u0) >= CENTRE_LIMIT or abs(v0) >= CENTRE_LIMIT:
        return "ERR_RANGE", None
    k = f.md(u0, u0, 1 << LIN_Q)                               # Q16 counts^2
    k = f.add(k, f.md(f.md(A, u0, q1), v0, 1 << LIN_Q))
    k = f.add(k, f.md(f.md(B, v0, q1), v0, 1 << LIN_Q))
    k = f.add(k, -(E << (LIN_Q - CONST_Q)))
    tr["centre_q16"], tr["k_q16"] = (u0, v0), k
    if k <= 0:
        return "ERR_NOT_ELLIPSE", None
    if not f.ok or k >= K_LIMIT:
        return "ERR_RANGE", None
    s = isqrt(det4 << 22)                                      # sqrt(det Q), Q24
    if f.md(z_range * z_range, s, 256) > k:                    # z range > the horizontal radius
        return "ERR_PLANE", None
    t = isqrt((q1 + B + 2 * s) << 24)                          # sqrt(tr Q + 2 sqrt(det Q)), Q24
    if radius > 0:
        mean_z = muldiv(st.sum_z, 256, n)                      # Q8 counts
        if mean_z is None or abs(mean_z) > OFFSET_LIMIT:       # no mean of int16 samples
            return "ERR_RANGE", None
        v = _vertical_q8(mean_z, st.z_offset)
        k_total = f.add(k, f.md(s, v * v, q1))                 # k + sqrt(det Q) V^2, Q16
        tr["k_total_q16"] = k_total
        if not f.ok or k_total >= K_TOTAL_LIMIT:
            return "ERR_RANGE", None
        F = f.md(radius << 24, 1 << 16, isqrt(k_total << 16))  # Q24
    else:
        diff = q1 - B
        spread = isqrt(diff * diff + A * A)
        num = (q1 + B) - spread
        lam = num // 2 if num >= 0 else -((-num) // 2)         # lambda_min(Q), Q24 (C division truncates)
        if lam <= 0:
            return "ERR_NOT_ELLIPSE", None
        F = f.md(q1, q1, isqrt(lam << 24))
    md = f.md
    g = [md(F, md(q1 + s, q1, t), q1), md(F, md(A, 1 << 23, t), q1), md(F, md(B + s, q1, t), q1),
         md(F, isqrt(s << 24), q1)]
    tr["gains_q24"] = g
    shift, q = gain_shift(g)
    # Coverage: the samples reach >= 0.8 of the ellipse's half-extent on all four sides.
    wx = isqrt(md(k, 4 * B, det4)) * 256                       # sqrt(k B / det Q), Q16 (8 bits kept)
    wy = isqrt(md(k, 4 * q1, det4)) * 256
    if not f.ok or shift is None:
        return "ERR_RANGE", None
    ext = ((hi_x - cu) * (1 << LIN_Q) - u0, (cu - lo_x) * (1 << LIN_Q) + u0,
           (hi_y - cv) * (1 << LIN_Q) - v0, (cv - lo_y) * (1 << LIN_Q) + v0)
    half = (wx, wx, wy, wy)
    tr["extent_q16"], tr["half_extent_q16"] = ext, half
    if any(COVERAGE_DEN * x < COVERAGE_NUM * w for x, w in zip(ext, half)):
        return "ERR_COVERAGE", None
    m00, m01, m11, mzz = q
    offset = (cu * 256 + fx.round_shift(u0, LIN_Q - OFFSET_FRAC_BITS),
              cv * 256 + fx.round_shift(v0, LIN_Q - OFFSET_FRAC_BITS), st.z_offset)
    if any(abs(o) > OFFSET_LIMIT for o in offset):              # a centre beyond the int16 range
        return "ERR_RANGE", None
    return "OK", CalParams(shift=shift, method=METHOD_CODES["ellipse"], offset=offset,
                           matrix=(m00, m01, 0, m01, m11, 0, 0, 0, mzz))


# --- what the emitter needs ------------------------------------------------------------

@dataclass(frozen=True)
class CalibrationKernelDesign:
    """Constants and proven bounds of the generated calibration kernel."""

    params_version: int = PARAMS_VERSION
    offset_frac_bits: int = OFFSET_FRAC_BITS
    max_shift: int = MAX_SHIFT
    method_codes: tuple = tuple(METHOD_CODES.items())
    status_codes: tuple = tuple(STATUS.items())
    max_radius: int = MAX_RADIUS
    minmax_min_samples: int = MINMAX_MIN_SAMPLES
    minmax_min_span: int = MINMAX_MIN_SPAN
    ellipse_min_samples: int = ELLIPSE_MIN_SAMPLES
    ellipse_max_samples: int = ELLIPSE_MAX_SAMPLES
    pivot_min_bits: int = PIVOT_MIN_BITS
    chol_limit: int = CHOL_LIMIT
    e_limit: int = E_LIMIT
    k_limit: int = K_LIMIT
    k_total_limit: int = K_TOTAL_LIMIT
    coverage_num: int = COVERAGE_NUM
    coverage_den: int = COVERAGE_DEN
    # The library checks struct kinds (<prefix>_frame.c, with [compass]): the header then
    # names every method code, each used there.
    kind_methods: bool = False

    @property
    def correction_acc_max_abs(self) -> int:
        """sup |acc| of the correction over every int16 input and every struct content."""
        d_max = 32768 * 256 + 2**31
        return 3 * 32768 * d_max

    def proofs(self) -> dict:
        acc = self.correction_acc_max_abs
        assert acc < 2**62
        return {
            "correction_accumulator": f"|acc| <= 3 * 2^15 * (2^23 + 2^31) = {acc} < 2^49 (int64)",
            **moment_proofs(),
            "ellipse_geometry": "|E| < 2^54, k < 2^46, k + sqrt(det Q) V^2 < 2^48 (else ERR_RANGE); the mean z "
                                "checked against the int16 range (|V| <= 2^24 in Q8); sums of the centre and k "
                                "checked (operands < 2^62); the offset checked against 2^23 before it is stored",
        }


def design_calibration_kernel(kind_methods: bool = False) -> CalibrationKernelDesign:
    d = CalibrationKernelDesign(kind_methods=kind_methods)
    d.proofs()
    return d
