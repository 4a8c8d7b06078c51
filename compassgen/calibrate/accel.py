"""`compassgen calibrate LOG.csv --sensor accel`: an accelerometer calibration (offset,
gain and cross-axis per axis: design/calibration/accel.py) from the static parts of a
log, and optionally the mounting alignment (design/calibration/alignment.py) from a log
of the device level at rest or from its level zero offsets. Writes the parameter file
(TOML or JSON), `<prefix>_cal_<name>_accel_params.h` (and `..._alignment_params.h`),
and a before/after plot; both structs are the calibration struct the step installs with
<prefix>_compass_set_accel_cal / _set_alignment.

Static readings: the log's rows are grouped into runs during which every axis's moving
standard deviation over --static-window samples stays below --static-threshold counts
(default 2 % of the median |a|: hand motion is far above it, sensor noise below); each
run gives one reading, its mean (--every-row-static: each row is one already). The
fit's radius is the spec's [accelerometer] corrected_counts_per_g; a fit the C would
refuse (gain, cross-axis, alignment angle beyond the spec's limits: <prefix>_frame_check)
is not written (exit 1). Exit codes as the magnetometer command's.
"""
from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from ..design.calibration import CalibrationError
from ..design.calibration.accel import fit_accel, with_limits
from ..design.calibration.alignment import alignment_from_angles, alignment_from_level, level_angles, \
    quantize_alignment, rotation_angle_deg
from ..design.calibration.kernel import quantize
from ..design.frame import accel_limit_violations, design_frame, frame_check_model
from ..design.heading import AxisMap
from ..design.spec import SpecError, load_spec, parse_spec
from ..outputs import OutputError
from .command import EXIT_ERROR, output_name, read_sensor_log, report_written, write_outputs

DEFAULT_METHOD = "tumble"
STATIC_WINDOW = 20
STATIC_FRACTION = 0.02


def static_means(data: np.ndarray, window: int, threshold: float | None) -> tuple[np.ndarray, list]:
    """(means of the static runs, their (first, last + 1) rows): rows whose centred moving
    standard deviation over `window` samples is below `threshold` on every axis, in runs
    of at least `window` rows."""
    n = len(data)
    if threshold is None:
        threshold = STATIC_FRACTION * float(np.median(np.linalg.norm(data, axis=1))) if n else 0.0
    if n < window:
        return np.empty((0, 3)), []
    kernel = np.ones(window) / window
    mean = np.stack([np.convolve(data[:, k], kernel, "valid") for k in range(3)], axis=1)
    mean2 = np.stack([np.convolve(data[:, k] ** 2, kernel, "valid") for k in range(3)], axis=1)
    std = np.sqrt(np.maximum(mean2 - mean**2, 0.0)).max(axis=1)
    still = np.zeros(n, bool)
    for start in np.flatnonzero(std <= threshold):
        still[start:start + window] = True
    runs, start = [], None
    for i, s in enumerate(np.r_[still, False]):
        if s and start is None:
            start = i
        elif not s and start is not None:
            if i - start >= window:
                runs.append((start, i))
            start = None
    return np.array([data[a:b].mean(axis=0) for a, b in runs]).reshape(-1, 3), runs


def configure_parser(p) -> None:
    """The accelerometer options of `compassgen calibrate` (with --sensor accel)."""
    g = p.add_argument_group("accelerometer (--sensor accel)")
    g.add_argument("--static-window", type=int, default=STATIC_WINDOW,
                   help="samples a static run lasts at least (default %(default)s)")
    g.add_argument("--static-threshold", type=float,
                   help="largest moving standard deviation of a static run, counts (default: 2 %% of the median |a|)")
    g.add_argument("--every-row-static", action="store_true", help="each row is one static reading already")
    g.add_argument("--level", type=Path, help="a log of the device level at rest (same columns and --scale): "
                                              "writes the mounting alignment")
    g.add_argument("--level-angles", help="ROLL,PITCH: the level zero offsets in degrees (what the sensors read "
                                          "when the body is level), instead of --level")
    g.add_argument("--yaw-deg", type=float, default=0.0,
                   help="mounting yaw about the vertical (from a reference heading; gravity cannot show it)")


def library_spec(args):
    """The spec of the library the headers are for: --spec's, else the one --library's
    manifest.json records."""
    if args.spec_given:
        return load_spec(args.spec)
    manifest = Path(args.library) / "manifest.json"
    if not manifest.is_file():
        raise FileNotFoundError(f"no generated library at {args.library} ({manifest} names the spec): pass "
                                "--library DIR, or --spec FILE")
    return parse_spec(json.loads(manifest.read_text())["spec"], source=str(manifest))


def _read(args, path: Path, err) -> np.ndarray | None:
    if not (math.isfinite(args.scale) and args.scale > 0):
        err(f"--scale {args.scale}: must be a positive number")
        return None
    log = read_sensor_log(args, path, ("x", "y", "z"), err, sensor="accel")
    if log is None:
        return None
    data = log.data * args.scale
    if data.size and np.max(np.abs(data)) > 32767:
        err(f"{path}: samples reach {np.max(np.abs(data)):.0f} counts after --scale {args.scale}: beyond int16")
        return None
    cols = ", ".join(f"{a} = column {c} '{n}'" for a, (c, n) in log.columns.items())
    print(f"{path}: {len(data)} samples ({cols})")
    return data


