"""The generated Q15 IIR cascade: its state bounds, its freedom from limit cycles and its
design. The contract every filter keeps (C == oracle, within the bound of the float
design, block == steps, edge signals) is tests/bindings/test_filter_contract.py."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from scipy import signal

from compassgen.design import fixedpoint as fx
from compassgen.design.iir import iir_oracle
from compassgen.design.limit_cycles import check_section
from tests.helpers.signals import int16_arrays

SIGNALS = int16_arrays(300)


def run(library, x):
    library.iir.reset()
    return library.iir.process(x)


def adversarial_for_node(design, node: int, length: int = 200):
    """The input maximising state `node` at the last sample: full scale with the sign
    of the (quantised) impulse response from the input to that node, time-reversed."""
    b, a = np.array([1.0]), np.array([1.0])
    for s in design.sections[: node + 1]:
        b, a = np.convolve(b, s.b_q), np.convolve(a, s.a_q)
    h = fx.impulse_response(b, a, length)
    return np.where(h[::-1] >= 0, 32767, -32768).astype(np.int16)


@pytest.mark.parametrize("node", range(3))
def test_states_stay_within_proven_bound_under_worst_case_input(designs, node):
    d = designs.iir
    if node >= len(d.sections):
        pytest.skip("fewer sections")
    for polarity in (1, -1):
        x = adversarial_for_node(d, node)
        if polarity < 0:
            x = np.where(x > 0, -32768, 32767).astype(np.int16)
        _, states = iir_oracle(d, x, return_states=True)
        peak = int(np.abs(states[:, node]).max())
        bound = d.sections[node].state_bound
        assert peak <= bound <= d.sections[node].state_limit
        # The proof is tight: the worst-case input comes within 1 % of the bound.
        assert peak >= 0.99 * bound - 2


@given(SIGNALS)
def test_no_state_ever_saturates(designs, x):
    _, states = iir_oracle(designs.iir, x, return_states=True)
    assert np.all(np.abs(states).max(axis=0) <= [s.state_limit for s in designs.iir.sections])


def test_zero_input_decays_to_exact_zero_after_any_burst(designs, library):
    """No zero-input limit cycles: after random full-scale bursts the output reaches 0
    and stays there."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        burst = rng.integers(-32768, 32768, rng.integers(1, 40)).astype(np.int16)
        y = run(library, np.r_[burst, np.zeros(300, dtype=np.int16)])
        assert np.all(y[-100:] == 0)


def test_limit_cycle_check_detects_a_real_cycle(designs):
    """The exhaustive check is not vacuous: with round-to-nearest the high-Q section of
    the thesis design has a zero-input cycle, which is why its state truncates."""
    truncated = [s for s in designs.iir.sections if s.quantiser == "toward_zero"]
    assert truncated
    for s in truncated:
        assert not check_section(s.a_int, s.frac_bits, "nearest").free
        assert check_section(s.a_int, s.frac_bits, "toward_zero").free
    assert all(s.limit_cycle_free for s in designs.iir.sections)


def test_design_meets_spec_and_thesis(designs, spec):
    d = designs.iir
    assert d.order == 5
    # Butterworth order selection for 1 dB / 40 dB at 50 / 80 Hz gives exactly 5, with
    # the passband edge at the ripple limit: natural frequency about 54.3 Hz.
    order, wn = signal.buttord(50, 80, 1, 40, fs=200)
    assert order == 5
    assert d.cutoff_hz == pytest.approx(wn, abs=1e-6)
    for figures in (d.float_figures, d.quantised_figures):
        assert figures.passband_ripple_db <= spec.iir.max_passband_ripple_db + 1e-9
        assert figures.stopband_attenuation_db >= spec.iir.min_stopband_attenuation_db
    # Zeros exactly at z = -1 after quantisation (integer numerator patterns).
    for s in d.sections:
        assert s.pattern is not None
        assert np.allclose(np.polyval(s.pattern, -1.0), 0.0)


def test_float_design_equals_scipy_butterworth(designs):
    d = designs.iir
    b, a = signal.butter(d.order, d.cutoff_hz, fs=d.sample_rate_hz)
    x = np.random.default_rng(3).standard_normal(500)
    assert np.allclose(signal.sosfilt(np.asarray(d.sos_float), x), signal.lfilter(b, a, x), atol=1e-10)


def test_manifest_matches_design(designs, library):
    entry = library.manifest["kernels"]["iir"]
    for got, s in zip(entry["fixed_point"]["sections"], designs.iir.sections):
        assert got["b_int"] == list(s.b_int) and got["a_int"] == list(s.a_int)
        assert got["state_quantiser"] == s.quantiser
    assert entry["error_bound_lsb"] == pytest.approx(designs.iir.error_bound_lsb, rel=1e-8)


def test_l1_norm_tail_bound_is_rigorous():
    """l1_norm with a short head still upper-bounds the long sum (the tail bound)."""
    b, a = signal.butter(4, 0.05)  # slow poles: a long tail
    long_sum = np.abs(fx.impulse_response(b, a, 20000)).sum()
    for n in (600, 1000, 4000):
        assert fx.l1_norm(b, a, n) >= long_sum - 1e-12
    assert fx.l1_norm(b, a, 4000) == pytest.approx(long_sum, rel=1e-9)
