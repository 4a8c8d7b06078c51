"""The design-space grid's results file: each run of a grid spec (the command
`python -m compassgen.verify.filter_grid` or the CI slice tests/verify/test_design_space.py)
records its table row here, merged by spec name; the report reads it. Kept apart from
filter_grid so that the report shows the rows without designing or compiling anything."""
from __future__ import annotations

import json
import time
from pathlib import Path

from ..outputs import write_atomic
from ..paths import cache_dir

RESULTS = ("filter-grid", "results.json")
HEADER = ["| spec | fs (Hz) | pass / stop (Hz) | order or taps | target (dB) | chosen | design s (CPU) | "
          "bound / observed (LSB) | DC: constants, max err | zero tail | settle | ripple dB design / C | "
          "atten. dB design / C | est. M3 cycles | ok |",
          "|---|---:|---|---|---:|---|---:|---|---|---:|---:|---|---|---:|---|"]


def results_path() -> Path:
    return cache_dir(*RESULTS)


def load(path: Path | None = None) -> dict | None:
    """{"grid_size": n, "rows": {spec name: row}} or None when no grid spec was run."""
    path = Path(path) if path is not None else results_path()
    if not path.is_file():
        return None
    return json.loads(path.read_text(encoding="utf-8"))


def record(row: dict, grid_size: int, path: Path | None = None) -> Path:
    """Merge one row ({"name", "index", "line", "ok", "constants"}) into the results file."""
    path = Path(path) if path is not None else results_path()
    data = load(path) or {"rows": {}}
    data["grid_size"] = grid_size
    data["rows"][row["name"]] = {**row, "recorded": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}
    return write_atomic(path, json.dumps(data, indent=1, sort_keys=True) + "\n", announce=False)


def markdown(data: dict | None) -> str:
    """The report's grid section: the recorded rows in grid order, or how to produce them."""
    lines = ["## Design space of the low-pass filters (the issue 14 grid)", ""]
    produce = ("`python -m compassgen.verify.filter_grid` (every grid spec, every int16 constant for the "
               "DC check) or the CI slice `pytest tests/verify/test_design_space.py` (96 constants per "
               "spec) records its rows in `$COMPASSGEN_CACHE/filter-grid/results.json` (default cache "
               "`~/.cache/compassgen`), which this section reads; docs/design-space.md holds a full run.")
    if not data or not data.get("rows"):
        return "\n".join(lines + ["Not run on this machine: " + produce])
    rows = sorted(data["rows"].values(), key=lambda r: r["index"])
    failing = [r["name"] for r in rows if not r["ok"]]
    counts = sorted({r["constants"] for r in rows})
    lines += [f"{len(rows)} of the {data['grid_size']} grid specs measured from the C (DC checked with "
              f"{' or '.join(str(c) for c in counts)} constants per spec), last recorded "
              f"{max(r['recorded'] for r in rows)}; {len(failing)} failing"
              + (": " + ", ".join(failing) if failing else "") + ". The grid is independent of this "
              "report's spec. How to refresh them: " + produce, "", *HEADER, *(r["line"] for r in rows)]
    return "\n".join(lines)
