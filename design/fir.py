"""Kaiser-window FIR low-pass in Q15 with a 32-bit accumulator, proven and bounded.

Arithmetic the C performs (and `fir_oracle` models bit-exactly):
    acc = sum_k h_int[k] * x[n-k]            (int32; folded: h_int[k] * (x[n-k] + x[n-N+1+k]))
    y   = sat16(round_shift(acc, 15))        (round to nearest, ties toward +inf)

Scaling: coefficients are Q15 (|h| < 1 for any DC-normalised low-pass of useful length),
the accumulator is 32-bit because sum|h_int| * 32768 + 2**14 < 2**31 is checked here
(the L1 bound: the largest |acc| any int16 input can produce). The output saturates,
since a low-pass with ripple has L1 norm > 1 and a worst-case input exceeds full scale.

Exact DC: the Q15 taps sum to exactly 2^15 (rounding leaves them up to N/2 off; the
deficit goes to the taps, in symmetric pairs, whose rounding it changes least), so a
constant input x gives acc = 2^15 x and y = x exactly once the delay line holds it: N - 1
samples after the constant starts, from any state, every int16 x.

Tap count: given, or "auto" with fir.min_stopband_attenuation_db: Kaiser's estimate
(scipy kaiserord), then verified on the quantised filter and grown until it meets the
target, and shrunk while a shorter one still does. A given count that cannot meet a stated
target is an error naming the fewest that do.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy import signal

from ..progress import Progress
from . import fixedpoint as fx
from .fir_bound import coefficient_term
from .response import ResponseFigures, figures, frequency_grid, magnitude_fir
from .spec import FIR_TAPS_MAX, FIR_TAPS_MIN, FirSpec, SpecError

COEF_FRAC_BITS = 15
OUTPUT_SHIFT = 15
ACC_BITS = 32
BETA_MAX = 14.0
DC_SUM = 1 << COEF_FRAC_BITS
# The scan's ripple limit is tightened by these fractions when quantisation pushes the
# quantised filter's ripple over the spec's limit.
RIPPLE_MARGINS = (0.0, 0.01, 0.03, 0.1)


@dataclass(frozen=True)
class FirDesign:
    sample_rate_hz: float
    spec: FirSpec
    cutoff_hz: float
    beta: float
    choice: str                      # how cutoff and beta were chosen, for the report
    taps_float: tuple[float, ...]    # unquantised design (firwin, DC gain 1)
    taps_int: tuple[int, ...]        # Q15
    coef_frac_bits: int
    output_shift: int
    acc_bits: int
    acc_max_abs: int                 # proven sup |acc| incl. rounding constant
    overflow_margin_bits: float      # log2((2**31 - 1) / acc_max_abs)
    symmetric: bool                  # linear phase: C folds the taps
    taps_choice: str                 # given, or how "auto" found the count
    dc_settling_samples: int         # y == x exactly from this sample of a constant on
    error_bound_lsb: float           # sup |C - clip(float design)| over all int16 inputs
    coefficient_error_lsb: float     # part of the bound due to Q15 coefficients
    worst_window: tuple[int, ...]    # x[n-k] reaching the coefficient term (within max|h_q - h|)
    rounding_error_lsb: float        # part due to the output rounding
    float_figures: ResponseFigures
    quantised_figures: ResponseFigures

    @property
    def taps(self) -> int:
        return len(self.taps_int)

    @property
    def group_delay_samples(self) -> float:
        return (self.taps - 1) / 2.0

    def state_words(self) -> int:
        """int16 words of the delay line: a mirrored circular buffer of 2N samples."""
        return 2 * self.taps


def design_fir(spec: FirSpec, sample_rate_hz: float) -> FirDesign:
    target = spec.min_stopband_attenuation_db
    if spec.taps is None:
        return _auto_taps(spec, sample_rate_hz)
    design = _design(spec, sample_rate_hz, spec.taps, "given")
    if target is not None and not _meets(design, spec):
        width = (spec.stopband_edge_hz - spec.passband_edge_hz) / (sample_rate_hz / 2.0)
        fewest = _fewest(spec, sample_rate_hz, spec.taps + 1, int(signal.kaiserord(target, width)[0]))
        hint = (f"the fewest that do: {fewest.taps} (or taps = \"auto\")" if fewest is not None
                else f"no count up to {FIR_TAPS_MAX} does: widen the transition band or lower the target")
        raise SpecError("fir.taps", f"{spec.taps} taps reach {_figures_text(design)} with Q15 taps, short of "
                                    f"min_stopband_attenuation_db = {target} dB / {spec.max_passband_ripple_db} "
                                    f"dB ripple; {hint}")
    return design


def _design(spec: FirSpec, sample_rate_hz: float, taps: int, taps_choice: str) -> FirDesign:
    edges = (spec.passband_edge_hz, spec.stopband_edge_hz)
    grid = _Grid(taps, sample_rate_hz, *edges, spec.max_passband_ripple_db)
    for margin in RIPPLE_MARGINS:
        cutoff, beta, choice = _choose_cutoff_and_beta(spec, sample_rate_hz, taps, grid, margin)
        taps_float = signal.firwin(taps, cutoff, window=("kaiser", beta), fs=sample_rate_hz)
        taps_int = exact_dc_taps(taps_float, grid)
        quantised = np.asarray(taps_int, float) / (1 << COEF_FRAC_BITS)
        quantised_figures = figures(magnitude_fir(quantised, sample_rate_hz), sample_rate_hz, *edges)
        if quantised_figures.passband_ripple_db <= spec.max_passband_ripple_db:
            break
    if margin:
        choice += f" (ripple limit tightened by {100 * margin:g} % so that the Q15 taps keep it)"
    if max(abs(t) for t in taps_int) > fx.INT16_MAX:
        raise SpecError("fir.taps", "a coefficient does not fit Q15 (|h| >= 1)")

    # Overflow proof: every partial sum is bounded by sum |h_int| * 32768; the folded
    # pre-add (x_a + x_b) * h doubles neither side of that bound.
    acc_max = _acc_max(taps_int)
    if acc_max > fx.INT32_MAX:
        most = _most_taps(spec, sample_rate_hz, taps) if taps_choice == "given" else None
        hint = f"{most} taps fit it" if most is not None else "no count below fits it"
        raise SpecError("fir.taps", f"{taps} taps: sum |h| * 2^30 = {acc_max} overflows a 32-bit accumulator; "
                                    f"{hint} (no 64-bit FIR accumulator is generated)")

    # Error against the float design with unquantised taps, for any int16 input:
    # |sat(round(A)) - clip(y_float)| <= 0.5 + the coefficient term, which counts the
    # output's saturation (design/fir_bound.py; the plain sup |sum (h_q - h) x| is larger).
    coefficient_error, worst_window = coefficient_term(taps_float, quantised)
    rounding_error = 0.5
    return FirDesign(
        sample_rate_hz=sample_rate_hz,
        spec=spec,
        cutoff_hz=float(cutoff),
        beta=float(beta),
        choice=choice,
        taps_float=tuple(float(t) for t in taps_float),
        taps_int=taps_int,
        coef_frac_bits=COEF_FRAC_BITS,
        output_shift=OUTPUT_SHIFT,
        acc_bits=ACC_BITS,
        acc_max_abs=acc_max,
        overflow_margin_bits=float(np.log2(fx.INT32_MAX / acc_max)),
        symmetric=taps_int == taps_int[::-1],
        taps_choice=taps_choice,
        dc_settling_samples=taps - 1,
        error_bound_lsb=coefficient_error + rounding_error,
        coefficient_error_lsb=coefficient_error,
        worst_window=worst_window,
        rounding_error_lsb=rounding_error,
        float_figures=figures(magnitude_fir(taps_float, sample_rate_hz), sample_rate_hz, *edges),
        quantised_figures=quantised_figures,
    )


def exact_dc_taps(taps_float, grid: "_Grid | None" = None) -> tuple[int, ...]:
    """Q15 taps summing to exactly 2^15, symmetric when taps_float is: rounded to nearest,
    then the deficit moved one LSB at a time (one symmetric pair at a time, the centre tap
    alone) to the taps where it costs least. Without a grid that is the smallest added
    error; with one, the smallest added error among the changes that keep the ripple within
    its limit and the stopband attenuation at least what plain rounding gave, or, when no
    change does, the largest attenuation."""
    h = np.asarray(taps_float, float) * DC_SUM
    ints = np.asarray(fx.quantize(taps_float, COEF_FRAC_BITS), dtype=np.int64)
    n = len(ints)
    symmetric = bool(np.allclose(h, h[::-1], rtol=0, atol=1e-12)) and tuple(ints) == tuple(ints[::-1])
    groups = ([[k, n - 1 - k] for k in range(n // 2)] + ([[n // 2]] if n % 2 else [])) if symmetric \
        else [[k] for k in range(n)]
    deficit = DC_SUM - int(ints.sum())
    amplitude = np.asarray(ints, float) @ grid.table if grid is not None else None
    floor = grid.figures(amplitude)[1] if grid is not None else None
    while deficit != 0:
        step = 1 if deficit > 0 else -1
        best = None
        for group in groups:
            if len(group) > abs(deficit):
                continue
            cost = sum(abs(h[k] - (ints[k] + step)) - abs(h[k] - ints[k]) for k in group)
            score = (cost,)
            if grid is not None:
                trial = amplitude + step * grid.columns(group)
                ripple, attenuation = grid.figures(trial)
                kept = attenuation >= floor
                score = (ripple > grid.ripple_limit, not kept, cost if kept else -attenuation)
            if best is None or score < best[0]:
                best = (score, group)
        if best is None:
            raise ValueError("no symmetric adjustment reaches the DC sum")
        for k in best[1]:
            ints[k] += step
        if grid is not None:
            amplitude = amplitude + step * grid.columns(best[1])
        deficit -= step * len(best[1])
    return tuple(int(v) for v in ints)


class _Grid:
    """The response figures' grid (response.frequency_grid) restricted to the passband and
    the stopband, as the real amplitude of symmetric taps, A(f) = sum_k h_k
    cos(2 pi f (k - (N-1)/2) / fs) (|A| is the magnitude). Short filters use a cosine table
    of the half the symmetry needs (einsum: no BLAS threads, which a shared machine makes
    slow); long ones a batched real FFT, whose 2 * 8191-point bins are exactly the grid.
    Every figure the scan and the DC adjustment compare is read here."""

    FFT_FROM_TAPS = 160

    def __init__(self, taps: int, fs: float, fp: float, fst: float, ripple_limit: float):
        f = frequency_grid(fs)
        self.taps = taps
        self.passband = f <= fp
        self.keep = self.passband | (f >= fst)
        self.pass_of_kept = self.passband[self.keep]
        self.fft_size = 2 * (len(f) - 1)
        offsets = np.arange(taps) - (taps - 1) / 2.0
        self.table = np.cos(2.0 * np.pi * np.outer(offsets, f[self.keep]) / fs)   # taps x kept points
        self.ripple_limit = ripple_limit

    def amplitude(self, taps):
        """|A| on the kept points of one row of taps or of rows (symmetric taps)."""
        h = np.asarray(taps, float)
        if self.taps >= self.FFT_FROM_TAPS:
            return np.abs(np.fft.rfft(h, self.fft_size, axis=-1))[..., self.keep]
        half = self.taps // 2
        folded = h[..., :half] + h[..., ::-1][..., :half]
        if self.taps % 2:
            folded = np.concatenate([folded, h[..., half:half + 1]], axis=-1)
        return np.abs(np.einsum("...k,kf->...f", folded, self.table[: folded.shape[-1]]))

    def columns(self, group):
        """The amplitude of one LSB in each tap of the group (signed: for updates)."""
        return self.table[group].sum(axis=0)

    def figures(self, amplitude) -> tuple[float, float]:
        """(ripple, attenuation) in dB of amplitude rows (signed or magnitudes)."""
        mag = np.abs(amplitude)
        passband = mag[..., self.pass_of_kept]
        stopband = mag[..., ~self.pass_of_kept]
        ripple = 20.0 * np.log10(passband.max(axis=-1) / passband.min(axis=-1))
        attenuation = -20.0 * np.log10(np.maximum(stopband.max(axis=-1) / mag[..., 0], 1e-300))
        return ripple, attenuation


def _acc_max(taps_int) -> int:
    return sum(abs(t) for t in taps_int) * fx.FULL_SCALE + (1 << (OUTPUT_SHIFT - 1))


def _most_taps(spec: FirSpec, fs: float, taps: int) -> int | None:
    """A count below `taps` that designs (same spec, cutoff and beta chosen again) with the
    accumulator inside int32: a binary search for the boundary (sum |h| grows with the
    count, though not strictly, so the result is checked, not assumed). None: none found."""
    def fits(n: int) -> bool:
        try:
            _design(spec, fs, n, "")
        except SpecError:
            return False
        return True

    lo, hi = FIR_TAPS_MIN, taps - 1
    steps = int(np.ceil(np.log2(max(2, hi - lo + 1)))) + 1
    with Progress("fir: largest count that fits int32", total=steps) as progress:
        while lo < hi:
            progress.update(progress.done + 1, detail=f"{lo}..{hi} taps")
            mid = (lo + hi + 1) // 2
            lo, hi = (mid, hi) if fits(mid) else (lo, mid - 1)
        return lo if fits(lo) else None


def _meets(design: FirDesign, spec: FirSpec) -> bool:
    q = design.quantised_figures
    return (q.passband_ripple_db <= spec.max_passband_ripple_db
            and (spec.min_stopband_attenuation_db is None
                 or q.stopband_attenuation_db >= spec.min_stopband_attenuation_db))


def _figures_text(design: FirDesign) -> str:
    q = design.quantised_figures
    return f"{q.stopband_attenuation_db:.1f} dB attenuation and {q.passband_ripple_db:.2f} dB ripple"


def _try(spec: FirSpec, fs: float, taps: int) -> FirDesign | None:
    """The design at `taps`, or None when it is not possible or misses the target."""
    try:
        design = _design(spec, fs, taps, "")
    except SpecError:
        return None
    return design if _meets(design, spec) else None


def _fewest(spec: FirSpec, fs: float, lo: int, guess: int) -> FirDesign | None:
    """The fewest taps >= lo whose quantised design meets the target: for odd and even
    counts apart (the attenuation grows with the count within a parity; a centre tap makes
    the parities differ), an exponential search up from the guess (clamped to the largest
    count of the parity, so an unreachable target costs one design per parity and stride)
    and a binary search down, then the smaller of the two."""
    found = []
    with Progress("fir: tap count") as progress:
        for parity in (0, 1):
            bottom = lo if lo % 2 == parity else lo + 1
            top = FIR_TAPS_MAX if FIR_TAPS_MAX % 2 == parity else FIR_TAPS_MAX - 1
            if bottom > top:
                continue
            n = min(top, max(bottom, guess if guess % 2 == parity else guess + 1))
            passing, failing, step = None, bottom - 2, 2
            while passing is None:
                progress.update(len(found), 2, f"{n} taps")
                passing = _try(spec, fs, n)
                if passing is None:
                    if n == top:
                        break
                    failing, n, step = n, min(top, n + step), step * 2
            if passing is None:
                continue
            lo_n, hi_n = max(bottom, failing + 2), passing.taps
            while lo_n < hi_n:          # passing at hi_n, failing below lo_n
                mid = lo_n + ((hi_n - lo_n) // 4) * 2
                design = _try(spec, fs, mid)
                if design is None:
                    lo_n = mid + 2
                else:
                    passing, hi_n = design, mid
            found.append(passing)
    return min(found, key=lambda d: d.taps) if found else None


def _auto_taps(spec: FirSpec, fs: float) -> FirDesign:
    """Kaiser's estimate for the target, then verified on the quantised filter (_fewest)."""
    target = spec.min_stopband_attenuation_db
    width = (spec.stopband_edge_hz - spec.passband_edge_hz) / (fs / 2.0)
    estimate = int(min(FIR_TAPS_MAX, max(FIR_TAPS_MIN, signal.kaiserord(target, width)[0])))
    design = _fewest(spec, fs, FIR_TAPS_MIN, estimate)
    if design is None:
        raise SpecError("fir.min_stopband_attenuation_db",
                        f"{target} dB with {spec.max_passband_ripple_db} dB ripple needs more than "
                        f"{FIR_TAPS_MAX} Q15 taps between {spec.passband_edge_hz} and {spec.stopband_edge_hz} Hz "
                        f"(Kaiser's estimate: {estimate}); widen the transition band or lower the target")
    choice = (f"auto: the fewest taps meeting {target} dB (quantised) within {spec.max_passband_ripple_db} dB "
              f"ripple; Kaiser's estimate was {estimate}")
    return replace(design, taps_choice=choice)


