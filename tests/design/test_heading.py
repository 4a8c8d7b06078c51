"""The generated tilt-compensated heading: convention, statuses, error bound, real data.

Synthetic readings are built here with scipy's Rotation (ZYX yaw, pitch, roll, body ->
NED world, field north and `inclination` down), independently of the code under test.
The float64 reference is design.heading.heading_float64, itself checked against the known
rotations below. Real data: data/repoimu_tstick_roll.csv (RepoIMU TStick,
Szczesna et al. 2016, via the `ahrs` package, MIT; see that directory's README.md).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from tests.helpers import ctools
from compassgen.verify.atan2 import run_slice
from compassgen.verify.attitudes import random_attitudes, synthetic_readings
from compassgen.pipeline import repoimu_check, variant_library
from compassgen.verify.repoimu import DATA_FILE
from compassgen.design import heading as hd
from compassgen.design.fixedpoint import LSB_DEG

FS = 32767.0


def readings(yaw, pitch, roll, inclination=60.0, field=0.9, gravity=0.9):
    """int16 body-frame magnetometer and accelerometer (specific force, up at rest)."""
    yaw, pitch, roll = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in (yaw, pitch, roll)))
    rot = Rotation.from_euler("ZYX", np.stack([yaw, pitch, roll], axis=1), degrees=True)  # body -> world
    inc = np.radians(np.broadcast_to(np.asarray(inclination, float), yaw.shape))
    world_field = np.stack([np.cos(inc), np.zeros_like(inc), np.sin(inc)], axis=1)
    world_up = np.tile([0.0, 0.0, -1.0], (len(yaw), 1))
    mag = rot.inv().apply(world_field) * (np.broadcast_to(field, yaw.shape) * FS)[:, None]
    acc = rot.inv().apply(world_up) * (np.broadcast_to(gravity, yaw.shape) * FS)[:, None]
    return np.round(mag).astype(np.int64), np.round(acc).astype(np.int64)


def to_sensor(axes, body):
    """Invert a spec axis map: sensor readings that the map turns into `body`."""
    body = np.asarray(body)
    sensor = np.zeros_like(body)
    for i, a in enumerate(axes):
        sign = 1 if a[0] == "+" else -1
        sensor[:, "xyz".index(a[1])] = sign * body[:, i]
    return sensor


def deg(v):
    return np.asarray(v, float) * LSB_DEG


def wrap(a):
    return (np.asarray(a, float) + 180.0) % 360.0 - 180.0


def tilt_of(pitch, roll):
    return np.degrees(np.arccos(np.cos(np.radians(pitch)) * np.cos(np.radians(roll))))


# --- convention: rotation tests ---------------------------------------------------------------

YAWS = np.arange(0.0, 360.0, 15.0)
PITCHES = [-80.0, -60.0, -30.0, 0.0, 30.0, 60.0, 80.0]
ROLLS = [-180.0, -135.0, -90.0, -45.0, 0.0, 30.0, 90.0, 150.0]
# The synthetic readings are rounded to int16 (|v| ~ 29490): 0.5 count per component turns
# the horizontal field by up to ~2e-5 rad / cos(inclination) and the tilt estimate by ~2e-5
# rad, amplified by tan(pitch) <= 5.7 at 80 deg: well under 0.05 deg. A wrong convention
# (sign, axis, mirror) is off by degrees to 180 deg.
CONVENTION_TOL_DEG = 0.05


@pytest.mark.parametrize("roll", ROLLS)
@pytest.mark.parametrize("pitch", PITCHES)
def test_heading_is_the_known_yaw(library, pitch, roll):
    yaw = YAWS
    mag, acc = readings(yaw, pitch, roll)
    out = library.heading.process(mag, acc)
    assert np.all(out["status"] == 0)
    assert np.max(np.abs(wrap(deg(out["magnetic"]) - yaw))) <= CONVENTION_TOL_DEG


@pytest.mark.parametrize("roll", ROLLS)
@pytest.mark.parametrize("pitch", PITCHES)
def test_pitch_and_roll_are_thesis_2_5(library, pitch, roll):
    mag, acc = readings(YAWS, pitch, roll)
    out = library.heading.process(mag, acc)
    p, r = math.radians(pitch), math.radians(roll)
    # (2-5) on the down vector d = (-sin p, sin r cos p, cos r cos p): pitch is exact for any
    # roll; roll is atan(d_y / sqrt(d_x^2 + d_z^2)), which equals the roll only for |roll| <= 90
    # at pitch 0 (the (2-5) limitation the heading avoids).
    expected_pitch = pitch
    expected_roll = math.degrees(math.atan2(math.sin(r) * math.cos(p),
                                            math.hypot(math.sin(p), math.cos(r) * math.cos(p))))
    assert np.max(np.abs(deg(out["pitch"]) - expected_pitch)) <= CONVENTION_TOL_DEG
    assert np.max(np.abs(deg(out["roll"]) - expected_roll)) <= CONVENTION_TOL_DEG
    if pitch == 0.0 and abs(roll) <= 90.0:
        assert np.max(np.abs(deg(out["roll"]) - roll)) <= CONVENTION_TOL_DEG


def test_named_directions(library):
    """Level, field north: x north -> 0; turning right (clockwise) -> east = 16384."""
    acc = [0, 0, -16000]                 # level at rest: specific force up = -z
    assert library.heading([20000, 0, 15000], acc)["magnetic"] == 0        # x points north
    assert library.heading([0, -20000, 15000], acc)["magnetic"] == 16384   # north on the left: east
    assert library.heading([-20000, 0, 15000], acc)["magnetic"] == 32768   # south
    assert library.heading([0, 20000, 15000], acc)["magnetic"] == 49152    # west
    # upside down (roll 180: y and z flip), x still north
    assert library.heading([20000, 0, -15000], [0, 0, 16000])["magnetic"] == 0


def test_float_reference_is_the_known_yaw(designs):
    """The float64 reference itself, on the same grid (it is the yardstick of the bound)."""
    y, p, r = np.meshgrid(YAWS, PITCHES, ROLLS, indexing="ij")
    mag, acc = readings(y.ravel(), p.ravel(), r.ravel())
    f = hd.heading_float64(designs.heading, mag, acc)
    assert np.all(f["defined"])
    assert np.max(np.abs(wrap(f["magnetic"] - y.ravel()))) <= CONVENTION_TOL_DEG


def test_sweep_generator_matches_scipy_rotation():
    rng = np.random.default_rng(5)
    yaw, pitch, roll = random_attitudes(rng, 500)
    inc = rng.uniform(0, 80, len(yaw))
    f, g = rng.uniform(0.05, 1, len(yaw)), rng.uniform(0.05, 1, len(yaw))
    a = synthetic_readings(yaw, pitch, roll, inc, f, g)
    b = readings(yaw, pitch, roll, inc, f, g)
    assert np.max(np.abs(a[0] - b[0])) <= 1 and np.max(np.abs(a[1] - b[1])) <= 1


# --- the spec's axis map -------------------------------------------------------------------------

MAG_AXES = ["-y", "+z", "-x"]
ACC_AXES = ["+z", "-x", "-y"]


@pytest.fixture(scope="module")
def remapped():
    designs, lib, _ = variant_library("remap", heading={"mag_axes": MAG_AXES, "accel_axes": ACC_AXES},
                                            declination={"degrees": 0.0})
    return designs, lib


def test_remapped_sensors_give_the_known_yaw(remapped):
    designs, lib = remapped
    assert designs.heading.mag_map.axes == tuple(MAG_AXES)
    y, p, r = np.meshgrid(YAWS, PITCHES, ROLLS, indexing="ij")
    mag, acc = readings(y.ravel(), p.ravel(), r.ravel())
    out = lib.heading.process(to_sensor(MAG_AXES, mag), to_sensor(ACC_AXES, acc))
    assert np.all(out["status"] == 0)
    assert np.max(np.abs(wrap(deg(out["magnetic"]) - y.ravel()))) <= CONVENTION_TOL_DEG
    assert np.max(np.abs(deg(out["pitch"]) - p.ravel())) <= CONVENTION_TOL_DEG


def test_remap_is_exact(library, remapped):
    """Mapping is a permutation with signs: bit-identical to the identity library on body vectors."""
    _, lib = remapped
    rng = np.random.default_rng(8)
    mag = rng.integers(-32767, 32768, (2000, 3))
    acc = rng.integers(-32767, 32768, (2000, 3))
    a = library.heading.process(mag, acc)
    b = lib.heading.process(to_sensor(MAG_AXES, mag), to_sensor(ACC_AXES, acc))
    for key in ("magnetic", "pitch", "roll", "status"):
        assert np.array_equal(a[key], b[key])


def test_mirrored_map_mirrors_the_heading(remapped):
    """A wrong-handed map (one axis sign flipped) mirrors heading: the map is not ignored."""
    designs, lib = remapped
    mag, acc = readings(YAWS[1:6], 0.0, 0.0)
    bad_mag = to_sensor(MAG_AXES, mag * np.array([1, -1, 1]))
    bad_acc = to_sensor(ACC_AXES, acc * np.array([1, -1, 1]))
    out = lib.heading.process(bad_mag, bad_acc)
    assert np.max(np.abs(wrap(deg(out["magnetic"]) + YAWS[1:6]))) <= CONVENTION_TOL_DEG


# --- the error bound: Hypothesis and dense random attitudes -----------------------------------------

ANGLES = st.floats(-180.0, 180.0, allow_nan=False)
FRACTION = st.floats(0.05, 1.0)


@given(yaw=st.floats(0.0, 360.0), pitch=st.floats(-89.5, 89.5), roll=ANGLES, inclination=st.floats(0.0, 85.0),
       field=FRACTION, gravity=FRACTION)
def test_attitudes_within_bound(designs, library, yaw, pitch, roll, inclination, field, gravity):
    mag, acc = readings(yaw, pitch, roll, inclination, field, gravity)
    out = library.heading.process(mag, acc)
    f = hd.heading_float64(designs.heading, mag, acc)
    d = designs.heading
    assert out["status"][0] == 0 and f["defined"][0]
    assert abs(wrap(deg(out["magnetic"]) - f["magnetic"]))[0] <= d.bound_deg_at_pitch(f["pitch"])[0]
    assert abs(wrap(deg(out["true_heading"]) - f["true_heading"]))[0] <= d.true_bound_deg_at_pitch(f["pitch"])[0]
    assert abs(deg(out["pitch"]) - f["pitch"])[0] <= d.tilt_bound_deg
    assert abs(deg(out["roll"]) - f["roll"])[0] <= d.tilt_bound_deg


def assert_defined_where_proven(design, ok, f) -> bool:
    """OK only where the float64 heading is defined; defined but not OK (the int32 path's
    reduced pair truncated to (0, 0)) only where its proof gives no bound (pitch near +-90)."""
    assert not np.any(ok & ~f["defined"])
    lost = f["defined"] & ~ok
    assert np.all(np.isinf(design.bound_lsb_at_pitch(f["pitch"][lost])))
    return True


INT16 = st.one_of(st.integers(-32768, 32767), st.sampled_from([-32768, -32767, -1, 0, 1, 32767]))
VEC = st.tuples(INT16, INT16, INT16)


@given(st.lists(st.tuples(VEC, VEC), min_size=1, max_size=50))
def test_any_int16_input_equals_model_and_is_within_bound(designs, library, pairs):
    mag = np.array([p[0] for p in pairs])
    acc = np.array([p[1] for p in pairs])
    out = library.heading.process(mag, acc)
    model = hd.heading_oracle(designs.heading, mag, acc)
    for key in out:
        assert np.array_equal(out[key], model[key]), key
    f = hd.heading_float64(designs.heading, mag, acc)
    ok = out["status"] == 0
    assert_defined_where_proven(designs.heading, ok, f)
    bound = designs.heading.bound_deg_at_pitch(f["pitch"])
    assert np.all(np.abs(wrap(deg(out["magnetic"]) - f["magnetic"]))[ok] <= bound[ok])
    has_g = out["status"] != 1
    assert np.all(np.abs(deg(out["pitch"]) - f["pitch"])[has_g] <= designs.heading.tilt_bound_deg)


@given(VEC, VEC, st.integers(0, 14), st.integers(0, 14))
def test_only_directions_matter(library, m, a, km, ka):
    """Scaling a vector by a power of two (exactly, as a sensor range change) changes nothing."""
    m, a = np.array(m), np.array(a)
    assume(np.all(np.abs(m) << km <= 32767) and np.all(np.abs(a) << ka <= 32767))
    assert library.heading(m, a) == library.heading(m * (1 << km), a * (1 << ka))


@pytest.mark.parametrize("max_tilt, target", [(60.0, 0.05), (85.0, 0.2)])
def test_issue_targets_by_tilt(designs, library, max_tilt, target):
    """Dense seeded random attitudes with tilt up to 60 / 85 deg (half of them in the last
    5 deg), inclinations 0..80 deg, field and gravity 5..100 % of full scale."""
    d = designs.heading
    entry = {t: (g, b) for t, g, b in d.targets}
    bound = entry[max_tilt][1]
    assert entry[max_tilt][0] == target and bound <= target
    assert bound == pytest.approx(float(d.bound_deg_at_pitch(max_tilt)), rel=1e-12)
    rng = np.random.default_rng(int(max_tilt))
    n = 60000
    yaw = rng.uniform(0, 360, n)
    tilt = np.where(np.arange(n) % 2 == 0, rng.uniform(0, max_tilt, n), rng.uniform(max_tilt - 5, max_tilt, n))
    # tilt and its direction: pitch/roll with cos(p) cos(r) = cos(tilt)
    azimuth = rng.uniform(0, 2 * np.pi, n)
    axis = np.stack([np.cos(azimuth), np.sin(azimuth), np.zeros(n)], axis=1)
    tilt_rot = Rotation.from_rotvec(axis * np.radians(tilt)[:, None])
    rot = Rotation.from_euler("Z", yaw[:, None], degrees=True) * tilt_rot
    inc = np.radians(rng.uniform(0, 80, n))
    field = np.stack([np.cos(inc), np.zeros(n), np.sin(inc)], axis=1) * (rng.uniform(0.05, 1, n) * FS)[:, None]
    up = np.tile([0.0, 0.0, -1.0], (n, 1)) * (rng.uniform(0.05, 1, n) * FS)[:, None]
    mag = np.round(rot.inv().apply(field)).astype(np.int64)
    acc = np.round(rot.inv().apply(up)).astype(np.int64)
    out = library.heading.process(mag, acc)
    f = hd.heading_float64(d, mag, acc)
    assert np.all(out["status"] == 0)
    assert np.max(f["tilt"]) <= max_tilt + 0.1
    err = np.abs(wrap(deg(out["magnetic"]) - f["magnetic"]))
    assert err.max() <= bound <= target
    print(f"\ntilt <= {max_tilt}: max |C - float64| {err.max():.6f} deg over {n} attitudes "
          f"(bound {bound:.6f}, target {target})")


# --- statuses and edges -------------------------------------------------------------------------

def test_statuses(library):
    s = library.heading.status
    zero = [0, 0, 0]
    assert library.heading([100, 0, 0], zero) == {"magnetic": 0, "true_heading": 0, "pitch": 0, "roll": 0,
                                                   "status": s["NO_GRAVITY"]}
    r = library.heading(zero, [0, 0, -100])
    assert r["status"] == s["NO_FIELD"] and r["magnetic"] == 0 and (r["pitch"], r["roll"]) == (0, 0)
    # field exactly along gravity (magnetic pole): no horizontal component
    r = library.heading([30, -60, 90], [-100, 200, -300])
    assert r["status"] == s["FIELD_VERTICAL"] and r["magnetic"] == 0
    # nose straight up: the x axis is vertical, the (2-5) pitch is +90 deg
    r = library.heading([1000, 2000, 3000], [16000, 0, 0])
    assert r["status"] == s["AXIS_VERTICAL"] and r["magnetic"] == 0 and r["pitch"] == 16384
    # one count off vertical: defined again
    r = library.heading([1000, 2000, 3000], [16000, 0, -1])
    assert r["status"] == s["OK"]
    assert set(s.values()) == {0, 1, 2, 3, 4}


def test_near_vertical_still_within_bound(designs, library):
    mag, acc = readings(YAWS, 89.9, 0.0)
    out = library.heading.process(mag, acc)
    f = hd.heading_float64(designs.heading, mag, acc)
    assert np.all(out["status"] == 0)
    assert np.all(np.abs(wrap(deg(out["magnetic"]) - f["magnetic"])) <= designs.heading.bound_deg_at_pitch(f["pitch"]))


def test_full_scale_extremes(designs, library):
    vals = [-32768, -32767, 32767]
    grid = np.array(np.meshgrid(vals, vals, vals)).reshape(3, -1).T
    mag = np.repeat(grid, len(grid), axis=0)
    acc = np.tile(grid, (len(grid), 1))
    out = library.heading.process(mag, acc)
    model = hd.heading_oracle(designs.heading, mag, acc)
    for key in out:
        assert np.array_equal(out[key], model[key])
    f = hd.heading_float64(designs.heading, mag, acc)
    ok = out["status"] == 0
    assert_defined_where_proven(designs.heading, ok, f) and ok.sum() > 0
    bound = designs.heading.bound_deg_at_pitch(f["pitch"])
    assert np.all(np.abs(wrap(deg(out["magnetic"]) - f["magnetic"]))[ok] <= bound[ok])


def test_true_heading_adds_the_declination(designs, library):
    d = designs.heading
    assert d.declination.degrees == -1.0 and d.declination_lsb == round(-65536 / 360)
    mag, acc = readings(YAWS, 10.0, 20.0)
    out = library.heading.process(mag, acc)
    assert np.all((out["true_heading"].astype(int) - out["magnetic"].astype(int)) % 65536 == d.declination_offset)
    # 0 deg magnetic with -1 deg declination is 359 deg true
    assert library.heading([20000, 0, 15000], [0, 0, -16000])["true_heading"] == 65536 - 182


def test_set_declination_is_what_the_true_heading_adds(designs, library):
    """<prefix>_heading_set_declination with every edge of the int16 binary angle (odd,
    negative, -32768, 32767): <prefix>_heading_declination() returns it and every output
    field equals the model's with that declination."""
    mag, acc = readings(YAWS, 10.0, 20.0)
    heading = library.heading
    spec_value = heading.declination
    try:
        for value in (-32768, -32767, -183, -1, 0, 1, 181, 12345, 32767):
            heading.declination = value
            assert heading.declination == value
            out = heading.process(mag, acc)
            model = hd.heading_oracle(designs.heading, mag, acc, value)
            for field in library.heading.FIELDS:
                assert np.array_equal(out[field], model[field]), (value, field)
    finally:
        heading.declination = spec_value


