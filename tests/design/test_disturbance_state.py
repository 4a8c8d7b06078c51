"""<prefix>_disturbance's state, word for word against the bit-exact model
(design/disturbance.py) after every call, at the values the C compares against.

The outputs alone miss much of the detector: the thresholds set_reference computes are only
seen when an average lands on them, a learned gravity mean only when the accelerometer sits
at its tolerance, the counters and fields a restart clears only when they mattered. Here
the state struct is read after every call (compassgen/verify/c_struct.py) and compared with the
model's DisturbanceState; and the streams are built to sit exactly on each comparison of the
C: the thresholds the design gives, the known-inclination limits +-16384, the averages' clamp
+-2^16 2^k, the counters at their ends, zero vectors while learning, and learning states at,
inside and one beyond the corrupted-state bounds (whose documented outcome is the end of the
learning). The mutation run's survivors (docs/mutation.md) asked for each of these."""
from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from compassgen.bindings.api import c_function_name
from compassgen.design import fixedpoint as fx
from compassgen.design.disturbance import (RIGHT_ANGLE, DisturbanceState, initial_state, learn, measurements,
                                           set_reference, step)
from compassgen.verify.c_struct import StateBuffer

pytestmark = pytest.mark.kernel("disturbance")

FIELDS = [f.name for f in dataclasses.fields(DisturbanceState)]
LEVEL_ACC = (0, 0, -8192)


class RawDetector:
    """The detector's C functions on a state buffer of our own (every field settable)."""

    def __init__(self, library, library_dir):
        c = library.manifest["kernels"]["disturbance"]["c"]
        self.ffi, lib = library.ffi, library.lib
        self.header = (library_dir / "include" / c["header"]).read_text()
        self.type, self.result_type = c["state_type"], c["result_type"]
        self.init, self.set_reference, self.learn, self.update, self.block = (
            getattr(lib, c_function_name(c[key])) for key in ("init", "set_reference", "learn", "update", "process"))

    def buffer(self, state: DisturbanceState | None = None) -> StateBuffer:
        """A state buffer holding `state` (init's state without one)."""
        buffer = StateBuffer(self.ffi, self.type, self.header)
        self.init(buffer.pointer)
        if state is not None:
            fields = buffer.fields
            for name in FIELDS:
                fields[name] = int(getattr(state, name))
        return buffer

    def process(self, buffer: StateBuffer, mag, acc) -> np.ndarray:
        """The samples in one call (each sample's triple beside its neighbours'): the flags."""
        m = np.ascontiguousarray(mag, dtype=np.int16).reshape(-1, 3)
        a = np.ascontiguousarray(acc, dtype=np.int16).reshape(-1, 3)
        out = self.ffi.new(f"{self.result_type}[]", len(m))
        self.block(buffer.pointer, self.ffi.from_buffer("int16_t[]", m), self.ffi.from_buffer("int16_t[]", a), out,
                   len(m))
        return np.array([out[i].flags for i in range(len(m))])

    def step(self, buffer: StateBuffer, mag, acc) -> tuple[int, dict]:
        out = self.ffi.new(f"{self.result_type} *")
        m = self.ffi.new("int16_t[3]", [int(v) for v in mag])
        a = self.ffi.new("int16_t[3]", [int(v) for v in acc])
        flags = self.update(buffer.pointer, m, a, out)
        return int(flags), {k: int(getattr(out, k)) for k in
                            ("field", "gravity", "inclination", "field_deviation", "inclination_deviation", "flags")}


@pytest.fixture(scope="module")
def raw(library, library_dir):
    return RawDetector(library, library_dir)


@pytest.fixture(scope="module")
def design(designs):
    return designs.disturbance


@pytest.fixture(scope="module")
def limits(library):
    """The manifest's thresholds of the detector: {name: values}, the constants its C
    compares against (tests/codegen/test_thresholds.py checks that they are)."""
    return {k: v["values"] for k, v in library.manifest["kernels"]["disturbance"]["thresholds"].items()}


def c_state(buffer: StateBuffer) -> dict:
    fields = buffer.fields
    return {name: int(fields[name]) for name in FIELDS}


def model_state(state: DisturbanceState) -> dict:
    return {name: int(getattr(state, name)) for name in FIELDS}


