"""The IIR structures of issue 14 (design/iir.py, iir_q15.py, iir_q31.py, limit_cycles.py,
cascade_norms.py): the issue's examples, both structures through the C, the choice, and
the pieces of the proofs checked against brute force."""
from __future__ import annotations

import time
from fractions import Fraction

import numpy as np
import pytest
from scipy import signal

from compassgen.design import cascade_norms, limit_cycles
from compassgen.design import fixedpoint as fx
from compassgen.design.iir import design_iir, iir_oracle
from compassgen.design.spec import SpecError, parse_spec
from compassgen.kernels import VARIANTS
from compassgen.pipeline import load_library, spec_library
from compassgen.progress import Progress

ALL_INT16 = np.arange(-32768, 32768, dtype=np.int64)
# The issue's examples (fs 100 Hz): 5/20 Hz "auto"; 2/10 Hz order 2 (20 dB: order 2 reaches
# 22.7 dB there); 1/5 Hz order 4. With the old cascade a constant 20 came out as 2, 100 as
# 84, -256 as -238, 1500 as 1484 (5/20 Hz) and 1500 as 1438, 10000 as 9900 (2/10 Hz).
EXAMPLES = {
    "fs100_5_20_auto": {"order": "auto", "passband_edge_hz": 5.0, "stopband_edge_hz": 20.0},
    "fs100_2_10_order2": {"order": 2, "passband_edge_hz": 2.0, "stopband_edge_hz": 10.0,
                          "min_stopband_attenuation_db": 20.0},
    "fs100_1_5_order4": {"order": 4, "passband_edge_hz": 1.0, "stopband_edge_hz": 5.0},
}
ISSUE_CONSTANTS = (20, 100, -256, 1500, 10000)


def iir_spec(table: dict, fs: float = 100.0):
    return parse_spec({"library": {"prefix": "lc"}, "sampling": {"rate_hz": fs}, "iir": table})


def every_constant_is_exact(kernel, settle: int, seed: int = 3) -> int:
    """All 65536 constants, each after a full-scale random burst (a reachable nonzero
    state): the largest |y - x| from `settle` samples into the constant on."""
    rng = np.random.default_rng(seed)
    hold, burst = settle + 8, 16
    worst = 0
    kernel.reset()
    for chunk in np.array_split(ALL_INT16, 64):
        x = np.empty((len(chunk), burst + hold), dtype=np.int64)
        x[:, :burst] = rng.integers(-32768, 32768, (len(chunk), burst))
        x[:, burst:] = chunk[:, None]
        y = kernel.process(x.ravel().astype(np.int16)).astype(np.int64).reshape(x.shape)
        worst = max(worst, int(np.abs(y[:, burst + settle:] - chunk[:, None]).max()))
    return worst


@pytest.fixture(scope="module")
def examples(tmp_path_factory):
    root = tmp_path_factory.mktemp("examples")
    out = {}
    for name, table in EXAMPLES.items():
        data = {"library": {"prefix": "lc"}, "sampling": {"rate_hz": 100.0}, "iir": table}
        started = time.process_time()
        designs, directory = spec_library(name, data, root)
        cpu = time.process_time() - started
        out[name] = (designs.iir, load_library(directory, build_dir=root / name / "cffi"), cpu)
    return out


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_issue_example_holds_every_constant_exactly(examples, name):
    design, library, cpu = examples[name]
    assert cpu < 20.0
    assert design.structure == "q31" and design.dc.exact
    assert design.error_bound_lsb < 1.0
    assert every_constant_is_exact(library.iir, design.dc.settling_samples) == 0
    for x in ISSUE_CONSTANTS:
        library.iir.reset()
        y = library.iir.process(np.full(design.dc.settling_samples + 50, x, dtype=np.int16))
        assert np.all(y[design.dc.settling_samples:] == x)


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_issue_example_zero_input_gives_exact_zero(examples, name):
    design, library, _ = examples[name]
    rng = np.random.default_rng(5)
    for _ in range(50):
        burst = rng.integers(-32768, 32768, int(rng.integers(1, 300))).astype(np.int16)
        library.iir.reset()
        y = library.iir.process(np.r_[burst, np.zeros(design.dc.settling_samples, dtype=np.int16)])
        assert np.all(y[len(burst) + design.dc.settling_samples - 1:] == 0)
    assert design.states_reach_zero


