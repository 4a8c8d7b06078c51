"""The "q15" structure: int16 states, Q(<=15) coefficients, 32-bit accumulators, in
complementary form, y = x - w with w = (1 - H) x.

Today's cascade with int16 states (w's sections are the same direct-form-I sections,
sharing histories, L1-scaled, the output taken from the last accumulator) cannot hold DC
exactly: a node whose DC gain s is not an integer holds round(s x), and that error
reaches the output (the thesis design gives x + 2 for many constant x). In complementary
form it does not have to: 1 - H has a zero at z = 1, kept as an exact integer factor
(1 - z^-1) of the first section's numerator (its integers sum to 0), so for a constant
input every section sees zero input after the first few samples. A cascade free of
zero-input limit cycles (limit_cycles, every section) then reaches exactly zero and
y = x - 0 = x: exact DC from any state, and zero output for zero input, by the same proof.

Per section (node units, u the node before; the first section's u is x):
    acc = sum_j b_int[j] u[n-j] - a1 v[n-1] - a2 v[n-2]      (int32, Q(c))
    v   = sat16(Q(acc / 2^c))                                 (never saturates: L1 proof)
    w   = round(acc_last / 2^(c - K)),  y = sat16(x - w)
where the differenced first section computes its numerator as sum_j r_j (x[n-j] - x[n-j-1]).
"""
from __future__ import annotations

import numpy as np

from . import fixedpoint as fx
from .cascade_norms import cascade_l1
from .iir_sections import Shape, pair_sections, prove, section_shape
from .limit_cycles import trivial_orbit

# Passes of the scale solution (each re-proven).
SCALE_TRIES = 12
ACC_LIMIT = fx.INT32_MAX


def complement_shapes(sos_float) -> tuple[list[Shape], int, float]:
    """The sections of 1 - H for the float cascade H (scipy sos): its numerator
    A(z) - B(z) has a root at z = 1, divided out exactly and kept as the factor
    (1 - z^-1) of the section that receives it. Returns the shapes (scipy order), the
    index of that section and the overall gain."""
    rows = np.asarray(sos_float, float)
    b, a = np.array([1.0]), np.array([1.0])
    for row in rows:
        b, a = np.convolve(b, np.trim_zeros(row[:3], "b")), np.convolve(a, np.trim_zeros(row[3:], "b"))
    b = np.r_[b, np.zeros(len(a) - len(b))]
    numerator = a - b                           # polynomials in z^-1, highest power last
    # Divide by (1 - z^-1): the quotient's coefficients are the running sums.
    quotient = np.cumsum(numerator)[:-1]
    zeros = np.r_[np.roots(quotient), 1.0]
    poles = np.concatenate([np.roots(np.trim_zeros(row[3:], "b")) for row in rows])
    sos = pair_sections(zeros, poles, quotient[0])
    shapes = []
    first = None
    for i, row in enumerate(sos):
        sh = section_shape(row)
        numerator = np.trim_zeros(np.asarray(row[:3], float), "b")
        if len(numerator) > 1 and np.min(np.abs(np.roots(numerator) - 1.0)) < 1e-6:
            rest = np.polydiv(numerator / numerator[0], [1.0, -1.0])[0]
            sh = _differenced(sh, rest)
            first = i
        shapes.append(sh)
    if first is None:
        raise ValueError("no section received the zero at z = 1")
    gain = float(np.prod([sh.b0 for sh in shapes]))
    return shapes, first, gain


def _differenced(sh: Shape, rest) -> Shape:
    rest = np.real(np.asarray(rest, float))
    rounded = np.round(rest)
    pattern = None
    full = np.convolve(rest, [1.0, -1.0])
    if np.all(np.abs(rest - rounded) < 1e-9) and np.all(np.abs(rounded) <= 8):
        pattern = tuple(int(v) for v in np.convolve(rounded, [1, -1]))
        full = np.asarray(pattern, float)
    return Shape(sh.b0, full, pattern, sh.a, differenced=True, rest=rest)


