"""Emit <prefix>_atan2 (int16 pairs), <prefix>_atan2_32 (int32 pairs) and the block
<prefix>_atan2_process from a design.atan2.Atan2Design. The C is templates/atan2*.in;
the octant's table or polynomial coefficients come from the design."""
from __future__ import annotations

from ..design.atan2 import CORE_MAG_BITS
from ..design.fixedpoint import LSB_DEG
from . import cfmt
from .common_c import fixed_header_name, rom_qualifier
from .kernel import EmittedKernel, round_floats, threshold
from .render import render


def atan2_names(prefix: str) -> dict:
    base = f"{prefix}_atan2"
    return {
        "base": base,
        "atan2": f"uint16_t {base}(int16_t y, int16_t x)",
        "atan2_32": f"uint16_t {base}_32(int32_t y, int32_t x)",
        "process": f"void {base}_process(const int16_t *y, const int16_t *x, uint16_t *out, uint32_t count)",
    }


def emit_atan2(design, prefix: str, spec_name: str, name: str = "atan2") -> EmittedKernel:
    names = atan2_names(prefix)
    base = names["base"]
    header_name = f"{base}.h"
    bound = design.bound_lsb
    bound32 = design.bound32_lsb
    if design.method == "table":
        method = (f"a {len(design.table)}-entry uint16 table of atan over [0, 1] ({1 << design.segment_bits} "
                  f"segments, entries in 1/{1 << design.table_scale_bits} LSB) with linear interpolation, "
                  f"{design.table_bytes} bytes of flash")
    else:
        method = (f"a degree-{design.poly_degree} minimax polynomial in the ratio (Horner in its square, "
                  f"unsigned, one scale per coefficient)")

    doc = f"""\
{base}: four-quadrant arctangent as a binary angle.

  {base}(y, x) = atan2(y, x) mapped to [0, 360) deg,  65536 = 360 deg,  1 LSB = {cfmt.number(LSB_DEG)} deg

the direction of the vector (x, y) counter-clockwise from +x, as C's atan2(y, x) but in [0, 360): (1, 0) -> 0, (0, 1) -> 16384 (90 deg), (-1, 0) -> 32768, (0, -1) -> 49152.

Formats: y and x are int16_t (any value, -32768 included; only their ratio matters, any scale) for {base}, int32_t (any value, INT32_MIN included) for {base}_32. The result is uint16_t, unsigned binary angle (Q16 of a turn).

Defined for every input pair. (0, 0) has no direction and returns 0 by definition. There is no overflow anywhere: magnitudes are taken in uint32_t (|-32768| = 32768), all arithmetic is unsigned and no negative value is shifted.

Method: octant reduction to a ratio t = min(|y|, |x|) / max(|y|, |x|) in [0, 1], rounded to Q16 by one unsigned division, then {method}; the octant angle is rounded to the nearest LSB and reflected into the right octant and quadrant exactly. {base}_32 first truncates both magnitudes to their top 16 bits (the larger in [2^15, 2^16)), so it is exact in direction up to asin(2^-15).

Error (proven at design time over every ratio that rounds to each of the 65536 Q16 values of t, so for all 2^32 int16 pairs): |{base}(y, x) - atan2(y, x)| <= {cfmt.number(bound)} LSB = {cfmt.number(bound * LSB_DEG)} deg. {base}_32: <= {cfmt.number(bound32)} LSB = {cfmt.number(bound32 * LSB_DEG)} deg for all int32 pairs ({cfmt.number(design.truncation32_lsb)} LSB of it from the truncation). The exhaustive sweep of all 2^32 int16 pairs (compassgen sweep atan2) measures the actual maximum.

Cost: one 32-bit unsigned division (UDIV on Cortex-M3), about {design.cycles} cycles by the design's static Cortex-M3 model (not a measurement). No state; reentrant."""

    signatures = {"atan2": names["atan2"], "atan2_32": names["atan2_32"], "process": names["process"]}
    header_body = render("atan2.h.in", base=base, **signatures)
    header = cfmt.header(name, prefix, spec_name, doc, ["<stdint.h>"], header_body)

    source_body = render("atan2.c.in", prefix, base=base, octant_body=_octant_body(design, base, prefix), **signatures)
    source = cfmt.source(spec_name, f"{base}: see {header_name}.",
                         [f'"{header_name}"', f'"{fixed_header_name(prefix)}"', "<stdbool.h>"], source_body)

    manifest = {
        "kind": "atan2",
        "c": {
            "header": header_name,
            "atan2": names["atan2"],
            "atan2_32": names["atan2_32"],
            "process": names["process"],
            "cdef": [f"{names['atan2']};", f"{names['atan2_32']};", f"{names['process']};"],
        },
        "input": {"type": "int16_t (int32_t for _32)", "range": "any pair; only the ratio matters",
                  "zero": "(0, 0) returns 0"},
        "thresholds": {"reduce": threshold([(1 << CORE_MAG_BITS) - 1],
                                           "_32: when the larger magnitude exceeds value, both are shifted right "
                                           f"to {CORE_MAG_BITS} bits")},
        "output": {"type": "uint16_t", "format": "binary angle, 65536 = 360 deg, [0, 65536)",
                   "lsb_deg": float(cfmt.number(LSB_DEG))},
        "design": {
            "method": design.method,
            "choice": design.choice,
            "ratio_format": "Q16, rounded (one unsigned division)",
            "candidates": [_candidate_entry(c) for c in design.candidates],
            "cycle_model": "static Cortex-M3 estimate (TRM timings; UDIV counted at 12 cycles); not measured",
            "cycles_estimate": design.cycles,
        },
        "fixed_point": _fixed_point_entry(design),
        "error_bound_lsb": float(cfmt.number(bound)),
        "error_bound_deg": float(cfmt.number(bound * LSB_DEG)),
        "error_bound_32_lsb": float(cfmt.number(bound32)),
        "error_bound_32_deg": float(cfmt.number(bound32 * LSB_DEG)),
        "grid_error_lsb": float(cfmt.number(design.grid_error_lsb)),
        "target_deg": design.spec.max_error_deg,
        "proof": "max over all 65536 Q16 ratios t of |g(t) - atan(r) 32768/pi| for every real ratio r "
                 "rounding to t (exact integer model of the C); covers all 2^32 int16 pairs",
    }
    return EmittedKernel(name, {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)


def _candidate_entry(c) -> dict:
    d = c.as_dict()
    for key in ("bound_lsb", "bound_deg", "merit_lsb_cycles"):
        d[key] = round_floats([d[key]])[0] if d[key] != float("inf") else None
    return d


def _fixed_point_entry(design) -> dict:
    if design.method == "table":
        return {"table": list(design.table), "table_type": "uint16_t",
                "segments": 1 << design.segment_bits,
                "entry_scale": f"LSB * 2^{design.table_scale_bits}",
                "interpolation_shift": design.interp_shift,
                "result_shift": design.table_round_shift,
                "table_bytes": design.table_bytes}
    return {"degree": design.poly_degree, "coefficients": list(design.poly_coefficients),
            "coefficient_scale_bits": list(design.poly_scale_bits),
            "horner_shifts": list(design.poly_shifts),
            "float_minimax_error_rad": float(cfmt.number(design.poly_float_error_rad))}


def _octant_body(design, base: str, prefix: str) -> str:
    """The body of <base>_octant: table interpolation or the minimax polynomial."""
    if design.method == "table":
        sh = design.interp_shift
        return render("atan2_table.c.in", segments=1 << design.segment_bits, entry_scale=1 << design.table_scale_bits,
                      last=len(design.table) - 1,
                      table=cfmt.int_array("uint16_t", f"{base}_table", design.table, per_line=10,
                                           qualifier=rom_qualifier(prefix)),
                      shift=sh, segment_mask=(1 << design.segment_bits) - 1, fraction_mask=(1 << sh) - 1,
                      base=base, half=1 << (design.table_round_shift - 1), round_shift=design.table_round_shift)
    coefs = design.poly_coefficients
    k = len(coefs) - 1
    horner = [f"uint32_t r = {coefs[k]}u;"]
    for j, shift in zip(range(k - 1, -1, -1), design.poly_shifts):
        horner.append(f"r = {coefs[j]}u - ((r * u) >> {shift}u);")
    final_shift = 16 + design.poly_scale_bits[0]
    return render("atan2_poly.c.in", degree=design.poly_degree, horner=horner, half=1 << (final_shift - 1),
                  final_shift=final_shift)
