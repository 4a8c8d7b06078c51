"""Magnetic declination baked into the library: given in the spec, or computed from the WMM.

True heading = magnetic heading + declination (east positive), wrapped to [0, 360).

With a location and date the declination comes from the World Magnetic Model, evaluated by
the PyPI package `pygeomag` (a port of NOAA's legacy WMM C code, shipping NOAA's
coefficient files WMM-2010 .. WMM-2025). The release is the one whose 5-year life span
holds the date (WMM-2015v2 for 2015..2020, the corrected re-issue of WMM-2015), unless the
spec names one. Model name, epoch, release date and package version go into the manifest.
The date is converted to a decimal year as the WMM software does: year + (day of year - 1)
/ days in year.
"""
from __future__ import annotations

import datetime
import importlib.metadata
from dataclasses import dataclass

import numpy as np

from .spec import DeclinationSpec, SpecError

# spec model name -> pygeomag coefficient file; "auto" picks by date (later wins a tie).
WMM_FILES = {
    "WMM2010": "wmm/WMM_2010.COF",
    "WMM2015": "wmm/WMM_2015.COF",
    "WMM2015v2": "wmm/WMM_2015v2.COF",
    "WMM2020": "wmm/WMM_2020.COF",
    "WMM2025": "wmm/WMM_2025.COF",
}
AUTO_ORDER = ("WMM2010", "WMM2015v2", "WMM2020", "WMM2025")


@dataclass(frozen=True)
class DeclinationDesign:
    degrees: float                  # east positive
    source: str                     # "spec" or "WMM"
    model: str | None = None        # e.g. "WMM-2015v2" (the coefficient file's own name)
    epoch: float | None = None
    release_date: str | None = None
    package: str | None = None      # "pygeomag 1.1.0"
    latitude_deg: float | None = None
    longitude_deg: float | None = None
    altitude_km: float | None = None
    date: str | None = None
    decimal_year: float | None = None
    inclination_deg: float | None = None
    total_intensity_nt: float | None = None
    horizontal_intensity_nt: float | None = None
    caution_zone: bool = False      # WMM: H < 6000 nT, compass headings degrade
    blackout_zone: bool = False     # WMM: H < 2000 nT, compass headings unreliable

    def as_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if v is not None}


def decimal_year(date: datetime.date) -> float:
    start = datetime.date(date.year, 1, 1)
    days = (datetime.date(date.year + 1, 1, 1) - start).days
    return date.year + (date - start).days / days


def wmm_field(latitude_deg: float, longitude_deg: float, altitude_km: float, year: float,
              model: str = "auto"):
    """(pygeomag GeoMag, result) for a decimal year; raises ValueError outside the model's span."""
    from pygeomag import GeoMag

    names = AUTO_ORDER[::-1] if model == "auto" else (model,)
    for name in names:
        geo = GeoMag(coefficients_file=WMM_FILES[name])
        start, end = geo.life_span
        if start <= year < end or (model != "auto" and start <= year <= end):
            result = geo.calculate(glat=latitude_deg, glon=longitude_deg, alt=altitude_km, time=year)
            return geo, result
    spans = ", ".join(f"{n} {GeoMag(coefficients_file=WMM_FILES[n]).life_span}" for n in names)
    raise ValueError(f"decimal year {year:.3f} is outside the WMM life span ({spans})")


def design_declination(spec: DeclinationSpec) -> DeclinationDesign:
    if spec.degrees is not None:
        return DeclinationDesign(degrees=float(spec.degrees), source="spec")
    year = decimal_year(spec.date)
    try:
        geo, result = wmm_field(spec.latitude_deg, spec.longitude_deg, spec.altitude_km, year, spec.model)
    except ValueError as exc:
        raise SpecError("declination.date", f"{spec.date.isoformat()}: {exc}") from None
    return DeclinationDesign(
        degrees=float(result.d),
        source="WMM",
        model=geo.model,
        epoch=float(geo.life_span[0]),
        release_date=geo.release_date,
        package=f"pygeomag {importlib.metadata.version('pygeomag')}",
        latitude_deg=spec.latitude_deg,
        longitude_deg=spec.longitude_deg,
        altitude_km=spec.altitude_km,
        date=spec.date.isoformat(),
        decimal_year=year,
        inclination_deg=float(result.i),
        total_intensity_nt=float(result.f),
        horizontal_intensity_nt=float(result.h),
        caution_zone=bool(result.in_caution_zone),
        blackout_zone=bool(result.in_blackout_zone),
    )


