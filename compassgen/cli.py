"""compassgen: from compass.toml to a generated, proven fixed-point compass library.

    compassgen init        write a commented compass.toml into the current folder
    compassgen build       design -> generate -> compile -> measure -> report (the main job)
    compassgen design      design the kernels and print their figures
    compassgen generate    write libcompass/ (C sources, headers, manifest.json, build files)
    compassgen report      report (Markdown + self-contained HTML) for an existing library
    compassgen calibrate   fit a magnetometer (or --sensor accel: accelerometer) calibration to a CSV log
    compassgen bench       Cortex-M3/M4/M0+ cycle counts and code size vs CMSIS-DSP
    compassgen sweep       exhaustive atan2 and sqrt sweeps, heading and RepoIMU checks
    compassgen mutants     mutation testing of the generated C against the behavioural tests

Paths are relative to the current folder: the spec is ./compass.toml, the library
./libcompass, the report ./report unless given. Nothing is written into the installed
package; compiled helpers are cached in ~/.cache/compassgen (or $COMPASSGEN_CACHE).

Exit codes: 0 success; 1 bad input or a failed check (the message names the spec
field, file or line); 2 usage error; 3 calibration written but its verdict is not good
(poor coverage, ill-conditioned, ...; calibrate only)."""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from .design.spec import SpecError, load_spec, spec_to_dict
from .design.sensors import SENSORS
from .design.spec_templates import DEFAULT_TEMPLATE, TEMPLATES, with_sensors
from .outputs import OutputError, write_new
from .paths import DEFAULT_LIBRARY_DIR, DEFAULT_REPORT_DIR, DEFAULT_SPEC
from .progress import progress_message


def _progress(message: str) -> None:
    progress_message(message)


def _load(spec_path: Path):
    if not Path(spec_path).is_file():
        hint = (f"{spec_path} not found in {Path.cwd()}: write one with `compassgen init`, or pass --spec FILE"
                if Path(spec_path) == DEFAULT_SPEC else f"{spec_path}: no such spec file")
        raise FileNotFoundError(hint)
    return load_spec(spec_path)


def _design(spec_path: Path):
    from .pipeline import design_library

    spec = _load(spec_path)
    started = time.monotonic()
    _progress(f"designing {Path(spec_path).name}")
    designs = design_library(spec)
    _progress(f"designed {Path(spec_path).name} in {time.monotonic() - started:.1f} s")
    return spec, designs


def _generate(spec, designs, spec_path: Path, out_dir: Path) -> None:
    from .codegen.generate import write_library
    from .pipeline import emit_library

    files = emit_library(designs, spec_to_dict(spec), Path(spec_path).name)
    written = write_library(files, out_dir)
    _progress(f"wrote {len(written)} files to {out_dir}")


def check_budget(library_dir: Path) -> list[str]:
    """The library against its [target] flash/RAM budgets, compiled for the target's core
    (targets/budget.py): prints what was measured (or why nothing was), returns the
    problems, each naming the spec field."""
    from .targets.budget import check_budget as measure_budget

    _progress("compiling the library for its target (flash/RAM budget)")
    with tempfile.TemporaryDirectory(prefix="compassgen-budget-") as work:
        budget = measure_budget(library_dir, Path(work))
    print(budget.summary())
    return budget.problems()


def _measure_and_report(designs, library_dir: Path, report_dir: Path) -> int:
    from .pipeline import load_library, measure_errors, write_report

    failures = check_budget(library_dir)
    _progress("compiling the generated C with cffi")
    library = load_library(library_dir)
    _progress("measuring the C against the float design")
    measured = measure_errors(designs, library)
    md, page = write_report(designs, library, report_dir, measured, progress=_progress)
    for kernel, m in measured.items():
        print(f"{kernel}: max |C - float| = {m['max_abs_error_lsb']:.3f} LSB (bound {m['bound_lsb']:.3f} LSB)")
        if m["max_abs_error_lsb"] > m["bound_lsb"]:
            failures.append(f"{kernel}: observed {m['max_abs_error_lsb']:.3f} LSB > bound {m['bound_lsb']:.3f} LSB")
    print(f"report: {md}\nreport: {page}")
    for failure in failures:
        print(f"error: {failure}", file=sys.stderr)
    return 1 if failures else 0


def cmd_init(args) -> int:
    template = with_sensors(TEMPLATES[args.template], args.mag, args.accel)
    path = write_new(args.spec, template.render())
    parts = "".join(f", {kind} {name}" for kind, name in (("magnetometer", args.mag), ("accelerometer", args.accel))
                    if name)
    print(f"wrote {path} (template {args.template}{parts}); every key is explained in its comments and in "
          f"docs/spec.md, the sensors in docs/sensors.md")
    return 0


def cmd_design(args) -> int:
    from .kernels import FAMILIES

    _, designs = _design(args.spec)
    for name, design in designs.kernels.items():
        summary = FAMILIES[name].summary
        if summary is not None:
            print(summary(name, design))
    return 0


def cmd_generate(args) -> int:
    spec, designs = _design(args.spec)
    _generate(spec, designs, args.spec, args.out)
    return 0


