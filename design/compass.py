"""The compass pipeline: which filters run on each sensor's axes before calibration,
tilt compensation and heading, and what the step's status word says. Numbers live in
the kernels' own designs; this records the chain the spec asks for, how long it takes to
settle, the tilt limit and the status bits.

Evaluation period: when both chains end in a block filter of the same length N (the
thesis's block median-average, or the block mean), their outputs change only at a
block's last sample (and at every sample of the first block); the stages after the
filters then run on those steps only and the step returns its last output unchanged in
between (period N): they would compute the same values from the same inputs. The
stateful ones (the disturbance check, its durations and hold) count evaluations, and are
designed at the evaluation rate fs / N. Otherwise the period is 1: every step evaluates.

Status word (the step's return value, out->status; 0 = OK, every bit a reason not to
trust the heading):

    NOT_SETTLED   the chain has run fewer than settle_samples steps since init: the
                  filters' windows are not full (or the IIR's zero start has not decayed
                  below 1 LSB), and the disturbance check has not had its minimum duration
    CAL_INVALID   the calibration struct failed <prefix>_cal_params_check (checked once,
                  and again whenever its checksum field changes): it is not applied, the
                  field is used uncorrected
    DISTURBED     the disturbance detector reports a disturbance ([disturbance])
    TILT          tilt beyond compass.max_tilt_deg, or no gravity
    NO_HEADING    the heading is undefined (out->heading.status says why)
    HELD          the heading fields hold the last trusted heading (while DISTURBED, at
                  most disturbance.hold_s; [disturbance] with hold_s > 0)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .fir import FirDesign
from .iir import IirDesign
from .smoothing import SmoothingDesign

STATUS_BITS = {
    "NOT_SETTLED": 0x01,
    "CAL_INVALID": 0x02,
    "DISTURBED": 0x04,
    "TILT": 0x08,
    "NO_HEADING": 0x10,
    "HELD": 0x20,
}
STATUS_TEXT = {
    "NOT_SETTLED": "fewer steps since init than the settling length: the filters (and the disturbance check) "
                   "have not settled",
    "CAL_INVALID": "the calibration struct failed its check (version, checksum, ranges): not applied, the "
                   "field is used uncorrected",
    "DISTURBED": "magnetic disturbance: the field's magnitude or inclination is off its reference",
    "TILT": "tilt beyond the spec's max_tilt_deg (or no gravity)",
    "NO_HEADING": "the heading is undefined (out->heading.status says why)",
    "HELD": "the heading fields hold the last trusted heading (during a disturbance)",
}
IIR_SETTLE_LSB = 1.0          # the IIR has settled once its zero start moves the output < 1 LSB
IIR_SETTLE_MAX = 1 << 16


@dataclass(frozen=True)
class CompassDesign:
    mag_filters: tuple[str, ...]
    accel_filters: tuple[str, ...]
    settle_terms: tuple[tuple[str, int], ...] = ()   # (what, samples) in the order they add up
    settle_samples: int = 0
    max_tilt_deg: float = 180.0
    tilt_cos2_q16: int = 0          # round(cos^2(max tilt) 2^16)
    tilt_cos_negative: bool = False
    down_z: tuple[int, int] = (2, 1)  # (accelerometer index, sign) of body z
    disturbance: bool = False
    hold_samples: int = 0            # evaluations (every `period` steps)
    period: int = 1                  # steps between evaluations of the stages after the filters

    @property
    def status_bits(self) -> dict:
        """The bits this step can set, in C order."""
        bits = dict(STATUS_BITS)
        if self.settle_samples == 0:
            del bits["NOT_SETTLED"]
        if not self.disturbance:
            del bits["DISTURBED"], bits["HELD"]
        elif self.hold_samples == 0:
            del bits["HELD"]
        if not self.tilt_check:
            del bits["TILT"]
        return bits

    @property
    def status_text(self) -> dict:
        return {k: STATUS_TEXT[k] for k in self.status_bits}

    @property
    def tilt_check(self) -> bool:
        return self.max_tilt_deg < 180.0


def settling_samples(design) -> int:
    """Samples after init until a filter's output depends on a full window of real input:
    FIR taps - 1; a window filter N - 1 (it averages what it has until then); the limit
    filter 0 (it starts at its first sample); an IIR until the response to its zero start
    is below IIR_SETTLE_LSB for any input (32768 * sum of |h[n]| over the tail)."""
    if isinstance(design, FirDesign):
        return design.taps - 1
    if isinstance(design, SmoothingDesign):
        return design.window - 1   # the limit filter's window is 1
    if isinstance(design, IirDesign):
        from scipy.signal import sosfilt

        impulse = np.zeros(IIR_SETTLE_MAX)
        impulse[0] = 1.0
        h = np.abs(sosfilt(design.quantised_sos(), impulse))
        tail = np.cumsum(h[::-1])[::-1] * 32768.0      # tail[n] = 32768 * sum_{k >= n} |h[k]|
        below = np.nonzero(tail <= IIR_SETTLE_LSB)[0]
        if len(below) == 0:  # pragma: no cover - a stable design decays far sooner
            raise ValueError("IIR: the response to the zero start does not decay within 65536 samples")
        return int(below[0])
    raise TypeError(f"no settling length for {type(design).__name__}")


def chain_period(chains, designed) -> int:
    """Steps between new outputs of both filter chains: N when each ends in a block filter of
    the same N (in phase: both start at init), else 1 (some output may change every step)."""
    def last_period(chain) -> int:
        last = designed[chain[-1]] if chain else None
        return last.output_period if isinstance(last, SmoothingDesign) else 1
    periods = {last_period(chain) for chain in chains}
    return periods.pop() if len(periods) == 1 else 1


def evaluated_steps(n: int, period: int) -> np.ndarray:
    """Which of the first n steps evaluate the stages after the filters: every step of the
    first block (its outputs follow the samples so far) and each block's last step."""
    i = np.arange(n)
    return (i < period) | ((i + 1) % period == 0)


