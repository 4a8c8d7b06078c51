"""Measure the generated C against the float designs it approximates.

Every kernel's proven bound (manifest `error_bound_lsb`) claims, for *every* int16 input
sequence and a zero initial state,

    |y_C[n] - clip(y_float[n])| <= bound        (LSB of the Q15 output)

where y_float is the unquantised design (FIR taps_float, IIR sos_float) in float64
and clip saturates to the int16 range. `measure_errors` runs the compiled C (through
`bindings.api.Library`) on a fixed set of test signals and reports the observed
errors next to that bound; the "worst_case" signals are built from the design so
that the coefficient-quantisation term of the bound is realised (FIR: exactly, at the
last sample of every period; IIR: up to the truncation of the impulse response).
"""
from __future__ import annotations

import numpy as np
from scipy import signal

INT16_MIN = -32768
INT16_MAX = 32767

RANDOM_SAMPLES = 20000
IMPULSE_SAMPLES = 512
STEP_SAMPLES = 512
CHIRP_SAMPLES = 4000
CHIRP_AMPLITUDE = 32000
# Square waves: (period in samples, samples at that period), concatenated.
SQUARE_PERIODS = ((2, 256), (4, 256), (10, 400), (40, 800), (128, 1024))
# FIR worst case: the 20-tap extreme pattern repeated, so the sup is realised once a period.
FIR_WORST_CASE_PERIODS = 8
# IIR worst case: length of the impulse-response difference whose signs are used.
IIR_WORST_CASE_SAMPLES = 400
# FIR: how far (LSB) one sample of the worst-case pattern may be moved toward zero to
# line the output rounding up with the coefficient error (see fir_worst_case_aligned).
ALIGN_SEARCH_LSB = 4096

SIGNAL_NAMES = (
    "random_full_scale",
    "impulse_max",
    "impulse_min",
    "step_max",
    "step_min",
    "chirp",
    "square_full_scale",
    "worst_case",
)


# --- the quantised filters' impulse-response error ------------------------------------

def fir_impulse_difference(fir, n: int) -> np.ndarray:
    """h_quantised - h_float of a FIR (first n taps; per unit input, not LSB)."""
    h = np.asarray(fir.taps_float, float)
    h_q = np.asarray(fir.taps_int, float) / (1 << fir.coef_frac_bits)
    return (h_q - h)[:n]


def iir_impulse_difference(iir, n: int) -> np.ndarray:
    """h_quantised - h_float of an IIR cascade (first n samples)."""
    impulse = np.zeros(n)
    impulse[0] = 1.0
    return (signal.sosfilt(iir.quantised_sos(), impulse)
            - signal.sosfilt(np.asarray(iir.sos_float, float), impulse))


# --- test signals -------------------------------------------------------------------

def _full_scale_signs(positive) -> np.ndarray:
    return np.where(positive, INT16_MAX, INT16_MIN).astype(np.int16)


def _extreme_signs(weights) -> np.ndarray:
    """The int16 vector x maximising |sum_k w_k x_k|: x_k = +-full scale by the sign of
    w_k, the overall sign chosen so that the asymmetric range (-32768 vs 32767) helps."""
    w = np.asarray(weights, float)
    plus = _full_scale_signs(w > 0)      # sum = sum |w_k| * (32767 or 32768)
    minus = _full_scale_signs(w < 0)     # sum = -(the same with the two scales swapped)
    if abs(np.dot(w, minus.astype(float))) > abs(np.dot(w, plus.astype(float))):
        return minus
    return plus


def fir_worst_case(fir) -> np.ndarray:
    """The design's worst window (x[n-k] reaching the coefficient term of the bound, the
    output's saturation counted: design/fir_bound.py) time-reversed, so the final sample
    of each period sees x[n-k] as there, repeated; from the first period's last sample on,
    every period realises it."""
    pattern = np.asarray(fir.worst_window, np.int64)[::-1].astype(np.int16)
    return np.tile(pattern, FIR_WORST_CASE_PERIODS)


def fir_worst_case_aligned(fir) -> np.ndarray:
    """The worst case above, plus the output rounding: one sample of the last period is
    moved toward zero by m LSB (m <= ALIGN_SEARCH_LSB), the (sample, m) chosen so that
    |round(acc / 2^15) - y_float| is largest (same sign as the coefficient term). That costs at most m * |delta_k| of the
    coefficient term but lines the rounding error up with it, so the last output comes
    within a few thousandths of an LSB of the whole bound."""
    x = fir_worst_case(fir).astype(np.int64)
    taps = fir.taps
    h = np.asarray(fir.taps_float, float)
    h_int = np.asarray(fir.taps_int, np.int64)
    window = x[-taps:][::-1]                      # window[k] = x[n-k] at the last sample
    acc0 = int(np.dot(h_int, window))
    y0 = float(np.dot(h, window.astype(float)))
    steps = np.arange(0, ALIGN_SEARCH_LSB + 1, dtype=np.int64)
    direction = -np.sign(window)                  # toward zero
    acc = acc0 + np.outer(h_int * direction, steps)                 # [k, m]
    y = y0 + np.outer(h * direction, steps.astype(float))
    rounded = (acc + (1 << (fir.output_shift - 1))) >> fir.output_shift
    clipped_y = np.clip(y, INT16_MIN, INT16_MAX)
    err = np.clip(rounded, INT16_MIN, INT16_MAX) - clipped_y
    # Grow the error in the direction the base pattern already pushes it.
    sign = 1.0 if float(np.dot(np.asarray(fir.taps_int) / (1 << fir.coef_frac_bits) - h, window)) >= 0 else -1.0
    k, m = np.unravel_index(int(np.argmax(sign * err)), err.shape)
    out = x.copy()
    out[len(x) - 1 - k] += direction[k] * m
    return out.astype(np.int16)


