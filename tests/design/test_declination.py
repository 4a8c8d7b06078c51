"""Declination from the spec or from the World Magnetic Model, baked into the true heading.

Expected values are NOAA's published WMM test values (WMM2015v2testvalues.pdf and
WMM2020testvalues.pdf, NCEI; declination D and inclination I printed to 0.01 deg), not
values computed by the package under test.
"""
from __future__ import annotations

import datetime

import numpy as np
import pytest

from compassgen.pipeline import variant_library
from compassgen.design.declination import decimal_year, design_declination, wmm_field
from compassgen.design.spec import DeclinationSpec, SpecError

# (decimal year, altitude km, latitude, longitude, I deg, D deg, model NOAA's table is for)
NOAA = [
    (2015.0, 0, 80, 0, 83.03, -3.90, "WMM2015v2"),
    (2015.0, 0, 0, 120, -15.86, 0.55, "WMM2015v2"),
    (2015.0, 0, -80, 240, -72.40, 69.81, "WMM2015v2"),
    (2015.0, 100, 80, 0, 83.08, -4.32, "WMM2015v2"),
    (2017.5, 0, 80, 0, 83.08, -2.59, "WMM2015v2"),
    (2017.5, 0, 0, 120, -15.63, 0.37, "WMM2015v2"),
    (2017.5, 0, -80, 240, -72.30, 69.59, "WMM2015v2"),
    (2017.5, 100, 0, 120, -15.75, 0.36, "WMM2015v2"),
    (2020.0, 0, 80, 0, 83.14, -1.28, "WMM2020"),
    (2020.0, 0, 0, 120, -15.42, 0.16, "WMM2020"),
    (2020.0, 0, -80, 240, -72.20, 69.36, "WMM2020"),
    (2022.5, 0, 80, 0, 83.19, 0.01, "WMM2020"),
    (2022.5, 0, 0, 120, -15.24, -0.06, "WMM2020"),
    (2022.5, 100, -80, 240, -72.27, 68.55, "WMM2020"),
]
# NOAA prints two decimals: the model value is within 0.005 deg of it (plus float noise).
PRINT_TOL = 0.005 + 1e-6


@pytest.mark.parametrize("year, alt, lat, lon, inc, dec, model", NOAA)
def test_wmm_against_noaa_test_values(year, alt, lat, lon, inc, dec, model):
    lon = lon - 360 if lon > 180 else lon
    geo, result = wmm_field(lat, lon, alt, year)          # "auto" picks the release by date
    assert geo.model.replace("-", "") == model
    assert abs(result.d - dec) <= PRINT_TOL
    assert abs(result.i - inc) <= PRINT_TOL


@pytest.mark.parametrize("date, expected", [
    (datetime.date(2017, 1, 1), 2017.0),
    (datetime.date(2017, 7, 2), 2017 + 182 / 365),
    (datetime.date(2016, 12, 31), 2016 + 365 / 366),
    (datetime.date(2020, 3, 1), 2020 + 60 / 366),
])
def test_decimal_year(date, expected):
    assert decimal_year(date) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("year, model", [(2012.0, "WMM-2010"), (2015.0, "WMM-2015v2"), (2019.99, "WMM-2015v2"),
                                         (2020.0, "WMM-2020"), (2024.5, "WMM-2020"), (2025.0, "WMM-2025"),
                                         (2029.9, "WMM-2025")])
def test_auto_model_by_date(year, model):
    geo, _ = wmm_field(45.0, 10.0, 0.0, year)
    assert geo.model == model


def test_named_model_is_used():
    geo, _ = wmm_field(45.0, 10.0, 0.0, 2016.0, model="WMM2015")
    assert geo.model == "WMM-2015"


def test_given_degrees_pass_through():
    d = design_declination(DeclinationSpec(-1.0, None, None, 0.0, None, "auto"))
    assert (d.degrees, d.source, d.model) == (-1.0, "spec", None)


def test_location_design_records_model():
    spec = DeclinationSpec(None, 80.0, 0.0, 0.0, datetime.date(2017, 7, 2), "auto")
    d = design_declination(spec)
    assert d.source == "WMM" and d.model == "WMM-2015v2" and d.epoch == 2015.0
    assert d.release_date and d.package.startswith("pygeomag ")
    # 2017-07-02 is 2017.4986; NOAA gives -2.59 deg at 2017.5 (secular change is ~0.5 deg/yr here)
    assert abs(d.degrees - (-2.59)) <= 0.01
    assert d.inclination_deg == pytest.approx(83.08, abs=0.01)


def test_out_of_span_date_names_the_field():
    with pytest.raises(SpecError) as info:
        design_declination(DeclinationSpec(None, 0.0, 0.0, 0.0, datetime.date(2035, 1, 1), "auto"))
    assert info.value.field == "declination.date"
    with pytest.raises(SpecError):
        design_declination(DeclinationSpec(None, 0.0, 0.0, 0.0, datetime.date(2021, 1, 1), "WMM2015v2"))


def test_wmm_declination_baked_into_the_c():
    """A library generated with a location: manifest records the WMM release, and the C's
    true heading is magnetic + round(declination / LSB), wrapped."""
    loc = {"latitude_deg": 30.67, "longitude_deg": 104.06, "altitude_km": 0.5, "date": "2017-06-01"}
    designs, lib, path = variant_library("wmm", declination=loc)
    e = lib.manifest["kernels"]["heading"]["declination"]
    assert e["source"] == "WMM" and e["model"] == "WMM-2015v2" and e["epoch"] == 2015.0
    assert e["package"].startswith("pygeomag") and e["date"] == "2017-06-01"
    d = designs.heading
    assert d.declination.degrees == pytest.approx(e["degrees"], abs=1e-6)
    assert d.declination_lsb == round(d.declination.degrees * 65536 / 360)
    mag = np.array([[20000, 0, 15000], [0, -20000, 15000], [5000, 7000, 9000]])
    acc = np.array([[0, 0, -16000]] * 3)
    out = lib.heading.process(mag, acc)
    assert np.all(out["status"] == 0)
    assert np.all((out["true_heading"].astype(int) - out["magnetic"].astype(int)) % 65536
                  == d.declination_lsb % 65536)
    # Chengdu mid-2017: west declination (negative), about 2 deg
    assert -3.0 < d.declination.degrees < -1.5
