"""From sensor axes to the body frame: lc_frame.c (which calibration struct may be used for
what, the mounting alignment in each sensor's axes) against its bit-exact models
(design/frame.py), and the compass step with an accelerometer calibration and a mounting
alignment installed: equal to the composed oracles, and the alignment is what the frame
story says (body = R (axis map) sensor), on the thesis's identity maps and on remapped
sensors."""
from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.helpers.frontend_sim import attitude, body_vectors, heading_error_deg, to_int16
from compassgen.bindings.api import cal_params_struct
from compassgen.codegen.generate import write_library
from compassgen.design.calibration.alignment import alignment_from_angles, quantize_alignment, rotation_angle_deg
from compassgen.design.calibration.kernel import METHOD_CODES, STATUS, CalParams, identity_params
from compassgen.design.frame import (KINDS, alignment_sensor_model, frame_check_model, is_identity_model)
from compassgen.design.spec import parse_spec, spec_to_dict
from compassgen.design.spec_templates import THESIS
from compassgen.kernels import compass_oracle
from compassgen.pipeline import design_library, emit_library, load_library

INT16 = st.integers(-32768, 32767)
MAG_AXES, ACC_AXES = ["-y", "+z", "-x"], ["+z", "-x", "-y"]


class Frame:
    def __init__(self, library):
        self.ffi, self.lib = library.ffi, library.lib

    def struct(self, p: CalParams, checksum=None):
        return cal_params_struct(self.ffi, p, checksum=checksum)

    def check(self, p: CalParams, kind: int, checksum=None) -> int:
        return int(self.lib.lc_frame_check(self.struct(p, checksum), kind))

    def sensor(self, p: CalParams, sensor: int) -> CalParams:
        out = self.ffi.new("lc_cal_params_t *")
        self.lib.lc_frame_alignment_sensor(self.struct(p), sensor, out)
        q = CalParams(shift=out.shift, method=out.method, offset=tuple(out.offset), matrix=tuple(out.matrix),
                      version=out.version, reserved=out.reserved)
        assert out.checksum == q.checksum                     # sealed
        return q

    def is_identity(self, p: CalParams) -> int:
        return int(self.lib.lc_frame_is_identity(self.struct(p)))


@pytest.fixture(scope="module")
def frame(library):
    return Frame(library)


def rotation_params(draw_angles) -> CalParams:
    return quantize_alignment(alignment_from_angles(*draw_angles))


ANGLES = st.tuples(st.floats(-12, 12), st.floats(-12, 12), st.floats(-12, 12))
ANY_PARAMS = st.builds(
    lambda version, shift, method, offset, matrix, reserved: CalParams(
        shift=shift, method=method, offset=tuple(offset), matrix=tuple(matrix), version=version, reserved=reserved),
    st.sampled_from([1, 1, 1, 2]), st.integers(0, 17), st.integers(0, 9),
    st.lists(st.sampled_from([0, 0, 0, 256, -2**23, 2**23 + 1]), min_size=3, max_size=3),
    st.lists(INT16, min_size=9, max_size=9), st.sampled_from([0, 0, 0, 1]))


def accel_params(gains, cross, shift=6) -> CalParams:
    m = np.diag(gains) * (1 << (15 - shift))
    for (i, j), c in zip([(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)], cross):
        m[i, j] = c * m[i, i]
    return CalParams(shift=shift, method=METHOD_CODES["accel_six_position"], offset=(256, -512, 1024),
                     matrix=tuple(int(v) for v in np.floor(m.ravel() + 0.5)))


@given(ANY_PARAMS, st.integers(0, 4), st.booleans())
def test_check_equals_the_model_for_any_struct(frame, designs, p, kind, sealed):
    checksum = None if sealed else p.checksum ^ 1
    assert frame.check(p, kind, checksum) == STATUS[frame_check_model(designs["frame"], p, kind, checksum)]


