"""The heading's two arithmetic paths (design/heading.py): the int32 path (e = d x m reduced
to 15 bits, everything after it in 32 bits) and the exact int64 path, the design's choice
between them (by the target's 32 x 32 -> 64 multiply), bit-exactness of the C with the Python model on both, and their proven
bounds on random and on boundary inputs (the reduction's threshold, full scale)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compassgen.design import heading as hd
from compassgen.design.fixedpoint import LSB_DEG
from compassgen.design.spec import SpecError
from compassgen.pipeline import variant_library
from compassgen.verify.attitudes import random_attitudes, synthetic_readings

STRICT = [[85.0, 0.01]]          # the int32 path is proven to ~0.076 deg at 85 deg: int64 needed


def redesign(designs, targets, long_multiply=False):
    """The heading designed for other targets; by default for a core without a 32 x 32 -> 64
    multiply, where the int32 path saves enough to be taken when it meets them."""
    spec = dataclasses.replace(designs.heading.spec, max_error_deg_by_tilt=tuple(tuple(t) for t in targets))
    return hd.design_heading(spec, designs.heading.atan2, designs.heading.declination, long_multiply=long_multiply)


@pytest.fixture(scope="module")
def int32():
    """The thesis's heading targets on a core without a 32 x 32 -> 64 multiply (Cortex-M0+):
    the int32 path."""
    designs, lib, _ = variant_library("heading_int32", target={"core": "cortex-m0plus"},
                                      declination={"degrees": 0.0})
    return designs.heading, lib


@pytest.fixture(scope="module")
def strict():
    designs, lib, _ = variant_library("heading_int64", heading={"max_error_deg_by_tilt": STRICT},
                                      declination={"degrees": 0.0})
    return designs.heading, lib


# --- the choice ---------------------------------------------------------------------------------

def test_thesis_spec_keeps_the_exact_int64_path(designs, library):
    """On the thesis's Cortex-M3 (a 32 x 32 -> 64 multiply) the int32 path meets the targets
    but saves less than MIN_SAVING of the cycles: the design keeps the int64 path's smaller,
    tilt-independent bound."""
    d = designs.heading
    assert d.path == "int64"
    assert library.manifest["kernels"]["heading"]["fixed_point"]["path"] == "int64"
    cycles = hd.PATH_CYCLES[True]
    assert cycles["int32"] > (1.0 - hd.MIN_SAVING) * cycles["int64"]
    assert redesign(designs, d.spec.max_error_deg_by_tilt).path == "int32"   # it does meet them
    for tilt, target, bound in d.targets:
        assert bound == d.heading_bound_deg <= target


def test_a_core_without_long_multiply_takes_the_int32_path(int32):
    d, lib = int32
    assert d.path == "int32"
    assert lib.manifest["kernels"]["heading"]["fixed_point"]["path"] == "int32"
    for tilt, target, bound in d.targets:
        assert bound <= target
    cycles = hd.PATH_CYCLES[False]
    assert cycles["int32"] <= (1.0 - hd.MIN_SAVING) * cycles["int64"]


@pytest.mark.parametrize("targets", [STRICT, [[60.0, 0.05], [120.0, 0.2]], [[90.0, 1.0]]])
def test_stricter_or_steeper_spec_takes_the_int64_path(designs, targets):
    """A target the int32 bound misses, or a tilt range reaching 90 deg (where the reduction
    proves nothing), falls back to the exact int64 path with its tilt-independent bound."""
    d = redesign(designs, targets)
    assert d.path == "int64"
    assert all(b == d.heading_bound_deg for _, _, b in d.targets)
    assert "int32" in d.path_choice and "int64" in d.path_choice


def test_impossible_target_names_the_best_path(designs):
    with pytest.raises(SpecError, match="max_error_deg_by_tilt"):
        redesign(designs, [[30.0, 0.001]])


def test_int32_bound_grows_with_pitch_and_is_finite_below_the_vertical(designs):
    d = redesign(designs, designs.heading.spec.max_error_deg_by_tilt)
    assert d.path == "int32"
    pitches = np.array([0.0, 30.0, 60.0, 85.0, 89.0, 89.9])
    b = d.bound_deg_at_pitch(pitches)
    assert np.all(np.diff(b) > 0) and np.all(np.isfinite(b))
    assert np.isinf(d.bound_deg_at_pitch(90.0))
    # the int64 path's bound does not depend on pitch, and is the int32 one without the reduction
    d64 = redesign(designs, STRICT)
    assert np.all(d64.bound_deg_at_pitch(pitches) == d64.heading_bound_deg)
    assert d64.heading_bound_deg < b[0]
    # signed pitch: symmetric
    assert d.bound_deg_at_pitch(-60.0) == d.bound_deg_at_pitch(60.0)


# --- bit-exact and bounded, both paths ----------------------------------------------------------

INT16 = st.one_of(st.integers(-32768, 32767),
                  st.sampled_from([-32768, -32767, -16385, -16384, -16383, -1, 0, 1, 16383, 16384, 32767]))
VEC = st.tuples(INT16, INT16, INT16)


def check(design, lib, mag, acc):
    mag, acc = np.asarray(mag), np.asarray(acc)
    out = lib.heading.process(mag, acc)
    model = hd.heading_oracle(design, mag, acc)
    for key in out:
        assert np.array_equal(out[key], model[key]), key
    f = hd.heading_float64(design, mag, acc)
    ok = out["status"] == 0
    assert not np.any(ok & ~f["defined"])
    lost = f["defined"] & ~ok
    assert np.all(np.isinf(design.bound_lsb_at_pitch(f["pitch"][lost])))
    err = np.abs(hd.angle_difference_deg(out["magnetic"] * LSB_DEG, f["magnetic"]))
    assert np.all(err[ok] <= design.bound_deg_at_pitch(f["pitch"])[ok])
    return out


@given(st.lists(st.tuples(VEC, VEC), min_size=1, max_size=40))
def test_int64_path_equals_model_and_is_within_bound(strict, pairs):
    design, lib = strict
    assert design.path == "int64"
    check(design, lib, [p[0] for p in pairs], [p[1] for p in pairs])


def reduction_threshold_inputs():
    """Field and gravity whose cross product's largest |component| is at the reduction's
    thresholds (2^15 - 1, 2^15, 2^15 + 1, 2^16 +- 1, ...), where its shift changes. Down
    d = (dx, 0, 16384) and m = (mx, my, mz), both with a component >= 2^14 (normalisation
    leaves them alone), give e = d x m = (-16384 my, 16384 mx - dx mz, dx my): e_y is set
    to the threshold by mz."""
    mag, acc = [], []
    for target in (2**15 - 1, 2**15, 2**15 + 1, 2**16 - 1, 2**16, 2**16 + 1, 2**29 - 1, 2**29):
        for mx in (0, 1, 2, 3):
            for dx in (-3, -1, 1, 3):
                num = 16384 * mx - target
                mz = num // dx
                if num % dx or not -32768 <= mz <= 32767 or max(abs(mx), abs(mz)) < 16384:
                    continue
                for my in (0, 1, -1):
                    mag.append([mx, my, mz])
                    acc.append([-dx, 0, -16384])
    return np.array(mag), np.array(acc)


def test_reduction_threshold_inputs_are_bit_exact(int32, strict):
    mag, acc = reduction_threshold_inputs()
    assert len(mag) > 20
    m, d = hd.body_vectors(int32[0], mag, acc)
    big = np.max(np.abs(np.cross(d, m)), axis=1)
    assert {2**15 - 1, 2**15, 2**15 + 1} <= set(big.tolist())      # the threshold is hit, +-1
    check(*int32, mag, acc)
    check(*strict, mag, acc)


def test_full_scale_extremes_both_paths(int32, strict):
    vals = [-32768, -32767, -1, 0, 1, 32767]
    grid = np.array(np.meshgrid(vals, vals, vals)).reshape(3, -1).T
    mag = np.repeat(grid, len(grid), axis=0)
    acc = np.tile(grid, (len(grid), 1))
    out = check(*int32, mag, acc)
    assert np.sum(out["status"] == 0) > 1000
    check(*strict, mag, acc)


def test_random_attitudes_near_the_vertical(int32):
    """Pitch up to 89.9 deg, where the int32 path's bound is large but still proven."""
    rng = np.random.default_rng(18)
    yaw, pitch, roll = random_attitudes(rng, 40000)
    pitch = np.sign(pitch) * rng.uniform(80.0, 89.9, len(pitch))
    mag, acc = synthetic_readings(yaw, pitch, roll, rng.uniform(0, 80, len(yaw)),
                                  rng.uniform(0.05, 1, len(yaw)), rng.uniform(0.05, 1, len(yaw)))
    out = check(*int32, mag, acc)
    assert np.mean(out["status"] == 0) > 0.999


def test_the_int32_path_is_measurably_less_exact_than_int64(int32, strict):
    """Not a tautology check: on the same inputs the int32 path differs from the exact path
    somewhere (the reduction is real), by no more than the two bounds together."""
    rng = np.random.default_rng(3)
    yaw, pitch, roll = random_attitudes(rng, 20000)
    mag, acc = synthetic_readings(yaw, pitch, roll, rng.uniform(0, 80, len(yaw)),
                                  rng.uniform(0.05, 1, len(yaw)), rng.uniform(0.05, 1, len(yaw)))
    a = int32[1].heading.process(mag, acc)
    b = strict[1].heading.process(mag, acc)
    f = hd.heading_float64(int32[0], mag, acc)
    ok = (a["status"] == 0) & (b["status"] == 0)
    diff = np.abs(hd.angle_difference_deg(a["magnetic"] * LSB_DEG, b["magnetic"] * LSB_DEG))[ok]
    assert np.any(diff > 0)
    limit = int32[0].bound_deg_at_pitch(f["pitch"])[ok] + strict[0].heading_bound_deg
    assert np.all(diff <= limit)
    assert math.isclose(strict[0].atan2.bound32_lsb, int32[0].atan2.bound32_lsb)