def test_the_old_dead_band_is_gone_and_was_real():
    """The 5/20 Hz example forced into int16 states without the complementary form is what
    the issue measured: q15's bound there is far above the default max_error_lsb, so the
    design does not take it; the q31 C holds 20 as 20."""
    d = design_iir(iir_spec(EXAMPLES["fs100_5_20_auto"]).iir, 100.0)
    q15 = next(c for c in d.candidates if c.structure == "q15")
    assert q15.error_bound_lsb > 50 and "max_error_lsb" in q15.verdict
    assert int(iir_oracle(d, np.full(d.dc.settling_samples + 1, 20, np.int16))[-1]) == 20


@pytest.fixture(scope="module")
def q15_variant(tmp_path_factory):
    root = tmp_path_factory.mktemp("q15")
    designs, directory = spec_library("filters_iir_q15", VARIANTS["filters_iir_q15"], root)
    return designs.iir, load_library(directory, build_dir=root / "cffi")


def test_q15_structure_holds_every_constant_and_matches_its_oracle(q15_variant):
    design, library = q15_variant
    assert design.structure == "q15" and design.form == "complement" and design.dc.exact
    assert design.states_reach_zero
    assert sum(design.sections[0].b_int) == 0          # the exact factor (1 - z^-1)
    assert every_constant_is_exact(library.iir, design.dc.settling_samples) == 0
    x = np.random.default_rng(9).integers(-32768, 32768, 3000).astype(np.int16)
    library.iir.reset()
    assert np.array_equal(library.iir.process(x), iir_oracle(design, x))


def test_thesis_design_takes_q31_and_says_why(designs):
    d = designs.iir
    assert d.structure == "q31"
    verdicts = {c.structure: c.verdict for c in d.candidates}
    assert verdicts["q31"] == "chosen" and "max_error_lsb" in verdicts["q15"]
    q15, q31 = (next(c for c in d.candidates if c.structure == s) for s in ("q15", "q31"))
    assert q15.cycles["M3"] < q31.cycles["M3"]          # q15 is cheaper: only its bound rules it out
    assert q15.error_bound_lsb > d.spec.max_error_lsb >= q31.error_bound_lsb
    assert VARIANTS["filters_iir_q15"]["iir"]["structure"] == "q15" != d.structure


def test_q31_dc_gain_is_exactly_one_in_integers(designs):
    """prod (sum b_int / A_int(1)) * 2^-f_last = 1 exactly (rational arithmetic)."""
    d = designs.iir
    gain = Fraction(1)
    for s in d.sections:
        gain *= Fraction(sum(s.b_int), (1 << s.frac_bits) + sum(s.a_int))
    assert gain * Fraction(2) ** d.headroom_bits == 1
    assert d.output_shift == d.sections[-1].frac_bits - d.headroom_bits


def test_max_error_too_small_names_the_field_and_the_best_bound():
    table = {**EXAMPLES["fs100_5_20_auto"], "max_error_lsb": 0.1}
    with pytest.raises(SpecError) as err:
        design_iir(iir_spec(table).iir, 100.0)
    assert err.value.field == "iir.max_error_lsb"
    assert "smallest proven bound is 0.50" in err.value.reason


def test_a_forced_structure_that_cannot_qualify_names_iir_structure():
    with pytest.raises(SpecError) as err:
        design_iir(iir_spec({**EXAMPLES["fs100_1_5_order4"], "structure": "q15"}).iir, 100.0)
    assert err.value.field == "iir.structure" and "q15" in err.value.reason


def test_order_8_at_half_a_percent_designs_in_time_with_progress(capsys):
    started = time.process_time()
    d = design_iir(iir_spec({"order": 8, "passband_edge_hz": 5.0, "stopband_edge_hz": 10.0,
                             "min_stopband_attenuation_db": 20.0}, 1000.0).iir, 1000.0)
    assert time.process_time() - started < 20.0
    assert d.dc.exact and d.states_reach_zero and d.internal_rounding_lsb < 0.5


def test_progress_is_silent_first_then_counts_with_an_estimate(capsys):
    now = [0.0]
    p = Progress("step", total=10, clock=lambda: now[0])
    p.update(1)
    assert capsys.readouterr().err == ""            # quiet for the first QUIET_SECONDS
    now[0] = 4.0
    p.update(2)
    err = capsys.readouterr().err
    assert "step: 2/10 (20 %), 4 s, about 16 s left" in err
    p.close()
    assert "step: done in 4.0 s" in capsys.readouterr().err


