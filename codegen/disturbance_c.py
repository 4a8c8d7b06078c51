"""Emit <prefix>_disturbance (magnetic disturbance detection: field magnitude and inclination
against a reference, smoothed, with hysteresis and a minimum duration) from a
design.disturbance.DisturbanceDesign. The C is templates/disturbance.*.in; the axis maps,
thresholds and durations come from the design."""
from __future__ import annotations

from ..design.disturbance import (INCLINATION_UNKNOWN, LEARN_INCL_MAX, LEARN_MAX, LEARN_SUM_MAX, NORM_MAX,
                                  REDUCED_BITS, RIGHT_ANGLE)
from ..design.fixedpoint import LSB_DEG
from . import cfmt
from .atan2_c import atan2_names
from .common_c import fixed_header_name
from .heading_c import remap_lines
from .kernel import EmittedKernel, threshold
from .render import render


def disturbance_thresholds(design) -> dict:
    """The constants the detector's C compares against (manifest "thresholds")."""
    k = design.shift
    return {
        "average": threshold([-design.average_limit, design.average_limit],
                             "an average outside [values] (only a corrupted state) is clamped to it before the update"),
        "known_inclination": threshold([-RIGHT_ANGLE, RIGHT_ANGLE], "an inclination reference outside [values] is "
                                       "unknown: only the field decides"),
        "inclination_enter": threshold([design.inclination_enter_lsb << k], "a smoothed inclination deviation "
                                       "(times 2^k) beyond value is BAD"),
        "inclination_release": threshold([design.inclination_release_lsb << k], "a smoothed inclination deviation "
                                         "(times 2^k) within value is GOOD"),
        "reduce": threshold([1 << REDUCED_BITS], "the dot and cross products are reduced to 15 bits when the "
                            "largest magnitude has more", "bit_length"),
        "learn_counters": threshold([LEARN_MAX], "a learning with more than value samples left, or value taken "
                                    "(only a corrupted state), ends"),
        "learn_sums": threshold([LEARN_SUM_MAX], "a learning whose field or gravity sum is above value (only a "
                                "corrupted state) ends"),
        "learn_inclination": threshold([-LEARN_INCL_MAX, LEARN_INCL_MAX], "a learning whose inclination sum is "
                                       "outside [values] (only a corrupted state) ends"),
        "learn_means": threshold([65535, 2 * RIGHT_ANGLE], "the means of a learning are clamped to the reference "
                                 "ranges (only an inconsistent, corrupted sum reaches them)"),
    }


def disturbance_names(prefix: str) -> dict:
    base = f"{prefix}_disturbance"
    state, out = f"{base}_state_t", f"{base}_t"
    return {
        "base": base, "state_type": state, "out_type": out,
        "init": f"void {base}_init({state} *state)",
        "set_reference": (f"void {base}_set_reference({state} *state, uint16_t field, uint16_t gravity, "
                          f"int16_t inclination)"),
        "learn": f"void {base}_learn({state} *state, uint16_t samples)",
        "update": (f"uint8_t {base}_update({state} *state, const int16_t mag[3], const int16_t accel[3], "
                   f"{out} *out)"),
        "process": (f"void {base}_process({state} *state, const int16_t *mag, const int16_t *accel, {out} *out, "
                    f"uint32_t count)"),
    }


def flag_macro(prefix: str, name: str) -> str:
    return f"{prefix}_disturbance_{name}".upper()


