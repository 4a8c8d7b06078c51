"""The generated Q15 FIR: its worst cases, its accumulator proof and its design.
The contract every filter keeps (C == oracle, within the bound of the float design,
block == steps, edge signals) is tests/bindings/test_filter_contract.py."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from compassgen.design.fir import fir_oracle


def run(library, x):
    library.fir.reset()
    return library.fir.process(x)


def worst_case_input(design, sign: int):
    """The input whose last N samples reach the coefficient term of the bound (the
    design's worst window, design/fir_bound.py), or its mirror image: the bound is tight."""
    window = np.asarray(design.worst_window, np.int64)            # x[n-k] for k = 0..N-1
    window = np.clip(sign * window, -32768, 32767)
    return window[::-1].astype(np.int16)                          # time order


@pytest.mark.parametrize("sign", [1, -1])
def test_worst_case_input_reaches_the_coefficient_bound(designs, library, sign):
    d = designs.fir
    x = worst_case_input(d, sign)
    y = run(library, x)
    exact = float(np.clip(np.dot(np.asarray(d.taps_float), x[::-1].astype(float)), -32768, 32767))
    error = abs(int(y[-1]) - exact)
    # Observed error within the bound, and the bound no more than 1 LSB above what
    # this input achieves: the coefficient term is attained, rounding varies.
    assert error <= d.error_bound_lsb
    assert error >= d.coefficient_error_lsb - 0.5


def test_accumulator_proof_is_attained_without_overflow(designs, library):
    """x = -32768 * sign(h) drives |acc| to the proven maximum; the C (32-bit) still
    equals the 64-bit oracle there."""
    d = designs.fir
    taps = np.asarray(d.taps_int)
    window = np.where(taps > 0, -32768, 32767)
    x = window[::-1].astype(np.int16)
    acc = int(np.dot(taps.astype(np.int64), window.astype(np.int64)))
    assert abs(acc) + 2**14 <= d.acc_max_abs <= 2**31 - 1
    assert abs(acc) > 0.99 * (d.acc_max_abs - 2**14)  # the bound is (almost) reached
    assert np.array_equal(run(library, x), fir_oracle(d, x))


def test_design_meets_spec_and_thesis(designs, spec):
    d = designs.fir
    assert d.taps == spec.fir.taps == 20
    assert d.symmetric, "linear phase: Q15 taps must stay symmetric"
    for figures in (d.float_figures, d.quantised_figures):
        assert figures.passband_ripple_db <= spec.fir.max_passband_ripple_db
        # The scan of cutoff and beta "gives about 60 dB" for 20 taps.
        assert figures.stopband_attenuation_db >= 60.0
    assert spec.fir.passband_edge_hz < d.cutoff_hz < spec.fir.stopband_edge_hz
    # Unit DC gain within one Q15 step per tap.
    assert abs(sum(d.taps_int) - 32768) <= d.taps / 2


def test_scan_is_the_best_on_a_finer_independent_grid(designs, spec):
    """No (cutoff, beta) on an independent grid beats the chosen design's attenuation
    by more than 0.1 dB while meeting the ripple limit."""
    from compassgen.design.response import figures, magnitude_fir

    d = designs.fir
    fs = d.sample_rate_hz
    best = d.float_figures.stopband_attenuation_db
    for fc in np.linspace(55, 65, 21):
        for beta in np.linspace(4.5, 7.5, 13):
            h = signal.firwin(d.taps, fc, window=("kaiser", beta), fs=fs)
            f = figures(magnitude_fir(h, fs), fs, spec.fir.passband_edge_hz, spec.fir.stopband_edge_hz)
            if f.passband_ripple_db <= spec.fir.max_passband_ripple_db:
                assert f.stopband_attenuation_db <= best + 0.1


def test_manifest_matches_design(designs, library):
    entry = library.manifest["kernels"]["fir"]
    assert entry["fixed_point"]["coefficients_int"] == list(designs.fir.taps_int)
    assert entry["error_bound_lsb"] == pytest.approx(designs.fir.error_bound_lsb, rel=1e-8)
    assert entry["fixed_point"]["accumulator_max_abs"] == designs.fir.acc_max_abs


@pytest.mark.parametrize("bad", [np.array([32768]), np.array([-32769]), np.array([0.5]), np.zeros((2, 2), int)])
def test_binding_rejects_bad_arrays(library, bad):
    with pytest.raises((ValueError, TypeError)):
        library.fir.process(bad)


def test_empty_input(designs, library):
    empty = np.zeros(0, dtype=np.int16)
    assert len(run(library, empty)) == 0 and len(fir_oracle(designs.fir, empty)) == 0
