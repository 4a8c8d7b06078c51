"""Integer arithmetic of the on-device calibration fits, shared by the 2-D (kernel.py) and
3-D (kernel3d.py) fits: bit-exact Python models of `<prefix>_cal_num.c`.

Moment sums. A fit state sums the monomials x^p y^q z^r (p + q + r <= 4) of the raw int16
samples (no reference sample: |x| <= 2^15, so every 4th-order term is <= 2^60 and fits an
int64) into 128-bit two's-complement words (`<prefix>_cal_wide_t`: two uint64, added modulo
2^128). With at most 2^32 - 1 samples every sum is below 2^92: exact, whatever the sensor
range. The models keep them as Python integers wrapped to the signed 128-bit range, so they
follow the C bit for bit even on corrupted states.

finish, the part every fit shares (see `solve`):

1. re-centre the sums exactly on an integer centre c (the bounding-box centre, so
   |x - c| <= 2^15): the binomial shift, axis by axis, evaluated modulo 2^128 (every
   coefficient C(p, i) (-c)^(p - i) <= 6 * 2^60 fits an int64; the exact results are
   < 2^92, so the wrap-around of the intermediates cancels);
2. the Gram matrix K_ab = sum phi_a phi_b of the basis functions (integer combinations of
   monomials of degree <= 2, the target last), exact modulo 2^128 (< 9 * 2^92 for real sums);
3. equilibrate by powers of two: e_a = floor((bitlen(K_aa) - 29) / 2), K^_ab = round(K_ab
   2^-(e_a + e_b)), so the diagonal lies in [2^28, 2^30] (Q30: [1/4, 1]) and |K^_ab| <=
   2^30 (Cauchy-Schwarz; checked: ERR_DEGENERATE);
4. Cholesky in Q30 with every sum checked (operands < 2^62); a pivot of the unknowns below
   2^-10 is ERR_DEGENERATE (ill-conditioned); the last pivot is the scaled residual;
5. back substitution for the unknowns y (Q26, |y| < 16, else ERR_DEGENERATE), every sum
   checked;
6. each coefficient in its own fixed-point format: c_a = y_a 2^(e_last - e_a + f_a - 26)
   (ERR_RANGE when it does not fit 62 bits).

Besides: muldiv (round(a b / c) through a 128-bit product and a 128 / 64-bit long
division), an integer square root, the choice of the matrix shift, and the checked sums.
"""
from __future__ import annotations

import math

from .. import fixedpoint as fx

INT64_MAX = 2**63 - 1
WIDE_MASK = (1 << 128) - 1
SUM_OPERAND_LIMIT = 1 << 62        # checked sums: |operands| < 2^62, so the sum fits int64
GRAM_Q = 30
GRAM_LIMIT = 1 << 30               # |equilibrated Gram entry| (Cauchy-Schwarz)
CHOL_LIMIT = (1 << 30) + (1 << 27) # |Cholesky entry| (exact: <= 2^30)
PIVOT_MIN_BITS = 20                # Cholesky pivots below 2^-10 (Q30: 2^20) = ill-conditioned
PIVOT_MIN = 1 << (2 * PIVOT_MIN_BITS)
Y_Q = 26                           # back-substituted scaled unknowns, |y| < 16
Y_LIMIT = 1 << 30
MAX_TERMS = 4                      # monomials of degree <= 4 per axis in a moment sum
MAX_SHIFT = 15


class ModelError(ArithmeticError):
    """An integer model left the range its proof allows (a bug, not a data problem)."""


def check64(v: int, what: str) -> int:
    if not -(2**63) <= v <= INT64_MAX:
        raise ModelError(f"{what} = {v} overflows int64")
    return v


def wrap64(v: int) -> int:
    return (v + 2**63) % 2**64 - 2**63


def wrap128(v: int) -> int:
    """v modulo 2^128 as a signed 128-bit value (what a <prefix>_cal_wide_t holds)."""
    v &= WIDE_MASK
    return v - (1 << 128) if v >> 127 else v


def muldiv(a: int, b: int, c: int) -> int | None:
    """round(a b / c), halves away from zero, exact; None if c <= 0 or |result| >= 2^63
    (the C's 128-bit product / 64-bit long division reports that as a failure)."""
    if c <= 0:
        return None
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


