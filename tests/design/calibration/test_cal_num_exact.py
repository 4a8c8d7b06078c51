"""<prefix>_cal_num.c, every public function bit for bit against the integer model
(design/calibration/intmath.py; the header's contract where the model has no function:
the 128-bit words, the checked sums' flag, the parameter store).

The fits reach these functions only with well-scaled data, so most of their edges (carries
between the 64-bit halves, quotients at 2^63, shifts at 62, a flag already cleared,
a square root one below a square) are never decided there. Here each function of the
library under test (built from its sources alone into a shared object, loaded through
ctypes) is called directly: on the edges of each documented range and +-1, the values
where each comparison of the C decides, thousands of structured draws (powers of two +-2,
all-ones halves, random bit lengths) and Hypothesis over the whole range. The static
helpers (the 128-bit product, the long division, the re-centring, the Gram matrix,
Cholesky, back substitution) are reached through muldiv, product and solve; solve is fed
moment sums of real sample sets (ellipses, ellipsoids, tiny and full-scale ones), bases of
every monomial of degree <= 2 (so every re-centred sum reaches the Gram matrix), random
bases and formats, arbitrary sums (its refusals) and Gram matrices built to meet its
Cholesky, pivot and unknowns' limits exactly, comparing status, every coefficient, the pivot
and the exponent. The shared object is built with UBSan (no recovery) and solve's sums end
at an inaccessible page, so a changed line whose only effect is undefined behaviour the
host hides (an index past an array, a shift by 64) or a read past the sums fails too."""
from __future__ import annotations

import ctypes
import itertools
import math
import mmap
import random

import pytest
from hypothesis import given
from hypothesis import strategies as st

from compassgen.design import fixedpoint as fx
from compassgen.design.calibration import intmath, kernel3d
from compassgen.design.calibration.kernel import ELLIPSE_BASIS_TERMS, ELLIPSE_FORMATS, CalParams
from compassgen.verify.harness import compile_shared, manifest
from tests.helpers import ctools

pytestmark = pytest.mark.kernel("calibration")

M64 = (1 << 64) - 1
I64_MIN, I64_MAX = -(1 << 63), (1 << 63) - 1
I128_MIN, I128_MAX = -(1 << 127), (1 << 127) - 1
STATUS = {"OK": 0, "ERR_RANGE": 5, "ERR_DEGENERATE": 6}
CANARY = 0x5A5A
MODELS_3D = (kernel3d.SPHERE, kernel3d.ELLIPSOID7, kernel3d.ELLIPSOID10)


def around(*centres) -> list[int]:
    return sorted({c + d for c in centres for d in (-1, 0, 1)})


def within(values, lo, hi) -> list[int]:
    return sorted({v for v in values if lo <= v <= hi})


INT64_EDGES = within(around(0, 2, 1 << 30, 1 << 31, 1 << 32, 0xFFFFFFFF, 1 << 61, 1 << 62, 1 << 63,
                            -(1 << 30), -(1 << 31), -(1 << 32), -(1 << 61), -(1 << 62), -(1 << 63)),
                     I64_MIN, I64_MAX)
WIDE_EDGES = within(around(0, 1 << 32, 1 << 63, 1 << 64, M64, 1 << 92, 1 << 126, 1 << 127,
                           -(1 << 63), -(1 << 64), -M64, -(1 << 92), -(1 << 127))
                    + [v << 64 | lo for v in (1, -1, 7) for lo in (0, M64, 1 << 63)], I128_MIN, I128_MAX)
PATTERNS = (0xFFFFFFFF, 0xFFFFFFFF00000000, 0x80000000, 0x8000000080000000, 0x7FFFFFFF7FFFFFFF,
            0xFFFFFFFFFFFFFFFF, 0x0000000100000000, 0x00000000FFFFFFFE)


def draw_bits(rng: random.Random, bits: int) -> int:
    """A magnitude below 2^bits: a random bit length, a power of two +-2, an all-ones pattern
    with low bits flipped, or uniform."""
    kind = rng.randrange(4)
    if kind == 0:
        v = rng.getrandbits(rng.randrange(1, bits + 1))
    elif kind == 1:
        v = (1 << rng.randrange(bits)) + rng.randrange(-2, 3)
    elif kind == 2:
        v = (rng.choice(PATTERNS) << rng.randrange(0, max(1, bits - 63))) ^ rng.getrandbits(rng.randrange(0, 9))
    else:
        v = rng.getrandbits(bits)
    return v if rng.random() < 0.5 else -v


def draw64(rng: random.Random) -> int:
    return intmath.wrap64(draw_bits(rng, 64))


def draw128(rng: random.Random) -> int:
    return intmath.wrap128(draw_bits(rng, 128))


# --- the library under test's lc_cal_num.c, loaded ----------------------------------------

class Wide(ctypes.Structure):
    _fields_ = [("lo", ctypes.c_uint64), ("hi", ctypes.c_uint64)]


