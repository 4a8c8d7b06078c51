"""Emit the folded, fully unrolled Q15 FIR kernel from a design.fir.FirDesign.

Two paths in one source, one state struct (one ABI):

* portable C99 (every core): the folded sum h[k] (x[n-k] + x[n-N+1+k]), int32 accumulator;
* Arm DSP extension (``__ARM_FEATURE_DSP``, e.g. Cortex-M4/M7/M33): pairs of delay-line
  samples read as aligned 32-bit words and multiplied by packed (h[k], h[k+1]) constants
  with the ACLE dual multiply-accumulates (SMLAD/SMLADX, SMLAxy), two outputs per pass in
  the block function, so each word loaded feeds both.  Same integer accumulator, same
  rounding and saturation: bit-exact with the portable path (and with fir_oracle).

Everything tap-dependent (which words, which coefficient constants, whether SMLAD or the
half-swapping SMLADX, single-tap edges as SMLABB/SMLABT/SMLATB/SMLATT) is decided by
codegen/dsp_plan.py from the Q15 taps, for any N (even or odd) and any taps, symmetric or
not: symmetry only lets the far half reuse the near half's constants (swapped). Here the
unrolled sums and the plan's statements are computed; the fixed C is templates/fir*.in.
"""
from __future__ import annotations

from . import cfmt
from .common_c import fixed_header_name
from .dsp_plan import DspPlan, Item
from .filter_c import declarations, manifest_head
from .kernel import EmittedKernel, FilterApi, figures_entry, round_floats, threshold
from .render import render


