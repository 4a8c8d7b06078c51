"""Emit the straight-line IIR cascade of a design.iir.IirDesign, in its structure:

    q15  int16 states and 32-bit accumulators, complementary form y = x - w
         (templates/iir.h.in, iir.c.in)
    q31  int32 states, 64-bit accumulator (templates/iir_q31*.in)

The section statements are computed here; the rest of the C is templates."""
from __future__ import annotations

from . import cfmt, iir_dsp
from .common_c import SSAT_GUARD, fixed_header_name
from .iir_dsp import IirDspPlan
from .filter_c import declarations, manifest_head, step_and_process
from .kernel import EmittedKernel, FilterApi, figures_entry, round_floats
from .render import render

QUANTISER_CALL = {"nearest": "round_shift", "toward_zero": "shift_toward_zero"}
Q31_QUANTISER_CALL = {"nearest": "round", "toward_zero": "toward_zero"}
DSP_DOC = """\
Arm DSP-extension path (Cortex-M4/M7/M33 with DSP ...), in the block function only (step() is the portable per-sample code on every core): the ACLE intrinsics of arm_acle.h for the multiplies; PKHBT and SSAT (with its shift) as one instruction of inline assembly each under GCC and Clang, which make neither from C, and C everywhere else.

The block keeps each node's two newest values in one word (newest in the low half) for the whole call (read from hist[] at its start, written back at its end) and ages it by one PKHBT a sample. A section multiplies a word by the packed (coefficient, coefficient) constant with SMLAD, two products in one instruction, or uses SMLABB / SMLATB where one of the two coefficients is 0.

Exactness: the accumulator receives the same products as the portable path's (the numerator's pattern or differenced form expanded into its integer coefficients), in another order. SMLAD and SMLABB add modulo 2^32 (defined; the Q flag they set is never read) and the design proves the exact sum fits in int32_t, so the accumulator equals the portable path's. SSAT #16 with ASR #c of acc + 2^(c-1) is sat16(round_shift(acc, c)) (the emitter checks that the accumulator bound leaves room for 2^(c-1)), so every output and state equals the portable path's bit for bit."""
SAT_DOC = """\
Saturation and rounding of the cascade (both paths): on Arm cores with SSAT (ARMv7-M and later: Cortex-M3, M4, M7, M33 ...) under GCC or Clang, one SSAT each, whose optional arithmetic shift also does a round-to-nearest quantiser's shift; on every other core and compiler the portable {p}_sat16 and {p}_round_shift. Both compute the same values."""
STRUCTURE_TEXT = {
    "q15": "direct form I cascade of int16 states, 32-bit accumulators, complementary form y = x - w",
    "q31": "direct form I cascade of int32 states, Q30 coefficients, 64-bit accumulator",
}