# --- the limit-cycle check ---------------------------------------------------------------

def brute_force_free(a_int, c: int, quantiser: str) -> bool:
    """Every state of the plain box |v| <= emax ||1/A||_1 iterated until it repeats: free
    iff every one reaches 0 (the reference the strip check must agree with)."""
    a_q = np.r_[1.0, np.asarray(a_int, float) / (1 << c)]
    box = int(np.floor(limit_cycles.QUANTISER_ERROR[quantiser] * fx.l1_norm([1.0], a_q, 4096)))
    grid = np.arange(-box, box + 1)
    for v1 in grid:
        for v2 in grid:
            state, seen = (int(v1), int(v2)), set()
            while state != (0, 0) and state not in seen:
                seen.add(state)
                new = int(limit_cycles.quantise(-(a_int[0] * state[0] + a_int[1] * state[1]), c, quantiser))
                state = (new, state[0])
            if state != (0, 0):
                return False
    return True


def test_limit_cycle_check_agrees_with_brute_force_on_random_sections():
    rng = np.random.default_rng(21)
    checked = cycles = 0
    while checked < 120:
        r, theta, c = rng.uniform(0.2, 0.95), rng.uniform(0.05, 3.1), int(rng.integers(6, 15))
        a_int = (int(round(-2 * r * np.cos(theta) * 2**c)), int(round(r * r * 2**c)))
        quantiser = ("nearest", "toward_zero")[checked % 2]
        try:
            if limit_cycles.region_bounds(a_int, c, quantiser)[0][1] > 40:
                continue
        except ValueError:
            continue                                     # unstable once quantised
        expected = brute_force_free(a_int, c, quantiser)
        assert limit_cycles.check_section(a_int, c, quantiser).free == expected, (a_int, c, quantiser)
        checked += 1
        cycles += not expected
    assert 10 < cycles < 110                             # both outcomes occur: not vacuous


def test_rounding_near_z_1_has_the_dead_band_and_truncation_does_not():
    """A(1) <= 1/2 (every low-pass section near z = 1): v = 1 is a fixed point of rounding
    to nearest; toward zero, the whole strip reaches 0."""
    z, p, k = signal.butter(2, 1.0, fs=100.0, output="zpk")
    a = np.real(np.poly(p))
    a_int = tuple(int(v) for v in fx.quantize(a[1:], 30))
    near = limit_cycles.check_section(a_int, 30, "nearest")
    assert not near.free and near.cycle_period == 1 and near.cycle_state == (1, 1)
    assert limit_cycles.check_section(a_int, 30, "toward_zero").free


def test_a_region_over_the_budget_is_not_passed(monkeypatch):
    monkeypatch.setattr(limit_cycles, "MAX_REGION_STATES", 10)
    monkeypatch.setattr(limit_cycles, "_CACHE", {})
    check = limit_cycles.check_section((-30000, 14000), 14, "toward_zero")
    assert not check.run and not check.free and "budget" in check.note


def test_steps_to_zero_and_entry_steps_bound_real_trajectories():
    a_int, c, q = (-31000, 14800), 14, "toward_zero"
    depth = limit_cycles.steps_to_zero(a_int, c, q)
    a_q = np.r_[1.0, np.asarray(a_int) / (1 << c)]
    entry = limit_cycles.entry_steps(a_q, 32767.0)
    rng = np.random.default_rng(4)
    for _ in range(300):
        state = tuple(int(v) for v in rng.integers(-32767, 32768, 2))
        for n in range(entry + depth + 1):
            if state == (0, 0):
                break
            state = (int(limit_cycles.quantise(-(a_int[0] * state[0] + a_int[1] * state[1]), c, q)), state[0])
        assert state == (0, 0)


def test_cascade_l1_is_an_upper_bound_and_tight_where_tf_form_fails():
    sos = signal.butter(8, 5.0, fs=1000.0, output="sos")
    pairs = [(row[:3], row[3:]) for row in sos]
    x = np.zeros(1 << 18)
    x[0] = 1.0
    long_sum = float(np.abs(signal.sosfilt(sos, x)).sum())
    bound = cascade_norms.cascade_l1(pairs)
    assert long_sum - 1e-12 <= bound <= long_sum * (1 + 1e-9)
    b, a = signal.sos2tf(sos)
    with pytest.raises(ValueError):
        fx.l1_norm(b, a, 1024)                           # one expanded polynomial: no rigorous tail
