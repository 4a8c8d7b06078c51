"""`compassgen sweep`: verification runs too big for the normal test suite, on a
generated library (--library, default ./libcompass; its manifest says the spec).

    compassgen sweep atan2      all 2^32 int16 pairs: ours and CMSIS-DSP's arm_atan2_q15
                                on the same pairs (2 threads); --slice N for a seeded slice
    compassgen sweep sqrt       all 2^32 inputs of the fixed-point header's rounded integer
                                square root against round(sqrt(v))
    compassgen sweep heading    random attitudes through the C: |C - float64| per tilt bin
                                against the proven bound
    compassgen sweep repoimu    the RepoIMU TStick roll recording (data/ of the source
                                checkout, or $COMPASSGEN_DATA): fixed vs float at every
                                sample, heading vs Vicon
    compassgen sweep disturbance  simulated disturbances (a dipole approaching, a steel plate)
                                through the compass step: detection rate and delay
                                (--trials per kind), and false alarms on the recordings
    compassgen sweep all        the four above; in a source checkout also the atan2 /
                                heading / declination test files with the "thorough"
                                Hypothesis profile (3000 examples per property)

Results go to --out (default ./sweep: *.json, repoimu_samples.csv); a summary is printed.
The exit code is 1 if any proven bound is exceeded. The test suite runs a seeded slice of
the atan2 sweep, the sqrt sweep and the same heading/RepoIMU checks at a smaller size.

The harnesses (compassgen/verify/csrc/*.c) are compiled with the library's own sources
into shared objects (cached) and called through ctypes, which releases the GIL: each
thread sweeps its own rows. CMSIS-DSP is the `cmsisdsp` wheel's compiled arm_atan2_q15.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from ..outputs import write_atomic
from ..paths import CHECKOUT, DEFAULT_SWEEP_DIR
from ..pipeline import library_designs, load_library, repoimu_check
from .atan2 import SLICE_SEED, print_atan2, run_exhaustive, run_slice
from .disturbance import print_disturbance, recordings, simulate
from .heading import run_heading
from .sqrt import run_sqrt, sqrt_exhaustive_ranges


THOROUGH_TESTS = tuple(f"design/{name}" for name in ("test_atan2.py", "test_heading.py", "test_declination.py",
                                                     "test_spec_heading.py"))


def _save(result: dict, out_dir: Path, name: str) -> Path:
    return write_atomic(Path(out_dir) / name, json.dumps({k: v for k, v in result.items() if k != "arrays"},
                                                        indent=1) + "\n", announce=False)


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """The sweep's own arguments (the command adds --library and --spec)."""
    parser.add_argument("what", choices=(*SWEEPS, "all"))
    parser.add_argument("--out", type=Path, default=DEFAULT_SWEEP_DIR, help="results folder; default: %(default)s")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--slice", type=int, default=0, metavar="N",
                        help="atan2: N seeded random pairs + the edge pairs instead of all 2^32")
    parser.add_argument("--seed", type=int, default=SLICE_SEED)
    parser.add_argument("--no-cmsis", action="store_true")
    parser.add_argument("--samples", type=int, default=2_000_000, help="heading: random attitudes")
    parser.add_argument("--trials", type=int, default=2000, help="disturbance: simulations per kind")


def _sweep_atan2(args, designs, manifest) -> bool:
    if args.slice:
        result = run_slice(args.slice, args.seed, library_dir=args.library, workers=args.workers,
                           use_cmsis=not args.no_cmsis)
    else:
        result = run_exhaustive(args.library, args.workers, not args.no_cmsis)
    ok = print_atan2(result)
    print(f"  -> {_save(result, args.out, 'atan2_' + result['kind'] + '.json')}")
    return ok


