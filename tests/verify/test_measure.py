"""The measured C error (compassgen/verify/measure.py) against the proven bounds.

The checks are real: the compiled C is run on the test signals and every observed
|C - clip(float design)| must stay within the bound the design proves, and the FIR
worst-case input must come close to that bound (the bound is tight)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from compassgen.codegen import cfmt
from compassgen.kernels import FAMILIES, REGISTRY
from compassgen.verify import measure

# The families measured against a float reference: those with worst-case signals.
KERNELS = tuple(f.name for f in REGISTRY if f.worst_cases is not None)
# float64 rounding of the reference filters is ~1e-10 LSB; nothing else is allowed.
FLOAT_SLACK_LSB = 1e-9


def test_measure_shape(measured, designs):
    assert set(measured) == set(KERNELS)
    for kind in KERNELS:
        entry = measured[kind]
        for name in measure.SIGNAL_NAMES:
            stats = entry[name]
            assert set(stats) == {"max_abs_error_lsb", "rms_error_lsb", "samples"}
            assert stats["samples"] > 0 and 0.0 <= stats["rms_error_lsb"] <= stats["max_abs_error_lsb"]
        assert entry["random_full_scale"]["samples"] == 20000
        assert entry["chirp"]["samples"] == 4000
        assert entry["bound_lsb"] == getattr(designs, kind).error_bound_lsb
        assert entry["max_abs_error_lsb"] == max(v["max_abs_error_lsb"] for v in entry.values() if isinstance(v, dict))


@pytest.mark.parametrize("kind", KERNELS)
def test_every_signal_within_bound(measured, library, kind):
    entry = measured[kind]
    bound = entry["bound_lsb"]
    assert cfmt.number(bound) == cfmt.number(library.manifest["kernels"][kind]["error_bound_lsb"])
    for name, stats in entry.items():
        if isinstance(stats, dict):
            assert stats["max_abs_error_lsb"] <= bound + FLOAT_SLACK_LSB, (
                f"{kind}/{name}: observed {stats['max_abs_error_lsb']:.6f} LSB > bound {bound:.6f} LSB")
    assert entry["max_abs_error_lsb"] <= bound + FLOAT_SLACK_LSB


def test_fir_worst_case_is_at_least_half_the_bound(measured):
    fir = measured["fir"]
    assert fir["worst_case"]["max_abs_error_lsb"] >= 0.5 * fir["bound_lsb"]


def test_fir_bound_is_attained_when_rounding_is_aligned(measured):
    # One sample of the worst case moved by a few LSB lines the rounding up too.
    fir = measured["fir"]
    assert fir["worst_case_rounding_aligned"]["max_abs_error_lsb"] >= 0.99 * fir["bound_lsb"]


def test_fir_worst_case_realises_the_coefficient_term(designs):
    """The coefficient term counts the output's saturation (design/fir_bound.py): the
    window reaches it in clipped terms, within one rounded coordinate (max |h_q - h|)."""
    fir = designs.fir
    x = measure.fir_worst_case(fir)
    h = np.asarray(fir.taps_float)
    h_q = np.asarray(fir.taps_int, float) / 32768
    slack = float(np.max(np.abs(h_q - h)))

    def realised(window):
        return abs(float(np.clip(h_q @ window, -32768, 32767) - np.clip(h @ window, -32768, 32767)))

    window = x[-fir.taps:][::-1].astype(float)  # x[n-k] at the last sample
    assert fir.coefficient_error_lsb - slack <= realised(window) <= fir.coefficient_error_lsb
    # and every period realises it, not just the last one
    for end in range(fir.taps - 1, len(x), fir.taps):
        assert realised(x[end - fir.taps + 1:end + 1][::-1].astype(float)) >= fir.coefficient_error_lsb - slack


def test_iir_worst_case_realises_the_coefficient_term(designs):
    iir = designs.iir
    x = measure.iir_worst_case(iir).astype(float)
    exact = signal.sosfilt(np.asarray(iir.sos_float), x) - signal.sosfilt(iir.quantised_sos(), x)
    # The bound counts every |x| as 32768; an int16 input reaches 32767 on one side.
    assert 32767 / 32768 * iir.coefficient_error_lsb - 1e-9 <= abs(exact[-1]) <= iir.coefficient_error_lsb + 1e-9


def test_signals_are_int16_and_deterministic(designs):
    a = measure.make_signals(FAMILIES["fir"], designs.fir, 200.0, seed=3)
    b = measure.make_signals(FAMILIES["fir"], designs.fir, 200.0, seed=3)
    c = measure.make_signals(FAMILIES["fir"], designs.fir, 200.0, seed=4)
    for name in a:
        assert a[name].dtype == np.int16 and np.array_equal(a[name], b[name])
    assert not np.array_equal(a["random_full_scale"], c["random_full_scale"])
    assert a["impulse_max"][0] == 32767 and not a["impulse_max"][1:].any()
    assert a["impulse_min"][0] == -32768 and not a["impulse_min"][1:].any()
    assert set(np.unique(a["square_full_scale"])) == {-32768, 32767}
    assert np.abs(a["chirp"]).max() <= 32000
