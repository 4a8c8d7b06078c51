"""The generator's input: a TOML filter spec, parsed and fully validated.

This module only *validates*; it does no filter design (no scipy). Every table and
key is checked, unknown ones are rejected with a "did you mean" hint, and every
error names the dotted field it is about, says what is wrong and what is allowed:

    compass.toml: fir.stopband_edge_hz: 120.0 Hz is at or above Nyquist
    (100.0 Hz for sampling.rate_hz = 200.0)

Schema (defaults in brackets; "req" = required):

    [library]   prefix (req)
    [target]    optional: core ["generic"], int_bits ["auto"], hardware_divide ["auto"],
                long_multiply ["auto"], flash_bytes, ram_bytes (budgets, absent = not
                checked), clock_hz (absent: no CPU load stated), on_device_fit [true]
    [sampling]  rate_hz (req), data_format ["q15"]
    [fir]       taps (req, or "auto" with a target), passband_edge_hz (req),
                stopband_edge_hz (req), max_passband_ripple_db [1.0], window ["kaiser"],
                beta ["auto"], cutoff_hz ["auto"], min_stopband_attenuation_db [absent]
    [iir]       family ["butterworth"], order (req), passband_edge_hz (req),
                stopband_edge_hz (req), max_passband_ripple_db [1.0],
                min_stopband_attenuation_db [40.0], max_error_lsb [8.0],
                structure ["auto"|"q15"|"q31"]

    [smoothing] optional; one sub-table per thesis filter, each optional:
                limit = {threshold (req, LSB 0..65535), max_rejects [0]},
                median / mean / median_average / moving_average /
                median_average_block = {window (req)}

    [atan2]     max_error_deg [0.006], method ["auto"|"table"|"polynomial"],
                max_table_bytes [512]  (implied with defaults by [heading])
    [heading]   mag_axes [["+x","+y","+z"]], accel_axes [["+x","+y","+z"]],
                max_error_deg_by_tilt [[[60, 0.05], [85, 0.2]]]
    [declination] (needs [heading]; absent = 0 deg) either degrees (east positive),
                or latitude_deg (req), longitude_deg (req), date (req, TOML date or
                "YYYY-MM-DD"), altitude_km [0.0], model ["auto"] for the WMM
    [setreset]  pulse_interval [20], estimate_shift [2], max_drift_counts_per_s [0.0]
    [accelerometer] counts_per_g [8192.0], corrected_counts_per_g [8192],
                max_gain_error [0.2], max_cross_axis [0.05], max_alignment_deg [10.0]
                (implied with defaults by [compass])
    [compass]   mag_filters [[]], accel_filters [[]], max_tilt_deg [60.0] (needs [heading])
    [disturbance] (needs [heading]) tolerances, hysteresis, durations, references
    [wmm_table] date (req), spacing_deg [5.0], min/max_latitude_deg [-60, 75], ...

The full list with every default and range is design/schema.py (docs/spec.md).

At least one of [fir] / [iir] / [smoothing] / [atan2] / [heading] must be present.
"""

from __future__ import annotations

import datetime
import difflib
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import schema, spec_templates
from .names import is_name
from .target import CORES, DEFAULT_CORE

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised only on Python 3.10
    import tomli as tomllib

__all__ = [
    "FirSpec",
    "IirSpec",
    "LibrarySpec",
    "TargetSpec",
    "Spec",
    "SmoothingSpec",
    "CompassSpec",
    "Atan2Spec",
    "HeadingSpec",
    "DeclinationSpec",
    "DisturbanceSpec",
    "WmmTableSpec",
    "SetResetSpec",
    "AccelerometerSpec",
    "SpecError",
    "load_spec",
    "parse_spec",
    "spec_to_dict",
]

AUTO = schema.AUTO

# Limits other modules use (the schema holds them all).
FIR_TAPS_MIN, FIR_TAPS_MAX = schema.FIR_TAPS_MIN, schema.FIR_TAPS_MAX
IIR_ORDER_MIN, IIR_ORDER_MAX = schema.IIR_ORDER_MIN, schema.IIR_ORDER_MAX
PREFIX_MAX_LEN = schema.PREFIX_MAX_LEN


# All C keywords (C89..C23) that match the prefix pattern, i.e. lower-case ones.
# A prefix is used bare in some generated identifiers, so it must not be a keyword.
_C_KEYWORDS = frozenset(
    """
    auto break case char const continue default do double else enum extern float
    for goto if inline int long register restrict return short signed sizeof static
    struct switch typedef union unsigned void volatile while
    alignas alignof bool constexpr false nullptr static_assert thread_local true
    typeof typeof_unqual
    """.split()
)

