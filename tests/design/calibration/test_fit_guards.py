"""The guards inside the on-device ellipse fit (<prefix>_cal_fit.c, <prefix>_cal_num.c) reached
on purpose, bit for bit against the model (design/calibration/kernel.py): status and every
parameter field.

Random full turns almost always pass every guard; short arcs (2 to 60 degrees of a turn,
6 to 39 samples, 30 to 2000 counts of radius, up to 2 counts of noise) leave the normal
equations nearly singular and the geometry out of range, so they reach the refusals the
turns never do (the issue's surviving `||` -> `&&` of a back-substitution guard was
reached by 95 of 100 000 random short arcs). The test checks that every refusal the model
knows for them is reached, so the comparison is not vacuous."""
from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from compassgen.design.calibration.kernel import STATUS, ellipse_accumulate, ellipse_finish_model

pytestmark = pytest.mark.kernel("calibration")

ARCS = 3000
RADIUS = 8192


def short_arc(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(6, 40))
    r = rng.uniform(30, 2000)
    start = rng.uniform(0, 360)
    span = rng.uniform(2, 60)
    t = np.radians(start + np.sort(rng.uniform(0, span, n)))
    centre = rng.integers(-3000, 3000, 2)
    xy = centre + r * np.column_stack([np.cos(t), np.sin(t)]) + rng.normal(0, rng.uniform(0, 2), (n, 2))
    return np.round(xy).astype(int)


def c_fit(library, samples, radius=RADIUS):
    ffi, lib = library.ffi, library.lib
    prefix = library.manifest["prefix"]
    state = ffi.new(f"{prefix}_cal_ellipse_t *")
    getattr(lib, f"{prefix}_cal_ellipse_init")(state)
    for x, y in samples:
        getattr(lib, f"{prefix}_cal_ellipse_add")(state, ffi.new("int16_t[3]", [int(x), int(y), 0]))
    params = ffi.new(f"{prefix}_cal_params_t *")
    status = getattr(lib, f"{prefix}_cal_ellipse_finish")(state, radius, params)
    return status, params


def fields(c):
    return (c.version, c.shift, c.method, tuple(c.offset), tuple(c.matrix), c.reserved, c.checksum)


def model_fields(p):
    return (p.version, p.shift, p.method, tuple(p.offset), tuple(p.matrix), p.reserved, p.checksum)


def test_short_arcs_equal_the_model_and_reach_every_refusal(library):
    seen = Counter()
    for seed in range(ARCS):
        samples = short_arc(seed)
        want_status, want = ellipse_finish_model(ellipse_accumulate(samples)[0], RADIUS)
        status, params = c_fit(library, samples)
        assert status == STATUS[want_status], (seed, want_status)
        if want is None:
            assert params.version == 0 and params.checksum == 0, seed        # params written only on OK
        else:
            assert fields(params) == model_fields(want), seed
        seen[want_status] += 1
    assert {"OK", "ERR_DEGENERATE", "ERR_NOT_ELLIPSE", "ERR_RANGE", "ERR_COVERAGE"} <= set(seen), seen


@pytest.mark.parametrize("radius", [0, 1, 255, 256, 8191, 8192, 16383, 16384, 16385])
def test_full_turns_at_radius_edges_equal_the_model(library, radius):
    """A clean turn, a lopsided one and a noisy one, at radius edges (0: thesis scale)."""
    for seed in range(3):
        rng = np.random.default_rng(100 + seed)
        t = np.sort(rng.uniform(0, 2 * np.pi, 40 + 20 * seed))
        xy = np.column_stack([-300 + 900 * np.cos(t), 200 + (400 + 200 * seed) * np.sin(t + 0.2 * seed)])
        samples = np.round(xy + rng.normal(0, seed, xy.shape)).astype(int)
        want_status, want = ellipse_finish_model(ellipse_accumulate(samples)[0], radius)
        status, params = c_fit(library, samples, radius)
        assert status == STATUS[want_status], (seed, radius)
        assert (fields(params) if want is not None else None) == (model_fields(want) if want is not None else None)
