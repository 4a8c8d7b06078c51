"""Emit the calibration kernel (<prefix>_cal.h, <prefix>_cal.c, <prefix>_cal_fit.c and the
shared integer numerics <prefix>_cal_num.h / .c the 3-D fits use too) from a
design.calibration.kernel.CalibrationKernelDesign, and the per-device parameter header
the calibrate command writes from a CalParams.

The C is fixed text in templates/cal*.in; the design supplies only its numbers and the
emitter the unrolled monomials of a moment update (`moment_code`)."""
from __future__ import annotations

import textwrap

from ..design.calibration.intmath import monomials
from . import cfmt
from .common_c import fixed_header_name
from .kernel import EmittedKernel, threshold
from .render import placeholders, render

KERNEL_NAME = "calibration"


def moment_code(prefix: str, nvar: int, sums: str) -> tuple[list[str], list[str]]:
    """Declarations of the powers x1..x4 (y, z) of raw[] (int64: x4 <= 2^60) and one
    accumulation per monomial of degree <= 4, in the order of intmath.monomials. Each
    product is formed left to right from named powers, so every partial product is
    bounded by 2^60 (visible to an interval analysis)."""
    names = "xyz"[:nvar]
    powers = []
    for axis, v in enumerate(names):
        powers += [f"const int64_t {v}1 = (int64_t)raw[{axis}];", f"const int64_t {v}2 = {v}1 * {v}1;",
                   f"const int64_t {v}3 = {v}2 * {v}1;", f"const int64_t {v}4 = {v}2 * {v}2;"]
    terms = []
    for i, exponents in enumerate(monomials(nvar)):
        factors = [f"{v}{e}" for v, e in zip(names, exponents) if e]
        terms.append(f"{prefix}_cal_num_accumulate(&{sums}[{i}], {' * '.join(factors) or '1'});")
    return powers, terms


def bullet_doc(text: str) -> str:
    """A header's doc text with its "- " bullets wrapped (the block comment wraps the rest)."""
    return "\n".join(textwrap.fill(line, 84, subsequent_indent="  ") if line.startswith("- ") else line
                     for line in text.split("\n"))


def _kind_method_defines(design, prefix: str, on_device_fit: bool) -> list[str]:
    """The method codes beyond identity, min/max and ellipse, each named only where used:
    ellipsoid and sphere when the on-device 3-D fits (<prefix>_cal3d.c) store them, all of
    them when <prefix>_frame.c checks struct kinds."""
    others = [k for k, _ in design.method_codes if k not in ("identity", "minmax", "ellipse")]
    names = others if design.kind_methods else (others[:2] if on_device_fit else [])
    lines = [f"#define {prefix.upper()}_CAL_METHOD_{k.upper()} {v}u" for k, v in design.method_codes if k in names]
    if not design.kind_methods:
        return lines
    return lines[:2] + [f"/* The same struct holds the accelerometer calibration and the mounting alignment",
                        f"   ({prefix}_frame.h: {prefix}_frame_check tells the kinds apart). */"] + lines[2:]


def _header_values(design, prefix: str, on_device_fit: bool) -> dict:
    """The numbers of <prefix>_cal.h: limits, status and method codes."""
    status = dict(design.status_codes)
    methods = dict(design.method_codes)
    return {
        "version": design.params_version,
        "max_radius": design.max_radius,
        "ellipse_max_samples": design.ellipse_max_samples,
        "method_count": len(methods),
        "method_last": len(methods) - 1,
        **{f"method_{k}": methods[k] for k in ("identity", "minmax", "ellipse")},
        "kind_methods": _kind_method_defines(design, prefix, on_device_fit),
        **{f"status_{k.lower()}": v for k, v in status.items()},
    }


