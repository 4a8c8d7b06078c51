"""Butterworth low-pass IIR in fixed point, in the structure the design chooses.

The float design: the order (given, or scipy buttord's minimum), the cutoff that puts the
passband edge exactly at the ripple limit (leaving the spare order to the stopband), and
butter()'s poles and zeros paired into first- and second-order sections.

Structures (docs/iir-structures.md):

    q15  int16 states, Q<=15 coefficients, 32-bit accumulators, complementary form
         y = x - (1 - H) x                                     (design/iir_q15.py)
    q31  int32 states, Q30 coefficients, 64-bit accumulator, unit DC gain in integer
         arithmetic                                            (design/iir_q31.py)

Whatever the structure, proven here and stated in the manifest and header: no overflow of
any state or accumulator for any int16 input; |y - clip(y_float)| <= error_bound_lsb for
every input; exact DC (a constant input x gives exactly x after dc.settling_samples, from
any reachable state, every int16 x; no dead band); zero output for zero input after the
same time, the states themselves free of zero-input limit cycles (limit_cycles, an
exhaustive check over the region every orbit lies in); the quantised response within the
ripple and attenuation limits.

The choice (iir.structure = "auto"): every structure is designed in every section order
(up to 4 sections; a structured subset beyond), the order with the smallest proven bound
kept; then, cheapest first by estimated Cortex-M3 cycles (design/iir_cost.py), the first
structure whose bound is at most iir.max_error_lsb and that passes the checks above is
chosen. The manifest lists every candidate with its cycles, bound and verdict.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..progress import Progress
from . import fixedpoint as fx
from .cascade_norms import cascade_impulse, difference_l1
from .iir_cost import CORES, estimate
from .iir_q15 import complement_shapes, design_q15
from .iir_q31 import dc_settling, design_q31, upgrades
from .iir_sections import (IirSection, candidate_orders, pair_sections, pairs_to_sos, quantised_pairs,
                           section_shape)
from .limit_cycles import QUANTISER_ERROR, check_section, entry_steps, quantise, steps_to_zero
from .response import ResponseFigures, figures, frequency_grid, magnitude_sos
from .spec import IIR_ORDER_MAX, IirSpec, SpecError

STRUCTURES = ("q15", "q31")
FORM = {"q15": "complement", "q31": "direct"}
STATE_BITS = {"q15": 16, "q31": 32}
ACC_BITS = {"q15": 32, "q31": 64}
# Tolerance of the response limits for float rounding in the response evaluation (dB).
RESPONSE_EPS_DB = 1e-9


@dataclass(frozen=True)
class Candidate:
    """One structure as the choice saw it."""

    structure: str
    cycles: dict                      # core -> estimated cycles per sample (block processing)
    error_bound_lsb: float | None     # of its best section order (None: no order fits)
    verdict: str                      # "chosen", or why not

    def as_dict(self) -> dict:
        return {"structure": self.structure, "estimated_cycles": {k: round(v, 1) for k, v in self.cycles.items()},
                "error_bound_lsb": None if self.error_bound_lsb is None else float(f"{self.error_bound_lsb:.9g}"),
                "verdict": self.verdict}


@dataclass(frozen=True)
class DcExactness:
    """Exact DC: a constant input x gives exactly x from settling_samples on (counted from
    the first sample of the constant), from any reachable state, for every int16 x."""

    exact: bool
    settling_samples: int | None
    argument: str


@dataclass(frozen=True)
class IirDesign:
    sample_rate_hz: float
    spec: IirSpec
    order: int
    order_choice: str
    cutoff_hz: float
    sos_float: tuple[tuple[float, ...], ...]  # unquantised design (scipy sos, overall gain in it)
    structure: str                            # "q15" or "q31"
    structure_choice: str
    candidates: tuple[Candidate, ...]
    form: str                                 # "complement" (y = x - w) or "direct"
    sections: tuple[IirSection, ...]          # in execution order
    section_order: tuple[int, ...]            # indices into the paired sections
    section_order_choice: str
    headroom_bits: int                        # y = 2^headroom * acc_last / 2^c_last
    output_shift: int                         # c_last - headroom
    acc_bits: int
    state_bits: int
    history: tuple[int, ...]                  # words kept per node (input, then each section)
    error_bound_lsb: float
    coefficient_error_lsb: float
    rounding_error_lsb: float
    internal_rounding_lsb: float              # the state roundings' part of the rounding term
    noise_rms_lsb: float                      # rounding noise, white-noise model
    noise_gain: float                         # sum of squared L2 norms of the noise paths
    min_overflow_margin_bits: float
    dc: DcExactness
    estimated_cycles: dict                    # core -> estimated cycles per sample
    float_figures: ResponseFigures
    quantised_figures: ResponseFigures

    def state_words(self) -> int:
        return sum(self.history)

    def state_bytes(self) -> int:
        """sizeof the C state struct: int16 words, or int32 node words then the int16 input words."""
        if self.state_bits == 16:
            return 2 * self.state_words()
        size = 4 * (self.state_words() - self.history[0]) + 2 * self.history[0]
        return (size + 3) // 4 * 4

    @property
    def states_reach_zero(self) -> bool:
        return all(s.limit_cycle.free for s in self.sections)

    def quantised_pairs(self):
        """The quantised cascade as (b, a) pairs (of 1 - H for the complementary form)."""
        return quantised_pairs(self.sections, 2.0 ** self.headroom_bits)

    def quantised_impulse(self, n: int) -> np.ndarray:
        """First n samples of the quantised filter's impulse response (exact arithmetic)."""
        h = cascade_impulse(self.quantised_pairs(), n)
        if self.form == "complement":
            h = -h
            h[0] += 1.0
        return h

    def quantised_response(self, freqs) -> np.ndarray:
        """Complex response of the quantised filter at freqs (Hz), in cascade form."""
        _, h = signal.sosfreqz(pairs_to_sos(self.quantised_pairs()), worN=np.asarray(freqs, float),
                               fs=self.sample_rate_hz)
        return 1.0 - h if self.form == "complement" else h

    def quantised_sos(self) -> np.ndarray:
        """The quantised filter as sos (for the complementary form via its transfer
        function: accurate for the high cutoffs where that form is chosen)."""
        sos = pairs_to_sos(self.quantised_pairs())
        if self.form == "direct":
            return sos
        b, a = signal.sos2tf(sos)
        return signal.tf2sos(np.polysub(a, b), a)