def test_every_status_writes_every_field_whatever_the_output_held(designs, library):
    """One <prefix>_heading call per status into an output struct full of 0xA5 bytes: every
    field is the model's (0 where the heading is undefined), nothing is left over."""
    ffi, lib, entry = library.ffi, library.lib, library.manifest["kernels"]["heading"]
    call = getattr(lib, entry["c"]["heading"].split("(")[0].split()[-1])
    cases = {"OK": ([20000, 3000, 15000], [100, -200, -16000]),
             "NO_GRAVITY": ([20000, 0, 15000], [0, 0, 0]),
             "NO_FIELD": ([0, 0, 0], [100, -200, -16000]),
             "FIELD_VERTICAL": ([0, 0, 5000], [0, 0, -16384]),
             "AXIS_VERTICAL": ([0, 0, 1000], [-16384, 0, 0])}
    for status, (mag, acc) in cases.items():
        out = ffi.new(f"{entry['c']['result_type']} *")
        ffi.memmove(out, b"\xa5" * ffi.sizeof(out[0]), ffi.sizeof(out[0]))
        returned = call(ffi.new("int16_t[3]", mag), ffi.new("int16_t[3]", acc), out)
        model = hd.heading_oracle(designs.heading, np.array([mag]), np.array([acc]))
        assert returned == library.heading.status[status] == int(model["status"][0]), status
        for field in library.heading.FIELDS:
            assert getattr(out, field) == int(model[field][0]), (status, field)


