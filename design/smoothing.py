"""The thesis's software filters (section 4.2.5) as exact integer kernels.

All six work on int16 samples and round to nearest (ties toward +inf) where they
divide, so each is within 0.5 LSB of its exact (rational) result; the limit filter is
exact, and so is the median of an odd window once the window is full. Until a window has seen N samples it works on the
samples seen so far (no zero-filled start-up transient: a compass must not read 0
after power-up).

- limit: y[n] = x[n] if |x[n] - y[n-1]| <= threshold, else y[n-1]; after
  `max_rejects` consecutive rejections the new level is accepted (0 = never, the
  thesis's form, which can lock onto a stale value after a genuine step).
- median: median of the last N samples (sliding). The thesis's block median of N is
  every N-th output of it.
- mean: arithmetic mean of consecutive blocks of N samples (the thesis's "mean of N"):
  the output changes once a block, at its last sample, and holds in between.
- median_average: drop the largest and the smallest of the last N samples, average
  the other N - 2 (sliding; the thesis's final choice).
- moving_average: the recursive mean of the last N samples (running sum).
- median_average_block: the thesis's form of the median-average, one output per block of
  N: at a block's last sample the output becomes the median-average of that block (the
  sliding form's output there) and holds until the next block completes; during the
  first block, the median-average of the samples so far (as the sliding form).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import fixedpoint as fx

# Window sizes: sums of N int16 stay far inside int32, and sorting stays cheap.
MAX_WINDOW = 255


@dataclass(frozen=True)
class SmoothingDesign:
    kind: str
    window: int          # N (1 for limit)
    threshold: int       # limit only, LSB
    max_rejects: int     # limit only
    error_bound_lsb: float

    @property
    def name(self) -> str:
        return self.kind

    @property
    def variant(self) -> "Variant":
        return VARIANTS[self.kind]

    @property
    def output_period(self) -> int:
        """Steps between new outputs once the first block is done: N for a block form, else 1."""
        return self.window if self.kind in BLOCK_KINDS else 1


def _limit_oracle(design: SmoothingDesign, x: list[int]) -> list[int]:
    out, last, rejects, started = [], 0, 0, False
    for v in x:
        if not started or abs(v - last) <= design.threshold or (design.max_rejects and rejects >= design.max_rejects):
            last, rejects, started = v, 0, True
        else:
            rejects += 1
        out.append(last)
    return out


def _mean_oracle(design: SmoothingDesign, x: list[int]) -> list[int]:
    n = design.window
    out, total, count, held, first_done = [], 0, 0, 0, False
    for v in x:
        total += v
        count += 1
        if count == n:
            held, total, count, first_done = fx.mean_round(total, n), 0, 0, True
        elif not first_done:
            held = fx.mean_round(total, count)  # warm-up: mean of what has arrived
        out.append(held)
    return out


def _window_oracle(output):
    """The oracle of a sliding-window filter whose output is `output(sorted window)`."""
    def oracle(design: SmoothingDesign, x: list[int]) -> list[int]:
        n = design.window
        return [output(sorted(x[max(0, i - n + 1): i + 1])) for i in range(len(x))]
    return oracle


def _moving_average_output(window: list[int]) -> int:
    return fx.mean_round(sum(window), len(window))


def _median_output(window: list[int]) -> int:
    m = len(window)
    return window[m // 2] if m % 2 else fx.mean_round(window[m // 2 - 1] + window[m // 2], 2)


def _median_average_output(window: list[int]) -> int:
    m = len(window)
    if m < 3:   # needs at least three samples to drop two
        return fx.mean_round(sum(window), m)
    return fx.mean_round(sum(window[1:-1]), m - 2)


def _median_average_block_oracle(design: SmoothingDesign, x: list[int]) -> list[int]:
    n = design.window
    out, block, held, first_done = [], [], 0, False
    for v in x:
        block.append(v)
        if len(block) == n or not first_done:
            held = _median_average_output(sorted(block))
        if len(block) == n:
            block, first_done = [], True
        out.append(held)
    return out


def _limit_reference(design: SmoothingDesign, x: np.ndarray) -> np.ndarray:
    # The definition written out with the accepted value as state.
    out = np.empty(len(x))
    accepted, streak = None, 0
    for i, v in enumerate(x):
        jump_ok = accepted is not None and abs(v - accepted) <= design.threshold
        give_up = design.max_rejects > 0 and streak >= design.max_rejects
        if accepted is None or jump_ok or give_up:
            accepted, streak = v, 0
        else:
            streak += 1
        out[i] = accepted
    return out


def _mean_reference(design: SmoothingDesign, x: np.ndarray) -> np.ndarray:
    n = design.window
    out = np.empty(len(x))
    for i in range(len(x)):
        block = i // n
        if i % n == n - 1:
            out[i] = x[block * n: i + 1].mean()          # a block completes
        elif block == 0:
            out[i] = x[: i + 1].mean()                    # warm-up
        else:
            out[i] = x[(block - 1) * n: block * n].mean()  # hold the last block
    return out


def _median_average_block_reference(design: SmoothingDesign, x: np.ndarray) -> np.ndarray:
    n = design.window
    out = np.empty(len(x))
    for i in range(len(x)):
        start = (i // n) * n
        if i % n == n - 1 or i < n:
            block = np.sort(x[start: i + 1])          # a block completes, or the first one grows
        else:
            block = np.sort(x[start - n: start])      # hold the last block's output
        out[i] = block.mean() if len(block) < 3 else block[1:-1].mean()
    return out


def _window_reference(output):
    def reference(design: SmoothingDesign, x: np.ndarray) -> np.ndarray:
        n = design.window
        return np.array([output(np.sort(x[max(0, i - n + 1): i + 1])) for i in range(len(x))])
    return reference


@dataclass(frozen=True)
class Variant:
    """What distinguishes one of the five filters: its window rules, what its state keeps,
    and its bit-exact and float definitions."""

    name: str
    min_window: int            # smallest N (the limit filter has no window: N = 1)
    windowed: bool             # has a window of N samples
    sorted_window: bool        # keeps its window sorted (the median)
    keeps_extremes: bool       # keeps its window's (block's) sum, smallest and largest
                               # sample: all the median-average forms need
    exact_always: bool         # exact whatever N (else only for N = 1)
    oracle: Callable[[SmoothingDesign, list[int]], list[int]]
    reference: Callable[[SmoothingDesign, np.ndarray], np.ndarray]


VARIANTS: dict[str, Variant] = {v.name: v for v in (
    Variant("limit", 1, False, False, False, True, _limit_oracle, _limit_reference),
    Variant("median", 1, True, True, False, False, _window_oracle(_median_output),
            _window_reference(lambda w: float(np.median(w)))),
    Variant("mean", 1, True, False, False, False, _mean_oracle, _mean_reference),
    Variant("median_average", 3, True, False, True, False, _window_oracle(_median_average_output),
            _window_reference(lambda w: float(w.mean() if len(w) < 3 else w[1:-1].mean()))),
    Variant("moving_average", 1, True, False, False, False, _window_oracle(_moving_average_output),
            _window_reference(lambda w: float(w.mean()))),
    Variant("median_average_block", 3, True, False, True, False, _median_average_block_oracle,
            _median_average_block_reference),
)}
KINDS = tuple(VARIANTS)
# The block forms: a new output at each block's last sample (and at every sample of the
# first block, whose output follows the samples so far), held in between.
BLOCK_KINDS = ("mean", "median_average_block")


def design_smoothing(kind: str, window: int = 1, threshold: int = 0, max_rejects: int = 0) -> SmoothingDesign:
    if kind not in VARIANTS:
        raise ValueError(f"unknown smoothing filter {kind!r}; choose one of {', '.join(KINDS)}")
    variant = VARIANTS[kind]
    if not variant.min_window <= window <= MAX_WINDOW:
        raise ValueError(f"{kind}: window {window} outside {variant.min_window}..{MAX_WINDOW}")
    if not 0 <= threshold <= 65535 or not 0 <= max_rejects <= 65535:
        raise ValueError(f"{kind}: threshold and max_rejects must lie in 0..65535")
    # Only the limit filter is exact throughout; a median of odd N is exact once the
    # window is full, but the warm-up windows 2, 4, .. average their middle pair.
    exact = variant.exact_always or window == 1
    return SmoothingDesign(kind, window, threshold, max_rejects, 0.0 if exact else 0.5)


def smoothing_oracle(design: SmoothingDesign, x) -> np.ndarray:
    """Bit-exact Python model of the generated C, from the initial state."""
    return np.asarray(design.variant.oracle(design, [int(v) for v in np.asarray(x)]), dtype=np.int16)


def smoothing_reference(design: SmoothingDesign, x) -> np.ndarray:
    """Float64 reference of the same definitions (exact means and medians, no rounding)."""
    return np.asarray(design.variant.reference(design, np.asarray(x, dtype=float)), dtype=float)
