"""Emit <prefix>_heading (tilt-compensated heading, pitch and roll) from a
design.heading.HeadingDesign. Uses <prefix>_atan2_32 and the shared <prefix>_fixed.h.
The C is templates/heading.*.in; the axis maps, the declination and the status codes
come from the design."""
from __future__ import annotations

from ..design.atan2 import CORE_MAG_BITS
from ..design.fixedpoint import LSB_DEG
from ..design.heading import REDUCED_BITS
from . import cfmt
from .atan2_c import atan2_names
from .common_c import fixed_header_name
from .kernel import EmittedKernel, threshold
from .render import render


def heading_names(prefix: str) -> dict:
    base = f"{prefix}_heading"
    return {
        "base": base,
        "type": f"{base}_t",
        "heading": f"uint8_t {base}(const int16_t mag[3], const int16_t acc[3], {base}_t *out)",
        "process": (f"void {base}_process(const int16_t *mag, const int16_t *acc, {base}_t *out, "
                    f"uint32_t count)"),
        "set_declination": f"void {base}_set_declination(int16_t declination)",
        "get_declination": f"int16_t {base}_declination(void)",
    }


def status_macro(prefix: str, code: str) -> str:
    return f"{prefix}_heading_{code}".upper()


def _axis_text(axes) -> str:
    return ", ".join(f"body {b} = {a[0]}sensor {a[1]}" for b, a in zip("xyz", axes))


def remap_lines(target: str, source: str, axis_map, negate: bool) -> str:
    """C statements target[i] = (int32_t) +-source[j]: a sensor vector in body axes
    (negated: down from the accelerometer's specific force)."""
    lines = []
    for i, (j, s) in enumerate(zip(axis_map.index, axis_map.sign)):
        sign = -s if negate else s
        term = f"(int32_t){source}[{j}]"
        lines.append(f"{target}[{i}] = {term};" if sign > 0 else f"{target}[{i}] = -{term};")
    return "\n".join(lines)