def _doc(design, names: dict, prefix: str) -> str:
    s, fs = design.spec, design.sample_rate_hz
    flags = "\n".join(f"  {flag_macro(prefix, k)} (0x{v:02X}): {design.flag_text[k]}" for k, v in design.flags.items())
    incl = ("unknown: the inclination check is off until set or learned" if design.inclination_ref == INCLINATION_UNKNOWN
            else f"{design.inclination_ref} LSB = {design.inclination_ref * LSB_DEG:.3f} deg ({design.inclination_source})")
    return f"""\
{names['base']}: magnetic disturbance detection. Is the field the magnetometer sees the Earth's? A magnet, a motor or a steel desk changes the field's magnitude |B| and its inclination (the angle of the field below the horizontal plane, which the accelerometer's gravity gives); a heading computed from such a field is wrong whatever its status.

Per sample: |B| = round(sqrt(|mag|^2)), |a| = round(sqrt(|accel|^2)), inclination = atan2(m . d, |m x d|) (m the field, d = -accel the down vector, both in body axes: magnetometer {', '.join(design.mag_map.axes)}, accelerometer {', '.join(design.accel_map.axes)}). Against the reference (|B0|, |a0|, I0): the deviations |B| - |B0| and, while the accelerometer measures gravity (||a| - |a0|| <= {cfmt.number(s.accel_tolerance)} |a0|) and I0 is known, I - I0; each smoothed by a one-pole average over 2^{design.shift} = {1 << design.shift} samples ({(1 << design.shift) / fs:.3f} s at {cfmt.number(fs)} Hz). A sample is bad when a smoothed deviation exceeds its tolerance (|B|: {cfmt.number(s.field_tolerance)} |B0|, inclination: {cfmt.number(s.inclination_tolerance_deg)} deg = {design.inclination_enter_lsb} LSB), good when both are within {cfmt.number(s.release_ratio)} of them ({cfmt.number(s.field_tolerance * s.release_ratio)} |B0|, {design.inclination_release_lsb} LSB; an unjudged inclination is not good). DISTURBED after {design.enter_samples} bad samples in a row ({design.enter_samples / fs:.3f} s), until {design.release_samples} good samples in a row ({design.release_samples / fs:.3f} s).

Reference at init: |B0| = {design.field_ref} counts (the calibrated field's radius), |a0| = {design.gravity_ref} counts, I0 = {incl}. {names['base']}_set_reference() replaces it (e.g. from {prefix}_wmm_table_lookup's inclination and intensity); {names['base']}_learn(n) measures it: the means of the next n samples with non-zero vectors (do it during the calibration turn, after the calibration is in use).

Flags (out->flags, the return value):
{flags}

Arithmetic: every intermediate proven in range (manifest.json "ranges"): squares of int16 components <= 2^30 and their sums < 2^32 (uint32); dot and cross products exact (int32 products, int64 sums), then truncated together to 15 bits for the angle; averages clamped to +-2^16 2^{design.shift}; threshold products < 2^32; learning sums of at most {LEARN_MAX} samples. |B| and |a| are exact to 1/2 count; the inclination is within {design.inclination_bound_lsb:.3f} LSB = {design.inclination_bound_lsb * LSB_DEG:.4f} deg of the float64 angle whenever max(|m . d|, |m x d|) >= 2^14 (e.g. both vectors >= 128 counts). A corrupted state still gives defined behaviour (averages clamped, counters saturating, a learning out of range ends).

State: {names['state_type']}. Call {names['base']}_init() first."""


