"""The generated set/reset kernel (libcompass/src/lc_setreset.c) through cffi: the split
of a set/reset pair (exact integer properties), the running offset estimate and the
correction against the bit-exact model (design/setreset.py), against exact arithmetic
within the stated bounds, on corrupted states, and a simulated HMC1021/1022-style
bridge whose offset drifts with temperature: heading error with and without set/reset."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.helpers.frontend_sim import Bridge, heading_error_deg, setreset_loop
from compassgen.design.setreset import (ESTIMATE_LIMIT, FRAC_BITS, design_setreset, exact_average, init_model,
                                        setreset_oracle, split_model)
from compassgen.design.spec import SetResetSpec

INT16 = st.integers(-32768, 32767)
TRIPLE = st.lists(INT16, min_size=3, max_size=3)
EDGES = [-32768, -32767, -1, 0, 1, 32766, 32767]


@pytest.fixture(scope="module")
def sr(library):
    return library["setreset"]


@pytest.fixture(scope="module")
def design(designs):
    return designs["setreset"]


def test_split_on_every_edge_pair(sr):
    """Every pair of int16 edge values on all three axes: the exact properties the header
    states, and the model."""
    for s in EDGES:
        for r in EDGES:
            field, offset = sr.split([s, s, s], [r, r, r])
            assert all(int(f) + int(o) == s for f, o in zip(field, offset))
            assert all(abs(2 * int(f) - (s - r)) <= 1 and abs(2 * int(f)) <= abs(s - r) for f in field)
            assert all(min(s, r) <= int(o) <= max(s, r) for o in offset)
            want = split_model([s, s, s], [r, r, r])
            assert np.array_equal(field, want[0]) and np.array_equal(offset, want[1])


@given(TRIPLE, TRIPLE)
def test_split_is_exact_and_equals_the_model(sr, s, r):
    field, offset = sr.split(s, r)
    for j in range(3):
        assert int(field[j]) + int(offset[j]) == s[j]
        assert abs(int(field[j]) - (s[j] - r[j]) / 2) <= 0.5
        assert abs(int(offset[j]) - (s[j] + r[j]) / 2) <= 0.5
        assert int(field[j]) == math.trunc((s[j] - r[j]) / 2)
    want = split_model(s, r)
    assert np.array_equal(field, want[0]) and np.array_equal(offset, want[1])


EVENT = st.one_of(
    st.tuples(st.just("pair"), TRIPLE, TRIPLE),
    st.tuples(st.just("sample"), TRIPLE, st.integers(0, 255)),
    st.tuples(st.just("offset")),
)


def run_c(sr, events):
    sr.reset()
    out = []
    for event in events:
        if event[0] == "pair":
            out.append(sr.update(event[1], event[2]))
        elif event[0] == "sample":
            out.append(sr.correct(event[1], event[2])[0])
        else:
            out.append(sr.offset())
    return out


@given(st.lists(EVENT, max_size=40))
def test_running_estimate_equals_the_model(sr, design, events):
    got = run_c(sr, events)
    want = setreset_oracle(design, events)
    assert all(np.array_equal(g, w) for g, w in zip(got, want))


@given(st.lists(st.tuples(TRIPLE, TRIPLE), min_size=1, max_size=60))
def test_estimate_within_its_rounding_bound_and_hull(sr, design, pairs):
    """|estimate - exact exponential average| <= 2^(k-1) / 2^14 counts, and the estimate
    lies between the smallest and the largest pair offset."""
    sr.reset()
    offsets = []
    for s, r in pairs:
        sr.update(s, r)
        offsets.append([(a + b) / 2 for a, b in zip(s, r)])
        estimate = np.array(list(sr.state.offset), float) / (1 << FRAC_BITS)
        exact = exact_average(design, offsets)[-1]
        assert np.all(np.abs(estimate - exact) <= design.rounding_bound_counts + 1e-12)
        hull = np.array(offsets)
        assert np.all(estimate >= hull.min(axis=0)) and np.all(estimate <= hull.max(axis=0))


@given(st.lists(st.tuples(TRIPLE, TRIPLE), min_size=1, max_size=10), TRIPLE, st.booleans())
def test_correction_within_half_a_count_of_exact(sr, pairs, raw, after_set):
    sr.reset()
    for s, r in pairs:
        sr.update(s, r)
    estimate = np.array(list(sr.state.offset), float) / (1 << FRAC_BITS)
    exact = (np.array(raw, float) - estimate) * (1 if after_set else -1)
    got = sr.correct(raw, 0 if after_set else 1)[0].astype(float)
    inside = np.abs(exact) < 32767
    assert np.all(np.abs(got - exact)[inside] <= 0.5)
    assert np.all(got[~inside] == np.clip(np.round(exact[~inside]), -32768, 32767))


@given(st.lists(st.integers(-2**31, 2**31 - 1), min_size=3, max_size=3), st.integers(0, 2**32 - 1),
       st.lists(EVENT, min_size=1, max_size=12))
def test_corrupted_state_is_defined_and_equals_the_model(sr, design, offsets, pairs, events):
    """Any state content: the correction clamps the estimate, the next pair restarts an
    out-of-range one; C equals the model from that state."""
    from compassgen.design.setreset import correct_model, offset_model, update_model

    sr.reset()
    for i, v in enumerate(offsets):
        sr.state.offset[i] = v
    sr.state.pairs = pairs
    state = dataclasses.replace(init_model(), offset_q=list(offsets), pairs=pairs)
    for event in events:
        if event[0] == "pair":
            assert np.array_equal(sr.update(event[1], event[2]), update_model(design, state, event[1], event[2]))
            assert all(-ESTIMATE_LIMIT <= v <= ESTIMATE_LIMIT for v in sr.state.offset)
        elif event[0] == "sample":
            assert np.array_equal(sr.correct(event[1], event[2])[0], correct_model(state, event[1], event[2]))
        else:
            assert np.array_equal(sr.offset(), offset_model(state))
        assert list(sr.state.offset) == state.offset_q


def test_tracking_bound_on_a_drifting_offset(sr, design):
    """An offset ramping by D counts per pulse interval, no noise: every corrected sample
    is within the design's bound 1/2 + rounding + D 2^k of the true field, and at the
    pulses the estimate lags by at most D (2^k - 1) (+ rounding)."""
    rng = np.random.default_rng(7)
    interval, rate = design.pulse_interval, design.sample_rate_hz
    drift_per_s = 400.0                                  # counts/s: D = 40 counts at 20 samples, 200 Hz
    ramp = design_setreset(SetResetSpec(interval, design.estimate_shift, drift_per_s), rate)
    bridge = Bridge(offset=np.array([1200.0, -3100.0, 250.0]), drift=np.array([drift_per_s, -drift_per_s, 0.0]),
                    noise=0.0)
    n = 40 * interval
    t = np.arange(n) / rate
    psi = np.linspace(0, 2 * math.pi, n)
    field = np.column_stack([5000 * np.cos(psi), -5000 * np.sin(psi), np.full(n, 3000.0)])
    out = setreset_loop(sr, bridge, np.round(field), t, interval, rng)
    err = np.abs(out - np.round(field))
    # a pair's own output is the split: exact to 1/2 count
    assert np.all(err[::interval] <= 0.5)
    assert err.max() <= ramp.correction_bound_counts
    # the bound is not loose by much: the largest error is within 25 % of it
    assert err.max() >= 0.75 * (ramp.tracking_bound_counts - 1)


def level_turn_headings(library, fields):
    """Heading of level readings (accelerometer (0, 0, -8192): level, at rest)."""
    acc = np.tile(np.array([0, 0, -8192], np.int16), (len(fields), 1))
    return library.heading.process(fields, acc)["magnetic"]


def test_drifting_bridge_heading_with_and_without_setreset(library, sr, design):
    """An HMC1021/1022-style bridge whose offset drifts 2 % of full scale per deg C (655
    counts/deg C), warming by 1 deg C over a slow level turn of 20 s (inclination 60 deg,
    |B| = 8000 counts, so 4000 counts horizontal; noise 3 counts a reading). Without
    set/reset the offset is removed once, at the start temperature; with it the kernel
    pulses every pulse_interval samples. With set/reset the heading error stays within
    what the design's offset bound (for this drift) and the noise allow; without, the
    drift alone is up to 655 counts of offset. Figures: docs/calibration.md ("Set/reset")."""
    rng = np.random.default_rng(11)
    noise, warming, seconds, horizontal = 3.0, 1.0, 20.0, 4000.0
    bridge = Bridge.hmc102x(rng, drift_fraction_per_degc=0.02, noise=noise)
    n = int(seconds * design.sample_rate_hz)
    psi = np.linspace(0, 2 * math.pi, n, endpoint=False)
    vertical = horizontal * math.tan(math.radians(60))
    field = np.column_stack([horizontal * np.cos(psi), -horizontal * np.sin(psi), np.full(n, vertical)])
    temperature = np.linspace(0.0, warming, n)
    truth = np.degrees(psi)

    with_sr = setreset_loop(sr, bridge, field, temperature, design.pulse_interval, rng)
    raw = bridge.read(field, temperature, +1, rng).astype(np.int64)
    without = np.clip(raw - np.round(bridge.offset).astype(np.int64), -32768, 32767).astype(np.int16)

    err_with = heading_error_deg(level_turn_headings(library, with_sr), truth)
    err_without = heading_error_deg(level_turn_headings(library, without), truth)
    rms_with, rms_without = float(np.sqrt(np.mean(err_with**2))), float(np.sqrt(np.mean(err_without**2)))
    print(f"drifting bridge: heading error with set/reset rms {rms_with:.3f} max {np.abs(err_with).max():.3f} deg; "
          f"without rms {rms_without:.2f} max {np.abs(err_without).max():.2f} deg")
    drift_per_s = float(np.abs(bridge.drift).max()) * warming / seconds
    bound = design_setreset(SetResetSpec(design.pulse_interval, design.estimate_shift, drift_per_s),
                            design.sample_rate_hz).correction_bound_counts
    # per axis: the offset bound plus 4 sigma of a reading's and of the estimate's noise
    per_axis = bound + 4 * noise * math.sqrt(1 + design.noise_gain / 2)
    assert np.abs(err_with).max() <= math.degrees(math.atan(math.sqrt(2) * per_axis / horizontal))
    drift_at_end = np.abs(bridge.drift).max() * warming
    assert np.abs(err_without).max() >= 0.5 * math.degrees(math.atan(drift_at_end / horizontal))
    assert rms_without > 10 * rms_with
