"""Zero-input limit cycles of one quantised recursive section, checked exhaustively.

A section's state is (v[n-1], v[n-2]) (v[n-1] for a first-order section); with zero
input it evolves as

    v[n] = Q(-(a1 v[n-1] + a2 v[n-2]) / 2^c)        (integers; Q the C's state quantiser)

Q makes an error |e| <= emax (1/2 rounding to nearest, 1 toward zero), so along any
periodic orbit v = e / A(z) exactly, and every linear functional f of the state obeys
|f(v)| <= emax ||F(z)/A(z)||_1. Three functionals bound the region every orbit lies in:

    |v[n-1]|, |v[n-2]| <= emax ||1/A||_1              (the box)
    |v[n-1] - v[n-2]|  <= emax ||(1 - z^-1)/A||_1     (small when the poles are near z = 1)
    |v[n-1] + v[n-2]|  <= emax ||(1 + z^-1)/A||_1     (small near z = -1)

Near z = 1, where the box is wide (||1/A||_1 ~ 1/A(1)), the region is a thin strip along
the diagonal: 1.4 million states for the slowest section of an order-8 low-pass at
0.5 % of fs, where the box holds 45 million. One LSB of margin is added to every bound.

The check: the successor of every state of the region is computed once (leaving the
region counts as a sink: no periodic orbit leaves it), then the successor map is
composed with itself j times (pointer doubling) until 2^j exceeds the number of states.
Every path has then either left the region or entered its cycle, so the images are
exactly the sink and the periodic states: the section is free of zero-input limit cycles
iff the only periodic state is 0. Work O(N log N) for N states, bounded by
MAX_REGION_STATES (a larger region is reported as not checked, never as passed).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import fixedpoint as fx

# Largest error each state quantiser makes, in LSB of the state.
QUANTISER_ERROR = {"nearest": 0.5, "toward_zero": 1.0}
# Budget of one check (states of the region).
MAX_REGION_STATES = 8_000_000
# Impulse-response samples summed exactly by the norms (grown for slow poles).
MIN_NORM_SAMPLES = 1024
MAX_NORM_SAMPLES = 1 << 17


@dataclass(frozen=True)
class LimitCycleCheck:
    """The outcome of one check: free is True only when it ran and the only periodic
    state is 0; run is False when the region exceeded the budget."""

    quantiser: str
    run: bool
    free: bool
    bounds: tuple[tuple[str, int], ...]   # (functional, largest |value|) of the region
    region_states: int
    path_steps: int                       # every path was followed this many steps
    cycle_state: tuple[int, ...] | None   # a state of a nonzero periodic orbit
    cycle_period: int | None
    note: str = ""

    def as_dict(self) -> dict:
        return {"quantiser": self.quantiser, "run": self.run, "free": self.free,
                "region_bounds": {name: b for name, b in self.bounds}, "region_states": self.region_states,
                "path_steps": self.path_steps,
                "cycle_state": list(self.cycle_state) if self.cycle_state else None,
                "cycle_period": self.cycle_period, "note": self.note}


def quantise(acc, c: int, quantiser: str):
    """The C's state quantiser on int64 arrays or Python ints: acc / 2^c rounded."""
    if quantiser == "nearest":
        return fx.round_shift(acc, c)
    return fx.shift_toward_zero(acc, c)


def norm_samples(a) -> int:
    """Impulse-response samples that hold all but a negligible part of the response of a
    filter with denominator a (fx.l1_norm bounds the rest rigorously anyway)."""
    radius = float(np.max(np.abs(np.roots(np.asarray(a, float))))) if len(a) > 1 else 0.0
    if radius <= 0.0:
        return MIN_NORM_SAMPLES
    needed = int(np.ceil(np.log(1e-12) / np.log(min(radius, 1.0 - 1e-12))))
    return int(min(MAX_NORM_SAMPLES, max(MIN_NORM_SAMPLES, 1 << int(np.ceil(np.log2(needed))))))


def l1(b, a) -> float:
    """fx.l1_norm with enough samples for the poles of a."""
    return fx.l1_norm(b, a, norm_samples(a))