def iir_worst_case(iir) -> np.ndarray:
    """Full-scale signs of the reversed impulse-response difference (float minus
    quantised, IIR_WORST_CASE_SAMPLES samples; overall sign as for the FIR): the last
    output then realises sum_k |h_float[k] - h_q[k]| * full scale, the coefficient term
    of the bound, up to the 32767/32768 asymmetry (the dropped tail is far below 1e-9
    LSB for any stable design of this kind)."""
    diff = -iir_impulse_difference(iir, IIR_WORST_CASE_SAMPLES)
    return _extreme_signs(diff[::-1])


def square_full_scale() -> np.ndarray:
    parts = []
    for period, count in SQUARE_PERIODS:
        n = np.arange(count)
        parts.append(_full_scale_signs((n % period) < period // 2))
    return np.concatenate(parts)


def chirp(sample_rate_hz: float) -> np.ndarray:
    t = np.arange(CHIRP_SAMPLES) / sample_rate_hz
    sweep = signal.chirp(t, f0=0.0, t1=t[-1], f1=sample_rate_hz / 2.0, method="linear")
    return np.round(CHIRP_AMPLITUDE * sweep).astype(np.int16)


def fir_worst_cases(fir) -> dict[str, np.ndarray]:
    return {"worst_case": fir_worst_case(fir), "worst_case_rounding_aligned": fir_worst_case_aligned(fir)}


def iir_worst_cases(iir) -> dict[str, np.ndarray]:
    return {"worst_case": iir_worst_case(iir)}


def standard_signals(sample_rate_hz: float, seed: int = 0) -> dict[str, np.ndarray]:
    """The named int16 test signals every filter runs (deterministic for a given seed)."""
    rng = np.random.default_rng(seed)
    impulse = np.zeros(IMPULSE_SAMPLES, np.int16)
    signals = {
        "random_full_scale": rng.integers(INT16_MIN, INT16_MAX + 1, RANDOM_SAMPLES, dtype=np.int16),
        "impulse_max": impulse.copy(),
        "impulse_min": impulse.copy(),
        "step_max": np.full(STEP_SAMPLES, INT16_MAX, np.int16),
        "step_min": np.full(STEP_SAMPLES, INT16_MIN, np.int16),
        "chirp": chirp(sample_rate_hz),
        "square_full_scale": square_full_scale(),
    }
    signals["impulse_max"][0] = INT16_MAX
    signals["impulse_min"][0] = INT16_MIN
    return signals


def make_signals(family, kernel_design, sample_rate_hz: float, seed: int = 0) -> dict[str, np.ndarray]:
    """The test signals plus the family's worst cases for this design."""
    return {**standard_signals(sample_rate_hz, seed), **family.worst_cases(kernel_design)}


# --- running the C ------------------------------------------------------------------

def c_errors(kernel_design, kernel, float_reference, x) -> np.ndarray:
    """C output (from the reset state) minus clip(float reference), float64 LSB."""
    kernel.reset()
    y_c = kernel.process(x).astype(np.float64)
    return y_c - float_reference(kernel_design, x)


def error_stats(err) -> dict:
    err = np.asarray(err, float)
    return {
        "max_abs_error_lsb": float(np.max(np.abs(err))) if err.size else 0.0,
        "rms_error_lsb": float(np.sqrt(np.mean(err**2))) if err.size else 0.0,
        "samples": int(err.size),
    }


def measured_families(designs, families) -> list:
    """The families of `families` (registry records) this library design has and that
    state a worst-case error against a float reference."""
    return [f for f in families
            if f.float_reference is not None and f.worst_cases is not None and designs.get(f.name) is not None]


def measure_errors(designs, library, families, seed: int = 0) -> dict:
    """{kernel: {signal: {"max_abs_error_lsb", "rms_error_lsb", "samples"}, ...,
    "max_abs_error_lsb": overall max, "bound_lsb": design bound}} for every measured
    family (see measured_families), the C run through `library` (a bindings.api.Library)
    and reset before each signal."""
    fs = designs.spec.sample_rate_hz
    result = {}
    for family in measured_families(designs, families):
        kernel_design, kernel = designs[family.name], library[family.name]
        entry = {}
        for name, x in make_signals(family, kernel_design, fs, seed).items():
            entry[name] = error_stats(c_errors(kernel_design, kernel, family.float_reference, x))
        kernel.reset()
        entry["max_abs_error_lsb"] = max(v["max_abs_error_lsb"] for v in entry.values())
        entry["bound_lsb"] = float(kernel_design.error_bound_lsb)
        result[family.name] = entry
    return result