# --- the on-device table: declination, inclination and intensity on a grid -------------------
#
# Nodes every spacing_deg in latitude (min_latitude_deg .. max_latitude_deg) and longitude
# (-180 .. 180 - spacing_deg, the 180 deg meridian wrapping to the first column), row-major from
# the south. Values: declination and inclination as int16 binary angles (65536 = 360 deg),
# total intensity in units of FIELD_UNIT_NT (uint16); one uint8 per cell: its measured worst
# declination error in units of ERROR_UNIT_DEG (saturating). The C and `wmm_table_oracle`
# interpolate bilinearly in integers: positions to millidegrees, weights in Q14, corner
# differences (angles wrapped) times weights in int32 (|d| <= 65535, weights summing to 2^14:
# <= 2^30), the second stage in int64 (<= 2^44), rounded by 2^28.

FIELD_UNIT_NT = 2
ERROR_UNIT_DEG = 0.05
WEIGHT_BITS = 14
POSITION_SCALE = 10_000_000     # input: degrees * 1e7 (int32, as GNSS receivers report)
MDEG_PER_INPUT = 10_000         # input units per millidegree
CHECK_POINTS = 12               # check points per cell side, its edges included, for the measured errors
# The stated error of a cell is its measured worst times CELL_MARGIN, rounded up to
# ERROR_UNIT_DEG: between the check points the error can rise (measured: by at most 15 %
# against a check four times denser, tests/design/test_wmm_table.py checks new points against it).
CELL_MARGIN = 1.25
DRIFT_STEP_YEARS = 1.0 / 12.0   # validity scan step


@dataclass(frozen=True)
class WmmTableDesign:
    spec: object                    # design.spec.WmmTableSpec
    model: str
    epoch: float
    release_date: str
    package: str
    cof_file: str
    decimal_year: float
    spacing_mdeg: int
    south_mdeg: int                 # latitude of row 0, millidegrees (negative south)
    north_mdeg: int
    rows: int
    cols: int
    declination: tuple[int, ...]    # int16 LSB, rows * cols
    inclination: tuple[int, ...]
    field: tuple[int, ...]          # uint16, FIELD_UNIT_NT
    cell_error: tuple[int, ...]     # uint8, ERROR_UNIT_DEG, (rows - 1) * cols
    errors: dict                    # measured worst errors (see measure_table)
    valid_from: float               # decimal years
    valid_until: float
    table_bytes: int

    @property
    def valid_dates(self) -> tuple[str, str]:
        return year_to_date(self.valid_from).isoformat(), year_to_date(self.valid_until).isoformat()


def year_to_date(year: float) -> datetime.date:
    """The day a decimal year falls on (the inverse of decimal_year, to the day)."""
    whole = int(year)
    start = datetime.date(whole, 1, 1)
    days = (datetime.date(whole + 1, 1, 1) - start).days
    return start + datetime.timedelta(days=int((year - whole) * days + 1e-9))


def _model_file(model: str, year: float) -> str:
    from . import wmm

    names = AUTO_ORDER[::-1] if model == "auto" else (model,)
    for name in names:
        start, end = wmm.coefficients(WMM_FILES[name]).life_span
        if start <= year < end or (model != "auto" and start <= year <= end):
            return WMM_FILES[name]
    raise ValueError(f"decimal year {year:.3f} is outside the life span of {', '.join(names)}")


def node_grid(design: WmmTableDesign) -> tuple[np.ndarray, np.ndarray]:
    """(latitudes, longitudes) of the nodes in degrees, each (rows, cols)."""
    lat = (design.south_mdeg + design.spacing_mdeg * np.arange(design.rows)) / 1000.0
    lon = (-180_000 + design.spacing_mdeg * np.arange(design.cols)) / 1000.0
    return np.meshgrid(lat, lon, indexing="ij")


