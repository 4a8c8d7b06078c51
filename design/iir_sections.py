"""What every IIR structure shares: sections of a cascade, how poles and zeros are paired
into them, and the proof of a quantised cascade (state bounds, error terms, noise).

A quantised cascade is a list of sections, each an integer recursion in "node units"

    acc_i = sum_j b_int[j] u[n-j] - sum_j a_int[j] v[n-1-j]        (u: the node before)
    v_i   = Q(acc_i / 2^c_i)                                        (|error| <= e_i)

and the output is taken from the last accumulator at full precision,
y = round(scale * acc_last / 2^c_last) (scale a power of two). In exact arithmetic the node
values are the quantised transfer functions applied to the input; the roundings add
e_j-bounded sequences, each reaching node i through (1/A_j) prod_{j<k<=i} B_k/A_k and the
output through the same times scale (the last one through (A_last - 1)/A_last: the output
is formed before the last rounding). Every norm is computed in cascade form
(cascade_norms), never as one expanded polynomial.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from . import fixedpoint as fx
from .cascade_norms import cascade_impulse, cascade_l1, samples_for
from .limit_cycles import QUANTISER_ERROR, LimitCycleCheck

# Largest |normalised numerator coefficient| kept as an exact integer pattern.
PATTERN_LIMIT = 8
# Up to this many sections every order is designed and proven (4! = 24 candidates);
# longer cascades try a few structured orders (see candidate_orders).
EXHAUSTIVE_SECTIONS = 4


@dataclass(frozen=True)
class IirSection:
    order: int                        # 1 or 2 (number of poles)
    pattern: tuple[int, ...] | None   # exact integer numerator shape, or None
    quantiser: str                    # state rounding: "nearest" or "toward_zero"
    gain_int: int | None              # numerator = gain_int * 2^gain_shift * pattern (when pattern)
    gain_shift: int                   # power of two of the numerator gain (q31's first section)
    numerator: str                    # how the C evaluates it: sum, split, terms, general, differenced
    numerator_multiplies: int
    differenced: bool                 # numerator = (1 - z^-1) * rest (the complementary form's first section)
    rest_int: tuple[int, ...]         # the numerator's rest when differenced, else ()
    b_int: tuple[int, ...]            # numerator integers, Q(c) (what the analysis uses)
    a_int: tuple[int, ...]            # a1[, a2] integers, Q(c), scipy sign: 1 + a1 z^-1 + a2 z^-2
    frac_bits: int                    # c
    b_float: tuple[float, ...]        # the real numerator these integers approximate
    a_float: tuple[float, ...]
    node_exponent: int                # the node holds 2^node_exponent times its DC-normalised value
    state_limit: int                  # largest |state| the C may store (word size or its consumer's sum)
    state_bound: float                # proven sup |v| (before any saturation) over all inputs
    acc_max_abs: int                  # proven sup |acc| incl. rounding constant, reachable states
    acc_max_any: int                  # sup |acc| for any stored state words (defined behaviour)
    limit_cycle: LimitCycleCheck

    @property
    def b_q(self) -> np.ndarray:
        return np.asarray(self.b_int, float) / float(1 << self.frac_bits)

    @property
    def a_q(self) -> np.ndarray:
        return np.r_[1.0, np.asarray(self.a_int, float) / float(1 << self.frac_bits)]

    @property
    def limit_cycle_free(self) -> bool:
        return self.limit_cycle.free

    @property
    def limit_cycle_box(self) -> int:
        """|v| <= box holds every zero-input periodic orbit."""
        return self.limit_cycle.bounds[0][1] - 1


@dataclass(frozen=True)
class Shape:
    """One section of the float design: numerator = b0 * shape, denominator a (a0 = 1)."""

    b0: float
    shape: np.ndarray
    pattern: tuple[int, ...] | None
    a: np.ndarray
    differenced: bool = False        # shape = (1 - z^-1) * rest, the factor kept exact
    rest: np.ndarray | None = None


def pair_sections(z, p, k) -> np.ndarray:
    """Second-order sections (first-order for a lone real pole), overall gain k in the
    first section. Pole groups nearest the unit circle pick their zeros first; a
    first-order section keeps one zero. scipy's order: the section nearest the circle last."""
    z = list(np.asarray(z, complex))
    complex_poles = sorted([q for q in p if q.imag > 1e-12], key=lambda q: 1.0 - abs(q))
    real_poles = sorted([q.real for q in p if abs(q.imag) <= 1e-12], key=lambda q: 1.0 - abs(q))
    groups = [[q, np.conj(q)] for q in complex_poles]
    groups += [real_poles[i:i + 2] for i in range(0, len(real_poles), 2)]
    groups.sort(key=lambda g: 1.0 - max(abs(q) for q in g))
    rows = []
    for group in groups:
        chosen = []
        while len(chosen) < len(group) and z:
            target = group[len(chosen) % len(group)]
            nearest = min(range(len(z)), key=lambda i: abs(z[i] - target))
            zero = z.pop(nearest)
            chosen.append(zero)
            if abs(zero.imag) > 1e-12:  # keep conjugate zero pairs together
                mate = min(range(len(z)), key=lambda i: abs(z[i] - np.conj(zero)))
                chosen.append(z.pop(mate))
        b = np.real(np.poly(chosen)) if chosen else np.array([1.0])
        a = np.real(np.poly(group))
        rows.append(np.r_[b, np.zeros(3 - len(b)), a, np.zeros(3 - len(a))])
    if z:
        raise ValueError("more zeros than poles: not a realisable low-pass cascade")
    sos = np.array(rows[::-1])
    sos[0, :3] *= k
    return sos


