"""Simulated sensor front end for the set/reset, accelerometer-calibration and end-to-end
tests: an HMC1021/1022-style AMR bridge with set/reset straps whose offset drifts with
temperature, an ADXL345-style accelerometer with offset, gain and cross-axis errors, a
mounting rotation, and the firmware loop that pulses the straps every N samples.

Units: the bridge reads in ADC counts (int16); the accelerometer in its raw counts.
Frames: NED world (x north, y east, z down), body x forward, y right, z down; the sensors
are mounted with a rotation `mount` (sensor -> body): v_body = mount @ v_sensor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

FULL_SCALE = 32768


def field_ned(inclination_deg: float, magnitude: float) -> np.ndarray:
    """The Earth's field in NED: north and down components at the given inclination."""
    i = math.radians(inclination_deg)
    return magnitude * np.array([math.cos(i), 0.0, math.sin(i)])


def attitude(yaw_deg, pitch_deg, roll_deg) -> np.ndarray:
    """Body -> NED rotation matrices (ZYX yaw, pitch, roll), (N, 3, 3)."""
    return Rotation.from_euler("ZYX", np.column_stack([yaw_deg, pitch_deg, roll_deg]), degrees=True).as_matrix()


def body_vectors(rotations: np.ndarray, inclination_deg: float, field: float, one_g: float):
    """(field, specific force) in body axes for each attitude: b = R^T w. The specific force
    a MEMS accelerometer reads is -gravity: (0, 0, -1 g) in NED."""
    b_mag = np.einsum("nji,j->ni", rotations, field_ned(inclination_deg, field))
    b_acc = np.einsum("nji,j->ni", rotations, np.array([0.0, 0.0, -one_g]))
    return b_mag, b_acc


def true_heading_deg(yaw_deg) -> np.ndarray:
    """The heading the library reports for a ZYX yaw (body x clockwise from north)."""
    return np.mod(np.asarray(yaw_deg, float), 360.0)


def heading_error_deg(binary_angle, truth_deg) -> np.ndarray:
    """Signed difference of a binary heading (65536 = 360 deg) from the truth, in (-180, 180]."""
    got = np.asarray(binary_angle, float) * 360.0 / 65536.0
    return (got - np.asarray(truth_deg, float) + 180.0) % 360.0 - 180.0


def to_int16(v) -> np.ndarray:
    return np.clip(np.round(v), -32768, 32767).astype(np.int16)


@dataclass
class Bridge:
    """Three AMR bridges (HMC1022 x, y + HMC1021 z) behind an ADC, in counts: reading =
    offset(T) + s * field (s = +1 after a set pulse, -1 after a reset pulse) + noise.
    The offset drifts linearly with temperature by `drift` counts per deg C per axis."""

    offset: np.ndarray            # counts at temperature 0
    drift: np.ndarray             # counts / deg C, per axis
    noise: float                  # counts rms per reading

    @staticmethod
    def hmc102x(rng, drift_fraction_per_degc: float = 0.02, noise: float = 0.0, offset_counts: float = 8000.0):
        """Offsets up to +-offset_counts (the thesis's bridges: about +-10 mV against a field
        of a few mV) and a drift of +-drift_fraction of full scale per deg C (random sign)."""
        return Bridge(offset=rng.uniform(-offset_counts, offset_counts, 3),
                      drift=drift_fraction_per_degc * FULL_SCALE * rng.choice([-1.0, 1.0], 3),
                      noise=noise)

    def read(self, field, temperature, polarity: int, rng) -> np.ndarray:
        """(N, 3) readings of (N, 3) fields (counts) at (N,) temperatures; polarity +1 set, -1 reset."""
        field = np.atleast_2d(np.asarray(field, float))
        temp = np.broadcast_to(np.asarray(temperature, float), (len(field),))
        value = self.offset + np.outer(temp, self.drift) + polarity * field
        if self.noise:
            value = value + rng.normal(0.0, self.noise, value.shape)
        return to_int16(value)


def setreset_loop(setreset, bridge: Bridge, field, temperature, interval: int, rng, start: int = 0,
                  reset: bool = True) -> np.ndarray:
    """The firmware loop through the C kernel: every `interval` samples a set pulse, a
    reading, a reset pulse, a reading (the estimate updated, the pair's field used); the
    samples in between are read in reset polarity (the last pulse) and corrected. Returns
    the (N, 3) fields the loop outputs. `start` is the first sample's number (the pulse
    schedule continues across calls when reset is False)."""
    field = np.atleast_2d(np.asarray(field, float))
    out = np.empty(field.shape, np.int16)
    if reset:
        setreset.reset()
    for t in range(len(field)):
        if (start + t) % interval == 0:
            s = bridge.read(field[t], temperature[t], +1, rng)[0]
            r = bridge.read(field[t], temperature[t], -1, rng)[0]
            out[t] = setreset.update(s, r)
        else:
            out[t] = setreset.correct(bridge.read(field[t], temperature[t], -1, rng), 1)[0]
    return out