def _fit_values(design, prefix: str) -> dict:
    """The numbers of <prefix>_cal_fit.c: sample counts, spans and the fit's limits."""
    powers, terms = moment_code(prefix, 2, "state->moment")
    return {
        "minmax_min_samples": design.minmax_min_samples,
        "minmax_min_span": design.minmax_min_span,
        "ellipse_min_samples": design.ellipse_min_samples,
        "e_limit": design.e_limit,
        "k_limit": design.k_limit,
        "k_total_limit": design.k_total_limit,
        "coverage_num": design.coverage_num,
        "coverage_den": design.coverage_den,
        "moment_powers": powers,
        "moment_terms": terms,
    }


def _exponent_rows(nvar: int) -> str:
    return ",\n".join("        { " + ", ".join(f"{e}u" for e in m) + " }" for m in monomials(nvar))


def _num_values(design) -> dict:
    """The numbers of <prefix>_cal_num.c: the limits of the shared least-squares steps and
    the exponents of the moment sums."""
    return {"pivot_min": 1 << (2 * design.pivot_min_bits), "chol_limit": design.chol_limit,
            "exponents3": _exponent_rows(3), "exponents2": _exponent_rows(2)}


def emit_calibration(design, prefix: str, spec_name: str, on_device_fit: bool = True) -> EmittedKernel:
    """on_device_fit=False (spec target.on_device_fit = false): no <prefix>_cal_fit.c and no
    <prefix>_cal_num.h / .c; the header and the manifest then declare the correction only."""
    base = f"{prefix}_cal"
    header_name = f"{base}.h"
    doc = bullet_doc(render("cal_doc.txt.in", prefix, max_radius=design.max_radius))
    if not on_device_fit:
        doc = render("cal_no_fit.txt.in", prefix) + "\n\n" + doc
    header = cfmt.header("cal", prefix, spec_name, doc, ["<stdint.h>"],
                         _header_body(prefix, _header_values(design, prefix, on_device_fit), on_device_fit))
    num_header = f"{base}_num.h"
    num_doc = (f"{base}_num: the integer steps the on-device fits share (128-bit moment sums, the exact "
               "re-centring, the equilibrated Gram matrix, Cholesky and back substitution in Q30, muldiv, "
               f"integer square root, quantisation). Internal to {base}_fit.c and {prefix}_cal3d.c, not an "
               "API; the range proofs are in manifest.json (kernels.calibration.on_device.proofs).")
    num_h = cfmt.header("cal_num", prefix, spec_name, num_doc, ["<stdint.h>"], render("cal_num.h.in", prefix))
    includes = [f'"{header_name}"', f'"{fixed_header_name(prefix)}"']
    fit_includes = [f'"{num_header}"', f'"{fixed_header_name(prefix)}"']
    correct = cfmt.source(spec_name, f"{base}: parameter struct and correction; see {header_name}.",
                          includes, render("cal.c.in", prefix, offset_limit=32768 << design.offset_frac_bits))
    fit = cfmt.source(spec_name, f"{base}: on-device min/max and ellipse calibration; see {header_name}.",
                      fit_includes, render("cal_fit.c.in", prefix, **_fit_values(design, prefix)))
    num = cfmt.source(spec_name, f"{base}_num: the shared integer steps of the on-device fits; see {num_header}.",
                      fit_includes, render("cal_num.c.in", prefix, **_num_values(design)))
    params_type = f"{base}_params_t"
    cdef = [
        f"typedef struct {{ uint16_t version; uint8_t shift; uint8_t method; int32_t offset[3]; "
        f"int16_t matrix[9]; uint16_t reserved; uint32_t checksum; }} {params_type};",
        f"uint32_t {base}_params_checksum(const {params_type} *params);",
        f"void {base}_params_seal({params_type} *params);",
        f"void {base}_params_identity({params_type} *params);",
        f"uint8_t {base}_params_check(const {params_type} *params);",
        f"void {base}_correct(const {params_type} *params, const int16_t raw[3], int16_t out[3]);",
    ]
    fit_cdef = [
        f"typedef struct {{ uint64_t lo; uint64_t hi; }} {base}_wide_t;",
        f"typedef struct {{ int16_t min[3]; int16_t max[3]; int32_t z_offset; uint32_t count; }} {base}_minmax_t;",
        f"typedef struct {{ {base}_wide_t moment[15]; int64_t sum_z; int32_t z_offset; int16_t min[3]; "
        f"int16_t max[3]; uint32_t count; uint32_t rejected; }} {base}_ellipse_t;",
        f"void {base}_minmax_init({base}_minmax_t *state);",
        f"void {base}_minmax_add({base}_minmax_t *state, const int16_t raw[3]);",
        f"uint8_t {base}_minmax_finish(const {base}_minmax_t *state, uint8_t axes, uint16_t radius, "
        f"{params_type} *params);",
        f"void {base}_ellipse_init({base}_ellipse_t *state);",
        f"uint8_t {base}_ellipse_add({base}_ellipse_t *state, const int16_t raw[3]);",
        f"uint8_t {base}_ellipse_finish(const {base}_ellipse_t *state, uint16_t radius, {params_type} *params);",
        f"int32_t {base}_ellipse_z_mean(const {base}_ellipse_t *state);",
    ]
    if on_device_fit:
        cdef += fit_cdef
    manifest = {
        "kind": "calibration",
        "c": {"header": header_name, "params_type": params_type, "cdef": cdef,
              "functions": [line.split("(")[0].split()[-1] for line in cdef if "(" in line]},
        "params": {
            "version": design.params_version,
            "layout": "version u16, shift u8, method u8, offset i32[3] (Q8 counts), matrix i16[9] "
                      "(Q(15-shift), row-major), reserved u16, checksum u32",
            "checksum": "CRC-32 (IEEE 802.3, reflected, zlib.crc32) of the 36 bytes version..reserved, "
                        "little-endian field by field",
            "offset_format": f"Q{design.offset_frac_bits} raw counts, |offset| <= 2^23",
            "matrix_format": "Q(15 - shift), shift 0..15",
            "method_codes": dict(design.method_codes),
            "status_codes": dict(design.status_codes),
        },
        "correction": {
            "formula": "out = sat16(round_shift(sum_j matrix[3i+j] (256 raw_j - offset_j), 23 - shift))",
            "input": {"type": "int16_t[3]", "range": [-32768, 32767], "note": "raw sensor counts, any value"},
            "output": {"type": "int16_t[3]", "range": [-32768, 32767], "note": "saturated"},
            "accumulator": "int64_t",
            "accumulator_max_abs": design.correction_acc_max_abs,
            "overflow": "none for any int16 input and any struct content (shift used modulo 16); "
                        "the output saturates when |M (raw - offset)| > 32767",
            "error_bound_lsb": 0.5,
            "error_bound_note": "against exact arithmetic with the stored (quantised) parameters, unsaturated; "
                                "against the unquantised calibration add 2^(shift-16) |raw - offset|_1 + "
                                "2^-9 |M_i|_1 (the calibrate command reports it for each fit)",
        },
        "on_device": {
            "minmax": {"min_samples": design.minmax_min_samples, "min_span_counts": design.minmax_min_span,
                       "state_bytes": 20},
            "ellipse": {
                "estimator": "thesis (5-4): x^2 + A xy + B y^2 + C x + D y + E = 0, least squares",
                "min_samples": design.ellipse_min_samples,
                "max_samples": design.ellipse_max_samples,
                "accepted_samples": "every int16 sample (128-bit moment sums)",
                "max_axis_ratio": 8,
                "level_check": "ERR_PLANE when the z range of the turn exceeds the horizontal radius in z counts "
                               "(a clean turn tilted by 30 degrees)",
                "pivot_min": f"2^-{30 - design.pivot_min_bits} of the scaled diagonal",
                "coverage": f"samples reach {design.coverage_num}/{design.coverage_den} of the fitted "
                            "half-extent on all four sides",
                "agreement_with_float64": "matrix entries within 1 LSB, offsets within 1/256 count "
                                          "(tests/design/calibration/test_calibration_c.py)",
                "state_bytes": 272,
            },
            "radius": f"1..{design.max_radius} output counts of the TOTAL field (2-D fits: the horizontal radius "
                      "is scaled by H / F, F^2 = H^2 + V^2 with V the turn's z level minus the state's z_offset), "
                      "0 = thesis scale (largest axis kept)",
            "proofs": design.proofs(),
        },
    }
    manifest["thresholds"] = _thresholds(design, on_device_fit)
    files = {f"include/{header_name}": header, f"src/{base}.c": correct}
    if on_device_fit:
        files.update({f"include/{num_header}": num_h, f"src/{base}_fit.c": fit, f"src/{base}_num.c": num})
    else:
        manifest["on_device"] = {"generated": False, "why": "spec target.on_device_fit = false: fit offline "
                                                              "(compassgen calibrate), compile the parameters in"}
    return EmittedKernel(KERNEL_NAME, files, manifest)


