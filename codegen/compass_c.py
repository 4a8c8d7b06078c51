"""Emit `<prefix>_compass_step()`: the whole per-sample chain of the thesis's firmware
for one magnetometer and one accelerometer sample set:

    filters (per axis, per the spec's chains) -> per-sensor calibration (magnetometer:
    the `cal` argument, a struct that fails its check is refused; accelerometer:
    installed in the state) -> mounting rotation (in each sensor's axes) -> axis maps,
    tilt compensation and heading -> declination (the last two inside the heading
    kernel) -> tilt check -> disturbance check (and the hold of the last trusted
    heading) -> the status word

The C is templates/compass*.in; the chains, the settling length, the tilt limit and the
status bits come from the design (design/compass.py). The accelerometer calibration and
the alignment are installed by two setters that check them (<prefix>_frame_check) and
keep a copy in the state, so the step's own signature is the same as before they existed.
"""
from __future__ import annotations

from . import cfmt
from .common_c import fixed_header_name
from .disturbance_c import disturbance_names
from .kernel import EmittedKernel, FilterApi
from .render import render


def status_macro(prefix: str, name: str) -> str:
    return f"{prefix}_compass_{name}".upper()


def _tilt(design, prefix: str) -> tuple[str, list[str]]:
    """The tilt function and its call, or nothing when the spec's limit is 180 deg."""
    if not design.tilt_check:
        return "", []
    axis, sign = design.down_z
    down_z = f"(int32_t)accel[{axis}]" if sign > 0 else f"-(int32_t)accel[{axis}]"
    rule = ("tilted = ((dz < 0) && (lhs > rhs)) ? 1u : 0u;   /* beyond 90 deg: pointing down and steeper */"
            if design.tilt_cos_negative else "tilted = ((dz < 0) || (lhs < rhs)) ? 1u : 0u;")
    function = render("compass_tilt.c.in", prefix, max_tilt=cfmt.number(design.max_tilt_deg),
                      cos2_q16=design.tilt_cos2_q16, down_z=down_z, tilt_rule=rule)
    call = [f"if (compass_tilted(out->accel_corrected) != 0u) {{", f"    status |= {status_macro(prefix, 'TILT')};", "}"]
    return function, call