def emit_disturbance(design, prefix: str, spec_name: str) -> EmittedKernel:
    names = disturbance_names(prefix)
    base = names["base"]
    header_name = f"{base}.h"
    flags = {k: flag_macro(prefix, k) for k in design.flags}
    flag_defines = [f"#define {flags[k]} 0x{v:02X}u" for k, v in design.flags.items()]
    incl_ref = design.inclination_ref
    header_body = render(
        "disturbance.h.in", prefix, flag_defines=flag_defines,
        shift_define=([f"#define {prefix.upper()}_DISTURBANCE_SHIFT {design.shift}u   /* one-pole average over "
                       f"2^shift samples */"] if design.shift else []),
        enter_samples=design.enter_samples, release_samples=design.release_samples, hold_samples=design.hold_samples,
        state_type=names["state_type"], out_type=names["out_type"], field_ref=design.field_ref,
        gravity_ref=design.gravity_ref,
        inclination_ref="unknown" if incl_ref == INCLINATION_UNKNOWN else f"{incl_ref} LSB",
        init=names["init"], set_reference=names["set_reference"], learn=names["learn"], update=names["update"],
        process=names["process"])
    header = cfmt.header("disturbance", prefix, spec_name, _doc(design, names, prefix),
                         ["<stdint.h>"], header_body)
    k = design.shift
    value_body = f"return {prefix}_round_shift(v, {prefix.upper()}_DISTURBANCE_SHIFT);" if k else "return v;"
    source_body = render(
        "disturbance.c.in", prefix, base=base, state_type=names["state_type"], value_body=value_body,
        average_limit=design.average_limit, average_scale=1 << k,
        remap_field=remap_lines("m", "mag", design.mag_map, negate=False),
        remap_down=remap_lines("d", "acc", design.accel_map, negate=True),
        atan2_32=f"{atan2_names(prefix)['base']}_32",
        set_reference=names["set_reference"], init=names["init"], learn=names["learn"], update=names["update"],
        process=names["process"], field_enter_q16=design.field_enter_q16, field_release_q16=design.field_release_q16,
        accel_tolerance_q16=design.accel_tolerance_q16, field_ref=design.field_ref, gravity_ref=design.gravity_ref,
        inclination_ref_c=(f"(int16_t){prefix.upper()}_DISTURBANCE_INCLINATION_UNKNOWN"
                           if incl_ref == INCLINATION_UNKNOWN else cfmt.int_literal(incl_ref)),
        learn_max=LEARN_MAX, learn_field_max=LEARN_SUM_MAX, learn_incl_max=LEARN_INCL_MAX, norm_max=NORM_MAX,
        incl_enter=design.inclination_enter_lsb << k, incl_release=design.inclination_release_lsb << k,
        **{f"flag_{name.lower()}": macro for name, macro in flags.items()})
    source = cfmt.source(spec_name, f"{base}: see {header_name}.",
                         [f'"{header_name}"', f'"{atan2_names(prefix)["base"]}.h"', f'"{fixed_header_name(prefix)}"'],
                         source_body)
    out_fields = ("uint16_t field; uint16_t gravity; int16_t inclination; int32_t field_deviation; "
                  "int32_t inclination_deviation; uint8_t flags;")
    manifest = {
        "kind": "disturbance",
        "c": {
            "header": header_name,
            "state_type": names["state_type"],
            "result_type": names["out_type"],
            **{key: names[key] for key in ("init", "set_reference", "learn", "update", "process")},
            "flags": {k: {"macro": flags[k], "value": v, "meaning": design.flag_text[k]} for k, v in design.flags.items()},
            "cdef": ([f"#define {flags[k]} ..." for k in design.flags]
                     + [f"typedef struct {{ ...; }} {names['state_type']};",
                        f"typedef struct {{ {out_fields} ...; }} {names['out_type']};"]
                     + [f"{names[key]};" for key in ("init", "set_reference", "learn", "update", "process")]),
        },
        "parameters": {
            "field_tolerance": design.spec.field_tolerance, "inclination_tolerance_deg": design.spec.inclination_tolerance_deg,
            "release_ratio": design.spec.release_ratio, "shift": k, "enter_samples": design.enter_samples,
            "release_samples": design.release_samples, "hold_samples": design.hold_samples,
            "accel_tolerance": design.spec.accel_tolerance,
            "q16": {"field_enter": design.field_enter_q16, "field_release": design.field_release_q16,
                    "accel_tolerance": design.accel_tolerance_q16},
            "inclination_lsb": {"enter": design.inclination_enter_lsb, "release": design.inclination_release_lsb},
        },
        "reference": {"field_counts": design.field_ref, "gravity_counts": design.gravity_ref,
                      "inclination_lsb": None if incl_ref == INCLINATION_UNKNOWN else incl_ref,
                      "inclination_source": design.inclination_source},
        "ranges": design.ranges,
        "thresholds": disturbance_thresholds(design),
        "error_bound": {"field_counts": 0.5, "gravity_counts": 0.5,
                        "inclination_lsb": float(cfmt.number(design.inclination_bound_lsb)),
                        "inclination_valid_for": "max(|m . d|, |m x d|_inf) >= 2^14"},
        "input": {"mag": "int16_t[3] calibrated, sensor axes", "accel": "int16_t[3] filtered, sensor axes"},
    }
    return EmittedKernel("disturbance", {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)