def evaluations_within(steps: int, period: int) -> int:
    """How many of the first `steps` steps evaluate: what <prefix>_compass_learn_reference
    needs to learn over them."""
    return int(evaluated_steps(steps, period).sum())


def next_evaluation(step: int, period: int) -> int:
    """The first step at or after `step` that evaluates (evaluated_steps)."""
    if step < period:
        return step
    return -(-(step + 1) // period) * period - 1


def design_compass(spec, designed=None) -> CompassDesign:
    """The chains of spec.compass; with the designed kernels (a mapping by family name) also
    the settling length, the tilt check and the disturbance hold."""
    chains = (tuple(spec.compass.mag_filters), tuple(spec.compass.accel_filters))
    if designed is None:
        return CompassDesign(*chains)
    terms, longest = [], 0
    for sensor, chain in zip(("mag", "accel"), chains):
        chain_terms = [(f"{sensor} {name}", settling_samples(designed[name])) for name in chain]
        total = sum(n for _, n in chain_terms)
        if total >= longest:
            terms, longest = chain_terms, total
    period = chain_period(chains, designed)
    disturbance = designed.get("disturbance")
    if disturbance is not None:
        terms.append(("disturbance minimum duration", disturbance.enter_samples * period))
    # the status is decided only on evaluating steps: settled from the first one at or after the sum
    total = sum(n for _, n in terms)
    wait = next_evaluation(total, period) - total
    if wait:
        terms.append(("the next evaluation", wait))
    tilt = spec.compass.max_tilt_deg
    cos = math.cos(math.radians(tilt))
    heading = designed["heading"]
    axis = heading.accel_map.index[2]
    sign = -heading.accel_map.sign[2]          # down = -accelerometer
    return CompassDesign(
        mag_filters=chains[0], accel_filters=chains[1], settle_terms=tuple(terms),
        settle_samples=sum(n for _, n in terms), max_tilt_deg=tilt,
        tilt_cos2_q16=int(math.floor(cos * cos * 65536 + 0.5)), tilt_cos_negative=cos < 0,
        down_z=(axis, sign), disturbance=disturbance is not None,
        hold_samples=disturbance.hold_samples if disturbance is not None else 0, period=period)


# --- bit-exact models of the step's own decisions (the kernels have theirs) -----------------

def tilt_oracle(design: CompassDesign, accel) -> np.ndarray:
    """compass_tilted() for (N, 3) int16 filtered accelerometer samples."""
    a = np.asarray(accel, dtype=np.int64).reshape(-1, 3)
    axis, sign = design.down_z
    dz = sign * a[:, axis]
    d2 = np.sum(a * a, axis=1)
    lhs = dz * dz * 65536
    rhs = design.tilt_cos2_q16 * d2
    rule = (dz < 0) & (lhs > rhs) if design.tilt_cos_negative else (dz < 0) | (lhs < rhs)
    return (d2 == 0) | rule


def status_oracle(design: CompassDesign, heading: dict, accel_filtered, cal_valid: bool,
                  disturbance_flags=None, declination_offset: int = 0, field_flags: int = 0x06,
                  disturbed_flag: int = 0x01, steps=None) -> dict:
    """The status word of every evaluation from init, and the heading fields after the
    hold: heading is heading_oracle's output, disturbance_flags the detector's per
    evaluation (None without [disturbance]); field_flags / disturbed_flag the detector's
    FIELD|INCLINATION and DISTURBED bits; steps the step index of each evaluation (default:
    every step, 0, 1, ...)."""
    bits = STATUS_BITS
    n = len(heading["status"])
    steps = np.arange(n) if steps is None else np.asarray(steps)
    status = np.where(steps < design.settle_samples, bits["NOT_SETTLED"], 0).astype(np.int64)
    if not cal_valid:
        status |= bits["CAL_INVALID"]
    status |= np.where(np.asarray(heading["status"]) != 0, bits["NO_HEADING"], 0)
    if design.tilt_check:
        status |= np.where(tilt_oracle(design, accel_filtered), bits["TILT"], 0)
    magnetic = np.asarray(heading["magnetic"], dtype=np.int64).copy()
    true = np.asarray(heading["true_heading"], dtype=np.int64).copy()
    if disturbance_flags is not None:
        flags = np.asarray(disturbance_flags, dtype=np.int64)
        held, held_valid, count = 0, False, 0
        for i in range(n):
            if flags[i] & disturbed_flag:
                status[i] |= bits["DISTURBED"]
                if design.hold_samples and held_valid and count < design.hold_samples:
                    count += 1
                    magnetic[i] = held
                    true[i] = (held + declination_offset) & 0xFFFF
                    status[i] |= bits["HELD"]
            elif design.hold_samples:
                count = 0
                if status[i] == 0 and not flags[i] & field_flags:
                    held, held_valid = int(magnetic[i]), True
    return {"status": status, "magnetic": magnetic, "true_heading": true}
