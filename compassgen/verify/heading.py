"""The heading sweep: random attitudes (all of SO(3)) through the C, |C - float64| per
tilt bin against the proven bounds."""
from __future__ import annotations

import sys
import time

import numpy as np

from ..design import heading as hd
from ..progress import progress_message
from .attitudes import random_attitudes, synthetic_readings, to_sensor


def run_heading(lib, design, samples: int = 2_000_000, seed: int = 7, bins: int = 36) -> dict:
    """Random attitudes (all of SO(3)), headings, inclinations 0..80 deg and field/gravity
    magnitudes 5..100 % of full scale, through the C heading of `lib` (a
    bindings.api.Library whose heading design is `design`): max |C - float64| per tilt bin."""
    rng = np.random.default_rng(seed)
    started = time.monotonic()
    edges = np.linspace(0.0, 180.0, bins + 1)
    worst = {k: np.zeros(bins) for k in ("magnetic", "true_heading", "pitch_roll")}
    counts = np.zeros(bins, dtype=np.int64)
    total = undefined = over = 0
    chunk = 200_000
    for start in range(0, samples, chunk):
        n = min(chunk, samples - start)
        yaw, pitch, roll = random_attitudes(rng, n)
        inc = rng.uniform(0.0, 80.0, n)
        mag, acc = synthetic_readings(yaw, pitch, roll, inc, rng.uniform(0.05, 1.0, n), rng.uniform(0.05, 1.0, n))
        mag, acc = to_sensor(design.mag_map, mag), to_sensor(design.accel_map, acc)
        c = lib.heading.process(mag, acc)
        f = hd.heading_float64(design, mag, acc)
        ok = c["status"] == 0
        # OK only where float64 is defined; defined but not OK only where the design proves
        # no bound (the int32 path's pair truncated to (0, 0), pitch near +-90 deg)
        lost = f["defined"] & ~ok
        if np.any(ok & ~f["defined"]) or not np.all(np.isinf(design.bound_lsb_at_pitch(f["pitch"][lost]))):
            raise AssertionError("C status and float64 'defined' disagree")
        undefined += int(np.sum(~ok))
        total += n
        errs = {
            "magnetic": np.abs(hd.angle_difference_deg(hd.lsb_to_deg(c["magnetic"]), f["magnetic"])),
            "true_heading": np.abs(hd.angle_difference_deg(hd.lsb_to_deg(c["true_heading"]), f["true_heading"])),
            "pitch_roll": np.maximum(np.abs(hd.lsb_to_deg(c["pitch"]) - f["pitch"]),
                                     np.abs(hd.lsb_to_deg(c["roll"]) - f["roll"])),
        }
        # the magnetic bound depends on the body x axis' elevation in the int32 path
        limit = {"magnetic": design.bound_deg_at_pitch(f["pitch"]),
                 "true_heading": design.true_bound_deg_at_pitch(f["pitch"])}
        over += sum(int(np.sum(ok & (errs[k] > limit[k]))) for k in limit)
        over += int(np.sum(errs["pitch_roll"] > design.tilt_bound_deg))
        b = np.clip(np.digitize(f["tilt"], edges) - 1, 0, bins - 1)
        for key, e in errs.items():
            e = np.where(ok | (key == "pitch_roll"), e, 0.0)
            np.maximum.at(worst[key], b, e)
        np.add.at(counts, b, 1)
        progress_message(f"heading: {total}/{samples} samples, {time.monotonic() - started:.0f} s", end="")
    print(file=sys.stderr)
    bounds = {"magnetic": design.heading_bound_deg, "true_heading": design.true_heading_bound_deg,
              "pitch_roll": design.tilt_bound_deg}
    return {
        "kind": "heading", "samples": total, "undefined": undefined, "seed": seed,
        "tilt_bin_edges_deg": edges.tolist(), "counts": counts.tolist(),
        "max_abs_deg_by_tilt": {k: v.tolist() for k, v in worst.items()},
        "max_abs_deg": {k: float(v.max()) for k, v in worst.items()},
        "bound_deg": bounds,
        "bound_note": ("magnetic/true: the bound at the spec's largest tilt; every sample is checked against "
                       "the bound at its own pitch" if design.path == "int32" else "any attitude"),
        "samples_over_bound": over,
        "within_bound": over == 0,
        "elapsed_s": round(time.monotonic() - started, 1),
    }
