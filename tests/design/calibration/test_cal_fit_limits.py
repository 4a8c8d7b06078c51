"""The 2-D calibration fits (libcompass/src/lc_cal_fit.c) at their limits, bit for bit against
their models (design/calibration/kernel.py: minmax_finish_model, fit_map_model,
ellipse_finish_model, ellipse_z_mean_model) or the documented rule.

Random turns never sit on a range guard: these set the states directly (a canary after each)
and call the static conic -> params step lc_cal_fit_map through a harness that includes the
library under test's lc_cal_fit.c (compassgen/verify/cal_fit_map.py), with conics built so
that the centre, k, k + sqrt(det Q) V^2, E, the mean z and the offset sit exactly at each
limit and one beyond (the mutation run's survivors, docs/mutation.md). Each case asserts that the
model's status changes between its two inputs, so a limit moved by one is seen."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from compassgen.design.calibration.intmath import muldiv, wrap128
from compassgen.design.calibration.kernel import (COUNTER_MAX, E_LIMIT, K_LIMIT, K_TOTAL_LIMIT, OFFSET_LIMIT,
                                                  STATUS, CalParams, EllipseState, ellipse_accumulate,
                                                  ellipse_add_model, ellipse_finish_model, ellipse_z_mean_model,
                                                  fit_map_model, minmax_finish_model)
from compassgen.verify.c_struct import StateBuffer
from compassgen.verify.cal_fit_map import FitMapHarness
from tests.helpers import ctools
from tests.helpers.calibration_synth import level_turn_clean

pytestmark = pytest.mark.kernel("calibration")

Q24 = 1 << 24
Q30 = 1 << 30


def params_of(c) -> CalParams:
    return CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix),
                     version=c.version, reserved=c.reserved)


# --- lc_cal_fit_map through the harness ---------------------------------------------------------

class FitMap:
    """lc_cal_fit_map of the library under test (compassgen/verify/cal_fit_map.py), and its model."""

    def __init__(self, library_dir: Path):
        self.c = FitMapHarness(library_dir, ctools.require_tool("gcc"))

    @staticmethod
    def model(conic, box, zrange, sum_z, count, z_offset, radius):
        st = EllipseState(moments=[], sum_z=sum_z, count=count, z_offset=z_offset)
        status, p = fit_map_model(conic, box, zrange, st, radius)
        return STATUS[status], p

    def check(self, case: dict) -> str:
        """C and model agree on the case; the model's status name."""
        args = (case["conic"], case["box"], case.get("zrange", 0), case.get("sum_z", 0), case.get("count", 1),
                case.get("z_offset", 0), case.get("radius", 0))
        want = self.model(*args)
        assert self.c(*args) == want, case
        return next(k for k, v in STATUS.items() if v == want[0])


@pytest.fixture(scope="module")
def fit_map(library_dir):
    return FitMap(library_dir)


def circle_case(u0: int = 0, v0: int = 0, e: int = 0, cx: int = 0, cy: int = 0, **extra) -> dict:
    """A circle's conic (A = 0, B = 1) whose centre is (u0, v0) (Q16 counts) from the box centre
    (cx, cy): with A = 0 and B = 2^24 the C's centre is -round(C / 2), -round(D / 2), and
    k = round(u0^2 / 2^16) + round(v0^2 / 2^16) - 256 E; the box reaches the circle on every side."""
    k = muldiv(u0, u0, 1 << 16) + muldiv(v0, v0, 1 << 16) - 256 * e
    reach = 2 + (max(k, 0) >> 16) ** 0.5 + (abs(u0) + abs(v0)) / 65536
    r = int(reach) + 2
    return {"conic": (0, Q24, -2 * u0, -2 * v0, e), "box": (cx - r, cx + r, cy - r, cy + r, cx, cy), **extra}


