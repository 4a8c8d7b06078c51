"""Emit <prefix>_wmm_table_lookup (the World Magnetic Model as an on-device table, bilinear
integer interpolation) from a design.declination.WmmTableDesign. The C is
templates/wmm_table.*.in; the node values, the grid and the measured errors come from the
design."""
from __future__ import annotations

from ..design.declination import ERROR_UNIT_DEG, FIELD_UNIT_NT
from ..design.fixedpoint import LSB_DEG
from . import cfmt
from .common_c import fixed_header_name, rom_qualifier
from .kernel import EmittedKernel
from .render import render

STATUS = {"OK": 0, "OUTSIDE": 1}


def wmm_table_names(prefix: str) -> dict:
    base = f"{prefix}_wmm_table"
    return {"base": base, "type": f"{base}_t",
            "lookup": f"uint8_t {base}_lookup(int32_t latitude_e7, int32_t longitude_e7, {base}_t *out)",
            "process": (f"void {base}_process(const int32_t *latitude_e7, const int32_t *longitude_e7, {base}_t *out, "
                        f"uint32_t count)"),
            "valid_on": f"uint8_t {base}_valid_on(uint32_t milliyears)"}


def _milliyears(year: float) -> int:
    return int(round(year * 1000))


def _doc(design, names: dict, prefix: str) -> str:
    e = design.errors
    lat, lon = e["declination_at"]
    bands = "\n".join(f"  latitude {cfmt.number(b['from_deg'])} .. {cfmt.number(b['to_deg'])} deg: "
                      f"{b['declination_deg']:.3f} deg" for b in e["by_latitude"])
    within = e["band_within_half_degree"]
    within_text = (f"every cell between {cfmt.number(within[0])} and {cfmt.number(within[1])} deg latitude has a stated "
                   f"error <= 0.5 deg"
                   if within else "no band around the equator stays within 0.5 deg")
    valid_from, valid_until = design.valid_dates
    return f"""\
{names['base']}: the World Magnetic Model's declination, inclination and total intensity anywhere between latitudes {cfmt.number(design.south_mdeg / 1000)} and {cfmt.number(design.north_mdeg / 1000)} deg, from a table interpolated bilinearly in integers (no floating point, no trigonometry). Typical use: once a GNSS fix is known, {names['base']}_lookup() -> {prefix}_heading_set_declination(out.declination), and the inclination (and the intensity ratio to the calibration site) as the disturbance check's reference.

Model: {design.model} (coefficients released {design.release_date}, life span {cfmt.number(design.epoch)} .. {cfmt.number(design.epoch + 5)}), evaluated with {design.package}'s coefficient file at {cfmt.number(design.spec.altitude_km)} km on {design.spec.date.isoformat()} (epoch of the table, decimal year {design.decimal_year:.4f}).

Validity: {valid_from} .. {valid_until}: on these dates (checked every month of the life span) the WMM declination at every node and cell centre outside the caution zone (H < 6000 nT) stays within {cfmt.number(design.spec.max_drift_deg)} deg of its value at the table date, so the errors below grow by at most that much. Regenerate the library (a later [wmm_table] date) before the end of it.

Size: {design.rows} x {design.cols} nodes every {cfmt.number(design.spacing_mdeg / 1000)} deg (declination, inclination: int16 binary angles; intensity: uint16 in {FIELD_UNIT_NT} nT) and one uint8 per cell (its error, {ERROR_UNIT_DEG} deg units): {design.table_bytes} bytes of const data. Polar caps (not in the table, status OUTSIDE): south of {cfmt.number(design.south_mdeg / 1000)} deg and north of {cfmt.number(design.north_mdeg / 1000)} deg.

Measured error against the full WMM on the table date (this lookup, bit-exact model, at {e['check_points']} points: {e['check_points_per_cell']} in every cell, evenly spaced with its edges and corners): declination <= {e['declination_deg']:.3f} deg over all cells (worst at {lat:.2f} deg, {lon:.2f} deg), {e['declination_outside_caution_zone_deg']:.3f} deg outside the WMM caution zone; inclination <= {e['inclination_deg']:.3f} deg; total intensity <= {e['field_nt']:.0f} nT. Declination by latitude band:

{bands}

So {within_text}. out->error_cdeg is the looked-up cell's stated error: its measured worst times {cfmt.number(e['cell_margin'])} (between the check points the error may rise a little), rounded up to {ERROR_UNIT_DEG} deg, at most {e['stated_cell_error_max_deg']:.2f} deg: use it to decide whether the table is good enough where the device is.

Inputs: latitude_e7, longitude_e7 in degrees * 1e7 (e.g. a u-blox NAV-PVT lat/lon); positions are truncated to 0.001 deg. Both ends of the longitude range are the same meridian.

Arithmetic: millidegrees by one 32-bit division each; weights in Q14 (steps of 1/16384 of a cell); corner differences (declination wrapped to +-180 deg) times weights in int32 (<= 2^30), the second stage in int64 (<= 2^44), rounded by 2^28. No 64-bit division. Declination and inclination as binary angles: 1 LSB = {cfmt.number(LSB_DEG)} deg.

No state; reentrant."""