def design_iir(spec: IirSpec, sample_rate_hz: float) -> IirDesign:
    order, order_choice = _choose_order(spec, sample_rate_hz)
    cutoff = _passband_exact_cutoff(spec, order, sample_rate_hz)
    z, p, k = signal.butter(order, cutoff, output="zpk", fs=sample_rate_hz)
    sos = pair_sections(z, p, k)
    edges = (spec.passband_edge_hz, spec.stopband_edge_hz)
    float_figures = figures(magnitude_sos(sos, sample_rate_hz), sample_rate_hz, *edges)
    if float_figures.stopband_attenuation_db < spec.min_stopband_attenuation_db:
        raise SpecError(
            "iir.order",
            f"order {order} reaches only {float_figures.stopband_attenuation_db:.1f} dB at "
            f"{spec.stopband_edge_hz} Hz, below min_stopband_attenuation_db = "
            f"{spec.min_stopband_attenuation_db}; use order >= {_minimum_order(spec, sample_rate_hz)} or \"auto\"",
        )
    names = STRUCTURES if spec.structure is None else (spec.structure,)
    float_pairs = [(row[:3], row[3:]) for row in sos]
    with Progress(f"iir: order-{order} design") as progress:
        built = {name: _orders(name, sos, float_pairs, progress) for name in names}
        cycles = {name: _cycles(name, built[name]) for name in names}
        ranked = sorted(names, key=lambda name: cycles[name]["M3"])
        verdicts, chosen = {}, None
        for name in ranked:
            if chosen is not None:
                verdicts[name] = "not needed: a cheaper structure qualified"
                continue
            verdicts[name], chosen = _qualify(name, built[name], spec, sample_rate_hz, float_pairs, edges)
    candidates = tuple(_candidate(name, built[name], cycles[name], verdicts[name], chosen) for name in ranked)
    if chosen is None:
        raise _no_structure(spec, candidates)
    return _assemble(spec, sample_rate_hz, order, order_choice, cutoff, sos, float_figures, chosen, candidates)