def region_bounds(a_int, c: int, quantiser: str) -> tuple[tuple[str, int], ...]:
    """The functionals' bounds (margin included) of the region every periodic orbit lies in."""
    emax = QUANTISER_ERROR[quantiser]
    a_q = np.r_[1.0, np.asarray(a_int, float) / float(1 << c)]
    if np.max(np.abs(np.roots(a_q))) >= 1.0:
        raise ValueError("unstable section: no limit-cycle region")
    box = int(np.floor(emax * l1([1.0], a_q))) + 1
    if len(a_int) == 1:
        return (("v1", box),)
    diff = int(np.floor(emax * l1([1.0, -1.0], a_q))) + 1
    total = int(np.floor(emax * l1([1.0, 1.0], a_q))) + 1
    return (("v1", box), ("v2", box), ("v1-v2", diff), ("v1+v2", total))


def trivial_orbit(a_int, c: int, quantiser: str) -> tuple[tuple[int, ...], int] | None:
    """An orbit of period 1 or 2 through +-1 LSB (the dead band of rounding near z = 1 or
    z = -1), found without building the region; None if there is none."""
    starts = [(1,), (-1,)] if len(a_int) == 1 else [(1, 1), (-1, -1), (1, -1), (-1, 1)]
    for start in starts:
        state = start
        for period in (1, 2):
            new = int(quantise(-sum(int(a) * v for a, v in zip(a_int, state)), c, quantiser))
            state = (new, *state[:-1])
            if state == start:
                return start, period
    return None


def check_section(a_int, c: int, quantiser: str) -> LimitCycleCheck:
    """The exhaustive zero-input check of a section with integer denominator
    2^c + a1 z^-1 (+ a2 z^-2). Cached: the same section appears in every candidate
    order of a cascade."""
    key = (tuple(int(v) for v in a_int), int(c), quantiser)
    if key not in _CACHE:
        _CACHE[key] = _run(*key)
    return _CACHE[key]


def region_states(a_int, c: int, quantiser: str) -> int:
    """How many states check_section would examine (to plan and report the work)."""
    bounds = region_bounds(a_int, c, quantiser)
    return _region(bounds).size


_CACHE: dict = {}


def _region(bounds):
    return _Line(bounds[0][1]) if len(bounds) == 1 else _Strip(bounds[0][1], bounds[2][1], bounds[3][1])


def _run(a_int: tuple[int, ...], c: int, quantiser: str) -> LimitCycleCheck:
    bounds = region_bounds(a_int, c, quantiser)
    trivial = trivial_orbit(a_int, c, quantiser)
    if trivial is not None:
        return LimitCycleCheck(quantiser, True, False, bounds, 0, 0, trivial[0], trivial[1],
                               "an orbit through +-1 LSB, found without the region")
    region = _region(bounds)
    size = region.size
    if size > MAX_REGION_STATES:
        return LimitCycleCheck(quantiser, False, False, bounds, size, 0, None, None,
                               f"region of {size} states exceeds the budget of {MAX_REGION_STATES}")
    states = region.states()
    acc = sum(np.int64(a) * v for a, v in zip(a_int, states))
    succ = region.index(quantise(-acc, c, quantiser), *states[:-1])
    # `size` is the sink "left the region"; it and the zero state map to themselves.
    succ = np.r_[np.where(succ < 0, size, succ), size].astype(np.int32)
    zero = int(region.index(*(np.zeros(1, np.int64) for _ in states))[0])
    jump, steps = succ, 1
    while steps <= size:
        jump = jump[jump]
        steps *= 2
    ends = np.unique(jump)
    periodic = ends[(ends != size) & (ends != zero)]
    if periodic.size == 0:
        return LimitCycleCheck(quantiser, True, True, bounds, size, steps, None, None)
    k = int(periodic[0])
    period, j = 1, int(succ[k])
    while j != k:
        period, j = period + 1, int(succ[j])
    return LimitCycleCheck(quantiser, True, False, bounds, size, steps, tuple(int(s[k]) for s in states), period)


class _Line:
    """The states v1 with |v1| <= box, numbered from -box."""

    def __init__(self, box: int):
        self.box = box
        self.size = 2 * box + 1

    def states(self):
        return (np.arange(-self.box, self.box + 1, dtype=np.int64),)

    def index(self, v1):
        return np.where(np.abs(v1) <= self.box, v1 + self.box, -1)


