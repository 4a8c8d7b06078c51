"""[atan2], [heading] and [declination] spec validation: every bad field is named."""
from __future__ import annotations

import datetime
import math

import pytest

from compassgen.design.spec import (
    Atan2Spec,
    DeclinationSpec,
    HeadingSpec,
    SpecError,
    load_spec,
    parse_spec,
    spec_to_dict,
)


def spec_with(**tables):
    data = {"library": {"prefix": "lc"}, "sampling": {"rate_hz": 200.0}}
    data.update(tables)
    return data


def test_default_spec_tables():
    spec = load_spec()
    assert spec.atan2 == Atan2Spec(max_error_deg=0.006, method="auto", max_table_bytes=512)
    assert spec.heading == HeadingSpec(mag_axes=("+x", "+y", "+z"), accel_axes=("+x", "+y", "+z"),
                                       max_error_deg_by_tilt=((60.0, 0.05), (85.0, 0.2)))
    # Thesis Table 5-4: Chengdu, 1 deg W (east positive).
    assert spec.declination.degrees == -1.0


def test_heading_alone_gets_atan2_and_zero_declination():
    spec = parse_spec(spec_with(heading={}))
    assert spec.fir is None and spec.atan2 == Atan2Spec(0.006, "auto", 512)
    assert spec.declination.degrees == 0.0
    assert spec.heading.max_error_deg_by_tilt == ((60.0, 0.05), (85.0, 0.2))


def test_atan2_alone_is_valid():
    spec = parse_spec(spec_with(atan2={"method": "table"}))
    assert spec.heading is None and spec.declination is None and spec.atan2.method == "table"


def test_location_declination_and_round_trips():
    loc = {"latitude_deg": 30.67, "longitude_deg": 104.06, "date": datetime.date(2017, 6, 1)}
    spec = parse_spec(spec_with(heading={"mag_axes": ["-y", "+x", "+z"]}, declination=loc))
    assert spec.declination == DeclinationSpec(None, 30.67, 104.06, 0.0, datetime.date(2017, 6, 1), "auto")
    d = spec_to_dict(spec)
    assert d["declination"]["date"] == "2017-06-01"          # JSON-able
    assert parse_spec(d) == spec and spec_to_dict(parse_spec(d)) == d
    default = load_spec()
    assert parse_spec(spec_to_dict(default)) == default
    # An ISO string date is accepted as well as a TOML date.
    loc["date"] = "2017-06-01"
    assert parse_spec(spec_with(heading={}, declination=loc)).declination.date == datetime.date(2017, 6, 1)


def test_toml_date_from_file(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[library]\nprefix = "lc"\n[sampling]\nrate_hz = 100\n[heading]\n'
                 '[declination]\nlatitude_deg = 50.3\nlongitude_deg = 18.7\ndate = 2016-03-01\n')
    assert load_spec(p).declination.date == datetime.date(2016, 3, 1)


LOC = {"latitude_deg": 30.0, "longitude_deg": 104.0, "date": "2017-06-01"}