def _thresholds(design, on_device_fit: bool) -> dict:
    """The constants of the input guards of <prefix>_cal.c (and, with the on-device fits,
    <prefix>_cal_fit.c), for boundary tests (tests/codegen/test_thresholds.py)."""
    offset_limit = 32768 << design.offset_frac_bits
    found = {
        "offset": threshold([-offset_limit, offset_limit], "params_check: an offset outside [values] is "
                                                           "ERR_PARAMS; correct: the 32-bit path within it"),
        "shift": threshold([design.max_shift], "params_check: shift > value is ERR_PARAMS"),
        "method": threshold([len(design.method_codes)], "params_check: method >= value is ERR_PARAMS"),
    }
    if on_device_fit:
        found.update({
            "minmax_samples": threshold([design.minmax_min_samples], "minmax_finish: count < value is ERR_TOO_FEW"),
            "minmax_span": threshold([design.minmax_min_span], "minmax_finish: an axis spanning < value counts "
                                                               "is ERR_DEGENERATE"),
            "ellipse_samples": threshold([design.ellipse_min_samples], "ellipse_finish: count < value is "
                                                                       "ERR_TOO_FEW"),
            "radius": threshold([design.max_radius], "minmax_finish, ellipse_finish: radius > value is ERR_PARAMS"),
        })
    return found


