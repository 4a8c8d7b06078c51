"""The generated calibration C (libcompass/src/lc_cal.c, lc_cal_fit.c) through cffi:
checksum against zlib, parameter checks, the correction against an independent integer
formula and against the float calibration, and the on-device min/max and ellipse fits
against their bit-exact models (design/calibration/kernel.py) and against the float64
fits of design/calibration/.

Agreement of the on-device ellipse fit with the float64 fit of the same estimator
(thesis (5-4) least squares): every matrix entry within 1 LSB of round(M_float 2^(15 -
shift)), every offset within 1 LSB of Q8 (1/256 count), same shift. Why 1 LSB: the
final rounding of each entry costs up to 1/2 LSB; the integer pipeline adds far less
(Q30 Cholesky with pivots >= 2^-10 of the diagonal, Q24/Q16 intermediates: a relative
error of order 1e-6), but a value within that of a rounding tie can round the other
way, so the two results differ by at most one LSB, never more."""
from __future__ import annotations

import math
import struct
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers.calibration_synth import (THESIS_ELLIPSES, heading_error_deg, level_field, level_turn_clean,
                                             readings, rms)
from compassgen.bindings.api import cal_params_struct
from compassgen.design.calibration import CalibrationError, fit_ellipse, fit_minmax
from compassgen.design.calibration.kernel import (ELLIPSE_MAX_SAMPLES, ELLIPSE_SPAN, METHOD_COUNT, STATUS, CalParams,
                                                  EllipseState, ModelError, correct_model, correction_error_bound,
                                                  ellipse_accumulate, ellipse_finish_model, identity_params,
                                                  minmax_finish_model, quantize)

INT16 = st.integers(-32768, 32767)
NAMES = sorted(THESIS_ELLIPSES)


class Cal:
    """Thin cffi wrapper of the calibration API (one C call per sample)."""

    def __init__(self, library):
        self.ffi, self.lib = library.ffi, library.lib

    def struct(self, p: CalParams, checksum: int | None = None):
        return cal_params_struct(self.ffi, p, checksum)

    @staticmethod
    def params(c) -> CalParams:
        return CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix),
                         version=c.version, reserved=c.reserved)

    def vec(self, v):
        return self.ffi.new("int16_t[3]", [int(x) for x in v])

    def correct(self, c, raw) -> np.ndarray:
        raw = np.atleast_2d(np.asarray(raw, np.int64))
        out = self.ffi.new("int16_t[3]")
        rows = []
        for r in raw:
            self.lib.lc_cal_correct(c, self.vec(r), out)
            rows.append(list(out))
        return np.array(rows, np.int64)

    def minmax(self, samples, axes=2, radius=8192):
        st_ = self.ffi.new("lc_cal_minmax_t *")
        self.lib.lc_cal_minmax_init(st_)
        for s in samples:
            self.lib.lc_cal_minmax_add(st_, self.vec(list(s) + [0] * (3 - len(s))))
        out = self.ffi.new("lc_cal_params_t *")
        status = self.lib.lc_cal_minmax_finish(st_, axes, radius, out)
        return status, out

    def ellipse(self, samples, radius=8192):
        st_ = self.ffi.new("lc_cal_ellipse_t *")
        self.lib.lc_cal_ellipse_init(st_)
        adds = [self.lib.lc_cal_ellipse_add(st_, self.vec([x, y, 0])) for x, y in samples]
        out = self.ffi.new("lc_cal_params_t *")
        status = self.lib.lc_cal_ellipse_finish(st_, radius, out)
        return status, out, adds, st_


@pytest.fixture(scope="module")
def cal(library):
    return Cal(library)