def iir_oracle(design: IirDesign, x, return_states: bool = False, history=None):
    """Bit-exact integer model of the generated C, from a zero initial state (or from
    `history`: per node, its design.history values, newest first; any content, as a
    corrupted state may hold).

    With return_states, also returns the value of every state before it is stored
    (shape: samples x sections), which the overflow proof bounds."""
    sections = design.sections
    hist = ([[0] * n for n in design.history] if history is None    # hist[node][j] = node value j+1 samples ago
            else [[int(v) for v in node] for node in history])
    out = np.empty(len(x), dtype=np.int16)
    raw = np.empty((len(x), len(sections)), dtype=np.int64)
    last = len(sections) - 1
    store = fx.saturate16 if design.state_bits == 16 else _wrap32
    for n, sample in enumerate(np.asarray(x, dtype=np.int64)):
        u = int(sample)
        for i, s in enumerate(sections):
            u_hist, v_hist = hist[i], hist[i + 1]
            acc = s.b_int[0] * u + sum(b * u_hist[j] for j, b in enumerate(s.b_int[1:]))
            acc -= sum(a * v_hist[j] for j, a in enumerate(s.a_int))
            raw[n, i] = quantise(acc, s.frac_bits, s.quantiser)
            v = store(int(raw[n, i]))
            if i == last:
                w = fx.round_shift(acc, design.output_shift)
                out[n] = fx.saturate16(int(sample) - w if design.form == "complement" else w)
            _push(u_hist, u)
            u = v
        _push(hist[-1], u)
    return (out, raw) if return_states else out


def iir_float_reference(design: IirDesign, x) -> np.ndarray:
    """The unquantised cascade (sos_float) in float64, clipped to int16 like the
    saturating output: what the error bound is stated against."""
    y = signal.sosfilt(np.asarray(design.sos_float, float), np.asarray(x, dtype=np.float64))
    return np.clip(y, fx.INT16_MIN, fx.INT16_MAX)


def _wrap32(v: int) -> int:
    return ((v + (1 << 31)) & 0xFFFFFFFF) - (1 << 31)


def _push(history: list, value: int) -> None:
    if history:
        history.insert(0, value)
        history.pop()


# --- designing the structures -------------------------------------------------------------

def _orders(name: str, sos, float_pairs, progress) -> list[dict]:
    """Every provable section order of the structure, smallest error bound first. Each
    entry: the structure's fit (sections as dicts, proof) plus order, coefficient error
    and bound; no limit-cycle check yet (that runs only for the order chosen)."""
    if name == "q31":
        shapes = [section_shape(row) for row in sos]
        orders = candidate_orders(len(shapes))
        fit = lambda chosen, quantisers=None, forms=None: design_q31(chosen, quantisers, forms)  # noqa: E731
    else:
        shapes, first, gain = complement_shapes(sos)
        orders = candidate_orders(len(shapes), first=first)
        fit = lambda chosen, quantisers=None, forms=None: design_q15(chosen, gain, quantisers)  # noqa: E731
    found = []
    for done, perm in enumerate(orders):
        progress.update(done, len(orders), f"{name}, section order {done + 1} of {len(orders)}")
        try:
            found.append(_bounded(name, perm, fit, [shapes[i] for i in perm], None, None, float_pairs))
        except ValueError:
            continue  # this order cannot be proven (accumulator bound, ...): try the next
    return sorted(found, key=lambda c: c["error_bound"])  # sorted() keeps the first of ties


def _bounded(name, perm, fit, shapes, quantisers, forms, float_pairs) -> dict:
    cand = fit(shapes, quantisers, forms)
    pairs = [(s["b_q"], s["a_q"]) for s in cand["sections"]]
    b, a = pairs[-1]
    pairs[-1] = (b * cand["output_scale"], a)
    cand["coefficient_error"] = fx.FULL_SCALE * difference_l1(float_pairs, pairs, complement=name == "q15")
    cand["error_bound"] = cand["coefficient_error"] + cand["rounding_error"]
    cand.update(structure=name, perm=tuple(perm), shapes=shapes,
                refit=lambda q=None, f=None: _bounded(name, perm, fit, shapes, q, f, float_pairs))
    cand["history"] = _history(cand["sections"])
    return cand


def _history(sections) -> tuple[int, ...]:
    """int16/int32 words kept per node: node 0 is the input, node i+1 the output of
    section i; a node keeps as much past as its producer's feedback or its consumer's
    numerator needs."""
    history = [len(sections[0]["b_int"]) - 1]
    for i, s in enumerate(sections):
        consumer = len(sections[i + 1]["b_int"]) - 1 if i + 1 < len(sections) else 0
        history.append(max(len(s["a_int"]), consumer))
    return tuple(history)


