"""lc_cal_correct writes its three outputs and nothing after them, on both of its paths
(every offset within +-2^23: 32-bit differences; any other: 64-bit), and equals the model
(design/calibration/kernel.py correct_model), also with one axis's offset far out of range
and the others in it. The mutation run's survivors, docs/mutation.md: an output loop run
once more wrote out[3], which only the sanitizer saw; a guard reading offset[3] (the
matrix's first words) for offset[2] took the 32-bit path for such a struct."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from compassgen.bindings.api import cal_params_struct
from compassgen.design.calibration.kernel import CalParams, correct_model

pytestmark = pytest.mark.kernel("calibration")

EXTRA = 8


def test_correct_writes_only_its_three_outputs(library):
    ffi, lib, prefix = library.ffi, library.lib, library.manifest["prefix"]
    correct = getattr(lib, f"{prefix}_cal_correct")
    matrices = [(26416, 420, -300, 420, 25202, 77, -5, 12, 25798), (26416, 0, 0, 0, 25202, 0, 0, 0, 25798)]
    rng = np.random.default_rng(47)
    raws = [(-32768, 32767, 0), (32767, -32768, -1)] + [tuple(int(v) for v in rng.integers(-32768, 32768, 3))
                                                        for _ in range(6)]
    offsets = [(-47518, -2598, 0), (2**23, -2**23, 5), (0, 2**23 + 1, 0)]
    # one axis far out of range (the general path), the others in it: each guard must see its own axis
    offsets += [tuple(big if k == axis else 5 for k in range(3)) for big in (2**31 - 1, -(2**31)) for axis in range(3)]
    for offset, matrix in itertools.product(offsets, matrices):
        params = CalParams(shift=3, method=2, offset=offset, matrix=matrix)
        cal = cal_params_struct(ffi, params, prefix=prefix)
        for raw in raws:
            out = ffi.new("int16_t[]", 3 + EXTRA)
            ffi.memmove(out, b"\xa5" * ffi.sizeof(out), ffi.sizeof(out))
            inputs = ffi.new("int16_t[]", list(raw) + [0x5A5A] * EXTRA)
            correct(cal, inputs, out)
            got = np.frombuffer(ffi.buffer(out), dtype=np.int16)
            assert np.all(got[3:] == np.int16(-23131)), (offset, raw)        # 0xA5A5 untouched
            assert np.array_equal(got[:3], correct_model(params, np.array(raw))), (offset, raw)
