"""The probe program of the target matrix, generated from a library's manifest.json.

Every kernel of the manifest gets a driver: a kernel with the filter API
(`int16_t <base>_step(<state> *state, int16_t x)` plus init and process) gets the filter
driver with no entry anywhere; any other kind needs one line in DRIVERS naming its
driver template in csrc/drivers/. A kind with neither is an error, so a new kernel
cannot silently stay out of the matrix."""
from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path

from compassgen.codegen.render import fill

# manifest kind -> driver template (csrc/drivers/); filters need no line.
DRIVERS = {
    "atan2": "atan2.c.in",
    "heading": "heading.c.in",
    "calibration": "calibration.c.in",
    "setreset": "setreset.c.in",
    "frame": "frame.c.in",  # uses probe_hash_params and probe_hash_corrected (calibration)
    # uses probe_ring (calibration), probe_hash_heading (heading), probe_alignment and
    # probe_accel_cal (frame)
    "compass": "compass.c.in",
    "disturbance": "disturbance.c.in",
    "wmm_table": "wmm_table.c.in",
}


def calibration_blocks(name: str, entry: dict, prefix: str) -> dict:
    """The calibration driver's fit part (drivers/calibration_fit.c.in and its two calls),
    left out for a library without the on-device fits (spec target.on_device_fit = false)."""
    if entry.get("on_device", {}).get("generated", True) is False:
        return {"fit_driver": [], "fit_call": [], "fit_cost": []}
    return {"fit_driver": fill("calibration_fit.c.in", _read("drivers", "calibration_fit.c.in"), prefix,
                               {"name": name}),
            "fit_call": [f"h = probe_{name}_fit(h, &params);"], "fit_cost": [f"probe_{name}_fit_cost(raw);"]}


# manifest kind -> the values a driver takes besides its name (parts that depend on the entry)
DRIVER_BLOCKS = {"calibration": calibration_blocks}

FILTER_STEP = re.compile(r"^int16_t (\w+)\((\w+) \*state, int16_t x\)$")
FUNCTION = re.compile(r"(\w+)\(")


def csrc() -> Path:
    """targets/csrc: the probe template, the drivers and the target glue."""
    return Path(str(resources.files(__package__).joinpath("csrc")))


def _read(*parts: str) -> str:
    return csrc().joinpath(*parts).read_text(encoding="utf-8")


def _function(signature: str) -> str:
    return FUNCTION.search(signature).group(1)


def filter_values(name: str, c: dict) -> dict | None:
    """The filter driver's values for a kernel with the filter API, else None."""
    step = FILTER_STEP.match(c.get("step", ""))
    if step is None or "init" not in c or "process" not in c:
        return None
    return {"name": name, "state_type": step.group(2), "step": step.group(1), "init": _function(c["init"]),
            "process": _function(c["process"])}


def accel_gain(kernels: dict) -> float:
    """The spec's nominal accelerometer gain (corrected counts per raw count)."""
    return kernels["frame"]["accelerometer_limits"]["nominal_gain"]


def accel_cal_values(kernels: dict) -> dict:
    """The frame driver's accelerometer calibration: the nominal gain in the struct's
    Q(15 - shift) at the smallest shift that leaves 25 % of headroom, +-1 % on two axes,
    cross-axis terms of 1 %."""
    gain = accel_gain(kernels)
    shift = max(0, min(15, math.ceil(math.log2(gain * 1.25))))
    q = gain * 2.0 ** (15 - shift)
    return {"accel_shift": shift, "accel_gain": round(q), "accel_gain_lo": round(q * 0.99),
            "accel_gain_hi": round(q * 1.01), "accel_cross": round(q * 0.01)}


def accel_scale_values(kernels: dict) -> dict:
    """The compass driver's raw accelerometer scale: 1 g in raw counts that the nominal
    gain maps to 8192 corrected counts."""
    return {"accel_one_g": max(1, min(16384, round(8192 / accel_gain(kernels))))}


# manifest kind -> the values its driver takes beyond its name (read from the manifest)
DRIVER_VALUES = {"frame": accel_cal_values, "compass": accel_scale_values}


def driver(name: str, kernels: dict, prefix: str) -> str:
    """The C driver `probe_<name>()` of one manifest kernel."""
    entry = kernels[name]
    values = filter_values(name, entry["c"])
    if values is not None:
        return fill("filter.c.in", _read("drivers", "filter.c.in"), None, values)
    kind = entry["kind"]
    if kind not in DRIVERS:
        raise KeyError(f"kernel {name!r} (kind {kind!r}) has no probe driver: add a line to "
                       f"targets/probe.py DRIVERS and its template in targets/csrc/drivers/")
    template = DRIVERS[kind]
    blocks = DRIVER_BLOCKS[kind](name, entry, prefix) if kind in DRIVER_BLOCKS else {}
    extra = DRIVER_VALUES[kind](kernels) if kind in DRIVER_VALUES else {}
    return fill(template, _read("drivers", template), prefix, {"name": name, **blocks, **extra})


def probe_source(manifest: dict, omit=()) -> str:
    """probe.c for the library the manifest describes, without the kernels in `omit`."""
    kernels = {name: entry for name, entry in manifest["kernels"].items() if name not in omit}
    includes = [f'#include "{entry["c"]["header"]}"' for entry in kernels.values()]
    drivers = "\n".join(driver(name, kernels, manifest["prefix"]) for name in kernels)
    calls = [line for name in kernels for line in ("probe_rng = PROBE_SEED;", f"probe_{name}();")]
    return fill("probe.c.in", _read("probe.c.in"), None, {"includes": includes, "drivers": drivers, "calls": calls})
