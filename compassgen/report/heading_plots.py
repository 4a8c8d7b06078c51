"""Figures for atan2 and heading: PNGs written into a given directory (for the report).

    plot_atan2_error(out_dir)              atan2_error.png
    plot_heading_error_vs_tilt(out_dir)    heading_error_vs_tilt.png
    plot_repoimu_heading(out_dir)          repoimu_heading.png
    write_heading_plots(out_dir)           all three; returns their paths

Each runs the compiled C (a bindings.api.Library) on its own data; `plot_atan2_error`
uses the saved exhaustive sweep (build/sweep/atan2_exhaustive.json, from `compassgen
sweep atan2`) when it exists, else runs the seeded slice.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..design import heading as hd
from ..design.fixedpoint import LSB_DEG
from ..verify.atan2 import SWEEP_BINS, run_slice
from ..verify.attitudes import random_attitudes, synthetic_readings
from ..paths import DEFAULT_SWEEP_DIR
from .plotting import pyplot, save_figure


def _load_sweep(path: Path | None):
    path = path or DEFAULT_SWEEP_DIR / "atan2_exhaustive.json"
    if Path(path).is_file():
        return json.loads(Path(path).read_text())
    return None


def plot_atan2_error(out_dir, lib, sweep_result: dict | None = None, ring_points: int = 4096) -> Path:
    """Top: signed error along the full-scale circle (ours, CMSIS). Bottom: max |error| per
    1/1024 turn over all swept pairs (exhaustive if saved, else the seeded slice)."""
    plt = pyplot()
    result = sweep_result or _load_sweep(None) or run_slice(library_dir=lib.directory)
    theta = np.arange(ring_points) * 2 * np.pi / ring_points
    y = np.round(32767 * np.sin(theta)).astype(np.int64)
    x = np.round(32767 * np.cos(theta)).astype(np.int64)
    exact = np.arctan2(y, x)
    ours = lib.atan2.process(y, x).astype(float) * LSB_DEG
    ours_err = (ours - np.degrees(exact) + 180.0) % 360.0 - 180.0
    cmsis_err = None
    try:
        import cmsisdsp

        c = np.array([cmsisdsp.arm_atan2_q15(int(a), int(b))[1] for a, b in zip(y, x)], dtype=float) / 8192.0
        cmsis_err = np.degrees((c - exact + np.pi) % (2 * np.pi) - np.pi)
    except ImportError:
        pass

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    deg = np.degrees(theta)
    if cmsis_err is not None:
        top.plot(deg, cmsis_err, ".", ms=1.5, color="tab:orange", label="CMSIS-DSP arm_atan2_q15 (Q2.13)")
    top.plot(deg, ours_err, ".", ms=1.5, color="tab:blue", label="ours (binary angle)")
    bound = result["bound_deg"]
    for sign in (1, -1):
        top.axhline(sign * bound, color="tab:blue", lw=0.8, ls="--")
    top.set_ylabel("error, deg")
    top.set_title(f"atan2 error on the full-scale circle ({ring_points} points); dashed: proven bound "
                  f"{bound:.5f} deg", fontsize=10)
    top.legend(loc="upper right", fontsize=8, markerscale=6)
    bins = np.arange(SWEEP_BINS) * 360.0 / SWEEP_BINS
    what = f"{result['kind']}, {result['ours']['pairs']:.3g} pairs"
    if "cmsis" in result:
        bottom.step(bins, result["cmsis"]["bin_max_deg"], where="post", color="tab:orange", lw=0.8,
                    label=f"CMSIS, max {result['cmsis']['max_abs_deg']:.5f} deg")
    bottom.step(bins, result["ours"]["bin_max_deg"], where="post", color="tab:blue", lw=0.8,
                label=f"ours, max {result['ours']['max_abs_deg']:.5f} deg")
    bottom.axhline(bound, color="tab:blue", ls="--", lw=0.8, label="proven bound")
    bottom.axhline(0.006, color="k", ls=":", lw=0.8, label="issue target 0.006 deg")
    bottom.set_yscale("log")
    bottom.set_xlabel("exact angle atan2(y, x), deg")
    bottom.set_ylabel("max |error|, deg")
    bottom.set_title(f"max |error| per 360/{SWEEP_BINS} deg over all swept pairs ({what})", fontsize=10)
    bottom.legend(loc="lower right", fontsize=8)
    bottom.set_xlim(0, 360)
    return save_figure(fig, Path(out_dir) / "atan2_error.png", dpi=120, tight=True)


def plot_heading_error_vs_tilt(out_dir, lib, design, samples: int = 200_000, seed: int = 1) -> Path:
    """|C - float64 of the same algorithm| against tilt for random attitudes, inclinations
    0..80 deg and magnitudes 5..100 % of full scale, with the proven bounds."""
    plt = pyplot()
    rng = np.random.default_rng(seed)
    yaw, pitch, roll = random_attitudes(rng, samples)
    n = len(yaw)
    mag, acc = synthetic_readings(yaw, pitch, roll, rng.uniform(0, 80, n), rng.uniform(0.05, 1, n),
                                        rng.uniform(0.05, 1, n))
    c = lib.heading.process(np.clip(mag, -32768, 32767), np.clip(acc, -32768, 32767))
    f = hd.heading_float64(design, np.clip(mag, -32768, 32767), np.clip(acc, -32768, 32767))
    ok = c["status"] == 0
    err = np.abs(hd.angle_difference_deg(hd.lsb_to_deg(c["magnetic"]), f["magnetic"]))[ok]
    perr = np.maximum(np.abs(hd.lsb_to_deg(c["pitch"]) - f["pitch"]), np.abs(hd.lsb_to_deg(c["roll"]) - f["roll"]))
    tilt = f["tilt"]
    edges = np.linspace(0, 180, 37)
    idx = np.clip(np.digitize(tilt[ok], edges) - 1, 0, len(edges) - 2)
    worst = np.zeros(len(edges) - 1)
    np.maximum.at(worst, idx, err)
    # Against the true yaw of the synthetic attitude: adds the int16 rounding of the inputs
    # (an input property, the same for any implementation), which grows with pitch.
    truth = np.abs(hd.angle_difference_deg(hd.lsb_to_deg(c["magnetic"]), yaw))[ok]
    worst_truth = np.zeros(len(edges) - 1)
    np.maximum.at(worst_truth, idx, truth)

    fig, (a, t_ax, b) = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    show = rng.choice(len(err), size=min(20000, len(err)), replace=False)
    a.plot(tilt[ok][show], err[show], ".", ms=1, alpha=0.4, color="tab:blue", label="samples")
    a.step(edges[:-1], worst, where="post", color="tab:red", lw=1, label="max per 5 deg of tilt")
    if design.path == "int64":
        a.axhline(design.heading_bound_deg, color="k", ls="--", lw=0.8,
                  label=f"proven bound {design.heading_bound_deg:.5f} deg (any attitude)")
    else:   # int32 path: the bound grows with the x axis' elevation (<= tilt)
        tilts = np.linspace(0.0, 89.5, 400)
        a.plot(tilts, design.bound_deg_at_pitch(tilts), color="k", ls="--", lw=0.8,
               label="proven bound at pitch = tilt (int32 path)")
    for t, target, _ in design.targets:
        a.plot([0, t], [target, target], color="tab:green", lw=0.8)
        a.text(2, target * 1.08, f"issue target tilt <= {t:g} deg: {target} deg", fontsize=7, color="tab:green")
    a.set_yscale("log")
    a.set_ylim(1e-5, 0.5)
    a.set_ylabel("|heading C - float64|, deg")
    a.set_title(f"magnetic heading, {len(err)} random attitudes (roll to 180 deg, upside down included)",
                fontsize=10)
    a.legend(loc="lower right", fontsize=8, markerscale=6)
    t_ax.plot(tilt[ok][show], truth[show], ".", ms=1, alpha=0.4, color="tab:gray", label="samples")
    t_ax.step(edges[:-1], worst_truth, where="post", color="tab:red", lw=1, label="max per 5 deg of tilt")
    t_ax.set_yscale("log")
    t_ax.set_ylabel("|heading C - true yaw|, deg")
    t_ax.set_title("the same samples against the attitude they were made from (int16 input rounding "
                   "included; large near pitch +-90 deg)", fontsize=10)
    t_ax.legend(loc="lower right", fontsize=8, markerscale=6)
    b.plot(tilt[show], perr[show], ".", ms=1, alpha=0.4, color="tab:purple")
    b.axhline(design.tilt_bound_deg, color="k", ls="--", lw=0.8, label=f"proven bound {design.tilt_bound_deg:.5f} deg")
    b.set_yscale("log")
    b.set_ylim(1e-5, 0.05)
    b.set_xlabel("tilt (angle between body z and down), deg")
    b.set_ylabel("|pitch, roll C - float64|, deg")
    b.set_title("thesis (2-5) pitch and roll", fontsize=10)
    b.legend(loc="lower right", fontsize=8)
    b.set_xlim(0, 180)
    return save_figure(fig, Path(out_dir) / "heading_error_vs_tilt.png", dpi=120, tight=True)


def plot_repoimu_heading(out_dir, result: dict) -> Path:
    """RepoIMU TStick roll: (2-5) roll and tilt, heading vs Vicon, fixed - float64."""
    plt = pyplot()
    r = result
    a = r["arrays"]
    t = a["time"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    axes[0].plot(t, a["tilt"], lw=0.7, label="tilt")
    axes[0].plot(t, a["roll"], lw=0.7, label="(2-5) roll (folds at 90 deg)")
    axes[0].set_ylabel("deg")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title("RepoIMU TStick, full roll sequence (raw, uncalibrated sensors)", fontsize=10)
    v = r["vs_vicon"]
    axes[1].plot(t, a["err_vs_vicon"], lw=0.7, color="tab:red")
    axes[1].set_ylabel("heading - Vicon, deg")
    axes[1].set_title(f"fixed-point heading vs Vicon after a constant {v['frame_offset_deg']:.2f} deg frame offset: "
                      f"rms {v['rms_deg']:.2f}, max {v['max_abs_deg']:.2f} deg", fontsize=10)
    fv = r["fixed_vs_float"]
    axes[2].plot(t, a["diff"] * 1000.0, ".", ms=1, color="tab:blue")
    for sign in (1, -1):
        axes[2].axhline(sign * fv["bound_deg"] * 1000.0, color="k", ls="--", lw=0.8)
    axes[2].set_ylabel("fixed - float64, mdeg")
    axes[2].set_xlabel("time, s")
    axes[2].set_title(f"every sample: max |fixed - float64| {fv['max_abs_deg'] * 1000:.2f} mdeg, "
                      f"bound {fv['bound_deg'] * 1000:.2f} mdeg (dashed)", fontsize=10)
    return save_figure(fig, Path(out_dir) / "repoimu_heading.png", dpi=120, tight=True)


def write_heading_plots(out_dir, lib, heading_design, repoimu: dict | None = None) -> list[Path]:
    """The three figures; the RepoIMU one only when its check result (pipeline.repoimu_check) is given."""
    paths = [plot_atan2_error(out_dir, lib), plot_heading_error_vs_tilt(out_dir, lib, heading_design)]
    if repoimu is not None:
        paths.append(plot_repoimu_heading(out_dir, repoimu))
    return paths
