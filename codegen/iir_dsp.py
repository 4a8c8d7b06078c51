"""The Arm DSP-extension path of the q15 IIR structure (Cortex-M4/M7/M33 with
__ARM_FEATURE_DSP): the block function keeps every history value in a local for the
whole call, packs each node's two newest values into one word per sample and multiplies
it by the packed (coefficient, coefficient) constant with SMLAD (one instruction, two
products); a node with one non-zero coefficient uses SMLABB/SMLABT.  The portable path
(codegen/iir_c.py) reads and writes the state array every sample.

Both compute sum_k b_k u[n-k] - sum_k a_k v[n-k] of the same integers in the int32
accumulator: the numerator written as a pattern times a gain, or as a differenced sum,
is expanded into its integer coefficients here (checked equal to b_int).  The DSP
instructions add modulo 2^32 and the design proves the exact sum fits in int32, so the
accumulator, and every rounding and saturation after it, is the portable path's."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import cfmt

INT16_RANGE = range(-32768, 32768)


def numerator(s) -> tuple[int, ...]:
    """The section's integer numerator coefficients b_0..b_M, as the C's sum computes them."""
    if s.pattern:
        b = tuple(s.gain_int * p for p in s.pattern)
    elif s.differenced:
        b = tuple(int(v) for v in np.convolve(np.asarray(s.rest_int, dtype=np.int64), [1, -1]))
    else:
        b = tuple(int(v) for v in s.b_int)
    if tuple(int(v) for v in s.b_int) != b:
        raise ValueError(f"numerator {b} is not b_int {tuple(s.b_int)}")
    return b


@dataclass(frozen=True)
class IirDspPlan:
    """Per section: (coefficient of the input now, [(node, (lo, hi))]) with node j's
    packed word (newest, second newest) multiplied by (lo, hi)."""

    history: tuple[int, ...]
    sections: tuple

    @classmethod
    def build(cls, design) -> "IirDspPlan | None":
        """None (the portable path only) when a coefficient does not fit a 16-bit half."""
        sections = []
        for i, s in enumerate(design.sections):
            b = numerator(s)
            minus_a = tuple(-int(a) for a in s.a_int)
            words = [(i, _pad(b[1:])), (i + 1, _pad(minus_a))]
            coefficients = [b[0], *(c for _, pair in words for c in pair)]
            if any(c not in INT16_RANGE for c in coefficients):
                return None
            sections.append((b[0], [(j, pair) for j, pair in words if pair != (0, 0)]))
        return cls(tuple(design.history), tuple(sections))

    def nodes(self) -> list[int]:
        """The nodes with a history (a word each)."""
        return [j for j, n in enumerate(self.history) if n]


def _pad(coefficients) -> tuple[int, int]:
    c = list(coefficients) + [0, 0]
    if any(c[2:]):
        raise ValueError(f"a section history longer than 2: {coefficients}")
    return c[0], c[1]


def word(node: int) -> str:
    return f"w{node}"


def terms(node: int, lo: int, hi: int) -> list[str]:
    """acc += lo * (newest value of the node) + hi * (the one before) from the node's
    word: SMLAD with both, SMLABB / SMLATB with one non-zero coefficient."""
    if lo != 0 and hi != 0:
        return [f"acc = __smlad({word(node)}, {cfmt.int16_pair_literal(lo, hi)}, acc);"]
    if lo != 0:
        return [f"acc = __smlabb({word(node)}, {cfmt.int32_literal(lo)}, acc);"]
    return [f"acc = __smlatb({word(node)}, {cfmt.int32_literal(hi)}, acc);"]


def cascade(plan: IirDspPlan, design, prefix: str, name: str, quantiser_call: dict) -> list[str]:
    """One sample's statements: the sections, then every node's word aged by one sample."""
    count = len(design.sections)
    lines = []
    for i, (s, (b0, words)) in enumerate(zip(design.sections, plan.sections)):
        u = "x" if i == 0 else f"v{i}"
        lines.append(f"/* section {i + 1}: order {s.order}, Q{s.frac_bits}, state {s.quantiser} */")
        lines.append(f"acc = {cfmt.int32_term(b0, u)};" if b0 else "acc = 0;")
        for j, (lo, hi) in words:
            lines.extend(terms(j, lo, hi))
        lines.extend(outputs(design, i, prefix, name, quantiser_call, ""))
    for j in plan.nodes():
        lines.append(f"{word(j)} = {name}_age({'x' if j == 0 else f'v{j}'}, {word(j)});")
    return lines


def rounds_in_ssat(s) -> bool:
    """Whether section s rounds by its SSAT helper: to nearest, and acc + 2^(c-1) always
    fits in int32 (the helper adds it in int32_t)."""
    return s.quantiser == "nearest" and s.acc_max_any + (1 << (s.frac_bits - 1)) < 1 << 31


def round_shifts(design) -> list[int]:
    """The shifts of the sections rounding by an SSAT helper (one helper each)."""
    return sorted({s.frac_bits for s in design.sections if rounds_in_ssat(s)})


def outputs(design, i: int, prefix: str, name: str, quantiser_call: dict, cast: str) -> list[str]:
    """Section i's quantised state v<i+1> (and y after the last section), saturated by the
    helpers of templates/iir_sat*.c.in; `cast` converts their int32_t for int16_t locals.
    Shared by the portable and the DSP path."""
    s = design.sections[i]
    lines = []
    if i == len(design.sections) - 1:
        lines.append(f"y = {cast}{name}_sat16((int32_t)x - {prefix}_round_shift(acc, {design.output_shift}u));")
    if rounds_in_ssat(s):
        lines.append(f"v{i + 1} = {cast}{name}_round_sat{s.frac_bits}(acc);")
    else:
        lines.append(f"v{i + 1} = {cast}{name}_sat16({prefix}_{quantiser_call[s.quantiser]}(acc, {s.frac_bits}u));")
    return lines


def state_words(plan: IirDspPlan, offsets, name: str) -> tuple[list[str], list[str]]:
    """The block's word locals read from h[] at its start, and the stores at its end."""
    loads, stores = [], []
    for j in plan.nodes():
        o, w = offsets[j], word(j)
        if plan.history[j] == 2:
            loads.append(f"int32_t {w} = {name}_pair(h[{o}], h[{o + 1}]);")
            stores += [f"h[{o}] = {name}_low({w});", f"h[{o + 1}] = {name}_high({w});"]
        else:
            loads.append(f"int32_t {w} = (int32_t)h[{o}];")  # the high half is never read
            stores.append(f"h[{o}] = {name}_low({w});")
    return loads, stores