def section_shape(row) -> Shape:
    """The numerator normalised to b0 = 1 with its gain b0, its exact pattern (small
    integers, e.g. Butterworth's 1 2 1 and 1 1) or None, and the denominator."""
    b = np.trim_zeros(np.asarray(row[:3], float), "b")
    a = np.trim_zeros(np.asarray(row[3:], float), "b")
    b0 = b[0]
    shape = b / b0
    rounded = np.round(shape)
    pattern = None
    if np.all(np.abs(shape - rounded) < 1e-9) and np.all(np.abs(rounded) <= PATTERN_LIMIT):
        pattern = tuple(int(v) for v in rounded)
        shape = rounded
    return Shape(b0, shape, pattern, a)


def candidate_orders(count: int, first: int | None = None) -> list[tuple[int, ...]]:
    """Section orders to design (sections arrive sorted by rising pole radius); with
    `first`, only orders that run that section first."""
    if count <= EXHAUSTIVE_SECTIONS:
        orders = list(itertools.permutations(range(count)))
    else:
        rising = list(range(count))
        # rising Q, falling Q, and the highest-Q section placed at each position
        found = [rising, rising[::-1]]
        for position in range(count - 1):
            rest = rising[:-1]
            found.append(rest[:position] + [count - 1] + rest[position:])
        if first is not None:
            found += [[first] + [i for i in order if i != first] for order in list(found)]
        orders = list(dict.fromkeys(tuple(o) for o in found))
    return [o for o in orders if first is None or o[0] == first]


# --- the proof of a quantised cascade ---------------------------------------------------

def section_pairs(sections) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(s["b_q"], s["a_q"]) for s in sections]


def prove(sections: list[dict], output_scale: float, state_amplitude: float = fx.FULL_SCALE) -> dict:
    """Bounds of every node and of the output error for a quantised cascade.

    sections: dicts with b_q, a_q (node units) and quantiser; output_scale: y = scale *
    (last accumulator / 2^c_last). Returns the state bounds (input amplitude 32768), the
    rounding term of the output error (with the output's own 0.5) and without it
    (`internal`), the white-noise rms and noise gain, and each error path's L1 norm."""
    count = len(sections)
    pairs = section_pairs(sections)
    errors = [QUANTISER_ERROR[s["quantiser"]] for s in sections]
    state_bounds = []
    for i in range(count):
        bound = state_amplitude * cascade_l1(pairs[: i + 1])
        bound += sum(errors[j] * cascade_l1([(np.array([1.0]), pairs[j][1])] + pairs[j + 1: i + 1])
                     for j in range(i + 1))
        state_bounds.append(bound)
    paths = [[(np.array([1.0]), pairs[j][1])] + pairs[j + 1:] for j in range(count - 1)]
    last_a = pairs[-1][1]
    paths.append([(last_a - np.r_[1.0, np.zeros(len(last_a) - 1)], last_a)])
    l1 = [output_scale * cascade_l1(path) for path in paths]
    l2sq = []
    for path in paths:
        h = cascade_impulse(path, samples_for(path))
        l2sq.append(output_scale ** 2 * float(np.sum(h * h)))
    internal = float(sum(e * n for e, n in zip(errors, l1)))
    return {
        "state_bounds": state_bounds,
        "internal_rounding": internal,          # what the state roundings add at the output
        "rounding_error": internal + 0.5,       # + the output rounding itself
        "path_l1": l1,
        "noise_gain": float(sum(l2sq)),
        # White-noise model: a rounding error uniform over its range has variance e^2/3
        # (1/12 LSB^2 for rounding to nearest); the output rounding adds 1/12.
        "noise_rms": float(np.sqrt(sum(e * e / 3.0 * g for e, g in zip(errors, l2sq)) + 1.0 / 12.0)),
    }


def quantised_pairs(sections, output_scale: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """The quantised cascade as (b, a) pairs, the output scale folded into the last."""
    pairs = [(np.asarray(s.b_q, float), np.asarray(s.a_q, float)) for s in sections]
    b, a = pairs[-1]
    pairs[-1] = (b * output_scale, a)
    return pairs


def pairs_to_sos(pairs) -> np.ndarray:
    rows = []
    for b, a in pairs:
        if len(b) > 3 or len(a) > 3:
            raise ValueError("a section longer than second order has no sos row")
        rows.append(np.r_[b, np.zeros(3 - len(b)), a, np.zeros(3 - len(a))])
    return np.array(rows)
