"""The host models of CMSIS-DSP's q31 biquads (benchmarks/kernels.py) that the benchmark
checks the emulated arm_biquad_cascade_df1_q31 / arm_biquad_cas_df1_32x64_q31 outputs
against: on the thesis IIR's float sections, fed our int16 signal << 16, their outputs
>> 16 follow the float cascade (scipy) within a fraction of an int16 LSB, and the committed
benchmark rows of both functions were verified against them."""
from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import signal

from benchmarks import kernels as K
from tests.helpers.ctools import REPO

FUNCTIONS = ("arm_biquad_cas_df1_32x64_q31", "arm_biquad_cascade_df1_q31")


@pytest.mark.parametrize("wide", [True, False], ids=["32x64", "df1_q31"])
def test_q31_models_follow_the_float_cascade(designs, wide):
    sos = np.asarray(designs.iir.sos_float, float)
    x = K.test_signal(4096).astype(np.int64) // 4        # a quarter of full scale: no wrap in q31
    coeffs = K.cmsis_biquad_coeffs_q31(sos)
    y = K.ref_cmsis_biquad_q31(coeffs, K.CMSIS_Q31_POST_SHIFT, x << K.Q31_INPUT_SHIFT, wide)
    exact = signal.sosfilt(sos, x.astype(float))
    err = np.abs(y / 2.0 ** K.Q31_INPUT_SHIFT - exact)
    assert err.max() < 0.05, err.max()


def testmult32x64_is_the_product_floored():
    """(lo * a >> 32) + hi * a with y = hi 2^32 + lo (lo unsigned) is floor(y a / 2^32) exactly."""
    rng = np.random.default_rng(3)
    for _ in range(2000):
        y = int(rng.integers(-(1 << 62), 1 << 62))
        a = int(rng.integers(-(1 << 31), 1 << 31))
        assert K.mult32x64(y, a) == (y * a) >> 32


def test_committed_rows_of_the_q31_functions_were_verified():
    rows = json.loads((REPO / "benchmarks" / "results.json").read_text())["rows"]
    for func in FUNCTIONS:
        mine = [r for r in rows if r["function"] == func]
        assert {r["mode"] for r in mine} == {"block1", "block64"}
        assert all(r["verified"] is True for r in mine), func