def emit_wmm_table(design, prefix: str, spec_name: str) -> EmittedKernel:
    names = wmm_table_names(prefix)
    base = names["base"]
    header_name = f"{base}.h"
    n = design.rows * design.cols
    header_body = render(
        "wmm_table.h.in", prefix, rows=design.rows, cols=design.cols, spacing_mdeg=design.spacing_mdeg,
        south_mdeg=cfmt.int_literal(design.south_mdeg), north_mdeg=cfmt.int_literal(design.north_mdeg),
        epoch_my=_milliyears(design.decimal_year), date=design.spec.date.isoformat(),
        valid_from=design.valid_dates[0], valid_until=design.valid_dates[1],
        from_my=_milliyears(design.valid_from), until_my=_milliyears(design.valid_until),
        status_ok=STATUS["OK"], status_outside=STATUS["OUTSIDE"])
    header = cfmt.header("wmm_table", prefix, spec_name, _doc(design, names, prefix),
                         ["<stdint.h>"], header_body)
    rom = rom_qualifier(prefix)  # 14 KB at the default grid: program memory on AVR
    tables = "".join([
        cfmt.int_array("int16_t", f"{base}_declination", list(design.declination), per_line=12, qualifier=rom),
        cfmt.int_array("int16_t", f"{base}_inclination", list(design.inclination), per_line=12, qualifier=rom),
        cfmt.int_array("uint16_t", f"{base}_field", [f"{v}u" for v in design.field], per_line=12, qualifier=rom),
        cfmt.int_array("uint8_t", f"{base}_error", [f"{v}u" for v in design.cell_error], per_line=16,
                       qualifier=rom),
    ]).rstrip("\n")
    assert len(design.declination) == n and len(design.cell_error) == n - design.cols
    source_body = render("wmm_table.c.in", prefix, tables=tables, field_unit=FIELD_UNIT_NT,
                         error_unit_cdeg=int(round(ERROR_UNIT_DEG * 100)))
    source = cfmt.source(spec_name, f"{base}: see {header_name}.", [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'],
                         source_body)
    manifest = {
        "kind": "wmm_table",
        "c": {
            "header": header_name,
            "result_type": names["type"],
            "lookup": names["lookup"],
            "process": names["process"],
            "valid_on": names["valid_on"],
            "status": {k: {"macro": f"{base}_{k}".upper(), "value": v} for k, v in STATUS.items()},
            "cdef": [*(f"#define {base.upper()}_{k} ..." for k in STATUS), f"typedef struct {{ int16_t declination; int16_t inclination; uint32_t field_nt; "
                     f"uint16_t error_cdeg; uint8_t status; ...; }} {names['type']};", f"{names['lookup']};",
                     f"{names['process']};", f"{names['valid_on']};"],
        },
        "model": {"name": design.model, "epoch": design.epoch, "release_date": design.release_date,
                  "package": design.package, "coefficients": design.cof_file},
        "table": {"date": design.spec.date.isoformat(), "decimal_year": float(cfmt.number(design.decimal_year)),
                  "altitude_km": design.spec.altitude_km, "spacing_deg": design.spacing_mdeg / 1000,
                  "latitude_deg": [design.south_mdeg / 1000, design.north_mdeg / 1000],
                  "rows": design.rows, "cols": design.cols, "bytes": design.table_bytes,
                  "field_unit_nt": FIELD_UNIT_NT, "error_unit_deg": ERROR_UNIT_DEG},
        "validity": {"from": design.valid_dates[0], "until": design.valid_dates[1],
                     "max_drift_deg": design.spec.max_drift_deg,
                     "rule": "WMM declination within max_drift_deg of the table date's at every node and cell "
                             "centre outside the caution zone (H < 6000 nT), checked monthly"},
        "measured_error": _rounded(design.errors),
        "input": {"latitude_e7": "int32_t, degrees * 1e7, [-900000000, 900000000]",
                  "longitude_e7": "int32_t, degrees * 1e7, [-1800000000, 1800000000]"},
    }
    return EmittedKernel("wmm_table", {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)


def _rounded(value):
    if isinstance(value, float):
        return float(cfmt.number(value))
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return value
