"""Specs that parse but cannot be designed: the error names the field and the reason."""
from __future__ import annotations

import pytest

from compassgen.design.fir import design_fir
from compassgen.design.iir import design_iir
from compassgen.design.spec import FirSpec, IirSpec, SpecError


def fir(**changes):
    base = dict(taps=20, passband_edge_hz=50.0, stopband_edge_hz=80.0, max_passband_ripple_db=1.0,
                window="kaiser", beta=None, cutoff_hz=None)
    return FirSpec(**{**base, **changes})


def iir(**changes):
    base = dict(family="butterworth", order=5, passband_edge_hz=50.0, stopband_edge_hz=80.0,
                max_passband_ripple_db=1.0, min_stopband_attenuation_db=40.0)
    return IirSpec(**{**base, **changes})


def test_iir_order_too_low_names_the_order_and_the_minimum():
    with pytest.raises(SpecError) as err:
        design_iir(iir(order=3), 200.0)
    assert err.value.field == "iir.order"
    assert "use order >= 5" in err.value.reason


def test_iir_auto_order_is_the_minimum():
    assert design_iir(iir(order=None, min_stopband_attenuation_db=20.0), 200.0).order == 3


def test_fir_ripple_unreachable_names_the_ripple_field():
    # Two taps cannot hold 0.01 dB ripple over 0..90 % of Nyquist.
    with pytest.raises(SpecError) as err:
        design_fir(fir(taps=2, passband_edge_hz=90.0, stopband_edge_hz=95.0, max_passband_ripple_db=0.01), 200.0)
    assert err.value.field == "fir.max_passband_ripple_db"


def test_fir_given_beta_and_cutoff_are_used_as_given():
    d = design_fir(fir(beta=4.0, cutoff_hz=62.0), 200.0)
    assert d.beta == 4.0 and d.cutoff_hz == 62.0
    assert "given" in d.choice


@pytest.mark.parametrize("taps", [3, 7, 21, 64])
def test_other_tap_counts_design_and_prove(taps):
    d = design_fir(fir(taps=taps, max_passband_ripple_db=3.0), 200.0)
    assert d.acc_max_abs <= 2**31 - 1
    assert d.error_bound_lsb >= 0.5


@pytest.mark.parametrize("order", [1, 2, 4, 6, 8])
def test_other_iir_orders_design_and_prove(order):
    d = design_iir(iir(order=order, min_stopband_attenuation_db=1.5), 200.0)
    assert len(d.sections) == (order + 1) // 2
    assert all(s.state_bound <= s.state_limit for s in d.sections)
    assert all(s.limit_cycle_free for s in d.sections)


def test_iir_auto_order_above_the_supported_maximum_is_an_error():
    with pytest.raises(SpecError) as err:
        design_iir(iir(order=None, passband_edge_hz=50.0, stopband_edge_hz=60.0, min_stopband_attenuation_db=80.0), 200.0)
    assert err.value.field == "iir.order"
    assert "above the supported 10" in err.value.reason
