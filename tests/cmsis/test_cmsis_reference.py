"""Wheel (cmsisdsp 1.10.3) vs bit-exact models vs float references.

See the docstring of tests/helpers/cmsis_reference.py for the CMSIS arithmetic these tests pin down.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy import signal

from tests.helpers.cmsis_reference import (
    cmsis_biquad_df1_q15,
    cmsis_fir_q15,
    model_biquad_df1_q15,
    model_fir_q15,
)

SETTINGS = settings(deadline=None, max_examples=150, suppress_health_check=[HealthCheck.too_slow])

EXTREMES = [-32768, 32767, -32767, 0, 1, -1]
# Mixes the extreme values in often; random int16 otherwise.
q15 = st.one_of(st.sampled_from(EXTREMES), st.integers(-32768, 32767))
# Only extremes, about 2/3 of them -32768: this makes the FIR pair wrap (two adjacent
# -32768 * -32768 products) show up in roughly 15% of the examples, not 1%.
q15_extreme = st.one_of(st.just(-32768), st.sampled_from([-32768, 32767, 0]))
signals = st.lists(q15, min_size=0, max_size=300)
block_sizes = st.one_of(st.sampled_from([1, 3, 4, 5, 64]), st.integers(1, 80))


def _impulse(n: int, pos: int, amp: int) -> np.ndarray:
    x = np.zeros(n, dtype=np.int16)
    x[pos] = amp
    return x


# ---------------------------------------------------------------------------
# FIR: wheel == model
# ---------------------------------------------------------------------------

@SETTINGS
@given(h=st.lists(q15, min_size=1, max_size=48), x=signals, bs=block_sizes)
def test_fir_wheel_matches_model(h, x, bs):
    np.testing.assert_array_equal(cmsis_fir_q15(np.array(h), np.array(x), bs), model_fir_q15(h, x, bs))


@SETTINGS
@given(h=st.lists(q15_extreme, min_size=1, max_size=12),
       x=st.lists(q15_extreme, min_size=1, max_size=200), bs=block_sizes)
def test_fir_wheel_matches_model_extremes(h, x, bs):
    np.testing.assert_array_equal(cmsis_fir_q15(np.array(h), np.array(x), bs), model_fir_q15(h, x, bs))


@SETTINGS
@given(h=st.lists(q15, min_size=1, max_size=40), amp=st.sampled_from([32767, -32767, -32768, 1, -1]),
       pos=st.integers(0, 20), bs=block_sizes)
def test_fir_impulse_response(h, amp, pos, bs):
    # One non-zero sample: y[pos + k] = SSAT16(floor(h[k] * amp / 2^15)), zero elsewhere.
    # This also checks the tap order (no reversal or delay from our side).
    n = pos + len(h) + 10
    x = _impulse(n, pos, amp)
    expected = np.zeros(n, dtype=np.int64)
    expected[pos:pos + len(h)] = np.clip((np.array(h, dtype=np.int64) * amp) >> 15, -32768, 32767)
    np.testing.assert_array_equal(cmsis_fir_q15(np.array(h), x, bs), expected)
    np.testing.assert_array_equal(model_fir_q15(h, x, bs), expected)


def test_fir_coefficient_order_asymmetric():
    # h = [16384, 8192] (0.5, 0.25): y[n] = 0.5 x[n] + 0.25 x[n-1].
    y = cmsis_fir_q15(np.array([16384, 8192]), np.array([1000, 0, 0, 2000, 0]))
    np.testing.assert_array_equal(y, [500, 250, 0, 1000, 500])


@pytest.mark.parametrize("n_taps", [1, 2, 3, 5, 7, 9])
def test_fir_odd_and_short_tap_counts_are_padded_without_delay(n_taps):
    # The wheel drops b[0] or reads past the array for odd numTaps.  Our zero padding
    # must behave like the exact filter with no delay.
    h = np.arange(1, n_taps + 1) * 1000
    x = _impulse(20, 0, 32767)
    expected = np.zeros(20, dtype=np.int64)
    expected[:n_taps] = (h * 32767) >> 15
    np.testing.assert_array_equal(cmsis_fir_q15(h, x, 7), expected)


def test_fir_pair_wrap_quirk():
    # Four taps of -1.0 on a constant -1.0 input: the exact sum 4 * 2^30 saturates to +32767.
    # In the wheel's unrolled loop, none.h's __SMLALD adds (-32768)^2 + (-32768)^2 = 2^31 in
    # int32 first, which wraps to -2^31, so the result is -32768.  The remainder loop (last
    # blockSize % 4 outputs of a call) does not wrap.
    h, x = [-32768] * 4, np.full(6, -32768)
    y = cmsis_fir_q15(np.array(h), x, block_size=6)   # outputs 0..3 unrolled, 4..5 remainder
    np.testing.assert_array_equal(y, [32767, -32768, -32768, -32768, 32767, 32767])
    np.testing.assert_array_equal(model_fir_q15(h, x, 6), y)
    # block_size 3 (< 4) means every output goes through the remainder loop: exact result.
    np.testing.assert_array_equal(cmsis_fir_q15(np.array(h), x, 3), np.full(6, 32767))


def test_fir_rejects_out_of_range_values():
    with pytest.raises(ValueError):
        cmsis_fir_q15(np.array([40000]), np.zeros(4, dtype=np.int16))
    with pytest.raises(ValueError):
        model_fir_q15([1], [-40000])


# ---------------------------------------------------------------------------
# FIR: float reference within the truncation bound
# ---------------------------------------------------------------------------

def _fir_float_check(h, x, bs):
    h = np.asarray(h, dtype=np.int64)
    x = np.asarray(x, dtype=np.int64)
    if x.size == 0:
        return
    y = cmsis_fir_q15(h, x, bs).astype(np.float64)
    # Every partial sum is a multiple of 2^-15 far below 2^53, so lfilter is exact here.
    exact = signal.lfilter(h / 2.0**15, [1.0], x.astype(np.float64))
    # sum|h| < 2^15 means |exact| < 32768: no saturation and no pair wrap (that needs h = -32768).
    # Then y = floor(exact), so 0 <= exact - y < 1 LSB.
    err = exact - y
    assert np.all(err >= 0.0) and np.all(err < 1.0), (err.min(), err.max())


small_fir = st.lists(st.integers(-4000, 4000), min_size=1, max_size=32).filter(
    lambda h: sum(abs(v) for v in h) < 32768)


@SETTINGS
@given(h=small_fir, x=signals, bs=block_sizes)
def test_fir_float_reference_within_floor_bound(h, x, bs):
    _fir_float_check(h, x, bs)


# A couple of fixed random coefficient sets with small L1 norm (< 1.0 in Q15).
_rng = np.random.default_rng(20240601)
FIXED_FIR_SETS = [
    np.round(v / np.abs(v).sum() * 32000).astype(np.int64)
    for v in (_rng.standard_normal(15), _rng.standard_normal(32), signal.firwin(21, 0.2))
]


@pytest.mark.parametrize("h", FIXED_FIR_SETS, ids=["randn15", "randn32", "firwin21"])
@SETTINGS
@given(x=signals, bs=block_sizes)
def test_fir_fixed_small_norm_sets(h, x, bs):
    np.testing.assert_array_equal(cmsis_fir_q15(h, np.array(x), bs), model_fir_q15(h, x, bs))
    _fir_float_check(h, x, bs)


def test_fir_truncation_bias_is_minus_half_lsb():
    # The floor makes CMSIS about 0.5 LSB low on average (round-to-nearest would be about 0).
    rng = np.random.default_rng(7)
    h = FIXED_FIR_SETS[0]
    x = rng.integers(-32768, 32768, 20000)
    y = cmsis_fir_q15(h, x)
    exact = signal.lfilter(h / 2.0**15, [1.0], x.astype(np.float64))
    assert abs(np.mean(exact - y) - 0.5) < 0.02


# ---------------------------------------------------------------------------
# Biquad DF1: wheel == model
# ---------------------------------------------------------------------------

# a1, a2 in scipy convention; -32768 cannot be negated into int16, so it is excluded.
q15_a = st.one_of(st.sampled_from([-32767, 32767, 0, 1, -1]), st.integers(-32767, 32767))
sections_st = st.lists(st.tuples(q15, q15, q15, q15_a, q15_a), min_size=1, max_size=4)


@SETTINGS
@given(sections=sections_st, post_shift=st.integers(0, 15), x=signals, bs=block_sizes)
def test_biquad_wheel_matches_model(sections, post_shift, x, bs):
    np.testing.assert_array_equal(cmsis_biquad_df1_q15(sections, post_shift, x, bs),
                                  model_biquad_df1_q15(sections, post_shift, x))


@SETTINGS
@given(sections=sections_st, post_shift=st.integers(0, 15),
       amp=st.sampled_from([32767, -32767, -32768]), pos=st.integers(0, 10))
def test_biquad_impulse_wheel_matches_model(sections, post_shift, amp, pos):
    x = _impulse(80, pos, amp)
    np.testing.assert_array_equal(cmsis_biquad_df1_q15(sections, post_shift, x),
                                  model_biquad_df1_q15(sections, post_shift, x))


def test_biquad_sign_convention():
    # One pole, scipy a = [1, -0.5] (Q15: a1 = -16384): y[n] = x[n] + 0.5 y[n-1].
    y = cmsis_biquad_df1_q15([(32767, 0, 0, -16384, 0)], 0, _impulse(5, 0, 16384))
    # b0 = 32767/32768: y0 = floor(16384*32767/32768) = 16383, then halve with floor each step.
    np.testing.assert_array_equal(y, [16383, 8191, 4095, 2047, 1023])


def test_biquad_saturated_output_is_fed_back():
    # y[n] = x[n] + 1.0 y[n-1] (post_shift 1, Q14: b0 = 16384 = 1.0, a1 = -16384 = -1.0).
    # The output clips at 32767 and the clipped value is fed back, so it stays at 32767.
    # A wide internal state would keep growing, and one negative input would not bring it
    # back down by the same amount.
    x = np.array([20000, 20000, 20000, -10000, 0])
    y = cmsis_biquad_df1_q15([(16384, 0, 0, -16384, 0)], 1, x)
    np.testing.assert_array_equal(y, [20000, 32767, 32767, 22767, 22767])


def test_biquad_post_shift_15_wraps_before_saturation():
    # post_shift 15: shift 0, acc = 2 * 2^30 = 2^31 is cut to int32 (-2^31) before __SSAT.
    x = np.full(4, -32768)
    sec = [(-32768, -32768, -32768, 0, 0)]
    y = cmsis_biquad_df1_q15(sec, 15, x)
    np.testing.assert_array_equal(y, [32767, -32768, -32768, -32768])
    np.testing.assert_array_equal(model_biquad_df1_q15(sec, 15, x), y)


def test_biquad_rejects_unrepresentable_coefficients():
    with pytest.raises(ValueError):
        cmsis_biquad_df1_q15([(1, 0, 0, -32768, 0)], 0, [0])   # -a1 = 32768
    with pytest.raises(ValueError):
        model_biquad_df1_q15([(1, 0, 0, 0, 0)], 16, [0])        # post_shift out of range


# ---------------------------------------------------------------------------
# Biquad DF1: float reference within the (fed-back) truncation bound
# ---------------------------------------------------------------------------

@st.composite
def stable_sections(draw):
    """1..3 stable sections with small gain, in Q(15 - post_shift)."""
    post_shift = draw(st.integers(1, 2))
    scale = 2.0 ** (15 - post_shift)
    sections = []
    for _ in range(draw(st.integers(1, 3))):
        r = draw(st.floats(0.0, 0.95))
        theta = draw(st.floats(0.0, np.pi))
        a = np.array([1.0, -2 * r * np.cos(theta), r * r])
        b = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
        if not np.any(b):
            b[0] = 1.0
        # Scale b so the section's impulse response has L1 norm 0.9: no stage can clip.
        b *= 0.9 / np.abs(signal.lfilter(b, a, np.r_[1.0, np.zeros(2000)])).sum()
        bq = np.round(b * scale).astype(int)
        aq = np.round(a[1:] * scale).astype(int)
        assume(np.all(np.abs(np.roots(np.r_[scale, aq])) < 0.97))
        sections.append((*bq, *aq))
    return sections, post_shift


@SETTINGS
@given(spec=stable_sections(), x=st.lists(q15, min_size=1, max_size=300))
def test_biquad_float_reference_within_truncation_bound(spec, x):
    sections, post_shift = spec
    scale = 2.0 ** (15 - post_shift)
    xf = np.asarray(x, dtype=np.float64)
    y = cmsis_biquad_df1_q15(sections, post_shift, x).astype(np.float64)

    # Same integer coefficients, but float arithmetic.
    bs = [np.array(s[:3]) / scale for s in sections]
    as_ = [np.r_[1.0, np.array(s[3:]) / scale] for s in sections]

    # Stage k computes y_k = floor(v_k), i.e. y_k = v_k - e_k with 0 <= e_k < 1.  e_k goes
    # through 1/A_k (fed back) and then H_{k+1}..H_K.  Track g_j, the response from each
    # error source j to the current stage's output.  Then y - y_float = -sum_j g_j * e_j,
    # which lies in [-sum_j sum(g_j > 0), sum_j sum(-g_j > 0)].
    imp = np.r_[1.0, np.zeros(3000)]
    gs = []
    stage_float = xf
    for k in range(len(sections)):
        stage_float = signal.lfilter(bs[k], as_[k], stage_float)
        gs = [signal.lfilter(bs[k], as_[k], g) for g in gs] + [signal.lfilter([1.0], as_[k], imp)]
        worst = sum(np.abs(g).sum() for g in gs)
        # No saturation at any stage (float output plus worst error stays in range).
        assume(np.max(np.abs(stage_float)) + worst < 32000)
    lo = -sum(g[g > 0].sum() for g in gs)
    hi = sum(-g[g < 0].sum() for g in gs)

    err = y - stage_float
    tol = 1e-6
    assert np.all(err >= lo - tol) and np.all(err <= hi + tol), (err.min(), err.max(), lo, hi)
