"""Vector pairs at the heading's internal decision points, for boundary tests and the
equivalence checks of mutants there (compassgen/verify/equivalents.py). Body axes with the
identity axis maps (the thesis spec's): mag = m, acc = -d.

Random attitudes never put the final (east, north) pair of <prefix>_heading_atan2_64 at a
given bit length near 16, nor either of them at exactly 0: the pairs below do, by
construction on normalised integer vectors (largest |component| of 15 bits: the
normalisation leaves them as they are)."""
from __future__ import annotations

import numpy as np


def _signed_variants(d: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mag, acc) for d and m, each negated or not, and with x and y swapped."""
    mags, accs = [], []
    for sd in (1, -1):
        for sm in (1, -1):
            for order in ((0, 1, 2), (1, 0, 2)):
                mags.append(sm * m[:, order])
                accs.append(-sd * d[:, order])
    return np.concatenate(mags).astype(np.int16), np.concatenate(accs).astype(np.int16)


def reduction_pairs(bases=(16384, 20000, 30000), steps=range(1, 61)) -> tuple[np.ndarray, np.ndarray]:
    """d = (p, p + 1, 1), m = (p + t, p + 1 + t, 1): e = d x m = (-t, t, -t) exactly, so
    east = -t |d| and north = t (p + 2) grow with t through the bit lengths 15..22 of the
    atan2_64 reduction (16 bits). Every sign and x/y order."""
    rows_d, rows_m = [], []
    for p in bases:
        for t in steps:
            if p + 1 + t < 32768:
                rows_d.append((p, p + 1, 1))
                rows_m.append((p + t, p + 1 + t, 1))
    return _signed_variants(np.array(rows_d), np.array(rows_m))


def axis_pairs(values=range(1, 200)) -> tuple[np.ndarray, np.ndarray]:
    """Pairs whose east or north is exactly 0 (the heading on the north-south or east-west
    line): d = (p, p + 1, 0), m = (p + t, p + 1 + t, 0) gives e = (0, 0, -t), east = 0;
    d = (0, 0, 16384), m = (0, b, c) gives e = (-16384 b, 0, 0), north = 0."""
    rows_d, rows_m = [], []
    for t in values:
        rows_d.append((16384, 16385, 0))
        rows_m.append((16384 + t, 16385 + t, 0))
        rows_d.append((0, 0, 16384))
        rows_m.append((0, 16384 + t, 100 * t - 10000))
    return _signed_variants(np.array(rows_d), np.array(rows_m))