def emit_fir(design, prefix: str, spec_name: str, name: str = "fir") -> EmittedKernel:
    api = FilterApi(prefix, name)
    n = design.taps
    taps_macro = f"{api.base}_TAPS".upper()
    # struct { int16_t delay[2N]; uint32_t head; }: 2 * 2N + 4 bytes, a multiple of 4.
    state_bytes = 4 + 2 * design.state_words()
    plan = DspPlan.build(design.taps_int, f"{api.base}_K".upper(), name)
    fold = "The taps are symmetric, so the portable code folds them: " \
           f"{(n + 1) // 2} multiplies a sample." if design.symmetric else \
           f"The taps are not symmetric: the portable code does {n} multiplies a sample."

    doc = f"""\
{api.base}: {n}-tap linear-phase low-pass FIR, Kaiser window (beta = {cfmt.number(design.beta)}), cutoff {cfmt.number(design.cutoff_hz)} Hz at fs = {cfmt.number(design.sample_rate_hz)} Hz.

  y[n] = sum_k h[k] x[n-k],  k = 0..{n - 1}

Formats: input x and output y are int16_t Q15 (full range -32768..32767 accepted). Coefficients h are Q15 constants compiled into the code; the accumulator is int32_t Q30.

Scaling and overflow behaviour: |acc| <= sum|h| * 32768 + 2^14 = {design.acc_max_abs} < 2^31 for every input sequence (margin {design.overflow_margin_bits:.3f} bits), so the 32-bit accumulator never overflows. The result is rounded to nearest (ties toward +inf) and saturated to int16: sum|h| = {cfmt.number(sum(abs(t) for t in design.taps_int) / 32768)} > 1, so a worst-case input can exceed full scale.

Exact DC: the Q15 taps sum to exactly 32768, so a constant input x gives exactly x from sample {design.dc_settling_samples} of the constant on (the delay line then holds only x), for every int16 x and from any state; zero input gives exactly 0.

Error: |y - clip(y_float)| <= {cfmt.number(design.error_bound_lsb)} LSB for every input, y_float being the unquantised design in exact arithmetic ({cfmt.number(design.coefficient_error_lsb)} LSB from Q15 coefficients, {cfmt.number(design.rounding_error_lsb)} LSB rounding).

Response: passband ripple {design.quantised_figures.passband_ripple_db:.3f} dB over 0..{cfmt.number(design.spec.passband_edge_hz)} Hz, stopband attenuation {design.quantised_figures.stopband_attenuation_db:.2f} dB from {cfmt.number(design.spec.stopband_edge_hz)} Hz (Q15 coefficients). Group delay {cfmt.number(design.group_delay_samples)} samples.

State: {state_bytes} bytes ({api.state_type}), the same on every core. Call {api.base}_init() before first use. {fold}

Cores with the Arm DSP extension (__ARM_FEATURE_DSP == 1: Cortex-M4, M7, M33/M35P/M55 with DSP, ...) compile a second path of the same source (ACLE intrinsics of arm_acle.h): pairs of samples are read as 32-bit words and multiplied by packed coefficient pairs with SMLAD/SMLADX, two outputs at a time in {api.base}_process() ({plan.macs_per_sample_text} multiply-accumulate instructions a sample, of two products each but at the window edges). It computes the same int32 accumulator and the same rounding and saturation, so its outputs equal the portable path's bit for bit."""

    header_body = render("fir.h.in", taps_macro=taps_macro, taps=n, state_type=api.state_type,
                         declarations=declarations(api))
    header_name = f"{api.base}.h"
    header = cfmt.header(name, prefix, spec_name, doc, ["<stdint.h>"], header_body)

    taps_table = cfmt.block_comment(
        "Q15 coefficients h[0..%d]%s:\n\n  %s" % (n - 1, " (symmetric)" if design.symmetric else "",
                                                 " ".join(str(t) for t in design.taps_int)))
    noinline = f"{api.base}_NOINLINE".upper()
    block_head = f"static {noinline} void {name}_block("
    # Template values both paths use: names, and the block function's two-line signature.
    shared = {
        "name": name, "state_type": api.state_type, "taps_macro": taps_macro, "noinline": noinline,
        "shift": design.output_shift,
        "block_signature": (f"{block_head}{api.state_type} *state, const int16_t *in, int16_t *out,\n"
                            f"{' ' * len(block_head)}uint32_t count)"),
        "process_definition": render("fir_process.c.in", process=api.process, name=name),
    }
    source_body = render("fir.c.in", prefix, taps_table=taps_table, base=api.base,
                         dsp_path=_dsp_path(plan, design, prefix, api, shared),
                         folded_sum=_folded_sum(design.taps_int), init=api.init, step=api.step, **shared)
    source = cfmt.source(spec_name, f"{api.base}: see {header_name}.",
                         [f'"{header_name}"', f'"{fixed_header_name(prefix)}"'], source_body)

    manifest = {
        **manifest_head("fir", api, header_name, "saturated to int16", state_bytes),
        "thresholds": {"head": threshold([n], "a state whose head is >= value (only a corrupted state) is "
                                              "taken as head 0: the sample goes to slot value - 1")},
        "design": {
            "method": "Kaiser window (scipy.signal.firwin)",
            "taps": n,
            "taps_choice": design.taps_choice,
            "cutoff_hz": float(cfmt.number(design.cutoff_hz)),
            "beta": float(cfmt.number(design.beta)),
            "choice": design.choice,
            "coefficients_float": round_floats(design.taps_float),
        },
        "fixed_point": {
            "coefficients_int": list(design.taps_int),
            "coefficient_format": f"Q{design.coef_frac_bits}",
            "accumulator": f"int{design.acc_bits}_t Q{design.coef_frac_bits + 15}",
            "accumulator_max_abs": design.acc_max_abs,
            "overflow_margin_bits": float(cfmt.number(design.overflow_margin_bits)),
            "output_shift": design.output_shift,
            "rounding": "nearest, ties toward +inf",
            "saturation": "output only",
            "folded": design.symmetric,
        },
        "paths": {
            "portable": "folded C99, every core",
            "arm_dsp": {
                "guard": "__ARM_FEATURE_DSP == 1",
                "intrinsics": "arm_acle.h: " + ", ".join(f"__{op}" for op in plan.ops_used() + ["usat"]),
                "coefficient_words": [list(p) for p in plan.pool.pairs],
                "macs_per_sample_paired": plan.macs_per_sample_block,
                "bit_exact_with_portable": True,
            },
        },
        "error_bound_lsb": float(cfmt.number(design.error_bound_lsb)),
        "error_bound_terms_lsb": {
            "coefficients": float(cfmt.number(design.coefficient_error_lsb)),
            "rounding": float(cfmt.number(design.rounding_error_lsb)),
        },
        "dc": {"exact": sum(design.taps_int) == 1 << design.coef_frac_bits,
               "coefficient_sum": sum(design.taps_int), "settling_samples": design.dc_settling_samples},
        "figures": figures_entry(design.float_figures, design.quantised_figures),
        "group_delay_samples": design.group_delay_samples,
    }
    return EmittedKernel(name, {f"include/{header_name}": header, f"src/{api.base}.c": source}, manifest)