@given(ANGLES)
def test_a_rotation_passes_as_an_alignment_only(frame, designs, angles):
    p = rotation_params(angles)
    want = "OK" if rotation_angle_deg(alignment_from_angles(*angles)) <= designs["frame"].accel.max_alignment_deg \
        else "ERR_RANGE"
    got = frame.check(p, KINDS["ALIGNMENT"])
    assert got == STATUS[frame_check_model(designs["frame"], p, "ALIGNMENT")]
    if abs(rotation_angle_deg(alignment_from_angles(*angles)) - designs["frame"].accel.max_alignment_deg) > 0.05:
        assert got == STATUS[want]
    assert frame.check(p, KINDS["ACCEL"]) == STATUS["ERR_PARAMS"]
    assert frame.check(p, KINDS["MAG"]) == STATUS["ERR_PARAMS"]


@given(st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3), st.lists(st.floats(-0.08, 0.08), min_size=6,
                                                                         max_size=6))
def test_accelerometer_limits(frame, designs, gain_errors, cross):
    d = designs["frame"]
    p = accel_params([d.nominal_gain * (1 + e) for e in gain_errors], cross)
    got = frame.check(p, KINDS["ACCEL"])
    assert got == STATUS[frame_check_model(d, p, "ACCEL")]
    inside = max(map(abs, gain_errors)) < d.accel.max_gain_error - 1e-3 and max(map(abs, cross)) < d.accel.max_cross_axis - 1e-3
    outside = max(map(abs, gain_errors)) > d.accel.max_gain_error + 1e-3 or max(map(abs, cross)) > d.accel.max_cross_axis + 1e-3
    if inside:
        assert got == STATUS["OK"]
    if outside:
        assert got == STATUS["ERR_RANGE"]
    assert frame.check(p, KINDS["MAG"]) == STATUS["ERR_PARAMS"]
    assert frame.check(p, KINDS["ALIGNMENT"]) == STATUS["ERR_PARAMS"]