def design_q15(shapes: list[Shape], gain: float, quantisers: list[str] | None = None) -> dict:
    """Scale, quantise and prove one section order of the complementary cascade (shapes
    in execution order, the differenced one first); raise ValueError if impossible.

    Node i's scale is solved from its bound: 32768 * s_i * ||T_i||_1 + noise_i <= 32767,
    the noise taken from the previous pass (a few passes converge; each is re-proven)."""
    count = len(shapes)
    unit_systems = [(np.asarray(sh.shape, float), np.asarray(sh.a, float)) for sh in shapes]
    unit_l1 = [cascade_l1(unit_systems[: i + 1]) for i in range(count)]
    noise = [0.0] * count
    headroom = max(0, int(np.ceil(np.log2(abs(gain) * unit_l1[-1] * 1.001))))
    for _ in range(SCALE_TRIES):
        scales = [(fx.INT16_MAX - noise[i]) / (fx.FULL_SCALE * unit_l1[i]) for i in range(count - 1)]
        scales.append(gain / 2.0 ** headroom)
        if min(scales[:-1], default=1.0) <= 0:
            raise ValueError("rounding noise alone exceeds the int16 range")
        sections = _quantise(shapes, scales, headroom, quantisers)
        proof = prove(sections, 2.0 ** headroom)
        bounds = proof["state_bounds"]
        failing = [i for i, bound in enumerate(bounds) if bound > fx.INT16_MAX]
        if not failing:
            break
        if count - 1 in failing:
            headroom += 1
        for i in failing:
            if i < count - 1:
                # what this pass measured, plus the shortfall, as the next pass's allowance
                noise[i] = max(noise[i] * (1 + 1 / 64), bounds[i] - fx.FULL_SCALE * scales[i] * unit_l1[i]) + 1.0
    else:
        raise ValueError("could not find scale factors that prove no overflow")
    for i, s in enumerate(sections):
        s.update(node_exponent=-headroom if i == count - 1 else 0, state_limit=fx.INT16_MAX)
    return {"sections": sections, "output_shift": sections[-1]["frac_bits"] - headroom,
            "output_scale": 2.0 ** headroom, "headroom_bits": headroom, "acc_limit": ACC_LIMIT, **proof}


def _quantise(shapes, scales, headroom: int, quantisers) -> list[dict]:
    out = []
    previous = 1.0
    for i, (sh, scale) in enumerate(zip(shapes, scales)):
        g = scale / previous
        previous = scale
        a = np.asarray(sh.a, float)
        if sh.differenced and sh.pattern is None:
            target = g * np.asarray(sh.rest, float)
            c = fx.max_frac_bits(np.r_[target, a[1:]])
            numerator_any = lambda c_: np.abs(target).sum() * (1 << c_) * 65535  # noqa: E731  (differences)
        elif sh.pattern is None:
            target = g * np.asarray(sh.shape, float)
            c = fx.max_frac_bits(np.r_[target, a[1:]])
            numerator_any = lambda c_: np.abs(target).sum() * (1 << c_) * fx.FULL_SCALE  # noqa: E731
        else:
            c = fx.max_frac_bits(np.r_[[g], a[1:]])
            numerator_any = lambda c_: abs(g) * np.abs(sh.shape).sum() * (1 << c_) * fx.FULL_SCALE  # noqa: E731
        # Shrink the format until the accumulator fits int32 for any int16 words.
        while c > 0 and numerator_any(c) + (np.abs(a[1:]).sum() * (1 << c) + len(a)) * fx.FULL_SCALE \
                + (1 << (c - 1)) > ACC_LIMIT:
            c -= 1
        if c <= headroom and i == len(shapes) - 1:
            raise ValueError("output shift would be negative")
        rest_int = ()
        if sh.pattern is not None:
            gain_int = fx.quantize([g], c)[0]
            b_int = tuple(gain_int * p for p in sh.pattern)
        elif sh.differenced:
            gain_int = None
            rest_int = fx.quantize(target, c)
            b_int = tuple(int(v) for v in np.convolve(rest_int, [1, -1]))
        else:
            gain_int = None
            b_int = fx.quantize(target, c)
        a_int = fx.quantize(a[1:], c)
        numerator_words = (sum(abs(v) for v in rest_int) * 65535 if rest_int
                           else sum(abs(v) for v in b_int) * fx.FULL_SCALE)
        acc_any = numerator_words + sum(abs(v) for v in a_int) * fx.FULL_SCALE + (1 << (c - 1))
        if acc_any > ACC_LIMIT:
            raise ValueError("accumulator bound exceeds int32")
        a_q = np.r_[1.0, np.asarray(a_int, float) / (1 << c)]
        if np.max(np.abs(np.roots(a_q))) >= 1.0:
            raise ValueError("quantised section is unstable")
        if quantisers:
            quantiser = quantisers[i]
        else:
            quantiser = "toward_zero" if trivial_orbit(a_int, c, "nearest") is not None else "nearest"
        form = "sum" if sh.pattern is not None else ("differenced" if sh.differenced else "general")
        multiplies = 1 if sh.pattern is not None else sum(1 for v in (rest_int or b_int) if v != 0)
        out.append(dict(pattern=sh.pattern, gain_int=gain_int, gain_shift=0, differenced=sh.differenced,
                        numerator=form, numerator_multiplies=multiplies,
                        rest_int=tuple(rest_int), b_int=b_int, a_int=a_int, frac_bits=c,
                        b_q=np.asarray(b_int, float) / (1 << c), a_q=a_q, quantiser=quantiser,
                        b_float=tuple(float(v) for v in g * np.asarray(sh.shape)),
                        a_float=tuple(float(v) for v in a[1:]), acc_max_any=int(acc_any)))
    return out