def tdiv(a: int, b: int) -> int:
    """a / b truncated toward zero, as C's integer division."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


def box_centre(lo: int, hi: int) -> int:
    """lo + (hi - lo) / 2 in C (for a real box, hi >= lo: the floor of the midpoint)."""
    return lo + tdiv(hi - lo, 2)


def checked_add(a: int, b: int) -> int | None:
    """a + b when |a|, |b| < 2^62 (the C's checked sum), else None."""
    if abs(a) >= SUM_OPERAND_LIMIT or abs(b) >= SUM_OPERAND_LIMIT:
        return None
    return a + b


class Flagged:
    """The C's pattern of an overflow flag accumulated over a chain of checked steps:
    a failed step yields 0 and clears `ok`."""

    def __init__(self):
        self.ok = True

    def md(self, a: int, b: int, c: int) -> int:
        r = muldiv(a, b, c)
        if r is None:
            self.ok = False
            return 0
        return r

    def add(self, a: int, b: int) -> int:
        r = checked_add(a, b)
        if r is None:
            self.ok = False
            return 0
        return r


def gain_shift(gains_q24, count: int | None = None):
    """Smallest shift with every round_shift(g, 9 + shift) in int16, and the entries
    (the C's quantise: gains in Q24 -> matrix entries in Q(15 - shift))."""
    gains = list(gains_q24)[:count]
    for shift in range(MAX_SHIFT + 1):
        q = [fx.round_shift(g, 9 + shift) for g in gains]
        if all(-32768 <= v <= 32767 for v in q):
            return shift, q
    return None, None


# --- moments -------------------------------------------------------------------------------

def monomials(nvar: int, degree: int = 4) -> tuple[tuple[int, int, int], ...]:
    """Exponents (p, q, r) of the monomials of degree <= `degree` in nvar (2 or 3)
    variables, in the order of the C's moment arrays: by degree, then p descending, then q
    descending (2-D: r = 0)."""
    out = []
    for d in range(degree + 1):
        for p in range(d, -1, -1):
            for q in range(d - p, -1, -1):
                r = d - p - q
                if nvar == 2 and r:
                    continue
                out.append((p, q, r))
    return tuple(out)


def accumulate(moments: list, raw, nvar: int) -> None:
    """Add one sample's monomials to the wrapped 128-bit sums (as the C's add)."""
    x, y = int(raw[0]), int(raw[1])
    z = int(raw[2]) if nvar == 3 else 0
    for i, (p, q, r) in enumerate(monomials(nvar)):
        moments[i] = wrap128(moments[i] + x**p * y**q * z**r)


def recentre(moments, centre, nvar: int) -> dict:
    """Sums about the integer centre, {(p, q, r): value}, modulo 2^128 (signed), as the C's
    axis-by-axis binomial shift."""
    order = monomials(nvar)
    s = {m: moments[i] for i, m in enumerate(order)}
    for axis in range(nvar):
        c = int(centre[axis])
        shifted = {}
        for m in order:
            total = 0
            for i in range(m[axis] + 1):
                src = list(m)
                src[axis] = i
                total += math.comb(m[axis], i) * (-c) ** (m[axis] - i) * s[tuple(src)]
            shifted[m] = wrap128(total)
        s = shifted
    return s


def gram(centred: dict, basis) -> list[list[int]]:
    """K_ab = sum over the terms of phi_a and phi_b of coef coef T[m + m'], modulo 2^128.
    A basis function is a tuple of ((p, q, r), coefficient)."""
    K = []
    for fa in basis:
        row = []
        for fb in basis:
            total = 0
            for ma, ca in fa:
                for mb, cb in fb:
                    total += ca * cb * centred[(ma[0] + mb[0], ma[1] + mb[1], ma[2] + mb[2])]
            row.append(wrap128(total))
        K.append(row)
    return K


def wide_scale(v: int, e: int, limit: int = GRAM_LIMIT) -> int | None:
    """round(v 2^-e) of a signed 128-bit value (round half up, the addition of the half
    modulo 2^128 as in the C), None when the result's magnitude exceeds limit (0..2^63 - 1;
    the Gram matrix's: 2^30). A left shift (e <= 0) is exact only for |v| <= 2^31 and
    e > -32; beyond that any v but 0 is refused."""
    if e >= 128:
        return None
    if e > 0:
        r = wrap128(v + (1 << (e - 1))) >> e
    elif v == 0:
        r = 0
    elif -e >= 32 or abs(v) > (1 << 31):
        return None
    else:
        r = v << -e
    return r if abs(r) <= limit else None


def equilibrate(K):
    """(exponents, K^) or None (ERR_DEGENERATE): a diagonal entry <= 0 or an entry beyond 2^30."""
    size = len(K)
    if any(K[a][a] <= 0 for a in range(size)):
        return None
    e = [(int(K[a][a]).bit_length() - 29) // 2 for a in range(size)]
    Kh = [[wide_scale(K[a][b], e[a] + e[b]) for b in range(size)] for a in range(size)]
    if any(g is None for row in Kh for g in row):
        return None
    return e, Kh


def cholesky(Kh, trace: dict | None = None):
    """Lower Cholesky factor (Q30) of the equilibrated Gram matrix, or None (ERR_DEGENERATE):
    a pivot of the unknowns below PIVOT_MIN, an entry beyond CHOL_LIMIT or a checked sum
    out of range."""
    size = len(Kh)
    one = 1 << GRAM_Q
    L = [[0] * size for _ in range(size)]
    pivots = []
    if trace is not None:
        trace["pivots"] = pivots
    for j in range(size):
        acc = Kh[j][j] * one
        for k in range(j):
            acc = checked_add(acc, -(L[j][k] * L[j][k]))
            if acc is None:
                return None
        if j < size - 1 and acc < PIVOT_MIN:
            return None
        L[j][j] = isqrt(acc)
        if L[j][j] > CHOL_LIMIT:
            return None
        pivots.append(L[j][j])
        if j == size - 1:
            break
        for i in range(j + 1, size):
            num = Kh[i][j] * one
            for k in range(j):
                num = checked_add(num, -(L[i][k] * L[j][k]))
                if num is None:
                    return None
            L[i][j] = muldiv(num, 1, L[j][j])
            if L[i][j] is None or abs(L[i][j]) > CHOL_LIMIT:
                return None
    return L


def back_substitute(L):
    """The unknowns y (Q26) of L' y = -l (l the last row of L), or None (ERR_DEGENERATE)."""
    size = len(L)
    last = size - 1
    y = [0] * last
    for i in range(last - 1, -1, -1):
        num = L[last][i] << Y_Q
        for j in range(i + 1, last):
            num = checked_add(num, L[j][i] * y[j])
            if num is None:
                return None
        yi = muldiv(-num, 1, L[i][i])
        if yi is None or abs(yi) >= Y_LIMIT:
            return None
        y[i] = yi
    return y


def coefficients(y, e, formats):
    """c_a = y_a 2^(e_last - e_a + f_a - Y_Q) in the format Q(f_a), or None (ERR_RANGE)."""
    last = len(e) - 1
    out = []
    for a, f in enumerate(formats):
        c = scale_pow2(y[a], e[last] - e[a] + f - Y_Q)
        if c is None:
            return None
        out.append(c)
    return out


def solve(moments, centre, nvar: int, basis, formats, trace: dict | None = None):
    """Steps 1-6 of the module doc: (status name, coefficients, L, exponents)."""
    tr = trace if trace is not None else {}
    if any(abs(int(c)) > 32768 for c in centre[:nvar]):    # not from int16 samples
        return "ERR_RANGE", None, None, None
    centred = recentre(moments, centre, nvar)
    eq = equilibrate(gram(centred, basis))
    if eq is None:
        return "ERR_DEGENERATE", None, None, None
    e, Kh = eq
    tr["e"], tr["K_hat"] = list(e), [row[:] for row in Kh]
    L = cholesky(Kh, tr)
    if L is None:
        return "ERR_DEGENERATE", None, None, e
    y = back_substitute(L)
    if y is None:
        return "ERR_DEGENERATE", None, L, e
    tr["y"] = list(y)
    coef = coefficients(y, e, formats)
    if coef is None:
        return "ERR_RANGE", None, L, e
    return "OK", coef, L, e


def moment_proofs(max_samples: int = 2**32 - 1) -> dict:
    """The range arguments of the shared steps (manifest text), checked numerically."""
    term = 2**60                                   # |x^p y^q z^r| <= (2^15)^4, p + q + r = 4
    total = max_samples * term
    gram_terms = 9                                 # (x^2 + y^2 + z^2)^2: nine moments
    assert total * gram_terms < 2**127 and 6 * 2**60 < 2**63
    assert 2**60 + (CHOL_LIMIT**2) < 2 * SUM_OPERAND_LIMIT
    return {
        "moment_sums": f"|x^p y^q z^r| <= 2^60 (|x| <= 2^15); {max_samples} samples: |sum| < 2^92 in a 128-bit "
                       "word, added modulo 2^128 (exact)",
        "recentred_moments": "about the integer box centre: |x - c| <= 2^15, the same bound; the binomial shift "
                             "(coefficients C(p, i) (-c)^(p - i) <= 6 * 2^60, int64) is evaluated modulo 2^128 "
                             "and is exact",
        "gram": "sums of at most 9 moments (coefficients +-1): < 9 * 2^92 < 2^127, modulo 2^128",
        "gram_scaling": "equilibrated by 2^-(e_a + e_b): diagonal in [2^28, 2^30], off-diagonal "
                        "|K_ab| <= sqrt(K_aa K_bb) <= 2^30 (Cauchy-Schwarz); checked (ERR_DEGENERATE)",
        "cholesky": "Q30: |L_ij| <= sqrt(K_ii) <= 2^30, checked against 2^30 + 2^27; every product < 2^61 and "
                    "every running sum checked (operands < 2^62, else ERR_DEGENERATE)",
        "back_substitution": "y in Q26 with |y| < 16 (else ERR_DEGENERATE): each product |L y| < 1.13 * 2^60, "
                             "running sums checked (operands < 2^62)",
    }