def _candidate(name: str, orders, cycles: dict, verdict: str, chosen) -> Candidate:
    """The record of one structure: for the chosen one its final figures (upgraded
    numerators and quantisers change both), for the others those of their best order."""
    if chosen is not None and chosen["structure"] == name:
        final = {core: estimate(name, chosen["sections"], chosen["history"], core) for core in CORES}
        return Candidate(name, final, chosen["error_bound"], "chosen")
    return Candidate(name, cycles, orders[0]["error_bound"] if orders else None, verdict)


def _cycles(name: str, orders) -> dict:
    if not orders:
        return {core: float("inf") for core in CORES}
    return {core: estimate(name, orders[0]["sections"], orders[0]["history"], core) for core in CORES}


def _qualify(name: str, orders, spec: IirSpec, fs: float, float_pairs, edges):
    """(verdict, chosen candidate or None) for one structure: the first section order,
    smallest bound first, within iir.max_error_lsb whose limit-cycle and DC proofs hold
    and whose quantised response meets the limits."""
    if not orders:
        return "no section order fits its word sizes", None
    if orders[0]["error_bound"] > spec.max_error_lsb:
        return f"proven bound {orders[0]['error_bound']:.4g} LSB > iir.max_error_lsb = {spec.max_error_lsb:g}", None
    reasons = []
    for cand in orders:
        if cand["error_bound"] > spec.max_error_lsb:
            break
        if name == "q31":
            cand = _precise_enough(cand)
            if cand is None:
                reasons.append("internal rounding >= 1/2 LSB even with every numerator in terms: "
                               "exact DC not provable")
                continue
        cand = _limit_cycle_free(cand)
        if cand is None:
            reasons.append("zero-input limit cycle")
            continue
        if cand["error_bound"] > spec.max_error_lsb:
            reasons.append(f"proven bound {cand['error_bound']:.4g} LSB > iir.max_error_lsb once limit-cycle free")
            continue
        cand["dc"] = _dc_exactness(name, cand)
        if not cand["dc"].exact:
            reasons.append(cand["dc"].argument)
            continue
        cand["figures"] = _quantised_figures(name, cand, fs, edges)
        q = cand["figures"]
        if (q.passband_ripple_db > spec.max_passband_ripple_db + RESPONSE_EPS_DB
                or q.stopband_attenuation_db < spec.min_stopband_attenuation_db - RESPONSE_EPS_DB):
            reasons.append(f"quantised response misses the limits ({q.passband_ripple_db:.3f} dB ripple, "
                           f"{q.stopband_attenuation_db:.2f} dB attenuation)")
            continue
        return "chosen", cand
    return "; ".join(dict.fromkeys(reasons)) or "no order qualified", None


def _precise_enough(cand) -> dict | None:
    """q31: while the state roundings could move the output by 1/2 LSB or more (exact DC
    not provable), give the noisiest node more room, cheapest first: its consumer's
    numerator from sum to split to terms (one more multiply each)."""
    while cand["internal_rounding"] >= 0.5:
        sections = cand["sections"]
        forms = [s["numerator"] for s in sections]
        contribution = [e * l for e, l in zip((QUANTISER_ERROR[s["quantiser"]] for s in sections), cand["path_l1"])]
        options = [(contribution[j], j) for j in range(len(sections) - 1)
                   if upgrades(sections[j + 1]["pattern"], forms[j + 1])]
        if not options:
            return None
        _, j = max(options)
        forms[j + 1] = upgrades(sections[j + 1]["pattern"], forms[j + 1])[0]
        try:
            cand = cand["refit"]([s["quantiser"] for s in sections], forms)
        except ValueError:
            return None
    return cand


def _limit_cycle_free(cand) -> dict | None:
    """The candidate with every section checked; a section whose rounding to nearest has
    a zero-input cycle is refitted rounding toward zero (and checked again)."""
    for _ in range(2):
        checks = [check_section(s["a_int"], s["frac_bits"], s["quantiser"]) for s in cand["sections"]]
        if all(c.free or (not c.run and cand["structure"] == "q31") for c in checks):
            cand["limit_cycles"] = checks
            return cand
        if all(c.free or s["quantiser"] == "toward_zero" for c, s in zip(checks, cand["sections"])):
            return None
        quantisers = [s["quantiser"] if c.free else "toward_zero" for c, s in zip(checks, cand["sections"])]
        try:
            cand = cand["refit"](quantisers, [s["numerator"] for s in cand["sections"]])
        except ValueError:
            return None
    return None


