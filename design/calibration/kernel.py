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

On-device fits (the thesis's firmware calibration):

- min/max: per-axis running min and max of int16 samples; finish = the box centre
  (exact in Q8) and gains radius / half-range (radius 0: the thesis's (5-2) scale).
- ellipse: moments sum u^p v^q, p + q <= 4 (15 int64 sums), of u = x - x_first,
  v = y - y_first. Accepted samples satisfy |u|, |v| <= ELLIPSE_SPAN (so every 4th-order
  term is < 2^48) and at most ELLIPSE_MAX_SAMPLES are summed, so every sum is < 2^62.
  finish (see `ellipse_finish_model`): re-centre the moments exactly on the integer
  centre of the bounding box (binomial shift evaluated modulo 2^64: the exact results
  fit int64, so the wrap-around of the intermediate terms cancels), build the 6 x 6
  Gram matrix of (uv, v^2, u, v, 1, u^2), equilibrate it by powers of two (diagonal in
  [1/4, 1) in Q30), Cholesky-factor it in Q30 (the last pivot is the residual),
  back-substitute the thesis's (5-4) conic x^2 + A xy + B y^2 + C x + D y + E = 0 (the
  least-squares solution with the x^2 coefficient 1), and map it to the symmetric
  M = F (Q + sqrt(det Q) I) / sqrt(tr Q + 2 sqrt(det Q)) = F sqrtm(Q), Q = [[1, A/2],
  [A/2, B]], F = radius / sqrt(k) (or 1 / sqrt(lambda_min(Q)) for the thesis's scale),
  centre from the 2 x 2 system. Integers only: 64-bit products and sums, one 128-bit
  product / 64-bit division helper (muldiv) and an integer square root.
"""
from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass

import numpy as np

from .. import fixedpoint as fx

PARAMS_VERSION = 1
OFFSET_FRAC_BITS = 8
MATRIX_BITS = 16
MAX_SHIFT = 15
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
    "ERR_RANGE": 5,        # sample outside the accepted span / sums full / gain or centre out of range
    "ERR_DEGENERATE": 6,   # fit: no spread on an axis, or the normal equations are ill-conditioned
    "ERR_NOT_ELLIPSE": 7,  # fit: the conic is no (real) ellipse
    "ERR_COVERAGE": 8,     # fit: the samples do not go round the fitted ellipse
}
STATUS_NAMES = {v: k for k, v in STATUS.items()}

MAX_RADIUS = 16384                 # finish(radius): 1..16384 output counts, 0 = thesis scale
MINMAX_MIN_SAMPLES = 4
MINMAX_MIN_SPAN = 2                # counts between min and max on every calibrated axis
ELLIPSE_MIN_SAMPLES = 6
ELLIPSE_SPAN = 4095                # |x - x_first|, |y - y_first| accepted
ELLIPSE_MAX_SAMPLES = 16384
ELLIPSE_MOMENTS = tuple((p, n - p) for n in range(5) for p in range(n, -1, -1))   # (p, q), 15
# Gram matrix order: uv, v^2, u, v, 1 | u^2 (the x^2 coefficient is fixed to 1).
ELLIPSE_BASIS = ((1, 1), (0, 2), (1, 0), (0, 1), (0, 0), (2, 0))
GRAM_Q = 30
PIVOT_MIN_BITS = 20                # Cholesky pivots below 2^-10 (Q30: 2^20) = ill-conditioned
Y_Q = 26                           # back-substituted scaled unknowns, |y| < 16
Y_LIMIT = 1 << 30
COEF_Q = 24                        # A, B (dimensionless)
LIN_Q = 16                         # C, D (counts), centre (counts)
CONST_Q = 8                        # E (counts^2)
A_LIMIT = 16 << COEF_Q             # |A| < 16 and 0 < B < 64: axis ratios up to 8:1
B_LIMIT = 64 << COEF_Q
LIN_LIMIT = 1 << 40                # |C|, |D| < 2^24 counts
CENTRE_LIMIT = 1 << 30             # |centre - box centre| < 2^14 counts
K_LIMIT = 1 << 46                  # k < 2^30 counts^2
E_LIMIT = 1 << 54                  # |E| < 2^46 counts^2 (so E 2^8 fits with room)
GRAM_LIMIT = 1 << 30               # |equilibrated Gram entry| (Cauchy-Schwarz)
CHOL_LIMIT = (1 << 30) + (1 << 27) # |Cholesky entry| (exact: <= 2^30)
SUM_OPERAND_LIMIT = 1 << 62        # checked sums of the geometry: |operands| < 2^62
COVERAGE_NUM, COVERAGE_DEN = 8, 10  # observed extent >= 0.8 x fitted half-extent, all 4 sides
INT64_MAX = 2**63 - 1


class ModelError(ArithmeticError):
    """An integer model left the range its proof allows (a bug, not a data problem)."""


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


# --- integer helpers of lc_cal_fit.c (lc_fixed.h's are design/fixedpoint.py) -----------

def _check64(v: int, what: str) -> int:
    if not -(2**63) <= v <= INT64_MAX:
        raise ModelError(f"{what} = {v} overflows int64")
    return v


def muldiv(a: int, b: int, c: int) -> int | None:
    """round(a b / c), halves away from zero, c > 0, exact; None if |result| >= 2^63
    (the C's 128-bit product / 64-bit long division reports that as an overflow)."""
    mag = (abs(a) * abs(b) + c // 2) // c
    if mag > INT64_MAX:
        return None
    return -mag if (a < 0) != (b < 0) and mag else mag


def scale_pow2(v: int, e: int) -> int | None:
    """v 2^e: a left shift (None if it would leave int64 (|v| 2^e >= 2^62)) or a
    rounding right shift."""
    if e >= 0:
        if abs(v) >= (1 << (62 - e)) if e < 62 else v != 0:
            return None
        return v << e
    return fx.round_shift(v, -e)


def isqrt(v: int) -> int:
    return math.isqrt(v) if v > 0 else 0


# --- on-device min/max -----------------------------------------------------------------

def _gain_shift(gains_q24):
    """Smallest shift with every round_shift(g, 9 + shift) in int16, and the entries."""
    for shift in range(MAX_SHIFT + 1):
        q = [fx.round_shift(g, 9 + shift) for g in gains_q24]
        if all(-32768 <= v <= 32767 for v in q):
            return shift, q
    return None, None


def minmax_finish_model(lo, hi, count: int, axes: int, radius: int):
    """(status name, CalParams or None) of lc_cal_minmax_finish."""
    if axes not in (2, 3) or not 0 <= radius <= MAX_RADIUS:
        return "ERR_PARAMS", None
    if count < MINMAX_MIN_SAMPLES:
        return "ERR_TOO_FEW", None
    spans = [int(hi[j]) - int(lo[j]) for j in range(axes)]
    if min(spans) < MINMAX_MIN_SPAN:
        return "ERR_DEGENERATE", None
    num = max(spans) if radius == 0 else 2 * radius
    gains = [muldiv(num, 1 << 24, s) for s in spans]
    if axes == 2:
        root = isqrt(spans[0] * spans[1] << 30)            # sqrt(sx sy) in Q15
        gains.append(muldiv(num, 1 << 39, root))
    shift, q = _gain_shift(gains)
    if shift is None:
        return "ERR_RANGE", None
    matrix = [0] * 9
    for j in range(3):
        matrix[4 * j] = q[j]
    offset = [(int(hi[j]) + int(lo[j])) * 128 for j in range(axes)] + [0] * (3 - axes)
    return "OK", CalParams(shift=shift, method=METHOD_CODES["minmax"], offset=tuple(offset), matrix=tuple(matrix))


# --- on-device ellipse fit --------------------------------------------------------------

@dataclass
class EllipseState:
    """Model of lc_cal_ellipse_t."""

    moments: list
    reference: tuple[int, int] = (0, 0)
    lo: tuple[int, int] = (0, 0)
    hi: tuple[int, int] = (0, 0)
    count: int = 0
    rejected: int = 0


def ellipse_accumulate(samples) -> tuple[EllipseState, list[str]]:
    """Model of lc_cal_ellipse_init + lc_cal_ellipse_add over (x, y) int16 samples:
    the state and the status of each add."""
    st = EllipseState(moments=[0] * len(ELLIPSE_MOMENTS))
    statuses = []
    for x, y in np.asarray(samples, dtype=np.int64).reshape(-1, 2).tolist():
        if st.count == 0:
            st.reference, st.lo, st.hi = (x, y), (x, y), (x, y)
        u, v = x - st.reference[0], y - st.reference[1]
        if abs(u) > ELLIPSE_SPAN or abs(v) > ELLIPSE_SPAN or st.count >= ELLIPSE_MAX_SAMPLES:
            st.rejected += 1
            statuses.append("ERR_RANGE")
            continue
        for i, (p, q) in enumerate(ELLIPSE_MOMENTS):
            st.moments[i] = _check64(st.moments[i] + u**p * v**q, "moment")
        st.lo = (min(st.lo[0], x), min(st.lo[1], y))
        st.hi = (max(st.hi[0], x), max(st.hi[1], y))
        st.count += 1
        statuses.append("OK")
    return st, statuses


def ellipse_finish_model(st: EllipseState, radius: int, trace: dict | None = None):
    """(status name, CalParams or None) of lc_cal_ellipse_finish, bit-exact.
    `trace`, if given, receives the intermediate integers (for tests and docs)."""
    tr = trace if trace is not None else {}
    if not 0 <= radius <= MAX_RADIUS:
        return "ERR_PARAMS", None
    n = st.count
    if n < ELLIPSE_MIN_SAMPLES:
        return "ERR_TOO_FEW", None
    ulo, uhi = st.lo[0] - st.reference[0], st.hi[0] - st.reference[0]
    vlo, vhi = st.lo[1] - st.reference[1], st.hi[1] - st.reference[1]
    cu = ulo + (uhi - ulo) // 2
    cv = vlo + (vhi - vlo) // 2
    S = {pq: st.moments[i] for i, pq in enumerate(ELLIPSE_MOMENTS)}
    # Exact re-centring (the C evaluates the same sums modulo 2^64).
    T = {}
    for (p, q) in ELLIPSE_MOMENTS:
        total = 0
        for i in range(p + 1):
            for j in range(q + 1):
                total += math.comb(p, i) * math.comb(q, j) * (-cu) ** (p - i) * (-cv) ** (q - j) * S[(i, j)]
        T[(p, q)] = _check64(total, f"centred moment {p},{q}")
    size = len(ELLIPSE_BASIS)
    K = [[T[(a[0] + b[0], a[1] + b[1])] for b in ELLIPSE_BASIS] for a in ELLIPSE_BASIS]
    if any(K[a][a] <= 0 for a in range(size)):
        return "ERR_DEGENERATE", None
    e = []
    for a in range(size):
        L = int(fx.bit_length(K[a][a]))
        e.append((L - 29) // 2)                       # floor
    Kh = [[scale_pow2(K[a][b], -(e[a] + e[b])) for b in range(size)] for a in range(size)]
    if any(g is None or abs(g) > GRAM_LIMIT for row in Kh for g in row):     # the C's checked entries
        return "ERR_DEGENERATE", None
    tr["e"], tr["K_hat"] = list(e), [row[:] for row in Kh]
    one = 1 << GRAM_Q
    Lm = [[0] * size for _ in range(size)]
    pivots = []
    for j in range(size):
        acc = Kh[j][j] * one
        for k in range(j):
            acc -= Lm[j][k] * Lm[j][k]
        _check64(acc, "cholesky pivot")
        if j < size - 1 and acc < (1 << (2 * PIVOT_MIN_BITS)):
            tr["pivots"] = pivots
            return "ERR_DEGENERATE", None
        if acc < 0:
            acc = 0
        Lm[j][j] = isqrt(acc)
        if Lm[j][j] > CHOL_LIMIT:
            return "ERR_DEGENERATE", None
        pivots.append(Lm[j][j])
        if j == size - 1:
            break
        for i in range(j + 1, size):
            num = Kh[i][j] * one
            for k in range(j):
                num -= Lm[i][k] * Lm[j][k]
            _check64(num, "cholesky column")
            Lm[i][j] = muldiv(num, 1, Lm[j][j])
            if Lm[i][j] is None or abs(Lm[i][j]) > CHOL_LIMIT:
                return "ERR_DEGENERATE", None
    tr["pivots"] = pivots
    y = [0] * (size - 1)
    last = size - 1
    for i in range(size - 2, -1, -1):
        num = Lm[last][i] << Y_Q
        for j in range(i + 1, size - 1):
            num += Lm[j][i] * y[j]
        _check64(num, "back substitution")
        yi = muldiv(-num, 1, Lm[i][i])
        if yi is None or abs(yi) >= Y_LIMIT:
            return "ERR_DEGENERATE", None
        y[i] = yi
    tr["y"] = list(y)
    conv = (COEF_Q - Y_Q, COEF_Q - Y_Q, LIN_Q - Y_Q, LIN_Q - Y_Q, CONST_Q - Y_Q)
    coef = []
    for a in range(size - 1):
        c = scale_pow2(y[a], e[last] - e[a] + conv[a])
        if c is None:
            return "ERR_RANGE", None
        coef.append(c)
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
    ok = [True]

    def md(a, b, c):                                            # the C's muldiv with its ok flag
        r = muldiv(a, b, c)
        if r is None:
            ok[0] = False
            return 0
        return r

    def add(a, b):                                              # the C's checked sum
        if abs(a) >= SUM_OPERAND_LIMIT or abs(b) >= SUM_OPERAND_LIMIT:
            ok[0] = False
            return 0
        return a + b

    u0 = add(md(A, D, det4), -md(2 * B, C, det4))              # centre - box centre, Q16 counts
    v0 = add(md(A, C, det4), -md(2 * q1, D, det4))
    if not ok[0] or abs(u0) >= CENTRE_LIMIT or abs(v0) >= CENTRE_LIMIT:
        return "ERR_RANGE", None
    k = md(u0, u0, 1 << LIN_Q)                                 # Q16 counts^2
    k = add(k, md(md(A, u0, q1), v0, 1 << LIN_Q))
    k = add(k, md(md(B, v0, q1), v0, 1 << LIN_Q))
    k = add(k, -(E << (LIN_Q - CONST_Q)))
    tr["centre_q16"], tr["k_q16"] = (u0, v0), k
    if k <= 0:
        return "ERR_NOT_ELLIPSE", None
    if not ok[0] or k >= K_LIMIT:
        return "ERR_RANGE", None
    s = isqrt(det4 << 22)                                      # sqrt(det Q), Q24
    t = isqrt((q1 + B + 2 * s) << 24)                          # sqrt(tr Q + 2 sqrt(det Q)), Q24
    sqrt_k = isqrt(k << 16)                                    # Q16 counts
    if radius > 0:
        F = md(radius << 24, 1 << 16, sqrt_k)                  # Q24
    else:
        diff = q1 - B
        spread = isqrt(diff * diff + A * A)
        num = (q1 + B) - spread
        lam = num // 2 if num >= 0 else -((-num) // 2)         # lambda_min(Q), Q24 (C division truncates)
        if lam <= 0:
            return "ERR_NOT_ELLIPSE", None
        F = md(q1, q1, isqrt(lam << 24))
    g = [md(F, md(q1 + s, q1, t), q1), md(F, md(A, 1 << 23, t), q1), md(F, md(B + s, q1, t), q1),
         md(F, isqrt(s << 24), q1)]
    tr["gains_q24"] = g
    shift, q = _gain_shift(g)
    # Coverage: the samples reach >= 0.8 of the ellipse's half-extent on all four sides.
    wx = isqrt(md(k, 4 * B, det4)) * 256                       # sqrt(k B / det Q), Q16 (8 bits kept)
    wy = isqrt(md(k, 4 * q1, det4)) * 256
    if not ok[0] or shift is None:
        return "ERR_RANGE", None
    ext = ((uhi - cu) * (1 << LIN_Q) - u0, (cu - ulo) * (1 << LIN_Q) + u0,
           (vhi - cv) * (1 << LIN_Q) - v0, (cv - vlo) * (1 << LIN_Q) + v0)
    half = (wx, wx, wy, wy)
    tr["extent_q16"], tr["half_extent_q16"] = ext, half
    if any(COVERAGE_DEN * x < COVERAGE_NUM * w for x, w in zip(ext, half)):
        return "ERR_COVERAGE", None
    m00, m01, m11, mzz = q
    offset = ((st.reference[0] + cu) * 256 + fx.round_shift(u0, LIN_Q - OFFSET_FRAC_BITS),
              (st.reference[1] + cv) * 256 + fx.round_shift(v0, LIN_Q - OFFSET_FRAC_BITS), 0)
    if any(not -(2**31) <= o < 2**31 for o in offset):          # the C checks before converting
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
    ellipse_span: int = ELLIPSE_SPAN
    ellipse_max_samples: int = ELLIPSE_MAX_SAMPLES
    pivot_min_bits: int = PIVOT_MIN_BITS
    chol_limit: int = CHOL_LIMIT
    e_limit: int = E_LIMIT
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

    @property
    def moment_max_abs(self) -> int:
        """sup of any ellipse moment sum: ELLIPSE_MAX_SAMPLES terms of at most span^4."""
        return self.ellipse_max_samples * self.ellipse_span**4

    def proofs(self) -> dict:
        acc = self.correction_acc_max_abs
        mom = self.moment_max_abs
        assert acc < 2**62 and mom < 2**62
        return {
            "correction_accumulator": f"|acc| <= 3 * 2^15 * (2^23 + 2^31) = {acc} < 2^49 (int64)",
            "ellipse_moments": f"|sum| <= {self.ellipse_max_samples} * {self.ellipse_span}^4 = {mom} < 2^62 (int64)",
            "recentred_moments": "centred on the integer box centre: |u - c| <= span, same bound; "
                                 "the binomial shift is evaluated modulo 2^64 and is exact",
            "gram_scaling": "equilibrated by 2^-(e_a + e_b): diagonal in [2^28, 2^30], off-diagonal "
                            "|K_ab| <= sqrt(K_aa K_bb) <= 2^30 (Cauchy-Schwarz); checked (ERR_DEGENERATE)",
            "cholesky": "Q30: |L_ij| <= sqrt(K_ii) <= 2^30, checked against 2^30 + 2^27 (ERR_DEGENERATE): "
                        "2^60 + 5 (2^30 + 2^27)^2 < 2^63",
            "back_substitution": "y in Q26 with |y| < 16 (else ERR_DEGENERATE): |L y| < 1.13 * 2^60, "
                                 "2^56 + 4 of them < 2^63",
            "geometry": "|E| < 2^54 (else ERR_RANGE); sums of the centre and k checked (operands < 2^62); "
                        "the offset checked against int32 before conversion",
        }


def design_calibration_kernel(kind_methods: bool = False) -> CalibrationKernelDesign:
    d = CalibrationKernelDesign(kind_methods=kind_methods)
    d.proofs()
    return d
