"""The cycle budget (issue 18): every measured kernel function and the compass step, per
core and optimisation, in estimated cycles at the timing model's worst case and in
instructions, with the CPU load one call a sample takes at the spec's sample rate on the
spec's clock ([target] clock_hz).

`write` puts it in budget.json beside results.json, keyed by the spec's digest and the
digest of the library's sources: the generator embeds it in manifest.json only for that
library (codegen/cycle_budget.py says why, and renders it for the README, the results and
the report: `markdown`). Plain data in, plain data out: no emulator needed here."""
from __future__ import annotations

import json
from pathlib import Path

from compassgen.codegen.cycle_budget import library_sources_sha256

from .measure import OURS, config_order

FILE = "budget.json"
WHAT = ("per sample (filters: block 64) or per call (the rest: mean of 64 calls); est. cycles: "
        "benchmarks/timing_model.py, worst case of its ranges, zero wait states; instructions: exact "
        "(emulated); load: one call a sample, cycles x sample rate / clock")


def cpu_load_percent(cycles: float, rate_hz: float, clock_hz: float | None) -> float | None:
    """The share of the CPU one call a sample takes, in percent (None without a clock)."""
    if not clock_hz:
        return None
    return 100.0 * cycles * rate_hz / clock_hz


def build(result: dict, manifest: dict, library_dir: Path) -> dict:
    """The budget of the block-64 rows of our functions in `result` (benchmarks.measure)."""
    rate = float(manifest["spec"]["sampling"]["rate_hz"])
    clock = manifest.get("target", {}).get("clock_hz")
    order = {name: i for i, name in enumerate(manifest["kernels"])}
    rows = [r for r in result["rows"] if r["library"] == OURS and r["mode"] == "block64"]
    rows.sort(key=lambda r: (order.get(r["kind"], len(order)), r["function"], config_order(r["config"])))
    budget_rows = []
    for r in rows:
        load = cpu_load_percent(r["cycles_per_sample"], rate, clock)
        budget_rows.append({"function": r["function"], "kind": r["kind"], "config": r["config"],
                            "instructions": r["instructions_per_sample"], "cycles": r["cycles_per_sample"],
                            "cycles_best": r["cycles_lo_per_sample"],
                            "load_percent": None if load is None else round(load, 4)})
    return {"schema": 1, "spec_sha256": manifest["spec_sha256"],
            "sources_sha256": library_sources_sha256(library_dir), "what": WHAT,
            "compiler": result["compiler"], "sample_rate_hz": rate, "clock_hz": clock, "rows": budget_rows}


def write(budget: dict, out_dir: Path) -> Path:
    path = Path(out_dir) / FILE
    path.write_text(json.dumps(budget, indent=1, sort_keys=True) + "\n")
    return path
