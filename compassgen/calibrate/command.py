"""`compassgen calibrate LOG.csv`: read a magnetometer log, fit a calibration, write the
parameters (TOML or JSON), a C header of the Q15 parameter struct and a before/after
plot (the thesis's Figs 5-4 and 5-5: raw scatter with the fitted ellipse, corrected
points on the circle).

CSV reading (`read_log`): the delimiter (`,` `;` or tab) is sniffed from the first line;
header rows are the leading rows with a non-numeric cell (several header rows are
joined column by column, a group name carried over the empty cells to its right, so
the repoimu layout gives "IMU Magnetometer X"). Columns come from `--columns`
(`x=NAME,y=NAME[,z=NAME]`, NAME a header text, case-insensitive, or a 1-based column
number) or are detected: the one column per axis whose header mentions "mag" and the
axis letter. Every data line is checked: a missing, empty, non-numeric or non-finite
value in a used column is a bad line, reported as `file:line: column 'NAME': reason`.
By default any bad line stops the command (all of them are listed); with
--skip-bad-lines they are left out and still listed. Blank lines are counted and
reported. Consecutive repeated samples (a magnetometer slower than the log rate) are
collapsed into one unless --keep-repeats, and the count is reported.

Exit codes: 0 written and the verdict is good; 3 written but the verdict is not good
(poor coverage, ill-conditioned, ...: the reasons are printed and stored); 1 nothing
written (bad input, no fit possible); 2 usage.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from ..design.calibration import CalibrationError, fit_ellipse, fit_ellipsoid, fit_minmax, fit_sphere
from ..design.calibration.accel import METHODS as ACCEL_METHODS
from ..design.calibration.kernel import correction_error_bound, quantize
from .. import __version__
from ..design.spec import SpecError
from ..outputs import OutputError, check_name, write_atomic
from .logs import LogError, MagLog, parse_column_map, read_log

METHODS = {
    "minmax": (2, "the thesis's min/max method (5-2, 5-3), level x, y"),
    "minmax3": (3, "min/max on x, y, z"),
    "ellipse": (2, "best ellipse, Halir-Flusser (thesis 5-4 .. 5-8), level x, y"),
    "ellipse-thesis": (2, "best ellipse with the thesis's (5-4) least squares, as the on-device fit"),
    "sphere": (3, "hard-iron sphere fit"),
    "ellipsoid": (3, "hard + soft iron ellipsoid fit"),
}
DEFAULT_RADIUS = 8192
EXIT_OK, EXIT_ERROR, EXIT_POOR = 0, 1, 3


def collapse_repeats(data: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows that differ from the previous row (the first always kept), and their mask."""
    keep = np.ones(len(data), bool)
    if len(data) > 1:
        keep[1:] = np.any(np.diff(data, axis=0) != 0, axis=1)
    return data[keep], keep


def run_fit(points: np.ndarray, method: str, radius: float | None):
    if method == "minmax" or method == "minmax3":
        return fit_minmax(points, radius)
    if method == "ellipse":
        return fit_ellipse(points, radius, "halir-flusser")
    if method == "ellipse-thesis":
        return fit_ellipse(points, radius, "thesis-ls")
    if method == "sphere":
        return fit_sphere(points, radius)
    return fit_ellipsoid(points, radius)


# --- writing ---------------------------------------------------------------------------

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {type(v).__name__}")


def to_toml(doc: dict, comment: str = "") -> str:
    out = [f"# {line}" for line in comment.splitlines()]
    for table, body in doc.items():
        out.append(f"\n[{table}]")
        for key, value in body.items():
            if value is None:
                continue
            if isinstance(value, dict):
                value = json.dumps(value)      # nested detail kept readable as a string
            out.append(f"{key} = {_toml_value(value)}")
    return "\n".join(out).lstrip("\n") + "\n"


def _plain(v):
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return _plain(v.tolist())
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def build_document(cal, params, source: dict, bound: float, input_range: float) -> dict:
    return _plain({
        "calibration": {
            "method": cal.method, "algorithm": cal.algorithm, "dims": cal.dims, "radius": cal.radius,
            "offset": list(cal.offset), "matrix": [list(r) for r in cal.matrix],
            "note": "corrected = matrix (raw - offset); raw in counts (CSV units x scale)",
        },
        "quality": {k: v for k, v in cal.quality.as_dict().items() if v is not None},
        "verdict": {"ok": cal.verdict.ok, "summary": cal.verdict.summary, "reasons": list(cal.verdict.reasons)},
        "geometry": {k: v for k, v in cal.geometry.items()},
        "c_params": {**params.as_dict(),
                     "correction_error_bound_lsb": bound,
                     "error_bound_input_range_counts": input_range},
        "source": source,
    })


