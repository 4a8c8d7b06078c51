"""Design-time 2-D calibration fits (design/calibration/fit2d.py) against the thesis's ellipses
(Tables 5-2, 5-6), its equations (5-2, 5-3, 5-8), random hard/soft iron, and degenerate
input. Expected values come from the synthetic distortion (tests/helpers/calibration_synth.py)
or from the thesis's formulas written out here, never from the code under test."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers.calibration_synth import (THESIS_ELLIPSES, distortion, heading_error_deg, level_field,
                                             level_turn, level_turn_clean, rms)
from compassgen.design.calibration import (CalibrationError, conic_to_ellipse, fit_ellipse, fit_minmax,
                                           level_heading_deg)

NAMES = sorted(THESIS_ELLIPSES)
ALGORITHMS = ("halir-flusser", "thesis-ls")
EXACT_HEADING_DEG = 0.05          # issue 4: without noise
NOISY_HEADING_DEG = 0.3           # issue 4: with the thesis-like noise
SEEDS = range(5)


def angle_diff(a, b):
    """Difference of two axis angles, modulo pi."""
    return abs((a - b + math.pi / 2) % math.pi - math.pi / 2)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("name", NAMES)
def test_thesis_ellipse_recovered_exactly(name, algorithm):
    a, b, cx, cy, angle = THESIS_ELLIPSES[name]
    psi, raw = level_turn(name)
    cal = fit_ellipse(raw, algorithm=algorithm)
    g = cal.geometry
    assert g["centre"] == pytest.approx([cx, cy], abs=1e-6)
    assert g["semi_major"] == pytest.approx(a, abs=1e-6)
    assert g["semi_minor"] == pytest.approx(b, abs=1e-6)
    assert angle_diff(g["angle_rad"], angle) < 1e-9
    assert cal.offset == pytest.approx((cx, cy, 0.0), abs=1e-6)
    q = cal.quality
    assert q.samples == 24 and q.residual_rms < 1e-9 and q.magnitude_spread_after < 1e-9
    assert q.coverage == 1.0 and q.largest_gap_deg == pytest.approx(15.0, abs=1e-6)
    assert cal.verdict.ok, cal.verdict.reasons
    assert rms(heading_error_deg(cal.apply(raw), psi)) <= EXACT_HEADING_DEG


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("name", NAMES)
def test_thesis_ellipse_with_noise(name, algorithm):
    """Fit one noisy turn, evaluate the heading on a second, independent noisy turn (the
    thesis measured its corrected readings anew)."""
    a, b, cx, cy, angle = THESIS_ELLIPSES[name]
    errors = []
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        psi, fit_turn = level_turn(name, rng)
        _, test_turn = level_turn(name, rng)
        cal = fit_ellipse(fit_turn, algorithm=algorithm)
        assert cal.verdict.ok, cal.verdict.reasons
        g = cal.geometry
        assert g["centre"] == pytest.approx([cx, cy], abs=0.5)
        assert g["semi_major"] == pytest.approx(a, abs=1.0)
        assert g["semi_minor"] == pytest.approx(b, abs=1.0)
        # The Table 5-2 ellipse is nearly a circle (a/b = 1.058): its tilt is least sure.
        assert angle_diff(g["angle_rad"], angle) < (0.1 if name == "table_5_2" else 0.01)
        errors.append(rms(heading_error_deg(cal.apply(test_turn), psi)))
    assert max(errors) <= NOISY_HEADING_DEG, errors


def thesis_minmax(raw):
    """(5-2), (5-3) written out: scale factors, offsets, x' = x x_sf + x_off."""
    x, y = raw[:, 0], raw[:, 1]
    xmax, xmin, ymax, ymin = x.max(), x.min(), y.max(), y.min()
    x_sf = max(1.0, (ymax - ymin) / (xmax - xmin))
    y_sf = max(1.0, (xmax - xmin) / (ymax - ymin))
    x_off = ((xmax - xmin) / 2 - xmax) * x_sf
    y_off = ((ymax - ymin) / 2 - ymax) * y_sf
    return np.column_stack([x * x_sf + x_off, y * y_sf + y_off])


@pytest.mark.parametrize("name", NAMES)
def test_minmax_is_the_thesis_method(name):
    _, raw = level_turn(name, np.random.default_rng(1))
    cal = fit_minmax(raw)
    assert np.allclose(cal.apply(raw), thesis_minmax(raw), atol=1e-9)


