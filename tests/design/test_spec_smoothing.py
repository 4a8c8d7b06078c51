"""[smoothing] spec validation: each bad field is named in the error."""
from __future__ import annotations

import pytest

from compassgen.design.spec import SpecError, load_spec, parse_spec, spec_to_dict


def spec_with(smoothing):
    return {"library": {"prefix": "lc"}, "sampling": {"rate_hz": 200.0}, "smoothing": smoothing}


def test_default_spec_has_all_thesis_filters():
    kinds = [f.kind for f in load_spec().smoothing]
    assert kinds == ["limit", "median", "mean", "median_average", "moving_average", "median_average_block"]


def test_round_trip():
    spec = load_spec()
    assert parse_spec(spec_to_dict(spec)) == spec


def test_smoothing_alone_is_a_valid_spec():
    spec = parse_spec(spec_with({"median": {"window": 3}}))
    assert spec.fir is None and spec.iir is None and spec.smoothing[0].window == 3


@pytest.mark.parametrize("table,field,phrase", [
    ({"medain": {"window": 3}}, "smoothing.medain", "did you mean 'median'"),
    ({"median": 3}, "smoothing.median", "must be a table"),
    ({"median": {}}, "smoothing.median.window", "missing"),
    ({"median": {"window": 0}}, "smoothing.median.window", "from 1 to 255"),
    ({"median": {"window": 256}}, "smoothing.median.window", "from 1 to 255"),
    ({"median_average": {"window": 2}}, "smoothing.median_average.window", "from 3 to 255"),
    ({"mean": {"window": 4.0}}, "smoothing.mean.window", "integer"),
    ({"moving_average": {"window": True}}, "smoothing.moving_average.window", "integer"),
    ({"moving_average": {"windows": 4}}, "smoothing.moving_average.windows", "did you mean 'window'"),
    ({"limit": {}}, "smoothing.limit.threshold", "missing"),
    ({"limit": {"threshold": -1}}, "smoothing.limit.threshold", "from 0 to 65535"),
    ({"limit": {"threshold": 10, "max_rejects": 70000}}, "smoothing.limit.max_rejects", "from 0 to 65535"),
    ({"limit": {"threshold": 10, "window": 3}}, "smoothing.limit.window", "unknown key"),
])
def test_bad_smoothing_specs(table, field, phrase):
    with pytest.raises(SpecError) as err:
        parse_spec(spec_with(table))
    assert err.value.field == field
    assert phrase in err.value.reason