BAD = [
    # [atan2]
    ("atan2-error-zero", {"atan2": {"max_error_deg": 0.0}}, "atan2.max_error_deg", "must be > 0"),
    ("atan2-error-big", {"atan2": {"max_error_deg": 2}}, "atan2.max_error_deg", "<= 1.0 deg"),
    ("atan2-error-nan", {"atan2": {"max_error_deg": math.nan}}, "atan2.max_error_deg", "finite"),
    ("atan2-method", {"atan2": {"method": "cordic"}}, "atan2.method", "allowed: 'auto', 'table', 'polynomial'"),
    ("atan2-bytes-neg", {"atan2": {"max_table_bytes": -1}}, "atan2.max_table_bytes", "from 0 to 65536"),
    ("atan2-bytes-float", {"atan2": {"max_table_bytes": 512.0}}, "atan2.max_table_bytes", "got float"),
    ("atan2-typo", {"atan2": {"max_eror_deg": 0.01}}, "atan2.max_eror_deg", "did you mean 'max_error_deg'"),
    # [heading] axes
    ("axes-two", {"heading": {"mag_axes": ["+x", "+y"]}}, "heading.mag_axes", "three signed sensor axes"),
    ("axes-string", {"heading": {"accel_axes": "+x+y+z"}}, "heading.accel_axes", "three signed sensor axes"),
    ("axes-unsigned", {"heading": {"mag_axes": ["x", "+y", "+z"]}}, "heading.mag_axes", "not a signed axis"),
    ("axes-bad-letter", {"heading": {"accel_axes": ["+x", "+y", "+w"]}}, "heading.accel_axes", "not a signed axis"),
    ("axes-repeat", {"heading": {"mag_axes": ["+x", "-x", "+z"]}}, "heading.mag_axes", "exactly once"),
    # [heading] targets
    ("targets-empty", {"heading": {"max_error_deg_by_tilt": []}}, "heading.max_error_deg_by_tilt", "pairs"),
    ("targets-flat", {"heading": {"max_error_deg_by_tilt": [60, 0.05]}}, "heading.max_error_deg_by_tilt",
     "entry 0 must be a [tilt_deg, max_error_deg] pair"),
    ("targets-tilt", {"heading": {"max_error_deg_by_tilt": [[0, 0.05]]}}, "heading.max_error_deg_by_tilt",
     "tilt 0.0 deg must be > 0"),
    ("targets-error", {"heading": {"max_error_deg_by_tilt": [[60, -1]]}}, "heading.max_error_deg_by_tilt",
     "max error -1.0 deg must be > 0"),
    ("targets-order", {"heading": {"max_error_deg_by_tilt": [[85, 0.2], [60, 0.05]]}},
     "heading.max_error_deg_by_tilt", "tilts must increase"),
    ("targets-type", {"heading": {"max_error_deg_by_tilt": [["60", 0.05]]}}, "heading.max_error_deg_by_tilt",
     "must be a number"),
    ("heading-typo", {"heading": {"mag_axis": ["+x", "+y", "+z"]}}, "heading.mag_axis", "did you mean 'mag_axes'"),
    # [declination]
    ("decl-without-heading", {"fir": {"taps": 20, "passband_edge_hz": 50.0, "stopband_edge_hz": 80.0},
                              "declination": {"degrees": 1.0}}, "declination", "add a [heading] table"),
    ("decl-both", {"heading": {}, "declination": {"degrees": 1.0, "latitude_deg": 3.0}},
     "declination.latitude_deg", "not both"),
    ("decl-range", {"heading": {}, "declination": {"degrees": 200.0}}, "declination.degrees", "[-180, 180]"),
    ("decl-string", {"heading": {}, "declination": {"degrees": "1W"}}, "declination.degrees", "must be a number"),
    ("decl-empty", {"heading": {}, "declination": {}}, "declination", "give declination.degrees"),
    ("decl-no-lon", {"heading": {}, "declination": {"latitude_deg": 30.0, "date": "2017-06-01"}},
     "declination.longitude_deg", "missing"),
    ("decl-no-date", {"heading": {}, "declination": {"latitude_deg": 30.0, "longitude_deg": 1.0}},
     "declination.date", "missing"),
    ("decl-lat", {"heading": {}, "declination": {**LOC, "latitude_deg": 91.0}}, "declination.latitude_deg",
     "[-90, 90]"),
    ("decl-lon", {"heading": {}, "declination": {**LOC, "longitude_deg": -181.0}}, "declination.longitude_deg",
     "[-180, 180]"),
    ("decl-alt", {"heading": {}, "declination": {**LOC, "altitude_km": 900.0}}, "declination.altitude_km",
     "WMM's range"),
    ("decl-date-text", {"heading": {}, "declination": {**LOC, "date": "June 2017"}}, "declination.date",
     "must be a date"),
    ("decl-date-datetime", {"heading": {}, "declination": {**LOC, "date": datetime.datetime(2017, 6, 1, 12)}},
     "declination.date", "must be a date"),
    ("decl-model", {"heading": {}, "declination": {**LOC, "model": "IGRF13"}}, "declination.model",
     "allowed: 'auto'"),
    ("decl-typo", {"heading": {}, "declination": {"degree": 1.0}}, "declination.degree", "did you mean 'degrees'"),
]


def test_bad_cases_are_distinct():
    ids = [case[0] for case in BAD]
    assert len(set(ids)) == len(ids)


@pytest.mark.parametrize("tables, field, phrase", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_spec(tables, field, phrase):
    with pytest.raises(SpecError) as info:
        parse_spec(spec_with(**tables), source="bad.toml")
    assert info.value.field == field
    assert phrase in info.value.reason
    assert str(info.value).startswith(f"bad.toml: {field}: ")


@pytest.mark.parametrize("tables, field, phrase", [
    # Checked by the design step (it needs the WMM / the error proofs), still naming the field.
    ({"heading": {}, "declination": {**LOC, "date": "2009-06-01"}}, "declination.date", "outside the WMM"),
    ({"heading": {}, "declination": {**LOC, "date": "2031-01-01"}}, "declination.date", "outside the WMM"),
    ({"atan2": {"max_error_deg": 0.003}}, "atan2.max_error_deg", "cannot be met"),
    ({"atan2": {"method": "table", "max_table_bytes": 100}}, "atan2.max_table_bytes", "too small"),
    ({"atan2": {"method": "polynomial", "max_error_deg": 0.0035}}, "atan2.max_error_deg", "cannot be met"),
    ({"heading": {"max_error_deg_by_tilt": [[60, 0.001]]}}, "heading.max_error_deg_by_tilt", "above the target"),
], ids=["date-before-wmm", "date-after-wmm", "atan2-too-tight", "table-budget", "poly-too-tight",
        "heading-too-tight"])
def test_bad_spec_found_at_design_time(tables, field, phrase):
    from compassgen.pipeline import design_library

    with pytest.raises(SpecError) as info:
        design_library(parse_spec(spec_with(**tables)))
    assert info.value.field == field
    assert phrase in info.value.reason
