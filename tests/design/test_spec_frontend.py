"""The spec's [setreset] and [accelerometer] tables: thesis values, defaults, implied
tables, errors that name the field, and what the designs make of them."""
from __future__ import annotations

import copy

import pytest

from compassgen.design.frame import design_frame
from compassgen.design.setreset import design_setreset
from compassgen.design.spec import AccelerometerSpec, SetResetSpec, SpecError, load_spec, parse_spec, spec_to_dict
from compassgen.design.spec_templates import THESIS


def spec_with(**tables):
    data = copy.deepcopy(THESIS.values)
    for name, value in tables.items():
        if value is None:
            data.pop(name, None)
        else:
            data[name] = value
    return data


def test_thesis_values():
    spec = load_spec()
    assert spec.setreset == SetResetSpec(pulse_interval=5, estimate_shift=2, max_drift_counts_per_s=6.5536)
    assert spec.accelerometer == AccelerometerSpec(counts_per_g=256.0, corrected_counts_per_g=8192,
                                                   max_gain_error=0.15, max_cross_axis=0.05, max_alignment_deg=10.0)


def test_setreset_is_optional_and_accelerometer_implied_by_compass():
    spec = parse_spec(spec_with(setreset=None, accelerometer=None))
    assert spec.setreset is None
    assert spec.accelerometer == AccelerometerSpec(8192.0, 8192, 0.2, 0.05, 10.0)
    no_compass = spec_with(setreset=None, accelerometer=None, compass=None)
    assert parse_spec(no_compass).accelerometer is None
    assert parse_spec(spec_to_dict(spec)) == spec


@pytest.mark.parametrize("table, key, value, words", [
    ("setreset", "pulse_interval", 0, "setreset.pulse_interval"),
    ("setreset", "estimate_shift", 11, "an integer from 0 to 10"),
    ("setreset", "max_drift_counts_per_s", -1.0, "at least 0"),
    ("setreset", "pulse_intervall", 3, "did you mean 'pulse_interval'"),
    ("accelerometer", "counts_per_g", 0.0, "accelerometer.counts_per_g"),
    ("accelerometer", "corrected_counts_per_g", 20000, "an integer from 1 to 16384"),
    ("accelerometer", "max_gain_error", 1.0, "< 1"),
    ("accelerometer", "max_alignment_deg", 60.0, "<= 45.0"),
])
def test_bad_values_name_the_field(table, key, value, words):
    data = spec_with()
    data[table][key] = value
    with pytest.raises(SpecError) as err:
        parse_spec(data)
    assert words in str(err.value)


def test_designs_follow_the_spec(designs):
    sr = designs["setreset"]
    assert sr.estimate_shift == 2 and sr.pulse_interval == 5
    # D = 6.5536 counts/s x 5 samples / 200 Hz
    assert sr.drift_per_pair_counts == pytest.approx(0.16384)
    assert sr.tracking_bound_counts == pytest.approx(0.16384 * 4)
    fast = design_setreset(SetResetSpec(1, 0, 100.0), 200.0)
    assert fast.tracking_bound_counts == pytest.approx(0.5) and fast.rounding_bound_counts == 0.0
    frame = designs["frame"]
    assert frame.nominal_gain == 32.0
    # gain limits in d 2^shift: (1 -+ 0.15) x 32 x 2^15
    assert frame.gain_lo == 891290 and frame.gain_hi == 1205862
    loose = design_frame(designs["heading"].mag_map, designs["heading"].accel_map,
                         AccelerometerSpec(8192.0, 8192, 0.5, 0.1, 45.0))
    assert loose.gain_lo == 16384 and loose.cross_q == 6554     # (1 - 0.5) x 1 x 2^15; round(0.1 x 2^16)