def _folded_sum(taps) -> str:
    """acc = sum h[k] (w[k] + w[N-1-k]) over the first half (+ the centre tap if N odd).
    Zero taps are left out (no dead multiplies)."""
    n = len(taps)
    symmetric = list(taps) == list(taps)[::-1]
    pairs = n // 2 if symmetric else 0
    terms = [(taps[k], f"((int32_t)w[{k}] + (int32_t)w[{n - 1 - k}])") for k in range(pairs)]
    singles = range(pairs, n - pairs) if symmetric else range(n)
    terms += [(taps[k], f"(int32_t)w[{k}]") for k in singles]
    lines = [f"acc {'=' if not i else '+='} {cfmt.int32_term(c, operand)};"
             for i, (c, operand) in enumerate((c, o) for c, o in terms if c != 0)]
    return "\n".join(lines) if lines else "acc = 0;"


def _statements(items: list[Item]) -> list[str]:
    lines = []
    for it in items:
        operand = it.operand
        if it.load is not None:
            lines.append(f"{it.operand} = {it.load};")
        for acc, op, const in it.terms:
            lines.append(f"{acc} = __{op}({operand}, {const}, {acc});")
    return lines


def _uses_word(items: list[Item]) -> bool:
    return any(it.load is not None for it in items)


def _dsp_path(plan: DspPlan, design, prefix: str, api: FilterApi, shared: dict) -> str:
    """The Arm DSP-extension path (templates/fir_dsp*.c.in) of the plan."""
    name, shift = shared["name"], design.output_shift
    acc0 = f"{api.base}_ACC0".upper()     # the accumulators' start: 2^(shift-1) - 2^31
    pool = plan.pool
    defines = [f"#define {acc0} {cfmt.int32_literal((1 << (shift - 1)) - (1 << 31))}  /* 2^{shift - 1} - 2^31 */"]
    defines += [f"#define {pool.name(i)} {cfmt.int16_pair_literal(lo, hi)}  /* {pool.comment(i, plan.taps)} */"
                for i, (lo, hi) in enumerate(pool.pairs)]
    doc = cfmt.block_comment(f"""\
Arm DSP-extension path (Cortex-M4/M7/M33 with DSP ...): the ACLE intrinsics of arm_acle.h.

Window of the newest sample: x[n-i] = delay[s + i], s = head. Only even indices are read as 32-bit words (delay[] is 4-byte aligned, so each is one aligned LDR): word j is (delay[a + 2j], delay[a + 2j + 1]), low half first, with a = s for s even and a = s - 1 for s odd. For s even word j holds (x[n-2j], x[n-2j-1]) and is multiplied by the packed constant (h[2j], h[2j+1]); for s odd it holds (x[n-2j+1], x[n-2j]) and takes (h[2j-1], h[2j]); h[-1] = h[N] = 0, so the halves of words beyond the window are multiplied by 0. SMLAD adds both products; SMLADX swaps the halves of the constant, which lets a word needing (h[k+1], h[k]) reuse (h[k], h[k+1]) (with symmetric taps: the far half of the window reuses the near half's constants). A word with one non-zero coefficient uses SMLABB/SMLABT/SMLATB/SMLATT.

Exactness: the accumulator starts at {acc0} = 2^{shift - 1} - 2^31 and receives every product h[k] x[n-k] exactly once, so, whatever the order, its final value is congruent modulo 2^32 to T - 2^31, T = acc + 2^{shift - 1} being the portable path's accumulator plus its rounding constant. SMLAD and SMLAxy add modulo 2^32 (intermediate sums wrap, defined: the Q flag they set is never read), and the design proves |T| <= {design.acc_max_abs} < 2^31, so T + 2^31 lies in 1 .. 2^32 - 1 and is the final register read as unsigned, exactly. The output is sat16(floor(T / 2^{shift})) = {prefix}_sat16({prefix}_round_shift(acc, {shift}u)) of the portable path: bit-exact outputs on every input.

Block function: a sample whose window starts at an odd s is paired with the next one (start s - 1, same a): both read the same words, so each word loaded feeds two multiply-accumulates. Word 0 of the pair, (x1, x0), comes from the registers. Word N/2 holds delay[s - 1 + N], where x1's mirror copy goes and which the first output still reads: it is loaded before the pair stores its samples. With N even every sample of a call is paired but possibly its first and its last; with N odd one sample in N more goes alone.

Coefficient words: (low, high) halves, as int32_t.""")
    always = f"{api.base}_ALWAYS_INLINE".upper()

    def word_local(items: list[Item]) -> list[str]:
        """The loaded word's local, where the items load one."""
        return ["int32_t u;"] if _uses_word(items) else []

    def acc_function(suffix: str, items: list[Item], args, window: str) -> str:
        return render("fir_dsp_acc.c.in", window=window, always=always, function=f"{name}_acc_{suffix}",
                      params=", ".join(a for a, _ in args) or "void", acc0=acc0, word_local=word_local(items),
                      statements=_statements(items))

    # Parameters only for what a function reads: the window pointer if it loads a word,
    # the sample x if a register term multiplies it (h[0] != 0).
    odd_reg = any(it.load is None for it in plan.odd_items)
    odd_args = ([("const int16_t *p", "&state->delay[head - 1u]")] if _uses_word(plan.odd_items) else []) + \
        ([("int16_t x", "x")] if odd_reg else [])
    even_args = [("const int16_t *p", "&state->delay[head]")] if _uses_word(plan.even_items) else []
    # The pair reads and writes through d = &delay[s - 1] (a word boundary): word j is
    # d[2j], d[2j + 1]; x0 goes to d[1], d[1 + N], x1 to d[0], d[N].
    k = plan.pair_store_after
    any_word = any(_uses_word(items) for items in (plan.odd_items, plan.even_items, plan.pair_items))
    return render(
        "fir_dsp.c.in", doc=doc, defines=defines, always=always,
        word_function=render("fir_dsp_word.c.in", always=always, name=name) if any_word else [],
        half_bit=shift - 1, acc0=acc0, offset_bit=31 - shift, usat_offset=(1 << (31 - shift)) - 32768,
        acc_odd=acc_function("odd", plan.odd_items, odd_args, "s odd: p = &delay[s - 1]; x = delay[s]"),
        acc_even=acc_function("even", plan.even_items, even_args, "s even: p = &delay[s]"),
        odd_args=", ".join(b for _, b in odd_args), even_args=", ".join(b for _, b in even_args),
        pair_word_local=word_local(plan.pair_items),
        pair_before_store=[line.replace("&p[", "&d[") for line in _statements(plan.pair_items[:k])],
        pair_after_store=[line.replace("&p[", "&d[") for line in _statements(plan.pair_items[k:])],
        **shared)