def run(raw, design, state: DisturbanceState, mag, acc, label) -> None:
    """From `state` (C and model alike), each sample through both: the flags, the outputs
    and then every state word equal the model's."""
    buffer = raw.buffer(state)
    model = dataclasses.replace(state)
    k = design.shift
    meas = measurements(design, mag, acc)
    for i, (m, a) in enumerate(zip(mag, acc)):
        flags, out = raw.step(buffer, m, a)
        want = step(design, model, int(meas["field"][i]), int(meas["gravity"][i]), int(meas["inclination"][i]),
                    bool(meas["valid"][i]))
        assert flags == want == out["flags"], (label, i, flags, want)
        assert out["field_deviation"] == (fx.round_shift(model.field_avg, k) if k else model.field_avg), (label, i)
        assert c_state(buffer) == model_state(model), (label, i)
    assert buffer.canary_intact(), label
    block = raw.buffer(state)
    model = dataclasses.replace(state)
    want = [step(design, model, int(meas["field"][i]), int(meas["gravity"][i]), int(meas["inclination"][i]),
                 bool(meas["valid"][i])) for i in range(len(mag))]
    assert raw.process(block, mag, acc).tolist() == want, label
    assert c_state(block) == model_state(model), label


def vector_with_field(field: int) -> tuple[int, int, int]:
    """An int16 vector of |v| exactly `field` (0 .. 32767): along x."""
    assert 0 <= field <= 32767, field
    return (field, 0, 0)


# --- init and set_reference ----------------------------------------------------------------

def test_init_gives_the_model_state_whatever_the_memory_held(raw, design):
    buffer = StateBuffer(raw.ffi, raw.type, raw.header)       # every byte 0xA5
    raw.init(buffer.pointer)
    assert c_state(buffer) == model_state(initial_state(design))
    assert buffer.canary_intact()


def test_set_reference_thresholds_for_every_reference(raw, design):
    """Every uint16 |B| and |a| reference: the thresholds (rounded Q16 products, scaled by
    2^k) and the restart of the smoothing, the counters and the flags, from a busy state."""
    buffer = raw.buffer()
    fields = buffer.fields
    model = initial_state(design)
    busy = {"field_avg": -77777, "incl_avg": 5555, "enter_count": 3, "release_count": 7, "started": 1,
            "incl_started": 1, "disturbed": 1}
    for value in range(65536):
        inclination = (-RIGHT_ANGLE - 1, -RIGHT_ANGLE, 0, RIGHT_ANGLE, RIGHT_ANGLE + 1, -32768, 32767)[value % 7]
        for name, v in busy.items():
            fields[name] = v
        raw.set_reference(buffer.pointer, value, 65535 - value, inclination)
        set_reference(design, model, value, 65535 - value, inclination)
        assert c_state(buffer) == model_state(model), value


# --- the decision at its thresholds ----------------------------------------------------------

