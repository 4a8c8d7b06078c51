"""Emit the thesis's software filters (limit, median, mean, median-average, moving
average) from design.smoothing.SmoothingDesign objects: one header and source each,
the same init/step/process API as the FIR and IIR."""
from __future__ import annotations

from . import cfmt
from .common_c import fixed_header_name
from .kernel import EmittedKernel, FilterApi, process_function, q15_io

# What each kind computes, for its header (N and the threshold are filled in).
SUMMARIES = {
    "limit": ("limit (jump-rejection) filter: y[n] = x[n] if |x[n] - y[n-1]| <= {threshold}, "
              "else y[n-1]; {rejects}"),
    "median": "median of the last {n} samples (sliding window){even}",
    "mean": ("arithmetic mean of consecutive blocks of {n} samples: the output changes when a "
             "block completes and holds in between (the thesis's mean of N)"),
    "median_average": ("median-average (anti-pulse) filter: of the last {n} samples, drop the "
                       "largest and the smallest and average the other {n2} (sliding window)"),
    "moving_average": "recursive moving average of the last {n} samples (running sum)",
}


def emit_smoothing(design, prefix: str, spec_name: str) -> EmittedKernel:
    api = FilterApi(prefix, design.name)
    n = design.window
    macro = f"{api.base}_N".upper()
    members, body, init = _KIND_CODE[design.kind](design, macro, prefix)
    state_bytes = sum(size for _, _, size in members)

    summary = SUMMARIES[design.kind].format(
        n=n, n2=n - 2, threshold=design.threshold,
        rejects=(f"after {design.max_rejects} consecutive rejections the new level is accepted"
                 if design.max_rejects else "a rejected level is never accepted (the thesis's form)"),
        even=", the two middle values averaged for even N" if n % 2 == 0 else "")
    warmup = ("" if design.kind == "limit" else
              " Until N samples have arrived the filter works on the samples so far (no zero-filled start-up).")
    rounding = ("exact: the output is always one of the input samples" if design.error_bound_lsb == 0 else
                "means are rounded to nearest (ties toward +inf): within 0.5 LSB of the exact value")
    doc = f"""\
{api.base}: {summary}.{warmup}

Formats: input and output int16_t (any Q format: the filter is scale-free); every int16 value accepted.

Scaling and overflow behaviour: sums of at most {n} samples are int32_t (|sum| <= {n} * 32768 < 2^31); no saturation can occur. Error: {rounding}.

State: {state_bytes} bytes ({api.state_type}). Call {api.base}_init() before first use."""

    member_lines = "\n".join(f"    {ctype} {name};" for ctype, name, _ in members)
    window_macro = "" if design.kind == "limit" else f"#define {macro} {n}u\n\n"
    header_body = f"""\
{window_macro}typedef struct {{
{member_lines}
}} {api.state_type};

{api.declarations("the initial (empty) state")}"""
    header_name = f"{api.base}.h"
    header = cfmt.header(design.name, prefix, spec_name, doc, ["<stdint.h>"], header_body)
    sample_fn = f"{design.name}_sample"
    helpers = ""
    if design.kind in ("median", "median_average"):
        keeps_sum = design.kind == "median_average"
        helpers = _SORTED_WINDOW_HELPERS.format(
            state=api.state_type, macro=macro, kind=design.name,
            sum_remove="        state->sum -= (int32_t)oldest;" if keeps_sum else "",
            sum_check=f" || {_corrupt_sum(design.window)}" if keeps_sum else "",
            sum_reset="\n        state->sum = 0;" if keeps_sum else "",
            sum_add="    state->sum += (int32_t)x;" if keeps_sum else "")
        helpers = "\n".join(line for line in helpers.split("\n") if line.strip() or not line)
    source_body = f"""\
{helpers}static inline int16_t {sample_fn}({api.state_type} *state, int16_t x)
{{
{cfmt.indent(body)}
}}

{api.init_and_step(init, sample_fn)}
{process_function(api, sample_fn)}"""
    source = cfmt.source(spec_name, f"{api.base}: see {header_name}.",
                         [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'], source_body)
    manifest = {
        "kind": design.kind,
        "c": {"header": header_name, "state_type": api.state_type, **api.signatures()},
        "input": q15_io("any int16 sequence"),
        "output": q15_io("within the input range"),
        "state_bytes": state_bytes,
        "design": {"window": n, "threshold": design.threshold, "max_rejects": design.max_rejects,
                   "warm_up": "works on the samples so far until N have arrived" if warmup else "none"},
        "fixed_point": {"accumulator": "int32_t", "rounding": "nearest, ties toward +inf",
                        "saturation": "none needed"},
        "error_bound_lsb": design.error_bound_lsb,
    }
    return EmittedKernel(design.name, {f"include/{header_name}": header, f"src/{api.base}.c": source}, manifest)


# --- per-kind C --------------------------------------------------------------------------
# Each returns (struct members as (type, name, bytes), step body, init body).

def _limit(design, macro, p):
    if design.max_rejects:
        # rejects never exceeds max_rejects: the accept branch resets it first
        give_up = f" || (state->rejects >= {design.max_rejects}u)"
        count = "} else {\n    state->rejects++;\n}"
    else:
        give_up = ""
        count = ("} else if (state->rejects < 65535u) {\n    state->rejects++;\n} else {\n"
                 "    /* rejection count saturated: keep holding */\n}")
    body = f"""\
const int32_t jump = (int32_t)x - (int32_t)state->last;
uint32_t magnitude;
if (jump < 0) {{
    magnitude = (uint32_t)(-jump);
}} else {{
    magnitude = (uint32_t)jump;
}}
if ((state->started == 0u) || (magnitude <= {design.threshold}u){give_up}) {{
    state->last = x;
    state->rejects = 0u;
    state->started = 1u;
{count}
return state->last;"""
    init = "state->last = 0;\nstate->rejects = 0u;\nstate->started = 0u;"
    members = [("int16_t", "last", 2), ("uint16_t", "rejects", 2), ("uint16_t", "started", 2)]
    return members, body, init


def _mean(design, macro, p):
    body = f"""\
if (((uint32_t)state->count >= {macro}) || {_corrupt_sum(design.window)}) {{
    /* only a corrupted state gets here: restart the block (defined behaviour) */
    state->sum = 0;
    state->count = 0u;
}}
state->sum += (int32_t)x;
state->count++;
if ((uint32_t)state->count == {macro}) {{
    state->held = {p}_mean_round(state->sum, {macro});
    state->sum = 0;
    state->count = 0u;
    state->first_done = 1u;
}} else if (state->first_done == 0u) {{
    state->held = {p}_mean_round(state->sum, (uint32_t)state->count);
}} else {{
    /* inside a block: hold the last block's mean */
}}
return state->held;"""
    init = "state->sum = 0;\nstate->count = 0u;\nstate->held = 0;\nstate->first_done = 0u;"
    members = [("int32_t", "sum", 4), ("uint16_t", "count", 2), ("int16_t", "held", 2),
               ("uint16_t", "first_done", 2), ("uint16_t", "reserved", 2)]
    return members, body, init


def _moving_average(design, macro, p):
    body = f"""\
uint32_t head = (uint32_t)state->head;
if ((head >= {macro}) || ((uint32_t)state->count > {macro}) || {_corrupt_sum(design.window)}) {{
    /* only a corrupted state gets here: restart the window (defined behaviour) */
    head = 0u;
    state->count = 0u;
    state->sum = 0;
}}
if ((uint32_t)state->count < {macro}) {{
    state->count++;
}} else {{
    state->sum -= (int32_t)state->ring[head];
}}
state->sum += (int32_t)x;
state->ring[head] = x;
head++;
if (head == {macro}) {{
    head = 0u;
}}
state->head = (uint16_t)head;
return {p}_mean_round(state->sum, (uint32_t)state->count);"""
    init = _ring_init(macro) + "\nstate->sum = 0;"
    members = [("int32_t", "sum", 4), ("int16_t", f"ring[{macro}]", 2 * design.window),
               ("uint16_t", "head", 2), ("uint16_t", "count", 2)]
    return _pad(members), body, init


def _median(design, macro, p):
    body = f"""\
const uint32_t m = {design.name}_push(state, x);
int16_t result;
if ((m & 1u) != 0u) {{
    result = state->sorted[m / 2u];
}} else {{
    const int32_t pair = (int32_t)state->sorted[(m / 2u) - 1u] + (int32_t)state->sorted[m / 2u];
    result = {p}_mean_round(pair, 2u);
}}
return result;"""
    members = [("int16_t", f"ring[{macro}]", 2 * design.window), ("int16_t", f"sorted[{macro}]", 2 * design.window),
               ("uint16_t", "head", 2), ("uint16_t", "count", 2)]
    return members, body, _ring_init(macro, sorted_too=True)


def _median_average(design, macro, p):
    body = f"""\
const uint32_t m = {design.name}_push(state, x);
int32_t total = state->sum;
uint32_t used = m;
if (m >= 3u) {{
    total -= (int32_t)state->sorted[0] + (int32_t)state->sorted[m - 1u];
    used = m - 2u;
}}
return {p}_mean_round(total, used);"""
    members = [("int32_t", "sum", 4), ("int16_t", f"ring[{macro}]", 2 * design.window),
               ("int16_t", f"sorted[{macro}]", 2 * design.window), ("uint16_t", "head", 2), ("uint16_t", "count", 2)]
    return members, body, _ring_init(macro, sorted_too=True) + "\nstate->sum = 0;"


def _corrupt_sum(n: int) -> str:
    """C condition: the running sum of at most n int16 samples is outside its range,
    which only a corrupted state can give (then the filter restarts, defined)."""
    return f"(state->sum > {32767 * n}) || (state->sum < {-32768 * n})"


_KIND_CODE = {"limit": _limit, "mean": _mean, "moving_average": _moving_average,
              "median": _median, "median_average": _median_average}


def _pad(members):
    """Round the struct to a multiple of 4 bytes, as the compiler will (int32 member)."""
    size = sum(s for _, _, s in members)
    return members + ([("uint16_t", "reserved", 2)] if size % 4 else [])


def _ring_init(macro: str, sorted_too: bool = False) -> str:
    sorted_line = "\n    state->sorted[i] = 0;" if sorted_too else ""
    return f"""\
uint32_t i;
for (i = 0u; i < {macro}; i++) {{
    state->ring[i] = 0;{sorted_line}
}}
state->head = 0u;
state->count = 0u;"""


# The sliding sorted window shared by median and median-average: the ring keeps arrival
# order, `sorted` the same samples in ascending order; a new sample replaces the oldest.
_SORTED_WINDOW_HELPERS = """\
/* Add x to the window (replacing the oldest once full); returns the window size. */
static uint32_t {kind}_push({state} *state, int16_t x)
{{
    uint32_t head = (uint32_t)state->head;
    uint32_t m = (uint32_t)state->count;
    uint32_t at;
    if ((head >= {macro}) || (m > {macro}){sum_check}) {{
        /* only a corrupted state gets here: restart the window (defined behaviour) */
        head = 0u;
        m = 0u;{sum_reset}
    }}
    if (m < {macro}) {{
        /* filling: x goes in at the end and moves down past the larger values */
        at = m;
        m++;
        state->count = (uint16_t)m;
        while ((at > 0u) && (state->sorted[at - 1u] > x)) {{
            state->sorted[at] = state->sorted[at - 1u];
            at--;
        }}
    }} else {{
        /* full: x takes the oldest sample's place in the sorted window, then moves to its
           own; only the values between the two shift (few on a slowly varying signal) */
        const int16_t oldest = state->ring[head];
        at = 0u;
        while ((at < (m - 1u)) && (state->sorted[at] != oldest)) {{
            at++;
        }}
        while ((at < (m - 1u)) && (state->sorted[at + 1u] < x)) {{
            state->sorted[at] = state->sorted[at + 1u];
            at++;
        }}
        while ((at > 0u) && (state->sorted[at - 1u] > x)) {{
            state->sorted[at] = state->sorted[at - 1u];
            at--;
        }}
{sum_remove}
    }}
    state->sorted[at] = x;
{sum_add}
    state->ring[head] = x;
    head++;
    if (head == {macro}) {{
        head = 0u;
    }}
    state->head = (uint16_t)head;
    return m;
}}

"""
