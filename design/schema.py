"""The spec's schema: every table and key, its type, default, range and meaning.

One description serves three readers: the validator (design/spec.py takes key lists,
defaults, ranges and choices from here), the reference page (docs/spec.md, written by
design/spec_docs.py; a test fails when they drift) and `compassgen init`, which writes
the same words as comments above each key (`render_toml`). Rules between keys (an edge
below Nyquist, a stopband above the passband) are checked in spec.py and stated here in
words (`rule`)."""
from __future__ import annotations

import datetime
import math
from dataclasses import dataclass
from typing import Any

from .target import CORES, DEFAULT_CORE


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
AUTO = "auto"


@dataclass(frozen=True)
class Key:
    """One key of a table. kind: integer, number, string, boolean, choice, axes (three
    signed axes), pairs (an array of [x, y] number pairs), names (an array of filter
    names), date, table (an inline table of `keys`)."""

    name: str
    kind: str
    doc: str
    default: Any = REQUIRED
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    choices: tuple[str, ...] = ()
    auto: bool = False            # "auto" is accepted: the design chooses
    unit: str = ""
    rule: str = ""                # a rule involving other keys, in words
    keys: tuple["Key", ...] = ()  # kind "table"

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def sub(self, name: str) -> "Key":
        return next(k for k in self.keys if k.name == name)

    def range_text(self) -> str:
        """'> 0 and <= 6.0 dB', 'in [0.0, 30.0]', 'from 2 to 256': what the range allows."""
        lo, hi = self.minimum, self.maximum
        unit = f" {self.unit}" if self.unit else ""
        if self.kind == "integer" and lo is not None and hi is not None:
            return f"an integer from {lo} to {hi}"
        if lo is not None and hi is not None:
            if not self.exclusive_minimum and not self.exclusive_maximum:
                return f"in [{lo}, {hi}]{unit}"
            return f"{'>' if self.exclusive_minimum else '>='} {lo} and {'<' if self.exclusive_maximum else '<='} {hi}{unit}"
        if lo is not None:
            return f"> {lo}{unit}" if self.exclusive_minimum else f"at least {lo}{unit}"
        if hi is not None:
            return f"< {hi}{unit}" if self.exclusive_maximum else f"at most {hi}{unit}"
        return ""

    def in_range(self, value: float) -> bool:
        lo, hi = self.minimum, self.maximum
        if lo is not None and (value <= lo if self.exclusive_minimum else value < lo):
            return False
        if hi is not None and (value >= hi if self.exclusive_maximum else value > hi):
            return False
        return True


@dataclass(frozen=True)
class Table:
    name: str
    doc: str
    keys: tuple[Key, ...]
    required: bool = False

    def key(self, name: str) -> Key:
        return next(k for k in self.keys if k.name == name)

    @property
    def key_names(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys)


# --- limits the design code relies on ----------------------------------------------------
FIR_TAPS_MIN, FIR_TAPS_MAX = 2, 256
IIR_ORDER_MIN, IIR_ORDER_MAX = 1, 10
IIR_STRUCTURES = ("q15", "q31")
IIR_MAX_ERROR_LSB_DEFAULT = 8.0
RIPPLE_MAX_DB = 6.0
ATTENUATION_MAX_DB = 150.0
BETA_MIN, BETA_MAX = 0.0, 30.0
PREFIX_MAX_LEN = 12
SMOOTHING_WINDOW_MAX = 255
ATAN2_MAX_ERROR_DEG_MAX = 1.0
ATAN2_TABLE_BYTES_MAX = 65536
HEADING_ERROR_DEG_MAX = 10.0
DECLINATION_ALTITUDE_KM = (-1.0, 850.0)   # the WMM's validity range
DECLINATION_MODELS = ("auto", "WMM2010", "WMM2015", "WMM2015v2", "WMM2020", "WMM2025")
DEFAULT_AXES = ("+x", "+y", "+z")
DEFAULT_HEADING_TARGETS = ((60.0, 0.05), (85.0, 0.2))
COMPASS_CHAIN_MAX = 4
MAGNITUDE_COUNTS_MAX = 56755      # largest |v| of an int16 vector (sqrt(3) * 32767)
WMM_TABLE_BYTES_MAX = 262144
INT_BITS = (16, 32)
BUDGET_BYTES_MAX = 1 << 32
CLOCK_HZ_MAX = 10 ** 10
SETRESET_SHIFT_MAX = 10          # design/setreset.py: the running estimate's Q14 state keeps 2^(k-1) LSB error
SETRESET_INTERVAL_MAX = 65535
ACCEL_CORRECTED_MAX = 16384      # corrected |a| at 1 g: room for 2 g of motion in int16
ALIGNMENT_DEG_MAX = 45.0         # beyond: a different axis map ([heading] mag_axes / accel_axes)


