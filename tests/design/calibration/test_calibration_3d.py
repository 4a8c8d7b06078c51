"""3-D fits (design/calibration/fit3d.py): the thesis's ellipses extended to 3-D and
sampled over a full tumble, random hard/soft iron, degenerate input, and the real
recordings in data/ (data/README.md: fusion_sensor_data.csv has incomplete
coverage, |m| spread 4.8 % raw and 3.8 % after a hard-iron sphere fit; repoimu rolls
about one axis only). Under CI=true a missing recording fails instead of skipping."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers import ctools
from tests.helpers.calibration_synth import (THESIS_ELLIPSES, distortion_3d, heading_error_deg, level_turn_3d,
                                             random_rotations, rms, tumble)
from compassgen.design.calibration import CalibrationError, fit_ellipsoid, fit_sphere

FUSION = "fusion_sensor_data.csv"
REPOIMU = "repoimu_tstick_roll.csv"
NAMES = sorted(THESIS_ELLIPSES)
TUMBLE_SAMPLES = 200


def recording(name: str, delimiter: str, skip: int, columns) -> np.ndarray:
    return np.genfromtxt(ctools.require_data(name), delimiter=delimiter, skip_header=skip)[:, columns]


@pytest.mark.parametrize("name", NAMES)
def test_ellipsoid_recovers_the_distortion_exactly(name):
    offset, W, r, vertical = distortion_3d(name)
    raw = tumble(name, TUMBLE_SAMPLES, np.random.default_rng(0), noise=False)
    cal = fit_ellipsoid(raw, radius=1000.0)
    assert cal.verdict.ok, cal.verdict.reasons
    assert cal.offset == pytest.approx(offset, abs=1e-6)
    field = math.hypot(r, vertical)
    assert cal.M @ W == pytest.approx(1000.0 / field * np.eye(3), abs=1e-8)
    psi, level = level_turn_3d(name)
    assert rms(heading_error_deg(cal.apply(level)[:, :2], psi)) <= 0.05


@pytest.mark.parametrize("name", NAMES)
def test_ellipsoid_with_noise(name):
    errors = []
    for seed in range(3):
        rng = np.random.default_rng(seed)
        cal = fit_ellipsoid(tumble(name, TUMBLE_SAMPLES, rng, noise=True))
        assert cal.verdict.ok, cal.verdict.reasons
        assert cal.offset == pytest.approx(distortion_3d(name)[0], abs=1.0)
        psi, level = level_turn_3d(name, rng)
        errors.append(rms(heading_error_deg(cal.apply(level)[:, :2], psi)))
    assert max(errors) <= 0.3, errors


@settings(max_examples=12)
@given(st.lists(st.floats(-500, 500), min_size=3, max_size=3),
       st.lists(st.floats(-0.25, 0.25), min_size=6, max_size=6),
       st.integers(0, 2**31 - 1))
def test_random_hard_and_soft_iron_3d(offset, soft, seed):
    """Random offset and symmetric soft iron I + S (|S_ij| <= 0.25, positive definite):
    the fit returns the same map up to scale."""
    S = np.array([[soft[0], soft[3], soft[4]], [soft[3], soft[1], soft[5]], [soft[4], soft[5], soft[2]]])
    W = np.eye(3) + S
    if np.linalg.eigvalsh(W).min() < 0.3:
        return
    rng = np.random.default_rng(seed)
    body = np.einsum("nji,j->ni", random_rotations(150, rng), np.array([300.0, 0.0, 300.0]))
    raw = np.asarray(offset) + body @ W.T
    cal = fit_ellipsoid(raw, radius=1000.0)
    assert cal.verdict.ok, cal.verdict.reasons
    assert cal.offset == pytest.approx(offset, abs=1e-5)
    assert cal.M @ W == pytest.approx(1000.0 / math.hypot(300.0, 300.0) * np.eye(3), abs=1e-6)


def test_sphere_fit_recovers_hard_iron():
    rng = np.random.default_rng(5)
    body = np.einsum("nji,j->ni", random_rotations(100, rng), np.array([250.0, 0.0, 400.0]))
    raw = np.array([120.0, -80.0, 35.0]) + body
    cal = fit_sphere(raw)
    assert cal.offset == pytest.approx((120.0, -80.0, 35.0), abs=1e-6)
    assert cal.M == pytest.approx(np.eye(3), abs=1e-9)
    assert cal.verdict.ok


@pytest.mark.parametrize("fit", [fit_sphere, fit_ellipsoid])
def test_degenerate_3d_input(fit):
    raw = tumble("table_5_2", 50, np.random.default_rng(0), noise=False)
    with pytest.raises(CalibrationError, match="too few"):
        fit(raw[:3])
    with pytest.raises(CalibrationError, match="in a plane"):
        fit(np.column_stack([raw[:, 0], raw[:, 1], np.full(len(raw), 3.0)]))
    with pytest.raises(CalibrationError, match="NaN"):
        fit(np.vstack([raw, [[np.nan, 0.0, 0.0]]]))
    with pytest.raises(CalibrationError, match="constant"):
        fit(np.ones((20, 3)))


def test_one_hemisphere_is_poor_coverage():
    """Orientations that keep the field in one hemisphere of the sensor frame: the
    ellipsoid is not determined; the verdict must say so."""
    raw = tumble("table_5_6", 400, np.random.default_rng(2), noise=True)
    offset = distortion_3d("table_5_6")[0]
    half = raw[(raw - offset)[:, 2] > 150.0]
    cal = fit_ellipsoid(half)
    assert not cal.verdict.ok and "poor coverage" in cal.verdict.summary


# --- the real recordings -------------------------------------------------------------

@pytest.fixture(scope="module")
def fusion_mag():
    m = recording(FUSION, ",", 1, [7, 8, 9])
    keep = np.r_[True, np.any(np.diff(m, axis=0) != 0, axis=1)]   # the magnetometer is slower
    return m[keep]


def test_fusion_raw_spread_matches_the_readme(fusion_mag):
    n = np.linalg.norm(fusion_mag, axis=1)
    assert n.std() / n.mean() == pytest.approx(0.048, abs=0.001)


def test_fusion_sphere_fit(fusion_mag):
    """README: a hard-iron sphere fit brings the spread from 4.8 % to 3.8 %. The
    geometric fit here does at least that well; the recording leaves most of the sphere
    empty, and the verdict says so."""
    cal = fit_sphere(fusion_mag)
    q = cal.quality
    assert q.magnitude_spread_before == pytest.approx(0.048, abs=0.001)
    assert 0.030 < q.magnitude_spread_after <= 0.038
    assert q.condition < 100                       # 4 parameters stay determined
    assert not cal.verdict.ok and "poor coverage" in cal.verdict.summary


def test_fusion_ellipsoid_is_reported_ill_conditioned(fusion_mag):
    """README: the full ellipsoid is ill-conditioned on this recording. Its tiny
    residual is over-fitting; the verdict must reject it, not return it as good."""
    cal = fit_ellipsoid(fusion_mag)
    assert not cal.verdict.ok
    assert "ill-conditioned" in cal.verdict.summary and "poor coverage" in cal.verdict.summary
    assert cal.quality.condition > 1e3


def test_fusion_level_part_is_no_level_turn():
    """The mostly level part (tilt < 3 deg) as a 2-D turn: with a vertical field of about
    40 uT a few degrees of tilt move the 15 uT horizontal field a lot, and the turn has a
    hole: the 2-D fit must not be called good."""
    from compassgen.design.calibration import fit_ellipse

    d = recording(FUSION, ",", 1, slice(None))
    acc, mag = d[:, 4:7], d[:, 7:10]
    keep = np.r_[True, np.any(np.diff(mag, axis=0) != 0, axis=1)]
    tilt = np.degrees(np.arccos(np.clip(acc[:, 2] / np.linalg.norm(acc, axis=1), -1, 1)))
    cal = fit_ellipse(mag[keep & (tilt < 3.0), :2])
    assert not cal.verdict.ok


def test_repoimu_roll_only_is_not_an_ellipsoid():
    """The TStick rolls about one axis: the field traces a ring, not a sphere."""
    m = recording(REPOIMU, ";", 2, [11, 12, 13])
    cal = fit_ellipsoid(m[::3])
    assert not cal.verdict.ok and "poor coverage" in cal.verdict.summary
    sphere = fit_sphere(m[::3])
    assert not sphere.verdict.ok


def test_minmax_3d():
    """3-D min/max on a full tumble: the box centre is near the offset (the tumble's
    extremes are sampled, not exact); on one hemisphere the box centre is wrong and
    the verdict rejects the result (here as a poor fit: the wrong centre spreads the
    corrected directions over the whole sphere)."""
    from compassgen.design.calibration import fit_minmax

    raw = tumble("table_5_2", 400, np.random.default_rng(0), noise=False)
    offset = distortion_3d("table_5_2")[0]
    cal = fit_minmax(raw)
    assert cal.verdict.ok and cal.dims == 3
    assert cal.offset == pytest.approx(offset, abs=10.0)
    half = fit_minmax(raw[(raw - offset)[:, 2] > 150.0])
    assert not half.verdict.ok
