"""Scaling that holds at any inclination (issue 16, item 4): the 2-D fits map the TOTAL
field to the radius, the level check refuses a turn that is not in the sensor's x-y
plane, the z offset comes from an upside-down turn, in the calibrate command, in the
on-device C (lc_cal_fit.c) and in its bit-exact model (design/calibration/kernel.py).

The issue's case: a level-turn calibration with `--radius 8192` mapped the horizontal
field to 8192, so at an inclination of 78 degrees and more the corrected z saturated and
a tilt-compensated heading of 60 degrees read 71 / 119 degrees at 20-40 degrees of pitch,
with status OK. Simulated sensor here: a 3000-count field (an LSM9DS1-like range), hard
iron (150, -80) counts, a mild soft iron in x-y, and z as sensitive as the x/y geometric
mean (what a 2-D fit assumes for z: any other z gain is an error no level turn can see,
which the 3-D fits remove)."""
from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compassgen import cli
from compassgen.design.calibration import CalibrationError, fit_ellipse, fit_minmax
from compassgen.design.calibration.kernel import (STATUS, CalParams, correct_model, ellipse_accumulate,
                                                  ellipse_finish_model, ellipse_z_mean_model, minmax_finish_model,
                                                  quantize)
from compassgen.design.fixedpoint import LSB_DEG
from compassgen.verify.attitudes import synthetic_readings

FIELD = 3000.0                                # raw counts of the total field
OFFSET = np.array([150.0, -80.0, 0.0])
SOFT = np.array([[1.06, 0.03, 0.0], [0.03, 0.95, 0.0], [0.0, 0.0, math.sqrt(1.06 * 0.95 - 0.03**2)]])


def sensor(yaw, pitch, roll, inclination, offset=OFFSET):
    """Raw int16 magnetometer (hard + soft iron) and accelerometer readings."""
    mag, acc = synthetic_readings(yaw, pitch, roll, inclination, 1.0, 0.5)
    raw = offset + (mag.astype(float) / 32767.0 * FIELD) @ SOFT.T
    return np.round(raw).astype(np.int64), acc


def level_turn(inclination, roll=0.0, offset=OFFSET, step=5.0):
    psi = np.arange(0.0, 360.0, step)
    return sensor(psi, np.zeros_like(psi), np.full_like(psi, roll), inclination, offset)[0]


def write_log(path, raw, columns=("mag x", "mag y", "mag z")):
    rows = [",".join(columns)] + [",".join(str(int(v)) for v in r[:len(columns)]) for r in raw]
    path.write_text("\n".join(rows) + "\n")
    return path


def calibrate(tmp_path, capsys, log, *options) -> tuple[int, CalParams | None, str]:
    code = cli.main(["calibrate", str(log), "--out-dir", str(tmp_path), "--name", "dev", "--no-plot",
                     *map(str, options)])
    err = capsys.readouterr().err
    if code not in (0, 3):
        return code, None, err
    c = tomllib.loads((tmp_path / "dev_calibration.toml").read_text())["c_params"]
    return code, CalParams(shift=c["shift"], method=c["method"], offset=tuple(c["offset_q8"]),
                           matrix=tuple(c["matrix"])), err


def c_heading(library, params: CalParams, yaw, pitch, inclination):
    """The C correction then the C heading kernel on one attitude (roll 0)."""
    raw, acc = sensor([yaw], [pitch], [0.0], inclination)
    cal = library.ffi.new("lc_cal_params_t *")
    cal.version, cal.shift, cal.method = params.version, params.shift, params.method
    cal.offset, cal.matrix = list(params.offset), list(params.matrix)
    out = library.ffi.new("int16_t[3]")
    library.lib.lc_cal_correct(cal, library.ffi.new("int16_t[3]", [int(v) for v in raw[0]]), out)
    corrected = np.array(list(out), np.int64)
    h = library["heading"].process(corrected.reshape(1, 3), acc)
    return float(h["magnetic"][0]) * LSB_DEG, int(h["status"][0]), corrected


def wrapped(a) -> float:
    return (a + 180.0) % 360.0 - 180.0


@pytest.fixture(scope="module")
def turn_logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("turns")
    return {inc: write_log(folder / f"turn_{inc}.csv", level_turn(inc)) for inc in (0, 60, 78, 80, 85, 89)}