@dataclass
class Accelerometer:
    """raw = W a_sensor + offset + noise, rounded: W = gain and cross-axis distortion (its
    inverse is what a calibration must find), a in g scaled by counts_per_g.

    W is symmetric: a rotation part of W (the accelerometer's axes turned against the
    magnetometer's) cannot be seen in gravity readings, so no calibration from them can
    remove it (docs/frames.md: it turns the heading by about tan(inclination) times its
    angle); `rotated` adds one to show that."""

    W: np.ndarray
    offset: np.ndarray
    counts_per_g: float
    noise: float                  # counts rms per reading

    @staticmethod
    def adxl345(rng, counts_per_g: float = 256.0, noise: float = 1.0, gain_error: float = 0.08,
                cross_axis: float = 0.02, offset_g: float = 0.06):
        """ADXL345-like errors: gains within +-gain_error, cross-axis terms within
        +-cross_axis, offsets within +-offset_g."""
        W = np.diag(1.0 + rng.uniform(-gain_error, gain_error, 3))
        cross = np.triu(rng.uniform(-cross_axis, cross_axis, (3, 3)), 1)
        W = W + cross + cross.T
        return Accelerometer(W=W, offset=rng.uniform(-offset_g, offset_g, 3) * counts_per_g,
                             counts_per_g=counts_per_g, noise=noise)

    def rotated(self, R) -> "Accelerometer":
        return Accelerometer(W=self.W @ R, offset=self.offset, counts_per_g=self.counts_per_g, noise=self.noise)

    def read(self, specific_force_g, rng) -> np.ndarray:
        a = np.atleast_2d(np.asarray(specific_force_g, float)) * self.counts_per_g
        value = a @ self.W.T + self.offset
        if self.noise:
            value = value + rng.normal(0.0, self.noise, value.shape)
        return to_int16(value)


def random_mount(rng, max_tilt_deg: float) -> np.ndarray:
    """A sensor -> body rotation tilted by up to max_tilt_deg about a random horizontal axis."""
    axis_angle = rng.uniform(0, 2 * math.pi)
    tilt = math.radians(rng.uniform(0, max_tilt_deg))
    axis = np.array([math.cos(axis_angle), math.sin(axis_angle), 0.0])
    return Rotation.from_rotvec(axis * tilt).as_matrix()


def random_orientations(rng, n: int) -> np.ndarray:
    """n rotations uniform on SO(3)."""
    return Rotation.random(n, random_state=rng.integers(1 << 31)).as_matrix()


def heading_of(rotations: np.ndarray) -> np.ndarray:
    """The true heading (degrees) of the body x axis for body -> NED rotations."""
    x = rotations[:, :, 0]
    return np.mod(np.degrees(np.arctan2(x[:, 1], x[:, 0])), 360.0)


def random_tilted(rng, n: int, max_tilt_deg: float) -> np.ndarray:
    """n attitudes: uniform yaw, then a tilt of up to max_tilt_deg about a random horizontal axis."""
    yaw = Rotation.from_euler("Z", rng.uniform(0, 360, n)[:, None], degrees=True)
    phi = rng.uniform(0, 2 * math.pi, n)
    tilt = np.radians(rng.uniform(0, max_tilt_deg, n))
    axes = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(n)])
    return (Rotation.from_rotvec(axes * tilt[:, None]) * yaw).as_matrix()


@dataclass
class Device:
    """One simulated compass: HMC1021/1022 bridges with set/reset behind an ADC (field
    `field_counts` at the sensor, hard iron and symmetric soft iron of the carrier,
    bridge offsets drifting with temperature), an ADXL345-style accelerometer, both on a
    board mounted in the body with a small tilt; the Earth's field at `inclination`.
    Temperature rises at `warming` deg C per second of samples at `rate_hz`."""

    inclination: float
    field_counts: float
    soft: np.ndarray
    hard: np.ndarray
    bridge: Bridge
    accel: Accelerometer
    mount: np.ndarray                 # sensor -> body
    warming: float
    rate_hz: float
    clock: int = 0                    # samples read so far (the temperature's time)

    @staticmethod
    def random(rng, inclination: float, field_counts: float = 6000.0, mag_noise_fraction: float = 0.0033,
               accel_noise: float = 1.0, max_mount_tilt: float = 3.0, warming: float = 0.01, rate_hz: float = 200.0):
        w, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        soft = w @ np.diag(rng.uniform(0.85, 1.15, 3)) @ w.T
        hard = rng.uniform(-0.5, 0.5, 3) * field_counts
        bridge = Bridge.hmc102x(rng, noise=mag_noise_fraction * field_counts)
        return Device(inclination, field_counts, soft, hard, bridge, Accelerometer.adxl345(rng, noise=accel_noise),
                      random_mount(rng, max_mount_tilt), warming, rate_hz)

    def sensor_vectors(self, rotations: np.ndarray):
        """(field at the bridges in counts, specific force in g), sensor axes, for body -> NED rotations."""
        b_mag, b_acc = body_vectors(rotations, self.inclination, 1.0, 1.0)
        s_mag, s_acc = b_mag @ self.mount, b_acc @ self.mount            # mount^T b
        return (s_mag * self.field_counts) @ self.soft.T + self.hard, s_acc

    def temperatures(self, n: int) -> np.ndarray:
        t = (self.clock + np.arange(n)) / self.rate_hz
        self.clock += n
        return self.warming * t

    def readings(self, rotations: np.ndarray, rng, setreset=None, interval: int = 20):
        """(magnetometer, accelerometer) int16 readings, one per rotation: through the
        set/reset loop when `setreset` is given, else the bridge's set-polarity readings."""
        field, force = self.sensor_vectors(rotations)
        start = self.clock
        temp = self.temperatures(len(rotations))
        if setreset is not None:
            mag = setreset_loop(setreset, self.bridge, field, temp, interval, rng, start=start, reset=start == 0)
        else:
            mag = self.bridge.read(field, temp, +1, rng)
        return mag, self.accel.read(force, rng)


def orientations_up_along(directions, rng) -> np.ndarray:
    """Body -> NED rotations that put each body direction up (a random turn about it): the
    evenly spread static positions a user is asked for."""
    out = []
    for d in np.asarray(directions, float):
        align, _ = Rotation.align_vectors([[0.0, 0.0, -1.0]], [d / np.linalg.norm(d)])
        out.append((Rotation.from_euler("Z", rng.uniform(0, 360), degrees=True) * align).as_matrix())
    return np.array(out)
