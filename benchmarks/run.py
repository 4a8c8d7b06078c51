"""Cortex-M3/M4/M0+ instruction counts and estimated cycles (model), side by side with CMSIS-DSP.

    compassgen bench [--library DIR]   full run: writes results.{json,md,png} into --out
                                       (default ./bench)
    compassgen bench --quick           the CI subset (M3/M4 -O2, FIR/IIR/atan2), printed only
    python -m benchmarks.run           in the repository: the committed library, results
                                       written into benchmarks/ with the README tables
    python -m benchmarks.run --check   the quick subset against the committed results.json:
                                       exit 1 on an instruction-count regression > 2 %

Both also write budget.json (budget.py: the cycle budget the next `compassgen generate`
embeds in manifest.json when it was measured on that library).

Instruction counts are exact (emulated, deterministic); cycles are "estimated cycles
(model)" from benchmarks/timing_model.py.  Host throughput (cffi) is host-dependent and
never checked.  What is measured: measure.py (families.py: the table of kernel families);
the files written: render.py; the goals and the regression check: goals.py.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

if __name__ == "__main__" and not __package__:
    # Run as a file: rerun as the module from the repository root, where `benchmarks` is a package.
    sys.exit(subprocess.call([sys.executable, "-m", "benchmarks.run", *sys.argv[1:]],
                             cwd=Path(__file__).resolve().parents[1]))

BENCH = Path(__file__).resolve().parent
DEFAULT_OUT = Path("bench")


def configure_parser(p: argparse.ArgumentParser) -> None:
    """The benchmark's own arguments (the command adds --library and --spec)."""
    p.add_argument("--quick", action="store_true", help="CI subset, print only")
    p.add_argument("--check", action="store_true",
                   help="quick subset vs the committed benchmarks/results.json (repository only)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="results folder; default: %(default)s")


def run(args) -> int:
    # Imported here: the emulator needs the [bench] extras, the command line does not.
    from . import budget, goals, measure, render

    if getattr(args, "spec_given", False):
        from compassgen.pipeline import library_designs

        library_designs(args.library, args.spec)   # the library must be this spec's
    missing = measure.check_tools()
    if missing:
        measure.log("benchmark tools missing:\n  " + "\n  ".join(missing))
        return 2
    if args.check and not render.RESULTS_JSON.is_file():
        measure.log(f"--check compares with the committed {render.RESULTS_JSON}: run it in a source checkout")
        return 2
    quick = args.quick or args.check
    result = measure.measure(args.library, quick=quick, variants=getattr(args, "variants", False))
    bad = [r["key"] for r in result["rows"] if r["verified"] is False]
    if bad:
        measure.log("emulated outputs differ from the host reference: " + ", ".join(bad))
        return 1
    if args.check:
        problems = goals.check(result, render.RESULTS_JSON)
        for p in problems:
            measure.log("REGRESSION " + p)
        print(f"benchmark check: {len(result['rows'])} rows, {len(problems)} regression(s)")
        return 1 if problems else 0
    result["goals"] = goals.goals(result)
    if quick:
        print("\n".join(render.comparison_table(result)))
        return 0
    result["host_throughput"] = measure.host_throughput(args.library)
    manifest = json.loads((Path(args.library) / "manifest.json").read_text())
    render.write(result, args.out, budget.build(result, manifest, args.library))
    print("\n".join(render.comparison_table(result)))
    return 0


def main(argv=None) -> int:
    """The repository's run: its committed library, results into benchmarks/."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    configure_parser(ap)
    # the committed library's run also measures the families' variant libraries (families.Variant)
    ap.set_defaults(out=BENCH, variants=True)
    ap.add_argument("--library", type=Path, default=BENCH.parent / "libcompass")
    return run(ap.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
