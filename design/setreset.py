"""Set/reset of AMR bridges (HMC1021/1022 and the like), in integers, with its bounds.

An AMR bridge's output is offset + s * sensitivity * field, where s = +1 after a *set*
pulse on its strap and s = -1 after a *reset* pulse (the pulse flips the film's
magnetisation, and with it the sign of the sensitivity, not the offset). From a reading
S taken after a set pulse and a reading R taken after a reset pulse of the same field:

    field  = (S - R) / 2        offset = (S + R) / 2

Sign convention (the library's definition): the *set* reading is the one whose sign is
the sensor axis the spec's [heading] mag_axes was written for, i.e. S = +field + offset.
If a strap driver is wired the other way round, every field comes out negated (a heading
180 degrees off): swap the two arguments (or the pulses). Check on the bench: point the
sensor's +x axis north, level: after a set pulse x must read above the offset.

Integer arithmetic (the C; the *_model functions below are its bit-exact models):

  split   field = trunc((S - R) / 2) (C division: toward zero), offset = S - field, so
          field + offset = S exactly, |field - (S - R)/2| <= 1/2 and |offset - (S + R)/2|
          <= 1/2 (0 when S - R is even); offset lies between S and R; both always fit int16.
  update  the running offset estimate per axis, O in Q14 counts (int32): the first pair
          sets O = U, every later one O += round_shift(U - O, k), with U = (S + R) 2^13
          the pair's offset in Q14, exact (|U| <= 2^29). O stays between the smallest and
          the largest U seen (|round_shift(e, k)| <= |e| for k >= 1), so |U - O| <= 2^30:
          int32 throughout. k = 0 keeps the last pair's offset.
  correct a sample read between pulses, after a set (+) or a reset (-) pulse (bit 0 of
          the polarity argument):
          field = sat16(round_shift(+-(raw 2^14 - O), 14)) (|raw 2^14 - O| <= 2^30).

Bounds (stated in the header and the manifest, tested):
  - rounding of the estimate: |O / 2^14 - E| <= 2^(k-1) / 2^14 counts, E the exact
    exponential average of the pair offsets (e_n = (1 - 2^-k) e_(n-1) + rho_n, |rho| <= 1/2);
  - tracking: if the true offset moves by at most D counts from one pair to the next,
    |E - true| <= D (2^k - 1) at a pulse and <= D 2^k up to the next one (D =
    max_drift_counts_per_s * pulse_interval / rate_hz);
  - noise: the estimate's variance is the pair offset's variance (a reading's / 2) times
    2^-k / (2 - 2^-k) = 1 / (2^(k+1) - 1).
A state whose estimate is outside +-2^29 (corrupted RAM) restarts from the next pair, and
the correction clamps it first: defined for every state.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import fixedpoint as fx
from .spec import SetResetSpec

FRAC_BITS = 14                               # the estimate's Q format (counts)
PAIR_SCALE = 1 << (FRAC_BITS - 1)            # U = (S + R) 2^13 = (S + R) / 2 in Q14
ESTIMATE_LIMIT = 1 << 29                     # |U| <= 2^29; a larger |O| is a corrupted state
PAIRS_MAX = 0xFFFFFFFF                       # the pair counter saturates
POLARITY = {"SET": 0, "RESET": 1}            # C macros <PREFIX>_SETRESET_SET / _RESET


@dataclass(frozen=True)
class SetResetDesign:
    spec: SetResetSpec
    sample_rate_hz: float
    frac_bits: int
    estimate_shift: int
    drift_per_pair_counts: float      # D: the spec's drift over one pulse interval
    rounding_bound_counts: float      # |estimate - exact average|
    tracking_bound_counts: float      # |exact average - true offset|, up to the next pulse
    correction_bound_counts: float    # everything: |corrected field - true field| without noise
    noise_gain: float                 # estimate variance / pair-offset variance
    ranges: dict

    @property
    def pulse_interval(self) -> int:
        return self.spec.pulse_interval

    @property
    def polarity_codes(self) -> dict:
        return dict(POLARITY)


def design_setreset(spec: SetResetSpec, sample_rate_hz: float) -> SetResetDesign:
    k = spec.estimate_shift
    drift = spec.max_drift_counts_per_s * spec.pulse_interval / sample_rate_hz
    rounding = (2.0 ** (k - 1) if k else 0.0) / (1 << FRAC_BITS)
    tracking = drift * (1 << k)
    ranges = {
        "pair_offset_q14": {"max_abs": ESTIMATE_LIMIT, "type": "int32_t", "note": "(S + R) 2^13, exact"},
        "estimate_q14": {"max_abs": ESTIMATE_LIMIT, "type": "int32_t",
                         "note": "between the smallest and largest pair offset; clamped if corrupted"},
        "difference_q14": {"max_abs": 2 * ESTIMATE_LIMIT, "limit": 2**31 - 1, "type": "int32_t"},
        "sample_q14": {"max_abs": 32768 << FRAC_BITS, "type": "int32_t"},
    }
    for name, r in ranges.items():
        if "limit" in r and r["max_abs"] + (1 << (FRAC_BITS - 1)) > r["limit"]:  # pragma: no cover - fixed
            raise AssertionError(f"setreset: {name} overflows {r['type']}")
    return SetResetDesign(spec=spec, sample_rate_hz=sample_rate_hz, frac_bits=FRAC_BITS, estimate_shift=k,
                          drift_per_pair_counts=drift, rounding_bound_counts=rounding,
                          tracking_bound_counts=tracking, correction_bound_counts=0.5 + rounding + tracking,
                          noise_gain=1.0 / ((1 << (k + 1)) - 1), ranges=ranges)


# --- bit-exact models of the C ------------------------------------------------------------

def _trunc_half(d: np.ndarray) -> np.ndarray:
    """d / 2 as C99 integer division: toward zero."""
    return np.where(d < 0, -((-d) // 2), d // 2)


def split_model(set_reading, reset_reading) -> tuple[np.ndarray, np.ndarray]:
    """(field, offset) of <prefix>_setreset_split, for (..., 3) int16 readings."""
    s = np.asarray(set_reading, dtype=np.int64)
    r = np.asarray(reset_reading, dtype=np.int64)
    field = _trunc_half(s - r)
    return field.astype(np.int16), fx.saturate16(s - field).astype(np.int16)


@dataclass
class SetResetState:
    """Model of <prefix>_setreset_state_t."""

    offset_q: list                    # 3 x int32, Q14 counts
    pairs: int = 0


def init_model() -> SetResetState:
    return SetResetState([0, 0, 0], 0)


def _valid(o: int) -> bool:
    return -ESTIMATE_LIMIT <= o <= ESTIMATE_LIMIT


def update_model(design: SetResetDesign, state: SetResetState, set_reading, reset_reading) -> np.ndarray:
    """<prefix>_setreset_update on one pair (state updated in place); returns the pair's field."""
    s = [int(v) for v in set_reading]
    r = [int(v) for v in reset_reading]
    k = design.estimate_shift
    for i in range(3):
        u = (s[i] + r[i]) * PAIR_SCALE
        o = state.offset_q[i]
        if state.pairs == 0 or not _valid(o) or k == 0:
            o = u
        else:
            o = o + int(fx.round_shift(u - o, k))
        state.offset_q[i] = o
    state.pairs = min(state.pairs + 1, PAIRS_MAX)
    return split_model(s, r)[0]