# Valid keys per table, in canonical (output) order: the schema's.
_TABLE_KEYS: dict[str, tuple[str, ...]] = {table.name: table.key_names for table in schema.SCHEMA}
_REQUIRED_TABLES = tuple(table.name for table in schema.SCHEMA if table.required)
_KERNEL_TABLES = ("fir", "iir", "smoothing", "atan2", "heading", "wmm_table")
# The per-axis filters a [compass] chain may name: the filter tables, and the sub-tables
# of [smoothing] (each is a filter of its own name).
_FILTER_TABLES = ("fir", "iir")
_AXIS_RE = re.compile(r"^[+-][xyz]$")
_LOCATION_KEYS = ("latitude_deg", "longitude_deg", "altitude_km", "date", "model")


def _key(table: str, name: str) -> schema.Key:
    """The schema's entry for table.name (name may be "sub.key" inside an inline table)."""
    head, _, sub = name.partition(".")
    key = schema.TABLES[table].key(head)
    return key.sub(sub) if sub else key


# ---------------------------------------------------------------------------
# Public types
# ---------------------------------------------------------------------------
class SpecError(ValueError):
    """A spec is invalid. ``field`` is dotted ("fir.taps"), or "<toml>" for syntax."""

    def __init__(self, field: str, reason: str, source: str | None = None):
        # Pass the constructor arguments as args so the exception pickles (copy,
        # multiprocessing) correctly; the human message comes from __str__.
        super().__init__(field, reason, source)
        self.field = field
        self.reason = reason
        self.source = source

    def __str__(self) -> str:
        head = f"{self.field}: {self.reason}"
        return head if self.source is None else f"{self.source}: {head}"


@dataclass(frozen=True)
class LibrarySpec:
    prefix: str


@dataclass(frozen=True)
class TargetSpec:
    core: str                       # a key of design.target.CORES
    int_bits: int | None            # None = "auto": the core's
    hardware_divide: bool | None    # None = "auto"
    long_multiply: bool | None      # None = "auto"
    flash_bytes: int | None         # budget; None = not checked
    ram_bytes: int | None
    on_device_fit: bool
    clock_hz: int | None = None     # None = no CPU load stated


@dataclass(frozen=True)
class FirSpec:
    taps: int | None  # None = "auto": the fewest meeting min_stopband_attenuation_db
    passband_edge_hz: float
    stopband_edge_hz: float
    max_passband_ripple_db: float
    window: str
    beta: float | None  # None = "auto": scan beta for maximum stopband attenuation
    cutoff_hz: float | None  # None = "auto": chosen by the design code
    min_stopband_attenuation_db: float | None = None  # None: no target


@dataclass(frozen=True)
class IirSpec:
    family: str
    order: int | None  # None = "auto": minimum order meeting ripple/attenuation
    passband_edge_hz: float
    stopband_edge_hz: float
    max_passband_ripple_db: float
    min_stopband_attenuation_db: float
    max_error_lsb: float = schema.IIR_MAX_ERROR_LSB_DEFAULT  # largest proven |C - float| the design accepts
    structure: str | None = None  # None = "auto": the cheapest structure meeting max_error_lsb


@dataclass(frozen=True)
class SmoothingSpec:
    kind: str          # limit, median, mean, median_average, moving_average, median_average_block
    window: int        # N samples (1 for limit)
    threshold: int     # limit only: largest accepted jump, LSB
    max_rejects: int   # limit only: accept a new level after this many rejections (0 = never)


@dataclass(frozen=True)
class Atan2Spec:
    max_error_deg: float     # over all 2^32 int16 pairs; the design fails if it cannot meet it
    method: str              # "auto": compare LUT and polynomial designs by error x cycles
    max_table_bytes: int     # flash budget of a lookup table


@dataclass(frozen=True)
class HeadingSpec:
    # Body axis i (x forward, y right, z down) = sign * sensor axis, e.g. ("+x", "-y", "-z").
    mag_axes: tuple[str, str, str]
    accel_axes: tuple[str, str, str]
    # (tilt up to, deg; largest |fixed point - float64 of the same algorithm|, deg)
    max_error_deg_by_tilt: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class DeclinationSpec:
    degrees: float | None          # given (east positive); None = computed from the WMM
    latitude_deg: float | None
    longitude_deg: float | None
    altitude_km: float
    date: datetime.date | None
    model: str                     # "auto" = the WMM release whose 5-year span holds date


@dataclass(frozen=True)
class SetResetSpec:
    pulse_interval: int            # samples between two set/reset pulse pairs
    estimate_shift: int            # k: the running offset estimate moves 2^-k of each difference
    max_drift_counts_per_s: float  # the drift the tracking bound is stated for


@dataclass(frozen=True)
class AccelerometerSpec:
    counts_per_g: float            # nominal raw sensitivity
    corrected_counts_per_g: int    # |corrected| at 1 g
    max_gain_error: float          # relative, of each calibrated gain from the nominal one
    max_cross_axis: float          # |off-diagonal| / diagonal of the calibration matrix
    max_alignment_deg: float       # largest mounting rotation accepted