def test_minmax_exact_on_an_axis_aligned_ellipse():
    """With the axes along x and y, the 15-degree samples include the extremes: exact."""
    psi = np.arange(0.0, 360.0, 15.0)
    raw = np.array([-120.0, 35.0]) + level_field(psi, 1.0) * np.array([300.0, 210.0])
    cal = fit_minmax(raw)
    assert rms(heading_error_deg(cal.apply(raw), psi)) <= EXACT_HEADING_DEG


@pytest.mark.parametrize("name", NAMES)
def test_minmax_cannot_undo_a_rotated_ellipse(name):
    """The thesis ellipses are tilted (1.88, 1.59 rad): a diagonal M leaves an error that
    the best ellipse removes; min/max still beats no correction by far."""
    psi, raw = level_turn(name)
    err_raw = rms(heading_error_deg(raw, psi))
    err_minmax = rms(heading_error_deg(fit_minmax(raw).apply(raw), psi))
    err_ellipse = rms(heading_error_deg(fit_ellipse(raw).apply(raw), psi))
    assert err_ellipse < 1e-6 < EXACT_HEADING_DEG < err_minmax < err_raw / 10


@pytest.mark.parametrize("name", NAMES)
def test_thesis_scale_is_5_8(name):
    """radius=None: gains x_sf = max(1, b/a) along the axes: the major axis keeps its
    length, the minor is stretched by a/b (5-8)."""
    a, b, *_ = THESIS_ELLIPSES[name]
    _, raw = level_turn(name)
    cal = fit_ellipse(raw)
    gains = np.linalg.eigvalsh(cal.M[:2, :2])
    assert gains == pytest.approx([1.0, a / b], rel=1e-9)
    assert cal.radius == pytest.approx(a, rel=1e-9)
    assert cal.M[2, 2] == pytest.approx(math.sqrt(a / b), rel=1e-9)      # z: sqrt(det M_xy)


@pytest.mark.parametrize("name", NAMES)
def test_printed_5_7_would_rotate_the_heading(name):
    """(5-7) as printed maps the circle to the ellipse; its inverse diag(sf) R(alpha)' ends
    in the ellipse's own frame and turns every heading by alpha (modulo the axis
    direction), which is why the fit uses the symmetric R diag(sf) R'."""
    a, b, cx, cy, angle = THESIS_ELLIPSES[name]
    psi, raw = level_turn(name)
    c, s = math.cos(angle), math.sin(angle)
    printed_inverse = np.diag([1.0, a / b]) @ np.array([[c, s], [-s, c]])
    err = heading_error_deg((raw - [cx, cy]) @ printed_inverse.T, psi)
    assert np.std(err) < 5.0 and abs(np.mean(err)) > 60.0                # a big rotation
    assert rms(heading_error_deg(fit_ellipse(raw).apply(raw), psi)) < 1e-6


def test_target_radius():
    _, raw = level_turn("table_5_6")
    cal = fit_ellipse(raw, radius=8192)
    assert np.linalg.norm(cal.apply(raw), axis=1) == pytest.approx(8192.0, rel=1e-9)


def test_heading_convention():
    """x forward, y right: facing east (90 deg) the north field is on the left (-y)."""
    assert level_heading_deg(1.0, 0.0) == 0.0
    assert level_heading_deg(0.0, -1.0) == pytest.approx(90.0)
    assert level_heading_deg(-1.0, 0.0) == pytest.approx(180.0)
    assert level_heading_deg(0.0, 1.0) == pytest.approx(270.0)


# --- random hard and soft iron -------------------------------------------------------

def expanded_conic(centre, a, b, angle):
    """(p - c)' R diag(1/a^2, 1/b^2) R' (p - c) = 1 multiplied out, x^2 coefficient 1."""
    c, s = math.cos(angle), math.sin(angle)
    A = c * c / a**2 + s * s / b**2
    B = 2 * c * s * (1 / a**2 - 1 / b**2)
    C = s * s / a**2 + c * c / b**2
    x0, y0 = centre
    D = -2 * A * x0 - B * y0
    E = -2 * C * y0 - B * x0
    F = A * x0 * x0 + B * x0 * y0 + C * y0 * y0 - 1
    return np.array([A, B, C, D, E, F]) / A


ELLIPSES = st.tuples(
    st.floats(-3000, 3000), st.floats(-3000, 3000),          # centre
    st.floats(40, 3000),                                      # semi-major
    st.floats(1.0, 3.0),                                      # axis ratio
    st.floats(0.0, math.pi, exclude_max=True),                # tilt
)


@given(ELLIPSES)
def test_conic_geometry_recovered(e):
    cx, cy, a, ratio, angle = e
    b = a / ratio
    g = conic_to_ellipse(expanded_conic((cx, cy), a, b, angle))
    assert g.centre == pytest.approx((cx, cy), abs=1e-6 * a)
    assert g.semi_major == pytest.approx(a, rel=1e-7)
    assert g.semi_minor == pytest.approx(b, rel=1e-7)
    if ratio > 1.001:
        assert angle_diff(g.angle_rad, angle) < 1e-5


