"""Fit design/iir_cost.py's cycle model to measured IIR kernels.

    python -m benchmarks.iir_fit            # measure, fit, print the constants and residuals

For a spread of Butterworth designs (orders 1..8, cutoffs from 0.5 % to 40 % of fs) and
both structures (iir.structure forced), an IIR-only library is generated into the cache,
cross-built (arm-none-eabi-gcc -O2, Cortex-M3 and M4) and lc_iir_process() run over a
block of 64 samples in the emulator, exactly as benchmarks/run.py measures (model cycles,
worst case). The features the design counts (iir_cost.features) are fitted by least
squares per (structure, core); the constants go into iir_cost.MODELS by hand, the table of
measured vs estimated cycles into docs/iir-structures.md.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.optimize import nnls

from compassgen.codegen.generate import write_library
from compassgen.design.iir_cost import MODELS, estimate, features
from compassgen.design.spec import parse_spec, spec_to_dict
from compassgen.paths import cache_dir
from compassgen.pipeline import design_library, emit_library

from . import build, cmsis_source, emulator, kernels as K

FEATURES = ("sections", "multiplies", "toward_zero", "words")
# (fs, passband edge, stopband edge, order, min attenuation) spanning the structures' shapes.
DESIGNS = (
    (200.0, 50.0, 80.0, 5, 40.0), (100.0, 5.0, 20.0, 4, 40.0), (100.0, 2.0, 10.0, 2, 20.0),
    (100.0, 1.0, 5.0, 4, 40.0), (400.0, 4.0, 12.0, 5, 40.0), (100.0, 30.0, 45.0, 3, 20.0),
    (100.0, 20.0, 40.0, 1, 3.0), (1000.0, 5.0, 10.0, 8, 20.0), (100.0, 35.0, 45.0, 6, 20.0),
    (250.0, 10.0, 30.0, 7, 40.0), (50.0, 10.0, 20.0, 3, 20.0), (100.0, 10.0, 30.0, 6, 60.0),
    (100.0, 25.0, 40.0, 2, 10.0), (100.0, 30.0, 40.0, 4, 20.0), (100.0, 38.0, 45.0, 8, 30.0),
    (200.0, 60.0, 90.0, 7, 40.0), (100.0, 40.0, 48.0, 5, 30.0), (100.0, 20.0, 30.0, 1, 3.0),
)
CONFIGS = ("M3-O2", "M4-O2")


def spec_for(fs, fp, fst, order, attenuation, structure: str, prefix: str = "lc") -> dict:
    return {"library": {"prefix": prefix}, "sampling": {"rate_hz": fs},
            "iir": {"order": order, "passband_edge_hz": fp, "stopband_edge_hz": fst,
                    "min_stopband_attenuation_db": attenuation, "structure": structure, "max_error_lsb": 32768.0}}


def generate(data: dict, name: str):
    """An IIR-only library for the spec dict in the cache; (design, directory)."""
    spec = parse_spec(data, source=name)
    designs = design_library(spec)
    out = cache_dir("iir-fit", name) / "libcompass"
    write_library(emit_library(designs, spec_to_dict(spec), name), out)
    return designs.iir, out


def measure_iir(library_dir, configs=CONFIGS, mode_block: int = 64) -> dict:
    """config -> model cycles per sample of the library's IIR process() (worst case, and best)."""
    import json

    manifest = json.loads((library_dir / "manifest.json").read_text())
    root = cmsis_source.source_dir()
    out = {}
    for cfg in build.CONFIGS:
        if cfg.name not in configs:
            continue
        image = build.build_image(cfg, manifest, library_dir, root)
        machine = emulator.Machine(image.elf, cfg.core)
        run = K.OurFilter("iir", manifest["kernels"]["iir"]).run(machine, mode_block)
        out[cfg.name] = (run.hi / run.samples, run.lo / run.samples, run.instructions / run.samples)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.parse_args(argv)
    rows = []
    for i, design in enumerate(DESIGNS):
        for structure in ("q15", "q31"):
            name = f"fit{i}_{structure}"
            try:
                iir, directory = generate(spec_for(*design, structure), name)
            except Exception as exc:  # a design the structure cannot realise: reported, skipped
                print(f"{name}: {exc}", file=sys.stderr)
                continue
            measured = measure_iir(directory)
            rows.append((structure, design, features(iir.sections, iir.history), measured, iir))
            print(f"{name}: {features(iir.sections, iir.history)} "
                  + " ".join(f"{c} {v[0]:.1f}" for c, v in measured.items()), file=sys.stderr)
    print("| structure | design (fs, pass, stop, order) | sections | multiplies | toward zero | words | "
          "M3 measured | M3 estimated | M4 measured | M4 estimated |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for structure in ("q15", "q31"):
        for core, cfg in (("M3", "M3-O2"), ("M4", "M4-O2")):
            chosen = [r for r in rows if r[0] == structure]
            x = np.array([[1.0] + [r[2][f] for f in FEATURES] for r in chosen])
            y = np.array([r[3][cfg][0] for r in chosen])
            coef, _ = nnls(x, y)          # non-negative: every feature costs cycles
            fitted = x @ coef
            print(f"# {structure} {core}: base {coef[0]:.1f}, " + ", ".join(
                f"{f} {c:.2f}" for f, c in zip(FEATURES, coef[1:]))
                + f"; residual max {np.max(np.abs(fitted - y)):.1f} cycles", file=sys.stderr)
    for structure, design, f, measured, iir in rows:
        est = {core: estimate(structure, iir.sections, iir.history, core) for core in ("M3", "M4")}
        print(f"| {structure} | {design[0]:g}, {design[1]:g}, {design[2]:g}, {iir.order} | {f['sections']} | "
              f"{f['multiplies']} | {f['toward_zero']} | {f['words']} | {measured['M3-O2'][0]:.1f} | "
              f"{est['M3']:.1f} | {measured['M4-O2'][0]:.1f} | {est['M4']:.1f} |")
    print(f"(models in use: {MODELS})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