def test_process_equals_single_calls(library):
    mag, acc = readings(YAWS, 30.0, -70.0)
    block = library.heading.process(mag, acc)
    for i in range(len(YAWS)):
        one = library.heading(mag[i], acc[i])
        assert one == {k: int(v[i]) for k, v in block.items()}
    empty = library.heading.process(np.zeros((0, 3), int), np.zeros((0, 3), int))
    assert all(len(v) == 0 for v in empty.values())


@pytest.mark.parametrize("mag, acc", [
    (np.zeros((2, 2), int), np.zeros((2, 2), int)),
    (np.zeros((2, 3), int), np.zeros((3, 3), int)),
    (np.full((1, 3), 40000), np.zeros((1, 3), int)),
    (np.zeros((1, 3)), np.zeros((1, 3))),
])
def test_binding_rejects_bad_arrays(library, mag, acc):
    with pytest.raises((ValueError, TypeError)):
        library.heading.process(mag, acc)


def test_manifest_matches_design(designs, library):
    e = library.manifest["kernels"]["heading"]
    d = designs.heading
    assert e["error_bound_deg"]["magnetic"] == pytest.approx(d.heading_bound_deg, rel=1e-8)
    assert e["error_bound_deg"]["pitch_roll"] == pytest.approx(d.tilt_bound_deg, rel=1e-8)
    assert [b["tilt_deg"] for b in e["error_bound_deg"]["by_tilt"]] == [60.0, 85.0]
    assert e["declination"]["degrees"] == -1.0 and e["declination"]["offset_lsb"] == d.declination_lsb
    assert e["convention"]["body_axes"] == "x forward, y right, z down"
    header = (ctools.INCLUDE / e["c"]["header"]).read_text()
    for phrase in ("x forward, y right, z down", "clockwise from magnetic north", "AXIS_VERTICAL",
                   f"{e['error_bound_deg']['magnetic']:.9g} deg"):
        assert phrase in header