def design_wmm_table(spec) -> WmmTableDesign:
    from . import wmm
    from .fixedpoint import LSB_DEG

    year = decimal_year(spec.date)
    try:
        cof = _model_file(spec.model, year)
    except ValueError as exc:
        raise SpecError("wmm_table.date", f"{spec.date.isoformat()}: {exc}") from None
    coeffs = wmm.coefficients(cof)
    spacing = int(round(spec.spacing_deg * 1000))
    south, north = int(round(spec.min_latitude_deg * 1000)), int(round(spec.max_latitude_deg * 1000))
    rows, cols = (north - south) // spacing + 1, 360_000 // spacing
    table_bytes = rows * cols * 6 + (rows - 1) * cols
    if table_bytes > spec.max_table_bytes:
        raise SpecError("wmm_table.max_table_bytes",
                        f"the table needs {table_bytes} bytes ({rows} x {cols} nodes of 6 bytes and a byte per "
                        f"cell), over the budget of {spec.max_table_bytes}: raise it, or choose a larger "
                        f"spacing_deg or a narrower latitude range")
    partial = WmmTableDesign(spec, coeffs.model, coeffs.epoch, coeffs.release_date,
                             f"pygeomag {importlib.metadata.version('pygeomag')}", cof, year, spacing, south, north,
                             rows, cols, (), (), (), (), {}, year, year, table_bytes)
    lat, lon = node_grid(partial)
    f = wmm.field(coeffs, lat, lon, spec.altitude_km, year)
    declination = tuple(int(v) for v in _wrap16(np.floor(f.declination / LSB_DEG + 0.5)).ravel())
    inclination = tuple(int(v) for v in np.floor(f.inclination / LSB_DEG + 0.5).ravel())
    field_units = tuple(int(v) for v in np.floor(f.total / FIELD_UNIT_NT + 0.5).ravel())
    with_values = dataclasses_replace(partial, declination=declination, inclination=inclination, field=field_units,
                                      cell_error=(0,) * ((rows - 1) * cols))
    errors, cell_error = measure_table(with_values, coeffs)
    valid_from, valid_until = _validity(with_values, coeffs)
    return dataclasses_replace(with_values, cell_error=cell_error, errors=errors, valid_from=valid_from,
                               valid_until=valid_until)


def dataclasses_replace(obj, **changes):
    import dataclasses

    return dataclasses.replace(obj, **changes)


def _wrap16(v):
    return (np.asarray(v, dtype=np.int64) + 32768) % 65536 - 32768


