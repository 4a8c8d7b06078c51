"""End to end (issue 16, "Done when"): simulated compasses with random hard and soft iron,
random accelerometer offset and gain errors, a random mounting tilt of up to 3 deg and
set/reset bridges whose offset drifts with temperature, at inclinations from 0 to 85 deg,
calibrated as a user would (tests/helpers/frontend_sim.py has the models):

1. magnetometer: a slow tumble through every orientation (the device held still for a
   moment in each of 400: at least TUMBLE_MOMENT samples, rounded up to whole evaluation
   periods of the compass step, so that each hold ends with an evaluating step whose
   filter block lies inside the pose), the filtered field of the compass step at the end
   of each hold fitted by `mag_fit` (a parameter, MAG_FITS: the design-time ellipsoid fit, or the
   on-device 10-parameter ellipsoid fit lc_cal3d.c run through the C) into the
   magnetometer struct;
2. accelerometer: 13 s of static readings (2600 samples): 26 orientations spread evenly
   over the sphere (tumble, 100 readings each) or the six faces (433 each), fitted (design/calibration/accel.py) into the accelerometer struct;
3. alignment: 200 readings with the body level, corrected by 2., give the mounting
   rotation.

Then 40 attitudes per device with a random heading and a tilt of up to 60 deg, each held
for 1 s (200 samples at 200 Hz, whole evaluation periods); the compass's reading is the
circular mean of the step's magnetic heading over the last 180 samples of the hold (with
the block chain: the 18 evaluations of the pose's last 18 blocks, each held for its
period; the mean of repeated readings,
as the thesis reported its readings; single samples are measured and printed too). Sensor noise like the thesis's: 0.33 % of
the field a magnetometer reading (the thesis's 1.5 counts on its 460-count field) and
1 LSB of the ADXL345's 256 LSB/g. The issue's limit, for the fully calibrated compass:
heading error <= 0.5 deg RMS and <= 1.5 deg max. Every other configuration (without one
calibration or another) is measured and printed for comparison (docs/frames.md lists the
figures)."""
from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from tests.helpers.frontend_sim import (Device, heading_error_deg, heading_of, orientations_up_along,
                                        random_orientations, random_tilted)
from compassgen.design.calibration import fit_ellipsoid
from compassgen.design.calibration.accel import fit_accel
from compassgen.design.calibration.alignment import alignment_from_level, quantize_alignment
from compassgen.design.calibration.kernel import STATUS, CalParams, identity_params, quantize
from compassgen.design.calibration.kernel3d import ELLIPSOID10
from compassgen.design.calibration.quality import fibonacci_directions
from compassgen.design.compass import evaluated_steps

INCLINATIONS = (0.0, 20.0, 40.0, 55.0, 70.0, 78.0, 85.0)
POSES, HOLD, AVERAGE = 40, 200, 180
TUMBLE_MOMENT = 12                     # samples still per tumble orientation: the filter window of 10 and 2 more
MAG_RADIUS = 8192                      # |corrected field| in counts (the total field: no axis saturates)
STATIC_SAMPLES = 2600                  # 13 s of static accelerometer readings, however many positions


def ellipsoid_design_time(library, samples: np.ndarray, radius: int):
    """The design-time ellipsoid fit (design/calibration/fit3d.py), quantised to the C struct."""
    return quantize(fit_ellipsoid(samples, radius))


def ellipsoid_on_device(library, samples: np.ndarray, radius: int):
    """The on-device fit (lc_cal3d.c, 10 parameters: hard + symmetric soft iron) on the
    same samples, as the firmware would run it: every sample added, one finish."""
    ffi, lib = library.ffi, library.lib
    state = ffi.new("lc_cal3d_t *")
    lib.lc_cal3d_init(state)
    for sample in samples:
        assert lib.lc_cal3d_add(state, ffi.new("int16_t[3]", [int(v) for v in sample])) == STATUS["OK"]
    c, report = ffi.new("lc_cal_params_t *"), ffi.new("lc_cal3d_report_t *")
    status = lib.lc_cal3d_finish(state, ELLIPSOID10, radius, c, report)
    assert status == STATUS["OK"], (status, report.directions, report.fit_error)
    return CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix))


MAG_FITS = {"ellipsoid (design time)": ellipsoid_design_time, "ellipsoid (on device, lc_cal3d)": ellipsoid_on_device}

CONFIGS = ("raw", "set/reset", "set/reset + mag", "set/reset + mag + accel", "all", "all but set/reset")


