"""<prefix>_disturbance: the generated C equals its bit-exact model (design/disturbance.py)
on random and edge streams, with references set and learned mid-stream; its measurements
are within their stated bounds of float64; the decision behaves as documented (minimum
duration, hysteresis in value and time, the accelerometer gate, an unknown inclination);
and the issue's goals, measured through the compiled compass step: simulated disturbances
that move |B| by >= 5 % or the inclination by >= 3 deg detected within 0.25 s in >= 99 %
of cases, no false alarm on the clean parts of the real recordings.

Synthetic vectors here are built with plain trigonometry (field `inclination` below the
horizontal, north along body x for a level device), independently of the code under test."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.helpers import ctools
from compassgen.design.disturbance import (FLAGS, INCLINATION_UNKNOWN, design_disturbance, disturbance_oracle,
                                           measurements, measurements_float64)
from compassgen.design.compass import evaluated_steps, next_evaluation
from compassgen.design.fixedpoint import LSB_DEG
from compassgen.design.spec import SpecError, parse_spec
from compassgen.design.spec_templates import THESIS
from compassgen.pipeline import design_library
from compassgen.verify import disturbance as vd

int16 = st.integers(-32768, 32767)
vectors = st.lists(st.tuples(int16, int16, int16), min_size=1, max_size=40)


def level(n, inclination_deg=60.0, field=8192.0, gravity=8192.0, scale=1.0):
    """A level device facing north: field (cos I, 0, sin I) |B|, specific force (0, 0, -g)."""
    inc = math.radians(inclination_deg)
    mag = np.tile([field * scale * math.cos(inc), 0.0, field * scale * math.sin(inc)], (n, 1))
    acc = np.tile([0.0, 0.0, -gravity], (n, 1))
    return np.round(mag).astype(np.int16), np.round(acc).astype(np.int16)


@pytest.fixture(scope="module")
def design(designs):
    return designs.disturbance


@pytest.fixture()
def detector(library):
    d = library.disturbance
    d.reset()
    return d


def same(got: dict, want: dict) -> None:
    for key in want:
        assert np.array_equal(np.asarray(got[key], dtype=np.int64), np.asarray(want[key], dtype=np.int64)), key


# --- the C is its model ------------------------------------------------------------------

@given(vectors, vectors)
def test_c_equals_the_model_on_any_stream(library, designs, mag, acc):
    n = min(len(mag), len(acc))
    mag, acc = np.array(mag[:n]), np.array(acc[:n])
    d = library.disturbance
    d.reset()
    same(d.process(mag, acc), disturbance_oracle(designs.disturbance, mag, acc))


def test_c_equals_the_model_random_and_edges(detector, design):
    rng = np.random.default_rng(5)
    edges = np.array([-32768, -32767, -1, 0, 1, 32767])
    mag = np.r_[rng.integers(-32768, 32768, (300, 3)), rng.choice(edges, (200, 3))]
    acc = np.r_[rng.integers(-32768, 32768, (300, 3)), rng.choice(edges, (200, 3))]
    same(detector.process(mag, acc), disturbance_oracle(design, mag, acc))


@given(st.integers(0, 2**32 - 1), st.integers(1, 400), st.integers(0, 65535), st.integers(0, 65535),
       st.integers(-32768, 32767), st.integers(0, 300))
def test_c_equals_the_model_with_references_and_learning(library, designs, seed, split, field, gravity,
                                                         inclination, learn):
    """A level turn with noise and a step, a new reference at `split`, a learning later."""
    design = designs.disturbance
    rng = np.random.default_rng(seed)
    n = 600
    psi = np.linspace(0, 4 * np.pi, n)
    mag = np.stack([5000 * np.cos(psi), -5000 * np.sin(psi), np.full(n, 6400.0)], axis=1)
    mag[n // 2:] *= rng.uniform(0.8, 1.2)
    acc = np.tile([0.0, 0.0, -8192.0], (n, 1)) + rng.normal(0, 200, (n, 3))
    mag = np.round(mag + rng.normal(0, 40, mag.shape)).astype(np.int16)
    acc = np.round(acc).astype(np.int16)
    d = library.disturbance
    d.reset()
    parts = [d.process(mag[:split], acc[:split])]
    d.set_reference(field, gravity, inclination)
    parts.append(d.process(mag[split:split + 100], acc[split:split + 100]))
    d.learn(learn)
    parts.append(d.process(mag[split + 100:], acc[split + 100:]))
    got = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    events = {split: ("reference", field, gravity, inclination)}
    if split + 100 < n:
        events[split + 100] = ("learn", learn)
    same(got, disturbance_oracle(design, mag, acc, events=events))


@given(st.tuples(int16, int16, int16), st.tuples(int16, int16, int16))
def test_measurements_within_their_bounds_of_float64(design, mag, acc):
    got = measurements(design, [mag], [acc])
    ref = measurements_float64(design, [mag], [acc])
    assert abs(int(got["field"][0]) - ref["field"][0]) <= 0.5 + 1e-9
    assert abs(int(got["gravity"][0]) - ref["gravity"][0]) <= 0.5 + 1e-9
    if ref["scale"][0] >= 2**14:
        err = abs(int(got["inclination"][0]) * LSB_DEG - ref["inclination_deg"][0])
        assert err <= design.inclination_bound_lsb * LSB_DEG + 1e-12


def test_inclination_of_known_fields(detector):
    """Level, facing north, field 60 deg down: inclination 60 deg; upside down the same field
    is still 60 deg below the horizontal (the angle is between field and gravity)."""
    mag, acc = level(1, 60.0)
    got = detector.process(mag, acc)
    assert abs(int(got["inclination"][0]) * LSB_DEG - 60.0) < 0.02
    assert abs(int(got["field"][0]) - 8192) <= 1
    flipped = detector.process(-mag * np.array([1, -1, 1]), -acc)       # rolled 180 deg about x
    assert abs(int(flipped["inclination"][0]) * LSB_DEG - 60.0) < 0.02
    south = detector.process(*level(1, -35.0))                          # southern hemisphere: up
    assert abs(int(south["inclination"][0]) * LSB_DEG + 35.0) < 0.02


# --- the decision, as documented ------------------------------------------------------------

def first_flag(flags, flag):
    hits = np.nonzero(np.asarray(flags) & flag)[0]
    return int(hits[0]) if len(hits) else None


def test_a_field_step_is_detected_after_the_smoothing_and_the_minimum_duration(detector, design):
    n = 400
    mag, acc = level(n, 60.0)
    mag[100:] = np.round(mag[100:] * 1.05).astype(np.int16)          # |B| up by 5 % at sample 100
    flags = detector.process(mag, acc)["flags"]
    assert first_flag(flags[:100], FLAGS["DISTURBED"]) is None
    start = first_flag(flags, FLAGS["FIELD"])
    disturbed = first_flag(flags, FLAGS["DISTURBED"])
    assert start is not None and disturbed == start + design.enter_samples - 1
    # the smoothed deviation crosses 3.5 % of a 5 % step after ln(1 - 0.7) / ln(1 - 2^-k) samples
    k = design.shift
    expected = math.ceil(math.log(1 - design.spec.field_tolerance / 0.05) / math.log(1 - 2.0 ** -k))
    assert abs((start - 100) - expected) <= 2


def test_no_disturbance_below_the_tolerance_and_release_after_the_release_time(detector, design):
    n = 1200
    mag, acc = level(n, 60.0)
    mag[100:300] = np.round(mag[100:300] * 1.03).astype(np.int16)    # 3 %: below 3.5 %, never
    mag[400:600] = np.round(mag[400:600] * 1.10).astype(np.int16)    # 10 %: disturbed
    mag[600:800] = np.round(mag[600:800] * 1.03).astype(np.int16)    # back to 3 %: between the thresholds
    flags = detector.process(mag, acc)["flags"]
    disturbed = (flags & FLAGS["DISTURBED"]) != 0
    assert not disturbed[:400].any()
    assert disturbed[450:800].all(), "hysteresis: 3 % is above the 2.1 % release threshold"
    end = int(np.nonzero(disturbed)[0][-1]) + 1
    # From sample 800 the deviation is 0: the smoothed 3 % decays by (1 - 2^-k) per sample,
    # 3 % (1 - 2^-k)^(j + 1) after sample 800 + j, and is GOOD (within 0.6 x 3.5 % = 2.1 %)
    # from the first such j on; that sample counts as the first of release_samples GOOD
    # ones and the release_samples-th clears the state, so the first clear sample is
    # 800 + j + release_samples - 1 (with k = 1, at 20 Hz, j = 0: the first sample halves 3 %)
    k = design.shift
    within = design.spec.release_ratio * design.spec.field_tolerance / 0.03
    j = math.ceil(math.log(within) / math.log(1 - 2.0 ** -k)) - 1 if k else 0
    assert end == 800 + j + design.release_samples - 1
    assert not disturbed[end:].any()


def test_inclination_change_detected_and_accelerometer_gate(detector, design):
    n = 600
    mag, acc = level(n, 60.0)
    detector.set_reference(8192, 8192, round(60.0 / LSB_DEG))
    mag[200:], _ = level(n - 200, 64.0)                                  # 4 deg steeper, same |B|
    acc_moving = acc.copy()
    acc_moving[200:] = np.round(acc[200:] * 1.3).astype(np.int16)       # 1.3 g: not gravity alone
    gated = detector.process(mag, acc_moving)["flags"]
    assert np.all(gated[200:] & FLAGS["UNSTEADY"]) and not np.any(gated & FLAGS["DISTURBED"])
    detector.set_reference(8192, 8192, round(60.0 / LSB_DEG))
    flags = detector.process(mag, acc)["flags"]
    assert first_flag(flags, FLAGS["INCLINATION"]) > 200
    assert first_flag(flags, FLAGS["DISTURBED"]) - 200 < 0.25 * design.sample_rate_hz


def test_unknown_inclination_checks_the_field_only(detector, design):
    assert design.inclination_ref == INCLINATION_UNKNOWN     # the thesis spec gives no location
    mag, acc = level(300, 60.0)
    mag[100:], _ = level(200, 80.0)
    flags = detector.process(mag, acc)["flags"]
    assert np.all(flags & FLAGS["NO_INCLINATION"]) and not np.any(flags & FLAGS["DISTURBED"])


def test_learning_sets_the_reference_to_the_means(detector, design):
    mag, acc = level(500, 50.0, field=7000.0, gravity=8000.0)
    detector.learn(64)
    out = detector.process(mag, acc)
    assert np.all(out["flags"][:64] & FLAGS["LEARNING"]) and not np.any(out["flags"][64:] & FLAGS["LEARNING"])
    # then the same field is the reference: no deviation, inclination judged
    assert np.all(out["field_deviation"][80:] == 0) and not np.any(out["flags"][64:] & FLAGS["NO_INCLINATION"])
    assert np.all(np.abs(out["inclination_deviation"][80:]) <= 1)


def test_wmm_location_gives_the_reference_inclination():
    values = {**THESIS.values, "declination": {"latitude_deg": 30.67, "longitude_deg": 104.06, "date": "2026-06-01"}}
    designs = design_library(parse_spec(values))
    from compassgen.design.declination import wmm_field

    _, wmm = wmm_field(30.67, 104.06, 0.0, 2026.414)
    assert abs(designs.disturbance.inclination_ref * LSB_DEG - wmm.i) < 0.01
    assert designs.disturbance.inclination_source.startswith("WMM")


def test_durations_and_smoothing_follow_the_rate():
    without_filters = {k: v for k, v in THESIS.values.items() if k not in ("fir", "iir")}
    durations = {"min_duration_s": 0.05, "release_s": 0.5, "smoothing_s": 0.08}
    at_50hz = {**without_filters, "sampling": {"rate_hz": 50.0},
               "disturbance": {**THESIS.values["disturbance"], **durations}}
    # a sliding chain evaluates every step: the detector is designed at the sampling rate
    sliding = {"mag_filters": ["median_average"], "accel_filters": ["median_average"]}
    d = design_library(parse_spec({**at_50hz, "compass": {**THESIS.values["compass"], **sliding}})).disturbance
    assert d.sample_rate_hz == 50.0
    # 0.05 s = 2.5 samples (rounded half up: 3), 0.5 s = 25, 0.08 s = 4 samples = 2^2
    assert (d.enter_samples, d.release_samples, d.shift) == (3, 25, 2)
    # the thesis's block chain (both sensors end in median_average_block, N = 10) evaluates
    # once per block: the detector is designed at fs / N = 5 Hz
    block = THESIS.values["compass"]
    assert block["mag_filters"][-1] == block["accel_filters"][-1] == "median_average_block"
    n = THESIS.values["smoothing"]["median_average_block"]["window"]
    d = design_library(parse_spec(at_50hz)).disturbance
    assert d.sample_rate_hz == 50.0 / n == 5.0
    # 0.05 s = 0.25 evaluations (at least one: 1), 0.5 s = 2.5 (3), 0.08 s = 0.4 < 1: no smoothing
    assert (d.enter_samples, d.release_samples, d.shift) == (1, 3, 0)
    with pytest.raises(SpecError) as info:
        parse_spec({**THESIS.values, "disturbance": {"smoothing_s": 2.0}, "sampling": {"rate_hz": 1000.0}})
    assert info.value.field == "disturbance.smoothing_s"
    with pytest.raises(SpecError) as info:
        parse_spec({k: v for k, v in THESIS.values.items() if k not in ("heading", "compass", "declination")})
    assert info.value.field == "disturbance"


# --- the goals, through the compass step ------------------------------------------

@pytest.fixture(scope="module")
def simulated(library):
    return vd.simulate(library, trials=300, seed=101)


def test_the_simulations_learn_the_reference_before_the_disturbance_starts(library):
    """learn_reference counts evaluations (every step of the first block, then one per
    Compass.period steps): the simulations' n covers the first LEARN_S of steps, and the
    reference is in use from the next evaluation on, before the disturbance starts."""
    compass = library.compass
    s = vd.scenario(np.random.default_rng(3), "plate")
    out = vd.run_step(library, s.mag, s.acc, learn=vd.learn_evaluations(compass, vd.LEARN_S))
    learning = (out["disturbance_flags"] & library.disturbance.flags["LEARNING"]) != 0
    steps = np.nonzero(evaluated_steps(len(learning), compass.period))[0]
    learned = steps[~learning[steps]]
    assert steps[learning[steps]][-1] == round(vd.LEARN_S * vd.RATE_HZ) - 1    # the last of the 0.75 s
    assert learned[0] == next_evaluation(round(vd.LEARN_S * vd.RATE_HZ), compass.period) < s.start


@pytest.mark.parametrize("kind", vd.KINDS)
def test_simulated_disturbances_detected_within_a_quarter_second(simulated, kind):
    r = simulated[kind]
    assert r["cases"] >= 100, r
    assert r["rate"] >= 0.99, r
    assert r["delay_s"]["p99"] <= vd.WINDOW_S, r
    assert r["false_alarms_before_start"] == 0, r


def test_no_false_alarm_on_the_clean_parts_of_the_recordings(library, designs):
    results = vd.recordings(library, designs)
    if len(results) < 2:
        ctools.missing("the RepoIMU and Fusion recordings are needed in data/")
    for r in results:
        assert r["false_alarms"] == 0, r
        assert r["clean_hours"] > 0, r
    repoimu = next(r for r in results if r["file"].startswith("repoimu"))
    assert repoimu["alarms"] == 0 and repoimu["settled_clean_disturbed_fraction"] == 0.0