def emit_iir(design, prefix: str, spec_name: str, name: str = "iir") -> EmittedKernel:
    api = FilterApi(prefix, name)
    words_macro = f"{api.base}_STATE_WORDS".upper()
    header_name = f"{api.base}.h"
    state_bytes = design.state_bytes()
    if design.structure == "q31":
        header_body, source_body = _q31_bodies(design, prefix, api, name)
    else:
        header_body, source_body = _q15_bodies(design, prefix, api, name, words_macro)
    header = cfmt.header(name, prefix, spec_name, _doc(design, api, state_bytes), ["<stdint.h>"], header_body)
    source = cfmt.source(spec_name, f"{api.base}: see {header_name}.",
                         [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'], source_body)
    manifest = {
        **manifest_head("iir", api, header_name, "saturated to int16", state_bytes),
        "design": {
            "method": "Butterworth (scipy.signal.butter), bilinear",
            "order": design.order,
            "order_choice": design.order_choice,
            "cutoff_hz": float(cfmt.number(design.cutoff_hz)),
            "sos_float": [round_floats(row) for row in design.sos_float],
            "section_order": list(design.section_order),
            "section_order_choice": design.section_order_choice,
            "structure": design.structure,
            "structure_choice": design.structure_choice,
            "candidates": [c.as_dict() for c in design.candidates],
        },
        "fixed_point": {
            "structure": STRUCTURE_TEXT[design.structure],
            "form": design.form,
            "state_bits": design.state_bits,
            "scaling": ("L1 norm at every state (no overflow for any input)" if design.structure == "q15" else
                        "every node's DC gain a power of two, as large as the L1 overflow proof allows"),
            "accumulator": f"int{design.acc_bits}_t",
            "headroom_bits": design.headroom_bits,
            "output_shift": design.output_shift,
            "history_words": list(design.history),
            "min_overflow_margin_bits": float(cfmt.number(design.min_overflow_margin_bits)),
            "sections": [_section_entry(s) for s in design.sections],
        },
        "error_bound_lsb": float(cfmt.number(design.error_bound_lsb)),
        "error_bound_terms_lsb": {
            "coefficients": float(cfmt.number(design.coefficient_error_lsb)),
            "rounding": float(cfmt.number(design.rounding_error_lsb)),
            "rounding_inside": float(cfmt.number(design.internal_rounding_lsb)),
        },
        "noise_rms_lsb": float(cfmt.number(design.noise_rms_lsb)),
        "noise_gain": float(cfmt.number(design.noise_gain)),
        "dc": {"exact": design.dc.exact, "settling_samples": design.dc.settling_samples,
               "proof": design.dc.argument},
        "zero_input": {"output_zero_after_samples": design.dc.settling_samples,
                       "states_reach_zero": design.states_reach_zero},
        "limit_cycle_free": design.states_reach_zero,
        "estimated_cycles": {core: round(v, 1) for core, v in design.estimated_cycles.items()},
        "figures": figures_entry(design.float_figures, design.quantised_figures),
    }
    return EmittedKernel(name, {f"include/{header_name}": header, f"src/{api.base}.c": source}, manifest)


def _doc(design, api: FilterApi, state_bytes: int) -> str:
    count = len(design.sections)
    rows = []
    for i, s in enumerate(design.sections):
        rows.append(f"  {i + 1}  order {s.order}  Q{s.frac_bits}  b: {_numerator_text(s)}  a: "
                    f"{' '.join(str(a) for a in s.a_int)}  state {s.quantiser}, |v| <= {cfmt.number(s.state_bound)}")
    if design.structure == "q31":
        formats = (f"Formats: input x and output y are int16_t Q15 (full range accepted). Each section accumulates "
                   f"in int64_t, coefficients Q30 in int32_t, and keeps its output as an int32_t state holding "
                   f"2^f times its DC-normalised value (f = {', '.join(str(s.node_exponent) for s in design.sections)}); "
                   "the numerator constants follow from unit DC gain in integer arithmetic. The output is the last "
                   f"accumulator / 2^{design.output_shift}, rounded to nearest and saturated.")
        shape = "H(z) = prod_i (b_i(z) / 2^c_i) / (1 + a1_i z^-1 + a2_i z^-2) / 2^f_last"
    else:
        formats = ("Formats: input x and output y are int16_t Q15 (full range accepted). Complementary form: "
                   "the sections compute w = (1 - H) x, whose first numerator has the exact integer factor "
                   "(1 - z^-1), and y = sat16(x - w). Each section accumulates in int32_t and keeps its output as "
                   "an int16_t state; states are L1-scaled (the gain from x to every state has L1 norm below 1, "
                   f"rounding included), the last holds w scaled by 2^-{design.headroom_bits}.")
        shape = f"1 - H(z) = prod_i (b_i(z) / 2^c_i) / (1 + a1_i z^-1 + a2_i z^-2) * 2^{design.headroom_bits}"
    states = ("every section's state reaches exactly 0 (no zero-input limit cycle, checked exhaustively)"
              if design.states_reach_zero else
              "the output is exactly 0; a state may keep a residue below its limit-cycle bound (manifest)")
    return f"""\
{api.base}: order-{design.order} Butterworth low-pass, cutoff {cfmt.number(design.cutoff_hz)} Hz at fs = {cfmt.number(design.sample_rate_hz)} Hz, structure {design.structure}: {STRUCTURE_TEXT[design.structure]}, {count} sections sharing their histories.

  {shape}

Sections in execution order (integers in Q(c)):

{chr(10).join(rows)}

{formats}

Scaling and overflow behaviour: for every input sequence no state leaves its word and no accumulator overflows (smallest margin {design.min_overflow_margin_bits:.4f} bits); for any state words at all (a corrupted state) every operation stays defined.

Exact DC: a constant input x gives exactly x from sample {design.dc.settling_samples} of the constant on, for every int16 x and from any state reached from init (no dead band). Zero input gives exactly 0 from then on; {states}.

Error: |y - clip(y_float)| <= {cfmt.number(design.error_bound_lsb)} LSB for every input, y_float being the unquantised design in exact arithmetic ({cfmt.number(design.coefficient_error_lsb)} LSB from coefficient quantisation, {cfmt.number(design.rounding_error_lsb)} LSB from rounding). Rounding noise {cfmt.number(design.noise_rms_lsb)} LSB rms (white-noise model).

Response: passband ripple {design.quantised_figures.passband_ripple_db:.3f} dB over 0..{cfmt.number(design.spec.passband_edge_hz)} Hz, stopband attenuation {design.quantised_figures.stopband_attenuation_db:.2f} dB from {cfmt.number(design.spec.stopband_edge_hz)} Hz (quantised).

State: {state_bytes} bytes ({api.state_type}). Call {api.base}_init() before first use."""


def _numerator_text(s) -> str:
    if s.pattern is None and s.differenced:
        return f"(1 - z^-1) * ({' '.join(str(r) for r in s.rest_int)})"
    if s.pattern is None:
        return " ".join(str(b) for b in s.b_int)
    gain = f"{s.gain_int} * 2^{s.gain_shift}" if s.gain_shift else str(s.gain_int)
    return f"{gain} * ({' '.join(str(p) for p in s.pattern)})"


def _section_entry(s) -> dict:
    return {
        "order": s.order,
        "coefficient_format": f"Q{s.frac_bits}",
        "numerator_pattern": list(s.pattern) if s.pattern else None,
        "numerator_form": s.numerator,
        "gain_int": s.gain_int,
        "gain_shift": s.gain_shift,
        "differenced_rest_int": list(s.rest_int) if s.differenced else None,
        "b_int": list(s.b_int),
        "a_int": list(s.a_int),
        "b_float": round_floats(s.b_float),
        "a_float": round_floats(s.a_float),
        "state_quantiser": s.quantiser,
        "node_exponent": s.node_exponent,
        "state_limit": s.state_limit,
        "state_bound": float(cfmt.number(s.state_bound)),
        "accumulator_max_abs": s.acc_max_abs,
        "accumulator_max_any_state": s.acc_max_any,
        "limit_cycle_free": s.limit_cycle_free,
        "limit_cycle_box": s.limit_cycle_box,
        "limit_cycle_check": s.limit_cycle.as_dict(),
    }


def _layout(design, arrays) -> str:
    """The state layout comment: arrays = [(array name, first node, last node)]."""
    lines = []
    for array, nodes in arrays:
        offset = 0
        for j in nodes:
            n = design.history[j]
            if n:
                what = "input x" if j == 0 else f"section {j} output"
                lines.append(f"  {array}[{offset}..{offset + n - 1}]: {what}, newest first")
                offset += n
    return cfmt.block_comment("State layout:\n\n" + "\n".join(lines))


# --- q15: int16 states, complementary form ---------------------------------------------------

def _q15_bodies(design, prefix: str, api: FilterApi, name: str, words_macro: str) -> tuple[str, str]:
    offsets = [sum(design.history[:j]) for j in range(len(design.history))]
    header_body = render("iir.h.in", words_macro=words_macro, words=design.state_words(), base=api.base,
                         state_type=api.state_type, declarations=declarations(api))
    sample_fn = f"{name}_sample"
    count = len(design.sections)
    node_vars = [f"int16_t v{j};" for j in range(1, count + 1)]
    portable = step_and_process(api, sample_fn)
    always = f"{api.base}_ALWAYS_INLINE".upper()
    plan = IirDspPlan.build(design)
    if plan is None:
        dsp_include, processes = [], portable
    else:
        dsp_include = render("iir_dsp_include.c.in").splitlines() + [""]
        processes = render("iir_dsp_guard.c.in", dsp_path=_q15_dsp_path(design, prefix, api, name, plan, offsets,
                                                                      node_vars, always),
                           step=api.step, sample_fn=sample_fn, step_and_process=portable)
    sat_helpers = render("iir_sat.c.in", prefix, doc=cfmt.block_comment(SAT_DOC.format(p=prefix)), name=name, always=always,
                         ssat_guard=SSAT_GUARD, round_functions="\n\n".join(
                             render("iir_sat_round.c.in", prefix, name=name, always=always, ssat_guard=SSAT_GUARD,
                                    shift=q, shift_less=q - 1, half=1 << (q - 1))
                             for q in iir_dsp.round_shifts(design)))
    source_body = render("iir.c.in", dsp_include=dsp_include, sat_helpers=sat_helpers,
                         layout=_layout(design, [("hist", range(count + 1))]),
                         sample_fn=sample_fn, state_type=api.state_type, node_vars=node_vars,
                         cascade=_q15_cascade(design, offsets, prefix, name), init=api.init, words_macro=words_macro,
                         step_and_process=processes)
    return header_body, source_body


def _q15_dsp_path(design, prefix: str, api: FilterApi, name: str, plan: IirDspPlan, offsets, node_vars,
                  always: str) -> str:
    """The Arm DSP-extension block function (templates/iir_dsp.c.in)."""
    loads, stores = iir_dsp.state_words(plan, offsets, name)
    doc = cfmt.block_comment(DSP_DOC)
    return render("iir_dsp.c.in", prefix, doc=doc, name=name, always=always, block_signature=api.process, loads=loads,
                  stores=stores, node_vars=[v.replace("int16_t", "int32_t") for v in node_vars],
                  cascade=iir_dsp.cascade(plan, design, prefix, name, QUANTISER_CALL))


def _q15_cascade(design, offsets, prefix: str, name: str) -> str:
    lines = []
    count = len(design.sections)
    for i, s in enumerate(design.sections):
        u = "x" if i == 0 else f"v{i}"
        v = f"v{i + 1}"
        inputs = [f"(int32_t){u}"] + [f"(int32_t)h[{offsets[i] + m}]" for m in range(len(s.b_int) - 1)]
        v_hist = [f"(int32_t)h[{offsets[i + 1] + m}]" for m in range(s.order)]
        lines.append(f"/* section {i + 1}: order {s.order}, Q{s.frac_bits}, state {s.quantiser} */")
        if s.pattern:
            lines.append(f"acc = {cfmt.int_literal(s.gain_int)} * ({_signed_sum(s.pattern, inputs)});")
        elif s.differenced:
            for j, r in enumerate(s.rest_int):
                if r:
                    lines.append(f"acc {'=' if j == 0 else '+='} "
                                 f"{cfmt.int32_term(r, f'({inputs[j]} - {inputs[j + 1]})')};")
        else:
            for j, (b, operand) in enumerate(zip(s.b_int, inputs)):
                lines.append(f"acc {'=' if j == 0 else '+='} {cfmt.int32_term(b, operand)};")
        for a, operand in zip(s.a_int, v_hist):
            lines.append(f"acc -= {cfmt.int32_term(a, operand)};")
        lines.extend(iir_dsp.outputs(design, i, prefix, name, QUANTISER_CALL, "(int16_t)"))
        lines.extend(_shift_history("h", offsets[i], design.history[i], u))
    lines.extend(_shift_history("h", offsets[count], design.history[count], f"v{count}"))
    return "\n".join(lines)


def _signed_sum(pattern, operands) -> str:
    """sum p_j operand_j as C: + and - between terms, |p| > 1 as a product."""
    text = ""
    for p, operand in zip(pattern, operands):
        if p == 0:
            continue
        term = operand if abs(p) == 1 else f"({abs(p)} * {operand})"
        if not text:
            text = term if p > 0 else f"-{term}"
        else:
            text += f" {'+' if p > 0 else '-'} {term}"
    return text


# --- q31: int32 states, 64-bit accumulator ----------------------------------------------------

def _q31_bodies(design, prefix: str, api: FilterApi, name: str) -> tuple[str, str]:
    count = len(design.sections)
    nodes_macro = f"{api.base}_NODE_WORDS".upper()
    inputs_macro = f"{api.base}_INPUT_WORDS".upper()
    node_words = design.state_words() - design.history[0]
    header_body = render("iir_q31.h.in", nodes_macro=nodes_macro, inputs_macro=inputs_macro,
                         node_words=node_words, input_words=design.history[0], base=api.base,
                         state_type=api.state_type, declarations=declarations(api))
    used = sorted({s.quantiser for s in design.sections}, key=list(Q31_QUANTISER_CALL).index)
    quantisers = "\n\n".join(render(f"iir_q31_{q}.c.in", name=name) for q in used)
    sample_fn = f"{name}_sample"
    source_body = render("iir_q31.c.in", prefix, layout=_layout(design, [("hist", range(1, count + 1)), ("xhist", [0])]),
                         name=name, quantisers=quantisers, sample_fn=sample_fn, state_type=api.state_type,
                         node_vars=[f"int32_t v{j};" for j in range(1, count + 1)],
                         cascade=_q31_cascade(design, name), init=api.init, nodes_macro=nodes_macro,
                         inputs_macro=inputs_macro, step_and_process=step_and_process(api, sample_fn))
    return header_body, source_body


def _q31_cascade(design, name: str) -> str:
    offsets = [0] + [sum(design.history[1:j]) for j in range(1, len(design.history))]
    lines = []
    count = len(design.sections)
    for i, s in enumerate(design.sections):
        u = "x" if i == 0 else f"v{i}"
        v = f"v{i + 1}"
        array = "hx" if i == 0 else "h"
        inputs = [u] + [f"{array}[{offsets[i] + m}]" for m in range(len(s.b_int) - 1)]
        v_hist = [f"h[{offsets[i + 1] + m}]" for m in range(s.order)]
        lines.append(f"/* section {i + 1}: order {s.order}, Q{s.frac_bits}, numerator {_numerator_text(s)} "
                     f"({s.numerator}), state {s.quantiser}, |v| <= {cfmt.number(s.state_bound)} */")
        lines.extend(_q31_numerator(s, inputs, name, first=i == 0))
        for a, operand in zip(s.a_int, v_hist):
            lines.append(f"acc += {_int64_term(-a, operand)};")
        if i == count - 1:
            lines.append(f"y = {name}_output(acc, {design.output_shift}u);")
        lines.append(f"{v} = {name}_{Q31_QUANTISER_CALL[s.quantiser]}(acc, {s.frac_bits}u);")
        if i == 0:
            lines.extend(_shift_history("hx", 0, design.history[0], "x"))
        else:
            lines.extend(_shift_history("h", offsets[i], design.history[i], u))
    lines.extend(_shift_history("h", offsets[count], design.history[count], f"v{count}"))
    return "\n".join(lines)


def _q31_numerator(s, inputs, name: str, first: bool) -> list[str]:
    """acc = the numerator: the pattern sum of the int16 input (exact, times 2^k), or of a
    32-bit node in unsigned arithmetic (wrapping, defined, for any state words; exact for
    every reachable state), split in two sums, or one product per tap."""
    if first:
        total = _signed_sum(s.pattern, [f"(int32_t){operand}" for operand in inputs])
        scaled = f"({total}) * {1 << s.gain_shift}" if s.gain_shift else total
        return [f"s = {scaled};", f"acc = {_int64_term(s.gain_int, 's')};"]
    if s.numerator == "sum":
        return [f"s = {name}_int32({_unsigned_sum(s.pattern, inputs)});", f"acc = {_int64_term(s.gain_int, 's')};"]
    if s.numerator == "split":
        outer = [s.pattern[0], 0, s.pattern[2]]
        return [f"s = {name}_int32({_unsigned_sum(outer, inputs)});", f"acc = {_int64_term(s.gain_int, 's')};",
                f"acc += {_int64_term(s.gain_int * s.pattern[1], inputs[1])};"]
    terms = [(s.gain_int * p, operand) for p, operand in zip(s.pattern, inputs) if p != 0]
    return [f"acc {'=' if j == 0 else '+='} {_int64_term(k, operand)};" for j, (k, operand) in enumerate(terms)]


def _unsigned_sum(pattern, operands) -> str:
    text = ""
    for p, operand in zip(pattern, operands):
        if p == 0:
            continue
        term = f"(uint32_t){operand}" if abs(p) == 1 else f"({abs(p)}u * (uint32_t){operand})"
        text = (term if p > 0 else f"0u - {term}") if not text else f"({text} {'+' if p > 0 else '-'} {term})"
    return text


def _int64_term(coefficient: int, operand: str) -> str:
    """coefficient * operand in int64_t, both 32-bit: one long multiply(-accumulate)."""
    return f"((int64_t){cfmt.int_literal(coefficient)} * (int64_t){operand})"


def _shift_history(array: str, offset: int, length: int, newest: str) -> list[str]:
    """Age a node's history by one sample, newest value first."""
    lines = [f"{array}[{offset + m}] = {array}[{offset + m - 1}];" for m in range(length - 1, 0, -1)]
    if length:
        lines.append(f"{array}[{offset}] = {newest};")
    return lines