@dataclass(frozen=True)
class CompassSpec:
    mag_filters: tuple[str, ...]    # filter names, applied in order to each axis
    accel_filters: tuple[str, ...]
    max_tilt_deg: float = 60.0      # the step's TILT bit above this tilt


@dataclass(frozen=True)
class DisturbanceSpec:
    field_tolerance: float          # relative |B| deviation (enter threshold)
    inclination_tolerance_deg: float
    release_ratio: float            # release thresholds = ratio * tolerances
    smoothing_s: float
    min_duration_s: float
    release_s: float
    accel_tolerance: float          # inclination judged only while | |a| - g | <= this * g
    field_counts: int               # default references
    gravity_counts: int
    inclination_deg: float | None   # None = "auto" (WMM at the declination's location, else unknown)
    hold_s: float


@dataclass(frozen=True)
class WmmTableSpec:
    date: datetime.date
    spacing_deg: float
    min_latitude_deg: float
    max_latitude_deg: float
    altitude_km: float
    model: str
    max_drift_deg: float
    max_table_bytes: int


@dataclass(frozen=True)
class Spec:
    library: LibrarySpec
    sample_rate_hz: float
    data_format: str
    fir: FirSpec | None
    iir: IirSpec | None
    smoothing: tuple[SmoothingSpec, ...] = ()
    atan2: Atan2Spec | None = None
    heading: HeadingSpec | None = None
    declination: DeclinationSpec | None = None
    compass: CompassSpec | None = None
    disturbance: DisturbanceSpec | None = None
    wmm_table: WmmTableSpec | None = None
    target: TargetSpec | None = None   # None: no [target] table (design.target's generic core)
    setreset: SetResetSpec | None = None
    accelerometer: AccelerometerSpec | None = None


# ---------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------
def load_spec(path: str | Path | None = None) -> Spec:
    """Read and validate a TOML spec file. Errors carry the path as ``source``.
    Without a path: the thesis template (design/spec_templates.py), the default design.

    OSError (missing file, permissions) propagates unchanged.
    """
    if path is None:
        return parse_spec(spec_templates.THESIS.values, source=f"<{spec_templates.DEFAULT_TEMPLATE} template>")
    path = Path(path)
    source = str(path)
    raw = path.read_bytes()
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SpecError("<toml>", f"file is not valid UTF-8 ({exc}); TOML must be UTF-8", source) from None
    except tomllib.TOMLDecodeError as exc:
        # tomllib's message already ends with "(at line N, column M)".
        raise SpecError("<toml>", f"invalid TOML syntax: {exc}", source) from None
    return parse_spec(data, source=source)


def parse_spec(data: dict, source: str | None = None) -> Spec:
    """Validate an already-parsed spec mapping (e.g. from tomllib) into a Spec."""
    v = _Validator(source)
    if not isinstance(data, dict):
        raise v.error("<root>", f"spec must be a table (dict), got {_describe(data)}")

    # Top level: only known tables, each a table.
    for name in data:
        if name not in _TABLE_KEYS:
            raise v.error(name, f"unknown table '{name}'{_suggest(name, _TABLE_KEYS)}")
    for name, value in data.items():
        if not isinstance(value, dict):
            raise v.error(name, f"must be a table [{name}], got {_describe(value)}")
    for name in _REQUIRED_TABLES:
        if name not in data:
            raise v.error(name, f"required table [{name}] is missing")
    if not any(name in data for name in _KERNEL_TABLES):
        raise v.error("<root>", "no filter table: at least one of [fir], [iir] or [smoothing] is required "
                                "(or a kernel table: [atan2], [heading], [wmm_table])")
    for name in ("declination", "disturbance"):
        if name in data and "heading" not in data:
            raise v.error(name, f"[{name}] is only used with [heading]: add a [heading] table")

    # Reject unknown keys in every table before looking at any value, so a typo
    # such as "tapz" is reported as a typo rather than as "taps is missing".
    for name, table in data.items():
        for key in table:
            if key not in _TABLE_KEYS[name]:
                raise v.error(
                    f"{name}.{key}",
                    f"unknown key '{key}' in [{name}]{_suggest(key, _TABLE_KEYS[name])}",
                )

    library = _parse_library(v, data["library"])
    target = _parse_target(v, data["target"]) if "target" in data else None
    rate_hz, data_format = _parse_sampling(v, data["sampling"])
    fir = _parse_fir(v, data["fir"], rate_hz) if "fir" in data else None
    iir = _parse_iir(v, data["iir"], rate_hz) if "iir" in data else None
    smoothing = _parse_smoothing(v, data.get("smoothing", {}))
    # [heading] needs the atan2 kernel and a declination: absent tables get their defaults.
    has_heading = "heading" in data
    atan2 = _parse_atan2(v, data["atan2"]) if "atan2" in data else (_parse_atan2(v, {}) if has_heading else None)
    heading = _parse_heading(v, data["heading"]) if has_heading else None
    declination = _parse_declination(v, data.get("declination", {"degrees": 0.0})) if has_heading else None
    compass = _parse_compass(v, data["compass"], data) if "compass" in data else None
    disturbance = _parse_disturbance(v, data["disturbance"], rate_hz) if "disturbance" in data else None
    wmm_table = _parse_wmm_table(v, data["wmm_table"]) if "wmm_table" in data else None
    setreset = _parse_table(v, data["setreset"], "setreset", SetResetSpec) if "setreset" in data else None
    # [compass] checks the accelerometer calibration and the alignment: an absent table gets its defaults.
    has_accel = "accelerometer" in data or compass is not None
    accelerometer = _parse_table(v, data.get("accelerometer", {}), "accelerometer", AccelerometerSpec) \
        if has_accel else None
    return Spec(library=library, sample_rate_hz=rate_hz, data_format=data_format, fir=fir, iir=iir,
                smoothing=smoothing, atan2=atan2, heading=heading, declination=declination,
                compass=compass, disturbance=disturbance, wmm_table=wmm_table, target=target, setreset=setreset,
                accelerometer=accelerometer)