def _edge(table: str, which: str) -> Key:
    other = "stopband" if which == "passband" else "passband"
    rule = ("below Nyquist (sampling.rate_hz / 2)" if which == "passband"
            else f"above {table}.passband_edge_hz and below Nyquist (sampling.rate_hz / 2)")
    return Key(f"{which}_edge_hz", "number", f"Edge of the {which} (only low-pass filters are supported; "
               f"the {other} edge is {'above' if which == 'passband' else 'below'} it).",
               minimum=0, exclusive_minimum=True, unit="Hz", rule=rule)


def _ripple(table: str) -> Key:
    return Key("max_passband_ripple_db", "number", "Largest passband ripple (peak to peak) the quantised "
               "filter may have.", default=1.0, minimum=0, maximum=RIPPLE_MAX_DB, exclusive_minimum=True, unit="dB")


def _window(name: str, lo: int, doc: str) -> Key:
    return Key(name, "table", doc, default=None, keys=(
        Key("window", "integer", "N, the number of samples the filter looks at.", minimum=lo,
            maximum=SMOOTHING_WINDOW_MAX),))


SCHEMA: tuple[Table, ...] = (
    Table("library", "What the generated C is called.", (
        Key("prefix", "string", "Prefix of every generated C identifier and file (`lc` gives `lc_fir_step`, "
            "`lc_fir.c`, `LC_FIR_TAPS`).",
            rule=f"a lower-case letter, then a-z, 0-9 or '_', at most {PREFIX_MAX_LEN} characters, not a C keyword"),
    ), required=True),
    Table("target", "The microcontroller the library is for. The C is the same portable C99 for every target "
          "(bit-exact on every core of docs/portability.md's matrix); the target picks the cheaper of "
          "equivalent implementations, the build files' C dialect, and the budgets `compassgen build` checks. "
          "Absent: a generic 32-bit core with a hardware divide, no budget.", (
        Key("core", "choice", "Core family: " + "; ".join(f"{c.name}: {c.title}" for c in CORES.values()) + ".",
            default=DEFAULT_CORE, choices=tuple(CORES)),
        Key("int_bits", "integer", "Width of `int`; \"auto\" takes the core's (16 on AVR and MSP430, 32 elsewhere). "
            "Recorded and checked; the C never relies on it.", default=AUTO, auto=True, minimum=min(INT_BITS),
            maximum=max(INT_BITS), rule="only 16 or 32, and a known core's own"),
        Key("hardware_divide", "boolean", "Whether a 32-bit division is fast: a divide instruction, or a hardware "
            "divider behind the compiler's division helper (RP2040's SIO with the Pico SDK). With one the square "
            "root is Newton's (two divisions), without one a bit-by-bit loop (no division); both give the same "
            "results. \"auto\" takes the core's.", default=AUTO, auto=True),
        Key("long_multiply", "boolean", "Whether the core multiplies 32 x 32 -> 64 bits in one instruction; \"auto\" "
            "takes the core's. Recorded and reported; no implementation depends on it yet.", default=AUTO,
            auto=True),
        Key("flash_bytes", "integer", "Flash the whole library may take (text, rodata and initialised data of "
            "every function): `compassgen build` compiles it for the core, when its compiler is installed, and "
            "fails when it is over.", default=None, minimum=1, maximum=BUDGET_BYTES_MAX, unit="bytes"),
        Key("ram_bytes", "integer", "RAM the library may take (static data, the deepest call's stack and one "
            "state of every stateful kernel), checked like flash_bytes.", default=None, minimum=1,
            maximum=BUDGET_BYTES_MAX, unit="bytes"),
        Key("clock_hz", "integer", "CPU clock: the cycle budget (`compassgen bench`, the manifest's "
            "cycle_budget, the report) states each kernel's CPU load at the sample rate on this clock; absent: "
            "no load is stated.", default=None, minimum=1, maximum=CLOCK_HZ_MAX, unit="Hz"),
        Key("on_device_fit", "boolean", "Generate the on-device calibration fits (<prefix>_cal_fit.c: min/max "
            "and ellipse; <prefix>_cal3d.c and <prefix>_cal3d_online.c: sphere and ellipsoid; the integer steps "
            "they share, <prefix>_cal_num.c); false leaves them out, for parts that calibrate offline with `compassgen calibrate` "
            "and keep only the correction.", default=True),
    )),
    Table("sampling", "The sensor samples every kernel processes.", (
        Key("rate_hz", "number", "Sample rate of the filters.", minimum=0, exclusive_minimum=True, unit="Hz"),
        Key("data_format", "choice", "Samples and coefficients: Q15 (int16).", default="q15", choices=("q15",)),
    ), required=True),
    Table("fir", "A linear-phase low-pass FIR, Kaiser window (thesis 4.2.5).", (
        Key("taps", "integer", "Number of taps (the filter order is taps - 1); \"auto\" is the fewest whose "
            "quantised filter meets fir.min_stopband_attenuation_db (Kaiser's estimate, then verified and grown).",
            minimum=FIR_TAPS_MIN, maximum=FIR_TAPS_MAX, auto=True,
            rule="\"auto\" needs fir.min_stopband_attenuation_db"),
        _edge("fir", "passband"),
        _edge("fir", "stopband"),
        _ripple("fir"),
        Key("window", "choice", "Window method.", default="kaiser", choices=("kaiser",)),
        Key("beta", "number", "Kaiser beta; \"auto\" scans it for the largest stopband attenuation within the "
            "ripple limit.", default=AUTO, minimum=BETA_MIN, maximum=BETA_MAX, auto=True),
        Key("cutoff_hz", "number", "Cutoff of the windowed sinc; \"auto\" places it between the edges.",
            default=AUTO, auto=True, unit="Hz", rule="strictly between fir.passband_edge_hz and fir.stopband_edge_hz"),
        Key("min_stopband_attenuation_db", "number", "Smallest attenuation the quantised filter must reach from "
            "the stopband edge to Nyquist; absent: no target (the design maximises it for the given taps).",
            default=None, minimum=0, maximum=ATTENUATION_MAX_DB, exclusive_minimum=True, unit="dB",
            rule="greater than fir.max_passband_ripple_db"),
    )),
    Table("iir", "A Butterworth low-pass IIR as a cascade of second-order sections (thesis 4.2.5).", (
        Key("family", "choice", "Filter family.", default="butterworth", choices=("butterworth",)),
        Key("order", "integer", "Filter order; \"auto\" is the smallest meeting the ripple and attenuation.",
            minimum=IIR_ORDER_MIN, maximum=IIR_ORDER_MAX, auto=True),
        _edge("iir", "passband"),
        _edge("iir", "stopband"),
        _ripple("iir"),
        Key("min_stopband_attenuation_db", "number", "Smallest attenuation from the stopband edge to Nyquist.",
            default=40.0, maximum=ATTENUATION_MAX_DB, unit="dB", rule="greater than iir.max_passband_ripple_db"),
        Key("max_error_lsb", "number", "Largest |C - float design| (output LSB, for every input sequence) the "
            "design must prove; it picks the cheapest structure that does (docs/iir-structures.md).",
            default=IIR_MAX_ERROR_LSB_DEFAULT, minimum=0, maximum=32768, exclusive_minimum=True, unit="LSB"),
        Key("structure", "choice", "Fixed-point structure: \"q15\" (int16 states, 32-bit accumulators, "
            "complementary form), \"q31\" (int32 states, Q30 coefficients, 64-bit accumulator); \"auto\" takes "
            "the cheapest (estimated Cortex-M3 cycles) whose proven bound meets iir.max_error_lsb.",
            default=AUTO, choices=(AUTO, *IIR_STRUCTURES)),
    )),
    Table("smoothing", "The thesis's software filters (4.2.5); each sub-table is optional. Inputs, outputs "
          "and thresholds are raw int16 sensor counts.", (
        Key("limit", "table", "Limit (jump-rejection) filter: a sample that jumps more than `threshold` from "
            "the last accepted one is replaced by it.", default=None, keys=(
                Key("threshold", "integer", "Largest accepted jump.", minimum=0, maximum=65535, unit="LSB"),
                Key("max_rejects", "integer", "Accept the new level after this many rejections in a row "
                    "(0 = never: the thesis's form).", default=0, minimum=0, maximum=65535),
            )),
        _window("median", 1, "Median of the last N samples."),
        _window("mean", 1, "Arithmetic mean of blocks of N samples (the output changes once a block)."),
        _window("median_average", 3, "Median-average (anti-pulse) filter, the thesis's final choice: of the "
                "last N samples drop the largest and the smallest, average the rest."),
        _window("moving_average", 1, "Recursive (moving) average over the last N samples."),
        _window("median_average_block", 3, "The thesis's block form of the median-average: one output per "
                "block of N samples (drop the block's largest and smallest, average the rest), held until the "
                "next block completes."),
    )),
    Table("atan2", "Four-quadrant arctangent as a binary angle (65536 = 360 deg); implied with its "
          "defaults by [heading].", (
        Key("max_error_deg", "number", "Largest error over all 2^32 int16 pairs; the design fails if it "
            "cannot prove it.", default=0.006, minimum=0, maximum=ATAN2_MAX_ERROR_DEG_MAX,
            exclusive_minimum=True, unit="deg"),
        Key("method", "choice", "\"auto\" compares lookup tables and minimax polynomials by proven error x "
            "estimated Cortex-M3 cycles.", default=AUTO, choices=("auto", "table", "polynomial")),
        Key("max_table_bytes", "integer", "Flash budget of a lookup table.", default=512, minimum=0,
            maximum=ATAN2_TABLE_BYTES_MAX, unit="bytes"),
    )),
    Table("heading", "Tilt-compensated heading at any attitude. Body axes: x forward, y right, z down; "
          "heading grows clockwise from magnetic north.", (
        Key("mag_axes", "axes", "Body axis x, y, z = sign * magnetometer sensor axis.",
            default=list(DEFAULT_AXES)),
        Key("accel_axes", "axes", "Body axis x, y, z = sign * accelerometer sensor axis (the reading is the "
            "specific force: a level device at rest reads -1 g on body z).", default=list(DEFAULT_AXES)),
        Key("max_error_deg_by_tilt", "pairs", "[tilt up to (deg), largest |fixed point - float64 of the same "
            "algorithm| (deg)] pairs, tilts increasing.", default=[list(p) for p in DEFAULT_HEADING_TARGETS],
            minimum=0, maximum=HEADING_ERROR_DEG_MAX, exclusive_minimum=True, unit="deg",
            rule="tilts in (0, 180] deg, increasing"),
    )),
    Table("declination", "Magnetic declination added to the heading (needs [heading]; absent = 0 deg): "
          "either `degrees`, or a location and date for the World Magnetic Model.", (
        Key("degrees", "number", "Declination, east positive.", default=None, minimum=-180, maximum=180,
            unit="deg", rule="not with the location keys"),
        Key("latitude_deg", "number", "Latitude for the WMM.", default=None, minimum=-90, maximum=90, unit="deg",
            rule="required with longitude_deg and date when degrees is not given"),
        Key("longitude_deg", "number", "Longitude for the WMM.", default=None, minimum=-180, maximum=180,
            unit="deg"),
        Key("altitude_km", "number", "Altitude above the WGS-84 ellipsoid.", default=0.0,
            minimum=DECLINATION_ALTITUDE_KM[0], maximum=DECLINATION_ALTITUDE_KM[1], unit="km"),
        Key("date", "date", "Date of the field (TOML date or \"YYYY-MM-DD\").", default=None),
        Key("model", "choice", "WMM release; \"auto\" takes the one whose 5-year span holds the date.",
            default=AUTO, choices=DECLINATION_MODELS),
    )),
    Table("setreset", "Set/reset of AMR bridges (HMC1021/1022 and the like): the field and the offset from "
          "a reading after a set pulse and one after a reset pulse, a running offset estimate, and the correction "
          "of the samples read between pulses (`<prefix>_setreset.h`).", (
        Key("pulse_interval", "integer", "Samples read between two set/reset pulse pairs (1: every sample is a "
            "pair). The firmware times the pulses; the design states the offset error that follows.", default=20,
            minimum=1, maximum=SETRESET_INTERVAL_MAX, unit="samples"),
        Key("estimate_shift", "integer", "k: each new pair moves the running offset estimate by 2^-k of its "
            "difference (0 = the last pair alone). Larger k averages the pair noise (variance / (2^(k+1) - 1)) "
            "and lags a drifting offset by up to (2^k - 1) pulse intervals of drift.", default=2, minimum=0,
            maximum=SETRESET_SHIFT_MAX),
        Key("max_drift_counts_per_s", "number", "The fastest offset drift (bridge offset against temperature) the "
            "stated tracking bound is for.", default=0.0, minimum=0, unit="counts/s"),
    )),
    Table("accelerometer", "The accelerometer's scale, and the limits its calibration and the mounting alignment "
          "are checked against (`<prefix>_frame_check`, `compassgen calibrate --sensor accel`); implied with its "
          "defaults by [compass].", (
        Key("counts_per_g", "number", "The sensor's nominal sensitivity (raw counts at 1 g).", default=8192.0,
            minimum=0, maximum=32767, exclusive_minimum=True, unit="counts/g"),
        Key("corrected_counts_per_g", "integer", "|corrected acceleration| at 1 g that the calibration maps to "
            "(keep it large: the correction rounds to whole counts).", default=8192, minimum=1,
            maximum=ACCEL_CORRECTED_MAX, unit="counts/g"),
        Key("max_gain_error", "number", "Largest relative difference of a calibrated gain from the nominal "
            "corrected_counts_per_g / counts_per_g.", default=0.2, minimum=0, maximum=1,
            exclusive_minimum=True, exclusive_maximum=True),
        Key("max_cross_axis", "number", "Largest cross-axis term of the calibration, relative to its row's gain.",
            default=0.05, minimum=0, maximum=0.5),
        Key("max_alignment_deg", "number", "Largest mounting rotation (angle of the alignment) accepted.",
            default=10.0, minimum=0, maximum=ALIGNMENT_DEG_MAX, exclusive_minimum=True, unit="deg"),
    )),
    Table("compass", "The per-sample firmware loop (thesis \"Firmware flow\"): each sensor axis through its "
          "filter chain, then each sensor's calibration, the mounting alignment, tilt compensation, heading and "
          "declination (needs [heading]).", (
        Key("mag_filters", "names", "Filters applied in order to each magnetometer axis.", default=[],
            rule=f"names of filters this spec defines ([fir], [iir], [smoothing]), each once, at most "
                 f"{COMPASS_CHAIN_MAX}"),
        Key("accel_filters", "names", "Filters applied in order to each accelerometer axis.", default=[],
            rule="as compass.mag_filters"),
        Key("max_tilt_deg", "number", "Tilt (the angle between body z and down) above which the step sets the "
            "TILT bit of its status word (180 = never).", default=60.0, minimum=0, maximum=180,
            exclusive_minimum=True, unit="deg"),
    )),
    Table("disturbance", "Magnetic disturbance detection (needs [heading]; the compass step uses it when both are "
          "given): per sample the field magnitude |B| and the inclination (angle of the field below the horizontal "
          "plane, from the accelerometer) against reference values, both deviations smoothed, with hysteresis and a "
          "minimum duration. Everything runs in integers with proven ranges.", (
        Key("field_tolerance", "number", "Largest relative deviation of |B| from its reference that is not a "
            "disturbance (the enter threshold).", default=0.035, minimum=0, maximum=0.5, exclusive_minimum=True),
        Key("inclination_tolerance_deg", "number", "Largest deviation of the inclination from its reference that "
            "is not a disturbance (the enter threshold).", default=2.0, minimum=0, maximum=45.0,
            exclusive_minimum=True, unit="deg"),
        Key("release_ratio", "number", "Hysteresis: a disturbance ends only while both deviations stay below this "
            "fraction of their tolerances.", default=0.6, minimum=0, maximum=1.0, exclusive_minimum=True),
        Key("smoothing_s", "number", "Time constant of the one-pole average of both deviations, rounded to a power "
            "of two samples (0 = no smoothing).", default=0.08, minimum=0, maximum=2.0, unit="s",
            rule="at most 1024 samples at sampling.rate_hz"),
        Key("min_duration_s", "number", "A smoothed deviation beyond its tolerance must last this long to be a "
            "disturbance (at least one sample).", default=0.05, minimum=0, maximum=10.0, unit="s"),
        Key("release_s", "number", "Both smoothed deviations must stay below their release thresholds this long "
            "before a disturbance ends (at least one sample).", default=0.5, minimum=0, maximum=60.0, unit="s"),
        Key("accel_tolerance", "number", "The inclination is judged only while |accelerometer| is within this "
            "fraction of the gravity reference (otherwise the accelerometer does not measure gravity alone).",
            default=0.1, minimum=0, maximum=1.0, exclusive_minimum=True),
        Key("field_counts", "integer", "Reference |B| after calibration, in counts (the radius of compassgen "
            "calibrate); the firmware may set or learn another at run time.", default=8192, minimum=1,
            maximum=MAGNITUDE_COUNTS_MAX, unit="counts"),
        Key("gravity_counts", "integer", "Reference |accelerometer| at rest (1 g), in counts.", default=8192,
            minimum=1, maximum=MAGNITUDE_COUNTS_MAX, unit="counts"),
        Key("inclination_deg", "number", "Reference inclination, down positive; \"auto\": the World Magnetic "
            "Model's at the [declination] location and date when one is given, else unknown (the inclination check "
            "is off) until the firmware sets or learns it.", default=AUTO, auto=True, minimum=-90, maximum=90,
            unit="deg"),
        Key("hold_s", "number", "While disturbed, the compass step reports the last trusted heading for at most "
            "this long (0 = never hold).", default=10.0, minimum=0, maximum=600.0, unit="s"),
    )),
    Table("wmm_table", "An on-device table of the World Magnetic Model (declination, inclination, total intensity "
          "and the measured error of each cell) on a latitude/longitude grid, interpolated bilinearly in integers: "
          "declination anywhere, without regenerating the library.", (
        Key("date", "date", "The date the table is evaluated at, its epoch (TOML date or \"YYYY-MM-DD\")."),
        Key("spacing_deg", "number", "Grid spacing in latitude and longitude.", default=5.0, minimum=1.0,
            maximum=30.0, unit="deg", rule="360 / spacing_deg an integer"),
        Key("min_latitude_deg", "number", "Southern edge of the table; further south (the polar cap) the lookup "
            "reports OUTSIDE.", default=-60.0, minimum=-85.0, maximum=0.0, unit="deg",
            rule="a multiple of spacing_deg"),
        Key("max_latitude_deg", "number", "Northern edge of the table (as min_latitude_deg).", default=75.0,
            minimum=0.0, maximum=85.0, unit="deg", rule="a multiple of spacing_deg"),
        Key("altitude_km", "number", "Altitude above the WGS-84 ellipsoid the table is evaluated at.", default=0.0,
            minimum=DECLINATION_ALTITUDE_KM[0], maximum=DECLINATION_ALTITUDE_KM[1], unit="km"),
        Key("model", "choice", "WMM release; \"auto\" takes the one whose 5-year span holds the date.",
            default=AUTO, choices=DECLINATION_MODELS),
        Key("max_drift_deg", "number", "Validity: the table is stated valid on the dates of the model's life span "
            "on which the WMM declination has moved at most this far from its value at the table date, everywhere "
            "in the table outside the WMM caution zone (H < 6000 nT).", default=0.5, minimum=0, maximum=10.0, exclusive_minimum=True, unit="deg"),
        Key("max_table_bytes", "integer", "Flash budget of the table.", default=16384, minimum=64,
            maximum=WMM_TABLE_BYTES_MAX, unit="bytes"),
    )),
)

