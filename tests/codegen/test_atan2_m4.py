"""lc_atan2.c on the cores it is for, bit for bit against the design's integer models.

The host suite runs the atan2 built by gcc for x86-64, whose shifts take their count modulo
32 and whose bit length is the portable C; the Cortex-M builds take lc_fixed.h's CLZ path
and shift a register by its bottom byte (a count of 32 or more gives 0). lc_atan2.c is
cross-compiled (arm-none-eabi-gcc, the benchmarks' flags and the strict warning set,
-Werror) and run in the benchmarks' Unicorn emulator, as the FIR and IIR M-profile tests
do, on pairs at the 16-bit reduction of lc_atan2_32 (every bit length of the larger
magnitude, 16 to 32), random int32 and int16 pairs and the int16 edges.

Missing tools skip locally and fail under CI=true (ctools.missing)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.helpers import ctools
from tests.helpers.arm_emulated import emulated

from benchmarks import build, emulator
from compassgen.design.atan2 import atan2_32_oracle, atan2_oracle

pytestmark = pytest.mark.kernel("atan2")

CORES = ("cortex-m4", "cortex-m3")


@pytest.fixture(scope="module", params=CORES)
def machine(request, designs, library_dir, tmp_path_factory):
    ctools.require_bench_tools(build, emulator, "atan2 Cortex-M tests")
    root = Path(library_dir)
    source = root / "src" / f"{designs.prefix}_atan2.c"
    return emulated(source, root / "include", request.param, "-O2", tmp_path_factory.mktemp("atan2_m"), "atan2")


def reduction_pairs(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The larger magnitude at every bit length 16..32 (its ends and random values), the
    other one smaller, equal or 0, in either component, the four signs in turn."""
    rng = np.random.default_rng(seed)
    ys, xs = [], []
    for bits in range(16, 33):
        lo, hi = 1 << (bits - 1), min((1 << bits) - 1, 2**31)
        for big in [lo, lo + 1, hi - 1, hi, *rng.integers(lo, hi + 1, 8)]:
            for other in [0, 1, int(big) - 1, int(big), *rng.integers(0, int(big) + 1, 4)]:
                ys += [int(big), int(other)]
                xs += [int(other), int(big)]
    y, x = np.array(ys, dtype=np.int64), np.array(xs, dtype=np.int64)
    sy = np.where(np.arange(y.size) % 4 < 2, 1, -1)
    sx = np.where(np.arange(y.size) % 2 == 0, 1, -1)
    return np.clip(sy * y, -(2**31), 2**31 - 1), np.clip(sx * x, -(2**31), 2**31 - 1)


def test_atan2_32_on_the_core_equals_the_model(designs, machine):
    rng = np.random.default_rng(32)
    y, x = reduction_pairs(7)
    y = np.concatenate([y, rng.integers(-(2**31), 2**31, 300)])
    x = np.concatenate([x, rng.integers(-(2**31), 2**31, 300)])
    name = f"{designs.prefix}_atan2_32"
    got = [machine.call(name, int(a), int(b), count=False).ret & 0xFFFF for a, b in zip(y, x)]
    assert np.array_equal(got, atan2_32_oracle(designs.atan2, y, x))


def test_atan2_on_the_core_equals_the_model(designs, machine):
    rng = np.random.default_rng(16)
    edges = [-32768, -32767, -1, 0, 1, 32766, 32767]
    y = np.array([a for a in edges for _ in edges] + list(rng.integers(-32768, 32768, 300)), dtype=np.int64)
    x = np.array([b for _ in edges for b in edges] + list(rng.integers(-32768, 32768, 300)), dtype=np.int64)
    name = f"{designs.prefix}_atan2"
    got = [machine.call(name, int(a), int(b), count=False).ret & 0xFFFF for a, b in zip(y, x)]
    assert np.array_equal(got, atan2_oracle(designs.atan2, y, x))