def spec_to_dict(spec: Spec) -> dict:
    """Canonical plain-dict form of a Spec (every key, auto values as "auto").

    ``parse_spec(spec_to_dict(s)) == s``. Absent filter tables are omitted.
    """
    out: dict[str, Any] = {
        "library": {"prefix": spec.library.prefix},
        "sampling": {"rate_hz": spec.sample_rate_hz, "data_format": spec.data_format},
    }
    if spec.target is not None:
        out["target"] = _target_dict(spec.target)
    if spec.fir is not None:
        f = spec.fir
        out["fir"] = {
            "taps": f.taps,
            "passband_edge_hz": f.passband_edge_hz,
            "stopband_edge_hz": f.stopband_edge_hz,
            "max_passband_ripple_db": f.max_passband_ripple_db,
            "window": f.window,
            "beta": AUTO if f.beta is None else f.beta,
            "cutoff_hz": AUTO if f.cutoff_hz is None else f.cutoff_hz,
        }
        if f.taps is None:
            out["fir"]["taps"] = AUTO
        if f.min_stopband_attenuation_db is not None:
            out["fir"]["min_stopband_attenuation_db"] = f.min_stopband_attenuation_db
    if spec.iir is not None:
        i = spec.iir
        out["iir"] = {
            "family": i.family,
            "order": AUTO if i.order is None else i.order,
            "passband_edge_hz": i.passband_edge_hz,
            "stopband_edge_hz": i.stopband_edge_hz,
            "max_passband_ripple_db": i.max_passband_ripple_db,
            "min_stopband_attenuation_db": i.min_stopband_attenuation_db,
            "max_error_lsb": i.max_error_lsb,
            "structure": AUTO if i.structure is None else i.structure,
        }
    if spec.smoothing:
        out["smoothing"] = {
            f.kind: {k.name: getattr(f, k.name) for k in _key("smoothing", f.kind).keys}
            for f in spec.smoothing
        }
    if spec.atan2 is not None:
        a = spec.atan2
        out["atan2"] = {"max_error_deg": a.max_error_deg, "method": a.method, "max_table_bytes": a.max_table_bytes}
    if spec.heading is not None:
        h = spec.heading
        out["heading"] = {
            "mag_axes": list(h.mag_axes),
            "accel_axes": list(h.accel_axes),
            "max_error_deg_by_tilt": [list(pair) for pair in h.max_error_deg_by_tilt],
        }
    if spec.declination is not None:
        d = spec.declination
        if d.degrees is not None:
            out["declination"] = {"degrees": d.degrees}
        else:
            out["declination"] = {
                "latitude_deg": d.latitude_deg,
                "longitude_deg": d.longitude_deg,
                "altitude_km": d.altitude_km,
                "date": d.date.isoformat(),
                "model": d.model,
            }
    if spec.compass is not None:
        out["compass"] = {"mag_filters": list(spec.compass.mag_filters),
                          "accel_filters": list(spec.compass.accel_filters),
                          "max_tilt_deg": spec.compass.max_tilt_deg}
    if spec.disturbance is not None:
        out["disturbance"] = {key: getattr(spec.disturbance, key) for key in _TABLE_KEYS["disturbance"]}
        if spec.disturbance.inclination_deg is None:
            out["disturbance"]["inclination_deg"] = AUTO
    if spec.wmm_table is not None:
        out["wmm_table"] = {key: getattr(spec.wmm_table, key) for key in _TABLE_KEYS["wmm_table"]}
        out["wmm_table"]["date"] = spec.wmm_table.date.isoformat()
    for name in ("setreset", "accelerometer"):
        table = getattr(spec, name)
        if table is not None:
            out[name] = {key: getattr(table, key) for key in _TABLE_KEYS[name]}
    return out