TABLES: dict[str, Table] = {t.name: t for t in SCHEMA}


# --- the reference page and init's comments -----------------------------------------------

def toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, datetime.date):
        return value.isoformat()
    return str(value)


def allowed_text(key: Key) -> str:
    parts = []
    if key.auto:
        parts.append('"auto"')
    if key.choices:
        parts.append(", ".join(f'"{c}"' for c in key.choices))
    elif key.kind == "axes":
        parts.append("three of +x, -x, +y, -y, +z, -z, each axis once")
    elif key.kind == "boolean":
        parts.append("true or false")
    elif key.kind == "table":
        parts.append("an inline table { " + ", ".join(
            f"{k.name} ({'required' if k.required else 'default ' + toml_value(k.default)}; {allowed_text(k)})"
            for k in key.keys) + " }")
    elif key.range_text():
        parts.append(key.range_text())
    if key.rule:
        parts.append(key.rule)
    return "; ".join(parts) if parts else "-"


def default_text(key: Key) -> str:
    if key.required:
        return "required"
    if key.default is None:
        return "absent"
    return f"`{toml_value(key.default)}`"


def render_toml(values: dict, notes: dict | None = None, title: str = "") -> str:
    """A spec file with the values given (tables in schema order) and, above each table
    and key, its schema text and any note of `notes` ({"table": str, "table.key": str})."""
    notes = notes or {}
    out = [f"# {line}".rstrip() for line in title.splitlines()] if title else []
    for table in SCHEMA:
        if table.name not in values:
            continue
        out += ["", *_comment(table.doc), *_comment(notes.get(table.name, "")), f"[{table.name}]"]
        for key in table.keys:
            if key.name not in values[table.name]:
                continue
            allowed = allowed_text(key)
            out += _comment(f"{key.name}: {key.doc}" + (f" Allowed: {allowed}." if allowed != "-" else "")
                            + f" Default: {default_text(key).strip('`')}.")
            out += _comment(notes.get(f"{table.name}.{key.name}", ""))
            out.append(f"{key.name} = {toml_value(values[table.name][key.name])}")
    return "\n".join(out).lstrip("\n") + "\n"


def _comment(text: str, width: int = 88) -> list[str]:
    import textwrap

    lines = []
    for paragraph in text.split("\n"):
        lines += textwrap.wrap(paragraph, width - 2) or ([""] if paragraph == "" and text else [])
    return [f"# {line}".rstrip() for line in lines if text]