def _clamped(o: int) -> int:
    return max(-ESTIMATE_LIMIT, min(ESTIMATE_LIMIT, int(o)))


def offset_model(state: SetResetState) -> np.ndarray:
    """<prefix>_setreset_offset: the estimate rounded to counts."""
    return np.array([fx.saturate16(fx.round_shift(_clamped(o), FRAC_BITS)) for o in state.offset_q], np.int16)


def correct_model(state: SetResetState, raw, polarity: int) -> np.ndarray:
    """<prefix>_setreset_correct of (N, 3) or (3,) samples read with `polarity` (bit 0: 0 set, 1 reset)."""
    raw = np.asarray(raw, dtype=np.int64)
    o = np.array([_clamped(v) for v in state.offset_q], dtype=np.int64)
    d = raw * (1 << FRAC_BITS) - o
    if polarity & POLARITY["RESET"]:
        d = -d
    return fx.saturate16(fx.round_shift(d, FRAC_BITS)).astype(np.int16)


def setreset_oracle(design: SetResetDesign, events) -> list[np.ndarray]:
    """The C driven by a sequence of events from init: ("pair", set, reset) -> the pair's
    field; ("sample", raw, polarity) -> the corrected field; ("offset",) -> the estimate."""
    state = init_model()
    out = []
    for event in events:
        if event[0] == "pair":
            out.append(update_model(design, state, event[1], event[2]))
        elif event[0] == "sample":
            out.append(correct_model(state, event[1], event[2]))
        else:
            out.append(offset_model(state))
    return out


# --- float references -------------------------------------------------------------------

def exact_average(design: SetResetDesign, pair_offsets) -> np.ndarray:
    """The exponential average the estimate rounds, in exact (float64) arithmetic: (n, 3)."""
    a = 2.0 ** -design.estimate_shift
    offsets = np.asarray(pair_offsets, dtype=float)
    out = np.empty_like(offsets)
    for n, u in enumerate(offsets):
        out[n] = u if n == 0 else out[n - 1] + a * (u - out[n - 1])
    return out