def reference_correct(p: CalParams, raw) -> list[int]:
    """out_i = sat16(floor((sum_j m_ij (256 raw_j - off_j) + 2^(s-1)) / 2^s)), s = 23 - (shift mod 16):
    the documented formula in Python integers."""
    s = 23 - (p.shift % 16)
    out = []
    for i in range(3):
        acc = sum(p.matrix[3 * i + j] * (256 * int(raw[j]) - p.offset[j]) for j in range(3))
        out.append(max(-32768, min(32767, (acc + 2 ** (s - 1)) // 2**s)))
    return out


PARAMS = st.builds(
    lambda shift, method, offset, matrix: CalParams(shift=shift, method=method, offset=tuple(offset),
                                                    matrix=tuple(matrix)),
    st.integers(0, 255), st.integers(0, 255), st.lists(st.integers(-2**31, 2**31 - 1), min_size=3, max_size=3),
    st.lists(INT16, min_size=9, max_size=9))


# --- struct, checksum, check -----------------------------------------------------------

def test_identity_defaults(cal):
    c = cal.ffi.new("lc_cal_params_t *")
    cal.lib.lc_cal_params_identity(c)
    assert cal.params(c) == identity_params()
    assert c.checksum == zlib.crc32(struct.pack("<HBB3i9hH", 1, 1, 0, 0, 0, 0, 16384, 0, 0, 0, 16384, 0, 0, 0,
                                                16384, 0))
    assert cal.lib.lc_cal_params_check(c) == STATUS["OK"]
    raw = np.array([[32767, -32768, 0], [-1, 1, 12345], [-32768, 32767, -32768]])
    assert np.array_equal(cal.correct(c, raw), raw)


def test_struct_sizes(cal, library):
    assert cal.ffi.sizeof("lc_cal_params_t") == 40                       # no padding
    on_device = library.manifest["kernels"]["calibration"]["on_device"]
    assert cal.ffi.sizeof("lc_cal_minmax_t") == on_device["minmax"]["state_bytes"]
    assert cal.ffi.sizeof("lc_cal_ellipse_t") == on_device["ellipse"]["state_bytes"]


@given(PARAMS)
def test_checksum_is_crc32_of_the_fields(cal, p):
    c = cal.struct(p)
    assert cal.lib.lc_cal_params_checksum(c) == zlib.crc32(p.checked_bytes())
    cal.lib.lc_cal_params_seal(c)
    assert c.checksum == p.checksum


@pytest.mark.parametrize("change, status", [
    ({}, "OK"),
    ({"version": 2}, "ERR_VERSION"),
    ({"shift": 16}, "ERR_PARAMS"),
    ({"method": METHOD_COUNT}, "ERR_PARAMS"),      # the first unknown method code
    ({"reserved": 1}, "ERR_PARAMS"),
    ({"offset": (2**23 + 1, 0, 0)}, "ERR_PARAMS"),
    ({"offset": (0, 0, -2**23 - 1)}, "ERR_PARAMS"),
    ({"offset": (2**23, -2**23, 0)}, "OK"),
])
def test_check(cal, change, status):
    base = dict(shift=3, method=2, offset=(-47518, -2598, 0), matrix=(26416, 420, 0, 420, 25202, 0, 0, 0, 25798))
    base.update(change)
    p = CalParams(**base)
    assert cal.lib.lc_cal_params_check(cal.struct(p)) == STATUS[status]


def test_check_detects_a_flipped_bit(cal):
    p = CalParams(shift=3, method=2, offset=(-47518, -2598, 0), matrix=(26416, 420, 0, 420, 25202, 0, 0, 0, 25798))
    for field, index in (("matrix", 4), ("offset", 1)):
        c = cal.struct(p)
        getattr(c, field)[index] ^= 1 << 5
        assert cal.lib.lc_cal_params_check(c) == STATUS["ERR_CHECKSUM"]


# --- the correction ----------------------------------------------------------------------

@given(PARAMS, st.lists(st.lists(INT16, min_size=3, max_size=3), min_size=1, max_size=8))
def test_correct_is_the_documented_integer_formula(cal, p, raws):
    """Any struct content (shift used modulo 16), any int16 input: no overflow, exact."""
    got = cal.correct(cal.struct(p), raws)
    assert got.tolist() == [reference_correct(p, r) for r in raws]
    assert np.array_equal(got, correct_model(p, np.array(raws)))


OFFSET_EDGES = [0, 2**23, -2**23, 2**23 + 1, -2**23 - 1, 2**31 - 1, -2**31]


@given(offset=st.lists(st.sampled_from(OFFSET_EDGES) | st.integers(-2**23, 2**23), min_size=3, max_size=3),
       matrix=st.lists(st.sampled_from([-32768, 32767]) | INT16, min_size=9, max_size=9),
       shift=st.integers(0, 15), raws=st.lists(st.lists(st.sampled_from([-32768, 32767]) | INT16, min_size=3,
                                                       max_size=3), min_size=1, max_size=4))
def test_correct_both_paths_at_the_offset_limit(cal, offset, matrix, shift, raws):
    """The 32-bit-product path (every |offset| <= 2^23) and the general one meet at the
    limit: exact on both sides of it, full-scale inputs and matrices included."""
    p = CalParams(shift=shift, method=0, offset=tuple(offset), matrix=tuple(matrix))
    got = cal.correct(cal.struct(p), raws)
    assert got.tolist() == [reference_correct(p, r) for r in raws]


@given(st.floats(-2000, 2000), st.floats(-2000, 2000), st.floats(-500, 500),
       st.floats(0.05, 40.0), st.floats(0.7, 1.4), st.floats(-0.3, 0.3), st.floats(0.5, 2.0),
       st.lists(st.lists(INT16, min_size=3, max_size=3), min_size=1, max_size=8))
def test_correct_within_its_bound_of_the_float_calibration(cal, ox, oy, oz, g, ratio, skew, gz, raws):
    """|C - M (raw - offset)| <= correction_error_bound wherever the output does not saturate."""
    M = g * np.array([[1.0, skew, 0.0], [skew, ratio, 0.0], [0.0, 0.0, gz]])

    class Float:
        method, offset, matrix = "ellipse", (ox, oy, oz), tuple(map(tuple, M))

    p = quantize(Float)
    raws = np.array(raws, float)
    exact = (raws - Float.offset) @ M.T
    got = cal.correct(cal.struct(p), raws).astype(float)
    bound = correction_error_bound(p, Float, float(np.max(np.abs(raws - Float.offset))))
    inside = np.abs(exact) < 32767 - bound
    assert np.all(np.abs(got - exact)[inside] <= bound)
    assert np.all(np.abs(got)[~inside] >= 32767 - 2 * bound - 1)          # saturated side


# --- on-device min/max ---------------------------------------------------------------------

SAMPLES_2D = st.lists(st.tuples(st.integers(-20000, 20000), st.integers(-20000, 20000)), min_size=4, max_size=40)


@given(SAMPLES_2D, st.sampled_from([0, 1, 100, 8192, 16384]))
def test_minmax_c_equals_model_and_float(cal, samples, radius):
    arr = np.array(samples)
    status, c = cal.minmax(samples, 2, radius)
    want_status, want = minmax_finish_model(arr.min(0), arr.max(0), len(arr), 2, radius)
    assert status == STATUS[want_status]
    if want is None:
        return
    assert cal.params(c) == want and c.checksum == want.checksum
    assert cal.lib.lc_cal_params_check(c) == STATUS["OK"]
    try:
        flt = quantize(fit_minmax(arr, None if radius == 0 else radius))
    except CalibrationError:
        return                    # collinear samples: the float fit refuses what min/max can box
    assert want.offset == flt.offset                                       # exact: (max + min) * 128
    if want.shift == flt.shift:
        assert np.max(np.abs(np.array(want.matrix) - np.array(flt.matrix))) <= 1


def test_minmax_3_axes(cal):
    samples = [(100, -50, 20), (300, 150, -80), (200, 40, 60), (150, 0, 10)]
    status, c = cal.minmax(samples, 3, 1000)
    assert status == STATUS["OK"]
    flt = quantize(fit_minmax(np.array(samples, float), 1000))
    assert cal.params(c).offset == flt.offset
    assert np.max(np.abs(np.array(cal.params(c).matrix) - np.array(flt.matrix))) <= 1


@pytest.mark.parametrize("samples, axes, radius, status", [
    ([(1, 2), (3, 4), (5, 1)], 2, 8192, "ERR_TOO_FEW"),
    ([(1, 2), (3, 4), (5, 1), (0, 0)], 4, 8192, "ERR_PARAMS"),
    ([(1, 2), (3, 4), (5, 1), (0, 0)], 2, 16385, "ERR_PARAMS"),
    ([(1, 2), (3, 2), (5, 2), (0, 2)], 2, 8192, "ERR_DEGENERATE"),
    ([(-32768, 0), (32767, 2), (0, 1), (5, 0)], 2, 0, "ERR_RANGE"),      # gain 65535/2: no shift fits
])
def test_minmax_errors(cal, samples, axes, radius, status):
    got, c = cal.minmax(samples, axes, radius)
    assert got == STATUS[status]
    assert c.version == 0 and c.checksum == 0                            # not written on failure


# --- on-device ellipse fit ------------------------------------------------------------------

def thesis_readings(name, seed):
    psi, clean = level_turn_clean(name)
    rng = np.random.default_rng(seed)
    return psi, clean, readings(clean, rng).reshape(-1, 2).astype(int), readings(clean, rng).astype(int)


def assert_agrees_with_float(p: CalParams, samples, radius):
    flt = quantize(fit_ellipse(np.asarray(samples, float), None if radius == 0 else radius, algorithm="thesis-ls"))
    assert p.shift == flt.shift
    assert np.max(np.abs(np.array(p.matrix) - np.array(flt.matrix))) <= 1, (p, flt)
    assert np.max(np.abs(np.array(p.offset) - np.array(flt.offset))) <= 1, (p, flt)


@pytest.mark.parametrize("radius", [0, 8192])
@pytest.mark.parametrize("name", NAMES)
def test_ellipse_on_thesis_readings(cal, name, radius):
    for seed in range(3):
        psi, clean, fit_samples, test_readings = thesis_readings(name, seed)
        status, c, adds, _ = cal.ellipse(fit_samples, radius)
        assert set(adds) == {STATUS["OK"]} and status == STATUS["OK"]
        model_status, model = ellipse_finish_model(ellipse_accumulate(fit_samples)[0], radius)
        assert model_status == "OK" and cal.params(c) == model and c.checksum == model.checksum
        assert cal.lib.lc_cal_params_check(c) == STATUS["OK"]
        assert_agrees_with_float(model, fit_samples, radius)
        # End to end in C: correct each reading of a new turn, average the 10 per position.
        corrected = np.mean([cal.correct(c, np.column_stack([t, np.zeros(len(t))]))[:, :2] for t in test_readings],
                            axis=0)
        assert rms(heading_error_deg(corrected, psi)) <= 0.3


@pytest.mark.parametrize("name", NAMES)
def test_ellipse_without_noise(cal, name):
    """The 24 samples rounded to whole counts (the ADC's resolution) and nothing else:
    the fitted parameters put the exact turn within 0.05 degrees; corrected in C, the
    rounded samples themselves carry their +-0.5 count (<= 0.1 degree)."""
    psi, clean = level_turn_clean(name)
    samples = np.round(clean).astype(int)
    status, c, _, _ = cal.ellipse(samples, 8192)
    assert status == STATUS["OK"]
    p = cal.params(c)
    on_exact = (clean - p.offset_counts[:2]) @ p.gains[:2, :2].T
    assert rms(heading_error_deg(on_exact, psi)) <= 0.05
    got = cal.correct(c, np.column_stack([samples, np.zeros(len(samples))]))[:, :2]
    assert rms(heading_error_deg(got, psi)) <= 0.1


ELLIPSES = st.tuples(
    st.integers(-3000, 3000), st.integers(-3000, 3000),        # centre
    st.floats(30, 1500),                                        # semi-major (counts)
    st.floats(1.0, 4.0),                                        # axis ratio
    st.floats(0.0, math.pi, exclude_max=True),                  # tilt
    st.floats(0.0, 2.0),                                        # noise (counts)
    st.integers(24, 200),                                       # samples
    st.integers(0, 2**32 - 1),
)


@settings(max_examples=60)
@given(ELLIPSES, st.sampled_from([0, 8192, 1000]))
def test_ellipse_random_hard_and_soft_iron(cal, e, radius):
    cx, cy, a, ratio, angle, noise, n, seed = e
    rng = np.random.default_rng(seed)
    b = a / ratio
    c_, s_ = math.cos(angle), math.sin(angle)
    R = np.array([[c_, -s_], [s_, c_]])
    W = R @ np.diag([a, b]) @ R.T
    t = np.sort(rng.uniform(0, 360, n))
    clean = np.array([cx, cy]) + level_field(t, 1.0) @ W.T
    samples = np.round(clean + rng.normal(0, noise, clean.shape)).astype(int)
    status, c, _, _ = cal.ellipse(samples, radius)
    model_status, model = ellipse_finish_model(ellipse_accumulate(samples)[0], radius)
    assert status == STATUS[model_status]
    if model is None:
        # Uniformly random headings can leave a side of a small ellipse uncovered.
        assert model_status in ("ERR_COVERAGE", "ERR_RANGE"), model_status
        return
    assert cal.params(c) == model
    assert_agrees_with_float(model, samples, radius)


def test_ellipse_add_rejects_far_samples(cal):
    samples = [(0, 0), (ELLIPSE_SPAN, 0), (ELLIPSE_SPAN + 1, 0), (0, -ELLIPSE_SPAN - 1), (-ELLIPSE_SPAN, 5)]
    _, _, adds, state = cal.ellipse(samples)
    assert adds == [STATUS[s] for s in ("OK", "OK", "ERR_RANGE", "ERR_RANGE", "OK")]
    assert state.count == 3 and state.rejected == 2


def test_ellipse_worst_case_sums_stay_exact(cal):
    """ELLIPSE_MAX_SAMPLES samples at the corners of the accepted span: every moment at
    its bound; the C sums equal the model's (exact Python integers), the next sample is
    refused, and finish does not misbehave."""
    corners = [(0, 0)] + [(ELLIPSE_SPAN * sx, ELLIPSE_SPAN * sy) for sx in (1, -1) for sy in (1, -1)]
    samples = [corners[0]] + [corners[1 + i % 4] for i in range(ELLIPSE_MAX_SAMPLES - 1)] + [(1, 1)]
    status, c, adds, state = cal.ellipse(samples)
    model_state, model_adds = ellipse_accumulate(samples)
    assert adds[-1] == STATUS["ERR_RANGE"] and adds.count(STATUS["OK"]) == ELLIPSE_MAX_SAMPLES
    assert list(state.moment) == model_state.moments
    assert status == STATUS[ellipse_finish_model(model_state, 8192)[0]]


def _wrap64(v: int) -> int:
    return (v + 2**63) % 2**64 - 2**63


def test_ellipse_add_wraps_a_corrupted_state(cal):
    """A state no run from init can reach (sums at INT64_MAX / INT64_MIN): add is still
    defined and wraps modulo 2^64 (the sanitized suite would flag a signed overflow)."""
    st_ = cal.ffi.new("lc_cal_ellipse_t *")
    cal.lib.lc_cal_ellipse_init(st_)
    start = [2**63 - 1 if i % 2 == 0 else -2**63 for i in range(15)]
    for i, v in enumerate(start):
        st_.moment[i] = v
    st_.count = 7
    u, v = 4095, -4095                                       # reference (0, 0), so u, v are the sample
    assert cal.lib.lc_cal_ellipse_add(st_, cal.vec([u, v, 0])) == STATUS["OK"]
    order = [(p, n - p) for n in range(5) for p in range(n, -1, -1)]     # as documented in lc_cal.h
    assert list(st_.moment) == [_wrap64(s + u**p * v**q) for s, (p, q) in zip(start, order)]
    assert st_.count == 8


def _c_finish_on_state(cal, state: EllipseState, radius: int):
    st_ = cal.ffi.new("lc_cal_ellipse_t *")
    for i, m in enumerate(state.moments):
        st_.moment[i] = m
    st_.reference = list(state.reference)
    st_.min = list(state.lo)
    st_.max = list(state.hi)
    st_.count = state.count
    out = cal.ffi.new("lc_cal_params_t *")
    return cal.lib.lc_cal_ellipse_finish(st_, radius, out), out


INT64 = st.integers(-2**63, 2**63 - 1)


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(NAMES), changes=st.lists(st.tuples(st.integers(0, 14), INT64), max_size=3),
       scale=st.sampled_from([1, 2**20, 2**40]), radius=st.integers(0, 16384))
def test_ellipse_finish_on_a_corrupted_state(cal, name, changes, scale, radius):
    """finish on moment sums no sample run produces (a genuine turn's sums, some replaced or
    multiplied): always a documented status, params written only on OK, and wherever the
    exact-integer model can follow (its re-centred moments fit int64) the same status and
    params bit for bit; the guards of the fit are the model's."""
    _, clean = level_turn_clean(name)
    state, _ = ellipse_accumulate(np.round(clean).astype(int))
    moments = [_wrap64(m * scale) for m in state.moments]
    for i, value in changes:
        moments[i] = value
    corrupted = EllipseState(moments=moments, reference=state.reference, lo=state.lo, hi=state.hi,
                             count=state.count)
    status, c = _c_finish_on_state(cal, corrupted, radius)
    assert status in STATUS.values()
    if status != STATUS["OK"]:
        assert c.version == 0 and c.checksum == 0
    try:
        model_status, model = ellipse_finish_model(corrupted, radius)
    except ModelError:
        return                                               # wrapped re-centring: the C alone defines it
    assert status == STATUS[model_status]
    if model is not None:
        assert cal.params(c) == model


@pytest.mark.parametrize("case", ["too_few", "constant", "line", "half_turn", "radius"])
def test_ellipse_errors(cal, case):
    psi, clean = level_turn_clean("table_5_6")
    samples = np.round(clean).astype(int)
    radius = 8192
    want = {"too_few": {"ERR_TOO_FEW"}, "constant": {"ERR_DEGENERATE"},
            "line": {"ERR_DEGENERATE", "ERR_NOT_ELLIPSE"}, "half_turn": {"ERR_COVERAGE", "ERR_NOT_ELLIPSE",
                                                                           "ERR_DEGENERATE"},
            "radius": {"ERR_PARAMS"}}[case]
    if case == "too_few":
        samples = samples[:5]
    elif case == "constant":
        samples = np.full((24, 2), 17)
    elif case == "line":
        samples = np.column_stack([np.arange(24) * 7, np.arange(24) * 3 - 40])
    elif case == "half_turn":
        samples = samples[:12]
    else:
        radius = 16385
    status, c, _, _ = cal.ellipse(samples, radius)
    assert {k for k, v in STATUS.items() if v == status} <= want
    model_status, _ = ellipse_finish_model(ellipse_accumulate(samples)[0], radius)
    assert STATUS[model_status] == status
    assert c.version == 0 and c.checksum == 0                            # not written on failure
