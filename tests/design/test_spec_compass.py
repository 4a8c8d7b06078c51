"""[compass] spec validation: the chains name filters the spec defines."""
from __future__ import annotations

import pytest

from compassgen.design.spec import SpecError, load_spec, parse_spec, spec_to_dict


def spec_with(compass, heading=True, smoothing=None):
    data = {"library": {"prefix": "lc"}, "sampling": {"rate_hz": 200.0},
            "smoothing": smoothing or {"median": {"window": 3}}, "compass": compass}
    if heading:
        data["heading"] = {}
    return data


def test_default_spec_chains():
    spec = load_spec()
    # the thesis describes the block form of its median-average (docs/thesis.md, section 4.2.5)
    assert spec.compass.mag_filters == ("median_average_block",) == spec.compass.accel_filters
    assert parse_spec(spec_to_dict(spec)) == spec


@pytest.mark.parametrize("compass,heading,field,phrase", [
    ({"mag_filters": ["fir"]}, True, "compass.mag_filters", "'fir' is not a filter of this spec"),
    ({"accel_filters": ["median", "median"]}, True, "compass.accel_filters", "appears twice"),
    ({"mag_filters": "median"}, True, "compass.mag_filters", "must be a list"),
    ({"mag_filters": [3]}, True, "compass.mag_filters", "must be a list"),
    ({"mag_filters": ["median"] * 5}, True, "compass.mag_filters", "at most 4"),
    ({"mag_filter": ["median"]}, True, "compass.mag_filter", "did you mean 'mag_filters'"),
    ({"mag_filters": ["median"]}, False, "compass", "add a [heading] table"),
])
def test_bad_compass_specs(compass, heading, field, phrase):
    with pytest.raises(SpecError) as err:
        parse_spec(spec_with(compass, heading))
    assert err.value.field == field
    assert phrase in err.value.reason