def emit_heading(design, prefix: str, spec_name: str, name: str = "heading") -> EmittedKernel:
    names = heading_names(prefix)
    base, htype = names["base"], names["type"]
    status = {code: status_macro(prefix, code) for code in design.status_codes}
    atan2_32 = f"{atan2_names(prefix)['base']}_32"
    header_name = f"{base}.h"
    decl = design.declination
    if decl.source == "WMM":
        decl_text = (f"{cfmt.number(decl.degrees)} deg from the World Magnetic Model {decl.model} "
                     f"(epoch {cfmt.number(decl.epoch)}) at {cfmt.number(decl.latitude_deg)} deg N, "
                     f"{cfmt.number(decl.longitude_deg)} deg E, {cfmt.number(decl.altitude_km)} km, {decl.date}")
    else:
        decl_text = f"{cfmt.number(decl.degrees)} deg (given in the spec)"
    bound = design.heading_bound_lsb
    targets = "; ".join(f"tilt <= {cfmt.number(t)} deg: target {cfmt.number(g)} deg, proven {cfmt.number(b)} deg"
                        for t, g, b in design.targets)
    status_doc = "\n".join(f"  {status[s]} ({design.status_codes[s]}): {design.status_text[s]}" for s in design.status_codes)

    if design.path == "int32":
        max_tilt = max(t for t, _, _ in design.targets)
        path_text = ("e is then reduced to 15 significant bits (truncated toward zero) and the pair "
                     "(e'_x |down|, (e' x down)_x) formed in int32, exact")
        bound_text = (f"and tilt <= {cfmt.number(max_tilt)} deg (the reduction of e to 15 bits turns the pair by "
                      f"at most asin(1.0001 sqrt(3) / (2^14 cos(pitch))), pitch = elevation of the body x axis "
                      f"<= tilt; docs/heading.md)")
        reduction_text = f", {cfmt.number(bound - design.atan2.bound32_lsb - design.sqrt_term_lsb)} LSB reduction of e"
    else:
        path_text = "the pair (e_x |down|, (e x down)_x) is exact in int64"
        bound_text = ("(independent of tilt, inclination and field magnitude, because everything before the "
                      "final atan2 is exact)")
        reduction_text = ""
    doc = f"""\
{base}: tilt-compensated magnetic and true heading at any attitude, plus pitch and roll (thesis (2-5)) for display.

Axes and signs: body x forward, y right, z down. Heading is the direction of the body x axis projected on the horizontal plane, clockwise from magnetic north seen from above: 0 = north, 16384 = east (90 deg), 32768 = south, 49152 = west. The spec maps the sensors to body axes: magnetometer {_axis_text(design.mag_map.axes)}; accelerometer {_axis_text(design.accel_map.axes)}. The accelerometer value is the specific force a MEMS accelerometer reports: at rest it points up, so a level device reads about (0, 0, -1 g) in body axes. Down = -accelerometer.

Frames (docs/frames.md): sensor axes -> per-sensor calibration -> axis map and mounting rotation -> body frame -> heading. This kernel applies the axis maps: mag[3] and acc[3] are in sensor axes, calibrated (in {prefix}_compass_step also turned by the mounting rotation), int16_t counts, any scale (only directions matter; each vector is scaled by a power of two internally), -32768 included.

Method (no Euler angles, so roll beyond +-90 deg and upside down work): e = down x mag (east), n = e x down (north), heading = atan2(e_x |down|, n_x). The cross product d x m is exact (int32 products, int64 sums) on the normalised vectors (largest |component| in [2^14, 2^15]); |down| is a rounded integer square root; {path_text}; the final pair is reduced to 16 bits and goes to {atan2_32}.

Outputs ({htype}, binary angles, 65536 = 360 deg, 1 LSB = {cfmt.number(LSB_DEG)} deg):
  magnetic      uint16_t, [0, 65536)
  true_heading  uint16_t, magnetic + declination, wrapped; declination {decl_text} = {design.declination_lsb} LSB, until {names['set_declination'].split('(')[0].split()[-1]}() replaces it
  pitch         int16_t, [-16384, 16384] = [-90, 90] deg, > 0 nose up: atan(-d_x / sqrt(d_y^2 + d_z^2))
  roll          int16_t, [-16384, 16384] = [-90, 90] deg, > 0 right side down: atan(d_y / sqrt(d_x^2 + d_z^2))
  status        as returned

where d is the down vector (-accelerometer) in body axes.

(2-5) pitch and roll are display values only: roll beyond 90 deg folds back (roll 150 reads 30).

Status (the return value; heading fields are 0 unless OK):
{status_doc}

Error against the float64 evaluation of the same algorithm on the same inputs, proven for every input where the status is OK {bound_text}: magnetic heading <= {cfmt.number(bound)} LSB = {cfmt.number(design.heading_bound_deg)} deg ({cfmt.number(design.atan2.bound32_lsb)} LSB atan2 incl. truncation to 16 bits, {cfmt.number(design.sqrt_term_lsb)} LSB square root{reduction_text}); true heading <= {cfmt.number(design.true_heading_bound_deg)} deg (declination rounding {cfmt.number(design.declination_rounding_lsb)} LSB); pitch and roll <= {cfmt.number(design.tilt_bound_lsb)} LSB = {cfmt.number(design.tilt_bound_deg)} deg. Spec targets: {targets}. Near the undefined cases the heading is exact arithmetic on noisy inputs: sensor noise, not this code, limits it there.

State: one static variable, the declination ({names['get_declination'].split('(')[0].split()[-1]}() reads it; a 16-bit store, so set it from one context only); otherwise reentrant. Divisions only inside {atan2_32} and, for a target with a hardware divide, {prefix}_sqrt_round32 ({fixed_header_name(prefix)} says which square root this library has)."""

    status_defines = [f"#define {status[s]} {design.status_codes[s]}u" for s in design.status_codes]
    header_body = render("heading.h.in", status_defines=status_defines, htype=htype, heading=names["heading"],
                         process=names["process"], set_declination=names["set_declination"],
                         get_declination=names["get_declination"], declination_lsb=design.declination_lsb,
                         base=base)
    header = cfmt.header(name, prefix, spec_name, doc, ["<stdint.h>"], header_body)

    # every status the design defines is set somewhere in the C (else: an unused value)
    status_values = {f"status_{code.lower()}": macro for code, macro in status.items()}
    compass_statuses = ("status_ok", "status_field_vertical", "status_axis_vertical")
    compass = render(f"heading_compass{design.path[3:]}.c.in", prefix, base=base, htype=htype, atan2_32=atan2_32,
                     **({"reduced_bits": REDUCED_BITS} if design.path == "int32" else {}),
                     **{k: status_values.pop(k) for k in compass_statuses})
    source_body = render(
        "heading.c.in", prefix, base=base, htype=htype, atan2_32=atan2_32, heading=names["heading"],
        norm_bits=design.norm_bits,
        process=names["process"], declination_offset=design.declination_offset,
        set_declination=names["set_declination"], get_declination=names["get_declination"],
        remap_down=remap_lines("d", "acc", design.accel_map, negate=True),
        remap_field=remap_lines("m", "mag", design.mag_map, negate=False), compass=compass, **status_values)
    source = cfmt.source(spec_name, f"{base}: see {header_name}.",
                         [f'"{header_name}"', f'"{atan2_names(prefix)["base"]}.h"', f'"{fixed_header_name(prefix)}"'],
                         source_body)

    manifest = {
        "kind": "heading",
        "thresholds": {
            "normalise": threshold([1 << j for j in range(design.norm_bits)],
                                   "a vector (down = -acc, field = mag, in body axes) is multiplied by "
                                   f"2^({design.norm_bits} - b), b the bit length of its largest |component|: "
                                   "the scale changes at each value", decided_by="bit_length"),
            "reduce": threshold([CORE_MAG_BITS], "the final (east, north) pair: when the larger magnitude has "
                                                 "more than value bits, both are shifted right to value bits"),
        },
        "c": {
            "header": header_name,
            "result_type": htype,
            "heading": names["heading"],
            "process": names["process"],
            "set_declination": names["set_declination"],
            "get_declination": names["get_declination"],
            "status": {s: {"macro": status[s], "value": design.status_codes[s], "meaning": design.status_text[s]}
                       for s in design.status_codes},
            "cdef": ([f"#define {status[s]} ..." for s in design.status_codes]
                     + [f"typedef struct {{ uint16_t magnetic; uint16_t true_heading; int16_t pitch; "
                        f"int16_t roll; uint8_t status; ...; }} {htype};",
                        f"{names['heading']};", f"{names['process']};", f"{names['set_declination']};",
                        f"{names['get_declination']};"]),
        },
        "convention": {
            "body_axes": "x forward, y right, z down",
            "heading": "body x axis projected on the horizontal, clockwise from magnetic north seen from above",
            "accelerometer": "specific force (reads -1 g on body z when level at rest); down = -accelerometer",
            "pitch": "thesis (2-5), > 0 nose up, [-90, 90] deg",
            "roll": "thesis (2-5), > 0 right side down, [-90, 90] deg (folds beyond 90)",
            "mag_axes": list(design.mag_map.axes),
            "accel_axes": list(design.accel_map.axes),
            "mag_axes_determinant": design.mag_map.determinant,
            "accel_axes_determinant": design.accel_map.determinant,
        },
        "input": {"type": "int16_t[3] x 2", "range": "any; only directions matter",
                  "note": "raw counts after calibration; vectors are normalised by powers of two"},
        "output": {"type": htype, "format": "binary angles, 65536 = 360 deg",
                   "lsb_deg": float(cfmt.number(LSB_DEG))},
        "declination": {**_decl_entry(decl), "offset_lsb": design.declination_lsb,
                        "rounding_lsb": float(cfmt.number(design.declination_rounding_lsb))},
        "fixed_point": {
            "normalisation": "each vector scaled by 2^k (exact) so max |component| is in [2^14, 2^15]",
            "ranges": design.ranges,
            "sqrt": "round(sqrt(|d|^2)) by the fixed-point header's square root (its method: the manifest's "
                    "target.choices.sqrt), equal to round(sqrt(v)) for all 2^32 inputs (compassgen sweep sqrt)",
            "final_reduction": "magnitudes truncated to their top 16 bits before atan2",
            "path": design.path,
            "path_choice": design.path_choice,
        },
        "error_bound_deg": {
            "magnetic": float(cfmt.number(design.heading_bound_deg)),
            "true_heading": float(cfmt.number(design.true_heading_bound_deg)),
            "pitch_roll": float(cfmt.number(design.tilt_bound_deg)),
            "reference": "float64 evaluation of the same algorithm on the same int16 inputs",
            "valid_for": ("every input with status OK: any attitude, inclination and field magnitude"
                          if design.path == "int64" else
                          f"every input with status OK and tilt <= {max(t for t, _, _ in design.targets)} deg"),
            "by_tilt": [{"tilt_deg": t, "target_deg": g, "bound_deg": float(cfmt.number(b))}
                        for t, g, b in design.targets],
        },
        "error_bound_terms_lsb": {
            "atan2_core": float(cfmt.number(design.atan2.bound_lsb)),
            "truncation_to_16_bits": float(cfmt.number(design.atan2.truncation32_lsb)),
            "sqrt_rounding": float(cfmt.number(design.sqrt_term_lsb)),
            "cross_product_reduction_at_max_tilt": float(cfmt.number(
                design.heading_bound_lsb - design.atan2.bound32_lsb - design.sqrt_term_lsb)),
        },
    }
    return EmittedKernel(name, {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)


def _decl_entry(decl) -> dict:
    out = {}
    for key, value in decl.as_dict().items():
        out[key] = float(cfmt.number(value)) if isinstance(value, float) else value
    return out