class Basis(ctypes.Structure):
    _fields_ = [("terms", ctypes.c_uint8), ("exponent", (ctypes.c_uint8 * 3) * 3), ("sign", ctypes.c_int8 * 3),
                ("format", ctypes.c_uint8)]


class Params(ctypes.Structure):
    _fields_ = [("version", ctypes.c_uint16), ("shift", ctypes.c_uint8), ("method", ctypes.c_uint8),
                ("offset", ctypes.c_int32 * 3), ("matrix", ctypes.c_int16 * 9), ("reserved", ctypes.c_uint16),
                ("checksum", ctypes.c_uint32)]


def wide(v: int) -> Wide:
    return Wide(v & M64, (v >> 64) & M64)


def value(w: Wide) -> int:
    return intmath.wrap128(w.hi << 64 | w.lo)


I64, U64, I32, U32, U8 = ctypes.c_int64, ctypes.c_uint64, ctypes.c_int32, ctypes.c_uint32, ctypes.c_uint8
P = ctypes.POINTER
SIGNATURES = {
    "accumulate": (None, [P(Wide), I64]),
    "product": (None, [I64, I64, P(Wide)]),
    "wide_add": (None, [P(Wide), P(Wide)]),
    "wide_scale": (U8, [P(Wide), I32, I64, P(I64)]),
    "muldiv": (U8, [I64, I64, I64, P(I64)]),
    "md": (I64, [I64, I64, I64, P(U8)]),
    "add": (I64, [I64, I64, P(U8)]),
    "scale": (U8, [I64, I32, P(I64)]),
    "isqrt": (U64, [U64]),
    "sqrt": (I64, [I64]),
    "quantise": (U8, [P(I64), U32, P(U8), P(ctypes.c_int16)]),
    "store": (None, [P(Params), U8, U8, P(I32), P(ctypes.c_int16)]),
    "solve": (U8, [P(Wide), U32, P(I64), P(Basis), U32, P(I64), P(I64), P(I32)]),
}


# Undefined behaviour (an index past an array, a shift by 64 or more, a signed overflow) ends
# the process: a changed line that is harmless only because the host hides it fails here.
UBSAN = ["-fsanitize=undefined", "-fno-sanitize-recover=all"]


class CalNum:
    """The public functions of <prefix>_cal_num.c, each as `self.<name>`."""

    def __init__(self, library_dir, prefix: str, build_dir):
        src = library_dir / "src"
        lib = compile_shared("cal_num", src / f"{prefix}_cal_num.c", UBSAN, [src / f"{prefix}_cal.c"], library_dir,
                             build_dir, ctools.require_tool("gcc"))
        for name, (restype, argtypes) in SIGNATURES.items():
            function = getattr(lib, f"{prefix}_cal_num_{name}")
            function.restype, function.argtypes = restype, argtypes
            setattr(self, name, function)


@pytest.fixture(scope="module")
def num(library_dir, tmp_path_factory) -> CalNum:
    return CalNum(library_dir, manifest(library_dir)["prefix"], tmp_path_factory.mktemp("cal_num"))


# --- 128-bit words -------------------------------------------------------------------------

def check_accumulate(num, s: int, term: int):
    w = wide(s)
    num.accumulate(ctypes.byref(w), term)
    assert value(w) == intmath.wrap128(s + term), (s, term)


def check_product(num, a: int, b: int):
    w = wide(0x1234)
    num.product(a, b, ctypes.byref(w))
    assert value(w) == a * b, (a, b)


def check_wide_add(num, s: int, t: int):
    w, term = wide(s), wide(t)
    num.wide_add(ctypes.byref(w), ctypes.byref(term))
    assert (value(w), value(term)) == (intmath.wrap128(s + t), t), (s, t)


def test_wide_words_on_their_edges(num):
    rng = random.Random(1)
    for s in WIDE_EDGES:
        for t in INT64_EDGES:
            check_accumulate(num, s, t)
        for t in WIDE_EDGES:
            check_wide_add(num, s, t)
    for a in INT64_EDGES:
        for b in INT64_EDGES:
            check_product(num, a, b)
    for _ in range(3000):
        check_accumulate(num, draw128(rng), draw64(rng))
        check_wide_add(num, draw128(rng), draw128(rng))
        check_product(num, draw64(rng), draw64(rng))


@given(st.integers(I128_MIN, I128_MAX), st.integers(I128_MIN, I128_MAX), st.integers(I64_MIN, I64_MAX),
       st.integers(I64_MIN, I64_MAX))
def test_wide_words_over_the_whole_range(num, s, t, a, b):
    check_accumulate(num, s, a)
    check_wide_add(num, s, t)
    check_product(num, a, b)


