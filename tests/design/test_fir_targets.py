"""The FIR by target and with exact DC (issue 14): taps = "auto" with
fir.min_stopband_attenuation_db, errors that name the count that would do, the
accumulator limit, taps summing to exactly 2^15 and what that gives in the C."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

from compassgen.design import fixedpoint as fx
from compassgen.design.fir import design_fir, exact_dc_taps
from compassgen.design.spec import FirSpec, SpecError, parse_spec


def fir(**changes) -> FirSpec:
    base = dict(taps=None, passband_edge_hz=5.0, stopband_edge_hz=20.0, max_passband_ripple_db=1.0,
                window="kaiser", beta=None, cutoff_hz=None, min_stopband_attenuation_db=40.0)
    return FirSpec(**{**base, **changes})


def test_committed_fir_holds_every_constant_exactly(designs, library):
    d = designs.fir
    assert sum(d.taps_int) == 32768 and library.manifest["kernels"]["fir"]["dc"]["exact"]
    x = np.repeat(np.arange(-32768, 32768, dtype=np.int64), d.taps + 4)
    library.fir.reset()
    y = library.fir.process(x.astype(np.int16)).astype(np.int64).reshape(65536, d.taps + 4)
    assert np.array_equal(y[:, d.dc_settling_samples:], np.repeat(np.arange(-32768, 32768)[:, None], 5, axis=1))


def test_thesis_fir_keeps_its_attenuation_with_exact_dc(designs):
    """The DC adjustment keeps the quantised attenuation at least what plain rounding of
    the same taps gives (62.37 dB; exact DC costs coefficient error instead)."""
    d = designs.fir
    rounded = np.asarray(fx.quantize(d.taps_float, 15), float) / 32768
    from compassgen.design.response import figures, magnitude_fir

    plain = figures(magnitude_fir(rounded, 200.0), 200.0, 50.0, 80.0)
    assert d.quantised_figures.stopband_attenuation_db >= plain.stopband_attenuation_db
    assert d.quantised_figures.passband_ripple_db <= 1.0


def test_auto_taps_is_the_fewest_meeting_the_target():
    d = design_fir(fir(), 100.0)
    assert d.quantised_figures.stopband_attenuation_db >= 40.0
    assert d.quantised_figures.passband_ripple_db <= 1.0
    assert "auto" in d.taps_choice and "Kaiser" in d.taps_choice
    for shorter in (d.taps - 1, d.taps - 2):
        try:
            other = design_fir(fir(taps=shorter, min_stopband_attenuation_db=None), 100.0)
        except SpecError:
            continue
        assert (other.quantised_figures.stopband_attenuation_db < 40.0
                or other.quantised_figures.passband_ripple_db > 1.0)


def test_given_taps_short_of_the_target_name_the_fewest_that_do():
    with pytest.raises(SpecError) as err:
        design_fir(fir(taps=3), 100.0)
    fewest = design_fir(fir(), 100.0).taps
    assert err.value.field == "fir.taps"
    assert "3 taps reach" in err.value.reason and f"the fewest that do: {fewest}" in err.value.reason


def test_auto_taps_without_a_target_is_a_spec_error():
    with pytest.raises(SpecError) as err:
        parse_spec({"library": {"prefix": "lc"}, "sampling": {"rate_hz": 100.0},
                    "fir": {"taps": "auto", "passband_edge_hz": 5.0, "stopband_edge_hz": 20.0}})
    assert err.value.field == "fir.taps" and "min_stopband_attenuation_db" in err.value.reason


def test_an_unreachable_target_is_an_error_naming_it():
    with pytest.raises(SpecError) as err:
        design_fir(fir(passband_edge_hz=5.0, stopband_edge_hz=5.5, min_stopband_attenuation_db=60.0), 100.0)
    assert err.value.field == "fir.min_stopband_attenuation_db" and "256" in err.value.reason


def test_accumulator_overflow_names_the_largest_count_that_fits():
    spec = fir(taps=256, passband_edge_hz=40.0, stopband_edge_hz=45.0, min_stopband_attenuation_db=None)
    with pytest.raises(SpecError) as err:
        design_fir(spec, 100.0)
    assert err.value.field == "fir.taps" and "overflows a 32-bit accumulator" in err.value.reason
    limit = int(err.value.reason.split("accumulator; ")[1].split()[0])
    assert limit < 256
    fits = design_fir(fir(taps=limit, passband_edge_hz=40.0, stopband_edge_hz=45.0, min_stopband_attenuation_db=None),
                      100.0)
    assert fits.acc_max_abs <= 2**31 - 1


def test_the_clipped_coefficient_term_is_below_the_plain_sup_and_attained(designs):
    """With taps summing to 2^15 the plain sup |sum (h_q - h) x| is reached only by a
    window whose output saturates; the bound counts the saturation (design/fir_bound.py):
    it is below the plain sup, and the design's worst window reaches it (in range)."""
    d = designs.fir
    h, h_q = np.asarray(d.taps_float), np.asarray(d.taps_int) / 32768.0
    plain = fx.sup_abs_linear_int16(h_q - h)
    assert d.coefficient_error_lsb < plain
    window = np.asarray(d.worst_window, float)
    assert -32768 - 1 <= h @ window <= 32767 + 1
    assert abs((h_q - h) @ window) >= d.coefficient_error_lsb - np.max(np.abs(h_q - h))


TAPS = st.integers(3, 80).flatmap(lambda n: st.tuples(st.just(n), st.floats(0.02, 0.45), st.floats(0.0, 12.0)))


@given(TAPS)
def test_exact_dc_taps_sum_to_2_15_and_stay_symmetric(params):
    n, cutoff, beta = params
    h = signal.firwin(n, cutoff, window=("kaiser", beta), fs=1.0)
    ints = exact_dc_taps(h)
    assert sum(ints) == 32768
    assert list(ints) == list(ints)[::-1]
    rounded = np.asarray(fx.quantize(h, 15))
    assert np.max(np.abs(np.asarray(ints) - rounded)) <= 1        # one LSB per tap at most
