"""Emit `<prefix>_compass_step()`: the whole per-sample chain of the thesis's firmware
for one magnetometer and one accelerometer sample set:

    filters (per axis, per the spec's chains) -> per-sensor calibration (magnetometer:
    the `cal` argument; accelerometer: installed in the state) -> mounting rotation (in
    each sensor's axes) -> axis maps, tilt compensation and heading -> declination (the
    last two inside the heading kernel)

The C is templates/compass.*.in; the chains come from the design. The accelerometer
calibration and the alignment are installed by two setters that check them
(<prefix>_frame_check) and keep a copy in the state, so the step's own signature is the
same as before they existed.
"""
from __future__ import annotations

from . import cfmt
from .kernel import EmittedKernel, FilterApi
from .render import render


def emit_compass(design, prefix: str, spec_name: str) -> EmittedKernel:
    base = f"{prefix}_compass"
    state_t, out_t = f"{base}_state_t", f"{base}_output_t"
    cal_t, heading_t = f"{prefix}_cal_params_t", f"{prefix}_heading_t"
    sensors = (("mag", design.mag_filters), ("accel", design.accel_filters))
    used = sorted({f for _, chain in sensors for f in chain})

    members = [f"{FilterApi(prefix, f).state_type} {sensor}_{f}[3];" for sensor, chain in sensors for f in chain]
    has_filters = bool(members)
    if not has_filters:
        members = ["uint32_t unused; /* no filters in either chain */"]
    init_sig = f"void {base}_init({state_t} *state)"
    step_sig = (f"uint8_t {base}_step({state_t} *state, const {cal_t} *cal, const int16_t mag[3], "
                f"const int16_t accel[3], {out_t} *out)")
    process_sig = (f"void {base}_process({state_t} *state, const {cal_t} *cal, const int16_t *mag, "
                   f"const int16_t *accel, {out_t} *out, uint32_t count)")
    set_accel_sig = f"uint8_t {base}_set_accel_cal({state_t} *state, const {cal_t} *accel_cal)"
    set_alignment_sig = f"uint8_t {base}_set_alignment({state_t} *state, const {cal_t} *alignment)"

    chains = "\n".join(f"  {sensor}: {' -> '.join(chain) if chain else '(none)'}" for sensor, chain in sensors)
    doc = f"""\
{base}: one step of the compass firmware loop (thesis, "Firmware flow"): per-axis filters, per-sensor calibration, mounting rotation, tilt compensation, heading, declination.

Frames (docs/frames.md): sensor axes -> per-sensor calibration -> axis map and mounting rotation -> body frame -> heading. mag[] and accel[] are raw int16 samples in sensor axes, at the scale the filters and calibrations were designed for; the filters and both calibrations work in sensor axes; {prefix}_heading applies the spec's axis maps (sensor axes to body axes, x forward, y right, z down); the mounting rotation R (body = R (axis map) sensor) is applied in each sensor's axes before that, as P^T R P, which is the same.

Filter chains (applied to each of the three axes, in order):

{chains}

cal: the magnetometer calibration ({cal_t}), e.g. loaded from flash and checked with {prefix}_frame_check(cal, {prefix.upper()}_FRAME_MAG) (or {prefix}_cal_params_check), or {prefix}_cal_params_identity() when never calibrated (thesis: defaults when never calibrated). The accelerometer calibration and the mounting alignment are installed once with {base}_set_accel_cal and {base}_set_alignment (after {base}_init, which resets both to the identity): each is checked ({prefix}_frame_check) and copied into the state; a struct that fails the check is refused (its status returned, the installed one kept).

Output ({out_t}): mag_filtered and accel_filtered (sensor axes, after the filters); mag_corrected and accel_corrected (sensor axes, after each sensor's calibration and the mounting rotation: what {prefix}_heading receives); {heading_t} (magnetic and true heading as binary angles, 65536 = 360 degrees; pitch and roll). Returns the heading status ({prefix.upper()}_HEADING_OK when defined).

Error: the chain composes kernels whose bounds are stated in their headers and manifest.json (filters in LSB of each axis, each correction 0.5 LSB against its stored parameters, heading in degrees for the vectors it receives). Cost: the accelerometer calibration and the alignment are one {prefix}_cal_correct each per sensor, skipped while they are the identity.

State: {state_t}, one filter state per axis and filter, the installed accelerometer calibration and the alignment in both sensors' axes. Call {base}_init() first. Any state content (corrupted RAM) gives defined behaviour."""

    header_body = render("compass.h.in", prefix, members=members, state_type=state_t, heading_type=heading_t,
                         cal_type=cal_t, output_type=out_t, init=init_sig, set_accel_cal=set_accel_sig,
                         set_alignment=set_alignment_sig, step=step_sig, process=process_sig)
    includes = ["<stdint.h>"] + [f'"{FilterApi(prefix, f).base}.h"' for f in used] + [
        f'"{prefix}_cal.h"', f'"{prefix}_frame.h"', f'"{prefix}_heading.h"']
    header_name = f"{base}.h"
    header = cfmt.header("compass", prefix, spec_name, doc, includes, header_body)

    def steps(sensor: str, chain) -> list[str]:
        return [f"v = {FilterApi(prefix, f).base}_step(&state->{sensor}_{f}[axis], v);" for f in chain]

    if has_filters:
        init_body = ["uint32_t axis;", "for (axis = 0u; axis < 3u; axis++) {"]
        init_body += [f"    {FilterApi(prefix, f).base}_init(&state->{sensor}_{f}[axis]);"
                      for sensor, chain in sensors for f in chain]
        init_body.append("}")
    else:
        init_body = ["state->unused = 0u;"]
    source_body = render("compass.c.in", prefix, init=init_sig, init_body=init_body, state_type=state_t,
                         cal_type=cal_t, output_type=out_t,
                         mag_steps=steps("mag", design.mag_filters), accel_steps=steps("accel", design.accel_filters),
                         set_accel_cal=set_accel_sig, set_alignment=set_alignment_sig, step=step_sig,
                         process=process_sig)
    source = cfmt.source(spec_name, f"{base}: see {header_name}.", [f'"{header_name}"'], source_body)
    manifest = {
        "kind": "compass",
        "c": {
            "header": header_name,
            "init": init_sig,
            "step": step_sig,
            "process": process_sig,
            "set_accel_cal": set_accel_sig,
            "set_alignment": set_alignment_sig,
            "cdef": [f"typedef struct {{ ...; }} {state_t};",
                     f"typedef struct {{ int16_t mag_filtered[3]; int16_t mag_corrected[3]; "
                     f"int16_t accel_filtered[3]; int16_t accel_corrected[3]; {heading_t} heading; ...; }} {out_t};",
                     f"{init_sig};", f"{set_accel_sig};", f"{set_alignment_sig};", f"{step_sig};",
                     f"{process_sig};"],
        },
        "chains": {"mag": list(design.mag_filters), "accel": list(design.accel_filters)},
        "frames": ["sensor axes", "per-sensor calibration", "axis map and mounting rotation", "body frame",
                   "heading"],
        "input": {"mag": "int16_t[3] raw, sensor axes", "accel": "int16_t[3] raw, sensor axes",
                  "cal": f"{cal_t} magnetometer calibration (checked by the caller)",
                  "accel_cal": f"{cal_t} installed by {base}_set_accel_cal (checked there)",
                  "alignment": f"{cal_t} installed by {base}_set_alignment (checked there)"},
        "output": {"type": out_t, "heading": "binary angle, 65536 = 360 degrees"},
    }
    return EmittedKernel("compass", {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)
