"""The compass step's status word tells the truth: every bit has a test that sets it and
one that clears it, the word equals the bit-exact model of the whole step
(compassgen.kernels.compass_oracle) on any input, and the step never returns OK for a
heading it could not stand behind.

Readings are built here with plain trigonometry: a device at heading `yaw` (clockwise from
north), pitched and rolled, in a field `inclination` below the horizontal."""
from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.helpers import ctools
from compassgen.design.calibration.kernel import identity_params
from compassgen.design.compass import evaluated_steps
from compassgen.kernels import compass_oracle

# the compass kernel's behavioural tests (its mutation subset, docs/mutation.md)
pytestmark = pytest.mark.kernel("compass")

FIELDS = ("mag_filtered", "accel_filtered", "mag_corrected", "magnetic", "true_heading", "pitch", "roll", "status")


def device(n, yaw_deg=30.0, pitch_deg=0.0, roll_deg=0.0, inclination_deg=60.0, field=8192.0, gravity=8192.0):
    """n identical body-frame samples (magnetometer, specific force)."""
    from scipy.spatial.transform import Rotation

    body_from_world = Rotation.from_euler("ZYX", [yaw_deg, pitch_deg, roll_deg], degrees=True).inv()
    inc = math.radians(inclination_deg)
    mag = body_from_world.apply([field * math.cos(inc), 0.0, field * math.sin(inc)])
    acc = body_from_world.apply([0.0, 0.0, -gravity])
    return (np.tile(np.round(mag), (n, 1)).astype(np.int16), np.tile(np.round(acc), (n, 1)).astype(np.int16))


@pytest.fixture()
def compass(library):
    c = library.compass
    c.reset()
    return c


def bit(compass, name):
    return compass.status_bits[name]


def has(out, compass, name):
    return (np.asarray(out["step_status"]) & bit(compass, name)) != 0


# --- the word is the model's ---------------------------------------------------------------

int16 = st.integers(-32768, 32767)


@given(st.lists(st.tuples(int16, int16, int16, int16, int16, int16), min_size=1, max_size=60), st.booleans(),
       st.integers(0, 2**32 - 1))
def test_c_equals_the_whole_step_model(library, designs, rows, sealed, checksum):
    data = np.array(rows)
    mag, acc = data[:, :3], data[:, 3:]
    params = dataclasses.replace(identity_params(), offset=(100 * 256, -50 * 256, 0))
    c = library.compass
    c.reset()
    got = c.process(mag, acc, params, None if sealed else checksum)
    want = compass_oracle(designs, mag, acc, params, checksum=None if sealed else checksum)
    for k in FIELDS:
        assert np.array_equal(got[k].astype(np.int64), np.asarray(want[k], dtype=np.int64)), k
    assert np.array_equal(got["step_status"].astype(np.int64), want["step_status"])


def test_c_equals_the_model_through_a_disturbance_and_a_hold(compass, designs):
    n = 3000
    yaw = np.linspace(0, 720, n)
    mag = np.concatenate([device(1, y)[0] for y in yaw])
    acc = np.concatenate([device(1, y)[1] for y in yaw])
    mag[1000:1400] = np.round(mag[1000:1400] * 1.2).astype(np.int16)
    got = compass.process(mag, acc)
    want = compass_oracle(designs, mag, acc, identity_params())
    for k in FIELDS:
        assert np.array_equal(got[k].astype(np.int64), np.asarray(want[k], dtype=np.int64)), k
    assert np.array_equal(got["step_status"].astype(np.int64), want["step_status"])
    assert np.any(has(got, compass, "HELD"))


def test_ok_only_when_every_reason_is_absent(library, designs):
    """Over a mix of good and bad inputs: OK implies settled, calibration applied, heading
    defined, tilt within the limit and no disturbance, each judged independently here."""
    rng = np.random.default_rng(3)
    segments = [device(200, rng.uniform(0, 360), 50.0 if rng.random() < 0.3 else 10.0) for _ in range(20)]
    mag = np.concatenate([m for m, _ in segments])
    acc = np.concatenate([a for _, a in segments])
    mag[2000:2500] = np.round(mag[2000:2500] * 1.3).astype(np.int16)
    mag[3000:3100] = 0
    c = library.compass
    c.reset()
    out = c.process(mag, acc)
    ok = out["step_status"] == 0
    assert ok.any()
    assert not np.any(ok[: c.settle_samples])
    assert np.all(out["status"][ok] == 0)                                     # heading defined
    assert np.all(out["disturbance_flags"][ok] & 0x01 == 0)                  # not disturbed
    d = -out["accel_filtered"][ok].astype(float)
    tilt_deg = np.degrees(np.arccos(d[:, 2] / np.linalg.norm(d, axis=1)))
    assert np.all(tilt_deg <= designs.compass.max_tilt_deg + 0.01)


# --- every bit: set, then cleared --------------------------------------------------------------

def test_not_settled_for_the_settling_length_then_clear(compass, designs):
    mag, acc = device(100)
    out = compass.process(mag, acc)
    settle = compass.settle_samples
    # the block filter's first block, the detector's minimum duration (in evaluations, one a
    # block), settled at an evaluating step
    period = designs.compass.period
    assert settle == designs.compass.settle_samples == 9 + designs.disturbance.enter_samples * period
    assert evaluated_steps(settle + 1, period)[settle]
    assert np.all(has(out, compass, "NOT_SETTLED")[:settle])
    assert not np.any(has(out, compass, "NOT_SETTLED")[settle:])
    assert np.all(out["step_status"][settle:] == 0)
    header = (ctools.INCLUDE / "lc_compass.h").read_text()
    assert re.search(rf"#define LC_COMPASS_SETTLE_SAMPLES {settle}u", header)
    compass.reset()                                                           # init starts over
    assert np.all(has(compass.process(mag[:5], acc[:5]), compass, "NOT_SETTLED"))