def _sweep_sqrt(args, designs, manifest) -> bool:
    r = run_sqrt(sqrt_exhaustive_ranges(), args.library, args.workers, progress=True)
    print(f"sqrt_round32: {r['values']} values, {r['mismatches']} mismatches against round(sqrt(v)) "
          f"({r['elapsed_s']} s on {r['workers']} threads); -> {_save(r, args.out, 'sqrt_exhaustive.json')}")
    return r["mismatches"] == 0 and r["values"] == 1 << 32


def _sweep_heading(args, designs, manifest) -> bool:
    r = run_heading(load_library(args.library), designs.heading, args.samples)
    for k, v in r["max_abs_deg"].items():
        print(f"heading {k}: max |C - float64| {v:.6f} deg over {r['samples']} attitudes "
              f"(bound {r['bound_deg'][k]:.6f} deg)")
    print(f"  samples over their own bound: {r['samples_over_bound']} ({r['bound_note']})")
    print(f"  undefined (status != OK): {r['undefined']}; -> {_save(r, args.out, 'heading_random.json')}")
    return r["within_bound"]


def _sweep_repoimu(args, designs, manifest) -> bool:
    csv = Path(args.out) / "repoimu_samples.csv"
    r = repoimu_check(write_csv=csv, base=manifest["spec"])
    fv, vv = r["fixed_vs_float"], r["vs_vicon"]
    print(f"RepoIMU {r['samples']} samples (status OK {r['status_ok']}, tilt {r['tilt_range_deg'][0]:.1f}.."
          f"{r['tilt_range_deg'][1]:.1f} deg): fixed vs float64 max {fv['max_abs_deg']:.6f} deg, rms "
          f"{fv['rms_deg']:.6f} deg (bound {fv['bound_deg']:.6f}); vs Vicon after {vv['frame_offset_deg']:.2f} "
          f"deg offset: rms {vv['rms_deg']:.3f} deg, max {vv['max_abs_deg']:.3f} deg, p95 "
          f"{vv['p95_abs_deg']:.3f} deg (float64 rms {vv['float64_rms_deg']:.3f} deg)")
    print(f"  per-sample table -> {csv}; summary -> {_save(r, args.out, 'repoimu.json')}")
    return fv["samples_over_bound"] == 0 and r["status_ok"] == r["samples"]


def _sweep_disturbance(args, designs, manifest) -> bool:
    if designs.get("compass") is None:
        raise FileNotFoundError(f"{args.library}: the library has no compass step to sweep disturbances through")
    library = load_library(args.library)
    r = {"simulated": simulate(library, trials=args.trials), "recordings": recordings(library, designs)}
    ok = print_disturbance(r)
    print(f"  -> {_save(r, args.out, 'disturbance.json')}")
    return ok


# sweep name -> (the kernel it needs, or None for the fixed-point header; the run)
SWEEPS = {
    "atan2": ("atan2", _sweep_atan2),
    "sqrt": (None, _sweep_sqrt),
    "heading": ("heading", _sweep_heading),
    "repoimu": ("heading", _sweep_repoimu),
    "disturbance": ("disturbance", _sweep_disturbance),
}
# `all`: the sweeps every library can run ([disturbance] is optional in the spec).
ALL_SWEEPS = ("atan2", "sqrt", "heading", "repoimu")


def run(args) -> int:
    designs, manifest = library_designs(args.library, args.spec if args.spec_given else None)
    chosen = list(ALL_SWEEPS) if args.what == "all" else [args.what]
    for name in chosen:
        kernel = SWEEPS[name][0]
        if kernel is not None and designs.get(kernel) is None:
            raise FileNotFoundError(f"{args.library}: the library has no {kernel} kernel to sweep")
    ok = all([SWEEPS[name][1](args, designs, manifest) for name in chosen])
    if args.what == "all" and CHECKOUT is not None:
        tests = [str(CHECKOUT / "tests" / t) for t in THOROUGH_TESTS]
        proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:warnings",
                               "--hypothesis-profile=thorough", *tests], cwd=CHECKOUT)
        ok &= proc.returncode == 0
    return 0 if ok else 1
