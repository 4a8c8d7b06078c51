"""The "q31" structure: direct form I cascade with 32-bit states, Q30 coefficients and a
64-bit accumulator (the precision of CMSIS-DSP's arm_biquad_cas_df1_32x64_q31).

Per section (node units; the input x is node 0):

    acc = n 2^k P(u) - a1 v[n-1] - a2 v[n-2]       (int64; P the numerator's integer
                                                    pattern, 1 2 1 or 1 1, summed in int32)
    v   = Q(acc / 2^c)                              (int32; Q rounds to nearest or toward 0)
    y   = sat16(round(acc_last / 2^(c + f_last)))   (from the last accumulator)

Node i holds 2^f_i times its DC-normalised value, the exponents chosen as large as the
overflow proof allows: a node feeding a 1 2 1 pattern stays within 2^29 (its pattern sum
fits int32), the last node within 2^31. The numerator constants are not rounded from the
float design: they are fixed by the DC gain, n 2^k P(1) = A_int(1) 2^(f_i - f_(i-1)) in
integers (A_int(1) = 2^c + a1 + a2, adjusted by a few LSB of Q30 where divisibility needs
it), so the quantised cascade's DC gain is exactly 1 in integer arithmetic.

Exact DC and a zero output for zero input then follow from the error bound alone: for a
constant input x the exact-arithmetic output tends to x, and the state roundings move the
last accumulator by at most R 2^(c + f_last) with R = the internal rounding term < 1/2, so
once the input history's influence (<= 65535 * the impulse response's tail) is below
1/2 - R, the output rounds to x exactly, from any reachable state. The design states that
settling time. Zero-input limit cycles of the states themselves (invisible at the output)
are excluded by the exhaustive check of limit_cycles, with toward-zero rounding where
rounding to nearest has them.
"""
from __future__ import annotations

import numpy as np

from . import fixedpoint as fx
from .cascade_norms import cascade_impulse, cascade_l1, samples_for
from .iir_sections import Shape, prove
from .limit_cycles import trivial_orbit

STATE_MAX = 2**31 - 1
INT64_MAX = 2**63 - 1
COEF_FRAC_MAX = 30
# Headroom the node exponents leave for the rounding noise on the first try.
FIT_TRIES = 6


def pattern_sum_range(pattern, amplitude_min: int, amplitude_max: int) -> tuple[int, int]:
    """(lowest, highest) value of sum p_j u_j for u_j in [amplitude_min, amplitude_max]."""
    lo = sum(p * (amplitude_min if p > 0 else amplitude_max) for p in pattern)
    hi = sum(p * (amplitude_max if p > 0 else amplitude_min) for p in pattern)
    return lo, hi


# How a section evaluates its numerator on the 32-bit node before it (the input's
# section always sums: the input is int16): the cheaper, the less room the node has.
NUMERATOR_FORMS = ("sum", "split", "terms")


def consumer_limit(pattern, form: str) -> int:
    """Largest node magnitude V that the consumer's int32 partial sums cannot overflow:
    sum: n * (u + 2 u1 + u2), one multiply; split: n * (u + u2) + 2n * u1, two;
    terms: one multiply per nonzero tap, the node may use all of int32."""
    if form == "sum":
        return (2**31 - 1) // sum(abs(p) for p in pattern)
    if form == "split":
        return (2**31 - 1) // (abs(pattern[0]) + abs(pattern[-1]))
    return STATE_MAX


def numerator_multiplies(pattern, form: str) -> int:
    if form == "sum":
        return 1
    if form == "split":
        return 2
    return sum(1 for p in pattern if p != 0)


def upgrades(pattern, form: str) -> list[str]:
    """The forms after `form` that give the node before more room."""
    later = list(NUMERATOR_FORMS[NUMERATOR_FORMS.index(form) + 1:])
    if len(pattern) != 3:
        later = [f for f in later if f != "split"]
    return [f for f in later if consumer_limit(pattern, f) > consumer_limit(pattern, form)]