def with_k(k: int, u0: int = 1 << 14, v0: int = 0, **extra) -> dict:
    """A circle case whose k is exactly `k` (u0 moved up from its start until 256 divides
    round(u0^2 / 2^16) + round(v0^2 / 2^16) - k)."""
    for du in range(1 << 12):
        rest = muldiv(u0 + du, u0 + du, 1 << 16) + muldiv(v0, v0, 1 << 16) - k
        if rest % 256 == 0:
            return circle_case(u0 + du, v0, rest // 256, **extra)
    raise AssertionError(k)


def k_of(case) -> int:
    trace: dict = {}
    fit_map_model(case["conic"], case["box"], case.get("zrange", 0),
                  EllipseState(moments=[], sum_z=case.get("sum_z", 0), count=case.get("count", 1),
                               z_offset=case.get("z_offset", 0)), case.get("radius", 0), trace)
    return trace["k_q16"]


def test_the_circle_cases_are_what_they_say(fit_map):
    """The builder's arithmetic (the model's trace): centre and k as asked."""
    for u0, v0, k in ((12345, -678, 5 << 32), (-(1 << 20), 1 << 19, 1 << 40), (0, 0, (1 << 46) - 1)):
        case = with_k(k, u0, v0)
        trace: dict = {}
        fit_map_model(case["conic"], case["box"], 0, EllipseState(moments=[], count=1), 0, trace)
        assert trace["k_q16"] == k and trace["centre_q16"][1] == v0
        assert fit_map.check(case) == "OK"


@pytest.mark.parametrize("axis", ["u0", "v0"])
@pytest.mark.parametrize("sign", [1, -1])
def test_centre_at_its_limit(fit_map, axis, sign):
    """|centre - box centre| < 2^30 (Q16): at 2^30 - 1 the fit goes on, at 2^30 it is ERR_RANGE."""
    inside = fit_map.check(circle_case(**{axis: sign * (Q30 - 1)}))
    beyond = fit_map.check(circle_case(**{axis: sign * Q30}))
    assert (inside, beyond) == ("OK", "ERR_RANGE")


@pytest.mark.parametrize("radius", [0, 8192])
def test_e_at_its_limit(fit_map, radius):
    """|E| < 2^54: E = 2^54 - 1 passes the guard (k = -256 E <= 0: not an ellipse), 2^54 is
    ERR_RANGE; on the negative side both are ERR_RANGE (k >= 2^46 then), but C and model agree."""
    assert fit_map.check(circle_case(e=E_LIMIT - 1, radius=radius)) == "ERR_NOT_ELLIPSE"
    assert fit_map.check(circle_case(e=E_LIMIT, radius=radius)) == "ERR_RANGE"
    assert fit_map.check(circle_case(e=-(E_LIMIT - 1), radius=radius)) == "ERR_RANGE"
    assert fit_map.check(circle_case(e=-E_LIMIT, radius=radius)) == "ERR_RANGE"


@pytest.mark.parametrize("radius", [0, 8192])
def test_k_at_its_limit(fit_map, radius):
    """k < 2^46 (an x semi-extent below 2^15 counts)."""
    inside, beyond = with_k(K_LIMIT - 1, radius=radius), with_k(K_LIMIT, radius=radius)
    assert (k_of(inside), k_of(beyond)) == (K_LIMIT - 1, K_LIMIT)
    assert (fit_map.check(inside), fit_map.check(beyond)) == ("OK", "ERR_RANGE")


@pytest.mark.parametrize("sign", [1, -1])
def test_k_total_at_its_limit(fit_map, sign):
    """k + sqrt(det Q) V^2 < 2^48 with a radius: for the circle sqrt(det Q) = 1, so with
    V = 2^24 - 2^10 (the mean z 2^23, the z offset -(2^23 - 2^10)) k = 2^48 - 1 - V^2 is the
    last that fits."""
    v = (1 << 24) - (1 << 10)
    z = {"sum_z": sign * (1 << 15), "count": 1, "z_offset": -sign * ((1 << 23) - (1 << 10)), "radius": 8192}
    inside, beyond = with_k(K_TOTAL_LIMIT - 1 - v * v, **z), with_k(K_TOTAL_LIMIT - v * v, **z)
    assert (fit_map.check(inside), fit_map.check(beyond)) == ("OK", "ERR_RANGE")
    assert fit_map.check(with_k(K_TOTAL_LIMIT - v * v, **{**z, "radius": 0})) == "OK"   # no radius: no V
    # far beyond: the root's argument k_total << 16 would wrap to a non-zero value
    assert fit_map.check(with_k(K_TOTAL_LIMIT + (1 << 40) - v * v, **z)) == "ERR_RANGE"


@pytest.mark.parametrize("sign", [1, -1])
def test_mean_z_at_the_offset_limit(fit_map, sign):
    """The mean z (Q8) must lie within +-2^23 (a mean of int16 samples): 2^23 (one sample of
    2^15) goes on, 2^23 + 1 (256 samples summing to 2^23 + 1) is ERR_RANGE; the z offset
    keeps V small."""
    z = {"z_offset": sign * OFFSET_LIMIT, "radius": 8192}
    at = fit_map.check(circle_case(e=-(1 << 30), sum_z=sign * (1 << 15), count=1, **z))
    beyond = fit_map.check(circle_case(e=-(1 << 30), sum_z=sign * (OFFSET_LIMIT + 1), count=256, **z))
    assert (at, beyond) == ("OK", "ERR_RANGE")


@pytest.mark.parametrize("axis", ["u0", "v0"])
@pytest.mark.parametrize("sign", [1, -1])
def test_offset_at_its_limit(fit_map, axis, sign):
    """The stored offset box centre * 256 + round(centre / 256) must lie within +-2^23: a box
    centre of +-2^15 and a centre 0 is the limit, a centre of +-256 (one Q8 LSB) beyond it."""
    centre = {"cx": sign * (1 << 15)} if axis == "u0" else {"cy": sign * (1 << 15)}
    at = fit_map.check(circle_case(e=-(1 << 30), **centre))
    beyond = fit_map.check(circle_case(**{axis: sign * 256}, e=-(1 << 30), **centre))
    assert (at, beyond) == ("OK", "ERR_RANGE")


def conic_case(a: int, b: int, c: int = 0, d: int = 0, e: int = -(1 << 30), r: int = 300) -> dict:
    """A conic about the box centre 0 with a box of half-extent r (E: a radius of 2^11 counts)."""
    return {"conic": (a, b, c, d, e), "box": (-r, r, -r, r, 0, 0)}


def coverage_case(h: int, u0: int = 0, v0: int = 0) -> dict:
    """A circle of radius 320 h counts (k = (320 h)^2 2^16: the half-extent's root exact) in a
    box of half-extent h: every side reaches exactly 0.8 of it, 10 h 2^16 = 8 (320 h 2^8)."""
    case = circle_case(u0, v0, e=-((320 * h) ** 2) // 256)
    return {**case, "box": (-h, h, -h, h, 0, 0)}


GUARDS = {
    # name: (cases, the model's statuses (or their function of the radius), asserted)
    # |A| = 2^28 - 1 passes; with B = 1 det Q < 0 then, with B just below 2^30 the axis ratio fails
    "A": ([conic_case(1 << 28, (1 << 30) - 1), conic_case(-(1 << 28), (1 << 30) - 1),
           conic_case((1 << 28) - 1, (1 << 30) - 1), conic_case(-(1 << 28) + 1, (1 << 30) - 1),
           conic_case(1 << 28, Q24), conic_case(-(1 << 28), Q24),
           conic_case((1 << 28) - 1, Q24), conic_case(-(1 << 28) + 1, Q24)],
          ["ERR_RANGE"] * 6 + ["ERR_NOT_ELLIPSE"] * 2),
    # B = 0 is refused before the range guards: with A or C beyond its range too
    "B": ([conic_case(0, (1 << 30) - 1), conic_case(0, 1 << 30), conic_case(0, 0), conic_case(0, 1),
           conic_case(1 << 28, 0), conic_case(0, 0, c=1 << 40)],
          ["ERR_COVERAGE", "ERR_RANGE", "ERR_NOT_ELLIPSE", "ERR_RANGE", "ERR_NOT_ELLIPSE", "ERR_NOT_ELLIPSE"]),
    # with det Q = 0 (A = 2, B = 1) a conic that passes the range guards is not an ellipse
    "C and D": ([conic_case(1 << 25, Q24, c=sign * ((1 << 40) - j)) for sign in (1, -1) for j in (0, 1)]
                + [conic_case(1 << 25, Q24, d=sign * ((1 << 40) - j)) for sign in (1, -1) for j in (0, 1)],
                ["ERR_RANGE", "ERR_NOT_ELLIPSE"] * 4),
    # 4B - round(A^2 / 2^24) = 4 det Q: 4, 0, < 0, and 1 (A = 6477, B = 2^-24: then the axis ratio fails)
    "det Q": ([conic_case((1 << 25) + j, Q24) for j in (-1, 0, 1)] + [conic_case(6477, 1)],
              ["ERR_RANGE", "ERR_NOT_ELLIPSE", "ERR_NOT_ELLIPSE", "ERR_RANGE"]),
    # B = 1/64: 256 (1 + B)^2 = 4225 * 4B exactly (axis ratio 8)
    "axis ratio": ([conic_case(0, 1 << 18, r=3000), conic_case(0, (1 << 18) - 1, r=3000)],
                   ["ERR_COVERAGE", "ERR_RANGE"]),
    # k = 1 (2^-16 counts^2): with a radius the scale overflows
    "k": ([with_k(0, u0=0), with_k(1, u0=0)], lambda radius: ["ERR_NOT_ELLIPSE", "ERR_RANGE" if radius else "OK"]),
    "level": ([{**circle_case(e=-(1000 ** 2 << 16) // 256), "zrange": z} for z in (1000, 1001)], ["OK", "ERR_PLANE"]),
    "coverage": ([coverage_case(100), coverage_case(100, u0=1), coverage_case(100, u0=-1),
                  coverage_case(100, v0=1), coverage_case(100, v0=-1)], ["OK"] + ["ERR_COVERAGE"] * 4),
}


@pytest.mark.parametrize("radius", [0, 8192])
@pytest.mark.parametrize("guard", sorted(GUARDS))
def test_conic_guards_at_their_bounds(fit_map, guard, radius):
    """Each guard of lc_cal_fit_map at its bound and one step beyond (A: |A| < 16, B: 0 < B < 64,
    C, D: |.| < 2^24 counts, det Q > 0, the axis ratio <= 8, k > 0, the level check, each
    side's coverage): C == model, and the model's statuses as listed."""
    cases, statuses = GUARDS[guard]
    want = statuses(radius) if callable(statuses) else statuses
    assert [fit_map.check({**case, "radius": radius}) for case in cases] == want


def random_conic_case(rng) -> dict:
    """An ellipse x^2 + A xy + B y^2 + C x + D y + E = 0 about the box centre (integers in the
    C's formats: A, B Q24, C, D Q16, E Q8) from a shape, a centre up to 2^13 counts away and a
    size, in a box that covers it with room; a vertical field from a random mean z and z offset."""
    a, b = rng.uniform(-1.5, 1.5), rng.uniform(0.6, 3.0)
    u, v, r = rng.uniform(-8000, 8000, 2).tolist() + [rng.uniform(300, 9000)]
    k = r * r
    conic = (round(a * Q24), round(b * Q24), round(-(2 * u + a * v) * 65536), round(-(a * u + 2 * b * v) * 65536),
             round((u * u + a * u * v + b * v * v - k) * 256))
    half = int(3 * r) + 1
    cx, cy = (int(c) for c in rng.integers(-20000, 20000, 2))
    box = (cx + int(u) - half, cx + int(u) + half, cy + int(v) - half, cy + int(v) + half, cx, cy)
    count = int(rng.integers(6, 5000))
    return {"conic": conic, "box": box, "zrange": int(rng.integers(0, 200)),
            "sum_z": int(rng.integers(-32768, 32768)) * count, "count": count,
            "z_offset": int(rng.integers(-OFFSET_LIMIT, OFFSET_LIMIT + 1)),
            "radius": int(rng.choice([0, 1, 8192, 16384]))}


def test_random_conics_equal_the_model(fit_map):
    """Seeded ellipses of every shape (axis ratios up to about 4), centres far from the box
    centre, both scales: C == model; most fit (asserted)."""
    rng = np.random.default_rng(19)
    statuses = [fit_map.check(random_conic_case(rng)) for _ in range(600)]
    assert statuses.count("OK") > 400, sorted(set(statuses))


@pytest.mark.parametrize("a, b", [(22607719, 10856417), (23678192, 15089581), (29078569, 36644908),
                                  (-6250686, 9018159)])
def test_off_diagonal_gain_at_a_rounding_edge(fit_map, a, b):
    """The off-diagonal gain F (A / 2) / t: these shapes (found by a search with the model's
    arithmetic, thesis scale) put entry 1 so close to its rounding edge that A 2^23 one LSB
    off moves it; C == model, and the conic fits."""
    assert fit_map.check(conic_case(a, b, r=30000)) == "OK"


# --- the public API on states set directly ------------------------------------------------------

class MinMax:
    def __init__(self, library):
        self.ffi, self.lib = library.ffi, library.lib
        self.buffer = StateBuffer(self.ffi, "lc_cal_minmax_t")
        self.c = self.buffer.pointer
        self.lib.lc_cal_minmax_init(self.c)

    def load(self, lo, hi, count, z_offset=0):
        self.c.min, self.c.max = list(lo), list(hi)
        self.c.count, self.c.z_offset = count, z_offset
        return self

    def add(self, raw):
        self.lib.lc_cal_minmax_add(self.c, self.ffi.new("int16_t[3]", list(raw)))
        assert self.buffer.canary_intact()

    def finish(self, axes, radius):
        out = self.ffi.new("lc_cal_params_t *")
        status = self.lib.lc_cal_minmax_finish(self.c, axes, radius, out)
        assert self.buffer.canary_intact()
        return status, (params_of(out) if status == STATUS["OK"] else None)


def assert_minmax_equals_model(library, lo, hi, count, axes, radius, z_offset) -> str:
    got = MinMax(library).load(lo, hi, count, z_offset).finish(axes, radius)
    status, want = minmax_finish_model(lo, hi, count, axes, radius, z_offset)
    assert got == (STATUS[status], want), (lo, hi, count, axes, radius, z_offset)
    return status


@pytest.mark.parametrize("count", [COUNTER_MAX - 2, COUNTER_MAX - 1, COUNTER_MAX])
def test_minmax_counter_saturates(library, count):
    """add counts every sample up to 2^32 - 1 and stays there (uint32, saturating), and
    tracks the box."""
    m = MinMax(library).load((-5, -5, -5), (5, 5, 5), count)
    m.add((7, -9, 0))
    assert (m.c.count, list(m.c.min), list(m.c.max)) == (min(count + 1, COUNTER_MAX), [-5, -9, -5], [7, 5, 5])
    m.add((7, -9, 0))
    assert m.c.count == min(count + 2, COUNTER_MAX)


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("axes", [2, 3])
def test_minmax_z_offset_at_its_limit(library, sign, axes):
    """A z offset within +-2^23 (the int16 range in Q8) is stored; one beyond is ERR_PARAMS."""
    box = ((-3000, -2000, -100), (3000, 2600, 100))
    assert assert_minmax_equals_model(library, *box, 40, axes, 8192, sign * OFFSET_LIMIT) == "OK"
    assert assert_minmax_equals_model(library, *box, 40, axes, 8192, sign * (OFFSET_LIMIT + 1)) == "ERR_PARAMS"


@pytest.mark.parametrize("z_offset", [-(1 << 22), -12345, 9999, 1 << 22])
@pytest.mark.parametrize("z", [(-300, 500), (200, 260), (-900, -700)])
def test_minmax_vertical_field_with_a_z_offset(library, z_offset, z):
    """With a radius the horizontal gains follow V = z level - z offset: a z offset and a z
    level both non-zero (either sign) give the model's gains, which differ from those of
    z level + z offset."""
    lo, hi = (-3000, -2000, z[0]), (3100, 2600, z[1])
    assert assert_minmax_equals_model(library, lo, hi, 40, 2, 8192, z_offset) == "OK"
    mirrored = minmax_finish_model(lo, hi, 40, 2, 8192, -z_offset - (z[0] + z[1]) * 256)[1]
    assert mirrored != minmax_finish_model(lo, hi, 40, 2, 8192, z_offset)[1]


def ellipse_state(library, samples, z_offset):
    ffi, lib = library.ffi, library.lib
    buffer = StateBuffer(ffi, "lc_cal_ellipse_t")
    lib.lc_cal_ellipse_init(buffer.pointer)
    for s in samples:
        assert lib.lc_cal_ellipse_add(buffer.pointer, ffi.new("int16_t[3]", [int(v) for v in s])) == STATUS["OK"]
    buffer.pointer.z_offset = z_offset
    return buffer


@pytest.mark.parametrize("z_offset", [-(1 << 22), 7777, OFFSET_LIMIT, -OFFSET_LIMIT, OFFSET_LIMIT + 1,
                                      -OFFSET_LIMIT - 1])
@pytest.mark.parametrize("z", [-1500, 900])
def test_ellipse_vertical_field_with_a_z_offset(library, z_offset, z):
    """The ellipse fit of a turn at z level z with a z offset: the model's status and params
    (V = mean z - z offset); offsets beyond +-2^23 are ERR_PARAMS."""
    _, clean = level_turn_clean("table_5_6")
    samples = np.column_stack([np.round(clean).astype(int), np.full(len(clean), z)])
    buffer = ellipse_state(library, samples, z_offset)
    out = library.ffi.new("lc_cal_params_t *")
    status = library.lib.lc_cal_ellipse_finish(buffer.pointer, 8192, out)
    assert buffer.canary_intact()
    st, _ = ellipse_accumulate(samples, z_offset)
    want_status, want = ellipse_finish_model(st, 8192)
    assert (status, params_of(out) if want is not None else None) == (STATUS[want_status], want)
    assert want_status == ("OK" if abs(z_offset) <= OFFSET_LIMIT else "ERR_PARAMS")


@pytest.mark.parametrize("sign", [1, -1])
def test_ellipse_z_mean_at_the_offset_limit(library, sign):
    """z_mean is the mean z in Q8 when within +-2^23, else 0 (and 0 without samples)."""
    buffer = ellipse_state(library, [], 0)
    c = buffer.pointer
    for count, sum_z in ((1, 1 << 15), (256, OFFSET_LIMIT + 1), (256, OFFSET_LIMIT - 1), (3, 98304), (0, 12345)):
        c.count, c.sum_z = count, sign * sum_z
        want = ellipse_z_mean_model(EllipseState(moments=[], sum_z=sign * sum_z, count=count))
        assert library.lib.lc_cal_ellipse_z_mean(c) == want
    assert [ellipse_z_mean_model(EllipseState(moments=[], sum_z=sign * s, count=n))
            for n, s in ((1, 1 << 15), (256, OFFSET_LIMIT + 1))] == [sign * OFFSET_LIMIT, 0]


@pytest.mark.parametrize("spans", [(200, 200), (300, 200), (8, 18), (65535, 40000)])
@pytest.mark.parametrize("axes", [2, 3])
def test_minmax_level_check_at_its_threshold(library, spans, axes):
    """axes 2: a z range with 4 z^2 <= x span * y span is a level turn, one count more is
    ERR_PLANE (axes 3 calibrates z and has no level check); z ranges at both sides of it."""
    sx, sy = spans
    top = int((sx * sy // 4) ** 0.5)
    while 4 * (top + 1) ** 2 <= sx * sy:
        top += 1
    while 4 * top * top > sx * sy:
        top -= 1
    lo = (-32768, -32768, -700)
    for sz, want in ((top - 1, "OK"), (top, "OK"), (top + 1, "ERR_PLANE" if axes == 2 else "OK")):
        hi = (lo[0] + sx, lo[1] + sy, lo[2] + sz)
        for radius in (0, 8192):
            status = assert_minmax_equals_model(library, lo, hi, 40, axes, radius, 1000)
            assert status == want, (spans, sz, radius)


@pytest.mark.parametrize("sx, sy, v, radius", [
    (17181, 15306, 0, 13911), (53900, 17639, 0, 4921), (54152, 35659, 0, 9222),        # V = 0: ratio 2^48
    (21016, 49783, 6231, 7159), (42843, 28413, 4876, 2657), (40118, 39311, 4299, 12997)])  # ratio m^2 - 1
def test_minmax_ratio_at_its_square_root_edges(library, sx, sy, v, radius):
    """The horizontal ratio H^2 / F^2 in Q48 is round(hx hy 2^48 / (hx hy + V^2)); its root
    (Q24) scales the gains. These boxes (found by a search with the model's arithmetic) put
    the ratio on an edge of its root: exactly 2^48 (V = 0), or one below a perfect square
    (asserted), where a Q48 constant one smaller or larger moves the root, and one of the
    gains sits close enough to an entry's rounding edge that the entries change (C == model)."""
    hh = (sx * sy) << 14
    ratio = muldiv(hh, 1 << 48, hh + v * v)
    assert ratio == 1 << 48 if v == 0 else math.isqrt(ratio + 1) ** 2 == ratio + 1
    lo = (-32768, -32768, 0)
    assert assert_minmax_equals_model(library, lo, (lo[0] + sx, lo[1] + sy, 0), 40, 2, radius, -v) == "OK"


def test_minmax_equals_the_model_on_random_boxes(library):
    """Seeded boxes of every size, z ranges within the level check, z offsets random or equal
    to the z level (V = 0), radii 0..16384, both axis counts: C == model."""
    rng = np.random.default_rng(19)
    statuses = set()
    for _ in range(3000):
        lo = rng.integers(-32768, 32767, 3)
        hi = np.minimum(lo + rng.integers(2, 65536, 3) // rng.choice([1, 16, 256], 3), 32767)
        axes, radius = int(rng.choice([2, 3])), int(rng.choice([0, 1, 8192, 16384, rng.integers(1, 16385)]))
        sz = int(((hi[0] - lo[0]) * (hi[1] - lo[1]) // 4) ** 0.5 * rng.uniform(0, 1))
        hi[2] = min(int(lo[2]) + sz, 32767)
        level = (int(hi[2]) + int(lo[2])) * 128
        z_offset = level if rng.random() < 0.3 else int(rng.integers(-OFFSET_LIMIT, OFFSET_LIMIT + 1))
        statuses.add(assert_minmax_equals_model(library, [int(v) for v in lo], [int(v) for v in hi],
                                                int(rng.integers(4, 1000)), axes, radius, z_offset))
    assert "OK" in statuses, statuses


def ellipse_fields(c) -> EllipseState:
    return EllipseState(moments=[wrap128((m.hi << 64) | m.lo) for m in c.moment], lo=tuple(c.min), hi=tuple(c.max),
                        sum_z=c.sum_z, count=c.count, rejected=c.rejected, z_offset=c.z_offset)


@pytest.mark.parametrize("fill", [0x00, 0xA5, 0xFF])
def test_init_gives_the_model_state_whatever_the_memory_held(library, fill):
    """lc_cal_ellipse_init writes every field: the model's state after no sample
    (ellipse_accumulate([])); after lc_cal_minmax_init one sample is the whole box (min =
    max = the sample, also at the int16 ends) and the count is 1."""
    ffi, lib = library.ffi, library.lib
    buffer = StateBuffer(ffi, "lc_cal_ellipse_t")
    ffi.memmove(buffer.raw, bytes([fill]) * buffer.size, buffer.size)
    lib.lc_cal_ellipse_init(buffer.pointer)
    assert buffer.canary_intact()
    assert ellipse_fields(buffer.pointer) == ellipse_accumulate([])[0]
    for raw in ((32767, -32768, 0), (-32768, 32767, -1), (0, 0, 32767)):
        m = MinMax(library)
        ffi.memmove(m.buffer.raw, bytes([fill]) * m.buffer.size, m.buffer.size)
        lib.lc_cal_minmax_init(m.c)
        m.add(raw)
        assert (list(m.c.min), list(m.c.max), m.c.z_offset, m.c.count) == (list(raw), list(raw), 0, 1)


def write_ellipse(c, st: EllipseState):
    for word, m in zip(c.moment, st.moments):
        word.lo, word.hi = m & (2**64 - 1), (m >> 64) & (2**64 - 1)
    c.min, c.max = list(st.lo), list(st.hi)
    c.sum_z, c.count, c.rejected, c.z_offset = st.sum_z, st.count, st.rejected, st.z_offset


@pytest.mark.parametrize("count", [COUNTER_MAX - 1, COUNTER_MAX])
@pytest.mark.parametrize("rejected", [0, COUNTER_MAX - 2, COUNTER_MAX - 1, COUNTER_MAX])
def test_ellipse_add_at_its_sample_limit(library, count, rejected):
    """add accepts 2^32 - 1 samples; beyond, it returns ERR_RANGE, changes nothing but the
    rejected counter, which saturates at 2^32 - 1 (the model, after every add, every field)."""
    ffi, lib = library.ffi, library.lib
    st, _ = ellipse_accumulate([(100, -200, 3), (-50, 70, -9), (0, 0, 0)], z_offset=77)
    st.count, st.rejected = count, rejected
    buffer = StateBuffer(ffi, "lc_cal_ellipse_t")
    write_ellipse(buffer.pointer, st)
    for raw in ((32767, -32768, 5), (-7, 8, 32767), (1, 2, 3)):
        assert lib.lc_cal_ellipse_add(buffer.pointer, ffi.new("int16_t[3]", raw)) == STATUS[ellipse_add_model(st, raw)]
        assert ellipse_fields(buffer.pointer) == st and buffer.canary_intact()
    assert st.count == COUNTER_MAX and st.rejected == min(rejected + 3 - (count < COUNTER_MAX), COUNTER_MAX)


@pytest.mark.parametrize("samples", [[(100, 200, 300), (150, 250, 350), (120, 260, 310)],
                                     [(-100, -200, -300), (-150, -250, -350)], [(5, -5, 0)] * 3,
                                     [(32767, -32768, 32767), (-32768, 32767, -32768)]])
def test_ellipse_add_from_init_equals_the_model(library, samples):
    """From init, each add gives the model's state, every field (the box of samples all on
    one side of 0 too: the first sample sets it)."""
    buffer = ellipse_state(library, [], 0)
    st, _ = ellipse_accumulate([])
    for raw in samples:
        assert library.lib.lc_cal_ellipse_add(buffer.pointer, library.ffi.new("int16_t[3]", raw)) == \
            STATUS[ellipse_add_model(st, raw)]
        assert ellipse_fields(buffer.pointer) == st and buffer.canary_intact()
