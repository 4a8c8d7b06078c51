"""L1 norms (and impulse responses) of cascades of low-order sections, computed in
cascade form.

Expanded into one transfer function, an order-8 low-pass at 0.5 % of fs has its poles in
a tight cluster near z = 1, and float64 polynomial coefficients no longer determine them:
its impulse response is off by 2e-4 and fx.l1_norm's tail bound fails. Filtering the
sections one after another stays accurate, and the tail is bounded per section:

    head  = sum_{k<n} |h[k]|                          (the sections run in sequence)
    tail <= T_last,  T_i = |z_i| K_i + ||H_i||_1 T_(i-1),  T_0 = 0

where z_i is section i's state (scipy's transposed direct form II) after the n-sample
head, K_i >= sum_j ||A_i^j||_2 for its own state matrix A_i (Frobenius norms, a block L
with ||A_i^L|| <= 1/2: K_i <= 2 sum_{j<L} ||A_i^j||), and ||H_i||_1 is the section's L1
norm (fx.l1_norm: an order <= 3 recursion). Section i's free response from z_i has L1 norm
at most |z_i| K_i, and the free response of the sections before it reaches its output
through H_i: the recursion is an upper bound of the whole tail.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import signal

from . import fixedpoint as fx
from .limit_cycles import norm_samples

MAX_POWERS = 1 << 16


def _normalised(b, a) -> tuple[np.ndarray, np.ndarray]:
    a = np.trim_zeros(np.atleast_1d(np.asarray(a, float)), "b")
    b = np.trim_zeros(np.atleast_1d(np.asarray(b, float)), "b")
    if not len(b):
        b = np.zeros(1)
    return b / a[0], a / a[0]


def _key(b, a) -> tuple:
    b, a = _normalised(b, a)
    return tuple(b.tolist()), tuple(a.tolist())


def samples_for(sections) -> int:
    """Head length for a cascade: enough for its slowest pole, doubled per extra section."""
    slowest = max(norm_samples(_normalised(b, a)[1]) for b, a in sections)
    return int(min(4 * slowest, slowest * (1 << (len(sections) - 1))))


def cascade_impulse(sections, n: int, final_states: bool = False):
    """First n samples of the impulse response of the cascade [(b, a), ...]; with
    final_states, also each section's lfilter state after them."""
    x = np.zeros(n)
    x[0] = 1.0
    states = []
    for b, a in sections:
        b, a = _normalised(b, a)
        size = max(len(a), len(b)) - 1
        if size:
            x, z = signal.lfilter(b, a, x, zi=np.zeros(size))
        else:
            x, z = signal.lfilter(b, a, x), np.zeros(0)
        states.append(z)
    return (x, states) if final_states else x


def impulse_and_tail(sections, n: int) -> tuple[np.ndarray, float]:
    """The first n impulse-response samples and an upper bound of sum_{k>=n} |h[k]|."""
    h, states = cascade_impulse(sections, n, final_states=True)
    return h, _tail(sections, states)


def cascade_l1(sections, n: int | None = None) -> float:
    """Upper bound of sum_k |h[k]| for the cascade [(b, a), ...] (every section stable)."""
    h, tail = impulse_and_tail(sections, samples_for(sections) if n is None else n)
    return float(np.sum(np.abs(h))) + tail


def difference_l1(first, second, complement: bool = False) -> float:
    """Upper bound of sum_k |h1[k] - h2[k]| for two cascades; with complement, of
    sum_k |(delta[k] - h1[k]) - h2[k]| (the second approximates 1 - the first)."""
    n = max(samples_for(first), samples_for(second))
    h1, tail1 = impulse_and_tail(first, n)
    h2, tail2 = impulse_and_tail(second, n)
    if complement:
        h1 = -h1
        h1[0] += 1.0
    return float(np.sum(np.abs(h1 - h2))) + tail1 + tail2


def _tail(sections, states) -> float:
    total = 0.0
    for (b, a), z in zip(sections, states):
        key = _key(b, a)
        total = float(np.linalg.norm(z)) * _power_sum(key[1], max(len(key[0]), len(key[1])) - 1) \
            + _section_l1(*key) * total
    return total


@lru_cache(maxsize=4096)
def _section_l1(b: tuple, a: tuple) -> float:
    return fx.l1_norm(np.asarray(b), np.asarray(a), norm_samples(np.asarray(a)))


@lru_cache(maxsize=4096)
def _power_sum(a: tuple, size: int) -> float:
    """K >= sum_j ||A^j||_2 for the transposed-DF-II state matrix of denominator a."""
    if size == 0:
        return 0.0
    coefficients = np.zeros(size)
    coefficients[: len(a) - 1] = np.asarray(a[1:])
    matrix = np.zeros((size, size))
    matrix[:, 0] = -coefficients
    matrix[:-1, 1:] = np.eye(size - 1)
    power = np.eye(size)
    running = 0.0
    for _ in range(MAX_POWERS):
        running += float(np.sqrt(np.sum(power * power)))
        power = power @ matrix
        if float(np.sqrt(np.sum(power * power))) <= 0.5:
            return 2.0 * running
    raise ValueError("section decays too slowly for a rigorous tail bound")