def design_q31(shapes: list[Shape], quantisers: list[str] | None = None, forms: list[str] | None = None) -> dict:
    """Scale, quantise and prove one section order (shapes in execution order); raise
    ValueError when no fit exists. quantisers: per-section state rounding; by default
    toward zero where rounding to nearest has a trivial zero-input cycle (A(1) <= 1/2:
    every low-pass section near z = 1), else to nearest. forms: per-section numerator
    evaluation (NUMERATOR_FORMS; the first section always sums), default "sum"."""
    if any(sh.pattern is None for sh in shapes):
        raise ValueError("q31 needs integer numerator patterns")
    count = len(shapes)
    forms = list(forms) if forms else ["sum"] * count
    forms[0] = "sum"
    unit = [_unit_dc(sh) for sh in shapes]
    limits = [consumer_limit(shapes[i + 1].pattern, forms[i + 1]) for i in range(count - 1)] + [STATE_MAX]
    prefix_l1 = [cascade_l1(unit[: i + 1]) for i in range(count)]
    margin = [0.0] * count
    for _ in range(FIT_TRIES):
        exponents = _exponents(shapes, prefix_l1, limits, margin)
        sections = _quantise(shapes, exponents, quantisers, forms)
        proof = prove(sections, 2.0 ** -exponents[-1])
        over = [i for i, b in enumerate(proof["state_bounds"]) if b > limits[i]]
        if not over:
            break
        for i in over:
            margin[i] += 1.0
    else:
        raise ValueError("no node exponents prove the states within int32")
    for s, f, limit in zip(sections, exponents, limits):
        s.update(node_exponent=f, state_limit=limit, differenced=False, rest_int=())
    output_shift = sections[-1]["frac_bits"] + exponents[-1]
    if not 32 <= output_shift <= 62:
        raise ValueError("the output shift must be 32..62 (the C's output helper)")
    return {"sections": sections, "output_shift": output_shift,
            "output_scale": 2.0 ** -exponents[-1], "acc_limit": INT64_MAX, **proof}


def dc_settling(sections, output_shift: int, internal_rounding: float) -> int | None:
    """Samples after which a constant input (any earlier int16 history) gives exactly that
    constant at the output: the input history moves the exact output by at most
    65535 * sum_{k >= m} |h[k]|, which must fall below 1/2 - (the internal rounding term)."""
    slack = 0.5 - internal_rounding
    if slack <= 0:
        return None
    pairs = [(s.b_q, s.a_q) for s in sections]
    b, a = pairs[-1]
    pairs[-1] = (b * 2.0 ** (sections[-1].frac_bits - output_shift), a)
    n = samples_for(pairs)
    h = cascade_impulse(pairs, n)
    tail_beyond = cascade_l1(pairs, n) - float(np.sum(np.abs(h)))
    tails = np.cumsum(np.abs(h)[::-1])[::-1] + tail_beyond     # tails[m] >= sum_{k>=m} |h[k]|
    ok = np.flatnonzero(65535.0 * tails < slack)
    return int(ok[0]) if ok.size else None


def default_quantiser(a_int, c: int) -> str:
    """Rounding to nearest, unless it has a zero-input cycle through +-1 LSB."""
    return "toward_zero" if trivial_orbit(a_int, c, "nearest") is not None else "nearest"


def _unit_dc(sh: Shape):
    """The section's float transfer function normalised to DC gain 1."""
    b = np.asarray(sh.shape, float)
    a = np.asarray(sh.a, float)
    return b * (np.sum(a) / np.sum(b)), a


def _exponents(shapes, prefix_l1, limits, margin) -> list[int]:
    """Largest node exponents f_i with 32768 * L1(prefix) * 2^f_i + margin bits of
    headroom within the node's limit, each step small enough that the numerator
    constant fits int32 (no 64-bit shift after the multiply)."""
    exponents = []
    previous = 0
    for i, sh in enumerate(shapes):
        by_bound = int(np.floor(np.log2(limits[i] / (fx.FULL_SCALE * prefix_l1[i])) - margin[i]))
        c = _frac_bits(sh.a)
        a_one = (1 << c) + sum(fx.quantize(sh.a[1:], c))
        p_one = sum(sh.pattern)
        shift_room = _pre_shift_room(sh.pattern) if i == 0 else 0
        by_constant = int(np.floor(np.log2((2**31 - 1) * p_one * 2.0 ** shift_room / a_one)))
        exponents.append(min(by_bound, previous + by_constant))
        previous = exponents[-1]
    return exponents