def hold(rotations: np.ndarray, n: int) -> np.ndarray:
    return np.repeat(rotations, n, axis=0)


def circular_mean_deg(binary_angles: np.ndarray, weights=None) -> np.ndarray:
    a = np.radians(np.asarray(binary_angles, float) * 360.0 / 65536.0)
    w = np.ones_like(a) if weights is None else np.asarray(weights, float)
    return np.mod(np.degrees(np.arctan2((w * np.sin(a)).sum(axis=-1), (w * np.cos(a)).sum(axis=-1))), 360.0)


def trusted_samples(status: np.ndarray, held_bit: int) -> np.ndarray:
    """The samples a firmware would use: those whose heading is not the held one (the
    detector reacts to the simulation's instant jumps between poses and holds the previous
    pose's heading for up to its release time); all of a pose's samples when every one is held."""
    use = (status & held_bit) == 0
    use[~use.any(axis=1)] = True
    return use


def six_faces() -> np.ndarray:
    """Body -> NED rotations with each body axis pointing up and down."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("ZYX", [[0, 0, 0], [0, 0, 180], [0, 90, 0], [0, -90, 0], [0, 0, 90], [0, 0, -90]],
                               degrees=True).as_matrix()


def pulse_interval(library) -> int:
    """The library's design value: the simulated firmware pulses as the spec says."""
    return library["setreset"].manifest["estimate"]["pulse_interval"]


