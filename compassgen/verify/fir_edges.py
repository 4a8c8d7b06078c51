"""FIR inputs at the output rounding's decision points, for boundary tests (and equivalence
checks of mutants there: compassgen/verify/equivalents.py).

The output is sat16(round_shift(acc, s)) = floor((acc + 2^(s-1)) / 2^s): it changes where
acc + 2^(s-1) crosses a multiple of 2^s. Random samples put a given accumulator there once
in 2^s outputs (once in 32768 for Q15), so a constant of the rounding one off (the M4
path's starting value LC_FIR_ACC0 = 2^14 - 2^31) hides from them; the samples below put
every few outputs' accumulators exactly on the boundary or one below it, by construction."""
from __future__ import annotations

import numpy as np


def rounding_boundary_input(taps, shift: int, outputs: int = 24, seed: int = 0, history=()) -> np.ndarray:
    """int16 samples in time order, to follow `history` (the samples before them, from the
    zero state): in each group of k + 1 samples (k the first tap index with an odd
    coefficient h[k]) the first one is solved so that the accumulator of the group's last
    output is 2^(s-1) - 1 or 2^(s-1) modulo 2^s (alternately: one below the boundary, on
    it), the others are random. An odd h[k] is invertible modulo 2^s; with every tap even
    every accumulator is even and the result is empty (no such construction)."""
    h = [int(t) for t in taps]
    odd = [k for k, t in enumerate(h) if t % 2 != 0]
    if not odd:
        return np.zeros(0, dtype=np.int16)
    assert 1 <= shift <= 16, shift
    k, modulus = odd[0], 1 << shift
    inverse = pow(h[k], -1, modulus)
    rng = np.random.default_rng(seed)
    x = [int(v) for v in history]
    for i in range(outputs):
        target = (1 << (shift - 1)) - 1 + i % 2
        future = [int(v) for v in rng.integers(-32768, 32768, k)]
        window = (x + [0] + future)[::-1]                  # x[n - j], j = 0.., with x[n - k] = 0 for now
        rest = sum(c * v for c, v in zip(h, window))
        residue = ((target - rest) * inverse) % modulus
        choices = [v for v in range(residue - 65536, 32768, modulus) if v >= -32768]
        x += [choices[int(rng.integers(0, len(choices)))], *future]
    return np.asarray(x[len(history):], dtype=np.int16)


def boundary_outputs(taps, shift: int, x) -> np.ndarray:
    """The indices of the outputs of x (from the zero state) whose accumulator is 2^(s-1)
    or 2^(s-1) - 1 modulo 2^s: where a rounding constant one off changes the output."""
    if not len(x):
        return np.zeros(0, dtype=np.int64)
    acc = np.convolve(np.asarray(x, dtype=np.int64), np.asarray(taps, dtype=np.int64))[: len(x)]
    return np.flatnonzero(np.isin(acc % (1 << shift), ((1 << (shift - 1)) - 1, 1 << (shift - 1))))