def _pre_shift_room(pattern) -> int:
    """Largest k with the input's pattern sum times 2^k inside int32."""
    lo, hi = pattern_sum_range(pattern, fx.INT16_MIN, fx.INT16_MAX)
    k = 0
    while lo * 2 ** (k + 1) >= -(2**31) and hi * 2 ** (k + 1) <= 2**31 - 1:
        k += 1
    return k


def _frac_bits(a) -> int:
    return fx.max_frac_bits(np.asarray(a[1:], float), limit=STATE_MAX, most=COEF_FRAC_MAX)


def _quantise(shapes, exponents, quantisers, forms) -> list[dict]:
    out = []
    previous = 0
    for i, (sh, f) in enumerate(zip(shapes, exponents)):
        c = _frac_bits(sh.a)
        a_int = list(fx.quantize(sh.a[1:], c))
        step = f - previous
        previous = f
        p_one = sum(sh.pattern)
        shift_room = _pre_shift_room(sh.pattern) if i == 0 else 0
        # Smallest k whose constant fits int32, then the divisibility that makes
        # n 2^k P(1) = A_int(1) 2^step exact; the last coefficient absorbs the change.
        for k in range(shift_room + 1):
            modulus = 1 << max(0, int(np.log2(p_one)) + k - step)
            a_one = (1 << c) + sum(a_int)
            correction = -(a_one % modulus)
            if -correction > modulus // 2:
                correction += modulus
            a_adj = a_int[:-1] + [a_int[-1] + correction]
            a_one += correction
            numerator = a_one * 2**step if step >= 0 else a_one // 2**(-step)
            if numerator % (p_one * 2**k) == 0 and abs(numerator // (p_one * 2**k)) <= STATE_MAX:
                break
        else:
            raise ValueError("numerator constant does not fit int32")
        gain = numerator // (p_one * 2**k)
        if gain * p_one * 2**k * 2**max(0, -step) != a_one * 2**max(0, step):
            raise ValueError("DC gain not exact")  # cannot happen: the divisibility was checked
        quantiser = quantisers[i] if quantisers else default_quantiser(a_adj, c)
        a_q = np.r_[1.0, np.asarray(a_adj, float) / (1 << c)]
        if np.max(np.abs(np.roots(a_q))) >= 1.0:
            raise ValueError("quantised section is unstable")
        b_int = tuple(gain * 2**k * p for p in sh.pattern)
        form = forms[i]
        if form != "sum" and any(abs(gain * p) > STATE_MAX for p in sh.pattern):
            raise ValueError("a tap constant of the split numerator does not fit int32")
        if i == 0:
            sum_lo, sum_hi = pattern_sum_range(sh.pattern, fx.INT16_MIN, fx.INT16_MAX)
            numerator_any = abs(gain) * max(-sum_lo, sum_hi) * 2**k
        elif form == "sum":
            numerator_any = abs(gain) * 2**31          # any stored words: the wrapped sum is an int32
        elif form == "split":
            numerator_any = abs(gain) * 2**31 + abs(gain * sh.pattern[1]) * 2**31
        else:
            numerator_any = sum(abs(gain * p) for p in sh.pattern) * 2**31
        acc_any = numerator_any + sum(abs(a) for a in a_adj) * 2**31 + (1 << (c - 1))
        if acc_any > INT64_MAX:
            raise ValueError("accumulator can overflow int64 for arbitrary states")
        out.append(dict(pattern=sh.pattern, gain_int=int(gain), gain_shift=k, numerator=form,
                        numerator_multiplies=numerator_multiplies(sh.pattern, form), b_int=b_int, a_int=tuple(a_adj),
                        frac_bits=c, b_q=np.asarray(b_int, float) / (1 << c), a_q=a_q, quantiser=quantiser,
                        b_float=tuple(float(v) for v in _unit_dc(sh)[0] * 2.0**step),
                        a_float=tuple(float(v) for v in sh.a[1:]), acc_max_any=int(acc_any)))
    return out


