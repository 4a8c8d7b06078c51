"""Emit <prefix>_setreset (set/reset of AMR bridges) from a design.setreset.SetResetDesign.
The C is templates/setreset.*.in; the design supplies the shift, the formats and the
bounds the header states."""
from __future__ import annotations

from ..design.setreset import ESTIMATE_LIMIT, PAIR_SCALE
from . import cfmt
from .common_c import fixed_header_name
from .kernel import EmittedKernel
from .render import render


def setreset_signatures(prefix: str) -> dict:
    base = f"{prefix}_setreset"
    state = f"{base}_state_t"
    return {
        "split": f"void {base}_split(const int16_t set[3], const int16_t reset[3], int16_t field[3], "
                 f"int16_t offset[3])",
        "init": f"void {base}_init({state} *state)",
        "update": f"void {base}_update({state} *state, const int16_t set[3], const int16_t reset[3], "
                  f"int16_t field[3])",
        "offset": f"void {base}_offset(const {state} *state, int16_t offset[3])",
        "correct": f"void {base}_correct(const {state} *state, const int16_t raw[3], uint8_t polarity, "
                   f"int16_t field[3])",
    }


def emit_setreset(design, prefix: str, spec_name: str) -> EmittedKernel:
    base = f"{prefix}_setreset"
    header_name = f"{base}.h"
    state_t = f"{base}_state_t"
    k, q = design.estimate_shift, design.frac_bits
    spec = design.spec
    n = cfmt.number
    update = (f"state->offset[i] = pair;       /* k = 0: the last pair alone */" if k == 0 else
              f"state->offset[i] = estimate + {prefix}_round_shift(pair - estimate, {prefix.upper()}_SETRESET_SHIFT);")
    # the shift k (spec estimate_shift), for k >= 1 (k = 0 keeps the last pair: nothing shifts)
    shift_define = ([] if k == 0 else
                    ["/* The running estimate's shift k (spec estimate_shift): each pair moves it by 2^-k. */",
                     f"#define {prefix.upper()}_SETRESET_SHIFT {k}u"])
    doc = f"""\
{base}: set/reset of AMR bridges (HMC1021/1022 and the like). An AMR bridge reads offset + field after a set pulse on its strap and offset - field after a reset pulse (the pulse flips the film's magnetisation, so the sign of the sensitivity, not the offset): from one reading of each, field = (set - reset) / 2 and offset = (set + reset) / 2. A running estimate of the offset lets the firmware pulse every N samples and correct the samples read in between.

Sign convention: the set reading is the one whose sign is the sensor axis [heading] mag_axes was written for (set = +field + offset). A strap driver wired the other way round negates every field (heading 180 deg off): swap the two arguments. Bench check: +x pointing north, level: after a set pulse x reads above the offset.

Inputs: int16_t bridge readings in counts, any value, per axis x, y, z in sensor axes (all three straps pulsed together); the outputs are the magnetometer's raw sensor-axis field, the first stage of the frames (docs/frames.md): sensor axes -> per-sensor calibration -> axis map and mounting rotation -> body frame -> heading.

{base}_split: field = trunc((set - reset) / 2) (C division, toward zero), offset = set - field. Exact integer arithmetic: field + offset == set, |field - (set - reset)/2| <= 1/2 and |offset - (set + reset)/2| <= 1/2 (both 0 when set - reset is even), offset lies between set and reset, both always fit int16_t.

{base}_update: the first pair sets the estimate to its offset, every later one moves it by 2^-k of the difference, k = {k} (spec estimate_shift{'; k = 0: the last pair alone' if k == 0 else ''}): estimate += round_shift(pair - estimate, k) in Q{q} counts, pair = (set + reset) 2^{q - 1} exact. Scaling and overflow: the estimate stays between the smallest and the largest pair offset seen (|pair|, |estimate| <= 2^29, differences <= 2^30: int32_t throughout). Rounding: |estimate - exact exponential average| <= {n(design.rounding_bound_counts)} counts. Noise: the estimate's variance is {n(design.noise_gain)} x the pair offset's (a pair offset's is half a reading's). Tracking: an offset moving by at most D counts from one pair to the next is followed within D (2^k - 1) at a pulse and D 2^k up to the next pulse; for the spec's {n(spec.max_drift_counts_per_s)} counts/s and a pair every {spec.pulse_interval} samples at {n(design.sample_rate_hz)} Hz, D = {n(design.drift_per_pair_counts)} counts: within {n(design.tracking_bound_counts)} counts.

{base}_correct: a sample read after the last pulse, polarity (its bit 0) {prefix.upper()}_SETRESET_SET (field = raw - estimate) or {prefix.upper()}_SETRESET_RESET (field = estimate - raw): raw 2^{q} - estimate (|.| <= 2^30), rounded to counts (half up) and saturated to int16_t. Error against the true field, no noise: <= 1/2 + {n(design.rounding_bound_counts)} + {n(design.tracking_bound_counts)} = {n(design.correction_bound_counts)} counts. Before the first pair the estimate is 0.

State: {state_t} ({4 * 3 + 4} bytes), {base}_init() first. A corrupted estimate (outside +-2^29) restarts from the next pair and is clamped by {base}_correct and {base}_offset: defined for every state. No division except the exact halving of split."""
    sig = setreset_signatures(prefix)
    header_body = render("setreset.h.in", prefix, polarity_set=design.polarity_codes["SET"],
                         polarity_reset=design.polarity_codes["RESET"], frac_bits=q, shift_define=shift_define)
    header = cfmt.header("setreset", prefix, spec_name, doc, ["<stdint.h>"], header_body)
    source_body = render("setreset.c.in", prefix, limit=ESTIMATE_LIMIT, pair_scale=PAIR_SCALE, frac_bits=q,
                         one=1 << q, update=update)
    source = cfmt.source(spec_name, f"{base}: see {header_name}.", [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'],
                         source_body)
    manifest = {
        "kind": "setreset",
        "c": {
            "header": header_name,
            "state_type": state_t,
            **sig,
            "cdef": [f"#define {prefix.upper()}_SETRESET_SET ...", f"#define {prefix.upper()}_SETRESET_RESET ...",
                     f"typedef struct {{ int32_t offset[3]; uint32_t pairs; }} {state_t};",
                     *(f"{s};" for s in sig.values())],
        },
        "convention": "set reading = +field + offset, reset reading = -field + offset, per axis",
        "estimate": {"format": f"Q{q} counts, int32_t", "shift": k, "pulse_interval": spec.pulse_interval,
                     "ranges": design.ranges},
        "error_bound_counts": {
            "split": 0.5,
            "estimate_rounding": float(n(design.rounding_bound_counts)),
            "tracking": float(n(design.tracking_bound_counts)),
            "correction": float(n(design.correction_bound_counts)),
            "tracking_for": {"max_drift_counts_per_s": spec.max_drift_counts_per_s,
                             "drift_per_pair_counts": float(n(design.drift_per_pair_counts))},
        },
        "noise_gain": float(n(design.noise_gain)),
        "state_bytes": 16,
    }
    return EmittedKernel("setreset", {f"include/{header_name}": header, f"src/{base}.c": source}, manifest)