class _Strip:
    """The integer states (v1, v2) with |v1|, |v2| <= box, |v1 - v2| <= diff and
    |v1 + v2| <= total, numbered row by row (v1 ascending, then v2); index() maps states
    to their numbers, -1 outside."""

    def __init__(self, box: int, diff: int, total: int):
        self.box = box
        rows = np.arange(-box, box + 1, dtype=np.int64)
        self.lo = np.maximum.reduce([np.full_like(rows, -box), rows - diff, -total - rows])
        self.hi = np.minimum.reduce([np.full_like(rows, box), rows + diff, total - rows])
        self.counts = np.maximum(self.hi - self.lo + 1, 0)
        self.start = np.r_[0, np.cumsum(self.counts)[:-1]]
        self.size = int(self.counts.sum())

    def states(self):
        rows = np.arange(-self.box, self.box + 1, dtype=np.int64)
        v1 = np.repeat(rows, self.counts)
        offset = np.repeat(self.lo - self.start, self.counts)
        return v1, np.arange(self.size, dtype=np.int64) + offset

    def index(self, v1, v2):
        row = v1 + self.box
        ok = (row >= 0) & (row <= 2 * self.box)
        row = np.where(ok, row, 0)
        lo, hi = self.lo[row], self.hi[row]
        ok &= (v2 >= lo) & (v2 <= hi)
        return np.where(ok, self.start[row] + (v2 - lo), -1)


def steps_to_zero(a_int, c: int, quantiser: str) -> int | None:
    """The longest path to the zero state among the region's states that reach it
    without leaving the region (binary lifting over the successor map); None when the
    section is not limit-cycle free or the region is over the budget."""
    check = check_section(a_int, c, quantiser)
    if not check.free:
        return None
    region = _region(check.bounds)
    states = region.states()
    acc = sum(np.int64(a) * v for a, v in zip(a_int, states))
    size = region.size
    succ = region.index(quantise(-acc, c, quantiser), *states[:-1])
    succ = np.r_[np.where(succ < 0, size, succ), size].astype(np.int32)
    zero = int(region.index(*(np.zeros(1, np.int64) for _ in states))[0])
    tables = [succ]
    while (1 << len(tables)) <= size:
        tables.append(tables[-1][tables[-1]])
    reaches = tables[-1] == zero
    current = np.arange(size + 1, dtype=np.int32)
    steps = np.zeros(size + 1, dtype=np.int64)
    # Greedy from the longest jump down: take a jump whenever it does not reach zero
    # (zero is absorbing, so "reached by step m" is monotone in m).
    for j in range(len(tables) - 1, -1, -1):
        target = tables[j][current]
        move = target != zero
        current = np.where(move, target, current)
        steps = np.where(move, steps + (1 << j), steps)
    steps = np.where(current == zero, 0, steps + 1)
    return int(steps[reaches].max())


def entry_steps(a_q, state_bound: float) -> int:
    """Zero-input samples after which the free response of a section started from any
    state with |v| <= state_bound stays below 1/2 LSB in every region functional, so the
    state stays inside the region (whose bounds carry one LSB of margin): the smallest n
    with 2 state_bound sup_{m>=n} ||C^m||_F < 1/2 (|f(C^m s)| <= sqrt(2) ||C^m||_F |s| and
    |s| <= sqrt(2) state_bound), C the companion matrix. The sup over m >= n is at most
    the largest norm of the N0 powers from n on, once ||C^N0||_F <= 1/2 halves every
    later block (the Frobenius norm is submultiplicative)."""
    a_q = np.asarray(a_q, float)
    order = len(a_q) - 1
    companion = np.zeros((order, order))
    companion[0, :] = -a_q[1:]
    companion[1:, :-1] = np.eye(order - 1)
    norms = []
    power = np.eye(order)
    block = None
    limit = 0.5 / (2.0 * max(state_bound, 1.0))
    for m in range(1 << 20):
        norms.append(float(np.sqrt(np.sum(power * power))))
        if block is None and norms[-1] <= 0.5 and m > 0:
            block = m
        if block is not None and len(norms) >= block and max(norms[-block:]) < limit:
            return len(norms) - block
        power = power @ companion
    raise ValueError("free response decays too slowly")
