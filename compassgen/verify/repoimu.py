"""The RepoIMU TStick roll recording (RepoIMU, Szczesna et al. 2016, via the `ahrs`
package) through the C heading: fixed vs float64 at every sample, heading vs Vicon."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..design import heading as hd
from ..paths import data_dirs, find_data

DATA_FILE = "repoimu_tstick_roll.csv"
# RepoIMU TStick as a sensor driver would deliver it (see docs/heading.md):
# accelerometer +-4 g, 16 bit: 8192 LSB/g; magnetometer (normalised, |m| ~ 1): 16384 LSB/unit.
REPOIMU_ACC_LSB_PER_MS2 = 8192.0 / 9.80665
REPOIMU_MAG_LSB_PER_UNIT = 16384.0
# The TStick's sensor frame has z up (a level device reads +1 g on z); body z is down, so
# the spec maps body (x, y, z) = (+x, -y, -z), a rotation of 180 deg about x.
REPOIMU_AXES = ["+x", "-y", "-z"]


def load_repoimu(path: Path) -> dict:
    """The TStick roll recording (RepoIMU, Szczesna et al. 2016, via the `ahrs` package):
    time; Vicon quaternion w, x, y, z; accelerometer (m/s^2); gyroscope; magnetometer."""
    raw = np.genfromtxt(path, delimiter=";", skip_header=2)
    if raw.ndim != 2 or raw.shape[1] < 14:
        raise ValueError(f"{path}: expected 14 ';'-separated columns, got shape {raw.shape}")
    acc_counts = np.round(raw[:, 5:8] * REPOIMU_ACC_LSB_PER_MS2)
    mag_counts = np.round(raw[:, 11:14] * REPOIMU_MAG_LSB_PER_UNIT)
    clipped = int(np.sum(np.abs(acc_counts) > 32767) + np.sum(np.abs(mag_counts) > 32767))
    return {
        "time": raw[:, 0], "quaternion": raw[:, 1:5],
        "acc": np.clip(acc_counts, -32768, 32767).astype(np.int64),
        "mag": np.clip(mag_counts, -32768, 32767).astype(np.int64),
        "clipped_values": clipped,
    }


def vicon_heading_deg(q: np.ndarray) -> np.ndarray:
    """Heading of the body x axis from the Vicon quaternion (w, x, y, z), body -> world:
    the Vicon world has z up, so the ZYX yaw atan2(R10, R00) grows counter-clockwise seen
    from above; a compass heading grows clockwise: heading = -yaw."""
    w, x, y, z = q.T
    r00 = 1.0 - 2.0 * (y * y + z * z)
    r10 = 2.0 * (x * y + w * z)
    return np.mod(-np.degrees(np.arctan2(r10, r00)), 360.0)


def run_repoimu(library, design, path: Path | None = None, write_csv: Path | None = None) -> dict:
    """Every sample of the recording through the C heading of `library` (a
    bindings.api.Library whose heading design is `design`, generated for REPOIMU_AXES:
    see compassgen.pipeline.repoimu_check)."""
    path = path or find_data(DATA_FILE)
    if path is None:
        raise FileNotFoundError(f"{DATA_FILE} not found in the data folders ({', '.join(map(str, data_dirs())) or 'none: set COMPASSGEN_DATA'})")
    data = load_repoimu(path)
    c = library.heading.process(data["mag"], data["acc"])
    f = hd.heading_float64(design, data["mag"], data["acc"])
    ok = c["status"] == 0
    fixed = hd.lsb_to_deg(c["magnetic"])
    diff = hd.angle_difference_deg(fixed, f["magnetic"])
    vicon = vicon_heading_deg(data["quaternion"])

    def against_vicon(heading):
        raw = hd.angle_difference_deg(heading, vicon)
        # constant frame offset: the circular mean of the difference
        offset = float(np.degrees(np.arctan2(np.mean(np.sin(np.radians(raw))), np.mean(np.cos(np.radians(raw))))))
        err = hd.angle_difference_deg(raw, offset)
        return offset, err

    offset, err_fixed = against_vicon(fixed)
    offset_f, err_float = against_vicon(f["magnetic"])
    if write_csv is not None:
        write_csv.parent.mkdir(parents=True, exist_ok=True)
        table = np.column_stack([data["time"], fixed, f["magnetic"], diff, vicon, err_fixed, f["tilt"]])
        np.savetxt(write_csv, table, delimiter=",", fmt="%.6f",
                   header="time_s,heading_fixed_deg,heading_float64_deg,fixed_minus_float_deg,"
                          "vicon_heading_deg,fixed_minus_vicon_after_offset_deg,tilt_deg", comments="")
    return {
        "kind": "repoimu", "file": str(path), "samples": int(len(fixed)), "status_ok": int(np.sum(ok)),
        "clipped_values": data["clipped_values"],
        "scales": {"acc_lsb_per_ms2": REPOIMU_ACC_LSB_PER_MS2, "mag_lsb_per_unit": REPOIMU_MAG_LSB_PER_UNIT,
                   "axes": REPOIMU_AXES},
        "tilt_range_deg": [float(f["tilt"].min()), float(f["tilt"].max())],
        "roll_2_5_range_deg": [float(f["roll"].min()), float(f["roll"].max())],
        "fixed_vs_float": {"max_abs_deg": float(np.max(np.abs(diff[ok]))),
                           "rms_deg": float(np.sqrt(np.mean(diff[ok] ** 2))),
                           "bound_deg": design.heading_bound_deg,
                           "samples_over_bound": int(np.sum((np.abs(diff) > design.bound_deg_at_pitch(f["pitch"]))[ok]))},
        "vs_vicon": {"frame_offset_deg": offset,
                     "rms_deg": float(np.sqrt(np.mean(err_fixed ** 2))),
                     "max_abs_deg": float(np.max(np.abs(err_fixed))),
                     "p95_abs_deg": float(np.percentile(np.abs(err_fixed), 95)),
                     "float64_rms_deg": float(np.sqrt(np.mean(err_float ** 2))),
                     "float64_frame_offset_deg": offset_f},
        "arrays": {"time": data["time"], "fixed": fixed, "float": f["magnetic"], "diff": diff,
                   "vicon": vicon, "err_vs_vicon": err_fixed, "tilt": f["tilt"], "roll": f["roll"]},
    }