def cmd_build(args) -> int:
    spec, designs = _design(args.spec)
    _generate(spec, designs, args.spec, args.out)
    return _measure_and_report(designs, args.out, args.report)


def cmd_report(args) -> int:
    from .pipeline import library_designs

    designs, _ = library_designs(args.library, args.spec if args.spec_given else None)
    return _measure_and_report(designs, args.library, args.report)


def cmd_bench(args) -> int:
    from .benchmarks.run import run as bench_run

    return bench_run(args)


def cmd_sweep(args) -> int:
    from .verify.sweep import run as sweep_run

    return sweep_run(args)


def cmd_mutants(args) -> int:
    from .verify.mutants import run as mutants_run

    return mutants_run(args)


def cmd_calibrate(args) -> int:
    if args.sensor == "accel":
        from .calibrate.accel import main_accel

        return main_accel(args)
    from .calibrate.command import main_from_args

    return main_from_args(args)


class _SpecAction(argparse.Action):
    """--spec FILE, remembering that it was given (library commands then check it)."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, Path(values))
        namespace.spec_given = True


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="compassgen", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 1)[1])
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")

    def add(name: str, func, help_text: str, spec_help: str = "design spec (TOML); default: %(default)s"):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("--spec", type=Path, default=DEFAULT_SPEC, action=_SpecAction, help=spec_help)
        p.set_defaults(func=func, spec_given=False)
        return p

    def library_option(p, help_text: str = "generated library directory; default: %(default)s"):
        p.add_argument("--library", type=Path, default=DEFAULT_LIBRARY_DIR, help=help_text)

    library_spec = ("check that the library was generated from this spec (default: the spec the library's "
                    "manifest.json records)")
    p = add("init", cmd_init, "write a commented spec (compass.toml) into the current folder; refuses to overwrite",
            "spec file to write; default: %(default)s")
    p.add_argument("--template", choices=sorted(TEMPLATES), default=DEFAULT_TEMPLATE,
                   help="starting design; default: %(default)s (the reference thesis)")
    p.add_argument("--mag", choices=sorted(n for n, s in SENSORS.items() if s.kind == "mag"),
                   help="magnetometer part: writes heading.mag_axes for its typical mount (docs/sensors.md)")
    p.add_argument("--accel", choices=sorted(n for n, s in SENSORS.items() if s.kind == "accel"),
                   help="accelerometer part: writes heading.accel_axes for its typical mount and "
                        "disturbance.gravity_counts (docs/sensors.md)")
    p = add("build", cmd_build, "design, generate, compile and measure the library, then write the report")
    p.add_argument("--out", type=Path, default=DEFAULT_LIBRARY_DIR, help="library directory; default: %(default)s")
    p.add_argument("--report", type=Path, default=DEFAULT_REPORT_DIR, help="report directory; default: %(default)s")
    add("design", cmd_design, "design the kernels and print their figures")
    p = add("generate", cmd_generate, "design and write the generated C library and manifest.json")
    p.add_argument("--out", type=Path, default=DEFAULT_LIBRARY_DIR, help="library directory; default: %(default)s")
    p = add("report", cmd_report, "write the report (Markdown and self-contained HTML) for an existing library",
            library_spec)
    library_option(p)
    p.add_argument("--report", type=Path, default=DEFAULT_REPORT_DIR, help="report directory; default: %(default)s")
    p = add("calibrate", cmd_calibrate, "fit a magnetometer (--sensor accel: accelerometer) calibration to a CSV log "
            "and write its parameters "
            "and a C header for the library's prefix", "take the prefix from this spec instead of --library")
    library_option(p, "the generated library the header is for (its manifest.json gives the prefix); "
                      "default: %(default)s")
    from .calibrate.accel import configure_parser as configure_accel
    from .calibrate.command import configure_parser

    configure_parser(p)
    configure_accel(p)
    p = add("bench", cmd_bench, "cycle counts (Cortex-M3/M4/M0+ model) and code size vs CMSIS-DSP", library_spec)
    library_option(p, "generated library to measure; default: %(default)s")
    from .benchmarks.run import configure_parser as configure_bench

    configure_bench(p)
    p = add("sweep", cmd_sweep, "exhaustive atan2 and sqrt sweeps, heading and RepoIMU checks of a generated library",
            library_spec)
    library_option(p, "generated library to sweep; default: %(default)s")
    from .verify.sweep import configure_parser as configure_sweep

    configure_sweep(p)
    p = add("mutants", cmd_mutants, "mutation testing: mutate a fresh generation of the C, run each kernel's "
            "behavioural tests on every mutant, score the files", "the spec to generate (the one the test suite "
            "checks); default: %(default)s")
    from .verify.mutants import configure_parser as configure_mutants

    configure_mutants(p)
    return parser


def main(argv=None) -> int:
    from .verify.mutants import ResumeError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except SpecError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except (OutputError, ResumeError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except (FileNotFoundError, IsADirectoryError, PermissionError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        # Outputs are staged and moved into place only when complete: nothing half-written.
        print("interrupted: outputs are moved into place only when complete, none is half-written",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
