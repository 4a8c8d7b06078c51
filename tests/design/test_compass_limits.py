"""The compass step's tilt check (libcompass/src/lc_compass.c compass_tilted) at its limit,
bit for bit against the whole step's model (compassgen.kernels.compass_oracle).

The check compares d_z^2 2^16 with round(cos^2(max tilt) 2^16) |d|^2 in integers; random
and hand-picked attitudes never come within 2^-16 of the limit, so a constant of either
side changed by one (the mutation run's survivors, docs/mutation.md) went unseen. Here the
down vectors (0, y, z) solve z^2 - 3 y^2 = k for small k (Pell-type pairs), tilted from
the vertical by 30 deg (the thesis spec's max_tilt_deg, cos^2 = 3/4) to within
|k| / (4 y^2): just inside (k = 1) and just beyond (k = -2), on each horizontal axis."""
from __future__ import annotations

import numpy as np
import pytest

from compassgen.design.calibration.kernel import identity_params
from compassgen.kernels import compass_oracle

pytestmark = pytest.mark.kernel("compass")

FIELDS = ("mag_filtered", "accel_filtered", "mag_corrected", "accel_corrected", "magnetic", "pitch", "roll",
          "status", "step_status")


def pell_pairs(k: int, limit: int = 32767) -> list[tuple[int, int]]:
    """(y, z) with z^2 - 3 y^2 = k, 100 <= y and z <= limit (searched, then checked)."""
    pairs = []
    for y in range(100, limit):
        z = int(round(np.sqrt(3 * y * y + k)))
        if z <= limit and z * z - 3 * y * y == k:
            pairs.append((y, z))
    return pairs


def test_the_thesis_limit_is_30_degrees(designs):
    assert designs.compass.max_tilt_deg == 30.0 and designs.compass.tilt_cos2_q16 == 49152


@pytest.mark.parametrize("k", [1, -2])
def test_tilt_at_its_limit_equals_the_model(library, designs, k):
    """Each attitude held for the filters' length and more (a constant vector passes the
    median-average unchanged), the field level: the status (TILT or not) and every output
    equal the model's, and the two sides of the limit are told apart."""
    pairs = pell_pairs(k)
    assert len(pairs) >= 3, pairs
    tilted = []
    c = library.compass
    for y, z in pairs:
        for axis in (0, 1):
            down = [0, 0, z]
            down[axis] = y
            acc = np.tile(-np.array(down), (40, 1))
            mag = np.tile([3547, -2048, 7094], (40, 1))
            c.reset()
            got = c.process(mag, acc)
            want = compass_oracle(designs, mag, acc, identity_params())
            for key in FIELDS:
                assert np.array_equal(np.asarray(got[key], np.int64), np.asarray(want[key], np.int64)), (y, z, key)
            tilted.append(bool(got["step_status"][-1] & c.status_bits["TILT"]))
    assert tilted == [k < 0] * len(tilted)