def test_kinds_and_identity(frame):
    ident = identity_params()
    for kind in KINDS.values():
        assert frame.check(ident, kind) == STATUS["OK"]
    assert frame.check(ident, 3) == STATUS["ERR_PARAMS"] and frame.check(ident, 255) == STATUS["ERR_PARAMS"]
    ellipse = CalParams(shift=3, method=2, offset=(-47518, -2598, 0), matrix=(26416, 420, 0, 420, 25202, 0, 0, 0, 25798))
    assert frame.check(ellipse, KINDS["MAG"]) == STATUS["OK"]
    assert frame.check(ellipse, KINDS["ACCEL"]) == STATUS["ERR_PARAMS"]
    assert frame.check(ellipse, KINDS["ALIGNMENT"]) == STATUS["ERR_PARAMS"]
    # an alignment must be Q14 with no offset
    r = rotation_params((0.3, 3.0, 0.0))
    assert frame.check(CalParams(shift=2, method=7, offset=(0, 0, 0), matrix=tuple(v // 2 for v in r.matrix)),
                       KINDS["ALIGNMENT"]) == STATUS["ERR_PARAMS"]
    assert frame.check(CalParams(shift=1, method=7, offset=(1, 0, 0), matrix=r.matrix),
                       KINDS["ALIGNMENT"]) == STATUS["ERR_PARAMS"]
    # a mirror (det < 0) and a scaled rotation are no rotations
    mirror = list(r.matrix)
    mirror[0:3] = [-v for v in mirror[0:3]]
    assert frame.check(CalParams(shift=1, method=7, offset=(0, 0, 0), matrix=tuple(mirror)),
                       KINDS["ALIGNMENT"]) == STATUS["ERR_RANGE"]
    scaled = tuple(int(v * 1.01) for v in r.matrix)
    assert frame.check(CalParams(shift=1, method=7, offset=(0, 0, 0), matrix=scaled),
                       KINDS["ALIGNMENT"]) == STATUS["ERR_RANGE"]


@given(ANY_PARAMS, st.integers(0, 255))
def test_alignment_in_sensor_axes_equals_the_model(frame, designs, p, sensor):
    name = "MAG" if sensor == KINDS["MAG"] else "ACCEL"
    assert frame.sensor(p, sensor) == alignment_sensor_model(designs["frame"], p, name)


@given(st.integers(1, 15), st.lists(st.sampled_from([0, 0, 0, 1, -1]), min_size=9, max_size=9),
       st.lists(st.sampled_from([0, 0, 1]), min_size=3, max_size=3))
def test_is_identity_equals_the_model_and_means_it(frame, shift, perturb, offset):
    one = 1 << (15 - shift)
    matrix = tuple((one if k in (0, 4, 8) else 0) + d for k, d in enumerate(perturb))
    p = CalParams(shift=shift, method=0, offset=tuple(offset), matrix=tuple(max(-32768, min(32767, v)) for v in matrix))
    assert frame.is_identity(p) == int(is_identity_model(p))
    if is_identity_model(p):
        from compassgen.design.calibration.kernel import correct_model
        raw = np.array([[32767, -32768, 1], [-1, 0, 12345]])
        assert np.array_equal(correct_model(p, raw), raw)


# --- the compass step with the front end ---------------------------------------------------

def remapped_library(tmp_path_factory):
    """The thesis spec with remapped sensors, a set/reset that keeps the last pair alone
    (k = 0) and other accelerometer limits: the other branches of the generated C."""
    data = copy.deepcopy(THESIS.values)
    data["heading"].update(mag_axes=MAG_AXES, accel_axes=ACC_AXES)
    data["setreset"] = {"pulse_interval": 1, "estimate_shift": 0}
    data["accelerometer"] = {"counts_per_g": 4096.0, "max_gain_error": 0.3, "max_alignment_deg": 20.0}
    spec = parse_spec(data, source="<remapped>")
    designs = design_library(spec)
    out = tmp_path_factory.mktemp("remapped") / "libcompass"
    write_library(emit_library(designs, spec_to_dict(spec), "remapped"), out)
    return designs, load_library(out, build_dir=out.parent / "cffi"), out


@pytest.fixture(scope="module")
def remapped(tmp_path_factory):
    return remapped_library(tmp_path_factory)


def to_sensor(axes, body):
    """Sensor readings that the axis map turns into `body`."""
    body = np.asarray(body, float)
    sensor = np.zeros_like(body)
    for i, a in enumerate(axes):
        sensor[:, "xyz".index(a[1])] = (1 if a[0] == "+" else -1) * body[:, i]
    return sensor


def mounted_readings(mount, mag_axes, acc_axes, n=200, seed=5, max_tilt=50.0, inclination=60.0):
    """Readings of a device whose sensor board is turned by `mount` (sensor -> body) and
    whose sensors' axes are mapped by the axis maps; returns (mag, acc, true heading)."""
    rng = np.random.default_rng(seed)
    yaw = rng.uniform(0, 360, n)
    pitch, roll = rng.uniform(-max_tilt, max_tilt, n), rng.uniform(-max_tilt, max_tilt, n)
    b_mag, b_acc = body_vectors(attitude(yaw, pitch, roll), inclination, 9000.0, 8192.0)
    mapped_mag, mapped_acc = b_mag @ mount, b_acc @ mount             # = mount^T b
    return (to_int16(to_sensor(mag_axes, mapped_mag)), to_int16(to_sensor(acc_axes, mapped_acc)), yaw)


def held(v, repeat):
    return np.repeat(v, repeat, axis=0)


@pytest.mark.parametrize("which", [pytest.param("thesis", marks=pytest.mark.kernel("compass")), "remapped"])
def test_alignment_turns_the_sensors_into_the_body_frame(which, designs, library, remapped):
    """A board mounted 3 deg off (pitch +3, roll +0.3, the thesis's level zero offsets):
    without the alignment the heading is off by about tan(inclination) x tilt error;
    with it installed, within the int16 rounding of the readings. The median-average
    filters settle on each held attitude."""
    des, lib = (designs, library) if which == "thesis" else remapped[:2]
    maps = (des.heading.mag_map.axes, des.heading.accel_map.axes)
    R = alignment_from_angles(0.3, 3.0)
    mag, acc, yaw = mounted_readings(R, *maps)
    window = des.compass.mag_filters and des[des.compass.mag_filters[-1]].window or 1
    compass = lib["compass"]
    errors = {}
    for installed in (False, True):
        compass.reset()
        if installed:
            assert compass.set_alignment(quantize_alignment(R)) == 0
        out = compass.process(held(mag, window), held(acc, window))
        errors[installed] = heading_error_deg(out["magnetic"][window - 1::window], yaw)
    assert np.abs(errors[True]).max() < 0.05
    assert np.abs(errors[False]).max() > 1.0
    # and the step equals the composed oracles
    compass.reset()
    compass.set_alignment(quantize_alignment(R))
    got = compass.process(mag, acc)
    want = compass_oracle(des, mag, acc, identity_params(), None, quantize_alignment(R))
    for key in ("mag_corrected", "accel_corrected", "magnetic", "pitch", "roll", "status"):
        assert np.array_equal(np.asarray(got[key], np.int64), np.asarray(want[key], np.int64)), key


@given(st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3), st.lists(st.floats(-0.03, 0.03), min_size=6, max_size=6),
       ANGLES, st.integers(0, 2**32 - 1))
@pytest.mark.kernel("compass")
def test_step_with_front_end_equals_composed_oracles(designs, library, gain_errors, cross, angles, seed):
    rng = np.random.default_rng(seed)
    mag = rng.integers(-20000, 20000, (30, 3))
    acc = rng.integers(-300, 300, (30, 3))
    d = designs["frame"]
    accel = accel_params([d.nominal_gain * (1 + e) for e in gain_errors], cross)
    alignment = rotation_params(angles)
    compass = library["compass"]
    compass.reset()
    accepted_accel = compass.set_accel_cal(accel) == 0
    accepted_alignment = compass.set_alignment(alignment) == 0
    assert accepted_accel == (frame_check_model(d, accel, "ACCEL") == "OK")
    assert accepted_alignment == (frame_check_model(d, alignment, "ALIGNMENT") == "OK")
    got = compass.process(mag, acc)
    want = compass_oracle(designs, mag, acc, identity_params(), accel if accepted_accel else None,
                          alignment if accepted_alignment else None)
    for key in ("mag_filtered", "accel_filtered", "mag_corrected", "accel_corrected", "magnetic", "pitch", "roll",
                "status"):
        assert np.array_equal(np.asarray(got[key], np.int64), np.asarray(want[key], np.int64)), key


@pytest.mark.kernel("compass")
def test_a_refused_struct_keeps_the_installed_one(designs, library):
    compass = library["compass"]
    compass.reset()
    d = designs["frame"]
    good = accel_params([d.nominal_gain] * 3, [0.0] * 6)
    assert compass.set_accel_cal(good) == 0
    assert compass.set_accel_cal(good, checksum=good.checksum ^ 1) == STATUS["ERR_CHECKSUM"]
    bad_gain = accel_params([d.nominal_gain * 1.5] * 3, [0.0] * 6)
    assert compass.set_accel_cal(bad_gain) == STATUS["ERR_RANGE"]
    mag_struct = CalParams(shift=3, method=2, offset=(0, 0, 0), matrix=(8192, 0, 0, 0, 8192, 0, 0, 0, 8192))
    assert compass.set_accel_cal(mag_struct) == STATUS["ERR_PARAMS"]
    assert compass.set_alignment(good) == STATUS["ERR_PARAMS"]
    acc = np.tile([3, -2, -256], (20, 1))
    mag = np.tile([4000, 100, 3000], (20, 1))
    got = compass.process(mag, acc)
    want = compass_oracle(designs, mag, acc, identity_params(), good, None)
    assert np.array_equal(got["accel_corrected"], want["accel_corrected"])
    # z: (raw - offset) x gain = (-256 - 1024 / 256) x 32
    assert abs(int(got["accel_corrected"][-1][2]) - (-256 - good.offset[2] / 256) * 32) <= 1


@pytest.mark.kernel("compass")
def test_corrupted_front_end_state_is_defined(library):
    """Any bytes in the installed structs and flags: the step still gives a documented
    status (defined behaviour; the sanitizer suite runs this too). With the block chain the
    stored output is corrupted too: the steps before the first evaluation repeat it as it
    is (a copy, defined), every evaluated one is the kernels' again."""
    compass = library["compass"]
    compass.reset()
    rng = np.random.default_rng(3)
    state = compass.state
    buf = compass._ffi.buffer(state)
    buf[:] = rng.integers(0, 256, len(buf), dtype=np.uint8).tobytes()
    out = compass.process(rng.integers(-32768, 32767, (40, 3)), rng.integers(-32768, 32767, (40, 3)))
    status = np.asarray(out["status"])
    first = int(np.argmax(status <= 4))
    assert first < compass.period                               # evaluated again within one block
    assert np.all(status[:first] == status[0])                  # before it: the stored output, repeated
    assert np.all(status[first:] <= 4)


@pytest.mark.kernel("compass")
def test_sizes_and_manifest(library):
    ffi = library.ffi
    m = library.manifest["kernels"]
    assert m["compass"]["frames"] == ["sensor axes", "per-sensor calibration", "axis map and mounting rotation",
                                      "body frame", "heading"]
    # four int16 vectors, then the heading (the disturbance measurements and the status word follow)
    assert ffi.offsetof("lc_compass_output_t", "accel_corrected") == 2 * 9
    assert ffi.offsetof("lc_compass_output_t", "heading") == 2 * 12
    assert m["frame"]["kinds"]["ACCEL"]["methods"] == ["identity", "accel_six_position", "accel_tumble"]
    assert math.isclose(m["frame"]["accelerometer_limits"]["nominal_gain"], 8192 / 256)


def test_variant_front_end_is_strict_and_misra_clean(remapped, tmp_path):
    """The remapped variant's frame, set/reset (k = 0) and compass C: warning-free, MISRA-clean."""
    import subprocess

    from tests.helpers import ctools

    _, _, out = remapped
    cc = ctools.require_tool("gcc")
    for name in ("frame", "setreset", "compass"):
        source = out / "src" / f"lc_{name}.c"
        proc = subprocess.run([cc, "-std=c99", *ctools.WARN_FLAGS, "-O2", f"-I{out / 'include'}", "-c", str(source),
                               "-o", "/dev/null"], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
    cppcheck = ctools.require_tool("cppcheck")
    addon = ctools.write_misra_addon(tmp_path / "misra")
    stub = ctools.write_header_stub(tmp_path / "stub", sorted((out / "include").glob("*.h")))
    run = ctools.run_cppcheck(cppcheck, addon, out / "include", [out / "src", stub], cwd=tmp_path)
    assert not run.findings and not run.other and run.returncode == 0, run.report()


@given(st.lists(st.tuples(st.lists(INT16, min_size=3, max_size=3), st.lists(INT16, min_size=3, max_size=3),
                          st.lists(INT16, min_size=3, max_size=3)), min_size=1, max_size=12))
def test_variant_setreset_keeps_the_last_pair(remapped, steps):
    from compassgen.design.setreset import setreset_oracle

    designs, lib, _ = remapped
    events = [e for s, r, x in steps for e in (("pair", s, r), ("sample", x, 1), ("offset",))]
    sr = lib["setreset"]
    sr.reset()
    got = []
    for event in events:
        got.append(sr.update(event[1], event[2]) if event[0] == "pair" else
                   sr.correct(event[1], event[2])[0] if event[0] == "sample" else sr.offset())
    want = setreset_oracle(designs["setreset"], events)
    assert all(np.array_equal(g, w) for g, w in zip(got, want))
    # k = 0: the estimate is the last pair's offset exactly (in Q14)
    s, r, _ = steps[-1]
    assert list(sr.state.offset) == [(a + b) * 8192 for a, b in zip(s, r)]


def test_one_frame_story_in_every_header_and_doc(library):
    """docs/frames.md's sentence, word for word, in every header that takes vectors and in
    the firmware guide (the issue: lc_compass.h said "sensor axes", firmware.md "body frame")."""
    import re

    from tests.helpers import ctools

    story = "sensor axes -> per-sensor calibration -> axis map and mounting rotation -> body frame -> heading"

    def flat(text: str) -> str:
        return re.sub(r"\s+", " ", re.sub(r"^\s*\*", " ", text, flags=re.M)).replace("→", "->")

    for name in ("compass", "frame", "cal", "heading", "setreset"):
        assert story in flat((ctools.INCLUDE / f"lc_{name}.h").read_text()), name
    for doc in ("frames.md", "firmware.md"):
        assert story in flat((ctools.REPO / "docs" / doc).read_text()), doc
    assert "in the body frame: x forward" not in flat((ctools.REPO / "docs" / "firmware.md").read_text())