def calibrate(device: Device, library, rng, mag_fit, accel_method: str, use_setreset: bool):
    """(magnetometer, accelerometer, alignment) structs from the three procedures."""
    sr = library["setreset"] if use_setreset else None
    n = pulse_interval(library)
    compass = library["compass"]
    tumble = random_orientations(rng, 400)
    still = -(-TUMBLE_MOMENT // compass.period) * compass.period
    mag, acc = device.readings(hold(tumble, still), rng, sr, n)
    compass.reset()
    out = compass.process(mag, acc)
    ends = np.arange(still - 1, len(mag), still)
    assert evaluated_steps(len(mag), compass.period)[ends].all()   # each hold's last block: that pose only
    mag_cal = mag_fit(library, out["mag_filtered"][ends].astype(float), MAG_RADIUS)

    positions = six_faces() if accel_method == "six-position" else orientations_up_along(fibonacci_directions(26), rng)
    each = STATIC_SAMPLES // len(positions)
    _, acc = device.readings(hold(positions, each), rng, sr, n)
    means = acc.reshape(len(positions), each, 3).mean(axis=1)
    accel_fit = fit_accel(means, accel_method, 8192)
    assert accel_fit.verdict.ok, accel_fit.verdict.reasons
    accel_cal = quantize(accel_fit)

    _, acc = device.readings(hold(np.eye(3)[None], 200), rng, sr, n)
    level = accel_fit.apply(acc.mean(axis=0))
    return mag_cal, accel_cal, quantize_alignment(alignment_from_level(level))


def measure(device: Device, plain: Device, library, rng, structs, raw_structs):
    """Heading errors (deg) of every configuration on the same attitudes: per reading
    (mean over the hold) and per sample. `device` runs the set/reset firmware (its pulse
    schedule and estimate continue from its calibration), `plain` is the same compass
    with a firmware that never pulses."""
    mag_cal, accel_cal, alignment = structs
    rotations = random_tilted(rng, POSES, 60.0)
    truth = heading_of(rotations)
    mag_sr, acc = device.readings(hold(rotations, HOLD), rng, library["setreset"], pulse_interval(library))
    mag_raw, _ = plain.readings(hold(rotations, HOLD), rng, None)
    setups = {
        "raw": (mag_raw, None, None, None),
        "set/reset": (mag_sr, None, None, None),
        "set/reset + mag": (mag_sr, mag_cal, None, None),
        "set/reset + mag + accel": (mag_sr, mag_cal, accel_cal, None),
        "all": (mag_sr, mag_cal, accel_cal, alignment),
        "all but set/reset": (mag_raw, *raw_structs),
    }
    compass = library["compass"]
    # whole periods per pose, and the averaged outputs come from blocks inside the pose
    assert HOLD % compass.period == 0 and HOLD - AVERAGE >= compass.period
    first_pose = int(evaluated_steps(HOLD, compass.period).sum())      # evaluations in the first hold
    errors = {}
    for name, (mag, cal, accel, align) in setups.items():
        compass.reset()
        # the disturbance check's reference: learned over the first pose (the thesis spec
        # learns it on the device; learn_reference counts evaluations), so that a calibrated
        # field is not held as disturbed
        compass.learn_reference(first_pose)
        if accel is not None:
            assert compass.set_accel_cal(accel) == 0
        if align is not None:
            assert compass.set_alignment(align) == 0
        out = compass.process(mag, acc, cal or identity_params())
        headings = out["magnetic"].reshape(POSES, HOLD)
        use = trusted_samples(out["step_status"].reshape(POSES, HOLD)[:, -AVERAGE:], compass.status_bits["HELD"])
        reading = circular_mean_deg(headings[:, -AVERAGE:], use)
        per_sample = heading_error_deg(headings[:, -AVERAGE:], truth[:, None])[use]
        errors[name] = (heading_error_deg(reading * 65536.0 / 360.0, truth), per_sample)
    return errors


def summary(errors) -> dict:
    rows = {}
    for name in CONFIGS:
        reading = np.concatenate([e[name][0] for e in errors])
        sample = np.concatenate([e[name][1] for e in errors])
        rows[name] = (float(np.sqrt(np.mean(reading**2))), float(np.abs(reading).max()),
                      float(np.sqrt(np.mean(sample**2))), float(np.abs(sample).max()))
    return rows


@pytest.mark.parametrize("accel_method", ["tumble", "six-position"])
@pytest.mark.parametrize("mag_fit_name", list(MAG_FITS))
def test_calibrated_compass_meets_the_issue(library, mag_fit_name, accel_method):
    mag_fit = MAG_FITS[mag_fit_name]
    errors, by_inclination = run_protocol(library, mag_fit, accel_method, 1000)
    rows = summary(errors)
    print(f"\n{mag_fit_name}, accelerometer {accel_method}: heading error, deg "
          f"(reading = mean of {AVERAGE} samples: rms, max | single sample: rms, max)")
    for name, (r_rms, r_max, s_rms, s_max) in rows.items():
        print(f"  {name:26s} {r_rms:8.3f} {r_max:8.3f} | {s_rms:8.3f} {s_max:8.3f}")
    for inclination, e in by_inclination.items():
        print(f"  all, inclination {inclination:4.0f} deg: rms {math.sqrt(np.mean(e**2)):.3f}, "
              f"max {np.abs(e).max():.3f}")
    rms, worst = rows["all"][:2]
    assert rms <= 0.5 and worst <= 1.5
    # the comparison is not vacuous: each stage removes an error that is there without it
    assert rows["raw"][0] > 10 * rms and rows["set/reset"][0] > 5 * rms
    assert rows["set/reset + mag"][0] > rows["set/reset + mag + accel"][0] > rms


def run_protocol(library, mag_fit, accel_method: str, seed_base: int, **device_options) -> tuple[list, dict]:
    """Every compass of INCLINATIONS through the protocol: (errors per compass, by inclination)."""
    errors = []
    for k, inclination in enumerate(INCLINATIONS):
        rng = np.random.default_rng(seed_base + k)
        device = Device.random(rng, inclination, **device_options)
        plain = copy.deepcopy(device)
        structs = calibrate(device, library, rng, mag_fit, accel_method, use_setreset=True)
        raw_structs = calibrate(plain, library, rng, mag_fit, accel_method, use_setreset=False)
        errors.append(measure(device, plain, library, rng, structs, raw_structs))
    return errors, {inc: e["all"][0] for inc, e in zip(INCLINATIONS, errors)}


def seed_study(library, bases=(2000, 3000, 4000, 5000, 6000, 7000)) -> None:
    """The same protocol with other seeds (docs/frames.md): `.venv/bin/python -m tests.design.test_end_to_end`
    from the repository (about 4 minutes)."""
    fit = MAG_FITS["ellipsoid (design time)"]
    for method in ("tumble", "six-position"):
        for base in bases:
            for label, options in (("", {}), (", no magnetometer noise", {"mag_noise_fraction": 0.0})):
                errors, by_inclination = run_protocol(library, fit, method, base, **options)
                rms, worst = summary(errors)["all"][:2]
                low = max(np.abs(e).max() for inc, e in by_inclination.items() if inc < 85.0)
                print(f"{method:12s} seeds {base}{label}: rms {rms:.3f}, max {worst:.3f}; max below 85 deg "
                      f"{low:.3f}, at 85 deg {np.abs(by_inclination[85.0]).max():.3f}", flush=True)


if __name__ == "__main__":
    from compassgen.paths import DEFAULT_LIBRARY_DIR
    from compassgen.pipeline import load_library

    seed_study(load_library(DEFAULT_LIBRARY_DIR))