def fir_oracle(design: FirDesign, x) -> np.ndarray:
    """Bit-exact integer model of the generated C, from a zero initial state."""
    x = np.asarray(x, dtype=np.int64)
    if not len(x):
        return np.zeros(0, dtype=np.int16)
    acc = np.convolve(x, np.asarray(design.taps_int, dtype=np.int64))[: len(x)]
    return fx.saturate16(fx.round_shift(acc, design.output_shift)).astype(np.int16)



def fir_float_reference(design: FirDesign, x) -> np.ndarray:
    """The unquantised design in float64, clipped to int16 like the saturating output:
    what the error bound is stated against."""
    y = signal.lfilter(np.asarray(design.taps_float, float), [1.0], np.asarray(x, dtype=np.float64))
    return np.clip(y, fx.INT16_MIN, fx.INT16_MAX)


# --- choosing cutoff and beta ----------------------------------------------------------

def _choose_cutoff_and_beta(spec: FirSpec, fs: float, taps: int, grid: _Grid,
                            margin: float = 0.0) -> tuple[float, float, str]:
    """Maximise the minimum stopband attenuation subject to the passband ripple limit
    (tightened by `margin`, a fraction), over whichever of cutoff and beta the spec leaves
    "auto": a coarse grid, then a finer grid around the best point. Deterministic, no
    optimiser tolerances."""
    fp, fst = spec.passband_edge_hz, spec.stopband_edge_hz
    limit = spec.max_passband_ripple_db * (1.0 - margin)
    cut_lo, cut_hi = (fp, fst) if spec.cutoff_hz is None else (spec.cutoff_hz, spec.cutoff_hz)
    beta_lo, beta_hi = (0.0, BETA_MAX) if spec.beta is None else (spec.beta, spec.beta)
    best = None
    for refine in range(3):
        cutoffs = np.unique(np.linspace(cut_lo, cut_hi, 41))
        betas = np.unique(np.linspace(beta_lo, beta_hi, 57))
        windows = np.stack([signal.windows.kaiser(taps, b) for b in betas])
        for fc in cutoffs:
            if not fp <= fc <= fst or fc <= 0.0 or fc >= fs / 2:
                continue
            ripple, attenuation = _scan_betas(taps, fc, windows, fs, grid)
            ok = ripple <= limit
            if np.any(ok):
                i = int(np.argmax(np.where(ok, attenuation, -np.inf)))
                if best is None or attenuation[i] > best[0]:
                    best = (float(attenuation[i]), float(fc), float(betas[i]))
        if best is None:
            break
        # Zoom in around the best point by a factor of ~10 each round.
        span_c = (cut_hi - cut_lo) / 40.0
        span_b = (beta_hi - beta_lo) / 56.0
        if spec.cutoff_hz is None:
            cut_lo, cut_hi = max(fp, best[1] - 2 * span_c), min(fst, best[1] + 2 * span_c)
        if spec.beta is None:
            beta_lo, beta_hi = max(0.0, best[2] - 2 * span_b), min(BETA_MAX, best[2] + 2 * span_b)
    if best is None:
        raise SpecError(
            "fir.max_passband_ripple_db",
            f"no Kaiser design with {taps} taps keeps the ripple within "
            f"{spec.max_passband_ripple_db} dB; allow more ripple, more taps or a different cutoff/beta",
        )
    what = []
    what.append("cutoff scanned" if spec.cutoff_hz is None else "cutoff given")
    what.append("beta scanned" if spec.beta is None else "beta given")
    return best[1], best[2], ", ".join(what) + " to maximise stopband attenuation within the ripple limit"


def _scan_betas(taps: int, fc: float, windows, fs: float, grid: _Grid):
    """Ripple and attenuation (dB) of firwin(taps, fc, kaiser(beta)) for many betas (the
    rows of `windows`), on the grid the reported figures use."""
    n = np.arange(taps) - (taps - 1) / 2.0
    ideal = 2.0 * fc / fs * np.sinc(2.0 * fc / fs * n)
    h = ideal * windows
    h /= h.sum(axis=1, keepdims=True)          # firwin's scale: unit gain at DC
    return grid.figures(grid.amplitude(h))
