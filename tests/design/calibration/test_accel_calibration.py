"""Accelerometer calibration (design/calibration/accel.py) and the mounting alignment
(design/calibration/alignment.py): the fits recover known offset, gain and cross-axis
errors; the quantised struct corrects in C to 1 g and passes (or fails) lc_frame_check as
the spec's limits say; the alignment undoes the thesis's level zero offsets; and the
thesis's "3 deg x tan(dip)" is what an uncorrected accelerometer pitch error costs."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers.frontend_sim import Accelerometer, attitude, body_vectors, heading_error_deg, orientations_up_along, to_int16
from compassgen.design.calibration import CalibrationError
from compassgen.design.calibration.accel import (fit_accel, fit_accel_six_position, fit_accel_tumble,
                                                 polar_rotation, position_labels, with_limits)
from compassgen.design.calibration.alignment import (alignment_from_angles, alignment_from_level, level_angles,
                                                     quantize_alignment, rotation_angle_deg)
from compassgen.design.calibration.kernel import STATUS, correct_model, quantize
from compassgen.design.calibration.quality import fibonacci_directions
from compassgen.design.frame import accel_limit_violations, frame_check_model

ONE_G = 8192


def six_readings(acc: Accelerometer, rng, n=200, fixture=np.eye(3)):
    """n readings with each sensor axis up and down; `fixture` turns the positions."""
    ups = np.vstack([np.eye(3), -np.eye(3)]) @ fixture.T
    return np.vstack([acc.read(np.tile(u, (n, 1)), rng) for u in ups]).astype(float)


def tumble_means(acc: Accelerometer, rng, n=26, each=100):
    ups = fibonacci_directions(n)
    return np.array([acc.read(np.tile(u, (each, 1)), rng).mean(axis=0) for u in ups])


def truth_K(acc: Accelerometer) -> np.ndarray:
    """What the calibration must find: corrected = K (raw - offset) = one g x sensor force."""
    return ONE_G / acc.counts_per_g * np.linalg.inv(acc.W)


def devices():
    return st.integers(0, 2**31 - 1).map(lambda seed: (Accelerometer.adxl345(np.random.default_rng(seed)), seed))


@given(devices())
def test_six_position_recovers_offset_gain_and_cross_axis_without_noise(device):
    acc, seed = device
    exact = Accelerometer(acc.W, acc.offset, 8192.0, 0.0)      # no noise, 8192 counts/g: rounding negligible
    cal = fit_accel_six_position(six_readings(exact, np.random.default_rng(seed), n=1), ONE_G)
    K = ONE_G / 8192.0 * np.linalg.inv(acc.W)
    assert np.allclose(cal.M, K, atol=2e-4 * np.abs(K).max())
    assert np.allclose(cal.offset, acc.offset, atol=0.5)                # readings rounded to counts
    assert cal.geometry["fixture_rotation_deg"] < 0.01 and cal.verdict.ok


@settings(max_examples=25)
@given(devices())
def test_tumble_recovers_offset_gain_and_cross_axis(device):
    acc, seed = device
    rng = np.random.default_rng(seed)
    cal = fit_accel_tumble(tumble_means(acc, rng), ONE_G)
    K = truth_K(acc)
    # 100 readings a position with 1 LSB of noise: the means are good to about 0.1 LSB
    assert np.abs(cal.M - K).max() <= 2e-3 * np.abs(K).max()
    assert np.abs(np.asarray(cal.offset) - acc.offset).max() <= 0.15
    assert cal.verdict.ok and cal.quality.residual_rms < 1e-3


def test_six_position_reports_the_fixture_rotation():
    """Positions square to a reference turned 2 deg from the sensor: the rotation goes into
    the reported fixture rotation, not into the (symmetric) calibration."""
    acc = Accelerometer(np.diag([1.02, 0.97, 1.01]), np.array([5.0, -3.0, 8.0]), 256.0, 0.0)
    fixture = alignment_from_angles(1.0, -1.5, 0.8)
    cal = fit_accel_six_position(six_readings(Accelerometer(acc.W, acc.offset, 8192.0, 0.0),
                                              np.random.default_rng(0), n=1, fixture=fixture), ONE_G)
    assert cal.geometry["fixture_rotation_deg"] == pytest.approx(rotation_angle_deg(fixture), abs=0.01)
    assert np.allclose(cal.M, cal.M.T)
    assert np.allclose(np.diag(cal.M), ONE_G / 8192.0 / np.diag(acc.W), rtol=1e-4)


def test_six_position_needs_every_axis_up_and_down():
    acc = Accelerometer(np.eye(3), np.zeros(3), 256.0, 0.0)
    readings = six_readings(acc, np.random.default_rng(0), n=2)
    assert sorted(set(position_labels(readings))) == ["+x", "+y", "+z", "-x", "-y", "-z"]
    with pytest.raises(CalibrationError, match=r"no reading with -z pointing up"):
        fit_accel_six_position(readings[:10], ONE_G)


def test_polar_decomposition():
    R = alignment_from_angles(3.0, -2.0, 10.0)
    S = np.array([[1.1, 0.02, -0.01], [0.02, 0.95, 0.03], [-0.01, 0.03, 1.0]])
    R2, S2 = polar_rotation(R @ S)
    assert np.allclose(R2, R) and np.allclose(S2, S)
    with pytest.raises(CalibrationError, match="mirrors"):
        polar_rotation(np.diag([1.0, 1.0, -1.0]))


def test_motion_in_the_static_readings_is_a_poor_fit():
    rng = np.random.default_rng(1)
    acc = Accelerometer.adxl345(rng)
    means = tumble_means(acc, rng)
    means[::3] *= 1.05                                     # a third of them shaken: |a| 5 % off
    cal = fit_accel(means, "tumble", ONE_G)
    assert not cal.verdict.ok and any(r.startswith("poor fit") for r in cal.verdict.reasons)


def test_quantised_struct_corrects_in_c_and_passes_the_check(library, designs):
    rng = np.random.default_rng(4)
    acc = Accelerometer.adxl345(rng)
    cal = fit_accel_tumble(tumble_means(acc, rng), ONE_G)
    params = quantize(cal)
    assert frame_check_model(designs["frame"], params, "ACCEL") == "OK"
    assert library.lib.lc_frame_check(_struct(library, params), 1) == STATUS["OK"]
    ups = fibonacci_directions(50)
    raw = acc.read(ups, np.random.default_rng(5)).astype(np.int64)
    corrected = correct_model(params, raw)
    c = np.array([_c_correct(library, params, r) for r in raw])
    assert np.array_equal(c, corrected)
    # |corrected| = 1 g to the noise of one reading (1 LSB of 256 counts/g = 32 output counts)
    assert np.abs(np.linalg.norm(corrected, axis=1) - ONE_G).max() < 4 * 32


def _struct(library, params):
    from compassgen.bindings.api import cal_params_struct

    return cal_params_struct(library.ffi, params)


def _c_correct(library, params, raw):
    out = library.ffi.new("int16_t[3]")
    library.lib.lc_cal_correct(_struct(library, params), library.ffi.new("int16_t[3]", [int(v) for v in raw]), out)
    return list(out)


def test_limits_are_reported_and_refused(designs):
    frame = designs["frame"]
    acc = Accelerometer(np.diag([1.0, 1.0, 1.3]), np.zeros(3), 256.0, 0.0)    # z gain 30 % off
    cal = fit_accel_six_position(six_readings(acc, np.random.default_rng(0), n=1), ONE_G)
    violations = accel_limit_violations(frame, cal.M)
    assert len(violations) == 1 and violations[0].startswith("gain of z is -23")
    flagged = with_limits(cal, violations)
    assert not flagged.verdict.ok and flagged.verdict.reasons[-1].startswith("out of limits: gain of z")
    assert frame_check_model(frame, quantize(cal), "ACCEL") == "ERR_RANGE"


# --- the mounting alignment --------------------------------------------------------------

@given(st.floats(-8, 8), st.floats(-8, 8), st.floats(-20, 20))
def test_alignment_from_the_level_reading(roll, pitch, yaw):
    """A sensor frame turned by (roll, pitch): its level reading gives the angles back and
    R maps the reading onto (0, 0, -1 g); the yaw is what it was given."""
    R = alignment_from_angles(roll, pitch, yaw)
    level = R.T @ np.array([0.0, 0.0, -ONE_G])
    r, p = level_angles(level)
    assert r == pytest.approx(roll, abs=1e-9) and p == pytest.approx(pitch, abs=1e-9)
    back = alignment_from_level(level, yaw)
    assert np.allclose(back @ level, [0, 0, -ONE_G], atol=1e-6)
    assert np.allclose(back, R, atol=1e-12)


def test_quantised_alignment_is_a_checked_rotation(designs):
    R = alignment_from_angles(0.3, 3.0)
    p = quantize_alignment(R)
    assert p.shift == 1 and p.method == 7 and p.offset == (0, 0, 0)
    assert max(abs(v - round(r * 16384)) for v, r in zip(p.matrix, R.ravel())) == 0
    assert frame_check_model(designs["frame"], p, "ALIGNMENT") == "OK"
    assert frame_check_model(designs["frame"], quantize_alignment(alignment_from_angles(0, 11.0)),
                             "ALIGNMENT") == "ERR_RANGE"
    with pytest.raises(ValueError, match="rotation"):
        quantize_alignment(np.diag([1.0, 1.0, -1.0]))


def test_three_degrees_of_pitch_cost_about_three_times_tan_dip(library):
    """The issue: the thesis's +3 deg pitch offset alone makes about 3 deg x tan(dip) of
    heading error at 50 deg inclination (an accelerometer reading pitch that the
    magnetometer does not have), and the accelerometer calibration's offset removes it.
    Level attitudes at every 15 deg of heading; float readings at 8192 counts."""
    yaw = np.arange(0, 360, 15.0)
    b_mag, b_acc = body_vectors(attitude(yaw, 0 * yaw, 0 * yaw), 50.0, 9000.0, 8192.0)
    tilt = alignment_from_angles(0.0, 3.0)
    acc_offset = to_int16(b_acc @ tilt) - to_int16(b_acc)          # the accelerometer alone reads 3 deg of pitch
    out = library.heading.process(to_int16(b_mag), to_int16(b_acc) + acc_offset)
    err = heading_error_deg(out["magnetic"], yaw)
    assert np.abs(err).max() == pytest.approx(3.0 * math.tan(math.radians(50.0)), rel=0.05)
    fixed = library.heading.process(to_int16(b_mag), to_int16(b_acc))
    assert np.abs(heading_error_deg(fixed["magnetic"], yaw)).max() < 0.02


def test_spread_orientations_helper():
    rng = np.random.default_rng(0)
    dirs = fibonacci_directions(26)
    rots = orientations_up_along(dirs, rng)
    assert np.allclose(np.einsum("nji,j->ni", rots, [0.0, 0.0, -1.0]), dirs, atol=1e-9)