def _target_dict(t: TargetSpec) -> dict:
    out = {"core": t.core}
    for key in ("int_bits", "hardware_divide", "long_multiply"):
        value = getattr(t, key)
        out[key] = AUTO if value is None else value
    for key in ("flash_bytes", "ram_bytes", "clock_hz"):   # absent budgets stay absent (TOML has no null)
        if getattr(t, key) is not None:
            out[key] = getattr(t, key)
    out["on_device_fit"] = t.on_device_fit
    return out


# ---------------------------------------------------------------------------
# Per-table parsing
# ---------------------------------------------------------------------------
def _parse_library(v: _Validator, t: dict) -> LibrarySpec:
    prefix = v.read(t, "library", "prefix")
    # Lower-case start so the prefix cannot collide with reserved identifiers (_X, __x)
    # or macro-style names; 12 characters keep generated names readable.
    if not is_name(prefix, PREFIX_MAX_LEN):
        raise v.error(
            "library.prefix",
            f"{prefix!r} is not a valid prefix: must start with a lower-case letter, "
            f"contain only a-z, 0-9 and '_', and be at most {PREFIX_MAX_LEN} characters",
        )
    if prefix in _C_KEYWORDS:
        raise v.error("library.prefix", f"{prefix!r} is a C keyword; choose another prefix")
    return LibrarySpec(prefix=prefix)


def _parse_target(v: _Validator, t: dict) -> TargetSpec:
    core = v.read(t, "target", "core")
    int_bits = v.read(t, "target", "int_bits")
    if int_bits is not None:
        if int_bits not in schema.INT_BITS:
            raise v.error("target.int_bits", f"{int_bits} is not supported: int has 16 or 32 bits (or \"auto\")")
        own = CORES[core].int_bits
        if core != DEFAULT_CORE and int_bits != own:
            raise v.error("target.int_bits", f"{int_bits} does not match target.core = {core!r}, whose int has "
                                             f"{own} bits (\"auto\" takes it)")
    return TargetSpec(core=core, int_bits=int_bits, hardware_divide=v.read(t, "target", "hardware_divide"),
                      long_multiply=v.read(t, "target", "long_multiply"),
                      flash_bytes=v.read(t, "target", "flash_bytes"), ram_bytes=v.read(t, "target", "ram_bytes"),
                      on_device_fit=v.read(t, "target", "on_device_fit"), clock_hz=v.read(t, "target", "clock_hz"))


def _parse_sampling(v: _Validator, t: dict) -> tuple[float, str]:
    rate_hz = v.read(t, "sampling", "rate_hz")
    data_format = v.read(t, "sampling", "data_format")
    return rate_hz, data_format


def _parse_fir(v: _Validator, t: dict, rate_hz: float) -> FirSpec:
    taps = v.read(t, "fir", "taps")
    fpass, fstop = _parse_edges(v, t, "fir", rate_hz)
    ripple = v.read(t, "fir", "max_passband_ripple_db")
    window = v.read(t, "fir", "window")
    beta = v.read(t, "fir", "beta")
    cutoff = v.read(t, "fir", "cutoff_hz")
    atten = v.read(t, "fir", "min_stopband_attenuation_db")
    if taps is None and atten is None:
        raise v.error("fir.taps", "\"auto\" needs a target: give fir.min_stopband_attenuation_db (dB), "
                                  "or a tap count")
    if atten is not None and not atten > ripple:
        raise v.error("fir.min_stopband_attenuation_db",
                      f"{atten} dB must be greater than fir.max_passband_ripple_db ({ripple} dB)")
    if cutoff is not None and not fpass < cutoff < fstop:
        raise v.error(
            "fir.cutoff_hz",
            f"{cutoff} Hz must be \"auto\" or strictly between fir.passband_edge_hz "
            f"({fpass} Hz) and fir.stopband_edge_hz ({fstop} Hz)",
        )
    return FirSpec(
        taps=taps,
        passband_edge_hz=fpass,
        stopband_edge_hz=fstop,
        max_passband_ripple_db=ripple,
        window=window,
        beta=beta,
        cutoff_hz=cutoff,
        min_stopband_attenuation_db=atten,
    )


