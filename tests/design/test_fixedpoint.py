"""design/fixedpoint.py, the Python model of lc_fixed.h's primitives, against Python's
exact integer arithmetic (the oracles built on it are compared with the C elsewhere)."""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from compassgen.design import fixedpoint as fx

INT64_EDGES = [0, 1, 2, 3] + [(1 << k) + d for k in range(2, 63) for d in (-1, 0, 1)] + [2**63 - 1]


def test_bit_length_on_every_power_of_two_edge():
    values = np.array(INT64_EDGES, dtype=np.int64)
    assert fx.bit_length(values).tolist() == [v.bit_length() for v in INT64_EDGES]
    assert [int(fx.bit_length(v)) for v in INT64_EDGES] == [v.bit_length() for v in INT64_EDGES]


@given(st.lists(st.integers(0, 2**63 - 1), min_size=1, max_size=50))
def test_bit_length_is_int_bit_length(values):
    assert fx.bit_length(np.array(values, dtype=np.int64)).tolist() == [v.bit_length() for v in values]


def exact_sqrt_round(v: int) -> int:
    r = math.isqrt(v)
    return r + 1 if v - r * r > r else r      # sqrt(v) >= r + 1/2 iff v - r^2 > r


@given(st.lists(st.integers(0, 2**32 - 1), min_size=1, max_size=50))
def test_sqrt_round_is_rounded_exact_root(values):
    assert fx.sqrt_round(values).tolist() == [exact_sqrt_round(v) for v in values]


def test_sqrt_round_at_the_rounding_edges():
    x = np.arange(1, 65536, dtype=np.int64)
    edges = np.concatenate([x * x, x * x + x, x * x + x + 1, [0, 2**32 - 1]])
    edges = edges[edges < 2**32]
    assert fx.sqrt_round(edges).tolist() == [exact_sqrt_round(int(v)) for v in edges]


@given(st.integers(-(2**62), 2**62), st.integers(1, 30))
def test_roundings_of_scalars_and_arrays_agree(acc, shift):
    exact = Fraction(acc, 2**shift)
    assert fx.round_shift(acc, shift) == math.floor(exact + Fraction(1, 2))
    assert fx.round_shift(np.array([acc]), shift)[0] == fx.round_shift(acc, shift)
    assert fx.shift_toward_zero(np.array([acc]), shift)[0] == math.trunc(exact)


def test_ties_and_saturation():
    assert [fx.round_shift(v, 1) for v in (-3, -1, 1, 3)] == [-1, 0, 1, 2]            # ties toward +inf
    assert [int(fx.shift_toward_zero(v, 1)) for v in (-3, -1, 1, 3)] == [-1, 0, 0, 1]
    assert [fx.mean_round(v, 2) for v in (-3, -1, 1, 3)] == [-1, 0, 1, 2]
    assert fx.mean_round(-32768 * 3, 3) == -32768 and fx.mean_round(32767 * 5 + 2, 5) == 32767
    assert [fx.saturate16(v) for v in (-40000, -32768, 32767, 40000)] == [-32768, -32768, 32767, 32767]
    assert fx.saturate16(np.array([-40000, 5, 40000])).tolist() == [-32768, 5, 32767]
    assert fx.TURN_LSB * fx.LSB_DEG == 360.0
