"""The disturbance detector measured through the compiled compass step: detection rate and
delay on simulated disturbances, false alarms on the real recordings in data/.

Time: the step runs at RATE_HZ = 200 Hz (the spec's sampling.rate_hz); delays and times here
are in its steps and in seconds. The detector inside the step runs on the step's evaluations
only (design/compass.py: every step of the first block, then once every Compass.period
steps, i.e. at fs / N = 20 Hz with the thesis's block median-average, N = 10): its
durations, smoothing and learning count evaluations, and DISTURBED is repeated unchanged on
the steps in between. Seconds are converted to evaluations with the library's period
(`learn_evaluations`), evaluations to steps by multiplying by it.

Simulations (`simulate`): a device stepped at 200 Hz, calibrated field of radius
8192 counts and gravity 8192 counts, inclination uniform in [-75, 75] deg, roll and pitch
uniform in +-30 deg, a random heading turning at a constant rate of up to 20 deg/s,
Gaussian noise of 25 counts (0.3 % of the field) on the magnetometer and 40 counts
(0.5 % g) on the accelerometer. The firmware learns the reference over the first 0.75 s
(<prefix>_compass_learn_reference with the evaluations of the first 150 steps), the
disturbance starts at 1 s:

    dipole   a magnet approaching from 4x its closest distance within 0.2 .. 3 s, then
             staying: field added = k |B| (3 (p.r) r - p) / |..| / (r / r_min)^3, the
             moment p and direction r random, k log-uniform in 1 .. 150 %
    plate    a steel plate (soft and hard iron): B' = (I + K) B + b, K with entries
             N(0, e / sqrt 3), |b| <= e |B|, e log-uniform in 1 .. 30 %, ramped in over
             0 .. 2 s (a step below 20 ms): the field added and rotated

A case counts when the noise-free field moves |B| by >= 5 % or the inclination by >= 3 deg
(the issue's criterion) at some sample, its onset; it is detected when the step reports
DISTURBED within 0.25 s of that onset (earlier counts, from the disturbance's start on).
DISTURBED before the disturbance starts is a false alarm.

Recordings (`recordings`): RepoIMU TStick (hand-held full roll, 100 Hz) and the Fusion
example (hand-held, 100 Hz), both with an accelerometer, mapped to the body frame (z down)
and upsampled to 200 Hz by linear interpolation, calibrated with the hard-iron sphere fit
of the whole recording at radius 8192 (design.calibration.fit_sphere: the robust fit for
their partial coverage), the reference |a| and inclination learned as the means over the
recording's evaluations (what <prefix>_compass_learn_reference computes), |B| from the
calibration.
"Clean" parts: samples where the 1-s running median of the float |B| and inclination stay
within 5 % and 3 deg of the reference (beyond that the field moved as much as the issue's
disturbance criterion, from a real disturbance or a calibration that does not hold
there). A false alarm is a DISTURBED onset with only clean samples within 1 s of it.
Because a detector that never releases has no onsets, the share of clean time reported
DISTURBED is measured too, on the clean samples at least the release time (plus the
smoothing, in steps, and 1 s) after anything unclean.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.calibration import fit_sphere
from ..design.calibration.kernel import quantize
from ..design.compass import evaluated_steps, evaluations_within
from ..design.disturbance import measurements
from ..design.fixedpoint import LSB_DEG
from ..paths import find_data
from .repoimu import DATA_FILE as REPOIMU_FILE
from .repoimu import load_repoimu

RATE_HZ = 200.0
RADIUS = 8192.0
GRAVITY = 8192.0
MAG_NOISE, ACC_NOISE = 25.0, 40.0
LEARN_S = 0.75                # the reference is learned over the first 0.75 s
START_S = 1.0
WINDOW_S = 0.25
FIELD_CRITERION, INCLINATION_CRITERION_DEG = 0.05, 3.0
KINDS = ("dipole", "plate")
FUSION_FILE = "fusion_sensor_data.csv"
CLEAN_MEDIAN_S = 1.0
ALARM_MARGIN_S = 1.0


@dataclass(frozen=True)
class Scenario:
    kind: str
    mag: np.ndarray           # (n, 3) int16 body-frame counts (the thesis's identity axes)
    acc: np.ndarray
    onset: int | None         # first sample meeting the criterion, None if never
    start: int                # the disturbance's start
    size: float               # dipole k or plate e


def _rotation(yaw_deg: np.ndarray, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """Body-from-world matrices (NED world), ZYX yaw-pitch-roll, one per sample."""
    from scipy.spatial.transform import Rotation

    n = len(yaw_deg)
    angles = np.stack([yaw_deg, np.full(n, pitch_deg), np.full(n, roll_deg)], axis=1)
    return Rotation.from_euler("ZYX", angles, degrees=True).inv().as_matrix()


def scenario(rng: np.random.Generator, kind: str) -> Scenario:
    inclination = np.radians(rng.uniform(-75.0, 75.0))
    earth = RADIUS * np.array([np.cos(inclination), 0.0, np.sin(inclination)])
    ramp_s = rng.uniform(0.2, 3.0) if kind == "dipole" else rng.uniform(0.0, 2.0)
    n = int((START_S + ramp_s + 1.5) * RATE_HZ)
    t = np.arange(n) / RATE_HZ
    yaw = rng.uniform(0.0, 360.0) + rng.uniform(-20.0, 20.0) * t
    body = _rotation(yaw, rng.uniform(-30.0, 30.0), rng.uniform(-30.0, 30.0))
    progress = np.clip((t - START_S) / ramp_s, 0.0, 1.0) if ramp_s >= 0.02 else (t >= START_S).astype(float)
    if kind == "dipole":
        size = float(np.exp(rng.uniform(np.log(0.01), np.log(1.5))))
        r_hat = _unit(rng.normal(size=3))
        moment = _unit(rng.normal(size=3))
        shape = _unit(3.0 * np.dot(moment, r_hat) * r_hat - moment)
        distance = 4.0 - 3.0 * progress                                  # in closest distances
        field = earth + (size * RADIUS) * shape[None, :] / distance[:, None] ** 3
    else:
        size = float(np.exp(rng.uniform(np.log(0.01), np.log(0.3))))
        soft = rng.normal(size=(3, 3)) * size / np.sqrt(3.0)
        hard = _unit(rng.normal(size=3)) * size * RADIUS * rng.uniform(0.0, 1.0)
        field = earth + progress[:, None] * (earth @ soft.T + hard)
    magnitude = np.linalg.norm(field, axis=1)
    incl = np.degrees(np.arcsin(field[:, 2] / magnitude))
    met = (np.abs(magnitude / RADIUS - 1.0) >= FIELD_CRITERION) | (
        np.abs(incl - np.degrees(inclination)) >= INCLINATION_CRITERION_DEG)
    onset = int(np.argmax(met)) if met.any() else None
    specific_force = np.array([0.0, 0.0, -GRAVITY])                     # at rest: up, i.e. -down
    mag = np.einsum("nij,nj->ni", body, field) + rng.normal(0.0, MAG_NOISE, (n, 3))
    acc = np.einsum("nij,j->ni", body, specific_force) + rng.normal(0.0, ACC_NOISE, (n, 3))
    return Scenario(kind, _int16(mag), _int16(acc), onset, int(START_S * RATE_HZ), size)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _int16(v: np.ndarray) -> np.ndarray:
    return np.clip(np.round(v), -32768, 32767).astype(np.int16)


def run_step(library, mag, acc, cal=None, reference=None, learn: int = 0) -> dict:
    """The compass step from init over the samples (its disturbance bit per sample)."""
    compass = library.compass
    compass.reset()
    if reference is not None:
        compass.set_reference(*reference)
    if learn:
        compass.learn_reference(learn)
    out = compass.process(mag, acc, cal)
    out["disturbed"] = (out["step_status"] & compass.status_bits["DISTURBED"]) != 0
    return out


def learn_evaluations(compass, seconds: float) -> int:
    """The n of <prefix>_compass_learn_reference(n) that learns over the first `seconds` of
    steps from init: the evaluations among those steps (compass: bindings' Compass)."""
    return evaluations_within(int(round(seconds * RATE_HZ)), compass.period)


def simulate(library, trials: int = 1000, seed: int = 17, kinds=KINDS) -> dict:
    """Detection rate and delay per kind (see the module doc)."""
    results = {}
    for k, kind in enumerate(kinds):
        rng = np.random.default_rng(seed + k)
        learn = learn_evaluations(library.compass, LEARN_S)
        delays, false_alarms, early, total = [], 0, 0, 0
        for _ in range(trials):
            s = scenario(rng, kind)
            disturbed = run_step(library, s.mag, s.acc, learn=learn)["disturbed"]
            total += 1
            false_alarms += bool(disturbed[:s.start].any())
            after = np.nonzero(disturbed[s.start:])[0]
            first = s.start + int(after[0]) if len(after) else None
            if s.onset is None:
                early += first is not None
                continue
            delays.append(np.inf if first is None else (first - s.onset) / RATE_HZ)
        delays = np.asarray(delays)
        finite = delays[np.isfinite(delays)]
        detected = int(np.sum(delays <= WINDOW_S))
        results[kind] = {
            "trials": total, "cases": int(len(delays)), "detected_within_window": detected,
            "rate": detected / len(delays) if len(delays) else float("nan"),
            "missed": int(np.sum(~np.isfinite(delays))),
            "delay_s": {"median": float(np.median(finite)) if len(finite) else None,
                        "p99": float(np.percentile(finite, 99)) if len(finite) else None,
                        "max": float(finite.max()) if len(finite) else None},
            "false_alarms_before_start": false_alarms,
            "below_criterion_detected": early,
        }
    return results


# --- the real recordings ------------------------------------------------------------------

def _to_body(v: np.ndarray) -> np.ndarray:
    """z-up sensor frame -> body frame (x forward, y right, z down): (x, -y, -z)."""
    return np.asarray(v, dtype=np.float64) * np.array([1.0, -1.0, -1.0])


def _upsample(v: np.ndarray, factor: int = 2) -> np.ndarray:
    n = len(v)
    fine = np.arange((n - 1) * factor + 1) / factor
    return np.stack([np.interp(fine, np.arange(n), v[:, k]) for k in range(v.shape[1])], axis=1)


def load_recording(name: str) -> dict | None:
    """(mag, acc) as float body-frame counts at 200 Hz, or None when the file is absent."""
    if name == REPOIMU_FILE:
        path = find_data(name)
        if path is None:
            return None
        data = load_repoimu(path)
        mag, acc = data["mag"], data["acc"]
    elif name == FUSION_FILE:
        path = find_data(name)
        if path is None:
            return None
        raw = np.genfromtxt(path, delimiter=",", skip_header=1)
        mag, acc = raw[:, 7:10] * 100.0, raw[:, 4:7] * GRAVITY      # uT -> 100 counts, g -> 8192 counts
    else:
        raise ValueError(f"no loader for {name}")
    return {"name": name, "mag": _upsample(_to_body(mag)), "acc": _upsample(_to_body(acc)), "rate_hz": RATE_HZ,
            "seconds": (len(mag) - 1) / 100.0}


def _running_median(x: np.ndarray, window: int) -> np.ndarray:
    from scipy.ndimage import median_filter

    return median_filter(x, size=window, mode="nearest")


def recording_false_alarms(library, designs, recording: dict) -> dict:
    """False alarms of the compass step on one recording (module doc)."""
    mag, acc = recording["mag"], recording["acc"]
    cal = fit_sphere(mag, RADIUS)
    params = quantize(cal)
    corrected = (mag - np.asarray(cal.offset)) @ np.asarray(cal.matrix).T
    mag16, acc16 = _int16(mag), _int16(acc)
    # the reference the firmware would learn over the calibration data: the C's means
    # of the measurements of the calibrated field (the step's filtered vectors) at its evaluations
    first = run_step(library, mag16, acc16, cal=params)
    evaluated = evaluated_steps(len(mag16), designs.compass.period)
    meas = measurements(designs.disturbance, first["mag_corrected"][evaluated], first["accel_filtered"][evaluated])
    valid = meas["valid"]
    n = int(valid.sum())
    gravity = int((int(meas["gravity"][valid].sum()) + n // 2) // n)
    inclination = int((int(meas["inclination"][valid].sum()) + 16384 * n + n // 2) // n) - 16384
    out = run_step(library, mag16, acc16, cal=params, reference=(int(RADIUS), gravity, inclination))
    disturbed = out["disturbed"]
    # clean parts, from the float calibrated field and the raw accelerometer
    down = -acc
    b = np.linalg.norm(corrected, axis=1)
    incl = np.degrees(np.arctan2(np.sum(corrected * down, axis=1), np.linalg.norm(np.cross(corrected, down), axis=1)))
    window = int(CLEAN_MEDIAN_S * RATE_HZ) | 1
    clean = (np.abs(_running_median(b, window) / RADIUS - 1.0) < FIELD_CRITERION) & (
        np.abs(_running_median(incl, window) - inclination * LSB_DEG) < INCLINATION_CRITERION_DEG)
    margin = int(ALARM_MARGIN_S * RATE_HZ)
    onsets = np.nonzero(disturbed & ~np.r_[False, disturbed[:-1]])[0]
    false = [int(i) for i in onsets if clean[max(0, i - margin): i + margin + 1].all()]
    clean_hours = float(clean.sum()) / RATE_HZ / 3600.0
    # clean samples far enough from anything unclean (and from the start) that the detector
    # has had its release time: the share of them still reported DISTURBED (the detector's
    # durations count evaluations)
    d = designs.disturbance
    release = (d.release_samples + (1 << d.shift)) * designs.compass.period + margin
    recent = np.convolve(~clean, np.ones(release), mode="full")[: len(clean)] > 0
    recent[:release] = True
    settled_clean = clean & ~recent
    return {
        "file": recording["name"], "seconds": recording["seconds"], "samples_200hz": int(len(mag)),
        "calibration": {"method": "sphere", "radius": RADIUS, "verdict": cal.verdict.summary},
        "reference": {"field_counts": int(RADIUS), "gravity_counts": gravity, "inclination_deg": inclination * LSB_DEG},
        "clean_fraction": float(clean.mean()), "clean_hours": clean_hours,
        "alarms": int(len(onsets)), "false_alarms": len(false),
        "false_alarms_per_hour": len(false) / clean_hours if clean_hours > 0 else float("nan"),
        "disturbed_fraction": float(disturbed.mean()),
        "settled_clean_fraction": float(settled_clean.mean()),
        "settled_clean_disturbed_fraction": (float(disturbed[settled_clean].mean()) if settled_clean.any()
                                             else float("nan")),
        "false_alarm_seconds": [round(i / RATE_HZ, 2) for i in false],
        "alarm_seconds": [round(int(i) / RATE_HZ, 2) for i in onsets],
    }


def recordings(library, designs) -> list[dict]:
    out = []
    for name in (REPOIMU_FILE, FUSION_FILE):
        rec = load_recording(name)
        if rec is not None:
            out.append(recording_false_alarms(library, designs, rec))
    return out


def print_disturbance(result: dict) -> bool:
    """The sweep's summary lines; True when every kind meets the issue's goal (>= 99 %
    detected within the window)."""
    ok = True
    for kind, r in result["simulated"].items():
        d = r["delay_s"]
        print(f"disturbance {kind}: {r['detected_within_window']} of {r['cases']} cases detected within "
              f"{WINDOW_S} s ({100 * r['rate']:.2f} %; {r['trials']} trials, {r['missed']} never), delay median "
              f"{d['median']:.3f} s, p99 {d['p99']:.3f} s, max {d['max']:.3f} s; false alarms before the start "
              f"{r['false_alarms_before_start']}")
        ok &= r["rate"] >= 0.99
    for r in result["recordings"]:
        print(f"recording {r['file']}: {r['alarms']} alarm(s), {r['false_alarms']} false in "
              f"{3600 * r['clean_hours']:.0f} s clean ({r['false_alarms_per_hour']:.1f} per hour); clean time "
              f"reported disturbed {100 * r['settled_clean_disturbed_fraction']:.1f} %")
    return ok