# --- the case ---------------------------------------------------------------------------

@pytest.mark.parametrize("inclination, tolerance", [(78, 0.5), (80, 0.5), (85, 0.5), (89, 2.0)])
def test_high_inclination_heading_after_calibrate(library, turn_logs, tmp_path, capsys, inclination, tolerance):
    """`compassgen calibrate` with its default --radius 8192 on a level turn logged with z,
    then the C correction and heading at 60 degrees, 20-40 degrees of pitch: the corrected
    field has magnitude 8192 (no axis near saturation) and the heading is within 0.5
    degrees. The issue's case is inclination 78. At 89 degrees the horizontal field is 52
    raw counts, so the +-0.5 count rounding of the raw samples alone moves the heading by up
    to about 1 degree: 2 degrees allowed there."""
    code, params, err = calibrate(tmp_path, capsys, turn_logs[inclination])
    assert code == 0, err
    for pitch in (20.0, 30.0, 40.0):
        heading, status, corrected = c_heading(library, params, 60.0, pitch, inclination)
        assert status == 0
        assert np.max(np.abs(corrected)) < 9000
        assert np.linalg.norm(corrected) == pytest.approx(8192, rel=0.01)
        assert abs(wrapped(heading - 60.0)) <= tolerance, (inclination, pitch, heading)


def test_the_old_horizontal_radius_failed_there(library):
    """The control: the same turn with the horizontal field mapped to 8192 (the old
    default) saturates z and the heading is off by more than 5 degrees at 78 degrees of
    inclination and 20 degrees of pitch, with status OK: the test above would see it."""
    raw = level_turn(78)
    old = quantize(fit_ellipse(raw[:, :2].astype(float), 8192, "halir-flusser"))
    heading, status, corrected = c_heading(library, old, 60.0, 20.0, 78)
    assert status == 0 and np.max(corrected) == 32767
    assert abs(wrapped(heading - 60.0)) > 5.0


@pytest.mark.parametrize("inclination", [78, 85, 89])
def test_high_inclination_heading_after_the_on_device_fit(library, inclination):
    """The on-device C ellipse and min/max fits on the same turn (z summed): radius 8192
    is the total field there too (no axis near saturation at 20-40 degrees of pitch), and
    the ellipse's heading is within 0.5 degrees. (Min/max cannot undo the soft iron's x-y
    coupling, which pitch applies to the large vertical field: its heading is not checked.)"""
    raw = level_turn(inclination)
    ffi, lib = library.ffi, library.lib
    el = ffi.new("lc_cal_ellipse_t *")
    mm = ffi.new("lc_cal_minmax_t *")
    lib.lc_cal_ellipse_init(el)
    lib.lc_cal_minmax_init(mm)
    for r in raw:
        v = ffi.new("int16_t[3]", [int(x) for x in r])
        assert lib.lc_cal_ellipse_add(el, v) == STATUS["OK"]
        lib.lc_cal_minmax_add(mm, v)
    for finish, tolerance in ((lambda p: lib.lc_cal_ellipse_finish(el, 8192, p), 0.5),
                              (lambda p: lib.lc_cal_minmax_finish(mm, 2, 8192, p), None)):
        c = ffi.new("lc_cal_params_t *")
        assert finish(c) == STATUS["OK"]
        params = CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix))
        for pitch in (20.0, 30.0, 40.0):
            heading, status, corrected = c_heading(library, params, 60.0, pitch, inclination)
            assert status == 0 and np.max(np.abs(corrected)) < 9000
            assert np.linalg.norm(corrected) == pytest.approx(8192, rel=0.05)
            if tolerance is not None:
                assert abs(wrapped(heading - 60.0)) <= tolerance, (pitch, heading)


# --- C == model == float, with z ---------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(inclination=st.floats(0.0, 89.0), z_offset=st.integers(-3000, 3000), radius=st.sampled_from([0, 1000, 8192]),
       noise=st.floats(0.0, 2.0), seed=st.integers(0, 2**32 - 1))