def _dc_exactness(name: str, cand) -> DcExactness:
    sections = cand["sections"]
    if name == "q31":
        internal = cand["internal_rounding"]
        if internal >= 0.5:
            return DcExactness(False, None, f"internal rounding {internal:.3g} LSB >= 1/2: exact DC not provable")
        light = [_Light(s) for s in sections]
        settle = dc_settling(light, cand["output_shift"], internal)
        if settle is None:
            return DcExactness(False, None, "the impulse response's tail does not fall below the margin")
        return DcExactness(True, settle,
                           f"unit DC gain in integers and internal rounding {internal:.4g} LSB < 1/2: the output "
                           f"rounds to the constant once the input history's part is below {0.5 - internal:.4g} LSB")
    # q15, complementary form: every section reaches exactly 0 once its input is zero.
    settle = 0
    bounds = [fx.FULL_SCALE] + cand["state_bounds"]
    for i, (s, check) in enumerate(zip(sections, cand["limit_cycles"])):
        depth = steps_to_zero(s["a_int"], s["frac_bits"], s["quantiser"])
        if depth is None:
            return DcExactness(False, None, f"section {i + 1}: no zero-input proof")
        settle += (len(s["b_int"]) - 1) + entry_steps(s["a_q"], bounds[i + 1]) + depth
    return DcExactness(True, settle + 1,
                       "complementary form: 1 - H has an exact integer zero at z = 1, so a constant input is zero "
                       "input to every section, each of which reaches exactly 0 (no zero-input limit cycle)")


class _Light:
    """The attributes dc_settling reads, from a candidate's section dict."""

    def __init__(self, s: dict):
        self.b_q, self.a_q, self.frac_bits = s["b_q"], s["a_q"], s["frac_bits"]


def _quantised_figures(name: str, cand, fs: float, edges) -> ResponseFigures:
    pairs = [(s["b_q"], s["a_q"]) for s in cand["sections"]]
    b, a = pairs[-1]
    pairs[-1] = (b * cand["output_scale"], a)
    _, h = signal.sosfreqz(pairs_to_sos(pairs), worN=frequency_grid(fs), fs=fs)
    if name == "q15":
        h = 1.0 - h
    return figures(np.abs(h), fs, *edges)


def _no_structure(spec: IirSpec, candidates) -> SpecError:
    lines = "; ".join(f"{c.structure}: {c.verdict}" for c in candidates)
    bounds = [c.error_bound_lsb for c in candidates if c.error_bound_lsb is not None]
    if spec.structure is not None:
        return SpecError("iir.structure", f"\"{spec.structure}\" cannot realise this design: {lines}")
    hint = f"; the smallest proven bound is {min(bounds):.4g} LSB" if bounds else ""
    return SpecError("iir.max_error_lsb", f"no structure qualifies for max_error_lsb = {spec.max_error_lsb:g}: "
                                          f"{lines}{hint}")