def _started(design, field_ref=8192, gravity_ref=8192, inclination_ref=RIGHT_ANGLE // 2, **fields):
    state = initial_state(design)
    set_reference(design, state, field_ref, gravity_ref, inclination_ref)
    state.started = state.incl_started = True
    return dataclasses.replace(state, **fields)


def _decision_cases(design, limits):
    """(label, state, mag, acc): one sample whose new field or inclination average is each
    threshold +-1, from every counter position around its end, disturbed or not."""
    base = _started(design)
    level_mag = (8192 - 1000, 0, 5000)
    meas = measurements(design, [level_mag], [LEVEL_ACC])
    inclination = int(meas["inclination"][0])
    counters = [(False, e, 0) for e in (0, design.enter_samples - 1, design.enter_samples,
                                         design.enter_samples + 1)]
    counters += [(True, design.enter_samples, r) for r in (0, design.release_samples - 1, design.release_samples,
                                                          design.release_samples + 1)]
    field_targets = [base.field_enter + d for d in (-1, 0, 1)] + [base.field_release + d for d in (-1, 0, 1)]
    for target, sign, (disturbed, enter, release) in itertools.product(field_targets, (1, -1), counters):
        # started, average 0: the new average is the deviation itself (times 1: s + d - 0)
        mag = vector_with_field(base.field_ref + sign * target)
        own = int(measurements(design, [mag], [LEVEL_ACC])["inclination"][0])   # only the field decides
        state = dataclasses.replace(base, inclination_ref=own, disturbed=disturbed, enter_count=enter,
                                    release_count=release)
        yield f"field {sign * target} {disturbed} {enter} {release}", state, [mag], [LEVEL_ACC]
    incl_targets = [limits[name][0] + d for name in ("inclination_enter", "inclination_release") for d in (-1, 0, 1)]
    for target, sign, (disturbed, enter, release) in itertools.product(incl_targets, (1, -1), counters):
        state = dataclasses.replace(base, inclination_ref=inclination - sign * target, disturbed=disturbed,
                                    enter_count=enter, release_count=release)
        # the field as the reference: only the inclination decides
        state = dataclasses.replace(state, field_ref=int(meas["field"][0]))
        yield f"inclination {sign * target} {disturbed} {enter} {release}", state, [level_mag], [LEVEL_ACC]


def test_decision_at_every_threshold_and_counter_end(raw, design, limits):
    for label, state, mag, acc in _decision_cases(design, limits):
        run(raw, design, state, mag, acc, label)


def test_known_inclination_limits(raw, design, limits):
    """A reference inclination of exactly +-90 deg is known; one LSB beyond it is not."""
    mags = [(3000, 0, 7000), (0, 0, 8192), (0, 0, -8192), (8192, 0, 0)]
    for ref in (v + d for v in limits["known_inclination"] for d in (-1, 0, 1)):
        for started in (False, True):
            state = _started(design, inclination_ref=ref)
            state.incl_started = started
            run(raw, design, state, mags, [LEVEL_ACC] * len(mags), f"reference {ref} {started}")


def test_unsteady_samples_keep_a_disturbance(raw, design):
    """While disturbed, a good field with the accelerometer off gravity does not count
    towards the release (the inclination is not judged, so not good either), with the
    inclination known; steady samples then release it."""
    base = _started(design, disturbed=True, enter_count=design.enter_samples)
    gravity_off = 8192 + base.gravity_tolerance
    accs = [(0, 0, -(gravity_off + d)) for d in (-1, 0, 1, 2)] * design.release_samples + \
        [LEVEL_ACC] * (design.release_samples + 1)
    mag = vector_with_field(8192)
    meas = measurements(design, [mag], [LEVEL_ACC])
    state = dataclasses.replace(base, inclination_ref=int(meas["inclination"][0]))
    run(raw, design, state, [mag] * len(accs), accs, "unsteady")


def test_a_corrupted_average_is_clamped(raw, design, limits):
    """Averages at the clamp +-2^16 2^k, one inside and beyond it, and at the int32 ends, the
    field's and the inclination's in turn: clamped before the update (defined behaviour, the
    model's outcome)."""
    edges = [v + d for v in limits["average"] for d in (-1, 0, 1)] + [2 * limits["average"][1], -(2**31), 2**31 - 1]
    mag = vector_with_field(8192)
    meas = measurements(design, [mag], [LEVEL_ACC])
    for field_avg, incl_avg in [(e, 0) for e in edges] + [(0, e) for e in edges] + list(zip(edges, edges[::-1])):
        state = _started(design, inclination_ref=int(meas["inclination"][0]), field_avg=field_avg, incl_avg=incl_avg)
        run(raw, design, state, [mag, mag, (9000, 0, 0)], [LEVEL_ACC] * 3, f"averages {field_avg} {incl_avg}")


# --- learning ---------------------------------------------------------------------------------

def test_learning_skips_zero_vectors_to_its_last_sample(raw, design):
    """Zero vectors while learning (1, 2 and 3 samples left): LEARNING, not taken; zero
    magnetometer vectors followed by non-zero ones (in one process call too, where the next
    triple follows), a zero accelerometer vector; and the same stream not learning, where a
    zero vector is unsteady."""
    mag = [(0, 0, 0), (5000, 0, 6000), (7000, 0, 0), (0, 0, 0), (4000, 100, 6000), (5000, 0, 6000), (0, 0, 0),
           (6000, 10, 5000), (0, 0, 0), (0, 0, 0), (0, 0, 0), (1, 0, 0)]
    acc = [LEVEL_ACC, LEVEL_ACC, (0, 0, 0), LEVEL_ACC, LEVEL_ACC, (0, 0, 0), LEVEL_ACC, LEVEL_ACC, LEVEL_ACC,
           LEVEL_ACC, (0, 0, 0), LEVEL_ACC]
    for left in (1, 2, 3):
        state = _started(design)
        learn(state, left)
        run(raw, design, state, mag, acc, f"learn {left}")
    run(raw, design, _started(design), mag, acc, "not learning")


def _learning_states(limits):
    """Learning states with one sample to go and with two: each sum at its corrupted-state
    bound, one either side and at its type's end; counters at theirs; sums inconsistent
    with the count (a small count) whose means the clamps bound."""
    typical = dict(learn_left=2, learn_count=10, learn_field=81920, learn_gravity=81920, learn_incl=60000)
    counter, = limits["learn_counters"]
    total, = limits["learn_sums"]
    low, high = limits["learn_inclination"]
    edges = {
        "learn_left": [counter - 1, counter, counter + 1, 2**32 - 1],
        "learn_count": [counter - 2, counter - 1, counter, 2**32 - 1],
        "learn_field": [total - 1, total, total + 1, 2**32 - 1],
        "learn_gravity": [total - 1, total, total + 1, 2**32 - 1],
        "learn_incl": [high - 1, high, high + 1, low + 1, low, low - 1, 2**31 - 1, -(2**31)],
    }
    for name, values in edges.items():
        for value, left in itertools.product(values, (1, 2)):
            fields = dict(typical, learn_left=left)
            fields[name] = value
            if name == "learn_left":
                fields["learn_left"] = value
            yield f"{name}={value} left={left}", fields
    field_mean, incl_range = limits["learn_means"]
    for count, field, incl in itertools.product((1, 2, 7), (0, field_mean * 3 - 1, field_mean * 7 + 3, total),
                                                (0, -(incl_range // 2) * 7 - 1, (incl_range // 2) * 7 + 1, low, high,
                                                 -1, -2, -3)):
        yield f"inconsistent n={count} sum={field} incl={incl}", dict(learn_left=1, learn_count=count - 1,
                                                                       learn_field=field, learn_gravity=field,
                                                                       learn_incl=incl)


def test_learning_states_at_their_bounds(raw, design, limits):
    """At its bound a learning state continues (and completes with the model's means, the
    clamps included); one beyond, it ends (learn(0)): then the samples go on with the old
    reference."""
    mag = [(5000, 0, 6000), (5100, -50, 6100), (4900, 70, 5900)]
    for label, fields in _learning_states(limits):
        state = dataclasses.replace(_started(design), **fields)
        run(raw, design, state, mag, [LEVEL_ACC, (10, -20, -8100), (0, 0, -8300)], label)


def test_learned_means_round_like_the_model(raw, design):
    """Learnings of 1 to 9 samples of spread |B|, |a| and inclination (even and odd counts,
    sums on either side of a half): the reference each ends with, word for word."""
    rng = np.random.default_rng(41)
    for n in range(1, 10):
        for _ in range(6):
            mag = rng.integers(-9000, 9000, (n + 2, 3))
            acc = np.c_[rng.integers(-3000, 3000, (n + 2, 2)), rng.integers(-9500, -6000, n + 2)]
            state = _started(design)
            learn(state, n)
            run(raw, design, state, mag, acc, f"learn {n}")


def test_learned_inclination_mean_at_its_clamp(raw, design, limits):
    """A learning's last sample whose inclination sum makes the offset quotient exactly the
    clamp (2^15, a mean of +90 deg), one either side, and at the rounding half below each,
    for several counts: only an inconsistent (corrupted) sum gets there; the reference it
    ends with is the model's, word for word."""
    _, top = limits["learn_means"]
    mag, acc = (5000, 0, 6000), LEVEL_ACC
    first = int(measurements(design, [mag], [acc])["inclination"][0])
    for n, quotient, below in itertools.product((1, 2, 7, 300), (top - 1, top, top + 1, top + 2), (0, 1)):
        # (shifted + n / 2) / n = quotient, shifted = sum + 16384 n: the sum before this sample
        shifted = quotient * n - ((n // 2 + 1) if below else 0)     # below: the quotient one less
        total = shifted - (top // 2) * n - first
        state = dataclasses.replace(_started(design), learn_left=1, learn_count=n - 1, learn_field=8192 * (n - 1),
                                    learn_gravity=8192 * (n - 1), learn_incl=total)
        run(raw, design, state, [mag, (4000, 0, 7000)], [acc, acc], f"n={n} quotient={quotient} below={below}")


def test_learned_field_and_gravity_means_at_their_clamp(raw, design, limits):
    """Sums that make the learned |B| or |a| mean exactly the uint16 end, one either side
    (inconsistent, corrupted sums: a consistent one stays <= 56756 a sample)."""
    top, _ = limits["learn_means"]
    mag, acc = (5000, 0, 6000), LEVEL_ACC
    meas = measurements(design, [mag], [acc])
    field, gravity = int(meas["field"][0]), int(meas["gravity"][0])
    for n, mean, which in itertools.product((1, 2, 7, 300), (top - 1, top, top + 1, top + 2), ("field", "gravity")):
        sums = {"field": 8192 * (n - 1), "gravity": 8192 * (n - 1)}
        sums[which] = mean * n - (field if which == "field" else gravity)
        state = dataclasses.replace(_started(design), learn_left=1, learn_count=n - 1, learn_field=sums["field"],
                                    learn_gravity=sums["gravity"], learn_incl=0)
        run(raw, design, state, [mag, (4000, 0, 7000)], [acc, acc], f"n={n} {which} mean={mean}")
