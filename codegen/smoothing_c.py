"""Emit the thesis's software filters (limit, median, mean, median-average, moving
average) from design.smoothing.SmoothingDesign objects: one header and source each,
the same init/step/process API as the FIR and IIR."""
from __future__ import annotations

from functools import partial

from . import cfmt
from .common_c import fixed_header_name
from .filter_c import declarations, manifest_head, step_and_process
from .kernel import EmittedKernel, FilterApi, threshold
from .render import render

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
    "median_average_block": ("block median-average (the thesis's form): of each block of {n} samples, "
                             "drop the largest and the smallest and average the other {n2}; the output "
                             "changes when a block completes and holds in between"),
}


def emit_smoothing(design, prefix: str, spec_name: str) -> EmittedKernel:
    api = FilterApi(prefix, design.name)
    n = design.window
    macro = f"{api.base}_N".upper()
    members, values = _KIND_CODE[design.kind](design, macro)
    state_bytes = sum(size for _, _, size in members)

    summary = SUMMARIES[design.kind].format(
        n=n, n2=n - 2, threshold=design.threshold,
        rejects=(f"after {design.max_rejects} consecutive rejections the new level is accepted"
                 if design.max_rejects else "a rejected level is never accepted (the thesis's form)"),
        even=", the two middle values averaged for even N" if n % 2 == 0 else "")
    warmup = ("" if not design.variant.windowed else
              " Until N samples have arrived the filter works on the samples so far (no zero-filled start-up).")
    rounding = ("exact: the output is always one of the input samples" if design.error_bound_lsb == 0 else
                "means are rounded to nearest (ties toward +inf): within 0.5 LSB of the exact value")
    doc = f"""\
{api.base}: {summary}.{warmup}

Formats: input and output int16_t (any Q format: the filter is scale-free); every int16 value accepted.

Scaling and overflow behaviour: sums of at most {n} samples are int32_t (|sum| <= {n} * 32768 < 2^31); no saturation can occur. Error: {rounding}.

State: {state_bytes} bytes ({api.state_type}). Call {api.base}_init() before first use."""

    window_define = [f"#define {macro} {n}u", ""] if design.variant.windowed else []
    fresh = design.output_period > 1
    header_body = render("smoothing.h.in", window_define=window_define,
                         members=[f"{ctype} {name};" for ctype, name, _ in members], state_type=api.state_type,
                         declarations=declarations(api, "the initial (empty) state"),
                         fresh=render("block_fresh.h.in", fresh=api.fresh) if fresh else [])
    header_name = f"{api.base}.h"
    header = cfmt.header(design.name, prefix, spec_name, doc, ["<stdint.h>"], header_body)
    sample_fn = f"{design.name}_sample"
    helpers = ""
    if design.variant.sorted_window:
        helpers = _sorted_window(design, api, macro) + "\n"
    if design.variant.keeps_extremes:
        helpers = render("median_average_means.c.in", prefix, macro=macro, **_means(design)) + "\n"
    kind_code = render(f"{design.kind}.c.in", prefix, sample_fn=sample_fn, state_type=api.state_type,
                       init=api.init, **values)
    source_body = helpers + kind_code + "\n" + step_and_process(api, sample_fn)
    source = cfmt.source(spec_name, f"{api.base}: see {header_name}.",
                         [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'], source_body)
    manifest = {
        **manifest_head(design.kind, api, header_name, "within the input range", state_bytes),
        "design": {"window": n, "threshold": design.threshold, "max_rejects": design.max_rejects,
                   "warm_up": "works on the samples so far until N have arrived" if warmup else "none"},
        "fixed_point": {"accumulator": "int32_t", "rounding": "nearest, ties toward +inf",
                        "saturation": "none needed"},
        "error_bound_lsb": design.error_bound_lsb,
        "thresholds": _KIND_THRESHOLDS[design.kind](design),
    }
    return EmittedKernel(design.name, {f"include/{header_name}": header, f"src/{api.base}.c": source}, manifest)


# --- per-kind C: templates/<kind>.c.in ------------------------------------------------------
# Each returns (struct members as (type, name, bytes), the template's values besides the
# names every kind has: sample_fn, state_type, init and the prefix).

def _limit(design, macro):
    if design.max_rejects:
        # rejects never exceeds max_rejects: the accept branch resets it first
        give_up = f" || (state->rejects >= {design.max_rejects}u)"
        on_reject = ["} else {", "    state->rejects++;", "}"]
    else:
        give_up = ""
        on_reject = ["} else if (state->rejects < 65535u) {", "    state->rejects++;", "} else {",
                     "    /* rejection count saturated: keep holding */", "}"]
    members = [("int16_t", "last", 2), ("uint16_t", "rejects", 2), ("uint16_t", "started", 2)]
    return members, {"threshold": design.threshold, "give_up": give_up, "on_reject": on_reject}


def _mean(design, macro):
    members = [("int32_t", "sum", 4), ("uint16_t", "count", 2), ("int16_t", "held", 2),
               ("uint16_t", "first_done", 2), ("uint16_t", "reserved", 2)]
    return members, {"macro": macro, "corrupt_sum": _corrupt_sum(design.window)}


def _moving_average(design, macro):
    members = [("int32_t", "sum", 4), ("int16_t", f"ring[{macro}]", 2 * design.window),
               ("uint16_t", "head", 2), ("uint16_t", "count", 2)]
    return _pad(members), {"macro": macro, "corrupt_sum": _corrupt_sum(design.window),
                           "ring_init": _ring_init(macro)}


def _median(design, macro):
    members = [("int16_t", f"ring[{macro}]", 2 * design.window), ("int16_t", f"sorted[{macro}]", 2 * design.window),
               ("uint16_t", "head", 2), ("uint16_t", "count", 2)]
    return members, {"push": f"{design.name}_push", "ring_init": _ring_init(macro, sorted_too=True)}


def _median_average(design, macro):
    # No sorted window: the output needs only the window's sum and its two extremes.
    # pos: the fill count and the oldest sample's place in one field (the template says how)
    members = [("int32_t", "sum", 4), ("int16_t", f"ring[{macro}]", 2 * design.window),
               ("int16_t", "low", 2), ("int16_t", "high", 2), ("uint16_t", "pos", 2)]
    return _pad(members), {"macro": macro, "lowest": f"{design.name}_lowest", "highest": f"{design.name}_highest",
                           "lowest_scan": _scan(design.window, macro, "<"),
                           "highest_scan": _scan(design.window, macro, ">"),
                           **_means(design), "corrupt_sum": _corrupt_sum(design.window)}


# Windows up to this size search their extremes written out per sample; longer ones loop
# (the written-out search grows the code by a few instructions a sample).
SCAN_UNROLL_MAX = 16


def _scan(n: int, macro: str, better: str) -> list[str] | str:
    """The search of ring[1..n-1] for a sample `better` than best."""
    if n > SCAN_UNROLL_MAX:
        return render("median_average_scan.c.in", macro=macro, better=better)
    return [f"best = (state->ring[{i}] {better} best) ? state->ring[{i}] : best;" for i in range(1, n)]


def _median_average_block(design, macro):
    members = [("int32_t", "sum", 4), ("int16_t", "low", 2), ("int16_t", "high", 2), ("int16_t", "held", 2),
               ("uint16_t", "count", 2), ("uint16_t", "first_done", 2)]
    return _pad(members), {"macro": macro, **_means(design), "corrupt_sum": _corrupt_sum(design.window)}


def _means(design) -> dict:
    """The names of the median-average forms' two means (templates/median_average_means.c.in)."""
    return {"full_mean": f"{design.name}_full_mean", "warm_mean": f"{design.name}_warm_mean"}


def _limit_thresholds(design) -> dict:
    rejects = (threshold([design.max_rejects], "after value rejections in a row the next sample is accepted")
               if design.max_rejects else threshold([65535], "rejections are counted up to value"))
    return {"jump": threshold([design.threshold], "a sample at most value from the last output is accepted"),
            "rejects": rejects}


def _guard_thresholds(design, block: bool, running_sum: bool) -> dict:
    """A window kind's guards (head, count; the running sum) or a block kind's (count; the
    running sum): a state beyond them (only a corrupted one) restarts."""
    n = design.window
    restart = "restarts the block" if block else "restarts the window"
    found = {}
    if not block:
        found["head"] = threshold([n], f"a state with head >= value (only a corrupted state) {restart}")
    found["count"] = threshold([n], f"a state with count {'>=' if block else '>'} value "
                                    f"(only a corrupted state) {restart}")
    if running_sum:
        found["sum"] = threshold(_sum_range(n), f"a state whose running sum is outside [values] (only a corrupted "
                                                f"state) {restart}")
    return found


def _position_thresholds(design) -> dict:
    """The sliding median-average's guards: its one position field (fill count and oldest
    sample's place, < 2N) and the running sum."""
    n = design.window
    return {"pos": threshold([2 * n], "a state with pos >= value (only a corrupted state) restarts the window"),
            "sum": threshold(_sum_range(n), "a state whose running sum is outside [values] (only a corrupted "
                                            "state) restarts the window")}


# The constants of each kind's guards (templates/<kind>.c.in), for boundary tests
# (tests/design/test_corrupted_state.py draws states exactly there and one beyond).
_KIND_THRESHOLDS = {
    "limit": _limit_thresholds,
    "mean": partial(_guard_thresholds, block=True, running_sum=True),
    "median": partial(_guard_thresholds, block=False, running_sum=False),
    "median_average": _position_thresholds,
    "moving_average": partial(_guard_thresholds, block=False, running_sum=True),
    "median_average_block": partial(_guard_thresholds, block=True, running_sum=True),
}


def _sum_range(n: int) -> tuple[int, int]:
    """The running sum of at most n int16 samples lies in this range."""
    return -32768 * n, 32767 * n


def _corrupt_sum(n: int) -> str:
    """C condition: the running sum of at most n int16 samples is outside its range,
    which only a corrupted state can give (then the filter restarts, defined)."""
    low, high = _sum_range(n)
    return f"(state->sum > {high}) || (state->sum < {low})"


_KIND_CODE = {"limit": _limit, "mean": _mean, "moving_average": _moving_average,
              "median": _median, "median_average": _median_average,
              "median_average_block": _median_average_block}


def _pad(members):
    """Round the struct to a multiple of 4 bytes, as the compiler will (int32 member)."""
    size = sum(s for _, _, s in members)
    return members + ([("uint16_t", "reserved", 2)] if size % 4 else [])


def _ring_init(macro: str, sorted_too: bool = False) -> str:
    """Init statements of a window filter: empty ring (and sorted copy), head and count 0."""
    return render("ring_init.c.in", macro=macro, sorted_reset=["state->sorted[i] = 0;"] if sorted_too else [])


def _sorted_window(design, api, macro: str) -> str:
    """The median's sliding sorted window: the ring keeps arrival order, `sorted` the same
    samples in ascending order; a new sample replaces the oldest."""
    return render("sorted_window.c.in", push=f"{design.name}_push", state_type=api.state_type, macro=macro)