def check_points(design: WmmTableDesign, per_edge: int = CHECK_POINTS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """per_edge x per_edge points of every cell, evenly spaced with its edges and corners
    included: (lat_e7, lon_e7, cell index) as int64 arrays (the lookup's input units)."""
    frac = np.linspace(0.0, 1.0, per_edge)
    rows, cols, s = design.rows - 1, design.cols, design.spacing_mdeg
    r, c, fy, fx = np.meshgrid(np.arange(rows), np.arange(cols), frac, frac, indexing="ij")
    lat_mdeg = design.south_mdeg + s * (r + fy)
    lon_mdeg = -180_000 + s * (c + fx)
    to_input = MDEG_PER_INPUT
    return (np.round(lat_mdeg * to_input).astype(np.int64).ravel(), np.round(lon_mdeg * to_input).astype(np.int64).ravel(),
            (r * cols + c).astype(np.int64).ravel())


def measure_table(design: WmmTableDesign, coeffs) -> tuple[dict, tuple[int, ...]]:
    """The bit-exact lookup against the full WMM at the check points: worst errors overall,
    per latitude band, and each cell's stated error (its worst times CELL_MARGIN, rounded up
    to ERROR_UNIT_DEG)."""
    from . import wmm
    from .fixedpoint import LSB_DEG

    lat_e7, lon_e7, cell = check_points(design)
    got = wmm_table_oracle(design, lat_e7, lon_e7)
    ref = wmm.field(coeffs, lat_e7 / POSITION_SCALE, lon_e7 / POSITION_SCALE, design.spec.altitude_km,
                    design.decimal_year)
    err_d = np.abs(np.mod(got["declination"] * LSB_DEG - ref.declination + 180.0, 360.0) - 180.0)
    err_i = np.abs(got["inclination"] * LSB_DEG - ref.inclination)
    err_f = np.abs(got["field_nt"] - ref.total)
    per_cell = np.zeros((design.rows - 1) * design.cols)
    np.maximum.at(per_cell, cell, err_d)
    cell_error = tuple(int(min(255, np.ceil(e * CELL_MARGIN / ERROR_UNIT_DEG - 1e-9))) for e in per_cell)
    lat_deg = lat_e7 / POSITION_SCALE
    worst = int(np.argmax(err_d))
    caution = ref.horizontal < 6000.0
    bands = []
    for lo, hi in _bands(design):
        sel = (lat_deg >= lo) & (lat_deg <= hi)
        bands.append({"from_deg": lo, "to_deg": hi, "declination_deg": float(err_d[sel].max())})
    errors = {
        "check_points": int(len(err_d)),
        "check_points_per_cell": CHECK_POINTS * CHECK_POINTS,
        "declination_deg": float(err_d.max()),
        "stated_cell_error_max_deg": float(max(cell_error) * ERROR_UNIT_DEG),
        "cell_margin": CELL_MARGIN,
        "declination_at": [float(lat_deg[worst]), float(lon_e7[worst] / POSITION_SCALE)],
        "declination_outside_caution_zone_deg": float(err_d[~caution].max()) if np.any(~caution) else 0.0,
        "caution_zone_fraction": float(np.mean(caution)),
        "inclination_deg": float(err_i.max()),
        "field_nt": float(err_f.max()),
        "by_latitude": bands,
        "band_within_half_degree": _band_within(design, np.asarray(cell_error) * ERROR_UNIT_DEG, 0.5),
    }
    return errors, cell_error


def _bands(design: WmmTableDesign) -> list[tuple[float, float]]:
    """15-degree latitude bands (the table's edges included)."""
    south, north = design.south_mdeg / 1000.0, design.north_mdeg / 1000.0
    edges = sorted({south, north, *[float(v) for v in range(-75, 90, 15) if south < v < north]})
    return list(zip(edges[:-1], edges[1:]))


def _band_within(design: WmmTableDesign, per_cell: np.ndarray, limit: float):
    """The widest run of whole cell rows around the equator whose every cell's stated error
    is <= limit degrees, as [south, north] degrees, or None."""
    worst_row = per_cell.reshape(design.rows - 1, design.cols).max(axis=1)
    good = worst_row <= limit
    edges = design.south_mdeg / 1000.0 + design.spacing_mdeg / 1000.0 * np.arange(design.rows)
    equator = int(np.clip(np.searchsorted(edges, 0.0, side="right") - 1, 0, len(good) - 1))
    if not good[equator]:
        return None
    lo = hi = equator
    while lo > 0 and good[lo - 1]:
        lo -= 1
    while hi < len(good) - 1 and good[hi + 1]:
        hi += 1
    return [float(edges[lo]), float(edges[hi + 1])]


def _validity(design: WmmTableDesign, coeffs) -> tuple[float, float]:
    """The dates, within the model's life span and DRIFT_STEP_YEARS apart, around the table
    date on which the WMM declination at every node and cell centre outside the caution zone
    is within max_drift_deg of its value at the table date."""
    from . import wmm

    lat, lon = node_grid(design)
    half = design.spacing_mdeg / 2000.0
    points_lat = np.r_[lat.ravel(), (lat[:-1] + half).ravel()]
    points_lon = np.r_[lon.ravel(), (lon[:-1] + half).ravel()]
    at_date = wmm.field(coeffs, points_lat, points_lon, design.spec.altitude_km, design.decimal_year)
    # the WMM's caution zone (H < 6000 nT, around the magnetic poles) is left out: the
    # declination moves fast there and the WMM itself calls compass headings unreliable
    usable = at_date.horizontal >= 6000.0
    points_lat, points_lon, start = points_lat[usable], points_lon[usable], at_date.declination[usable]
    life_start, life_end = coeffs.life_span

    def within(year: float) -> bool:
        now = wmm.field(coeffs, points_lat, points_lon, design.spec.altitude_km, year).declination
        return float(np.max(np.abs(np.mod(now - start + 180.0, 360.0) - 180.0))) <= design.spec.max_drift_deg

    bounds = []
    for direction, limit in ((-1, life_start), (1, life_end)):
        year = design.decimal_year
        while True:
            step = year + direction * DRIFT_STEP_YEARS
            if (step < limit if direction < 0 else step > limit) or not within(step):
                break
            year = step
        bounds.append(year)
    return bounds[0], bounds[1]


def interpolate_cell(table, corners, wx, wy, wrap: bool):
    """One channel at the corners (i00, i01, i10, i11) of its cells, weights wx, wy in
    [0, 2^WEIGHT_BITS], bit for bit as the C blends it: with `wrap` (the declination) the
    corner differences and the result are taken mod 2^16. The blend lies between the
    corner differences; the C clamps it to +-32767 (declination) or +-65535, which acts
    only where two declination corners are exactly 180 degrees apart (a difference of
    -32768). The plain channels' clamp to their range never acts on in-range corners."""
    t = np.asarray(table, dtype=np.int64)
    i00, i01, i10, i11 = corners
    one = 1 << WEIGHT_BITS
    base = t[i00]
    d01, d10, d11 = (t[i] - base for i in (i01, i10, i11))
    if wrap:
        d01, d10, d11 = (_wrap16(d) for d in (d01, d10, d11))
    a0 = d01 * wx
    a1 = d10 * (one - wx) + d11 * wx
    b = a0 * (one - wy) + a1 * wy
    limit = 32767 if wrap else 65535
    value = base + np.clip((b + (1 << 27)) >> 28, -limit, limit)
    return _wrap16(value) if wrap else value


def wmm_table_oracle(design: WmmTableDesign, lat_e7, lon_e7) -> dict:
    """Bit-exact model of <prefix>_wmm_table_lookup for int32 inputs (degrees * 1e7)."""
    lat = np.asarray(lat_e7, dtype=np.int64)
    lon = np.asarray(lon_e7, dtype=np.int64)
    lat, lon = np.broadcast_arrays(lat, lon)
    s = design.spacing_mdeg
    south = 90_000 + design.south_mdeg
    north = 90_000 + design.north_mdeg
    valid = (lat >= -900_000_000) & (lat <= 900_000_000) & (lon >= -1_800_000_000) & (lon <= 1_800_000_000)
    lat_mdeg = np.where(valid, (lat + 900_000_000) // MDEG_PER_INPUT, 0)
    lon_mdeg = np.where(valid, (lon + 1_800_000_000) // MDEG_PER_INPUT, 0)
    ok = valid & (lat_mdeg >= south) & (lat_mdeg <= north)
    y = np.where(ok, lat_mdeg - south, 0)
    row, fy = y // s, y % s
    top = row >= design.rows - 1
    row, fy = np.where(top, design.rows - 2, row), np.where(top, s, fy)
    lon_mdeg = np.where(lon_mdeg >= 360_000, lon_mdeg - 360_000, lon_mdeg)
    col, fx = lon_mdeg // s, lon_mdeg % s
    col1 = np.where(col + 1 < design.cols, col + 1, 0)
    wx, wy = (fx << WEIGHT_BITS) // s, (fy << WEIGHT_BITS) // s
    i00, i01 = row * design.cols + col, row * design.cols + col1
    i10, i11 = i00 + design.cols, i01 + design.cols

    def interpolate(table, wrap: bool):
        return interpolate_cell(table, (i00, i01, i10, i11), wx, wy, wrap)

    zero = np.zeros_like(lat)
    cell = row * design.cols + col
    return {
        "declination": np.where(ok, interpolate(design.declination, True), zero),
        "inclination": np.where(ok, interpolate(design.inclination, False), zero),
        "field_nt": np.where(ok, interpolate(design.field, False) * FIELD_UNIT_NT, zero),
        "error_cdeg": np.where(ok, np.asarray(design.cell_error, dtype=np.int64)[np.where(ok, cell, 0)]
                               * int(round(ERROR_UNIT_DEG * 100)), zero),
        "status": np.where(ok, 0, 1),
    }