def _header_body(prefix: str, values: dict, on_device_fit: bool) -> str:
    """cal.h.in, with templates/cal_fit.h.in (everything only the on-device fits use) at
    its {{fit_api}} when they are generated; each template takes the values it names."""
    fit_names = placeholders("cal_fit.h.in")
    fit = (render("cal_fit.h.in", prefix, **{k: v for k, v in values.items() if k in fit_names})
           if on_device_fit else [])
    return render("cal.h.in", prefix, fit_api=fit, **{k: v for k, v in values.items() if k not in fit_names})


def emit_params_header(params, prefix: str, name: str, note: str) -> str:
    """A header with one calibration as compiled-in constants: a designated initialiser
    macro for <prefix>_cal_params_t (checksum included), for `static const` use:

        static const lc_cal_params_t cal = LC_CAL_DEVICE_PARAMS;
    """
    macro = f"{prefix}_cal_{name}_params".upper()
    return (cfmt.block_comment(note + f"\n\nUse: static const {prefix}_cal_params_t cal = {macro};")
            + render("cal_params.h.in", prefix, macro=macro, guard=f"{macro}_H", version=params.version,
                     shift=params.shift, method=params.method,
                     offset=", ".join(cfmt.int_literal(v) for v in params.offset),
                     matrix=", ".join(cfmt.int_literal(v) for v in params.matrix),
                     reserved=params.reserved, checksum=f"0x{params.checksum:08X}"))
