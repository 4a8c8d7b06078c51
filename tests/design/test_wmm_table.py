"""Declination anywhere: the on-device WMM table (<prefix>_wmm_table_lookup) and the runtime
declination setter (<prefix>_heading_set_declination).

The full WMM is pygeomag (checked against NOAA's published test values in
test_declination.py); design/wmm.py, the vectorised evaluation the table is built and
measured with, must equal it. The table's C equals its bit-exact model; the model's
error against the WMM stays within what the header states (overall and per cell), at
points the design never looked at."""
from __future__ import annotations

import datetime
import json
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pygeomag import GeoMag

from tests.helpers import ctools
from compassgen.design import wmm
from compassgen.design.declination import (POSITION_SCALE, WMM_FILES, decimal_year, design_wmm_table,
                                           wmm_table_oracle, year_to_date)
from compassgen.design.fixedpoint import LSB_DEG
from compassgen.design.heading import heading_oracle
from compassgen.design.spec import SpecError, parse_spec
from compassgen.design.spec_templates import THESIS


@pytest.fixture(scope="module")
def table(designs):
    return designs.wmm_table


def wrap(a):
    return (np.asarray(a, float) + 180.0) % 360.0 - 180.0


# --- the vectorised WMM is pygeomag's -------------------------------------------------------

@pytest.mark.parametrize("model, year", [("WMM2015v2", 2017.3), ("WMM2020", 2022.9), ("WMM2025", 2026.0),
                                         ("WMM2025", 2029.7)])
def test_vectorised_wmm_equals_pygeomag(model, year):
    rng = np.random.default_rng(hash(model) % 1000)
    lat, lon, alt = rng.uniform(-89.5, 89.5, 300), rng.uniform(-180, 180, 300), rng.uniform(-1, 100, 300)
    f = wmm.field(wmm.coefficients(WMM_FILES[model]), lat, lon, alt, year)
    geo = GeoMag(coefficients_file=WMM_FILES[model])
    for i in range(len(lat)):
        r = geo.calculate(glat=lat[i], glon=lon[i], alt=alt[i], time=year)
        assert abs(wrap(r.d - f.declination[i])) < 1e-9
        assert abs(r.i - f.inclination[i]) < 1e-9
        assert abs(r.f - f.total[i]) < 1e-6


def test_vectorised_wmm_at_noaa_test_points():
    """Three of NOAA's WMM2020 test values (WMM2020testvalues.pdf: D, I to 0.01 deg)."""
    c = wmm.coefficients(WMM_FILES["WMM2020"])
    f = wmm.field(c, [80.0, 0.0, -80.0], [0.0, 120.0, -120.0], 0.0, 2020.0)
    assert np.all(np.abs(f.declination - [-1.28, 0.16, 69.36]) <= 0.005 + 1e-6)
    assert np.all(np.abs(f.inclination - [83.14, -15.42, -72.20]) <= 0.005 + 1e-6)


# --- the C is its model; the model within its stated errors ----------------------------------

@given(st.lists(st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(-2**31, 2**31 - 1)), min_size=1,
                max_size=50))
def test_c_equals_the_model_on_any_input(library, designs, points):
    lat, lon = np.array(points, dtype=np.int64).T
    got = library.wmm_table.lookup(lat, lon)
    want = wmm_table_oracle(designs.wmm_table, lat, lon)
    for k in want:
        assert np.array_equal(got[k].astype(np.int64), np.asarray(want[k], dtype=np.int64)), k