def write_outputs(cal, log: MagLog | None, source: dict, out_dir: Path, name: str, prefix: str,
                  fmt: str, points: np.ndarray, plot: bool = True, label: str = "Magnetometer",
                  extra_tables: dict | None = None, extra_headers: dict | None = None) -> dict:
    """The parameter file, the C header and the plot (extra_tables: more tables of the
    parameter file; extra_headers: kind -> (path, text) of more headers)."""
    from ..codegen.calibration_c import emit_params_header

    out_dir.mkdir(parents=True, exist_ok=True)
    params = quantize(cal)
    # Error bound over samples up to 2x the fitted field (|raw - offset| per axis).
    input_range = float(2.0 * np.max(np.abs(points - np.asarray(cal.offset)[:points.shape[1]])))
    bound = correction_error_bound(params, cal, input_range)
    doc = build_document(cal, params, source, bound, input_range)
    doc.update(extra_tables or {})
    stem = out_dir / f"{name}_calibration"
    # Everything is rendered first and written afterwards, each file atomically: a run
    # that fails leaves the previous outputs as they were.
    if fmt == "json":
        params_file = (stem.with_suffix(".json"), json.dumps(doc, indent=2, allow_nan=True) + "\n")
    else:
        params_file = (stem.with_suffix(".toml"), to_toml(
            doc, f"{label} calibration written by compassgen calibrate\n"
                 f"from {source.get('file', '?')}: {cal.method}, verdict {cal.verdict.summary}"))
    note = (f"Calibration parameters from compassgen {__version__} calibrate ({cal.method}, {cal.algorithm}), "
            f"source {source.get('file', '?')}. Verdict: {cal.verdict.summary}"
            + (" (" + "; ".join(r.split(':', 1)[0] for r in cal.verdict.reasons) + ")" if cal.verdict.reasons else "")
            + f". Correction error <= {bound:.3g} LSB against the float calibration for |raw - offset| <= "
              f"{input_range:.0f} counts, unsaturated.")
    header_file = (out_dir / f"{prefix}_cal_{name}_params.h", emit_params_header(params, prefix, name, note))
    files = {"params": params_file, "header": header_file, **(extra_headers or {})}
    if plot:
        from ..report.calibration_plots import render_calibration_png

        files["plot"] = (stem.with_suffix(".png"),
                         render_calibration_png(cal, points, title=f"{name}: {cal.method} ({cal.verdict.summary})"))
    return {what: write_atomic(path, data) for what, (path, data) in files.items()}


# --- the command -----------------------------------------------------------------------

def configure_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("log", type=Path, help="CSV log with magnetometer (or accelerometer) columns")
    p.add_argument("--sensor", choices=("mag", "accel"), default="mag",
                   help="mag: a magnetometer calibration; accel: an accelerometer calibration (and optionally the "
                        "mounting alignment), see the accelerometer options; default: %(default)s")
    p.add_argument("--method", choices=sorted(METHODS) + list(ACCEL_METHODS),
                   help="; ".join(f"{k}: {v[1]}" for k, v in METHODS.items()) + " (default: ellipse); "
                        "--sensor accel: six-position or tumble (default: tumble)")
    p.add_argument("--columns", help="column map x=NAME,y=NAME[,z=NAME] (header text or 1-based number)")
    p.add_argument("--delimiter", help="field separator (default: sniffed from the first line)")
    p.add_argument("--header-rows", type=int, help="number of header rows (default: detected)")
    p.add_argument("--skip-bad-lines", action="store_true", help="leave bad lines out (each is still reported)")
    p.add_argument("--keep-repeats", action="store_true", help="keep consecutive repeated samples")
    p.add_argument("--scale", type=float, default=1.0,
                   help="sensor counts per CSV unit (the C works on int16 counts; default %(default)s)")
    p.add_argument("--radius", default=str(DEFAULT_RADIUS),
                   help="corrected field magnitude in counts, or 'thesis' to keep the largest axis "
                        "(every gain >= 1); default %(default)s")
    p.add_argument("--out-dir", type=Path, default=Path("."), help="output directory (default: .)")
    p.add_argument("--name", help="output name (default: the log's file stem)")
    p.add_argument("--format", choices=("toml", "json"), default="toml", help="parameter file format")
    p.add_argument("--no-plot", action="store_true", help="do not write the PNG")


def library_prefix(args) -> str:
    """The prefix of the library the header is for: --spec's, else the --library's manifest."""
    import json

    from ..design.spec import load_spec

    if args.spec_given:
        return load_spec(args.spec).library.prefix
    manifest = Path(args.library) / "manifest.json"
    if not manifest.is_file():
        raise FileNotFoundError(f"no generated library at {args.library} ({manifest} names the prefix of the C "
                                "header): pass --library DIR, or --spec FILE")
    return json.loads(manifest.read_text())["prefix"]