def check_wide_scale(num, v: int, e: int, limit: int):
    w, out = wide(v), I64(77)
    ok = num.wide_scale(ctypes.byref(w), e, limit, ctypes.byref(out))
    want = intmath.wide_scale(v, e, limit)
    assert (ok, out.value) == ((0, 0) if want is None else (1, want)), (v, e, limit)
    assert value(w) == v


WIDE_SCALE_LIMITS = (0, 1, 2, (1 << 30) - 1, 1 << 30, (1 << 30) + 1, 1 << 62, I64_MAX - 1, I64_MAX)
# e: every shift of the 128-bit word (both halves, 64 itself), the refused ones beyond 127,
# the left shifts to -31 and the refused -32, and int32's ends
WIDE_SCALE_E = sorted(set(range(-40, 132)) | {-(1 << 31), -(1 << 31) + 1, (1 << 31) - 1})
# the left shift's value limits +-2^31 and +-1, and values whose high word is not the sign
LEFT_VALUES = around(0, 1 << 31, -(1 << 31), 1 << 63, -(1 << 63), 1 << 64, -(1 << 64))


def test_wide_scale_on_its_edges(num):
    """Every shift from -40 to 131 with values on the refusal edges of both branches; for
    each right shift, the values whose rounded quotient is exactly each limit and +-1 (the
    half added below the limit: v = (limit +- 1) 2^e and one below/above the rounding tie)."""
    for e in WIDE_SCALE_E:
        for v in LEFT_VALUES + WIDE_EDGES:
            for limit in WIDE_SCALE_LIMITS:
                check_wide_scale(num, v, e, limit)
        if 0 < e < 128:
            for limit in WIDE_SCALE_LIMITS:
                for r in (limit - 1, limit, limit + 1, -limit - 1, -limit, -limit + 1):
                    for tie in ((r << e) - (1 << (e - 1)) - 1, (r << e) - (1 << (e - 1)), r << e,
                                (r << e) + (1 << (e - 1)) - 1, (r << e) + (1 << (e - 1))):
                        if I128_MIN <= tie <= I128_MAX:
                            check_wide_scale(num, tie, e, limit)


def test_wide_scale_draws(num):
    rng = random.Random(2)
    for _ in range(6000):
        e = rng.choice((rng.randrange(-40, 132), rng.randrange(-3, 4), 64 + rng.randrange(-3, 4)))
        limit = rng.choice((rng.choice(WIDE_SCALE_LIMITS), rng.randrange(I64_MAX)))
        check_wide_scale(num, draw128(rng), e, limit)


@given(st.integers(I128_MIN, I128_MAX), st.integers(-40, 131) | st.integers(-(1 << 31), (1 << 31) - 1),
       st.integers(0, I64_MAX))
def test_wide_scale_over_the_whole_range(num, v, e, limit):
    check_wide_scale(num, v, e, limit)
    check_wide_scale(num, v >> 64, e, limit)


# --- 64-bit helpers -------------------------------------------------------------------------

def check_muldiv(num, a: int, b: int, c: int):
    assert all(I64_MIN <= v <= I64_MAX for v in (a, b, c))
    out = I64(77)
    ok = num.muldiv(a, b, c, ctypes.byref(out))
    want = intmath.muldiv(a, b, c)
    assert (ok, out.value) == ((0, 0) if want is None else (1, want)), (a, b, c)
    for flag in (0, 1, 9):
        f = U8(flag)
        r = num.md(a, b, c, ctypes.byref(f))
        assert (r, f.value) == ((0, 0) if want is None else (want, flag)), (a, b, c, flag)


DIVISORS = within(around(1, 2, 3, 1 << 31, 1 << 32, 1 << 33, 0xFFFFFFFF, 1 << 62, 1 << 63, 0x8000000080000000,
                         0xFFFFFFFF00000000, 0x800000007FFFFFFF, 0x7FFFFFFF80000000, 0xFFFFFFFE00000001)
                  + [0, -1, -2, I64_MIN], I64_MIN, I64_MAX)


