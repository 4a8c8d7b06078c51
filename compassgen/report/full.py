"""The whole design report: a section per kernel (each family's own, in registry order),
then the thesis's filter comparison, the spec, and the generated functions with their Q
formats, bounds and benchmark cycles; written as report.md with PNGs beside it and as
one self-contained report.html.

Sections whose inputs are absent (no built library, no recording, no benchmark
results) say so instead of disappearing. Only the report's own files are written;
anything else in the output folder is left alone."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..codegen.cycle_budget import markdown as budget_markdown
from ..calibrate.logs import read_log
from ..codegen import cfmt
from ..design.spec import spec_to_dict
from ..paths import find_data
from ..targets.footprint import summary as footprint_summary
from ..targets.run import HERE as TARGETS_DIR
from ..verify import grid_results
from . import filter_compare
from .context import ReportContext
from .heading_section import short
from .html import write_html

REPORT_NAME = "report.md"
RECORDING = "fusion_sensor_data.csv"
# (kernel name, section function(ctx, name, design) -> Markdown)
Sections = Sequence[tuple[str, Callable]]


def write_kernel_report(ctx: ReportContext, sections: Sections) -> Path:
    """report.md with the header and the given kernels' sections; returns its path."""
    ctx.out_dir.mkdir(parents=True, exist_ok=True)
    parts = [_header(ctx)] + [section(ctx, name, ctx.designs[name]) for name, section in sections]
    path = ctx.out_dir / REPORT_NAME
    path.write_text("\n".join(parts).rstrip() + "\n", encoding="utf-8", newline="\n")
    return path


