"""Emit <prefix>_frame (from sensor axes to the body frame: which calibration struct may be
used for what, and the mounting alignment in each sensor's axes) from a
design.frame.FrameDesign. The C is templates/frame.*.in; the design supplies the kinds,
the spec's limits and the conjugation by the axis maps."""
from __future__ import annotations

from ..design.frame import (ALIGNMENT_SHIFT, CROSS_BITS, KIND_METHODS, ORTHO_ONE, ORTHO_TOL, ROT_ENTRY_MAX,
                            conjugation)
from . import cfmt
from .common_c import fixed_header_name
from .kernel import EmittedKernel, threshold
from .render import render


def frame_signatures(prefix: str) -> dict:
    cal = f"{prefix}_cal_params_t"
    return {
        "check": f"uint8_t {prefix}_frame_check(const {cal} *params, uint8_t kind)",
        "alignment_sensor": f"void {prefix}_frame_alignment_sensor(const {cal} *alignment, uint8_t sensor, "
                            f"{cal} *out)",
        "is_identity": f"uint8_t {prefix}_frame_is_identity(const {cal} *params)",
    }


def _methods(prefix: str, kind: str) -> list[str]:
    """`mask = ` the bits of a kind's methods, one line per method."""
    bits = [f"((uint32_t)1u << {prefix.upper()}_CAL_METHOD_{m.upper()})" for m in KIND_METHODS[kind]]
    return [f"mask = {bits[0]}"] + [f"       | {b}" for b in bits[1:-1]] + [f"       | {bits[-1]};"]


def _conjugation(axis_map, prefix: str) -> list[str]:
    return [f"out->matrix[{dst}] = {prefix}_frame_signed(r[{src}], {sign});"
            for dst, src, sign in conjugation(axis_map)]


def emit_frame(design, prefix: str, spec_name: str) -> EmittedKernel:
    base = f"{prefix}_frame"
    header_name = f"{base}.h"
    a = design.accel
    n = cfmt.number
    P = prefix.upper()
    doc = f"""\
{base}: from sensor axes to the body frame (docs/frames.md). The magnetometer calibration, the accelerometer calibration and the mounting alignment are all a {prefix}_cal_params_t (version, CRC-32, ranges: {prefix}_cal.h), told apart by the method code; {base}_check accepts a struct for one use only, and {base}_alignment_sensor gives the mounting rotation in each sensor's axes.

  sensor axes -> per-sensor calibration -> axis map and mounting rotation -> body frame -> heading

Per-sensor calibration (sensor axes): corrected = M (raw - offset), {prefix}_cal_correct. Magnetometer: hard and soft iron (methods identity, min/max, ellipse, ellipsoid, sphere). Accelerometer: offset, gain and cross-axis per axis, M symmetric (identity, six-position, tumble; compassgen calibrate --sensor accel).

Axis map P (compile time, the spec's [heading]): body axis i = sign * sensor axis; magnetometer {', '.join(design.mag_map.axes)}, accelerometer {', '.join(design.accel_map.axes)}. Mounting rotation R (run time): body = R (P v), R in Q14 (method alignment, shift 1, offset 0), one R for both sensors: the step applies P^T R P to each sensor before the heading's axis map, which is R after it.

{P}_FRAME_ACCEL limits (spec [accelerometer]): every gain within {n(100 * a.max_gain_error)} % of {a.corrected_counts_per_g} / {n(a.counts_per_g)} = {n(design.nominal_gain)} (corrected counts per raw count), every cross-axis term at most {n(100 * a.max_cross_axis)} % of its row's gain; an identity struct (never calibrated) is accepted as it is. {P}_FRAME_ALIGNMENT: a rotation within the rounding of Q14 entries (columns orthonormal within 2^-13, det > 0), at most {n(a.max_alignment_deg)} deg (plus the rounding of the Q14 trace: 1.5 LSB). Integer arithmetic only, every intermediate bounded: uint32 gains and cross-axis products (< 2^31), int32 dot products (< 2^31), int64 determinant.

No state; reentrant."""
    sig = frame_signatures(prefix)
    header_body = render("frame.h.in", prefix, kind_mag=design.kinds["MAG"], kind_accel=design.kinds["ACCEL"],
                         kind_alignment=design.kinds["ALIGNMENT"])
    header = cfmt.header("frame", prefix, spec_name, doc, ["<stdint.h>", f'"{prefix}_cal.h"'], header_body)
    source_body = render(
        "frame.c.in", prefix, mag_methods=_methods(prefix, "MAG"), accel_methods=_methods(prefix, "ACCEL"),
        alignment_methods=_methods(prefix, "ALIGNMENT"), gain_lo=design.gain_lo, gain_hi=design.gain_hi,
        cross_q=design.cross_q, cross_bits=CROSS_BITS, entry_max=ROT_ENTRY_MAX, ortho_one=ORTHO_ONE,
        ortho_tol=ORTHO_TOL, trace_min=design.trace_min, alignment_shift=ALIGNMENT_SHIFT,
        mag_axes=", ".join(design.mag_map.axes), accel_axes=", ".join(design.accel_map.axes),
        mag_conjugation=_conjugation(design.mag_map, prefix), accel_conjugation=_conjugation(design.accel_map, prefix))
    source = cfmt.source(spec_name, f"{base}: see {header_name}.", [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'],
                         source_body)
    manifest = {
        "kind": "frame",
        "c": {"header": header_name, **sig,
              "cdef": [f"#define {P}_FRAME_{k} ..." for k in design.kinds] + [f"{s};" for s in sig.values()]},
        "kinds": {k: {"value": v, "methods": list(KIND_METHODS[k])} for k, v in design.kinds.items()},
        "axis_maps": {"mag": list(design.mag_map.axes), "accel": list(design.accel_map.axes)},
        "accelerometer_limits": {"nominal_gain": float(n(design.nominal_gain)), "gain_lo": design.gain_lo,
                                 "gain_hi": design.gain_hi, "max_gain_error": a.max_gain_error,
                                 "cross_q16": design.cross_q, "max_cross_axis": a.max_cross_axis},
        "alignment_limits": {"format": "Q14 (shift 1), offset 0", "entry_max": ROT_ENTRY_MAX,
                             "orthonormality_tolerance_q28": ORTHO_TOL, "trace_min_q14": design.trace_min,
                             "max_alignment_deg": a.max_alignment_deg},
        "proofs": design.proofs(),
        "thresholds": {
            "gain": threshold([design.gain_lo, design.gain_hi], "an accelerometer gain d 2^shift outside [values] is "
                              "ERR_RANGE"),
            "entry": threshold([-ROT_ENTRY_MAX, ROT_ENTRY_MAX], "an alignment entry outside [values] is ERR_RANGE "
                               "(and clamped to it for the products)"),
            "orthonormality": threshold([-ORTHO_TOL, ORTHO_TOL], "an alignment whose column products miss their "
                                        "target by more than value is ERR_RANGE"),
            "trace": threshold([design.trace_min], "an alignment whose trace is below value is ERR_RANGE"),
        },
    }
    return EmittedKernel("frame", {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)