def read_sensor_log(args, path: Path, axes, err, sensor: str = "mag") -> MagLog | None:
    """The log with the command's column and line options; None (after err) if unreadable.
    Skipped bad lines are listed on stderr."""
    try:
        column_map = parse_column_map(args.columns) if args.columns else None
        log = read_log(path, column_map, axes, args.delimiter, args.header_rows, args.skip_bad_lines, sensor)
    except (LogError, OSError) as exc:
        err(str(exc))
        return None
    for b in log.bad:
        print(f"warning: skipped {b.format(log.path)}", file=sys.stderr)
    return log


def output_name(args) -> str:
    """--name, or the log's file stem, checked as a file name (OutputError)."""
    return check_name(args.name if args.name is not None else args.log.stem,
                      "--name" if args.name is not None else "the log's file name (use --name)")


def main_from_args(args) -> int:
    def err(message: str) -> None:
        print(f"error: {message}", file=sys.stderr)

    method = args.method or "ellipse"
    if method not in METHODS:
        err(f"--method {method} is an accelerometer method: add --sensor accel")
        return EXIT_ERROR
    dims, _ = METHODS[method]
    try:
        name = output_name(args)
        prefix = library_prefix(args)
    except (OutputError, FileNotFoundError, SpecError) as exc:
        err(str(exc))
        return EXIT_ERROR
    axes = ("x", "y", "z")[:dims]
    try:
        radius = None if str(args.radius).lower() == "thesis" else float(args.radius)
        if radius is not None and not (0 < radius <= 16384):
            raise ValueError
    except ValueError:
        err(f"--radius {args.radius!r}: give a number in (0, 16384] or 'thesis'")
        return EXIT_ERROR
    if not (math.isfinite(args.scale) and args.scale > 0):
        err(f"--scale {args.scale}: must be a positive number")
        return EXIT_ERROR
    log = read_sensor_log(args, args.log, axes, err)
    if log is None:
        return EXIT_ERROR
    points = log.data * args.scale
    repeats = 0
    if not args.keep_repeats:
        points, keep = collapse_repeats(points)
        repeats = int((~keep).sum())
    if points.size and np.max(np.abs(points)) > 32767:
        err(f"{log.path}: samples reach {np.max(np.abs(points)):.0f} counts after --scale {args.scale}: "
            "beyond int16; use a smaller --scale")
        return EXIT_ERROR
    cols = ", ".join(f"{a} = column {c} '{n}'" for a, (c, n) in log.columns.items())
    print(f"{log.path}: {len(log.data)} samples ({cols}; {log.header_lines} header line(s), "
          f"{len({b.line for b in log.bad})} bad line(s) skipped, {log.blank_lines} blank line(s), "
          f"{repeats} consecutive repeats collapsed)")
    try:
        cal = run_fit(points, method, radius)
    except CalibrationError as exc:
        err(str(exc))
        return EXIT_ERROR
    source = {"file": str(log.path.name), "rows": int(len(log.data)), "samples_fitted": int(len(points)),
              "bad_lines": sorted({b.line for b in log.bad}), "blank_lines": log.blank_lines,
              "repeats_collapsed": repeats, "scale_counts_per_unit": args.scale,
              "columns": {a: n for a, (c, n) in log.columns.items()}}
    try:
        written = write_outputs(cal, log, source, args.out_dir, name, prefix, args.format, points, not args.no_plot)
    except ValueError as exc:
        err(f"{exc}: no C parameters can hold this fit (verdict: {cal.verdict.summary})")
        for reason in cal.verdict.reasons:
            print(f"  - {reason}", file=sys.stderr)
        return EXIT_ERROR
    q = cal.quality
    print(f"{cal.method}: offset {np.round(cal.offset, 3).tolist()}, radius {cal.radius:.6g}; residual "
          f"{100 * q.residual_rms:.3g} % rms, magnitude spread {100 * q.magnitude_spread_before:.3g} % -> "
          f"{100 * q.magnitude_spread_after:.3g} %, coverage {100 * q.coverage:.0f} %, largest gap "
          f"{q.largest_gap_deg:.0f} deg" + (f", condition {q.condition:.3g}" if q.condition is not None else ""))
    return report_written(written, cal.verdict)


def report_written(written: dict, verdict) -> int:
    """Print what was written and the verdict (its reasons on stderr); the exit code."""
    for kind, path in written.items():
        print(f"wrote {kind}: {path}")
    if verdict.ok:
        print("verdict: good")
        return EXIT_OK
    print(f"verdict: {verdict.summary}", file=sys.stderr)
    for reason in verdict.reasons:
        print(f"  - {reason}", file=sys.stderr)
    return EXIT_POOR
