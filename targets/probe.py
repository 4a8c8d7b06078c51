"""The probe program of the target matrix, generated from a library's manifest.json.

Every kernel of the manifest gets a driver: a kernel with the filter API
(`int16_t <base>_step(<state> *state, int16_t x)` plus init and process) gets the filter
driver with no entry anywhere; any other kind needs one line in DRIVERS naming its
driver template in csrc/drivers/. A kind with neither is an error, so a new kernel
cannot silently stay out of the matrix."""
from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

from compassgen.codegen.render import fill

# manifest kind -> driver template (csrc/drivers/); filters need no line.
DRIVERS = {
    "atan2": "atan2.c.in",
    "heading": "heading.c.in",
    "calibration": "calibration.c.in",
    "compass": "compass.c.in",  # uses probe_ring (calibration) and probe_hash_heading (heading)
}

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


def driver(name: str, entry: dict, prefix: str) -> str:
    """The C driver `probe_<name>()` of one manifest kernel."""
    values = filter_values(name, entry["c"])
    if values is not None:
        return fill("filter.c.in", _read("drivers", "filter.c.in"), None, values)
    kind = entry["kind"]
    if kind not in DRIVERS:
        raise KeyError(f"kernel {name!r} (kind {kind!r}) has no probe driver: add a line to "
                       f"targets/probe.py DRIVERS and its template in targets/csrc/drivers/")
    template = DRIVERS[kind]
    return fill(template, _read("drivers", template), prefix, {"name": name})


def probe_source(manifest: dict) -> str:
    """probe.c for the library the manifest describes."""
    kernels = manifest["kernels"]
    includes = [f'#include "{entry["c"]["header"]}"' for entry in kernels.values()]
    drivers = "\n".join(driver(name, entry, manifest["prefix"]) for name, entry in kernels.items())
    calls = [f"probe_{name}();" for name in kernels]
    return fill("probe.c.in", _read("probe.c.in"), None, {"includes": includes, "drivers": drivers, "calls": calls})
