"""Magnetic disturbance detection: is the field the magnetometer sees the Earth's?

Per sample, from the calibrated magnetometer m and the (filtered) accelerometer a, both
int16 in sensor axes (mapped to body axes by the heading's axis maps):

    B = round(sqrt(|m|^2))                field magnitude, counts (exact to 1/2)
    A = round(sqrt(|a|^2))                accelerometer magnitude, counts
    I = atan2(m . d, |m x d|)             inclination, d = -a (down): the angle of the field
                                          below the horizontal plane, binary angle
                                          (16384 = 90 deg), down positive as in the WMM

against a reference (B0, A0, I0): the spec's defaults (B0 = the calibration radius; I0 the
WMM's at the declination's location, or unknown), set at run time, or learned on the
device as the means over a number of samples (e.g. during the calibration turn).

Decision (the C and `disturbance_oracle`, bit for bit):
    1. deviations dB = B - B0 and, while the accelerometer measures gravity
       (|A - A0| <= accel_tolerance * A0) and I0 is known, dI = I - I0;
    2. both smoothed by a one-pole average with time constant 2^k samples, kept scaled by
       2^k (s <- s + x - round(s / 2^k); exact integers, |s| <= 2^16 2^k, clamped there);
    3. a sample is BAD when |s_B| > field_tolerance * B0 or |s_I| > inclination_tolerance,
       GOOD when both are within release_ratio of those (the inclination counts as not
       GOOD while the accelerometer is unsteady and I0 is known);
    4. DISTURBED after min_duration consecutive BAD samples; it ends after release
       consecutive GOOD samples (hysteresis in value and in time).

Inclination arithmetic: the body vectors' dot product and cross product are exact (int32
products of int16, int64 sums); the four values are truncated together to 15 significant
bits (magnitude truncation), |m x d| is the rounded square root of the reduced squares,
and <prefix>_atan2_32 gives the angle. The error against the float64 angle on the same
inputs, whenever max(|m . d|, |m x d|_inf) >= 2^14 (e.g. both vectors >= 128 counts):
a perturbation of at most sqrt(1 + (sqrt(3) + 1/2)^2) < 2.45 units on a vector of length
>= 2^14 turns it by <= 2.45 / 2^14 rad, plus the atan2 core's bound.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import atan2 as at
from . import fixedpoint as fx
from .heading import AxisMap, HeadingDesign

Q16 = 1 << 16
INCLINATION_UNKNOWN = -32768          # any reference outside [-16384, 16384] disables the check
RIGHT_ANGLE = 16384
REDUCED_BITS = 15
MAX_SHIFT = 10
LEARN_MAX = 65535
NORM_MAX = 56756                      # round(sqrt(3 * 32768^2)): the largest |v| of an int16 vector
LEARN_SUM_MAX = LEARN_MAX * NORM_MAX  # a learning's |B| and |a| sums (uint32)
LEARN_INCL_MAX = LEARN_MAX * RIGHT_ANGLE   # and its |inclination| sum (int32)

FLAGS = {                             # C macro suffix -> bit
    "DISTURBED": 0x01,                # the detector's state: a disturbance is going on
    "FIELD": 0x02,                    # this sample: smoothed |B| deviation beyond its tolerance
    "INCLINATION": 0x04,              # this sample: smoothed inclination deviation beyond its tolerance
    "UNSTEADY": 0x08,                 # this sample: |a| off gravity, the inclination is not judged
    "NO_INCLINATION": 0x10,           # no inclination reference: only |B| is checked
    "LEARNING": 0x20,                 # a reference is being learned (lc_..._learn)
}
FLAG_TEXT = {
    "DISTURBED": "a disturbance is going on (after the minimum duration; ends after the release time)",
    "FIELD": "this sample: the smoothed |B| deviation is beyond field_tolerance",
    "INCLINATION": "this sample: the smoothed inclination deviation is beyond inclination_tolerance",
    "UNSTEADY": "this sample: |accelerometer| is off the gravity reference, the inclination is not judged",
    "NO_INCLINATION": "no inclination reference (unknown until set or learned): only |B| is checked",
    "LEARNING": "a reference is being learned: the means replace the reference when done",
}


@dataclass(frozen=True)
class DisturbanceDesign:
    spec: object                      # design.spec.DisturbanceSpec
    sample_rate_hz: float
    mag_map: AxisMap
    accel_map: AxisMap
    atan2: at.Atan2Design
    shift: int                        # k: one-pole average over 2^k samples
    enter_samples: int
    release_samples: int
    hold_samples: int                 # the compass step's hold (0 = never)
    field_enter_q16: int              # tolerances as Q16 fractions of the reference
    field_release_q16: int
    accel_tolerance_q16: int
    inclination_enter_lsb: int
    inclination_release_lsb: int
    field_ref: int                    # default reference
    gravity_ref: int
    inclination_ref: int              # LSB, or INCLINATION_UNKNOWN
    inclination_source: str
    inclination_bound_lsb: float      # |I - float64| when max(|m.d|, |m x d|) >= 2^14
    ranges: dict

    @property
    def flags(self) -> dict:
        return dict(FLAGS)

    @property
    def flag_text(self) -> dict:
        return dict(FLAG_TEXT)

    @property
    def average_limit(self) -> int:
        return Q16 << self.shift


def _samples(seconds: float, rate_hz: float, least: int) -> int:
    return max(least, int(math.floor(seconds * rate_hz + 0.5)))


def design_disturbance(spec, heading: HeadingDesign, sample_rate_hz: float) -> DisturbanceDesign:
    """spec: design.spec.DisturbanceSpec; the axis maps and atan2 come from the heading, the
    "auto" inclination from its declination design (the WMM's, when it has a location)."""
    time_constant = spec.smoothing_s * sample_rate_hz
    shift = 0 if time_constant < 1.0 else int(math.floor(math.log2(time_constant) + 0.5))
    shift = min(shift, MAX_SHIFT)
    if spec.inclination_deg is not None:
        inclination, source = int(math.floor(spec.inclination_deg / fx.LSB_DEG + 0.5)), "spec"
    elif heading.declination.inclination_deg is not None:
        inclination = int(math.floor(heading.declination.inclination_deg / fx.LSB_DEG + 0.5))
        source = f"WMM ({heading.declination.model}, {heading.declination.date})"
    else:
        inclination, source = INCLINATION_UNKNOWN, "unknown until set or learned"
    q16 = lambda f: int(math.floor(f * Q16 + 0.5))  # noqa: E731
    limit = Q16 << shift
    ranges = {
        "magnitude_squared": {"max": 3 * 32768 * 32768, "limit": 2**32 - 1, "type": "uint32_t"},
        "magnitude": {"max": NORM_MAX, "type": "uint16_t"},
        "product": {"max_abs": 32768 * 32768, "limit": 2**31 - 1, "type": "int32_t"},
        "dot_and_cross": {"max_abs": 3 * 32768 * 32768, "limit": 2**63 - 1, "type": "int64_t"},
        "dot_and_cross_magnitude": {"max": 3 * 32768 * 32768, "limit": 2**32 - 1, "type": "uint32_t",
                                    "note": "the reduction to 15 bits runs on these in 32 bits"},
        "reduced_squares": {"max": 3 * 32767 * 32767, "limit": 2**32 - 1, "type": "uint32_t"},
        "average": {"max_abs": limit + Q16 + 1, "limit": 2**31 - 1, "type": "int32_t",
                    "note": f"clamped to +-2^16 2^k = {limit} before each update"},
        "threshold_product": {"max": 65535 * Q16 + Q16 // 2, "limit": 2**32 - 1, "type": "uint32_t"},
        "learn_sums": {"max": LEARN_SUM_MAX + NORM_MAX, "limit": 2**32 - 1, "type": "uint32_t / int32_t",
                       "note": f"a learning whose sums are beyond {LEARN_SUM_MAX} (|B|, |a|) or "
                               f"+-{LEARN_INCL_MAX} (inclination) before a sample is corrupted: it ends"},
    }
    for name, r in ranges.items():
        value = r.get("max_abs", r.get("max"))
        if "limit" in r and value > r["limit"]:  # pragma: no cover - fixed by the constants above
            raise AssertionError(f"disturbance: {name} {value} overflows {r['type']}")
    perturbation = math.sqrt(1.0 + (math.sqrt(3.0) + 0.5) ** 2)
    bound = perturbation / (1 << (REDUCED_BITS - 1)) * at.K_LSB_PER_RAD + heading.atan2.bound_lsb
    return DisturbanceDesign(
        spec=spec, sample_rate_hz=sample_rate_hz, mag_map=heading.mag_map, accel_map=heading.accel_map,
        atan2=heading.atan2, shift=shift,
        enter_samples=_samples(spec.min_duration_s, sample_rate_hz, 1),
        release_samples=_samples(spec.release_s, sample_rate_hz, 1),
        hold_samples=_samples(spec.hold_s, sample_rate_hz, 0),
        field_enter_q16=q16(spec.field_tolerance), field_release_q16=q16(spec.field_tolerance * spec.release_ratio),
        accel_tolerance_q16=q16(spec.accel_tolerance),
        inclination_enter_lsb=int(math.floor(spec.inclination_tolerance_deg / fx.LSB_DEG + 0.5)),
        inclination_release_lsb=int(math.floor(spec.inclination_tolerance_deg * spec.release_ratio / fx.LSB_DEG
                                               + 0.5)),
        field_ref=spec.field_counts, gravity_ref=spec.gravity_counts, inclination_ref=inclination,
        inclination_source=source, inclination_bound_lsb=bound, ranges=ranges)


# --- the per-sample measurements (vectorised; they do not depend on the state) ----------------

def measurements(design: DisturbanceDesign, mag, acc) -> dict:
    """B, A, I and `valid` (m and a not zero) for (N, 3) int16 inputs, bit-exact with the C."""
    mag = np.asarray(mag, dtype=np.int64).reshape(-1, 3)
    acc = np.asarray(acc, dtype=np.int64).reshape(-1, 3)
    field = fx.sqrt_round(np.sum(mag * mag, axis=1))
    gravity = fx.sqrt_round(np.sum(acc * acc, axis=1))
    m = design.mag_map.apply(mag)
    d = -design.accel_map.apply(acc)
    dot = np.sum(m * d, axis=1)
    cross = np.cross(m, d)
    values = np.concatenate([dot[:, None], cross], axis=1)
    big = np.max(np.abs(values), axis=1)
    shift = np.maximum(fx.bit_length(big) - REDUCED_BITS, 0)
    reduced = fx.shift_toward_zero(values, shift[:, None])
    h = fx.sqrt_round(np.sum(reduced[:, 1:] ** 2, axis=1))
    angle = at.atan2_32_oracle(design.atan2, reduced[:, 0], h).astype(np.int64)
    inclination = np.where(angle > 32767, angle - 65536, angle)
    valid = np.any(mag != 0, axis=1) & np.any(acc != 0, axis=1)
    return {"field": field, "gravity": gravity, "inclination": inclination, "valid": valid}


def measurements_float64(design: DisturbanceDesign, mag, acc) -> dict:
    """The same quantities in float64 (degrees for the inclination): the error reference."""
    mag = np.asarray(mag, dtype=np.float64).reshape(-1, 3)
    acc = np.asarray(acc, dtype=np.float64).reshape(-1, 3)
    m = design.mag_map.apply(mag.astype(np.int64)).astype(np.float64)
    d = -design.accel_map.apply(acc.astype(np.int64)).astype(np.float64)
    dot = np.sum(m * d, axis=1)
    cross = np.linalg.norm(np.cross(m, d), axis=1)
    return {"field": np.linalg.norm(mag, axis=1), "gravity": np.linalg.norm(acc, axis=1),
            "inclination_deg": np.degrees(np.arctan2(dot, cross)), "scale": np.maximum(np.abs(dot), np.max(
                np.abs(np.cross(m, d)), axis=1))}


# --- the state machine ------------------------------------------------------------------------

@dataclass
class DisturbanceState:
    """The C state struct's fields, as Python ints."""
    field_ref: int
    gravity_ref: int
    inclination_ref: int
    field_enter: int = 0
    field_release: int = 0
    gravity_tolerance: int = 0
    field_avg: int = 0
    incl_avg: int = 0
    enter_count: int = 0
    release_count: int = 0
    started: bool = False
    incl_started: bool = False
    disturbed: bool = False
    learn_left: int = 0
    learn_count: int = 0
    learn_field: int = 0
    learn_gravity: int = 0
    learn_incl: int = 0


def initial_state(design: DisturbanceDesign) -> DisturbanceState:
    state = DisturbanceState(design.field_ref, design.gravity_ref, design.inclination_ref)
    set_reference(design, state, design.field_ref, design.gravity_ref, design.inclination_ref)
    return state


def set_reference(design: DisturbanceDesign, state: DisturbanceState, field: int, gravity: int,
                  inclination: int) -> None:
    """<prefix>_disturbance_set_reference: new reference, thresholds, a fresh start."""
    k = design.shift
    state.field_ref, state.gravity_ref, state.inclination_ref = int(field), int(gravity), int(inclination)
    state.field_enter = ((state.field_ref * design.field_enter_q16 + Q16 // 2) >> 16) << k
    state.field_release = ((state.field_ref * design.field_release_q16 + Q16 // 2) >> 16) << k
    state.gravity_tolerance = (state.gravity_ref * design.accel_tolerance_q16 + Q16 // 2) >> 16
    state.field_avg = state.incl_avg = 0
    state.enter_count = state.release_count = 0
    state.started = state.incl_started = state.disturbed = False


def learn(state: DisturbanceState, samples: int) -> None:
    """<prefix>_disturbance_learn: the means of the next `samples` valid samples become the
    reference (0 cancels)."""
    state.learn_left, state.learn_count = int(samples), 0
    state.learn_field = state.learn_gravity = state.learn_incl = 0


def _smooth(design: DisturbanceDesign, avg: int, deviation: int, started: bool) -> int:
    k = design.shift
    if not started:
        return deviation << k
    limit = design.average_limit
    avg = max(-limit, min(limit, avg))
    return avg + deviation - fx.round_shift(avg, k) if k else deviation


def _mean(total: int, count: int) -> int:
    return (total + count // 2) // count


def _count(count: int, hit: bool, end: int) -> int:
    """A run counter: 0 on a miss, one more on a hit until `end` (a count beyond it, only a
    corrupted state, stays where it is, as in the C)."""
    if not hit:
        return 0
    return count + 1 if count < end else count


def learning_corrupted(state: DisturbanceState) -> bool:
    """A learning state no run of the C reaches: the C ends such a learning (as learn(0))."""
    return (state.learn_left > LEARN_MAX or state.learn_count >= LEARN_MAX or state.learn_field > LEARN_SUM_MAX
            or state.learn_gravity > LEARN_SUM_MAX or abs(state.learn_incl) > LEARN_INCL_MAX)


def _mean_inclination(total: int, count: int) -> int:
    """The inclination sum's rounded mean as the C computes it: offset by 16384 n into
    uint32, divided, the quotient clamped to 32768. For a state a run reaches (|total| <=
    16384 n) this is the exact rounded mean; for an inconsistent one (sums within their
    bounds, a count they do not fit: corrupted memory) the 32-bit wrap and the clamp decide."""
    shifted = (total + RIGHT_ANGLE * count) % 2**32
    return min(((shifted + count // 2) % 2**32) // count, 2 * RIGHT_ANGLE) - RIGHT_ANGLE


def step(design: DisturbanceDesign, state: DisturbanceState, field: int, gravity: int, inclination: int,
         valid: bool) -> int:
    """One sample's update (the measurements given); returns the flags."""
    flags = 0
    if state.learn_left > 0:
        flags |= FLAGS["LEARNING"]
        if valid and learning_corrupted(state):
            learn(state, 0)
        elif valid:
            state.learn_field += field
            state.learn_gravity += gravity
            state.learn_incl += inclination
            state.learn_count += 1
            state.learn_left -= 1
            if state.learn_left == 0:
                n = state.learn_count
                set_reference(design, state, min(_mean(state.learn_field, n), 65535),
                              min(_mean(state.learn_gravity, n), 65535), _mean_inclination(state.learn_incl, n))
    k = design.shift
    state.field_avg = _smooth(design, state.field_avg, field - state.field_ref, state.started)
    state.started = True
    field_bad = abs(state.field_avg) > state.field_enter
    field_good = abs(state.field_avg) <= state.field_release
    known = -RIGHT_ANGLE <= state.inclination_ref <= RIGHT_ANGLE
    steady = valid and abs(gravity - state.gravity_ref) <= state.gravity_tolerance
    incl_bad, incl_good = False, not known
    if not known:
        flags |= FLAGS["NO_INCLINATION"]
    elif not steady:
        flags |= FLAGS["UNSTEADY"]
    else:
        state.incl_avg = _smooth(design, state.incl_avg, inclination - state.inclination_ref, state.incl_started)
        state.incl_started = True
        incl_bad = abs(state.incl_avg) > design.inclination_enter_lsb << k
        incl_good = abs(state.incl_avg) <= design.inclination_release_lsb << k
    if field_bad:
        flags |= FLAGS["FIELD"]
    if incl_bad:
        flags |= FLAGS["INCLINATION"]
    bad, good = field_bad or incl_bad, field_good and incl_good
    if not state.disturbed:
        state.enter_count = _count(state.enter_count, bad, design.enter_samples)
        if state.enter_count >= design.enter_samples:
            state.disturbed, state.release_count = True, 0
    else:
        state.release_count = _count(state.release_count, good, design.release_samples)
        if state.release_count >= design.release_samples:
            state.disturbed, state.enter_count = False, 0
    if state.disturbed:
        flags |= FLAGS["DISTURBED"]
    return flags


def disturbance_oracle(design: DisturbanceDesign, mag, acc, events: dict | None = None,
                       state: DisturbanceState | None = None) -> dict:
    """Bit-exact model of <prefix>_disturbance_update over (N, 3) int16 inputs, from the
    initial state (or `state`, updated in place). events: {sample index: ("reference",
    field, gravity, inclination) | ("learn", samples)}, applied before that sample."""
    meas = measurements(design, mag, acc)
    state = state if state is not None else initial_state(design)
    events = events or {}
    n = len(meas["field"])
    flags = np.zeros(n, dtype=np.int64)
    field_dev = np.zeros(n, dtype=np.int64)
    incl_dev = np.zeros(n, dtype=np.int64)
    k = design.shift
    for i in range(n):
        if i in events:
            kind, *args = events[i]
            if kind == "reference":
                set_reference(design, state, *args)
            else:
                learn(state, *args)
        flags[i] = step(design, state, int(meas["field"][i]), int(meas["gravity"][i]), int(meas["inclination"][i]),
                        bool(meas["valid"][i]))
        field_dev[i] = fx.round_shift(state.field_avg, k) if k else state.field_avg
        incl_dev[i] = (fx.round_shift(state.incl_avg, k) if k else state.incl_avg) if state.incl_started else 0
    inclination = np.where(meas["valid"], meas["inclination"], 0)
    return {"field": meas["field"], "gravity": meas["gravity"], "inclination": inclination,
            "field_deviation": field_dev, "inclination_deviation": incl_dev, "flags": flags}