def test_c_equals_the_model_on_the_grid_and_its_edges(library, table):
    s = table.spacing_mdeg * 10_000
    lat = np.arange(-900_000_000, 900_000_001, s // 4)
    lon = np.arange(-1_800_000_000, 1_800_000_001, s // 3)
    lat, lon = (v.ravel() for v in np.meshgrid(np.r_[lat, lat + 1, lat - 1], lon, indexing="ij"))
    got = library.wmm_table.lookup(lat, lon)
    want = wmm_table_oracle(table, lat, lon)
    for k in want:
        assert np.array_equal(got[k].astype(np.int64), np.asarray(want[k], dtype=np.int64)), k


def random_positions(table, n, seed):
    rng = np.random.default_rng(seed)
    lat = rng.uniform(table.south_mdeg / 1000, table.north_mdeg / 1000, n)
    lon = rng.uniform(-180.0, 180.0, n)
    return lat, lon


def test_error_within_the_stated_bounds_at_new_points(library, table):
    """100 000 random points through the C against the WMM (design/wmm.py), and 300 of them
    against pygeomag itself: every declination error within its cell's stated error."""
    lat, lon = random_positions(table, 100_000, 7)
    got = library.wmm_table.lookup(np.round(lat * POSITION_SCALE).astype(np.int64),
                                   np.round(lon * POSITION_SCALE).astype(np.int64))
    assert np.all(got["status"] == 0)
    f = wmm.field(wmm.coefficients(table.cof_file), lat, lon, table.spec.altitude_km, table.decimal_year)
    err = np.abs(wrap(got["declination"] * LSB_DEG - f.declination))
    stated = got["error_cdeg"] / 100.0
    assert np.all(err <= stated), float(np.max(err - stated))
    assert err.max() <= table.errors["stated_cell_error_max_deg"]
    # inclination and intensity: the headline figures are measured only (no margin); new
    # points come within 15 % of them (the same check-point spacing argument)
    assert np.max(np.abs(got["inclination"] * LSB_DEG - f.inclination)) <= table.errors["inclination_deg"] * 1.15
    assert np.max(np.abs(got["field_nt"] - f.total)) <= table.errors["field_nt"] * 1.15
    geo = GeoMag(coefficients_file=table.cof_file)
    for i in range(300):
        r = geo.calculate(glat=lat[i], glon=lon[i], alt=table.spec.altitude_km, time=table.decimal_year)
        assert abs(wrap(got["declination"][i] * LSB_DEG - r.d)) == pytest.approx(err[i], abs=1e-6)


def test_within_half_a_degree_where_the_header_says(library, table):
    """The band the header names (every cell <= 0.5 deg) holds at new points too."""
    south, north = table.errors["band_within_half_degree"]
    rng = np.random.default_rng(11)
    lat, lon = rng.uniform(south, north, 50_000), rng.uniform(-180, 180, 50_000)
    got = library.wmm_table.lookup(np.round(lat * POSITION_SCALE).astype(np.int64),
                                   np.round(lon * POSITION_SCALE).astype(np.int64))
    f = wmm.field(wmm.coefficients(table.cof_file), lat, lon, 0.0, table.decimal_year)
    assert np.max(np.abs(wrap(got["declination"] * LSB_DEG - f.declination))) <= 0.5


def test_polar_caps_and_bad_input_are_outside(library, table):
    south, north = table.south_mdeg * 10_000, table.north_mdeg * 10_000
    lat = np.array([south - 10_000, north + 10_000, -900_000_000, 900_000_000, 900_000_001, -2**31, 0, 0])
    lon = np.array([0, 0, 0, 0, 0, 0, 1_800_000_001, -1_800_000_001])
    got = library.wmm_table.lookup(lat, lon)
    assert np.all(got["status"] == library.lib.LC_WMM_TABLE_OUTSIDE)
    assert not np.any(got["declination"]) and not np.any(got["field_nt"]) and not np.any(got["error_cdeg"])
    edges = library.wmm_table.lookup(np.array([south, north, 0, 0]), np.array([0, 0, 1_800_000_000, -1_800_000_000]))
    assert np.all(edges["status"] == 0)
    assert edges["declination"][2] == edges["declination"][3]


def test_a_known_place(library, table):
    """Chengdu (the thesis's city) and Sydney against pygeomag, within the cell's stated error."""
    geo = GeoMag(coefficients_file=table.cof_file)
    for lat, lon in ((30.67, 104.06), (-33.87, 151.21)):
        r = geo.calculate(glat=lat, glon=lon, alt=0.0, time=table.decimal_year)
        got = library.wmm_table(round(lat * POSITION_SCALE), round(lon * POSITION_SCALE))
        assert abs(wrap(got["declination"] * LSB_DEG - r.d)) <= got["error_cdeg"] / 100.0
        assert abs(got["inclination"] * LSB_DEG - r.i) <= 0.2
        assert abs(got["field_nt"] - r.f) <= 100


def test_header_states_the_measured_figures(table):
    header = (ctools.INCLUDE / "lc_wmm_table.h").read_text()
    e = table.errors
    for text in (f"declination <= {e['declination_deg']:.3f} deg over all cells",
                 f"{e['declination_outside_caution_zone_deg']:.3f} deg outside the WMM caution zone",
                 f"inclination <= {e['inclination_deg']:.3f} deg", f"{table.table_bytes}",
                 f"Validity: {table.valid_dates[0]} .. {table.valid_dates[1]}", table.model):
        assert text in re.sub(r"\s*\n\s*\*\s*", " ", header), text
    manifest = json.loads((ctools.LIBCOMPASS / "manifest.json").read_text())["kernels"]["wmm_table"]
    assert manifest["validity"]["from"] == table.valid_dates[0]
    assert manifest["measured_error"]["declination_deg"] == pytest.approx(e["declination_deg"], rel=1e-8)


def test_validity_is_where_the_declination_drift_stays_small(library, table):
    """At the stated ends the WMM declination has moved at most max_drift_deg from the table
    date's (nodes and cell centres outside the caution zone), a month beyond more."""
    c = wmm.coefficients(table.cof_file)
    lat, lon = np.meshgrid(np.arange(table.south_mdeg, table.north_mdeg + 1, table.spacing_mdeg) / 1000 + 0.25,
                           np.arange(-180_000, 180_000, table.spacing_mdeg) / 1000 + 0.25, indexing="ij")
    at = wmm.field(c, lat, lon, 0.0, table.decimal_year)
    keep = at.horizontal >= 6000

    def drift(year):
        return np.max(np.abs(wrap(wmm.field(c, lat, lon, 0.0, year).declination - at.declination)[keep]))

    for end, beyond in ((table.valid_from, table.valid_from - 1 / 12), (table.valid_until, table.valid_until + 1 / 12)):
        assert drift(end) <= table.spec.max_drift_deg + 0.05        # a shifted check grid: a little slack
        if c.life_span[0] <= beyond <= c.life_span[1]:
            assert drift(beyond) > table.spec.max_drift_deg * 0.9
    milli = lambda y: round(y * 1000)  # noqa: E731
    assert library.lib.lc_wmm_table_valid_on(milli(table.valid_from)) == 1
    assert library.lib.lc_wmm_table_valid_on(milli(table.valid_until) + 1) == 0
    assert year_to_date(decimal_year(datetime.date(2026, 7, 2))) == datetime.date(2026, 7, 2)


@pytest.mark.parametrize("change, field", [
    ({"spacing_deg": 7.0}, "wmm_table.spacing_deg"),
    ({"max_latitude_deg": 72.0}, "wmm_table.max_latitude_deg"),
    ({"spacing_deg": 1.0, "max_table_bytes": 16384}, "wmm_table.max_table_bytes"),
    ({"date": "2035-01-01"}, "wmm_table.date"),
])
def test_bad_table_specs_name_the_field(change, field):
    values = {**THESIS.values, "wmm_table": {**THESIS.values["wmm_table"], **change}}
    with pytest.raises(SpecError) as info:
        design_wmm_table(parse_spec(values).wmm_table)
    assert info.value.field == field


# --- the runtime declination setter -----------------------------------------------------------

@pytest.fixture()
def heading(library, designs):
    h = library.heading
    yield h
    h.declination = designs.heading.declination_lsb       # back to the spec's for the other tests


@given(st.integers(-32768, 32767))
def test_set_declination_moves_the_true_heading(library, designs, declination):
    h = library.heading
    rng = np.random.default_rng(declination & 0xFFFF)
    mag, acc = rng.integers(-20000, 20000, (50, 3)), np.tile([300, -200, -16000], (50, 1))
    try:
        h.declination = declination
        assert h.declination == declination
        got = h.process(mag, acc)
        want = heading_oracle(designs.heading, mag, acc, declination)
        for k in want:
            assert np.array_equal(got[k].astype(np.int64), np.asarray(want[k], dtype=np.int64)), k
    finally:
        h.declination = designs.heading.declination_lsb


def test_default_declination_is_the_spec_s(heading, designs):
    assert heading.declination == designs.heading.declination_lsb
    heading.declination = -446
    assert heading.declination == -446


def test_table_then_setter_gives_the_local_true_heading(library, designs, heading):
    """The firmware sequence: a GNSS fix -> lookup -> set the declination -> true heading."""
    fix = library.wmm_table(round(-33.87 * POSITION_SCALE), round(151.21 * POSITION_SCALE))
    heading.declination = fix["declination"]
    mag, acc = np.array([[6000, 0, -9000]]), np.array([[0, 0, -8192]])
    out = heading.process(mag, acc)
    assert out["true_heading"][0] == (int(out["magnetic"][0]) + fix["declination"]) % 65536
