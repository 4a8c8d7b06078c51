"""lc_cal_correct writes its three outputs and nothing after them, on both of its paths
(every offset within +-2^23: 32-bit differences; any other: 64-bit), and equals the model
(design/calibration/kernel.py correct_model). The mutation run's survivors, docs/mutation.md:
an output loop run once more wrote out[3], which only the sanitizer saw."""
from __future__ import annotations

import numpy as np
import pytest

from compassgen.bindings.api import cal_params_struct
from compassgen.design.calibration.kernel import CalParams, correct_model

pytestmark = pytest.mark.kernel("calibration")

EXTRA = 8


def test_correct_writes_only_its_three_outputs(library):
    ffi, lib, prefix = library.ffi, library.lib, library.manifest["prefix"]
    correct = getattr(lib, f"{prefix}_cal_correct")
    matrix = (26416, 420, -300, 420, 25202, 77, -5, 12, 25798)
    rng = np.random.default_rng(47)
    raws = [(-32768, 32767, 0), (32767, -32768, -1)] + [tuple(int(v) for v in rng.integers(-32768, 32768, 3))
                                                        for _ in range(6)]
    for offset in ((-47518, -2598, 0), (2**23, -2**23, 5), (2**31 - 1, 0, -(2**31)), (0, 2**23 + 1, 0)):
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