def test_level_fits_with_z_equal_model_and_float(library, inclination, z_offset, radius, noise, seed):
    """Random level turns with a z column and a known z offset: the C ellipse and min/max
    fits equal their models bit for bit and the float fits with the same z (thesis-ls /
    bounding box) to 1 LSB; the z offset is stored as given."""
    rng = np.random.default_rng(seed)
    raw = level_turn(inclination, offset=OFFSET + [0.0, 0.0, z_offset]).astype(float)
    raw = np.round(raw + rng.normal(0, noise, raw.shape)).astype(np.int64)
    ffi, lib = library.ffi, library.lib
    el, mm = ffi.new("lc_cal_ellipse_t *"), ffi.new("lc_cal_minmax_t *")
    lib.lc_cal_ellipse_init(el)
    lib.lc_cal_minmax_init(mm)
    el.z_offset = mm.z_offset = z_offset * 256
    for r in raw:
        v = ffi.new("int16_t[3]", [int(x) for x in r])
        lib.lc_cal_ellipse_add(el, v)
        lib.lc_cal_minmax_add(mm, v)
    state, _ = ellipse_accumulate(raw, z_offset=z_offset * 256)
    assert lib.lc_cal_ellipse_z_mean(el) == ellipse_z_mean_model(state)
    cases = (
        (lambda p: lib.lc_cal_ellipse_finish(el, radius, p), ellipse_finish_model(state, radius),
         lambda: fit_ellipse(raw[:, :2].astype(float), radius or None, "thesis-ls", raw[:, 2], z_offset)),
        (lambda p: lib.lc_cal_minmax_finish(mm, 2, radius, p),
         minmax_finish_model(raw.min(0), raw.max(0), len(raw), 2, radius, z_offset * 256),
         lambda: fit_minmax(raw[:, :2].astype(float), radius or None, raw[:, 2], z_offset)),
    )
    for finish, (want_status, want), flt in cases:
        is_ellipse = finish is cases[0][0]
        c = ffi.new("lc_cal_params_t *")
        assert finish(c) == STATUS[want_status]
        if want is None:
            continue
        got = CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix))
        assert got == want and got.offset[2] == z_offset * 256
        q = quantize(flt())
        assert got.shift == q.shift
        assert np.max(np.abs(np.array(got.matrix) - np.array(q.matrix))) <= 1
        assert np.max(np.abs(np.array(got.offset) - np.array(q.offset))) <= 1
        if radius and is_ellipse:
            # the total field at any attitude maps to the radius (float check of the C's
            # params; min/max leaves the soft iron's coupling of up to 3 % here)
            tilted, _ = sensor([37.0], [55.0], [-20.0], inclination, OFFSET + [0.0, 0.0, z_offset])
            assert np.linalg.norm(correct_model(got, tilted)) == pytest.approx(radius, rel=0.02)


# --- the level check ------------------------------------------------------------------------------

@pytest.mark.parametrize("roll, refused", [(0.0, False), (5.0, False), (45.0, True), (90.0, True)])
def test_a_turn_outside_the_x_y_plane_is_refused(library, tmp_path, capsys, roll, refused):
    """A level turn with the sensor rolled on its mount (its z axis not vertical): 5
    degrees of roll pass; 45 and 90 degrees (z horizontal) are refused by the C fits
    (ERR_PLANE), their models, the float fits and the calibrate command."""
    raw = level_turn(50.0, roll=roll)
    ffi, lib = library.ffi, library.lib
    el, mm = ffi.new("lc_cal_ellipse_t *"), ffi.new("lc_cal_minmax_t *")
    lib.lc_cal_ellipse_init(el)
    lib.lc_cal_minmax_init(mm)
    for r in raw:
        v = ffi.new("int16_t[3]", [int(x) for x in r])
        lib.lc_cal_ellipse_add(el, v)
        lib.lc_cal_minmax_add(mm, v)
    c = ffi.new("lc_cal_params_t *")
    status_el = lib.lc_cal_ellipse_finish(el, 8192, c)
    status_mm = lib.lc_cal_minmax_finish(mm, 2, 8192, c)
    assert status_el == STATUS[ellipse_finish_model(ellipse_accumulate(raw)[0], 8192)[0]]
    assert status_mm == STATUS[minmax_finish_model(raw.min(0), raw.max(0), len(raw), 2, 8192)[0]]
    code, _, err = calibrate(tmp_path, capsys, write_log(tmp_path / "turn.csv", raw))
    if refused:
        assert status_el in (STATUS["ERR_PLANE"], STATUS["ERR_DEGENERATE"], STATUS["ERR_RANGE"])
        assert status_mm == STATUS["ERR_PLANE"]
        assert code == 1 and "plane tilted" in err
        with pytest.raises(CalibrationError, match="plane tilted"):
            fit_ellipse(raw[:, :2].astype(float), 8192, "thesis-ls", raw[:, 2])
    else:
        assert status_el == status_mm == STATUS["OK"]
        assert code == 0, err


