"""Emit the on-device 3-D calibration (<prefix>_cal3d.h, <prefix>_cal3d.c) from a
design.calibration.kernel3d.Calibration3dDesign. It shares the integer steps of
<prefix>_cal_num.c (emitted with the calibration kernel) and writes the same
<prefix>_cal_params_t the correction uses.

The C is fixed text in templates/cal3d*.in; the design supplies its numbers and the
emitter the unrolled monomials of the moment update."""
from __future__ import annotations

from ..design.calibration import kernel3d as k3
from ..design.calibration import online3d as on
from . import cfmt
from .calibration_c import bullet_doc, moment_code
from .common_c import fixed_header_name
from .kernel import EmittedKernel
from .render import render

KERNEL_NAME = "calibration3d"


def _source_values(design, prefix: str) -> dict:
    powers, terms = moment_code(prefix, 3, "state->moment")
    models = dict(design.models)
    min_samples, min_directions = dict(design.min_samples), dict(design.min_directions)
    return {
        "axes": ",\n".join("    { " + ", ".join(str(v) for v in axis) + " }" for axis in design.axes),
        "g_limit": k3.G_LIMIT, "centre_limit": k3.CENTRE_LIMIT, "k_limit": k3.K_LIMIT,
        "det_min": k3.DET_MIN_Q24 << 24, "det_max": k3.DET_MAX_Q48, "ns_limit": k3.NS_LIMIT, "ns_iterations": design.ns_iterations,
        "sqrt2_q30": k3.SQRT2_Q30, "sqrt2_q15": k3.SQRT2_Q15, "sphere_plausible": k3.SPHERE_PLAUSIBLE,
        "dev_ab_limit": k3.DEV_LIMIT[0], "dev_cross_limit": k3.DEV_LIMIT[2],
        "coverage_num": design.coverage_num, "coverage_den": design.coverage_den,
        **{f"min_samples_{m}": min_samples[m] for m in models},
        **{f"min_directions_{m}": min_directions[m] for m in models},
        "moment_powers": powers, "moment_terms": terms,
    }


def _online_values() -> dict:
    return {"cells": on.CELLS, "refit_fresh": on.REFIT_FRESH, "blend_steps": on.BLEND_STEPS,
            **{f"model_bins_{m}": n for m, n in on.MODEL_BINS.items()}}


def emit_calibration3d(design, prefix: str, spec_name: str) -> EmittedKernel:
    base = f"{prefix}_cal3d"
    header_name = f"{base}.h"
    doc = render("cal3d_doc.txt.in", prefix, directions=k3.DIRECTIONS, max_radius=design.max_radius)
    header = cfmt.header("cal3d", prefix, spec_name, bullet_doc(doc), ["<stdint.h>"],
                         render("cal3d.h.in", prefix, directions=k3.DIRECTIONS, max_radius=design.max_radius,
                                bins=on.BINS, cells=on.CELLS, refit_fresh=on.REFIT_FRESH))
    includes = [f'"{header_name}"', f'"{prefix}_cal_num.h"', f'"{fixed_header_name(prefix)}"']
    source = cfmt.source(spec_name, f"{base}: on-device sphere and ellipsoid calibration; see {header_name}.",
                         includes, render("cal3d.c.in", prefix, **_source_values(design, prefix)))
    online = cfmt.source(spec_name, f"{base}_online: the online mode of the 3-D calibration; see {header_name}.",
                         includes, render("cal3d_online.c.in", prefix, **_online_values()))
    params_type = f"{prefix}_cal_params_t"
    cdef = [
        f"typedef struct {{ {prefix}_cal_wide_t moment[35]; int32_t min[13]; int32_t max[13]; uint32_t count; "
        f"uint32_t rejected; }} {base}_t;",
        f"typedef struct {{ uint32_t samples; uint32_t covered; uint16_t fit_error; uint16_t field; uint8_t model; "
        f"uint8_t directions; }} {base}_report_t;",
        f"void {base}_init({base}_t *state);",
        f"uint32_t {base}_popcount(uint32_t v);",
        f"uint8_t {base}_add({base}_t *state, const int16_t raw[3]);",
        f"uint8_t {base}_finish(const {base}_t *state, uint8_t model, uint16_t radius, {params_type} *params, "
        f"{base}_report_t *report);",
        f"typedef struct {{ {params_type} params; int16_t sample[{on.BINS}][3]; uint32_t filled[3]; "
        f"uint32_t fresh[3]; int16_t box_min[3]; int16_t box_max[3]; uint32_t seen; uint16_t radius; "
        f"uint16_t max_step; uint16_t error; uint8_t max_model; uint8_t calibrated; }} {base}_online_t;",
        f"typedef struct {{ {base}_report_t fit; uint32_t change; uint16_t error_before; uint16_t error_after; "
        f"uint8_t status; uint8_t bins; uint8_t adopted; uint8_t step; }} {base}_online_report_t;",
        f"uint8_t {base}_online_init({base}_online_t *state, uint16_t radius, uint16_t max_step, uint8_t max_model);",
        f"uint8_t {base}_online_add({base}_online_t *state, const int16_t raw[3]);",
        f"uint8_t {base}_online_due(const {base}_online_t *state);",
        f"uint8_t {base}_online_refit({base}_online_t *state, {base}_online_report_t *report);",
    ]
    manifest = {
        "kind": "calibration3d",
        "c": {"header": header_name, "cdef": cdef,
              "functions": [line.split("(")[0].split()[-1] for line in cdef if "(" in line]},
        "models": {name: code for code, name in design.models},
        "estimator": "algebraic least squares of the trace-3 quadric (p - c)' Q (p - c) = k; sphere: Q = I, "
                     "ellipsoid7: diagonal Q, ellipsoid10: symmetric Q (design/calibration/kernel3d.py)",
        "min_samples": {str(m): n for m, n in design.min_samples},
        "coverage": {"bins": k3.DIRECTIONS, "axes": [list(a) for a in design.axes],
                     "reach": f"{design.coverage_num}/{design.coverage_den} of the fitted extent",
                     "min_bins": {str(m): n for m, n in design.min_directions}},
        "fit_error": "sqrt(SSR / N) / (2 k), Q16 (NXP's definition: the relative rms radial error)",
        "radius": f"1..{design.max_radius} output counts: the total field",
        "newton_schulz_iterations": design.ns_iterations,
        "agreement_with_float64": "matrix entries within 1 LSB, offsets within 1/256 count of "
                                  "fit_sphere/fit_ellipsoid(algorithm='algebraic') (tests/design/calibration/test_calibration3d_c.py)",
        "state_bytes": 672,
        "online": {"bins": on.BINS, "cube_map_cells": on.CELLS, "refit_after_new_bins": on.REFIT_FRESH,
                   "model_bins": {str(m): n for m, n in on.MODEL_BINS.items()},
                   "adoption": "only when the candidate's error on the buffer is below the adopted one's; with "
                               "max_step > 0 every buffered corrected sample moves by at most max_step counts "
                               "(a step 2^-j of the way, j <= 8), every field in their convex hull by at most "
                               "max_step + 2, the heading by at most asin((max_step + 2) / H)",
                   "state_bytes": 664},
        "proofs": design.proofs(),
    }
    files = {f"include/{header_name}": header, f"src/{base}.c": source, f"src/{base}_online.c": online}
    return EmittedKernel(KERNEL_NAME, files, manifest)