def _parse_iir(v: _Validator, t: dict, rate_hz: float) -> IirSpec:
    family = v.read(t, "iir", "family")
    order = v.read(t, "iir", "order")
    fpass, fstop = _parse_edges(v, t, "iir", rate_hz)
    ripple = v.read(t, "iir", "max_passband_ripple_db")
    atten = v.read(t, "iir", "min_stopband_attenuation_db")
    if not atten > ripple:
        raise v.error(
            "iir.min_stopband_attenuation_db",
            f"{atten} dB is out of range: must be greater than iir.max_passband_ripple_db "
            f"({ripple} dB) and at most {schema.ATTENUATION_MAX_DB} dB",
        )
    return IirSpec(
        family=family,
        order=order,
        passband_edge_hz=fpass,
        stopband_edge_hz=fstop,
        max_passband_ripple_db=ripple,
        min_stopband_attenuation_db=atten,
        max_error_lsb=v.read(t, "iir", "max_error_lsb"),
        structure=None if v.read(t, "iir", "structure") == AUTO else v.read(t, "iir", "structure"),
    )


def _parse_compass(v: _Validator, t: dict, data: dict) -> CompassSpec:
    """The per-sensor filter chains; every name must be a filter this spec defines."""
    if "heading" not in data:
        raise v.error("compass", "[compass] runs tilt compensation and heading: add a [heading] table")
    defined = [name for name in _FILTER_TABLES if name in data] + list(data.get("smoothing", {}))
    chains = []
    for key in ("mag_filters", "accel_filters"):
        field = f"compass.{key}"
        chain = t.get(key, [])
        if not isinstance(chain, list) or not all(isinstance(name, str) for name in chain):
            raise v.error(field, f"must be a list of filter names, got {_describe(chain)}")
        if len(chain) > schema.COMPASS_CHAIN_MAX:
            raise v.error(field, f"at most {schema.COMPASS_CHAIN_MAX} filters a chain, got {len(chain)}")
        for name in chain:
            if name not in defined:
                where = "/".join(f"[{n}]" for n in _FILTER_TABLES) if name in _FILTER_TABLES else "[smoothing]"
                hint = (f"; defined filters: {', '.join(defined)}" if defined else "; the spec defines no filters")
                raise v.error(field, f"'{name}' is not a filter of this spec (define it in {where}){hint}")
        if len(set(chain)) != len(chain):
            raise v.error(field, f"a filter appears twice in {chain}: each has one state per axis")
        chains.append(tuple(chain))
    return CompassSpec(*chains, max_tilt_deg=v.read(t, "compass", "max_tilt_deg"))


def _parse_disturbance(v: _Validator, t: dict, rate_hz: float) -> DisturbanceSpec:
    values = {key: v.read(t, "disturbance", key) for key in _TABLE_KEYS["disturbance"]}
    if values["smoothing_s"] * rate_hz > 1024:
        raise v.error("disturbance.smoothing_s",
                      f"{values['smoothing_s']} s is {values['smoothing_s'] * rate_hz:.0f} samples at "
                      f"sampling.rate_hz = {rate_hz}: at most 1024 samples")
    return DisturbanceSpec(**values)


def _parse_wmm_table(v: _Validator, t: dict) -> WmmTableSpec:
    values = {key: v.read(t, "wmm_table", key) for key in _TABLE_KEYS["wmm_table"] if key != "date"}
    values["date"] = _parse_date(v, t, "wmm_table")
    spacing = values["spacing_deg"]
    if abs(360.0 / spacing - round(360.0 / spacing)) > 1e-9:
        raise v.error("wmm_table.spacing_deg", f"{spacing} deg does not divide 360 deg into whole cells "
                                              "(e.g. 2.5, 3, 4, 5, 6, 7.5, 10, 15)")
    for key in ("min_latitude_deg", "max_latitude_deg"):
        if abs(values[key] / spacing - round(values[key] / spacing)) > 1e-9:
            raise v.error(f"wmm_table.{key}", f"{values[key]} deg is not a multiple of wmm_table.spacing_deg "
                                              f"({spacing} deg)")
    if values["max_latitude_deg"] - values["min_latitude_deg"] < spacing:
        raise v.error("wmm_table.max_latitude_deg", "the table needs at least one row of cells: "
                                                    "max_latitude_deg - min_latitude_deg >= spacing_deg")
    return WmmTableSpec(**values)


def _parse_table(v: _Validator, t: dict, table: str, spec_type):
    """A table of plain keys (schema types, ranges and defaults) as its spec dataclass."""
    return spec_type(**{key: v.read(t, table, key) for key in _TABLE_KEYS[table]})