def test_the_on_device_level_check_at_45_degrees(library):
    """At 45 degrees of roll the x-y projection is still a fine ellipse: only the level
    check refuses it (ERR_PLANE), not the fit's own conditions."""
    raw = level_turn(50.0, roll=45.0)
    status, _ = ellipse_finish_model(ellipse_accumulate(raw)[0], 8192)
    assert status == "ERR_PLANE"


# --- the z offset -------------------------------------------------------------------------------------

def test_z_offset_from_an_upside_down_turn(library, tmp_path, capsys):
    """An upright and an upside-down level turn (rolled 180 degrees): half the sum of the
    two mean z is the z offset, in C (lc_cal_ellipse_z_mean) and in the calibrate command
    (--flip); the offset is stored and the corrected field is 8192 at any attitude."""
    true_z = 420.0
    offset = OFFSET + [0.0, 0.0, true_z]
    up, down = level_turn(60.0, 0.0, offset), level_turn(60.0, 180.0, offset)
    ffi, lib = library.ffi, library.lib
    means = []
    for raw in (up, down):
        el = ffi.new("lc_cal_ellipse_t *")
        lib.lc_cal_ellipse_init(el)
        for r in raw:
            lib.lc_cal_ellipse_add(el, ffi.new("int16_t[3]", [int(x) for x in r]))
        means.append(lib.lc_cal_ellipse_z_mean(el))
    assert (means[0] + means[1]) / 2 / 256 == pytest.approx(true_z, abs=0.5)
    code, params, err = calibrate(tmp_path, capsys, write_log(tmp_path / "up.csv", up), "--flip",
                                  write_log(tmp_path / "down.csv", down))
    assert code == 0, err
    assert params.offset[2] / 256 == pytest.approx(true_z, abs=0.5)
    tilted, _ = sensor([10.0, 200.0], [70.0, -35.0], [30.0, 120.0], 60.0, offset)
    assert np.linalg.norm(correct_model(params, tilted), axis=1) == pytest.approx([8192, 8192], rel=0.01)


def test_z_offset_option(tmp_path, capsys):
    code, params, err = calibrate(tmp_path, capsys, write_log(tmp_path / "t.csv", level_turn(30.0)),
                                  "--z-offset", "-123.5")
    assert code == 0, err
    assert params.offset[2] == round(-123.5 * 256)


# --- logs without z ------------------------------------------------------------------------------------

def test_no_z_column_keeps_the_z_gain_at_most_1(tmp_path, capsys):
    """Without z and without --inclination the total field is unknown: the radius is cut so
    that the z gain is 1 (the corrected z never beyond the raw z), and a note says so."""
    log = write_log(tmp_path / "xy.csv", level_turn(70.0), columns=("mag x", "mag y"))
    code, params, err = calibrate(tmp_path, capsys, log)
    assert code == 0 and "no z column" in err
    assert params.gains[2, 2] == pytest.approx(1.0, abs=2.0 ** (params.shift - 15))


def test_inclination_option_scales_the_horizontal_radius(tmp_path, capsys):
    """--inclination I: the horizontal circle gets 8192 cos I, so the total field is 8192."""
    raw = level_turn(70.0)
    code, params, err = calibrate(tmp_path, capsys, write_log(tmp_path / "xy.csv", raw, ("mag x", "mag y")),
                                  "--inclination", "70")
    assert code == 0, err
    level = correct_model(params, raw)[:, :2].astype(float)
    assert np.mean(np.linalg.norm(level, axis=1)) == pytest.approx(8192 * math.cos(math.radians(70)), rel=0.01)
    code, _, err = calibrate(tmp_path, capsys, write_log(tmp_path / "xyz.csv", raw), "--inclination", "70")
    assert code == 1 and "--inclination is for logs without a z column" in err