def test_intermediate_ranges_proven(designs):
    r = designs.heading.ranges
    assert r["product"]["max_abs"] <= r["product"]["limit"]
    assert r["gravity_squared"]["max"] <= r["gravity_squared"]["limit"]
    assert r["east"]["max_abs"] < 2**48 and r["north"]["max_abs"] < 2**48


# --- real data: RepoIMU TStick, full roll -------------------------------------------------------

@pytest.fixture(scope="module")
def repoimu(tmp_path_factory):
    return repoimu_check(ctools.require_data(DATA_FILE), write_csv=tmp_path_factory.mktemp("repoimu") / "samples.csv")


def test_repoimu_every_sample_within_bound(repoimu):
    r = repoimu
    assert r["samples"] == 8993 and r["status_ok"] == r["samples"] and r["clipped_values"] == 0
    # the recording covers the full roll: tilt close to 180 deg (upside down)
    assert r["tilt_range_deg"][1] > 170.0
    fv = r["fixed_vs_float"]
    assert fv["samples_over_bound"] == 0 and fv["max_abs_deg"] <= fv["bound_deg"]
    assert np.all(np.abs(r["arrays"]["diff"]) <= fv["bound_deg"])


def test_repoimu_heading_against_vicon(repoimu):
    v = repoimu["vs_vicon"]
    # Raw, uncalibrated sensors through the whole roll: the thesis's accuracy class (+-3 deg)
    # as RMS; fixed point adds nothing visible to the float64 figure.
    assert v["rms_deg"] <= 3.0
    assert abs(v["rms_deg"] - v["float64_rms_deg"]) <= 0.01
    print(f"\nRepoIMU: |fixed - float64| max {repoimu['fixed_vs_float']['max_abs_deg']:.6f} deg; "
          f"vs Vicon after {v['frame_offset_deg']:.2f} deg offset: rms {v['rms_deg']:.3f}, "
          f"max {v['max_abs_deg']:.3f}, p95 {v['p95_abs_deg']:.3f} deg")


def test_plots_are_written(tmp_path, repoimu, designs, library):
    from compassgen.report import heading_plots

    paths = [heading_plots.plot_atan2_error(tmp_path, library, sweep_result=run_slice(1 << 16, use_cmsis=True)),
             heading_plots.plot_heading_error_vs_tilt(tmp_path, library, designs.heading, samples=20000),
             heading_plots.plot_repoimu_heading(tmp_path, result=repoimu)]
    for p in paths:
        assert p.is_file() and p.stat().st_size > 20000 and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