def _assemble(spec, fs, order, order_choice, cutoff, sos, float_figures, cand, candidates) -> IirDesign:
    name = cand["structure"]
    sections = tuple(
        IirSection(order=len(s["a_int"]), pattern=s["pattern"], quantiser=s["quantiser"], gain_int=s["gain_int"],
                   gain_shift=s["gain_shift"], numerator=s["numerator"], numerator_multiplies=s["numerator_multiplies"],
                   differenced=s["differenced"], rest_int=tuple(s["rest_int"]),
                   b_int=tuple(s["b_int"]), a_int=tuple(s["a_int"]), frac_bits=s["frac_bits"],
                   b_float=s["b_float"], a_float=s["a_float"], node_exponent=s["node_exponent"],
                   state_limit=s["state_limit"], state_bound=float(bound), acc_max_abs=_acc_max(s, bounds_in, bound),
                   acc_max_any=s["acc_max_any"], limit_cycle=check)
        for s, bound, bounds_in, check in zip(cand["sections"], cand["state_bounds"],
                                              [fx.FULL_SCALE] + cand["state_bounds"][:-1], cand["limit_cycles"]))
    margins = [np.log2(s.state_limit / s.state_bound) for s in sections]
    margins += [np.log2(cand["acc_limit"] / s.acc_max_any) for s in sections]
    headroom = int(round(np.log2(cand["output_scale"])))
    chosen_cycles = next(c.cycles for c in candidates if c.structure == name)
    others = [c for c in candidates if c.structure != name]
    choice = (f"{name}: {'given (iir.structure)' if spec.structure else 'the cheapest structure'} "
              f"(estimated {chosen_cycles['M3']:.0f} cycles a sample on Cortex-M3) whose proven bound, "
              f"{cand['error_bound']:.4g} LSB, is within iir.max_error_lsb = {spec.max_error_lsb:g}"
              + "".join(f"; {c.structure} (estimated {c.cycles['M3']:.0f} cycles): {c.verdict}" for c in others))
    count = len(candidate_orders(len(sections), first=None))
    return IirDesign(
        sample_rate_hz=fs, spec=spec, order=order, order_choice=order_choice, cutoff_hz=float(cutoff),
        sos_float=tuple(tuple(float(v) for v in row) for row in sos),
        structure=name, structure_choice=choice, candidates=candidates, form=FORM[name],
        sections=sections, section_order=cand["perm"],
        section_order_choice=(f"every provable order of the {len(sections)} sections designed "
                              f"({'all' if len(sections) <= 4 else f'a structured subset of {count}'}"
                              f"{', the differenced section first' if name == 'q15' else ''}); this one has the "
                              "smallest worst-case error bound"),
        headroom_bits=headroom, output_shift=cand["output_shift"], acc_bits=ACC_BITS[name],
        state_bits=STATE_BITS[name], history=cand["history"],
        error_bound_lsb=float(cand["error_bound"]), coefficient_error_lsb=float(cand["coefficient_error"]),
        rounding_error_lsb=float(cand["rounding_error"]), internal_rounding_lsb=float(cand["internal_rounding"]),
        noise_rms_lsb=float(cand["noise_rms"]), noise_gain=float(cand["noise_gain"]),
        min_overflow_margin_bits=float(min(margins)), dc=cand["dc"], estimated_cycles=chosen_cycles,
        float_figures=float_figures, quantised_figures=cand["figures"])


def _acc_max(s: dict, bound_in: float, bound_out: float) -> int:
    """Proven sup |acc| over reachable states, rounding constant included."""
    numerator = (sum(abs(r) for r in s["rest_int"]) * 2 * bound_in if s["rest_int"]
                 else sum(abs(b) for b in s["b_int"]) * bound_in)
    return int(np.ceil(numerator + sum(abs(a) for a in s["a_int"]) * bound_out)) + (1 << (s["frac_bits"] - 1))


# --- order and cutoff ------------------------------------------------------------------

def _minimum_order(spec: IirSpec, fs: float) -> int:
    order, _ = signal.buttord(spec.passband_edge_hz, spec.stopband_edge_hz,
                              spec.max_passband_ripple_db, spec.min_stopband_attenuation_db, fs=fs)
    return int(order)


def _choose_order(spec: IirSpec, fs: float) -> tuple[int, str]:
    needed = _minimum_order(spec, fs)
    if spec.order is None and needed > IIR_ORDER_MAX:
        raise SpecError(
            "iir.order",
            f'"auto" needs order {needed} for {spec.max_passband_ripple_db} dB / '
            f"{spec.min_stopband_attenuation_db} dB at {spec.passband_edge_hz}/{spec.stopband_edge_hz} Hz, "
            f"above the supported {IIR_ORDER_MAX}: widen the transition band or relax the attenuation",
        )
    if spec.order is None:
        return needed, f"minimum order for {spec.max_passband_ripple_db} dB / {spec.min_stopband_attenuation_db} dB (scipy buttord)"
    note = "given" if spec.order != needed else "given; equals the minimum order for the ripple/attenuation limits"
    return spec.order, note


def _passband_exact_cutoff(spec: IirSpec, order: int, fs: float) -> float:
    """Cutoff putting the passband edge exactly at the ripple limit (as buttord does),
    which leaves all spare order to stopband attenuation. Bilinear prewarping."""
    warped_pass = np.tan(np.pi * spec.passband_edge_hz / fs)
    eps2 = 10.0 ** (spec.max_passband_ripple_db / 10.0) - 1.0
    warped_cut = warped_pass * eps2 ** (-1.0 / (2.0 * order))
    cutoff = fs / np.pi * np.arctan(warped_cut)
    return float(min(cutoff, 0.999 * fs / 2.0))