def _parse_smoothing(v: _Validator, t: dict) -> tuple[SmoothingSpec, ...]:
    filters = []
    for kind in _TABLE_KEYS["smoothing"]:  # fixed order: the generated output is stable
        if kind not in t:
            continue
        table = f"smoothing.{kind}"
        sub = t[kind]
        if not isinstance(sub, dict):
            raise v.error(table, f"must be a table, e.g. {kind} = {{ ... }}, got {_describe(sub)}")
        keys = _key("smoothing", kind).keys
        names = tuple(k.name for k in keys)
        for key in sub:
            if key not in names:
                raise v.error(f"{table}.{key}", f"unknown key '{key}' in [{table}]{_suggest(key, names)}")
        values = {k.name: v.read(sub, "smoothing", f"{kind}.{k.name}") for k in keys}
        # A filter's parameters: a window (1 for the limit filter), or a threshold.
        filters.append(SmoothingSpec(kind, values.get("window", 1), values.get("threshold", 0),
                                     values.get("max_rejects", 0)))
    return tuple(filters)


def _parse_atan2(v: _Validator, t: dict) -> Atan2Spec:
    return Atan2Spec(max_error_deg=v.read(t, "atan2", "max_error_deg"), method=v.read(t, "atan2", "method"),
                     max_table_bytes=v.read(t, "atan2", "max_table_bytes"))


def _parse_heading(v: _Validator, t: dict) -> HeadingSpec:
    axes = {key: _parse_axes(v, t, key) for key in ("mag_axes", "accel_axes")}
    field = "heading.max_error_deg_by_tilt"
    key = _key("heading", "max_error_deg_by_tilt")
    pairs = t.get("max_error_deg_by_tilt", key.default)
    shape = "an array of [tilt_deg, max_error_deg] pairs, e.g. [[60, 0.05], [85, 0.2]]"
    if not isinstance(pairs, list) or not pairs:
        raise v.error(field, f"must be {shape}, got {_describe(pairs)}")
    targets = []
    for k, pair in enumerate(pairs):
        if not isinstance(pair, list) or len(pair) != 2:
            raise v.error(field, f"entry {k} must be a [tilt_deg, max_error_deg] pair, got {_describe(pair)}")
        tilt = v._check_number(field, pair[0], "a number (tilt, deg)")
        error = v._check_number(field, pair[1], "a number (max error, deg)")
        if not 0 < tilt <= 180:
            raise v.error(field, f"entry {k}: tilt {tilt} deg must be > 0 and <= 180 deg")
        if not key.in_range(error):
            raise v.error(field, f"entry {k}: max error {error} deg must be {key.range_text()}")
        if targets and tilt <= targets[-1][0]:
            raise v.error(field, f"entry {k}: tilts must increase ({tilt} deg after {targets[-1][0]} deg)")
        targets.append((tilt, error))
    return HeadingSpec(mag_axes=axes["mag_axes"], accel_axes=axes["accel_axes"],
                       max_error_deg_by_tilt=tuple(targets))


def _parse_axes(v: _Validator, t: dict, key: str) -> tuple[str, str, str]:
    field = f"heading.{key}"
    axes = t.get(key, _key("heading", key).default)
    shape = 'three signed sensor axes for body x, y, z, e.g. ["+x", "-y", "-z"]'
    if not isinstance(axes, list) or len(axes) != 3 or not all(isinstance(a, str) for a in axes):
        raise v.error(field, f"must be {shape}, got {_describe(axes)}")
    for a in axes:
        if not _AXIS_RE.match(a):
            raise v.error(field, f"{a!r} is not a signed axis: use one of +x, -x, +y, -y, +z, -z")
    letters = [a[1] for a in axes]
    if sorted(letters) != ["x", "y", "z"]:
        raise v.error(field, f"{axes} must use each sensor axis x, y, z exactly once")
    return tuple(axes)


def _parse_declination(v: _Validator, t: dict) -> DeclinationSpec:
    if "degrees" in t:
        for key in _LOCATION_KEYS:
            if key in t:
                raise v.error(f"declination.{key}",
                              "give either declination.degrees or a location and date for the WMM, not both")
        degrees = v.read(t, "declination", "degrees", required=True)
        return DeclinationSpec(degrees=degrees, latitude_deg=None, longitude_deg=None, altitude_km=0.0,
                               date=None, model=AUTO)
    if not t:
        raise v.error("declination", "give declination.degrees, or latitude_deg, longitude_deg and date for the WMM")
    lat = v.read(t, "declination", "latitude_deg", required=True)
    lon = v.read(t, "declination", "longitude_deg", required=True)
    alt = v.read(t, "declination", "altitude_km", what="outside the WMM's range")
    date = _parse_date(v, t, "declination")
    model = v.read(t, "declination", "model")
    return DeclinationSpec(degrees=None, latitude_deg=lat, longitude_deg=lon, altitude_km=alt, date=date, model=model)


