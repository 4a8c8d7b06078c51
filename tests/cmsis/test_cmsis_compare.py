"""Our generated C against CMSIS-DSP 1.10.3 (the ``cmsisdsp`` wheel) on the same design.

FIR: both get the very same Q15 taps (``d.fir.taps_int``).  With acc the exact integer
sum_k h[k] x[n-k] (int64 here; CMSIS's q63 accumulator; our int32, which the L1 bound of
the manifest proves cannot overflow):

    ours  = sat16(floor((acc + 2^14) / 2^15))      round to nearest, ties toward +inf
    CMSIS = sat16(floor(acc / 2^15))               truncation (arithmetic shift)

so ours - CMSIS = 1 exactly where acc mod 2^15 >= 2^14 and floor(acc / 2^15) is inside
[-32768, 32766], and 0 everywhere else (in particular where saturation clips both).
These are asserted bit for bit, not with tolerances.

IIR: CMSIS's ``arm_biquad_cascade_df1_q15`` gets the sections a CMSIS user would build
from the float design ``d.iir.sos_float`` (see ``cmsis_iir_sections``).  Different
structure and scaling, so no bit relation: both are measured against the float design.
Our error must stay within the manifest's proven bound; CMSIS's numbers are printed as
facts (``python -m tests.cmsis.test_cmsis_compare`` prints the Markdown tables of
docs/cmsis-comparison.md), never used as tuned thresholds.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import signal

from tests.helpers.cmsis_reference import cmsis_biquad_df1_q15, cmsis_fir_q15, model_biquad_df1_q15

INT16_MIN, INT16_MAX = -32768, 32767
ROUND_HALF = 1 << 14          # our rounding constant for the Q30 -> Q15 shift
POST_SHIFT = 1                # CMSIS biquad: coefficients in Q14
SEED = 20240611


# ---------------------------------------------------------------------------
# Slow objects, built once (module scope for pytest, cached for __main__)
# ---------------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def _objects():
    from compassgen.paths import DEFAULT_LIBRARY_DIR
    from compassgen.pipeline import design_library, load_library
    from compassgen.design.spec import load_spec

    return design_library(load_spec()), load_library(DEFAULT_LIBRARY_DIR)


@pytest.fixture(scope="module")
def design():
    return _objects()[0]


@pytest.fixture(scope="module")
def lib():
    return _objects()[1]


def _run(kernel, x) -> np.ndarray:
    """Our C from a zero state (reset first, since the state carries over)."""
    kernel.reset()
    return kernel.process(np.asarray(x, dtype=np.int16)).astype(np.int64)


# ---------------------------------------------------------------------------
# Signals
# ---------------------------------------------------------------------------

def extreme_pattern(h, sign: int) -> np.ndarray:
    """The N samples x[n-N+1..n] that make acc[n] = sum_k h[k] x[n-k] as large as any
    int16 input can (sign = +1) or as negative (sign = -1): x[n-k] is the int16 extreme
    with the sign of sign * h[k]."""
    s = sign * np.sign(np.asarray(h, dtype=np.int64))
    return np.where(s > 0, INT16_MAX, INT16_MIN)[::-1]


def fir_signals(h) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(SEED)
    n = 1 << 16
    impulse = np.zeros(300, dtype=np.int64)
    impulse[[10, 100, 200]] = [32767, -32768, 1]
    step = np.r_[np.zeros(50), np.full(150, 32767), np.full(150, -32768), np.zeros(50)].astype(np.int64)
    worst = np.concatenate([extreme_pattern(h, sg) for sg in (-1, 1, -1, -1, 1, 1)])
    t = np.arange(4000) / 200.0
    chirp = np.round(32767 * signal.chirp(t, f0=0.0, t1=t[-1], f1=100.0)).astype(np.int64)
    return {
        "random int16": rng.integers(INT16_MIN, INT16_MAX + 1, n),
        # Only the extremes, zero mean (so the taps' DC-gain error 2/32768 adds no bias).
        "full scale ±32767/−32768": rng.choice([INT16_MIN, -32767, INT16_MAX], n, p=[0.25, 0.25, 0.5]),
        "L1 worst case": np.tile(worst, 20),
        "impulse": impulse,
        "step ±full scale": step,
        "chirp 0–100 Hz, 32767": chirp,
    }


def iir_signals() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(SEED + 1)
    n = 20000
    t = np.arange(n) / 200.0   # fs = 200 Hz
    compass = 20000 * np.sin(2 * np.pi * 0.5 * t) + rng.normal(0.0, 500.0, n)
    period = 10                # 20 Hz: fundamental in the passband, 3rd harmonic near the edge
    return {
        "random full scale": rng.integers(INT16_MIN, INT16_MAX + 1, n),
        "compass-like (0.5 Hz, 20000 + noise)": np.clip(np.round(compass), INT16_MIN, INT16_MAX).astype(np.int64),
        "square ±full scale, 20 Hz": np.where((np.arange(n) // (period // 2)) % 2 == 0, INT16_MAX, INT16_MIN),
    }


# ---------------------------------------------------------------------------
# FIR: the exact relation
# ---------------------------------------------------------------------------

def exact_acc(h, x) -> np.ndarray:
    """acc[n] = sum_k h[k] x[n-k] from a zero state, exact (int64; |acc| < 2^31)."""
    x = np.asarray(x, dtype=np.int64)
    return np.convolve(x, np.asarray(h, dtype=np.int64))[: x.size]


def check_fir_relation(design, h, x, ours, cmsis) -> np.ndarray:
    """Assert the bit-exact relation of the module docstring; return ours - CMSIS."""
    acc = exact_acc(h, x)
    # The 32-bit accumulator is safe: every |acc| (+ rounding constant) is within the proof.
    assert np.all(np.abs(acc) + ROUND_HALF <= design.fir.acc_max_abs)
    q, r = acc >> 15, acc & 0x7FFF           # acc = q * 2^15 + r, 0 <= r < 2^15 (floor)
    np.testing.assert_array_equal(ours, np.clip((acc + ROUND_HALF) >> 15, INT16_MIN, INT16_MAX))
    np.testing.assert_array_equal(cmsis, np.clip(q, INT16_MIN, INT16_MAX))
    diff = ours - cmsis
    predicted = ((r >= ROUND_HALF) & (q >= INT16_MIN) & (q <= INT16_MAX - 1)).astype(np.int64)
    np.testing.assert_array_equal(diff, predicted)
    assert set(np.unique(diff)) <= {0, 1}
    clipped_both = (q >= INT16_MAX) | (q < INT16_MIN)
    assert np.all(diff[clipped_both] == 0)
    return diff


def test_fir_preconditions(design, lib):
    h = np.asarray(design.fir.taps_int, dtype=np.int64)
    fp = lib.fir.manifest["fixed_point"]
    assert tuple(fp["coefficients_int"]) == tuple(design.fir.taps_int)
    # The L1 proof of the manifest: |acc| <= sum|h| * 2^15 + 2^14 < 2^31.
    assert fp["accumulator_max_abs"] == design.fir.acc_max_abs
    assert design.fir.acc_max_abs == int(np.abs(h).sum()) * 32768 + ROUND_HALF < 2**31 - 1
    # The wheel's only deviation from the exact q63 sum (the pair wrap, point 4 of
    # cmsis_reference) needs a -32768 coefficient; 20 taps need no zero padding.
    assert h.min() > INT16_MIN and h.size % 2 == 0 and h.size >= 4


@pytest.mark.parametrize("block_size", [64, 7, 1])
def test_fir_exact_relation_named_signals(design, lib, block_size):
    h = design.fir.taps_int
    for name, x in fir_signals(h).items():
        ours = _run(lib.fir, x)
        cmsis = cmsis_fir_q15(np.asarray(h), x, block_size).astype(np.int64)
        check_fir_relation(design, h, x, ours, cmsis)


def test_fir_worst_case_reaches_the_l1_bound(design, lib):
    # The proof is tight: the extreme inputs reach the largest |acc| any int16 input can
    # give, which is within sum|h| (one LSB of x per tap, the asymmetric int16 range) of
    # the proof's 32768 sum|h|.  Both outputs saturate there, to the same value, and our
    # int32 accumulator does not wrap (the outputs equal the exact-int64 formulas).
    h = np.asarray(design.fir.taps_int, dtype=np.int64)
    l1_bound = design.fir.acc_max_abs - ROUND_HALF            # 32768 * sum|h|
    for sign, saturated in ((1, INT16_MAX), (-1, INT16_MIN)):
        x = extreme_pattern(h, sign)
        acc = exact_acc(h, x)
        sup = int(np.maximum(sign * h * INT16_MAX, sign * h * INT16_MIN).sum())
        assert sign * int(acc[-1]) == sup
        assert l1_bound - int(np.abs(h).sum()) <= sup <= l1_bound
        ours, cmsis = _run(lib.fir, x), cmsis_fir_q15(h, x).astype(np.int64)
        assert ours[-1] == cmsis[-1] == saturated
        check_fir_relation(design, h, x, ours, cmsis)


def test_fir_quantisation_error_ranges_and_bias(design, lib):
    # Against the exact fixed-point value acc / 2^15 (same integer taps), where nothing
    # saturates: ours - acc/2^15 in (-1/2, 1/2] (ties go up), CMSIS - acc/2^15 in (-1, 0].
    # Exact, in integers.  On uniform random input the means are ~0 and ~-1/2 LSB.
    h = design.fir.taps_int
    x = fir_signals(h)["random int16"]
    acc = exact_acc(h, x)
    ours, cmsis = _run(lib.fir, x), cmsis_fir_q15(np.asarray(h), x).astype(np.int64)
    inside = (acc >> 15 >= INT16_MIN) & ((acc + ROUND_HALF) >> 15 <= INT16_MAX)
    e_ours, e_cmsis = (ours << 15) - acc, (cmsis << 15) - acc          # in units of 2^-15 LSB
    assert np.all((e_ours[inside] > -ROUND_HALF) & (e_ours[inside] <= ROUND_HALF))
    assert np.all((e_cmsis[inside] > -(1 << 15)) & (e_cmsis[inside] <= 0))
    # 65536 samples: the standard error of these means is ~0.0012 LSB; 0.05 is a wide margin.
    assert abs(e_ours[inside].mean() / 2**15) < 0.05
    assert abs(e_cmsis[inside].mean() / 2**15 + 0.5) < 0.05


def fir_float_reference(design, x) -> np.ndarray:
    y = signal.lfilter(np.asarray(design.fir.taps_float), [1.0], np.asarray(x, dtype=np.float64))
    return np.clip(y, INT16_MIN, INT16_MAX)


def error_stats(y, reference) -> dict[str, float]:
    e = np.asarray(y, dtype=np.float64) - reference
    return {"mean": float(e.mean()), "max": float(np.abs(e).max()), "rms": float(np.sqrt(np.mean(e * e)))}


def fir_measurements(design, lib) -> list[tuple[str, dict, dict]]:
    h = design.fir.taps_int
    rows = []
    for name, x in fir_signals(h).items():
        ref = fir_float_reference(design, x)
        ours = _run(lib.fir, x)
        cmsis = cmsis_fir_q15(np.asarray(h), x)
        rows.append((name, error_stats(ours, ref), error_stats(cmsis, ref)))
    return rows


def test_fir_error_vs_float(design, lib):
    bound = lib.fir.manifest["error_bound_lsb"]
    rows = fir_measurements(design, lib)
    for name, ours, cmsis in rows:
        print(f"FIR {name}: ours {ours}  CMSIS {cmsis}")
        assert ours["max"] <= bound, name
    random_ours, random_cmsis = rows[0][1], rows[0][2]
    # Rounding vs floor seen from the float design (coefficient error has ~zero mean on
    # zero-mean input): ours unbiased, CMSIS about half an LSB low.
    assert abs(random_ours["mean"]) < 0.05
    assert abs(random_cmsis["mean"] + 0.5) < 0.05


# ---------------------------------------------------------------------------
# FIR: Hypothesis
# ---------------------------------------------------------------------------

EXTREMES = [INT16_MIN, INT16_MAX, -32767, 0, 1, -1]
q15 = st.one_of(st.sampled_from(EXTREMES), st.integers(INT16_MIN, INT16_MAX))


@settings(deadline=None, max_examples=200, suppress_health_check=[HealthCheck.too_slow])
@given(x=st.lists(q15, min_size=1, max_size=300),
       block_size=st.one_of(st.sampled_from([1, 3, 4, 5, 64]), st.integers(1, 80)))
def test_fir_exact_relation_hypothesis(design, lib, x, block_size):
    x = np.asarray(x, dtype=np.int64)
    h = design.fir.taps_int
    ours = _run(lib.fir, x)
    cmsis = cmsis_fir_q15(np.asarray(h), x, block_size).astype(np.int64)
    check_fir_relation(design, h, x, ours, cmsis)


# ---------------------------------------------------------------------------
# IIR: CMSIS sections from the float design, as a CMSIS user builds them
# ---------------------------------------------------------------------------

def cmsis_iir_sos(sos_float, distribute: bool = True) -> np.ndarray:
    """The float sections a CMSIS user feeds to arm_biquad_cascade_df1_q15.

    Section order is scipy's (the section nearest the unit circle last).  CMSIS's
    "Filter gain" rule (scale so the gain stays < 1, since outputs are saturated) has to
    hold at every stage output, because every stage output is saturated and fed back.
    ``distribute=True``: each section gets unit DC gain (b scaled by A(1)/B(1)); the
    product of those factors is the overall gain (any leftover DC gain goes to the last
    section), so the transfer function is unchanged.  ``distribute=False``: scipy's sos
    as exported, overall gain in the first section's b.
    """
    sos = np.array(sos_float, dtype=np.float64)
    if distribute:
        total_dc = float(np.prod([row[:3].sum() / row[3:].sum() for row in sos]))
        for i, row in enumerate(sos):
            row[:3] *= row[3:].sum() / row[:3].sum()
            if i == len(sos) - 1:
                row[:3] *= total_dc
    return sos


def cmsis_iir_sections(sos, post_shift: int = POST_SHIFT, saturate: bool = False):
    """Float sos -> (b0, b1, b2, a1, a2) integers in Q(15 - post_shift), round to nearest.

    A first-order row already has b2 = a2 = 0.  ``saturate`` clamps to int16 as
    ``arm_float_to_q15`` would (needed for b1 = 2.0 of a 1-2-1 numerator in Q14);
    without it an unrepresentable coefficient is an error.
    """
    sections = []
    for b0, b1, b2, a0, a1, a2 in sos:
        if a0 != 1.0:
            raise ValueError("sections must be normalised to a0 = 1")
        ints = np.round(np.array([b0, b1, b2, a1, a2]) * 2.0 ** (15 - post_shift))
        if saturate:
            ints = np.clip(ints, INT16_MIN, INT16_MAX)
        if np.any((ints < INT16_MIN) | (ints > INT16_MAX)):
            raise ValueError(f"coefficient outside Q{15 - post_shift}: {ints}")
        sections.append(tuple(int(v) for v in ints))
    return sections


def _delay(v, k: int) -> np.ndarray:
    """v[n - k] with zeros before the start."""
    return np.r_[np.zeros(k, dtype=np.int64), v[:-k]]


def cmsis_stage_outputs(sections, post_shift, x):
    """Run the CMSIS cascade one stage at a time (identical to one call: the kernel runs
    each stage over the whole block, in place).  For every stage return its output and
    how many samples were saturated *inside* the loop: the stage's exact accumulator,
    recomputed from its actual (saturated) input and fed-back output, is outside int16
    after the shift."""
    shift = 15 - post_shift
    u = np.asarray(x, dtype=np.int64)
    stages = []
    for sec in sections:
        y = cmsis_biquad_df1_q15([sec], post_shift, u).astype(np.int64)
        b0, b1, b2, a1, a2 = sec
        acc = b0 * u + b1 * _delay(u, 1) + b2 * _delay(u, 2) - a1 * _delay(y, 1) - a2 * _delay(y, 2)
        unsat = acc >> shift
        np.testing.assert_array_equal(y, np.clip(unsat, INT16_MIN, INT16_MAX))
        stages.append((y, int(np.count_nonzero((unsat < INT16_MIN) | (unsat > INT16_MAX)))))
        u = y
    return stages


def iir_float_reference(design, x) -> np.ndarray:
    y = signal.sosfilt(np.asarray(design.iir.sos_float), np.asarray(x, dtype=np.float64))
    return np.clip(y, INT16_MIN, INT16_MAX)


CMSIS_VARIANTS = {
    # name: (distribute the gain, saturate coefficient conversion, input shift for headroom)
    "gain distributed, unit DC gain per section": (True, False, 0),
    "gain in first section (scipy sos), b1 = 2.0 saturated to 32767": (False, True, 0),
    "gain distributed, input >> 1, output << 1 saturated": (True, False, 1),
}
PRIMARY = next(iter(CMSIS_VARIANTS))


def run_cmsis_iir(design, x, variant: str = PRIMARY):
    distribute, saturate, headroom = CMSIS_VARIANTS[variant]
    sections = cmsis_iir_sections(cmsis_iir_sos(design.iir.sos_float, distribute), saturate=saturate)
    stages = cmsis_stage_outputs(sections, POST_SHIFT, np.asarray(x, dtype=np.int64) >> headroom)
    y = np.clip(stages[-1][0] << headroom, INT16_MIN, INT16_MAX)
    return y, [count for _, count in stages]


def iir_measurements(design, lib):
    rows = []
    for name, x in iir_signals().items():
        ref = iir_float_reference(design, x)
        cm = {}
        for variant in CMSIS_VARIANTS:
            y, saturated = run_cmsis_iir(design, x, variant)
            cm[variant] = (error_stats(y, ref), saturated)
        rows.append((name, error_stats(_run(lib.iir, x), ref), cm))
    return rows


def test_cmsis_iir_construction(design):
    sos = np.asarray(design.iir.sos_float)
    dist = cmsis_iir_sos(sos)
    # Same transfer function, unit DC gain per section, every coefficient inside Q14.
    _, h_ref = signal.sosfreqz(sos, 512)
    _, h_dist = signal.sosfreqz(dist, 512)
    np.testing.assert_allclose(h_dist, h_ref, rtol=0, atol=1e-12)
    for row in dist[:-1]:
        assert row[:3].sum() == pytest.approx(row[3:].sum(), rel=1e-12)
    sections = cmsis_iir_sections(dist)
    assert sections[0][2] == sections[0][4] == 0          # first-order section: b2 = a2 = 0
    # The wheel agrees with the bit-exact model for these sections.
    x = iir_signals()["compass-like (0.5 Hz, 20000 + noise)"][:3000]
    np.testing.assert_array_equal(cmsis_biquad_df1_q15(sections, POST_SHIFT, x),
                                  model_biquad_df1_q15(sections, POST_SHIFT, x))
    # scipy's sos as is has b1 = 2.0 in the 1-2-1 sections: not representable in Q14.
    with pytest.raises(ValueError):
        cmsis_iir_sections(cmsis_iir_sos(sos, distribute=False))


def test_iir_error_vs_float(design, lib):
    bound = lib.iir.manifest["error_bound_lsb"]
    assert bound == pytest.approx(design.iir.error_bound_lsb)
    for name, ours, cm in iir_measurements(design, lib):
        print(f"IIR {name}: ours {ours}")
        for variant, (stats, saturated) in cm.items():
            print(f"    CMSIS, {variant}: {stats}, saturated per stage {saturated}")
        assert ours["max"] <= bound, name


def test_iir_cmsis_saturates_inside_the_loop_ours_stays_within_bound(design, lib):
    # Full-scale square wave: CMSIS's stages clip their output and feed the clipped value
    # back (and on to the next stage), so the error is not bounded by the output clip.
    # Our states are L1-scaled (no state can saturate) and only the output clips.
    bound = lib.iir.manifest["error_bound_lsb"]
    for name in ("square ±full scale, 20 Hz", "random full scale"):
        x = iir_signals()[name]
        ref = iir_float_reference(design, x)
        y_cmsis, saturated = run_cmsis_iir(design, x)
        ours = error_stats(_run(lib.iir, x), ref)
        cmsis = error_stats(y_cmsis, ref)
        print(f"{name}: ours max {ours['max']:.3f} LSB (bound {bound:.3f}); CMSIS max "
              f"{cmsis['max']:.3f} LSB, rms {cmsis['rms']:.3f}; CMSIS saturated samples per stage {saturated}")
        assert sum(saturated) > 0            # the fact being demonstrated: clipping inside the loop
        assert ours["max"] <= bound
    # Our proof: every state bound is below its full scale (int16 or int32 states, as the
    # structure the design chose has), so no state saturates for any input.
    fixed_point = lib.iir.manifest["fixed_point"]
    state_max = (1 << (fixed_point["state_bits"] - 1)) - 1
    assert all(s["state_bound"] < state_max for s in fixed_point["sections"])


# ---------------------------------------------------------------------------
# Markdown tables for docs/cmsis-comparison.md
# ---------------------------------------------------------------------------

def markdown_tables() -> str:
    d, lib = _objects()
    out = [f"FIR (20 taps, same Q15 taps; our proven bound {lib.fir.manifest['error_bound_lsb']:.3f} LSB). "
           "Error = output − clip(float design), LSB.", "",
           "| signal | ours mean | ours max | ours rms | CMSIS mean | CMSIS max | CMSIS rms |",
           "|---|---:|---:|---:|---:|---:|---:|"]
    for name, o, c in fir_measurements(d, lib):
        out.append(f"| {name} | {o['mean']:+.3f} | {o['max']:.3f} | {o['rms']:.3f} "
                   f"| {c['mean']:+.3f} | {c['max']:.3f} | {c['rms']:.3f} |")
    rows = iir_measurements(d, lib)
    out += ["", f"IIR (5th-order Butterworth; our proven bound {lib.iir.manifest['error_bound_lsb']:.3f} LSB; "
            f"CMSIS set-up: {PRIMARY}, postShift = {POST_SHIFT}). Error = output − clip(float design), LSB.", "",
            "| signal | ours mean | ours max | ours rms | CMSIS mean | CMSIS max | CMSIS rms | CMSIS saturated samples per stage |",
            "|---|---:|---:|---:|---:|---:|---:|---|"]
    for name, o, cm in rows:
        c, sat = cm[PRIMARY]
        out.append(f"| {name} | {o['mean']:+.3f} | {o['max']:.3f} | {o['rms']:.3f} "
                   f"| {c['mean']:+.3f} | {c['max']:.3f} | {c['rms']:.3f} | {', '.join(map(str, sat))} |")
    out += ["", "Other CMSIS set-ups, same signals (mean / max / rms, LSB; saturated samples per stage):", "",
            "| signal | " + " | ".join(f"CMSIS: {v}" for v in CMSIS_VARIANTS if v != PRIMARY) + " |",
            "|---|" + "---|" * (len(CMSIS_VARIANTS) - 1)]
    for name, _, cm in rows:
        cells = []
        for variant in CMSIS_VARIANTS:
            if variant == PRIMARY:
                continue
            c, sat = cm[variant]
            cells.append(f"{c['mean']:+.3f} / {c['max']:.3f} / {c['rms']:.3f} ({', '.join(map(str, sat))})")
        out.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(out)


if __name__ == "__main__":
    print(markdown_tables())