def emit_compass(design, prefix: str, spec_name: str) -> EmittedKernel:
    base = f"{prefix}_compass"
    state_t, out_t = f"{base}_state_t", f"{base}_output_t"
    cal_t, heading_t = f"{prefix}_cal_params_t", f"{prefix}_heading_t"
    sensors = (("mag", design.mag_filters), ("accel", design.accel_filters))
    used = sorted({f for _, chain in sensors for f in chain})
    bits = design.status_bits
    hold = design.disturbance and design.hold_samples > 0
    dist = disturbance_names(prefix) if design.disturbance else None
    periodic = design.period > 1     # the stages after the filters run once a block

    members = [f"{FilterApi(prefix, f).state_type} {sensor}_{f}[3];" for sensor, chain in sensors for f in chain]
    has_filters = bool(members)
    extra_members = [f"{dist['state_type']} disturbance;"] if dist else []
    if periodic:
        extra_members += [f"{out_t} last;   /* the last evaluated step's output, repeated until the next */"]
    if hold:
        extra_members += ["uint32_t hold_count;      /* evaluations the held heading has been reported */",
                          "uint16_t held_magnetic;   /* the last trusted magnetic heading */",
                          "uint8_t held_valid;"]
    init_sig = f"void {base}_init({state_t} *state)"
    step_sig = (f"uint16_t {base}_step({state_t} *state, const {cal_t} *cal, const int16_t mag[3], "
                f"const int16_t accel[3], {out_t} *out)")
    process_sig = (f"void {base}_process({state_t} *state, const {cal_t} *cal, const int16_t *mag, "
                   f"const int16_t *accel, {out_t} *out, uint32_t count)")
    reference_sigs = ({"set_reference": (f"void {base}_set_reference({state_t} *state, uint16_t field, "
                                         f"uint16_t gravity, int16_t inclination)"),
                       "learn_reference": f"void {base}_learn_reference({state_t} *state, uint16_t samples)"}
                      if dist else {})
    set_accel_sig = f"uint8_t {base}_set_accel_cal({state_t} *state, const {cal_t} *accel_cal)"
    set_alignment_sig = f"uint8_t {base}_set_alignment({state_t} *state, const {cal_t} *alignment)"

    chains = "\n".join(f"  {sensor}: {' -> '.join(chain) if chain else '(none)'}" for sensor, chain in sensors)
    settle = " + ".join(f"{n} ({what})" for what, n in design.settle_terms) or "0 (no filters)"
    bit_doc = "\n".join(f"  {status_macro(prefix, k)} (0x{v:02X}): {design.status_text[k]}" for k, v in bits.items())
    tilt_doc = (f"TILT is set beyond {cfmt.number(design.max_tilt_deg)} deg (compass.max_tilt_deg; the heading itself "
                f"is valid at any attitude). " if design.tilt_check else "")
    hold_doc = (f"While DISTURBED the heading fields hold the last trusted magnetic heading (plus the declination in "
                f"use) for at most {design.hold_samples} {'evaluations' if periodic else 'steps'}, with HELD set; "
                f"trusted is a step with status OK whose deviations are within their tolerances. " if hold else "")
    period_doc = (f"Evaluation: both chains end in a block filter of {design.period} samples, whose outputs are new only "
                  f"at a block's last sample (and at every sample of the first block). Only those steps run the "
                  f"stages after the filters (calibration, heading, tilt and disturbance checks); every other step "
                  f"returns the last evaluated step's output unchanged (kept in the state): the same inputs would "
                  f"give the same output (after a corrupted state, the stored bytes as they are, for at most "
                  f"{design.period - 1} steps). The disturbance check's durations and the hold count evaluations "
                  f"(one every {design.period} steps). A calibration struct changed between blocks takes effect at "
                  f"the next block.\n\n" if periodic else "")
    doc = f"""\
{base}: one step of the compass firmware loop (thesis, "Firmware flow"): per-axis filters, per-sensor calibration, mounting rotation, tilt compensation, heading, declination{', magnetic disturbance detection' if dist else ''}, and a status word that says whether the heading can be trusted.

Frames (docs/frames.md): sensor axes -> per-sensor calibration -> axis map and mounting rotation -> body frame -> heading. mag[] and accel[] are raw int16 samples in sensor axes, at the scale the filters and calibrations were designed for; the filters and both calibrations work in sensor axes; {prefix}_heading applies the spec's axis maps (sensor axes to body axes, x forward, y right, z down); the mounting rotation R (body = R (axis map) sensor) is applied in each sensor's axes before that, as P^T R P, which is the same.

Filter chains (applied to each of the three axes, in order):

{chains}

cal: the magnetometer calibration ({cal_t}), e.g. loaded from flash, or {prefix}_cal_params_identity() when never calibrated (thesis: defaults when never calibrated). The step checks the struct itself ({prefix}_cal_params_check) on its first use and again whenever its checksum field changes (so a re-sealed struct is checked again; the CRC is not recomputed every step): a struct that fails is not applied (the field is used uncorrected) and every step reports CAL_INVALID. The accelerometer calibration and the mounting alignment are installed once with {base}_set_accel_cal and {base}_set_alignment (after {base}_init, which resets both to the identity): each is checked ({prefix}_frame_check) and copied into the state; a struct that fails the check is refused (its status returned, the installed one kept).

Output ({out_t}): mag_filtered and accel_filtered (sensor axes, after the filters); mag_corrected and accel_corrected (sensor axes, after each sensor's calibration and the mounting rotation: what {prefix}_heading, the tilt check and the disturbance check receive); {heading_t} (magnetic and true heading as binary angles, 65536 = 360 degrees; pitch and roll; the heading kernel's own status){', the disturbance measurements' if dist else ''} and the status word.

Status word (returned and in out->status): {status_macro(prefix, 'OK')} (0) only when the step stands behind the heading; otherwise the bits say why:

{bit_doc}

{period_doc}Settling: {base}_init() starts the filters from empty windows (from zero for FIR and IIR); the first {design.settle_samples} steps carry NOT_SETTLED: {settle}. {tilt_doc}{hold_doc}

Error: the chain composes kernels whose bounds are stated in their headers and manifest.json (filters in LSB of each axis, each correction 0.5 LSB against its stored parameters, heading in degrees for the vectors it receives). Cost: the accelerometer calibration and the alignment are one {prefix}_cal_correct each per sensor, skipped while they are the identity.

State: {state_t}, one filter state per axis and filter, the settling count, the calibration check, the installed accelerometer calibration and the alignment in both sensors' axes{', the disturbance detector' if dist else ''}{' and the held heading' if hold else ''}. Call {base}_init() first. Any state content (corrupted RAM) gives defined behaviour."""

    status_defines = [f"#define {status_macro(prefix, k)} 0x{v:02X}u" for k, v in bits.items()]
    output_members = [f"{dist['out_type']} disturbance;"] if dist else []
    learn_unit = (f"evaluations (every step of the first block, then one every {prefix.upper()}_COMPASS_PERIOD steps)"
                  if periodic else "steps")
    reference_decl = (render("compass_reference.h.in", prefix, learn_unit=learn_unit, **reference_sigs)
                      if dist else [])
    header_body = render("compass.h.in", prefix, status_defines=status_defines, settle_doc=settle,
                         settle_samples=design.settle_samples, period=design.period, members=members or ["/* no filters in either chain */"],
                         hold_members=extra_members, state_type=state_t, heading_type=heading_t, cal_type=cal_t,
                         output_members=output_members, output_type=out_t,
                         init_doc=", the disturbance detector (the spec's reference)" if dist else "",
                         init=init_sig, set_accel_cal=set_accel_sig, set_alignment=set_alignment_sig,
                         step=step_sig, process=process_sig, reference_declarations=reference_decl)
    includes = ["<stdint.h>"] + [f'"{FilterApi(prefix, f).base}.h"' for f in used] + [
        f'"{prefix}_cal.h"', f'"{prefix}_frame.h"', f'"{prefix}_heading.h"'] + ([f'"{dist["base"]}.h"'] if dist else [])
    header_name = f"{base}.h"
    header = cfmt.header("compass", prefix, spec_name, doc, includes, header_body)

    def steps(sensor: str, chain) -> list[str]:
        lines = [f"v = {FilterApi(prefix, f).base}_step(&state->{sensor}_{f}[axis], v);" for f in chain]
        if periodic:   # both chains end in a block filter: a new output only when it says so
            lines.append(f"fresh |= {FilterApi(prefix, chain[-1]).base}_fresh(&state->{sensor}_{chain[-1]}[axis]);")
        return lines

    init_body = []
    if has_filters:
        init_body = ["uint32_t axis;", "for (axis = 0u; axis < 3u; axis++) {"]
        init_body += [f"    {FilterApi(prefix, f).base}_init(&state->{sensor}_{f}[axis]);"
                      for sensor, chain in sensors for f in chain]
        init_body.append("}")
    hold_init = []
    if periodic:
        # what the step repeats before its first evaluation (none: the first step evaluates)
        init_body = [f"static const {out_t} zero_output = {{0}};", *init_body]
        hold_init.append("state->last = zero_output;")
    if dist:
        hold_init.append(f"{dist['base']}_init(&state->disturbance);")
    if hold:
        hold_init += ["state->hold_count = 0u;", "state->held_magnetic = 0u;", "state->held_valid = 0u;"]
    tilt_function, tilt_call = _tilt(design, prefix)
    disturbance_block = []
    if dist:
        disturbance_block = render(
            "compass_disturbance.c.in", prefix,
            hold=render("compass_hold.c.in", prefix) if hold else [],
            trust=render("compass_trust.c.in", prefix) if hold else ["/* disturbance.hold_s = 0: nothing held */"])
    settle_check = ([f"if (state->samples < {prefix.upper()}_COMPASS_SETTLE_SAMPLES) {{",
                     "    state->samples = state->samples + 1u;",
                     f"    status |= {status_macro(prefix, 'NOT_SETTLED')};", "}"] if design.settle_samples else [])
    if periodic:
        evaluate = render("compass_periodic.c.in", prefix)
    else:
        evaluate = ["status = compass_stages(state, cal, out, status);"]
    source_body = render(
        "compass.c.in", prefix, init=init_sig, settle_check=settle_check, evaluate=evaluate,
        fresh_init=["uint8_t fresh = 0u;   /* any chain's output new this step */"] if periodic else [], init_body=init_body, hold_init=hold_init, state_type=state_t,
        cal_type=cal_t, output_type=out_t, tilt_function=tilt_function or [], tilt_check=tilt_call,
        disturbance_block=disturbance_block,
        mag_steps=steps("mag", design.mag_filters), accel_steps=steps("accel", design.accel_filters),
        set_accel_cal=set_accel_sig, set_alignment=set_alignment_sig, step=step_sig, process=process_sig,
        reference_functions=render("compass_reference.c.in", prefix, **reference_sigs) if dist else [])
    source = cfmt.source(spec_name, f"{base}: see {header_name}.",
                         [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'], source_body)
    out_fields = (f"int16_t mag_filtered[3]; int16_t mag_corrected[3]; int16_t accel_filtered[3]; "
                  f"int16_t accel_corrected[3]; {heading_t} heading; "
                  + (f"{dist['out_type']} disturbance; " if dist else "") + "uint16_t status;")
    manifest = {
        "kind": "compass",
        "c": {
            "header": header_name,
            "init": init_sig,
            "step": step_sig,
            "process": process_sig,
            "set_accel_cal": set_accel_sig,
            "set_alignment": set_alignment_sig,
            **reference_sigs,
            "status": {k: {"macro": status_macro(prefix, k), "value": v, "meaning": design.status_text[k]}
                       for k, v in bits.items()},
            "cdef": ([f"#define {status_macro(prefix, k)} ..." for k in bits]
                     + [f"#define {prefix.upper()}_COMPASS_SETTLE_SAMPLES ...",
                        f"#define {prefix.upper()}_COMPASS_PERIOD ...",
                        f"typedef struct {{ ...; }} {state_t};",
                        f"typedef struct {{ {out_fields} ...; }} {out_t};",
                        f"{init_sig};", f"{set_accel_sig};", f"{set_alignment_sig};", f"{step_sig};",
                        f"{process_sig};"]
                     + [f"{sig};" for sig in reference_sigs.values()]),
        },
        "chains": {"mag": list(design.mag_filters), "accel": list(design.accel_filters)},
        "frames": ["sensor axes", "per-sensor calibration", "axis map and mounting rotation", "body frame",
                   "heading"],
        "settling": {"samples": design.settle_samples, "terms": [[what, n] for what, n in design.settle_terms]},
        "tilt": {"max_deg": design.max_tilt_deg, "cos2_q16": design.tilt_cos2_q16} if design.tilt_check else None,
        "hold_samples": design.hold_samples if hold else 0,
        "period": design.period,
        "input": {"mag": "int16_t[3] raw, sensor axes", "accel": "int16_t[3] raw, sensor axes",
                  "cal": f"{cal_t} magnetometer calibration (checked by the step: refused when invalid)",
                  "accel_cal": f"{cal_t} installed by {base}_set_accel_cal (checked there)",
                  "alignment": f"{cal_t} installed by {base}_set_alignment (checked there)"},
        "output": {"type": out_t, "heading": "binary angle, 65536 = 360 degrees",
                   "status": "uint16_t status word, 0 = OK"},
    }
    return EmittedKernel("compass", {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)