def _alignment(args, cal, spec, err):
    """(R, roll, pitch) from --level or --level-angles, or None; False on an error."""
    if args.level is None and args.level_angles is None:
        return None
    if args.level is not None and args.level_angles is not None:
        err("give --level or --level-angles, not both")
        return False
    if args.level_angles is not None:
        try:
            roll, pitch = (float(v) for v in args.level_angles.split(","))
        except ValueError:
            err(f"--level-angles {args.level_angles!r}: give ROLL,PITCH in degrees")
            return False
        return alignment_from_angles(roll, pitch, args.yaw_deg), roll, pitch
    level = _read(args, args.level, err)
    if level is None:
        return False
    reading = AxisMap(spec.heading.accel_axes).apply(np.round(cal.apply(level.mean(axis=0))).astype(np.int64))
    roll, pitch = level_angles(reading)
    return alignment_from_level(reading, args.yaw_deg), roll, pitch


def main_accel(args) -> int:
    def err(message: str) -> None:
        print(f"error: {message}", file=sys.stderr)

    method = args.method or DEFAULT_METHOD
    if method not in ("six-position", "tumble"):
        err(f"--method {method} is a magnetometer method (accelerometer: six-position, tumble)")
        return EXIT_ERROR
    try:
        name, spec = output_name(args), library_spec(args)
    except (OutputError, FileNotFoundError, SpecError) as exc:
        err(str(exc))
        return EXIT_ERROR
    if spec.accelerometer is None or spec.heading is None:
        err("the library has no compass step ([compass]): nothing installs an accelerometer calibration")
        return EXIT_ERROR
    frame = design_frame(AxisMap(spec.heading.mag_axes), AxisMap(spec.heading.accel_axes), spec.accelerometer)
    data = _read(args, args.log, err)
    if data is None:
        return EXIT_ERROR
    if args.every_row_static:
        points, runs = data, []
    else:
        points, runs = static_means(data, args.static_window, args.static_threshold)
        print(f"{len(runs)} static run(s) of at least {args.static_window} samples")
    radius = float(spec.accelerometer.corrected_counts_per_g)
    try:
        cal = fit_accel(points, method, radius)
    except CalibrationError as exc:
        err(str(exc))
        return EXIT_ERROR
    cal = with_limits(cal, accel_limit_violations(frame, cal.M))
    params = quantize(cal)
    status = frame_check_model(frame, params, "ACCEL")
    if status != "OK":
        err(f"the C would refuse this calibration ({status}), nothing written; the fit's verdict:")
        for reason in cal.verdict.reasons:
            print(f"  - {reason}", file=sys.stderr)
        return EXIT_ERROR
    aligned = _alignment(args, cal, spec, err)
    if aligned is False:
        return EXIT_ERROR
    extra_tables = {"limits": {**dataclasses.asdict(spec.accelerometer), "nominal_gain": frame.nominal_gain}}
    extra_headers = {}
    if aligned is not None:
        R, roll, pitch = aligned
        a_params = quantize_alignment(R)
        a_status = frame_check_model(frame, a_params, "ALIGNMENT")
        if a_status != "OK":
            err(f"the mounting rotation of {rotation_angle_deg(R):.2f} deg is beyond the spec's "
                f"max_alignment_deg = {spec.accelerometer.max_alignment_deg} ({a_status})")
            return EXIT_ERROR
        from ..codegen.calibration_c import emit_params_header

        note = (f"Mounting alignment from compassgen calibrate --sensor accel: level roll {roll:.4g} deg, pitch "
                f"{pitch:.4g} deg, yaw {args.yaw_deg:.4g} deg ({rotation_angle_deg(R):.4g} deg), body = R (axis map) "
                f"sensor; install with {spec.library.prefix}_compass_set_alignment.")
        path = Path(args.out_dir) / f"{spec.library.prefix}_cal_{name}_alignment_params.h"
        extra_headers["alignment header"] = (path, emit_params_header(a_params, spec.library.prefix,
                                                                      f"{name}_alignment", note))
        extra_tables["alignment"] = {"roll_deg": roll, "pitch_deg": pitch, "yaw_deg": args.yaw_deg,
                                     "angle_deg": rotation_angle_deg(R), "matrix": np.asarray(R).tolist(),
                                     "c_params": a_params.as_dict()}
    source = {"file": str(Path(args.log).name), "rows": int(len(data)), "static_readings": int(len(points)),
              "static_runs": [list(r) for r in runs][:200], "scale_counts_per_unit": args.scale}
    try:
        written = write_outputs(cal, None, source, Path(args.out_dir), f"{name}_accel", spec.library.prefix,
                                args.format, points, not args.no_plot, label="Accelerometer",
                                extra_tables=extra_tables, extra_headers=extra_headers)
    except ValueError as exc:
        err(f"{exc}: no C parameters can hold this fit")
        return EXIT_ERROR
    q = cal.quality
    gains = np.diag(cal.M) / frame.nominal_gain
    print(f"{cal.method}: offset {np.round(cal.offset, 3).tolist()} counts, gains x {np.round(gains, 5).tolist()} "
          f"of nominal, |a| residual {100 * q.residual_rms:.3g} % rms"
          + (f", fixture rotation {cal.geometry['fixture_rotation_deg']:.3g} deg"
             if "fixture_rotation_deg" in cal.geometry else ""))
    if aligned is not None:
        print(f"alignment: roll {aligned[1]:.4g} deg, pitch {aligned[2]:.4g} deg, yaw {args.yaw_deg:.4g} deg")
    return report_written(written, cal.verdict)