def _parse_date(v: _Validator, t: dict, table: str) -> datetime.date:
    value = v._get(t, table, "date", _MISSING)
    # TOML offset/local date-times are datetime.datetime (a date subclass): a day is wanted.
    if isinstance(value, datetime.date) and not isinstance(value, datetime.datetime):
        return value
    if isinstance(value, str):
        try:
            return datetime.date.fromisoformat(value)
        except ValueError:
            pass
    raise v.error(f"{table}.date", f"must be a date (TOML 2017-06-01 or \"YYYY-MM-DD\"), got {_describe(value)}")


def _parse_edges(v: _Validator, t: dict, table: str, rate_hz: float) -> tuple[float, float]:
    """Check 0 < passband < stopband < Nyquist, naming the offending edge."""
    nyquist = rate_hz / 2
    edges = {}
    for key in ("passband_edge_hz", "stopband_edge_hz"):
        f = v.read(t, table, key)
        if f >= nyquist:
            raise v.error(
                f"{table}.{key}",
                f"{f} Hz is at or above Nyquist ({nyquist} Hz for sampling.rate_hz = {rate_hz})",
            )
        edges[key] = f
    fpass, fstop = edges["passband_edge_hz"], edges["stopband_edge_hz"]
    if fstop <= fpass:
        raise v.error(
            f"{table}.stopband_edge_hz",
            f"{fstop} Hz must be above {table}.passband_edge_hz ({fpass} Hz); "
            f"only low-pass filters are supported",
        )
    return fpass, fstop


# ---------------------------------------------------------------------------
# Typed key readers
# ---------------------------------------------------------------------------
_MISSING = object()


class _Validator:
    """Typed getters that raise SpecError with the right field and source."""

    def __init__(self, source: str | None):
        self.source = source

    def error(self, field: str, reason: str) -> SpecError:
        return SpecError(field, reason, self.source)

    def read(self, t: dict, table: str, name: str, required: bool = False, what: str = "out of range") -> Any:
        """The value of `name` in `t` checked against the schema's key table.name (name may be
        "sub.key", t then being the inline table): its type, "auto" (returned as None),
        range or choices; the schema's default when absent (required=True: no default)."""
        key = _key(table, name)
        field = f"{table}.{name}"
        value = t.get(name.rpartition(".")[2], _MISSING)
        if value is _MISSING:
            if key.required or required:
                head, _, last = field.rpartition(".")
                raise self.error(field, f"required key '{last}' is missing from [{head}]")
            return None if key.auto and key.default == AUTO else key.default
        if key.auto and value == AUTO:
            return None
        auto = '"auto" or ' if key.auto else ""
        if key.kind == "integer":
            return self._check_integer(field, value, int(key.minimum), int(key.maximum), auto)
        if key.kind == "number":
            number = self._check_number(field, value, 'a number or "auto"' if key.auto else "a number")
            if not key.in_range(number):
                unit = f" {key.unit}" if key.unit else ""
                raise self.error(field, f"{number}{unit} is {what}: must be {auto}{key.range_text()}")
            return number
        if key.kind == "boolean":
            if not isinstance(value, bool):
                raise self.error(field, f"must be {auto}true or false, got {_describe(value)}")
            return value
        if not isinstance(value, str):
            raise self.error(field, f"must be a string, got {_describe(value)}")
        if key.kind == "choice" and value not in key.choices:
            options = ", ".join(repr(a) for a in key.choices)
            raise self.error(field, f"{value!r} is not supported; allowed: {options}")
        return value

    def _get(self, t: dict, table: str, key: str, default: Any) -> Any:
        value = t.get(key, default)
        if value is _MISSING:
            raise self.error(f"{table}.{key}", f"required key '{key}' is missing from [{table}]")
        return value

    def _check_number(self, field: str, value: Any, what: str) -> float:
        # bool is a subclass of int in Python; TOML true/false is never a number.
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(field, f"must be {what}, got {_describe(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(field, f"must be a finite number, got {value}")
        return value

    def _check_integer(self, field: str, value: Any, lo: int, hi: int, auto: str) -> int:
        allowed = f"must be {auto}an integer from {lo} to {hi}"
        # Floats are rejected even when integral (20.0): a tap count is a count.
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(field, f"{allowed}, got {_describe(value)}")
        if not lo <= value <= hi:
            raise self.error(field, f"{allowed}, got {value}")
        return value


def _describe(value: Any) -> str:
    """Name a value's TOML type for error messages ("string 'abc'", "boolean true")."""
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, float):
        return f"float {value}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return f"{type(value).__name__} {value!r}"  # TOML dates/times


def _suggest(name: str, valid) -> str:
    """'; did you mean 'x'?' for a near miss, else the list of valid names."""
    valid = list(valid)
    close = difflib.get_close_matches(name, valid, n=1)
    if close:
        return f"; did you mean '{close[0]}'? (valid: {', '.join(valid)})"
    return f"; valid: {', '.join(valid)}"