def test_muldiv_on_its_edges(num):
    """Operands on every edge, divisors at every digit boundary (normalisation shifts 0..63,
    top digits 2^31 and 2^32 - 1, nonpositive ones refused), and products at each quotient
    edge: q c + c/2 (the rounding tie) - 1, +0, q c + c - 1 for q = 2^63 - 1 (the largest
    result), 2^63 (refused), 2^64 - 1 (the high word's limit) and each 32-bit digit edge."""
    for a in INT64_EDGES:
        for b in INT64_EDGES:
            for c in (1, 3, 1 << 31, 0xFFFFFFFF, 1 << 32, I64_MAX, 1 << 62, 0, -1, I64_MIN):
                check_muldiv(num, a, b, c)
    for c in DIVISORS:
        if c <= 0:
            continue
        for q in around(0, 1 << 32, 0xFFFFFFFF << 32, 1 << 63, 1 << 64, 0xFFFFFFFF):
            for n in (q * c + c // 2 - 1, q * c + c // 2, q * c + c - 1, q * c):
                for a in (I64_MAX, I64_MIN, 1 << 62, 0xFFFFFFFF, 1 << 32):
                    b, rest = divmod(n, abs(a))          # a b + rest = n: draw both a b and a b + |a|
                    for bb in (b, b + 1, -b, -b - 1):
                        if I64_MIN <= bb <= I64_MAX:
                            check_muldiv(num, a, bb, c)
                if 0 <= n <= I64_MAX:
                    check_muldiv(num, n, 1, c)
                    check_muldiv(num, -n, 1, c)


def test_muldiv_draws(num):
    rng = random.Random(3)
    for _ in range(20000):
        a, b = draw64(rng), draw64(rng)
        c = rng.choice((draw64(rng), abs(draw64(rng)) & I64_MAX, (abs(draw64(rng)) & I64_MAX) >> rng.randrange(64)))
        check_muldiv(num, a, b, c)
        # a quotient near a digit or at the limit: c and q drawn, the product split
        c = max(1, abs(draw64(rng)) & I64_MAX)
        q = rng.choice((rng.getrandbits(64), rng.getrandbits(32) << 32, rng.getrandbits(32), (1 << 63) - 1))
        n = q * c + rng.randrange(0, c)
        b, _ = divmod(n, I64_MAX)
        if b <= I64_MAX:
            check_muldiv(num, I64_MAX, b, c)


@given(st.integers(I64_MIN, I64_MAX), st.integers(I64_MIN, I64_MAX), st.integers(I64_MIN, I64_MAX))
def test_muldiv_over_the_whole_range(num, a, b, c):
    check_muldiv(num, a, b, c)
    check_muldiv(num, a >> 32, b, abs(c) >> 20)


def check_add(num, a: int, b: int):
    want = intmath.checked_add(a, b)
    for flag in (0, 1, 9):
        f = U8(flag)
        r = num.add(a, b, ctypes.byref(f))
        assert (r, f.value) == ((0, 0) if want is None else (want, flag)), (a, b, flag)


def test_add_on_its_edges(num):
    edges = INT64_EDGES + around(1 << 62, -(1 << 62), 1 << 61, -(1 << 61))
    for a, b in itertools.product(edges, repeat=2):
        check_add(num, a, b)


@given(st.integers(I64_MIN, I64_MAX), st.integers(I64_MIN, I64_MAX))
def test_add_over_the_whole_range(num, a, b):
    check_add(num, a, b)
    check_add(num, a >> 2, b >> 2)


def check_scale(num, v: int, e: int):
    """value 2^e: a left shift refused when |value| 2^e >= 2^62 (result 0), or a rounding right
    shift (exact where lc_fixed.h's round_shift64 is: |value + 2^(s-1)| < 2^63; shifts
    beyond 62 give round(v 2^-s) = 0 for |v| < 2^62)."""
    out = I64(77)
    ok = num.scale(v, e, ctypes.byref(out))
    if e >= 0:
        want = intmath.scale_pow2(v, e)
        assert (ok, out.value) == ((0, 0) if want is None else (1, want)), (v, e)
    else:
        assert (ok, out.value) == (1, fx.round_shift(v, -e) if -e <= 62 else 0), (v, e)


def scale_in_domain(v: int, e: int) -> bool:
    return e >= 0 or (-e <= 62 and v + (1 << (-e - 1)) <= I64_MAX) or abs(v) < (1 << 62)


def test_scale_on_its_edges(num):
    """Every shift from -70 to 70 (and int32's ends) on the values where each doubling's
    guard (2^61) and the result's limit (2^62 2^-e) decide, +-1."""
    for e in sorted(set(range(-70, 71)) | {(1 << 31) - 1, -(1 << 31) + 1}):
        edges = INT64_EDGES + (around(1 << (62 - e), -(1 << (62 - e)), 1 << (61 - e), -(1 << (61 - e)))
                               if 0 <= e <= 61 else [])
        if e < 0:
            s = -e
            edges += around(*(k << (s - 1) for k in range(-4, 5))) if s <= 62 else []
        for v in within(edges, I64_MIN, I64_MAX):
            if scale_in_domain(v, e):
                check_scale(num, v, e)


@given(st.integers(I64_MIN, I64_MAX), st.integers(-80, 80))
def test_scale_over_the_whole_range(num, v, e):
    for value_ in (v, v >> (e % 64)):
        if scale_in_domain(value_, e):
            check_scale(num, value_, e)


def test_square_roots_on_their_edges(num):
    """k^2 - 1, k^2, k^2 + 1 for k at every power of two (+-1) and at 2^32 - 1 (the largest
    root), the 64-bit ends and the isqrt's first bit 2^62; sqrt of the nonpositive is 0."""
    ks = within(around(*(1 << b for b in range(33))) + around(0xFFFFFFFF, 0xB504F333), 0, 0xFFFFFFFF)
    values = within([k * k + d for k in ks for d in (-1, 0, 1)] + around(M64, 1 << 62, 1 << 63, 1 << 61) + [0, 1],
                    0, M64)
    for v in values:
        assert num.isqrt(v) == math.isqrt(v), v
        if v <= I64_MAX:
            assert num.sqrt(v) == math.isqrt(v), v
            assert num.sqrt(-v) == 0, -v
    assert num.sqrt(I64_MIN) == 0


@given(st.integers(0, M64))
def test_square_roots_over_the_whole_range(num, v):
    assert num.isqrt(v) == math.isqrt(v)
    assert num.isqrt(v >> (v % 64)) == math.isqrt(v >> (v % 64))
    s = intmath.wrap64(v)
    assert num.sqrt(s) == intmath.isqrt(s)


# --- quantise, store -------------------------------------------------------------------------

def check_quantise(num, gains: list[int]):
    """The model's smallest shift and entries (found), or not found with shift 0 and the
    entries untouched; entries beyond count never written. More than six gains (the
    entries are an upper triangle: six) are not found."""
    count = len(gains)
    g = (I64 * max(1, count))(*gains)
    entry = (ctypes.c_int16 * 8)(*([CANARY] * 8))
    shift = U8(99)
    found = num.quantise(g, count, ctypes.byref(shift), entry)
    want_shift, want = intmath.gain_shift(gains) if count <= 6 else (None, None)
    if want_shift is None:
        assert (found, shift.value, list(entry)) == (0, 0, [CANARY] * 8), gains
    else:
        assert (found, shift.value, list(entry)) == (1, want_shift, want + [CANARY] * (8 - count)), gains


def edge_gain(rng: random.Random) -> int:
    """A gain whose entry at a shift s is exactly 32767, 32768, -32768 or -32769, or one below
    or above such a rounding tie."""
    s = rng.randrange(0, 17)
    k = 9 + s
    q = rng.choice((32767, 32768, -32768, -32769, 0, 1, -1))
    return (q << k) + rng.choice((0, (1 << (k - 1)) - 1, -(1 << (k - 1)), -(1 << (k - 1)) - 1, (1 << (k - 1))))


def test_quantise_on_its_edges(num):
    rng = random.Random(4)
    check_quantise(num, [])
    for count in range(0, 9):
        for _ in range(400):
            check_quantise(num, [edge_gain(rng) for _ in range(count)])
        for _ in range(100):
            check_quantise(num, [rng.randrange(-(1 << 40), 1 << 40) >> rng.randrange(30) for _ in range(count)])


@given(st.lists(st.integers(-(1 << 61), 1 << 61), min_size=0, max_size=7))
def test_quantise_over_the_whole_range(num, gains):
    check_quantise(num, gains)


def check_store(num, method: int, shift: int, offset, upper):
    params = Params.from_buffer_copy(bytes([0xA5]) * ctypes.sizeof(Params))
    num.store(ctypes.byref(params), method, shift, (I32 * 3)(*offset), (ctypes.c_int16 * 6)(*upper))
    m00, m01, m02, m11, m12, m22 = upper
    want = CalParams(shift=shift, method=method, offset=tuple(offset),
                     matrix=(m00, m01, m02, m01, m11, m12, m02, m12, m22))
    got = (params.version, params.shift, params.method, tuple(params.offset), tuple(params.matrix),
           params.reserved, params.checksum)
    assert got == (want.version, want.shift, want.method, want.offset, want.matrix, want.reserved,
                   want.checksum), (method, shift, offset, upper)


@given(st.integers(0, 255), st.integers(0, 255), st.lists(st.integers(-(1 << 31), (1 << 31) - 1), min_size=3,
       max_size=3), st.lists(st.integers(-32768, 32767), min_size=6, max_size=6, unique=True))
def test_store_fills_every_field(num, method, shift, offset, upper):
    check_store(num, method, shift, offset, upper)


def test_store_on_its_edges(num):
    for i in range(6):
        upper = [0] * 6
        upper[i] = -32768
        check_store(num, 0, 0, [-(1 << 31), 0, (1 << 31) - 1], upper)
    check_store(num, 7, 15, [1, 2, 3], [1, 2, 3, 4, 5, 6])


# --- solve -----------------------------------------------------------------------------------

def c_basis(functions, formats) -> ctypes.Array:
    """lc_cal_basis_t[] of model basis functions (((p, q, r), sign), ...), the target last (Q0)."""
    out = (Basis * len(functions))()
    for f, (terms, fmt) in enumerate(zip(functions, list(formats) + [0])):
        out[f].terms = len(terms)
        for t, (m, sign) in enumerate(terms):
            for k in range(3):
                out[f].exponent[t][k] = m[k]
            out[f].sign[t] = sign
        out[f].format = fmt
    return out


def expected_solve(moments, centre, nvar, functions, formats):
    """(status, coef, pivot, expo_last) by the model: pivot and exponent once Cholesky
    succeeded, the coefficients on OK; on a coefficient out of range the ones before it
    (in order) and zeros from it on, else zeros."""
    trace: dict = {}
    status, coef, L, e = intmath.solve(moments, centre, nvar, functions, formats, trace)
    last = len(functions) - 1
    pivot, expo = (L[last][last], e[last]) if L is not None else (0, 0)
    if coef is None:
        coef = [0] * last
        if "y" in trace and status == "ERR_RANGE":
            for a, f in enumerate(formats):
                c = intmath.scale_pow2(trace["y"][a], e[last] - e[a] + f - intmath.Y_Q)
                if c is None:
                    break
                coef[a] = c
    return STATUS[status], list(coef), pivot, expo


PAGE = mmap.PAGESIZE
_GUARDED: dict[int, ctypes.Array] = {}


def guarded_sums(count: int) -> ctypes.Array:
    """A Wide[count] that ends where an inaccessible page begins: a read of one sum past the
    nvar variables' 15 or 35 is a crash, not a stray value (one buffer per count, kept)."""
    if count not in _GUARDED:
        size = ctypes.sizeof(Wide) * count
        pages = -(-size // PAGE) + 1
        memory = mmap.mmap(-1, pages * PAGE)
        base = ctypes.addressof(ctypes.c_char.from_buffer(memory))
        guard = base + (pages - 1) * PAGE
        assert ctypes.CDLL(None).mprotect(ctypes.c_void_p(guard), ctypes.c_size_t(PAGE), 0) == 0   # PROT_NONE
        _GUARDED[count] = (Wide * count).from_address(guard - size)
        _GUARDED[count]._memory = memory
    return _GUARDED[count]


def check_solve(num, moments, centre, nvar, functions, formats):
    """The C's outputs equal the model's; the sums and the basis are read only."""
    sums = guarded_sums(len(moments))
    for i, v in enumerate(moments):
        sums[i] = wide(v)
    before = bytes(sums)
    basis = c_basis(functions, formats)
    basis_before = bytes(basis)
    coef = (I64 * 10)(*([0x66] * 10))
    pivot, expo = I64(55), I32(44)
    status = num.solve(sums, nvar, (I64 * 3)(*centre), basis, len(functions), coef, ctypes.byref(pivot),
                       ctypes.byref(expo))
    last = len(functions) - 1
    got = (status, list(coef)[:last], pivot.value, expo.value)
    want = expected_solve(moments, centre, nvar, functions, formats)
    assert got == want, (list(moments), centre, nvar, functions, formats)
    assert list(coef)[last:] == [0x66] * (10 - last)
    assert bytes(sums) == before and bytes(basis) == basis_before
    return want[0]


def moments_of(samples, nvar) -> list[int]:
    moments = [0] * len(intmath.monomials(nvar))
    for s in samples:
        intmath.accumulate(moments, s, nvar)
    return moments


def sample_set(rng: random.Random, nvar: int) -> list:
    """An ellipse (2-D) or ellipsoid (3-D) of raw int16 samples: tiny (a few counts, the Gram
    matrix's left shifts), ordinary or full scale (centres near +-2^15), with noise."""
    scale = rng.choice((2, 6, 40, 600, 9000, 16000))
    centre = [rng.randrange(-32768 + scale, 32768 - scale) if rng.random() < 0.3 else rng.randrange(-2 * scale,
                                                                                                    2 * scale + 1)
              for _ in range(3)]
    axes = [scale * rng.uniform(0.4, 1.0) for _ in range(3)]
    noise = rng.choice((0.0, 0.5, 2.0))
    cloud = rng.random() < 0.3          # points inside: no quadric through them
    out = []
    for _ in range(rng.randrange(4, 48)):
        u = [rng.gauss(0, 1) for _ in range(3)]
        n = (math.sqrt(sum(x * x for x in u)) or 1.0) * (rng.uniform(1.0, 3.0) if cloud else 1.0)
        p = [centre[k] + axes[k] * u[k] / n + rng.gauss(0, noise) for k in range(3)]
        if nvar == 2:
            p[2] = 0
        out.append([max(-32768, min(32767, round(x))) for x in p])
    return out


def box_centre(samples, nvar) -> list[int]:
    c = [intmath.box_centre(min(s[k] for s in samples), max(s[k] for s in samples)) for k in range(nvar)]
    return c + [0] * (3 - nvar)


def monomial_basis(nvar: int, rng: random.Random):
    """Every monomial of degree <= 2 (its products are every moment of degree <= 4), shuffled,
    one of them the target."""
    functions = [((m, rng.choice((1, -1))),) for m in intmath.monomials(nvar, 2)]
    rng.shuffle(functions)
    return functions


def random_basis(nvar: int, rng: random.Random):
    pool = intmath.monomials(nvar, 2)
    size = rng.randrange(2, (6 if nvar == 2 else 10) + 1)
    return [tuple((m, rng.choice((1, -1))) for m in rng.sample(pool, rng.randrange(1, 4))) for _ in range(size)]


def test_solve_on_real_sample_sets(num):
    """Ellipses and ellipsoids with the fits' own bases and with monomial and random bases,
    about the box centre and about centres off it (up to +-2^15, the refusal at +-32769
    on each axis, and a third centre the 2-D solve must not read)."""
    rng = random.Random(5)
    seen = set()
    for case in range(500):
        nvar = 2 if case % 2 else 3
        samples = sample_set(rng, nvar)
        moments = moments_of(samples, nvar)
        centre = box_centre(samples, nvar)
        if case % 5 == 1:
            centre = [max(-32768, min(32768, c + rng.randrange(-3000, 3001))) for c in centre]
        if case % 25 == 3:
            centre[rng.randrange(nvar)] = rng.choice((32768, 32769, -32768, -32769))
        if nvar == 2:
            centre[2] = rng.choice((0, 1 << 40, -(1 << 40)))
        kind = case // 2 % 4
        if kind == 0:
            functions, formats = (ELLIPSE_BASIS_TERMS, ELLIPSE_FORMATS) if nvar == 2 else \
                (kernel3d.basis(m := rng.choice(MODELS_3D)), kernel3d.formats(m))
        else:
            functions = monomial_basis(nvar, rng) if kind == 1 else random_basis(nvar, rng)
            wide_formats = (0, 8, 16, 24, 30, 40, rng.randrange(256)) if kind != 1 else (0, 8, 16, 24)
            formats = [rng.choice(wide_formats) for _ in functions[:-1]]
        seen.add(check_solve(num, moments, centre, nvar, functions, formats))
    assert seen == {0, 5, 6}, seen


def test_solve_on_arbitrary_sums(num):
    """Sums no sample set gives (negative and zero diagonals, Gram entries beyond 2^30,
    pivots below 2^-10, unknowns beyond 16): the refusals, and small sums near the
    equilibration's edges."""
    rng = random.Random(6)
    seen = set()
    for case in range(600):
        nvar = 2 if case % 2 else 3
        n = len(intmath.monomials(nvar))
        kind = case % 3
        if kind == 0:
            moments = [draw128(rng) for _ in range(n)]
        elif kind == 1:
            bits = rng.randrange(1, 70)
            moments = [rng.randrange(-(1 << bits), 1 << bits) for _ in range(n)]
        else:
            moments = moments_of(sample_set(rng, nvar), nvar)
            i = rng.randrange(n)
            moments[i] = intmath.wrap128(moments[i] + rng.choice((1, -1)) * (1 << rng.randrange(0, 100)))
        centre = [rng.randrange(-40, 41) for _ in range(3)]
        functions = monomial_basis(nvar, rng) if case % 2 else random_basis(nvar, rng)
        formats = [rng.randrange(256) for _ in functions[:-1]]
        seen.add(check_solve(num, moments, centre, nvar, functions, formats))
    assert {5, 6} <= seen, seen


# --- solve at the limits of Cholesky and back substitution -------------------------------------
# Hand-made Gram matrices on nvar = 2 sums about the centre 0 (the sums are the Gram entries):
# the basis 1, x (, then y) with the diagonal sums in [2^28, 2^30) is equilibrated with every
# exponent 0, so K^ = K and each limit of the C can be met exactly.

def gram_sums(k: dict) -> list[int]:
    """Moment sums (nvar 2) holding Gram entries k[(a, b)] of the basis 1, x, y: K_00 = S_00,
    K_01 = S_10, K_11 = S_20, K_02 = S_01, K_12 = S_11, K_22 = S_02; the rest 0."""
    at = {(0, 0): (0, 0), (0, 1): (1, 0), (1, 1): (2, 0), (0, 2): (0, 1), (1, 2): (1, 1), (2, 2): (0, 2)}
    order = [(p, q) for p, q, _ in intmath.monomials(2)]
    sums = [0] * len(order)
    for key, v in k.items():
        sums[order.index(at[key])] = v
    return sums


BASIS_1X = ((((0, 0, 0), 1),), (((1, 0, 0), 1),))
BASIS_1XY = BASIS_1X + ((((0, 1, 0), 1),),)
Q30 = 1 << 30


def off_diagonal_sum(target: int, k00: int) -> int | None:
    """K_01 with round(K_01 2^30 / L_00) = target (L_00 = isqrt(K_00 2^30)), if one exists."""
    l00 = math.isqrt(k00 * Q30)
    k01 = round(target * l00 / Q30)
    for c in (k01 - 1, k01, k01 + 1):
        if intmath.muldiv(c * Q30, 1, l00) == target and abs(c) <= Q30:
            return c
    return None


def test_solve_at_the_cholesky_entry_limit(num):
    """L_10 exactly +-(2^30 + 2^27) (kept) and one beyond (ERR_DEGENERATE), and one inside."""
    limit = intmath.CHOL_LIMIT
    for target in (limit - 1, limit, limit + 1, -limit + 1, -limit, -limit - 1):
        k00 = next(k for k in range(1 << 28, 1 << 30, 4099) if off_diagonal_sum(target, k) is not None)
        sums = gram_sums({(0, 0): k00, (0, 1): off_diagonal_sum(target, k00), (1, 1): 1 << 28})
        want = "OK" if abs(target) <= limit else "ERR_DEGENERATE"
        assert intmath.solve(sums, (0, 0, 0), 2, BASIS_1X, (26,))[0] == want
        assert check_solve(num, sums, [0, 0, 0], 2, BASIS_1X, (26,)) == STATUS[want]


def pivot_case(k11_extra: int | None, l10: int = 1 << 29) -> dict:
    """K_00 near 2^30 (L_00 near 2^30), K_01 with L_10 = l10 and K_11 such that the second
    pivot's square K_11 2^30 - L_10^2 is 2^40 + k11_extra 2^30 (l10^2 a multiple of 2^30), or
    2^40 - 1 for l10 = 2^29 + 1 (l10^2 = 1 mod 2^30) and k11_extra = None."""
    k00 = next(k for k in range(Q30 - 1, 1 << 29, -1) if off_diagonal_sum(l10, k) is not None)
    square = (1 << 40) - 1 if k11_extra is None else (1 << 40) + (k11_extra << 30)
    assert (square + l10 * l10) % Q30 == 0
    return {(0, 0): k00, (0, 1): off_diagonal_sum(l10, k00), (1, 1): (square + l10 * l10) // Q30}


def test_solve_at_the_pivot_minimum(num):
    """The second of three pivots' square exactly 2^40 (kept), 2^40 - 1 and 2^40 - 2^30
    (ERR_DEGENERATE), and 2^40 + 2^30: a near-dependence built on purpose."""
    cases = {"2^40": pivot_case(0), "2^40 + 2^30": pivot_case(1), "2^40 - 2^30": pivot_case(-1),
             "2^40 - 1": pivot_case(None, (1 << 29) + 1)}
    for name, k in cases.items():
        k.update({(2, 2): 1 << 28})
        sums = gram_sums(k)
        want = "ERR_DEGENERATE" if name.startswith("2^40 -") else "OK"
        trace: dict = {}
        assert intmath.solve(sums, (0, 0, 0), 2, BASIS_1XY, (26, 26), trace)[0] == want, name
        assert check_solve(num, sums, [0, 0, 0], 2, BASIS_1XY, (26, 26)) == STATUS[want], name


def test_solve_at_the_unknowns_limit(num):
    """y_1 = -round(L_21 2^26 / L_11) exactly +-(2^30 - 1) (kept) and +-2^30 (ERR_DEGENERATE), with
    L_11 near 2^26 (the pivot cases above with a larger second pivot) and L_21 from K_21."""
    found = set()
    start = (1 << 22) - (1 << 10)           # L_11 near 2^26: y_1 steps by about 1 with L_21
    for extra in range(start, start + 512):
        if len(found) == 4:
            break
        k = {**pivot_case(extra), (2, 2): 1 << 28}
        trace: dict = {}
        intmath.solve(gram_sums({**k, (1, 2): 1 << 14}), (0, 0, 0), 2, BASIS_1XY, (26, 26), trace)
        l11 = trace["pivots"][1]
        for target in ((1 << 30) - 1, 1 << 30, -(1 << 30) + 1, -(1 << 30)):
            if target in found:
                continue
            # L_21 = round(K_21 2^30 / L_11) (L_20 = 0), y_1 = round(-L_21 2^26 / L_11)
            for l21 in range(-target * l11 // (1 << 26) - 2, -target * l11 // (1 << 26) + 3):
                if intmath.muldiv(-(l21 << 26), 1, l11) != target:
                    continue
                k21 = off_diagonal_sum_for(l21, l11)
                if k21 is None:
                    continue
                sums = gram_sums({**k, (1, 2): k21})
                want = "OK" if abs(target) < intmath.Y_LIMIT else "ERR_DEGENERATE"
                tr: dict = {}
                status = intmath.solve(sums, (0, 0, 0), 2, BASIS_1XY, (26, 26), tr)[0]
                if status == want and (want != "OK" or tr["y"][1] == target):
                    assert check_solve(num, sums, [0, 0, 0], 2, BASIS_1XY, (26, 26)) == STATUS[want]
                    found.add(target)
                    break
    assert len(found) == 4, found


def off_diagonal_sum_for(l21: int, l11: int) -> int | None:
    """K_21 with round(K_21 2^30 / L_11) = l21 (L_20 = 0)."""
    k = round(l21 * l11 / Q30)
    for c in (k - 1, k, k + 1):
        if intmath.muldiv(c * Q30, 1, l11) == l21:
            return c
    return None
