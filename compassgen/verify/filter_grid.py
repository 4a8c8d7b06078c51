"""The design space of the low-pass filters: a grid of specs, each designed, generated,
compiled and measured from the C.

    python -m compassgen.verify.filter_grid                 the whole grid (CI subset + the rest),
                                                            every int16 constant for the DC check
    python -m compassgen.verify.filter_grid --ci            the CI subset only (tests/verify/test_design_space.py)
    python -m compassgen.verify.filter_grid --write FILE    also write the Markdown table (docs/design-space.md)

Every run records its rows in the cache's filter-grid/results.json (grid_results), which
the report's design-space section reads.

Per spec, measured (libraries generated into the cache, compiled through bindings/):

- design time (wall and CPU) of the whole library design;
- exact DC from the C: after a full-scale random burst (so from a reachable, nonzero
  state), each constant x is held for the design's settling time plus 16 samples; every
  output from the settling time on must equal x (constants: +-1 .. full scale, 96 of
  them in CI, all 65536 in the full run);
- zero input from the C: after random bursts the output is exactly 0 from the settling
  time on;
- the response from the C: tones in the passband and at the stopband's highest lobes,
  their output amplitudes fitted by least squares, giving the measured ripple and
  attenuation, each tone within 2 * error bound of the quantised design's response;
- |C - float design| on full-scale random input and the worst-case signals, against the
  proven bound (compassgen.verify.measure).
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from typing import Callable
from pathlib import Path

import numpy as np

from ..kernels import FAMILIES, REGISTRY
from ..paths import cache_dir
from ..pipeline import load_library, spec_library
from ..design.response import frequency_grid, magnitude_fir
from . import grid_results
from .measure import measure_errors

BURST = 64
HOLD_EXTRA = 16
CI_CONSTANTS = 96
PASS_TONES = 10
STOP_TONES = 6
TONE_WINDOW = 4096
PASS_AMPLITUDE = 16000.0
STOP_AMPLITUDE = 30000.0


@dataclass(frozen=True)
class GridSpec:
    kind: str                 # "iir" or "fir"
    fs: float
    passband: float           # Hz
    stopband: float           # Hz
    size: int | str           # IIR order or FIR taps; "auto"
    attenuation: float        # dB: min_stopband_attenuation_db
    ci: bool = True
    ripple: float = 1.0

    @property
    def name(self) -> str:
        return (f"{self.kind}_fs{self.fs:g}_p{self.passband:g}_s{self.stopband:g}_{self.size}"
                f"_a{self.attenuation:g}").replace(".", "p")

    def spec_dict(self) -> dict:
        table = {"passband_edge_hz": self.passband, "stopband_edge_hz": self.stopband,
                 "max_passband_ripple_db": self.ripple, "min_stopband_attenuation_db": self.attenuation}
        table[KINDS[self.kind].size_key] = self.size
        return {"library": {"prefix": "lc"}, "sampling": {"rate_hz": self.fs}, self.kind: table}


@dataclass(frozen=True)
class GridKind:
    """How the grid reads one filter family's design (the two designs name their size,
    settling time and structure differently)."""

    size_key: str                  # the spec key the grid's size sets
    settle: Callable               # design -> samples until a constant comes out exactly
    structure: Callable            # design -> the table's "chosen" column
    size: Callable                 # design -> order or taps
    cycles_m3: Callable            # design -> estimated Cortex-M3 cycles, or None
    states_reach_zero: Callable    # design -> the zero-input proof's verdict
    magnitude: Callable            # design -> |H| of the quantised filter on frequency_grid


def _fir_magnitude(d) -> np.ndarray:
    return magnitude_fir(np.asarray(d.taps_int, float) / (1 << d.coef_frac_bits), d.sample_rate_hz)


KINDS = {
    "iir": GridKind("order", lambda d: d.dc.settling_samples, lambda d: d.structure, lambda d: d.order,
                    lambda d: d.estimated_cycles["M3"], lambda d: d.states_reach_zero,
                    lambda d: np.abs(d.quantised_response(frequency_grid(d.sample_rate_hz)))),
    # FIR: no recursion, so zero input gives zero once the delay line is clear (no proof needed)
    "fir": GridKind("taps", lambda d: d.dc_settling_samples, lambda d: f"{d.taps} taps", lambda d: d.taps,
                    lambda d: None, lambda d: True, _fir_magnitude),
}


def _g(kind, fs, pass_fraction, ratio, size, attenuation, ci=True, ripple=1.0) -> GridSpec:
    return GridSpec(kind, fs, round(fs * pass_fraction, 6), round(fs * pass_fraction * ratio, 6), size, attenuation,
                    ci, ripple)


# fs 25..1000 Hz; passband edges 0.5 %..40 % of fs; stopband 1.5..5 x the passband (up to
# Nyquist: a 40 % passband leaves room for 1.2 x); attenuation 20..60 dB; IIR orders auto
# and 1..8 (a given order with an attenuation it reaches: 8 dB for order 1, which cannot
# reach 20 dB within 5 x its passband), FIR taps auto and given.
GRID: tuple[GridSpec, ...] = (
    # the examples
    _g("iir", 100.0, 0.05, 4.0, "auto", 40.0), _g("iir", 100.0, 0.02, 5.0, 2, 20.0),
    _g("iir", 100.0, 0.01, 5.0, 4, 40.0), _g("iir", 1000.0, 0.01, 4.0, "auto", 40.0),
    _g("iir", 400.0, 0.01, 3.0, "auto", 40.0),
    # low cutoffs, every order
    _g("iir", 1000.0, 0.005, 2.0, 8, 20.0), _g("iir", 200.0, 0.005, 5.0, 3, 35.0),
    _g("iir", 50.0, 0.01, 3.0, 5, 40.0), _g("iir", 25.0, 0.02, 5.0, 1, 8.0),
    _g("iir", 100.0, 0.03, 2.0, 7, 35.0), _g("iir", 250.0, 0.008, 5.0, 6, 60.0),
    _g("iir", 500.0, 0.005, 4.0, "auto", 60.0), _g("iir", 1000.0, 0.02, 1.5, 8, 20.0),
    # middle and high cutoffs
    _g("iir", 100.0, 0.1, 2.0, "auto", 40.0), _g("iir", 200.0, 0.25, 1.6, 5, 40.0),
    _g("iir", 100.0, 0.2, 2.0, 4, 40.0), _g("iir", 25.0, 0.1, 4.0, 2, 20.0),
    _g("iir", 1000.0, 0.3, 1.5, "auto", 30.0), _g("iir", 100.0, 0.4, 1.2, 8, 30.0),
    _g("iir", 50.0, 0.15, 3.0, 3, 40.0), _g("iir", 400.0, 0.1, 4.5, 2, 20.0),
    _g("iir", 100.0, 0.35, 1.3, 6, 30.0), _g("iir", 200.0, 0.05, 3.0, 7, 60.0),
    # FIR: by target (taps auto) and given
    _g("fir", 100.0, 0.05, 4.0, "auto", 40.0), _g("fir", 200.0, 0.1, 2.0, "auto", 60.0, ci=False),
    _g("fir", 100.0, 0.2, 1.5, "auto", 40.0), _g("fir", 50.0, 0.1, 3.0, "auto", 20.0),
    _g("fir", 1000.0, 0.05, 5.0, "auto", 50.0), _g("fir", 25.0, 0.3, 1.5, "auto", 30.0, ci=False),
    _g("fir", 400.0, 0.02, 5.0, "auto", 40.0, ci=False), _g("fir", 100.0, 0.4, 1.2, "auto", 30.0),
    _g("fir", 200.0, 0.25, 1.6, 20, 40.0), _g("fir", 100.0, 0.1, 3.0, 31, 60.0),
    _g("fir", 1000.0, 0.1, 2.0, 48, 50.0), _g("fir", 100.0, 0.02, 5.0, 64, 40.0),
    # beyond the CI subset (the full run)
    _g("iir", 1000.0, 0.005, 3.0, "auto", 60.0, ci=False), _g("iir", 25.0, 0.4, 1.2, 4, 20.0, ci=False),
    _g("iir", 100.0, 0.015, 2.5, 8, 40.0, ci=False), _g("fir", 100.0, 0.01, 5.0, "auto", 40.0, ci=False),
    _g("fir", 250.0, 0.12, 2.5, "auto", 60.0, ci=False), _g("iir", 800.0, 0.006, 4.0, 7, 50.0, ci=False),
)


def constants(all_values: bool, seed: int = 7) -> np.ndarray:
    """The DC-test constants: every int16, or +-1 .. full scale (powers, their neighbours,
    the issue's values, the extremes) and seeded random ones, CI_CONSTANTS in all."""
    if all_values:
        return np.arange(-32768, 32768, dtype=np.int64)
    fixed = {1, 2, 3, 5, 10, 20, 84, 100, 238, 256, 1000, 1484, 1500, 9900, 10000, 32767}
    fixed |= {(1 << k) - 1 for k in range(2, 16)} | {1 << k for k in range(2, 15)}
    values = sorted(fixed | {-v for v in fixed} | {-32768})
    rng = np.random.default_rng(seed)
    extra = rng.integers(-32768, 32768, max(0, CI_CONSTANTS - len(values)))
    return np.asarray(values + list(extra), dtype=np.int64)


def dc_check(kernel, settle: int, values: np.ndarray, seed: int = 11) -> dict:
    """Every constant after a random burst: outputs from `settle` on must equal it."""
    rng = np.random.default_rng(seed)
    hold = settle + HOLD_EXTRA
    worst = 0
    checked = 0
    kernel.reset()
    for chunk in np.array_split(values, max(1, len(values) // 2048)):
        blocks = []
        for x in chunk:
            blocks.append(rng.integers(-32768, 32768, BURST))
            blocks.append(np.full(hold, x))
        y = kernel.process(np.concatenate(blocks).astype(np.int16)).astype(np.int64)
        y = y.reshape(len(chunk), BURST + hold)[:, BURST + settle:]
        worst = max(worst, int(np.max(np.abs(y - chunk[:, None]))))
        checked += len(chunk)
    return {"constants": checked, "max_abs_error_lsb": worst}


def zero_tail(kernel, settle: int, bursts: int = 32, seed: int = 13) -> int:
    """Largest |output| from `settle` on after each of several random bursts and zero input."""
    rng = np.random.default_rng(seed)
    worst = 0
    kernel.reset()
    for _ in range(bursts):
        burst = rng.integers(-32768, 32768, int(rng.integers(1, 200)))
        y = kernel.process(np.r_[burst, np.zeros(settle + HOLD_EXTRA)].astype(np.int16))
        worst = max(worst, int(np.max(np.abs(y[len(burst) + settle:].astype(np.int64)))))
    return worst


def _fit(y: np.ndarray, f: float, fs: float, start: int) -> float:
    """Amplitude of the tone at f in y[start:] (least squares: cos, sin and a constant)."""
    t = np.arange(start, len(y))
    if f == 0.0:                 # the DC tone: cos is the constant (a second column would split it)
        return float(np.mean(y[start:]))
    basis = np.stack([np.cos(2.0 * np.pi * f / fs * t), np.sin(2.0 * np.pi * f / fs * t), np.ones(len(t))], 1)
    coef, *_ = np.linalg.lstsq(basis, y[start:], rcond=None)
    return float(np.hypot(coef[0], coef[1]))


def tone(kernel, design, reference, f: float, amplitude: float, transient: int) -> tuple[float, float]:
    """(C, float design) output amplitudes for the same rounded int16 tone."""
    fs = design.sample_rate_hz
    n = np.arange(transient + TONE_WINDOW)
    x = np.round(amplitude * np.cos(2.0 * np.pi * f / fs * n)).astype(np.int16)
    kernel.reset()
    y = kernel.process(x).astype(float)
    return _fit(y, f, fs, transient), _fit(reference(design, x), f, fs, transient)


def response_check(kernel, design, reference, settle: int, response: np.ndarray) -> dict:
    """Ripple and attenuation measured from the C at tones (the passband's and the
    stopband's highest lobes of the quantised design); every tone's C amplitude within
    2 sqrt(2) bound of the float design's on the same input (|y_C - y_float| <= bound at
    every sample moves each fitted coefficient by at most 2 bound)."""
    fs = design.sample_rate_hz
    fp, fst = design.spec.passband_edge_hz, design.spec.stopband_edge_hz
    f = frequency_grid(fs)
    stop = np.flatnonzero(f >= fst)
    rising = np.r_[True, response[stop][1:] > response[stop][:-1]]
    falling = np.r_[response[stop][:-1] >= response[stop][1:], True]
    lobes = stop[rising & falling]
    lobes = lobes[np.argsort(response[lobes])[::-1][:STOP_TONES]]
    transient = max(settle, 64)
    bound = float(design.error_bound_lsb)
    worst_gap = 0.0
    amplitudes = {"pass": [], "stop": []}
    for band, freqs, amplitude in (("pass", np.linspace(0.0, fp, PASS_TONES), PASS_AMPLITUDE),
                                   ("stop", f[lobes], STOP_AMPLITUDE)):
        for freq in freqs:
            ours, exact = tone(kernel, design, reference, float(freq), amplitude, transient)
            worst_gap = max(worst_gap, abs(ours - exact) / (2.0 * np.sqrt(2.0) * bound))
            amplitudes[band].append(ours)
    ripple = 20.0 * np.log10(max(amplitudes["pass"]) / min(amplitudes["pass"]))
    attenuation = -20.0 * np.log10(max(max(amplitudes["stop"]), 1e-3) / STOP_AMPLITUDE)
    return {"ripple_db": float(ripple), "attenuation_db": float(attenuation),
            "worst_tone_gap": float(worst_gap), "tones": sum(len(v) for v in amplitudes.values())}


def run_spec(grid_spec: GridSpec, all_constants: bool = False, build_root: Path | None = None) -> dict:
    """Design, generate, compile and measure one grid spec."""
    root = build_root or cache_dir("filter-grid")
    started, cpu = time.monotonic(), time.process_time()
    designs, out = spec_library(grid_spec.name, grid_spec.spec_dict(), root)
    design_wall, design_cpu = time.monotonic() - started, time.process_time() - cpu
    library = load_library(out, build_dir=root / grid_spec.name / "cffi")
    kind = grid_spec.kind
    design = designs[kind]
    kernel = library[kind]
    reads = KINDS[kind]
    settle = reads.settle(design)
    errors = measure_errors(designs, library, REGISTRY)[kind]
    result = {
        "name": grid_spec.name, "spec": grid_spec, "design_wall_s": design_wall, "design_cpu_s": design_cpu,
        "structure": reads.structure(design),
        "order": reads.size(design),
        "bound_lsb": float(design.error_bound_lsb), "observed_lsb": float(errors["max_abs_error_lsb"]),
        "settle": settle, "dc": dc_check(kernel, settle, constants(all_constants)),
        "zero_tail_lsb": zero_tail(kernel, settle),
        "design_figures": design.quantised_figures,
        "measured": response_check(kernel, design, FAMILIES[kind].float_reference, settle, reads.magnitude(design)),
        "estimated_cycles_m3": reads.cycles_m3(design),
        "states_reach_zero": reads.states_reach_zero(design),
    }
    return result


def verdicts(r: dict) -> list[str]:
    """What a grid row fails (empty: it meets everything the issue asks)."""
    s, m, q = r["spec"], r["measured"], r["design_figures"]
    problems = []
    if r["design_cpu_s"] > 20.0:
        problems.append(f"design took {r['design_cpu_s']:.1f} s CPU")
    if r["dc"]["max_abs_error_lsb"] != 0:
        problems.append(f"DC off by {r['dc']['max_abs_error_lsb']} LSB")
    if r["zero_tail_lsb"] != 0:
        problems.append(f"zero-input tail {r['zero_tail_lsb']} LSB")
    if q.passband_ripple_db > s.ripple + 1e-9 or q.stopband_attenuation_db < s.attenuation - 1e-9:
        problems.append("quantised response misses the spec")
    if m["worst_tone_gap"] > 1.0:
        problems.append(f"a tone of the C is {m['worst_tone_gap']:.2f} x its allowance off the float design")
    if r["observed_lsb"] > r["bound_lsb"]:
        problems.append(f"observed {r['observed_lsb']:.3f} LSB > bound {r['bound_lsb']:.3f} LSB")
    return problems


def row(r: dict) -> str:
    """One result's line of the grid table."""
    s, m, q = r["spec"], r["measured"], r["design_figures"]
    size = f"{s.size} -> {r['order']}" if s.size == "auto" else str(s.size)
    cycles = "-" if r["estimated_cycles_m3"] is None else f"{r['estimated_cycles_m3']:.0f}"
    problems = verdicts(r)
    return (f"| {s.kind} | {s.fs:g} | {s.passband:g} / {s.stopband:g} | {size} | {s.attenuation:g} | "
            f"{r['structure']} | {r['design_cpu_s']:.2f} | {r['bound_lsb']:.3f} / {r['observed_lsb']:.3f} | "
            f"{r['dc']['constants']}, {r['dc']['max_abs_error_lsb']} | {r['zero_tail_lsb']} | {r['settle']} | "
            f"{q.passband_ripple_db:.3f} / {m['ripple_db']:.3f} | {q.stopband_attenuation_db:.1f} / "
            f"{m['attenuation_db']:.1f} | {cycles} | {'yes' if not problems else '**' + '; '.join(problems) + '**'} |")


def table(results: list[dict]) -> list[str]:
    return [*grid_results.HEADER, *(row(r) for r in results)]


def record(r: dict, path: Path | None = None) -> Path:
    """Record a result's row in the results file the report reads (grid_results)."""
    entry = {"name": r["name"], "index": GRID.index(r["spec"]), "line": row(r), "ok": not verdicts(r),
             "constants": r["dc"]["constants"]}
    return grid_results.record(entry, len(GRID), path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ci", action="store_true", help="the CI subset only, CI_CONSTANTS constants each")
    ap.add_argument("--write", type=Path, help="also write the Markdown table into this file")
    args = ap.parse_args(argv)
    specs = [g for g in GRID if g.ci or not args.ci]
    results = []
    for i, g in enumerate(specs):
        r = run_spec(g, all_constants=not args.ci)
        results.append(r)
        record(r)
        print(f"[{i + 1}/{len(specs)}] {g.name}: {'ok' if not verdicts(r) else '; '.join(verdicts(r))}",
              file=sys.stderr, flush=True)
    lines = table(results)
    print("\n".join(lines))
    if args.write:
        from ..outputs import write_atomic

        write_atomic(args.write, "\n".join(lines) + "\n", announce=False)
    return 0 if all(not verdicts(r) for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