def test_an_invalid_calibration_is_refused_then_a_valid_one_applied(compass):
    mag, acc = device(60, yaw_deg=50.0)
    params = dataclasses.replace(identity_params(), offset=(400 * 256, 0, 0))
    bad = compass.process(mag, acc, params, checksum=params.checksum ^ 1)
    assert np.all(has(bad, compass, "CAL_INVALID"))
    assert np.array_equal(bad["mag_corrected"], bad["mag_filtered"])       # not applied
    good = compass.process(mag, acc, params)                                  # re-sealed: checked again
    # from the next evaluating step on (the steps before it repeat the last evaluated output)
    first = int(np.argmax(evaluated_steps(120, compass.period)[60:]))
    assert np.all(has(good, compass, "CAL_INVALID")[:first])
    assert not np.any(has(good, compass, "CAL_INVALID")[first:])
    assert np.all(good["mag_corrected"][first:, 0] == good["mag_filtered"][first:, 0] - 400)


def test_disturbed_by_a_magnet_then_clear(compass, designs):
    mag, acc = device(1400)
    mag[200:600] = np.round(mag[200:600] * 1.15).astype(np.int16)
    out = compass.process(mag, acc)
    disturbed = has(out, compass, "DISTURBED")
    assert not disturbed[:200].any() and disturbed[260:600].all()
    # the release time counts evaluations, one a block
    assert not disturbed[600 + designs.disturbance.release_samples * designs.compass.period + 100:].any()


def test_tilt_beyond_the_limit_then_clear(compass, designs):
    limit = designs.compass.max_tilt_deg
    for pitch, roll, expect in ((limit + 1, 0.0, True), (0.0, -(limit + 1), True), (limit - 1, 0.0, False),
                                (10.0, 10.0, False), (120.0, 0.0, True), (0.0, 180.0, True)):
        compass.reset()
        out = compass.process(*device(40, 0.0, pitch, roll))
        assert np.all(has(out, compass, "TILT")[20:] == expect), (pitch, roll)
    compass.reset()
    zero = np.zeros((30, 3), dtype=np.int16)
    assert np.all(has(compass.process(device(30)[0], zero), compass, "TILT"))     # no gravity: tilted


def test_no_heading_without_a_field_then_clear(compass, designs):
    mag, acc = device(120)
    mag[:40] = 0
    out = compass.process(mag, acc)
    no = has(out, compass, "NO_HEADING")
    assert no[:40].all() and not no[60:].any()
    assert np.all(out["status"][:40] == designs.heading.status_codes["NO_FIELD"])   # the heading says why


def test_held_during_a_disturbance_then_clear(compass, designs):
    """Turning at 30 deg/s: while the magnet is there the heading fields keep the last
    trusted heading (HELD); once released the live heading returns."""
    n = 1600
    yaw = 20.0 + 30.0 * np.arange(n) / designs.spec.sample_rate_hz
    mag = np.concatenate([device(1, y)[0] for y in yaw])
    acc = np.concatenate([device(1, y)[1] for y in yaw])
    mag[400:800] = np.round(mag[400:800] * 1.25).astype(np.int16)
    out = compass.process(mag, acc)
    held = has(out, compass, "HELD")
    assert held[450:800].all() and not held[:400].any() and not held[1000:].any()
    magnetic = out["magnetic"][held]
    assert np.all(magnetic == magnetic[0])                                  # frozen
    assert abs(((int(magnetic[0]) * 360 / 65536) - yaw[399] + 180) % 360 - 180) < 2.0
    assert np.all(has(out, compass, "DISTURBED")[held])


def test_hold_stops_after_hold_s(library, designs):
    # the hold counts evaluations, one a block: hold_s in steps
    hold = designs.disturbance.hold_samples * designs.compass.period
    assert hold == round(designs.disturbance.spec.hold_s * designs.spec.sample_rate_hz)
    mag, acc = device(300 + hold + 200)
    mag[300:] = np.round(mag[300:] * 1.25).astype(np.int16)
    c = library.compass
    c.reset()
    held = has(c.process(mag, acc), c, "HELD")
    assert held[320:300 + hold].any() and held.sum() == hold
    assert not held[300 + hold + 50:].any()


def test_reference_set_and_learned_through_the_step(compass):
    """The inclination check needs a reference (the thesis spec has no location): set, a
    steeper field is a disturbance; learned from that field, it is not."""
    mag, acc = device(400, inclination_deg=66.0)
    compass.set_reference(8192, 8192, round(60.0 * 65536 / 360))
    assert np.any(has(compass.process(mag, acc), compass, "DISTURBED"))
    compass.reset()
    compass.learn_reference(50 // compass.period)                   # 50 steps, counted in evaluations
    out = compass.process(mag, acc)
    assert not np.any(has(out, compass, "DISTURBED"))
    assert not np.any(out["disturbance_flags"][60:] & 0x10)                 # inclination now judged
