"""The on-device 3-D calibration (`<prefix>_cal3d.h`, `<prefix>_cal3d.c`): constants and
bit-exact integer models of the incremental hard-iron + field-strength fit (4 parameters)
and the hard- plus soft-iron ellipsoid fits (7 and 10 parameters, as NXP's solvers have).
The online mode built on it is modelled in online3d.py; the shared integer steps are in
intmath.py. Tests compare these models with the compiled C bit for bit, and with the
float fits of fit3d.py (algorithm="algebraic": the same estimator) to 1 LSB.

The estimator (algebraic least squares, Euclidean-invariant: the trace of the quadratic
form is fixed, not one coefficient). A raw sample p (counts) lies on the quadric

    (p - c)' Q (p - c) = k,   trace Q = 3,

written as the linear model r^2 + a (x^2 - z^2) + b (y^2 - z^2) + d xy + e xz + f yz
+ D x + E y + F z + G = 0 with r^2 = x^2 + y^2 + z^2, i.e. Q = I + [[a, d/2, e/2],
[d/2, b, f/2], [e/2, f/2, -a - b]]. The models nest:

    10 parameters (ELLIPSOID10): all of a, b, d, e, f  (hard iron + symmetric soft iron)
     7 parameters (ELLIPSOID7):  a, b only             (hard iron + axis gains)
     4 parameters (SPHERE):      none, Q = I           (hard iron + field strength)

(the counts include the field strength: 3 + 6 + 1, 3 + 3 + 1, 3 + 1). intmath.solve
minimises sum (model)^2 over the unknowns about the integer box centre. Then, integers
only:

- Q in Q24 (|a|, |b| < 4, |d|, |e|, |f| < 8, else ERR_RANGE); positive definite by its
  leading minors (else ERR_NOT_ELLIPSE); det Q >= 1/16 (else ERR_RANGE: admits every
  ellipsoid with axis ratios up to 4:1, refuses all beyond 10.4:1, since lambda_min(Q) >=
  4 det Q / 9 when trace Q = 3; det Q > 4, impossible for trace 3, is refused too);
- centre c = -adj(Q) l / (2 det Q) (l = (D, E, F), Q16 counts), k = -c.l / 2 - G (Q16
  counts^2; k <= 0 is ERR_NOT_ELLIPSE);
- sqrtm(Q) by the coupled Newton-Schulz iteration on A = Q / 2 (eigenvalues in (0, 1.5)):
  Y0 = A, Z0 = I, T = (3 I - Z Y) / 2, Y <- Y T, Z <- T Z, NS_ITERATIONS times in Q30
  (128-bit products, one rounding per entry): Y -> sqrtm(A), Z -> A^(-1/2) (converged
  to the rounding level for lambda_min(A) >= 1/72, the det bound above);
- M = radius sqrtm(Q / k) = radius sqrt(2) Y / sqrt(k): symmetric, the ellipsoid mapped
  onto a sphere of `radius` output counts (the total field: no axis can saturate at any
  inclination for radius <= 16384);
- coverage: 26 direction bins, the faces, edges and corners of a cube (13 axes d x 2
  signs). The state tracks min and max of d.p for every axis (exact, int32); bin +d is
  covered when max d.p - d.c reaches COVERAGE_NUM / COVERAGE_DEN of the ellipsoid's
  extent along d, sqrt(k) |Q^(-1/2) d| (= sqrt(k) |Z d| / sqrt 2): for a sphere, a
  sample within 36.9 degrees of the direction. A fit needs MIN_DIRECTIONS[model] of 26;
- fit error (NXP's definition): sqrt(residual sum of squares / N) / (2 k), the relative
  rms radial error (the algebraic residual of a sample at radius (1 + delta) sqrt(k) is
  about 2 k delta), from the last Cholesky pivot, Q16.

Every step that could leave its range is checked; the statuses say why a fit is refused.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .. import fixedpoint as fx
from .intmath import (Flagged, box_centre, gain_shift, isqrt, moment_proofs, monomials, muldiv, scale_pow2, solve,
                      wrap128)
from .kernel import (COUNTER_MAX, MAX_RADIUS, METHOD_CODES, OFFSET_FRAC_BITS, OFFSET_LIMIT, STATUS, CalParams)

SPHERE, ELLIPSOID7, ELLIPSOID10 = 4, 7, 10
MODELS = {SPHERE: "sphere", ELLIPSOID7: "ellipsoid7", ELLIPSOID10: "ellipsoid10"}
MODEL_METHOD = {SPHERE: METHOD_CODES["sphere"], ELLIPSOID7: METHOD_CODES["ellipsoid"],
                ELLIPSOID10: METHOD_CODES["ellipsoid"]}
MOMENTS = monomials(3)                         # 35 sums x^p y^q z^r, p + q + r <= 4
MIN_SAMPLES = {SPHERE: 8, ELLIPSOID7: 12, ELLIPSOID10: 16}
# Direction axes of the coverage bins: the box axes x, y, z first (their min/max are the
# box of the re-centring), then the face diagonals and the body diagonals.
AXES = ((1, 0, 0), (0, 1, 0), (0, 0, 1),
        (1, 1, 0), (1, -1, 0), (1, 0, 1), (1, 0, -1), (0, 1, 1), (0, 1, -1),
        (1, 1, 1), (1, 1, -1), (1, -1, 1), (1, -1, -1))
DIRECTIONS = 2 * len(AXES)                     # bin 2j: +AXES[j], bin 2j + 1: -AXES[j]
COVERAGE_NUM, COVERAGE_DEN = 8, 10
MIN_DIRECTIONS = {SPHERE: 20, ELLIPSOID7: 24, ELLIPSOID10: 26}

COEF_Q, LIN_Q, CONST_Q = 24, 16, 8             # Q deviations; D, E, F, centre; G
DEV_LIMIT = (4 << COEF_Q, 4 << COEF_Q, 8 << COEF_Q, 8 << COEF_Q, 8 << COEF_Q)   # a, b, d, e, f
LIN_LIMIT = 1 << 40                            # |D|, |E|, |F| < 2^24 counts
G_LIMIT = 1 << 46                              # |G| < 2^38 counts^2
CENTRE_LIMIT = 1 << 32                         # |centre - box centre| < 2^16 counts
K_LIMIT = 1 << 48                              # k < 2^32 counts^2
DET_MIN_Q24 = 1 << 20                          # det Q >= 1/16
DET_MAX_Q48 = 1 << 50                          # det Q <= 4 (a positive definite Q of trace 3 has det <= 1)
NS_Q = 30
NS_ITERATIONS = 14
NS_LIMIT = 1 << 36                             # |Y|, |Z|, |T| entries (Q30) < 64: checked
SQRT2_Q30 = 1518500250                         # round(sqrt(2) 2^30)
SQRT2_Q15 = 46341                              # round(sqrt(2) 2^15)
FIT_ERROR_MAX = 65535                          # Q16, saturating (>= 100 %)
SPHERE_PLAUSIBLE = 6554                        # sphere fit error below 10 %: the data are near a sphere

_X2, _Y2, _Z2 = (2, 0, 0), (0, 2, 0), (0, 0, 2)
_DEVIATIONS = (((_X2, 1), (_Z2, -1)), ((_Y2, 1), (_Z2, -1)), (((1, 1, 0), 1),), (((1, 0, 1), 1),),
               (((0, 1, 1), 1),))
_LINEAR = ((((1, 0, 0), 1),), (((0, 1, 0), 1),), (((0, 0, 1), 1),), (((0, 0, 0), 1),))
TARGET = ((_X2, 1), (_Y2, 1), (_Z2, 1))
DEVIATIONS_OF = {SPHERE: 0, ELLIPSOID7: 2, ELLIPSOID10: 5}


def basis(model: int) -> tuple:
    """The Gram basis of a model: its deviations, x, y, z, 1, then the target r^2."""
    return _DEVIATIONS[:DEVIATIONS_OF[model]] + _LINEAR + (TARGET,)


def formats(model: int) -> tuple:
    return (COEF_Q,) * DEVIATIONS_OF[model] + (LIN_Q, LIN_Q, LIN_Q, CONST_Q)


@dataclass
class State3d:
    """Model of <prefix>_cal3d_t: the 35 moment sums (wrapped to 128 bits), the box and
    the min/max of d.p for the 10 diagonal axes (the box holds the first three)."""

    moments: list = field(default_factory=lambda: [0] * len(MOMENTS))
    lo: list = field(default_factory=lambda: [0] * len(AXES))
    hi: list = field(default_factory=lambda: [0] * len(AXES))
    count: int = 0
    rejected: int = 0


@dataclass
class Report3d:
    """Model of <prefix>_cal3d_report_t (what finish found, also on refusal)."""

    model: int = 0
    samples: int = 0
    covered: int = 0          # bit j: direction bin j reached
    directions: int = 0       # number of bins reached (0..26)
    fit_error: int = FIT_ERROR_MAX
    field: int = 0            # sqrt(k), raw counts


def projections(raw) -> list[int]:
    return [sum(d * int(v) for d, v in zip(axis, raw)) for axis in AXES]


def add_model(st: State3d, raw) -> str:
    """One lc_cal3d_add: every int16 sample is summed exactly (ERR_RANGE only when the
    counter is full)."""
    if st.count >= COUNTER_MAX:
        st.rejected = min(st.rejected + 1, COUNTER_MAX)
        return "ERR_RANGE"
    proj = projections(raw)
    if st.count == 0:
        st.lo, st.hi = proj[:], proj[:]
    x, y, z = (int(v) for v in raw)
    for i, (p, q, r) in enumerate(MOMENTS):
        st.moments[i] = wrap128(st.moments[i] + x**p * y**q * z**r)
    st.lo = [min(a, b) for a, b in zip(st.lo, proj)]
    st.hi = [max(a, b) for a, b in zip(st.hi, proj)]
    st.count += 1
    return "OK"


def accumulate3d(samples) -> State3d:
    st = State3d()
    for raw in samples:
        add_model(st, raw)
    return st


# --- finish ------------------------------------------------------------------------------

def _matmul(a, b, f: Flagged):
    """round(A B / 2^30) per entry (one rounding of the exact sum), checked to NS_LIMIT."""
    out = [[0] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(3):
            v = fx.round_shift(sum(a[i][k] * b[k][j] for k in range(3)), NS_Q)
            if abs(v) >= NS_LIMIT:
                f.ok = False
                v = 0
            out[i][j] = v
    return out


def newton_schulz(A, f: Flagged):
    """(Y, Z) after NS_ITERATIONS coupled Newton-Schulz steps on A (Q30)."""
    one = 1 << NS_Q
    Y = [row[:] for row in A]
    Z = [[one if i == j else 0 for j in range(3)] for i in range(3)]
    for _ in range(NS_ITERATIONS):
        P = _matmul(Z, Y, f)
        T = [[fx.round_shift((3 * one if i == j else 0) - P[i][j], 1) for j in range(3)] for i in range(3)]
        Y, Z = _matmul(Y, T, f), _matmul(T, Z, f)
    return Y, Z


def quadric(coef, model: int):
    """Q (Q24, 3 x 3), l = (D, E, F) (Q16), G (Q8) from the solved coefficients."""
    nd = DEVIATIONS_OF[model]
    dev = list(coef[:nd]) + [0] * (5 - nd)
    a, b, d, e, f_ = dev
    one = 1 << COEF_Q
    Q = [[one + a, d, e], [d, one + b, f_], [e, f_, one - a - b]]
    return Q, dev, list(coef[nd:nd + 3]), coef[nd + 3]


SHAPE_FAILURES = ("ERR_DEGENERATE", "ERR_NOT_ELLIPSE", "ERR_RANGE")


def finish_model(st: State3d, model: int, radius: int, trace: dict | None = None):
    """(status name, CalParams or None, Report3d) of lc_cal3d_finish, bit-exact. When an
    ellipsoid is refused for its shape (SHAPE_FAILURES), the sphere fit judges why: if the
    samples are close to a sphere (its fit error below SPHERE_PLAUSIBLE) but cover too
    few of its bins for the model asked for, the reason given is ERR_COVERAGE (the report
    holding the sphere's bins), since partial coverage is what leaves an ellipsoid
    undetermined; a genuinely elongated ellipsoid keeps its own status."""
    tr = trace if trace is not None else {}
    rep = Report3d(model=model, samples=st.count)
    if model not in MODELS or not 1 <= radius <= MAX_RADIUS:
        return "ERR_PARAMS", None, rep
    if st.count < MIN_SAMPLES[model]:
        return "ERR_TOO_FEW", None, rep
    status, params = _fit(st, model, radius, tr, rep)
    if status in SHAPE_FAILURES and model != SPHERE:
        sphere = Report3d(model=model, samples=st.count)
        if (_fit(st, SPHERE, radius, {}, sphere)[0] in ("OK", "ERR_COVERAGE")
                and sphere.fit_error < SPHERE_PLAUSIBLE and sphere.directions < MIN_DIRECTIONS[model]):
            rep.covered, rep.directions = sphere.covered, sphere.directions
            return "ERR_COVERAGE", None, rep
    return status, params, rep


def _fit(st: State3d, model: int, radius: int, tr: dict, rep: Report3d):
    """One model's fit (finish_model's steps after the argument checks)."""
    box = [box_centre(st.lo[j], st.hi[j]) for j in range(3)]
    status, coef, L, e = solve(st.moments, box, 3, basis(model), formats(model), tr)
    if status != "OK":
        return status, None
    P, dev, lin, G = quadric(coef, model)
    tr["coef"] = list(coef)
    if (any(abs(v) >= lim for v, lim in zip(dev, DEV_LIMIT)) or any(abs(v) >= LIN_LIMIT for v in lin)
            or abs(G) >= G_LIMIT):
        return "ERR_RANGE", None
    # Q = [[p00, p01/2, p02/2], ...] in Q24: the off-diagonal coefficients are 2 Q_ij.
    q00, q11, q22 = P[0][0], P[1][1], P[2][2]
    h01, h02, h12 = P[0][1], P[0][2], P[1][2]                  # 2 Q_ij, Q24
    m2 = q00 * q11 - fx.round_shift(h01 * h01, 2)              # Q48: q00 q11 - q01^2
    adj = [[q11 * q22 - fx.round_shift(h12 * h12, 2), fx.round_shift(h02 * h12, 2) - fx.round_shift(h01 * q22, 1),
            fx.round_shift(h01 * h12, 2) - fx.round_shift(h02 * q11, 1)],
           [0, q00 * q22 - fx.round_shift(h02 * h02, 2), fx.round_shift(h01 * h02, 2) - fx.round_shift(h12 * q00, 1)],
           [0, 0, m2]]                                        # adj(Q) (symmetric), Q48
    adj[1][0], adj[2][0], adj[2][1] = adj[0][1], adj[0][2], adj[1][2]
    f = Flagged()
    det = f.add(f.add(f.md(q00, adj[0][0], 1 << 24), f.md(h01, adj[0][1], 1 << 25)),
                f.md(h02, adj[0][2], 1 << 25))                 # Q48
    tr["det_q48"] = det
    if q00 <= 0 or m2 <= 0 or det <= 0:
        return "ERR_NOT_ELLIPSE", None
    if not f.ok or det < DET_MIN_Q24 << 24 or det > DET_MAX_Q48:
        return "ERR_RANGE", None
    centre = [-f.add(f.add(f.md(adj[i][0], lin[0], 2 * det), f.md(adj[i][1], lin[1], 2 * det)),
                     f.md(adj[i][2], lin[2], 2 * det)) for i in range(3)]    # Q16, about the box centre
    if not f.ok or any(abs(c) >= CENTRE_LIMIT for c in centre):
        return "ERR_RANGE", None
    k = f.add(f.add(f.add(-f.md(centre[0], lin[0], 1 << 17), -f.md(centre[1], lin[1], 1 << 17)),
                    -f.md(centre[2], lin[2], 1 << 17)), -(G << 8))           # Q16 counts^2
    tr["centre_q16"], tr["k_q16"] = centre, k
    if k <= 0:
        return "ERR_NOT_ELLIPSE", None
    if not f.ok or k >= K_LIMIT:
        return "ERR_RANGE", None
    sqrt_k = isqrt(k << 16)                                    # Q16 counts
    rep.field = min((isqrt(k) + 128) >> 8, 65535)
    rep.fit_error = fit_error_model(L[-1][-1], e[-1], st.count, k)
    # Newton-Schulz on A = Q / 2 in Q30: diagonal q 2^5, off-diagonal (2 Q_ij) 2^4.
    A = [[P[i][j] << (5 if i == j else 4) for j in range(3)] for i in range(3)]
    Y, Z = newton_schulz(A, f)
    tr["Y"], tr["Z"] = Y, Z
    if not f.ok:
        return "ERR_RANGE", None
    gains = []
    for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
        s_ij = f.md(Y[i][j], SQRT2_Q30, 1 << NS_Q)             # sqrtm(Q), Q30
        gains.append(f.md(radius * s_ij, 1 << 10, sqrt_k))     # radius sqrtm(Q) / sqrt(k), Q24
    tr["gains_q24"] = gains
    shift, q = gain_shift(gains)
    offset = [box[i] * 256 + fx.round_shift(centre[i], LIN_Q - OFFSET_FRAC_BITS) for i in range(3)]
    if not f.ok or shift is None or any(abs(o) > OFFSET_LIMIT for o in offset):
        return "ERR_RANGE", None
    rep.covered = coverage_model(st, box, centre, Z, sqrt_k, f)
    rep.directions = bin(rep.covered).count("1")
    if rep.directions < MIN_DIRECTIONS[model]:
        return "ERR_COVERAGE", None
    m00, m01, m02, m11, m12, m22 = q
    return "OK", CalParams(shift=shift, method=MODEL_METHOD[model], offset=tuple(offset),
                           matrix=(m00, m01, m02, m01, m11, m12, m02, m12, m22))


def fit_error_model(pivot: int, e_last: int, count: int, k: int) -> int:
    """sqrt(SSR / N) / (2 k) in Q16 (saturating). The equilibrated Gram matrix holds
    K_ab 2^-(e_a + e_b) and its factor is Q30, so SSR = pivot^2 2^(2 e_last - 30)."""
    root_ssr = scale_pow2(pivot, e_last - 7)                   # sqrt(SSR), Q8 counts^2
    if root_ssr is None:
        return FIT_ERROR_MAX
    rms = muldiv(root_ssr, 1 << 16, isqrt(count << 32))        # sqrt(SSR / N), Q8
    err = None if rms is None else muldiv(rms, 1 << 23, k)
    return FIT_ERROR_MAX if err is None or err > FIT_ERROR_MAX else err


def coverage_model(st: State3d, box, centre, Z, sqrt_k: int, f: Flagged) -> int:
    """Bitmap of the covered direction bins (see the module doc)."""
    covered = 0
    for j, d in enumerate(AXES):
        dc = sum(di * c for di, c in zip(d, centre))            # d.c about the box centre, Q16
        db = sum(di * b for di, b in zip(d, box))
        w = [fx.round_shift(sum(Z[i][m] * d[m] for m in range(3)), 15) for i in range(3)]   # Z d, Q15
        norm = isqrt(sum(v * v for v in w))
        extent = f.md(sqrt_k, norm, SQRT2_Q15)                  # sqrt(k) |Z d| / sqrt 2, Q16
        reach_plus = (st.hi[j] - db) * 65536 - dc
        reach_minus = (db - st.lo[j]) * 65536 + dc
        if COVERAGE_DEN * reach_plus >= COVERAGE_NUM * extent:
            covered |= 1 << (2 * j)
        if COVERAGE_DEN * reach_minus >= COVERAGE_NUM * extent:
            covered |= 1 << (2 * j + 1)
    return covered


# --- what the emitter needs ------------------------------------------------------------

@dataclass(frozen=True)
class Calibration3dDesign:
    """Constants and proven bounds of the generated 3-D calibration kernel."""

    models: tuple = tuple(MODELS.items())
    min_samples: tuple = tuple(MIN_SAMPLES.items())
    min_directions: tuple = tuple(MIN_DIRECTIONS.items())
    axes: tuple = AXES
    moments: tuple = MOMENTS
    coverage_num: int = COVERAGE_NUM
    coverage_den: int = COVERAGE_DEN
    ns_iterations: int = NS_ITERATIONS
    max_radius: int = MAX_RADIUS
    status_codes: tuple = tuple(STATUS.items())

    def proofs(self) -> dict:
        return {
            **moment_proofs(),
            "quadric": "|a|, |b| < 4, |d|, |e|, |f| < 8 (Q24, else ERR_RANGE): entries of Q below 2^27, cofactors "
                       "below 2^54 (Q48), det via muldiv; centre |c| < 2^16 counts and k < 2^32 counts^2 checked",
            "newton_schulz": "entries of Y, Z, T checked below 64 (Q30: 2^36): products below 2^72 in 128 bits, "
                             "each entry one rounding shift of the exact sum",
            "coverage": "d.p of int16 samples within 3 * 2^15 (int32); Z d in Q15 below 2^22, |Z d|^2 < 2^46",
        }


def design_calibration3d_kernel() -> Calibration3dDesign:
    d = Calibration3dDesign()
    d.proofs()
    return d