def write_full_report(ctx: ReportContext, sections: Sections,
                      progress: Callable[[str], None] = lambda message: None) -> tuple[Path, Path]:
    """report.md (kernel sections, then the library-wide ones) and report.html."""
    progress("kernel sections: " + ", ".join(name for name, _ in sections))
    md_path = write_kernel_report(ctx, sections)
    parts = [md_path.read_text(encoding="utf-8").rstrip(), _spec_section(ctx.designs),
             _functions_section(ctx), _budget_section(ctx), _footprint_section(ctx),
             grid_results.markdown(grid_results.load())]  # recorded by the grid runs, not run here
    progress("filter comparison (thesis Fig 4-8)")
    parts.append(_comparison_section(ctx))
    text = "\n\n".join(s for s in parts if s) + "\n"
    tmp = md_path.with_suffix(".md.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(md_path)
    html_path = write_html(md_path, title=f"libcompass report: {ctx.designs.prefix}")
    return md_path, html_path


def _header(ctx: ReportContext) -> str:
    design = ctx.designs
    kernels = ", ".join(f"`{design.prefix}_{k}`" for k in design.kernels) or "none"
    lines = [
        f"# libcompass report: `{design.prefix}`",
        "",
        f"Sample rate {cfmt.number(design.spec.sample_rate_hz)} Hz, data format Q15 (int16). "
        f"Kernels: {kernels}.",
        "",
        "All filter errors are in LSB of the Q15 output: the C output minus the unquantised float "
        "design (float64) saturated to int16, from the zero state. The bound is proven for "
        "every int16 input sequence.",
        "",
    ]
    manifest = ctx.manifest
    if manifest is None:
        lines.append("No built library was given (no manifest.json): the error figures and the "
                     "compiled state sizes are left out.")
    else:
        lines.append(f"Library: `{Path(ctx.library.directory).name}/` (manifest version "
                     f"{manifest.get('manifest_version')}, generator `{manifest.get('generator')}`).")
    lines.append("")
    return "\n".join(lines)


def _spec_section(designs) -> str:
    return "## The spec\n\n```\n" + json.dumps(spec_to_dict(designs.spec), indent=2, default=str) + "\n```"


def _functions_section(ctx: ReportContext) -> str:
    manifest = ctx.manifest
    if manifest is None:
        return ""
    cycles = {k: f"{v:.1f}" for k, v in filter_compare.bench_cycles(ctx.library.directory).items()}
    rows = ["## Generated functions", "",
            "| kernel | C function (block / call) | input | output | error bound | state bytes | M3 est. cycles (model) |",
            "|---|---|---|---|---|---:|---:|"]
    for name, entry in manifest["kernels"].items():
        c = entry["c"]
        signature = c.get("process") or c.get("step") or next(
            (v for k, v in c.items() if isinstance(v, str) and "(" in v), "")
        bound = entry.get("error_bound_lsb", entry.get("error_bound_deg", entry.get("error_bound")))
        if isinstance(bound, dict):  # heading: one bound per output
            bound = bound.get("magnetic")
        unit = " LSB" if "error_bound_lsb" in entry else (" deg" if "error_bound_deg" in entry else "")
        rows.append(f"| {name} | `{signature}` | {_io(entry.get('input'))} | {_io(entry.get('output'))} | "
                    f"{'-' if bound is None else short(bound) + unit} | {entry.get('state_bytes', '-')} | "
                    f"{cycles.get(name, '-')} |")
    rows.append("")
    rows.append("Cycles: the benchmark's results.json (Cortex-M3, -O2, block 64 per sample, or per call), "
                "estimated cycles of the documented timing model; `-` where not benchmarked.")
    return "\n".join(rows)


def _budget_section(ctx: ReportContext) -> str:
    """The manifest's cycle budget (benchmarks/budget.py), or why there is none."""
    manifest = ctx.manifest
    if manifest is None:
        return ""
    entry = manifest.get("cycle_budget") or {"note": "no cycle budget in this manifest"}
    return "\n".join(["## Cycle budget", "", *budget_markdown(entry)])


def _footprint_section(ctx: ReportContext) -> str:
    """Code and worst stack per kernel and target, from targets/footprint.json when it
    was measured on this library (same spec digest)."""
    lines = ["## Footprint per target", ""]
    path = TARGETS_DIR / "footprint.json"
    data = json.loads(path.read_text()) if path.exists() else None
    digest = (ctx.manifest or {}).get("spec_sha256")
    if data is None or digest is None or data.get("spec_sha256") != digest:
        lines.append("Not measured for this library: `python -m compassgen.targets.run --library DIR --out DIR` "
                     "measures it (docs/portability.md).")
    else:
        lines += [f"Bytes, code (text + rodata) / worst stack, {data['options']} (targets/footprint.md: "
                  "every column and the helper calls).", "", footprint_summary(data, {})]
    return "\n".join(lines)


def _comparison_section(ctx: ReportContext) -> str:
    if ctx.library is None:
        return ""
    library, fs, out_dir = ctx.library, ctx.designs.spec.sample_rate_hz, ctx.out_dir
    x, clean, spikes = filter_compare.synthetic_channel(fs)
    rows = filter_compare.compare(library, fs, x, clean, spikes)
    filter_compare.plot(library, fs, x, clean, out_dir / "filter_comparison.png",
                        "every generated filter on a noisy, spiky synthetic compass axis (first 3 s)")
    recording_rows = None
    recording = find_data(RECORDING)
    if recording is not None:
        mag_x = _recording_channel(recording)
        recording_rows = filter_compare.compare_recording(library, fs, mag_x)
        filter_compare.plot(library, fs, mag_x, None, out_dir / "filter_recording.png",
                            "every generated filter on the real magnetometer X recording (x-io Fusion data)")
    text = ["## Filter comparison (thesis Figure 4-8)", "",
            "Synthetic axis: 0.1 + 0.37 Hz turning, 400 counts rms noise, 1 % spikes of 12000 counts.", "",
            filter_compare.markdown(rows, recording_rows), "![filter comparison](filter_comparison.png)"]
    if recording_rows:
        text += ["", f"Real recording: `{RECORDING}` magnetometer X, "
                 "1 uT = 300 counts (a 16-bit driver's scale), run at the spec's rate.", "",
                 "![filters on the recording](filter_recording.png)"]
    return "\n".join(text)


def _recording_channel(path: Path) -> np.ndarray:
    """Magnetometer X of a log, read (columns found by name) as `compassgen calibrate` reads it."""
    x = read_log(path, axes=("x",)).data[:, 0]
    return np.clip(np.round(x * 300.0), -32768, 32767).astype(np.int16)


def _io(value) -> str:
    if isinstance(value, dict):
        return str(value.get("q_format") or value.get("type") or value.get("format") or "-").replace("|", "/")
    return "-" if value is None else str(value).replace("|", "/")
