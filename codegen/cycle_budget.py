"""The manifest's cycle budget: estimated cycles and instructions per kernel, core and
optimisation, measured by the benchmarks (`compassgen bench` writes budget.json) and
embedded here only when that file was measured on exactly this library.

Why a file and a digest (docs/architecture.md, "The cycle budget in the manifest"): the
manifest must be a pure function of the spec, so that `make check-generated` gives the
same bytes on a machine without the cross compiler and the emulator; the cycle counts
need both. So the generator never measures: it reads budget files and embeds the one
whose spec digest and sources digest (every generated header and source, which the
manifest does not feed back into) match, else it says the library was not measured."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

SOURCE_DIRS = ("include/", "src/")
NOT_MEASURED = ("not measured for this library: `compassgen bench` measures it (cross compiler and emulator "
                "needed) and writes bench/budget.json, which the next `compassgen generate` embeds")


def sources_sha256(files: dict[str, str]) -> str:
    """SHA-256 over the generated headers and sources (path and text, sorted by path)."""
    h = hashlib.sha256()
    for path in sorted(p for p in files if p.startswith(SOURCE_DIRS)):
        h.update(path.encode("utf-8") + b"\0" + files[path].encode("utf-8") + b"\0")
    return h.hexdigest()


def library_sources_sha256(library_dir: Path) -> str:
    """sources_sha256 of a generated library on disk."""
    root = Path(library_dir)
    files = {p.relative_to(root).as_posix(): p.read_text(encoding="utf-8")
             for d in SOURCE_DIRS for p in sorted((root / d).rglob("*")) if p.is_file()}
    return sources_sha256(files)


def load(paths) -> list[dict]:
    """The budget files among paths that exist (unreadable ones are skipped: not ours)."""
    out = []
    for path in paths:
        try:
            out.append(json.loads(Path(path).read_text(encoding="utf-8")))
        except (OSError, ValueError):
            continue
    return out


def manifest_entry(budgets: list[dict], spec_sha256: str, sources_sha256_: str) -> dict:
    """The first budget measured on this spec and these sources, else "not measured"."""
    for budget in budgets:
        if budget.get("spec_sha256") == spec_sha256 and budget.get("sources_sha256") == sources_sha256_:
            return {"measured": True, **{k: v for k, v in budget.items() if k not in ("spec_sha256",)}}
    return {"measured": False, "note": NOT_MEASURED}


def _cell(row: dict | None) -> str:
    if row is None:
        return "—"
    load = "" if row["load_percent"] is None else f" · {row['load_percent']:.2f} %"
    return f"{row['cycles']:.0f} · {row['instructions']:.0f}{load}"


def markdown(budget: dict) -> list[str]:
    """One line per function, one column per config: est. cycles · instructions · load."""
    if not budget.get("rows"):
        return [budget.get("note", "No cycle budget.")]
    configs = list(dict.fromkeys(r["config"] for r in budget["rows"]))   # rows come in config order
    by = {(r["function"], r["config"]): r for r in budget["rows"]}
    functions = list(dict.fromkeys(r["function"] for r in budget["rows"]))
    clock = budget.get("clock_hz")
    rate = budget["sample_rate_hz"]
    load = (f"CPU load of one call a sample at {rate:g} Hz on a {clock / 1e6:g} MHz clock" if clock
            else "no CPU load: the spec gives no [target] clock_hz")
    lines = [f"Each cell: est. cycles (model, worst case) · instructions · {load}. Per sample (filters: "
             "block 64) or per call (the rest).",
             "",
             "| kernel | " + " | ".join(configs) + " |",
             "|---|" + "---:|" * len(configs)]
    for fn in functions:
        lines.append(f"| {fn} | " + " | ".join(_cell(by.get((fn, c))) for c in configs) + " |")
    return lines
