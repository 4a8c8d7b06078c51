"""The report section of the disturbance detector: detection rate and delay on simulated
disturbances (a dipole approaching, a steel plate) and false alarms on the real
recordings, all through the compiled compass step (compassgen/verify/disturbance.py)."""
from __future__ import annotations

import math

import numpy as np

from ..verify.disturbance import WINDOW_S, recordings, simulate
from .context import ReportContext, table
from .plotting import pyplot

REPORT_TRIALS = 500
_CACHE: dict = {}


def lower_bound(successes: int, n: int, confidence: float = 0.95) -> float:
    """One-sided Clopper-Pearson lower confidence bound of a rate."""
    if n == 0:
        return float("nan")
    if successes == n:
        return (1.0 - confidence) ** (1.0 / n)
    from scipy.stats import beta

    return float(beta.ppf(1.0 - confidence, successes, n - successes + 1))


def disturbance_figures(ctx: ReportContext, trials: int = REPORT_TRIALS) -> dict:
    """Simulations and recordings for this library (computed once per process)."""
    key = (str(ctx.library.directory), trials)
    if key not in _CACHE:
        _CACHE[key] = {"simulated": simulate(ctx.library, trials=trials), "recordings": recordings(ctx.library,
                                                                                                    ctx.designs)}
    return _CACHE[key]


def simulation_rows(simulated: dict) -> list[list]:
    rows = []
    for kind, r in simulated.items():
        d = r["delay_s"]
        rows.append([kind, r["trials"], r["cases"], r["detected_within_window"],
                     f"{100 * r['rate']:.2f} %", f"{100 * lower_bound(r['detected_within_window'], r['cases']):.2f} %",
                     f"{d['median']:.3f} / {d['p99']:.3f} / {d['max']:.3f}", r["false_alarms_before_start"]])
    return rows


def recording_rows(results: list[dict]) -> list[list]:
    rows = []
    for r in results:
        disturbed = r["settled_clean_disturbed_fraction"]
        rows.append([f"`{r['file']}`", f"{r['seconds']:.0f} s", r["calibration"]["verdict"],
                     f"{100 * r['clean_fraction']:.0f} %", r["alarms"], r["false_alarms"],
                     f"{r['false_alarms_per_hour']:.1f}",
                     "-" if math.isnan(disturbed) else f"{100 * disturbed:.1f} %"])
    return rows


def disturbance_section(ctx: ReportContext, name: str, design) -> str:
    lines = ["## Magnetic disturbance detection", ""]
    if ctx.library is None or "compass" not in ctx.library.kernels:
        return "\n".join(lines + ["No built library with the compass step: the figures need the compiled C."])
    figures = disturbance_figures(ctx)
    lines += [f"Through the compiled `{ctx.designs.prefix}_compass_step` (compassgen/verify/disturbance.py "
              "describes the simulation and the recordings). A case is a simulated disturbance that moves |B| by "
              ">= 5 % or the inclination by >= 3 deg; detected = DISTURBED within "
              f"{WINDOW_S} s of that onset at {ctx.designs.spec.sample_rate_hz:g} Hz. The lower bound is the "
              "one-sided 95 % Clopper-Pearson bound of the rate.", ""]
    lines += table(["disturbance", "trials", "cases", "detected", "rate", "rate, 95 % lower bound",
                    "delay s (median / p99 / max)", "false alarms before it"], simulation_rows(figures["simulated"]))
    lines += ["", "Real recordings after their calibration (hard-iron sphere fit, radius 8192; the reference "
              "inclination and |a| learned over the recording). Clean = the 1-s median of |B| and inclination within "
              "5 % and 3 deg of the reference; false alarm = a DISTURBED onset with only clean samples within 1 s; "
              "the last column is the share of clean time (after the release time) reported DISTURBED.", ""]
    lines += table(["recording", "length", "calibration verdict", "clean", "alarms", "false alarms",
                    "false alarms / h (clean)", "clean time DISTURBED"], recording_rows(figures["recordings"]))
    return "\n".join(lines + [""])