@settings(max_examples=60)
@given(ELLIPSES, st.sampled_from(ALGORITHMS))
def test_random_hard_and_soft_iron_undone(e, algorithm):
    cx, cy, a, ratio, angle = e
    b = a / ratio
    r = math.sqrt(a * b)
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s], [s, c]])
    W = R @ np.diag([a / r, b / r]) @ R.T
    psi = np.arange(0.0, 360.0, 15.0)
    raw = np.array([cx, cy]) + level_field(psi, r) @ W.T
    cal = fit_ellipse(raw, radius=1000.0, algorithm=algorithm)
    assert cal.M[:2, :2] @ W == pytest.approx(1000.0 / r * np.eye(2), abs=1e-6 * 1000.0 / r)
    assert rms(heading_error_deg(cal.apply(raw), psi)) <= EXACT_HEADING_DEG


# --- degenerate input ----------------------------------------------------------------

def turn(step=15.0, start=0.0, stop=360.0):
    psi = np.arange(start, stop, step)
    centre, W, r = distortion("table_5_6")
    return centre + level_field(psi, r) @ W.T


@pytest.mark.parametrize("fit", [fit_minmax, fit_ellipse])
@pytest.mark.parametrize("case, data, message", [
    ("too few", turn()[:3], "too few samples"),
    ("nan", np.vstack([turn(), [[np.nan, 1.0]]]), "NaN or infinite"),
    ("inf", np.vstack([turn(), [[1.0, np.inf]]]), "NaN or infinite"),
    ("constant", np.full((24, 2), 7.0), "constant data"),
    ("line", np.column_stack([np.arange(24.0), 2 * np.arange(24.0) + 1]), "on a line"),
    ("shape", np.zeros((24, 4)), "expected an N x"),
    ("text", [["a", "b"]] * 24, "not numbers"),
])
def test_degenerate_input_is_an_error(fit, case, data, message):
    with pytest.raises(CalibrationError, match=message):
        fit(data)


def test_minmax_needs_spread_on_each_axis():
    data = np.column_stack([np.arange(24.0), np.full(24, 5.0), np.arange(24.0) ** 2])
    with pytest.raises(CalibrationError, match="in a plane|no spread"):
        fit_minmax(data)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_half_turn_is_poor_coverage(algorithm):
    cal = fit_ellipse(turn(start=0.0, stop=180.0), algorithm=algorithm)
    assert not cal.verdict.ok and "poor coverage" in cal.verdict.summary


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_small_arc_is_refused_or_flagged(algorithm):
    """A 40-degree arc with noise: no ellipse is determined. Either no ellipse fits
    (error) or the verdict says why the one found is not to be trusted."""
    rng = np.random.default_rng(3)
    data = turn(step=2.0, start=0.0, stop=40.0) + rng.normal(0, 0.5, (20, 2))
    try:
        cal = fit_ellipse(data, algorithm=algorithm)
    except CalibrationError as exc:
        assert "ellipse" in str(exc)
    else:
        assert not cal.verdict.ok
        assert "poor coverage" in cal.verdict.summary


def test_hyperbola_is_not_an_ellipse():
    t = np.linspace(-2, 2, 24)
    data = np.column_stack([100 * np.cosh(t), 60 * np.sinh(t)])
    data = np.vstack([data, -data])
    with pytest.raises(CalibrationError, match="hyperbola"):
        fit_ellipse(data, algorithm="thesis-ls")
    # The ellipse-specific fit always finds an ellipse: its verdict rejects it.
    try:
        cal = fit_ellipse(data, algorithm="halir-flusser")
    except CalibrationError:
        return
    assert not cal.verdict.ok and "poor fit" in cal.verdict.summary


def test_bad_radius():
    with pytest.raises(CalibrationError, match="radius"):
        fit_ellipse(turn(), radius=-1)
    with pytest.raises(CalibrationError, match="radius"):
        fit_minmax(turn(), radius=float("nan"))


def test_level_turn_clean_is_the_distortion():
    """Self-check of the synthetic data: the undistorted samples lie on the circle."""
    psi, raw = level_turn_clean("table_5_2")
    centre, W, r = distortion("table_5_2")
    u = np.linalg.solve(W, (raw - centre).T).T
    assert np.linalg.norm(u, axis=1) == pytest.approx(r)
    assert heading_error_deg(u, psi) == pytest.approx(0.0, abs=1e-9)
