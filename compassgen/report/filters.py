"""The report section of a filter kernel (FIR, IIR): response and error figures (PNG)
and its Markdown.

    <kernel>_response.png   float vs Q15: magnitude, passband zoom, phase, group delay
    <kernel>_error.png      C output minus clip(float design) on random full-scale input:
                            histogram with the proven +-bound, and a time trace excerpt
                            (only when the library was built)

The section is the same for every filter; what differs between a FIR and an IIR (the
title, the fixed-point rows, the IIR's section table) is a FilterFacts, made by
`fir_facts` / `iir_facts`. The Markdown is a pure function of its inputs (no dates, no
absolute paths), so it can be compared across runs.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal
from .plotting import pyplot, save_figure

from ..codegen import cfmt
from ..design.fir import fir_float_reference
from ..design.fixedpoint import INT16_MAX
from ..design.iir import iir_float_reference
from ..design.response import frequency_grid
from ..verify.measure import c_errors, error_stats, standard_signals
from .context import ReportContext, number, table

DPI = 110
# Magnitudes below this (dB re DC) are drawn at the floor: the zeros on the unit circle
# would otherwise send the curves to -inf.
DB_FLOOR = -140.0
# Group delay is undefined at a zero on the unit circle: points whose magnitude is this
# far below DC are left out of the group-delay plot.
GROUP_DELAY_MIN_DB = -120.0
PHASE_MIN_DB = -180.0
ERROR_TRACE_SAMPLES = 400
FLOAT_STYLE = dict(color="tab:blue", lw=1.6)
Q15_STYLE = dict(color="tab:orange", lw=1.2, ls="--")
EDGE_STYLE = dict(color="0.35", lw=0.9, ls=":")


@dataclass(frozen=True)
class FilterFacts:
    """What the section says about one filter that is specific to its structure."""

    what: str                      # "20-tap Kaiser FIR low-pass (...)", for titles
    summary: str                   # the section's first paragraph
    float_sections: list           # [(b, a)] of the float design, cascaded
    q_sections: list               # [(b, a)] of the quantised design
    float_reference: object        # (design, x) -> clip(float design output)
    phase_note: str
    group_delay_title: str
    noise_note: str                # appended to the error histogram's title
    fixed_point_rows: list         # rows before "State bytes"
    state_bytes: int               # the design's count (the manifest's when there is one)
    extra_rows: list               # rows after the error bound
    details: list                  # extra Markdown lines after the fixed-point table
    measured_note: list            # Markdown lines after the measured-error table


def fir_facts(kd) -> FilterFacts:
    taps_q = np.asarray(kd.taps_int, float) / (1 << kd.coef_frac_bits)
    return FilterFacts(
        what=f"{kd.taps}-tap Kaiser FIR low-pass (beta {kd.beta:.3f}, cutoff {kd.cutoff_hz:.2f} Hz)",
        summary=(f"{kd.taps}-tap linear-phase Kaiser-window low-pass: cutoff {number(kd.cutoff_hz)} Hz, "
                 f"beta {number(kd.beta)} ({kd.choice}). Group delay {number(kd.group_delay_samples)} samples."),
        float_sections=[(np.asarray(kd.taps_float, float), np.array([1.0]))],
        q_sections=[(taps_q, np.array([1.0]))],
        float_reference=fir_float_reference,
        phase_note=" (steps of 180 deg at the stopband zeros)",
        group_delay_title=(f"group delay: constant {cfmt.number(kd.group_delay_samples)} samples "
                           "(symmetric taps)"),
        noise_note="",
        fixed_point_rows=[
            ["Coefficients", f"Q{kd.coef_frac_bits}, symmetric (folded): {'yes' if kd.symmetric else 'no'}"],
            ["Accumulator", f"int{kd.acc_bits}_t Q{kd.coef_frac_bits + 15}, output shift {kd.output_shift}"],
            ["Accumulator sup abs (proven)", str(kd.acc_max_abs)],
            ["Overflow margin (bits)", f"{kd.overflow_margin_bits:.4f}"],
        ],
        state_bytes=2 * kd.state_words() + 2,
        extra_rows=[],
        details=[],
        measured_note=["`worst_case` realises the coefficient term exactly (full-scale signs of the tap "
                       "errors); `worst_case_rounding_aligned` also moves one sample slightly so the output "
                       "rounding adds its 0.5 LSB.", ""],
    )


def iir_facts(kd) -> FilterFacts:
    rows = []
    for i, s in enumerate(kd.sections):
        num = f"{s.gain_int} * ({' '.join(str(p) for p in s.pattern)})" if s.pattern else " ".join(map(str, s.b_int))
        rows.append([i + 1, s.order, f"Q{s.frac_bits}", num, s.numerator, " ".join(map(str, s.a_int)), s.quantiser,
                     f"{s.state_bound:.1f} of {s.state_limit}", s.limit_cycle.region_states,
                     "yes" if s.limit_cycle_free else ("not checked" if not s.limit_cycle.run else "**no**")])
    details = ["### Sections (execution order)", "",
               f"Section order {tuple(kd.section_order)} (indices into the paired sections): "
               f"{kd.section_order_choice}.", ""]
    details += table(["#", "Order", "Format", "Numerator (int)", "Numerator form", "a1 a2 (int)", "State quantiser",
                      "sup abs state (proven) of limit", "Limit-cycle region (states)", "Limit-cycle free"], rows)
    details += ["", "### Structures considered", "", f"{kd.structure_choice}.", ""]
    details += table(["Structure", "Est. cycles M3", "Est. cycles M4", "Proven bound (LSB)", "Verdict"],
                     [[c.structure, f"{c.cycles['M3']:.0f}", f"{c.cycles['M4']:.0f}",
                       "-" if c.error_bound_lsb is None else number(c.error_bound_lsb), c.verdict]
                      for c in kd.candidates])
    details.append("")
    return FilterFacts(
        what=f"order-{kd.order} Butterworth IIR low-pass, {len(kd.sections)} {kd.structure} sections",
        summary=(f"Order-{kd.order} Butterworth low-pass ({kd.order_choice}), cutoff "
                 f"{number(kd.cutoff_hz)} Hz, as a direct form I cascade of {len(kd.sections)} sections, "
                 f"structure {kd.structure}" + (" in complementary form (y = x - (1 - H) x)"
                                               if kd.form == "complement" else "") + "."),
        float_sections=[(row[:3], row[3:]) for row in np.asarray(kd.sos_float, float)],
        q_sections=[(row[:3], row[3:]) for row in kd.quantised_sos()],
        float_reference=iir_float_reference,
        phase_note="",
        group_delay_title="group delay",
        noise_note=f" (rounding alone, white-noise model: {kd.noise_rms_lsb:.3f} LSB)",
        fixed_point_rows=[
            ["Structure", f"{kd.structure}: int{kd.state_bits}_t states, int{kd.acc_bits}_t accumulator, "
                          f"{kd.form} form"],
            ["Output", f"last accumulator shifted by {kd.output_shift}, rounded to nearest, saturated"],
            ["Accumulator sup abs per section (proven)", ", ".join(str(s.acc_max_abs) for s in kd.sections)],
            ["Overflow margin, smallest over states and accumulators (bits)", f"{kd.min_overflow_margin_bits:.4f}"],
            ["History words per node (input, sections)", ", ".join(str(h) for h in kd.history)],
        ],
        state_bytes=kd.state_bytes(),
        extra_rows=[
            ["Error bound, state roundings inside (LSB)", number(kd.internal_rounding_lsb)],
            ["Rounding noise rms, white-noise model (LSB)", number(kd.noise_rms_lsb)],
            ["Noise gain (sum of squared L2 norms)", number(kd.noise_gain)],
            ["Exact DC", (f"yes, from sample {kd.dc.settling_samples} of a constant on, every int16 constant, "
                          f"any reachable state: {kd.dc.argument}") if kd.dc.exact else "**no**"],
            ["Zero input", f"output exactly 0 from sample {kd.dc.settling_samples} on"],
            ["Limit-cycle check", "free of zero-input limit cycles (every state reaches exactly 0)"
             if kd.states_reach_zero else "**a state may keep a residue** (see the sections)"],
            ["Estimated cycles a sample (design's model)",
             ", ".join(f"{core} {v:.0f}" for core, v in kd.estimated_cycles.items())],
        ],
        details=details,
        measured_note=[],
    )


def filter_section(ctx: ReportContext, name: str, kd, facts: FilterFacts) -> str:
    """Write the filter's figures into ctx.out_dir and return its Markdown section."""
    prefix = ctx.designs.prefix
    response = _response_data(facts, kd.sample_rate_hz)
    _plot_response(name, kd, facts, prefix, response, ctx.out_dir / f"{name}_response.png")
    kernel = ctx.library.kernels.get(name) if ctx.library is not None else None
    error_png = None
    if kernel is not None:
        error_png = ctx.out_dir / f"{name}_error.png"
        _plot_error(name, kd, facts, prefix, kernel, facts.float_reference, error_png)
    entry = ctx.manifest["kernels"].get(name) if ctx.manifest else None
    compiled_bytes = kernel.state_bytes if kernel is not None else None
    return _kernel_markdown(name, kd, facts, prefix, entry, compiled_bytes, ctx.measured.get(name), error_png)


def fir_section(ctx: ReportContext, name: str, kd) -> str:
    return filter_section(ctx, name, kd, fir_facts(kd))


def iir_section(ctx: ReportContext, name: str, kd) -> str:
    return filter_section(ctx, name, kd, iir_facts(kd))


# --- frequency responses ------------------------------------------------------------

def _response_data(facts: "FilterFacts", fs: float) -> dict:
    f = frequency_grid(fs)
    float_sections, q_sections = facts.float_sections, facts.q_sections
    out = {"f": f}
    for label, sections in (("float", float_sections), ("q15", q_sections)):
        h = np.ones(len(f), complex)
        gd = np.zeros(len(f))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # group_delay warns at unit-circle zeros
            for b, a in sections:
                b = np.trim_zeros(np.asarray(b, float), "b")
                a = np.trim_zeros(np.asarray(a, float), "b")
                h *= signal.freqz(b, a, worN=f, fs=fs)[1]
                gd += signal.group_delay((b, a), w=f, fs=fs)[1]
        mag = np.abs(h)
        db = 20.0 * np.log10(np.maximum(mag / mag[0], 10.0 ** (DB_FLOOR / 20.0)))
        gd[db < GROUP_DELAY_MIN_DB] = np.nan
        phase = np.degrees(np.unwrap(np.angle(h)))
        phase[mag <= mag[0] * 10.0 ** (PHASE_MIN_DB / 20.0)] = np.nan  # no angle at an exact zero
        out[label] = {
            "db": db,
            # Reported in dB re 1 (not re DC) for the passband zoom, where DC gain matters.
            "db_abs": 20.0 * np.log10(np.maximum(mag, 1e-300)),
            "phase_deg": phase,
            "group_delay": gd,
        }
    return out


def _title(name: str, kd, facts: "FilterFacts", prefix: str) -> str:
    return f"{prefix}_{name}: {facts.what}, fs = {cfmt.number(kd.sample_rate_hz)} Hz"


def _plot_response(name: str, kd, facts: "FilterFacts", prefix: str, r: dict, path: Path) -> None:
    plt = pyplot()
    fs = kd.sample_rate_hz
    fp, fst = kd.spec.passband_edge_hz, kd.spec.stopband_edge_hz
    ff, fq = kd.float_figures, kd.quantised_figures
    f = r["f"]
    fig, axes = plt.subplots(2, 2, figsize=(13, 9), layout="constrained")
    fig.suptitle(_title(name, kd, facts, prefix) + ": float design vs Q15", fontsize=12)

    ax = axes[0, 0]
    ax.axvspan(0, fp, color="tab:green", alpha=0.07, lw=0)
    ax.axvspan(fst, fs / 2, color="tab:red", alpha=0.07, lw=0)
    ax.plot(f, r["float"]["db"], label=f"float: ripple {ff.passband_ripple_db:.4f} dB, "
            f"attenuation {ff.stopband_attenuation_db:.2f} dB", **FLOAT_STYLE)
    ax.plot(f, r["q15"]["db"], label=f"Q15: ripple {fq.passband_ripple_db:.4f} dB, "
            f"attenuation {fq.stopband_attenuation_db:.2f} dB", **Q15_STYLE)
    ax.hlines(-fq.stopband_attenuation_db, fst, fs / 2, colors="tab:red", lw=0.9, ls="-.",
              label=f"achieved stopband level (Q15), -{fq.stopband_attenuation_db:.2f} dB")
    target = getattr(kd.spec, "min_stopband_attenuation_db", None)
    if target is not None:
        ax.hlines(-target, fst, fs / 2, colors="k", lw=1.0, ls="--",
                  label=f"required attenuation, -{cfmt.number(target)} dB")
    _edges(ax, fp, fst)
    low = min(DB_FLOOR, -fq.stopband_attenuation_db - 40.0)
    ax.set_ylim(max(low, -160.0), 8.0)
    ax.set_xlim(0, fs / 2)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("magnitude (dB re DC gain)")
    ax.set_title(f"magnitude; passband 0..{cfmt.number(fp)} Hz (green), stopband "
                 f"{cfmt.number(fst)}..{cfmt.number(fs / 2)} Hz (red)", fontsize=10)
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)

    ax = axes[0, 1]
    zoom = f <= min(fs / 2, fp + 0.25 * (fst - fp))
    ax.plot(f[zoom], r["float"]["db_abs"][zoom], label="float", **FLOAT_STYLE)
    ax.plot(f[zoom], r["q15"]["db_abs"][zoom], label="Q15", **Q15_STYLE)
    passband = f <= fp
    top, bottom = r["float"]["db_abs"][passband].max(), r["float"]["db_abs"][passband].min()
    ax.hlines([top, bottom], 0, fp, colors="tab:green", lw=0.8, ls="-.",
              label=f"float passband extremes ({top - bottom:.3f} dB p-p; limit "
                    f"{cfmt.number(kd.spec.max_passband_ripple_db)} dB)")
    ax.axvline(fp, **EDGE_STYLE)
    span = max(top - bottom, 0.05)
    ax.set_ylim(bottom - 0.6 * span, top + 0.35 * span)
    ax.set_xlim(0, f[zoom][-1])
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("magnitude (dB re 1)")
    ax.set_title("passband zoom, with the Q15 - float difference (right axis)", fontsize=10)
    diff = ax.twinx()
    diff.plot(f[zoom], 1000.0 * (r["q15"]["db_abs"][zoom] - r["float"]["db_abs"][zoom]),
              color="tab:purple", lw=0.9, alpha=0.8, label="Q15 - float (right axis)")
    diff.set_ylabel("Q15 - float (millidB)", color="tab:purple")
    diff.tick_params(axis="y", colors="tab:purple")
    lines = ax.get_legend_handles_labels()
    more = diff.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)

    ax = axes[1, 0]
    ax.plot(f, r["float"]["phase_deg"], label="float", **FLOAT_STYLE)
    ax.plot(f, r["q15"]["phase_deg"], label="Q15", **Q15_STYLE)
    _edges(ax, fp, fst)
    ax.set_xlim(0, fs / 2)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("phase (degrees, unwrapped)")
    ax.set_title("phase" + facts.phase_note, fontsize=10)
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)

    ax = axes[1, 1]
    ax.plot(f, r["float"]["group_delay"], label="float", **FLOAT_STYLE)
    ax.plot(f, r["q15"]["group_delay"], label="Q15", **Q15_STYLE)
    _edges(ax, fp, fst)
    gd = np.concatenate([r["float"]["group_delay"], r["q15"]["group_delay"]])
    gd = gd[np.isfinite(gd)]
    lo, hi = (float(gd.min()), float(gd.max())) if gd.size else (0.0, 1.0)
    pad = max(0.1 * (hi - lo), 0.5)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0, fs / 2)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"group delay (samples; 1 sample = {cfmt.number(1000.0 / fs)} ms)")
    ax.set_title(facts.group_delay_title, fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)

    save_figure(fig, path, dpi=DPI)


def _edges(ax, fp: float, fst: float) -> None:
    ax.axvline(fp, **EDGE_STYLE)
    ax.axvline(fst, **EDGE_STYLE)


# --- quantisation error of the C ----------------------------------------------------

def _plot_error(name: str, kd, facts: "FilterFacts", prefix: str, kernel, float_reference, path: Path) -> None:
    plt = pyplot()
    fs = kd.sample_rate_hz
    x = standard_signals(fs)["random_full_scale"]
    err = c_errors(kd, kernel, float_reference, x)
    kernel.reset()
    bound = float(kd.error_bound_lsb)
    stats = error_stats(err)

    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.8), layout="constrained",
                                     gridspec_kw={"width_ratios": [1, 1.3]})
    fig.suptitle(f"{_title(name, kd, facts, prefix)}\nerror of the C output vs clip(float design), "
                 f"random full-scale int16 input ({stats['samples']} samples)", fontsize=11)
    reach = np.ceil(bound) + 0.5
    bins = np.arange(-reach, reach + 1e-9, 0.1)
    counts, _, _ = left.hist(err, bins=bins, color="tab:blue", alpha=0.8, label="C - clip(float)")
    left.set_ylim(0, 1.5 * max(float(np.max(counts)), 1.0))  # room for the legend
    left.axvline(bound, color="tab:red", lw=1.5, ls="--", label=f"proven bound \u00b1{bound:.3f} LSB")
    left.axvline(-bound, color="tab:red", lw=1.5, ls="--")
    observed = stats["max_abs_error_lsb"]
    left.axvline(observed, color="0.3", lw=1.0, ls=":", label=f"observed max |error| {observed:.3f} LSB")
    left.axvline(-observed, color="0.3", lw=1.0, ls=":")
    saturated = int(np.sum(np.abs(float_reference(kd, x)) >= INT16_MAX))
    left.plot([], [], " ", label=f"{saturated} samples saturate (both clip: error ~0)")
    left.set_xlim(-reach, reach)
    left.set_xlabel("error (LSB of Q15 output)")
    left.set_ylabel("count (samples per 0.1 LSB bin)")
    title = f"histogram; rms {stats['rms_error_lsb']:.3f} LSB" + facts.noise_note
    left.set_title(title, fontsize=10)
    left.legend(loc="upper left", fontsize=8)
    left.grid(alpha=0.3)

    n = min(ERROR_TRACE_SAMPLES, len(err))
    t = np.arange(n)
    right.plot(t, err[:n], color="tab:blue", lw=0.8, marker=".", ms=3, label="C - clip(float)")
    right.axhline(bound, color="tab:red", lw=1.5, ls="--", label=f"proven bound \u00b1{bound:.3f} LSB")
    right.axhline(-bound, color="tab:red", lw=1.5, ls="--")
    right.set_ylim(-reach - 0.5, reach + 0.5)
    right.set_xlim(0, n - 1)
    right.set_xlabel(f"sample index n (1 sample = {cfmt.number(1000.0 / fs)} ms)")
    right.set_ylabel("error (LSB)")
    right.set_title(f"time trace, first {n} samples", fontsize=10)
    right.legend(loc="upper right", fontsize=8, ncol=2)
    right.grid(alpha=0.3)

    save_figure(fig, path, dpi=DPI)


# --- the Markdown -------------------------------------------------------------------

def _manifest_check(kd, entry) -> str:
    if entry is None:
        return "no manifest entry"
    same = (number(entry["error_bound_lsb"]) == number(kd.error_bound_lsb)
            and number(entry["error_bound_terms_lsb"]["coefficients"]) == number(kd.coefficient_error_lsb)
            and number(entry["error_bound_terms_lsb"]["rounding"]) == number(kd.rounding_error_lsb))
    return "equal to the design's" if same else "**differ from the design's: regenerate the library**"


def _kernel_markdown(name, kd, facts: FilterFacts, prefix: str, entry, compiled_bytes, measured, error_png) -> str:
    fs = kd.sample_rate_hz
    fp, fst = kd.spec.passband_edge_hz, kd.spec.stopband_edge_hz
    ff, fq = kd.float_figures, kd.quantised_figures
    lines = [f"## {name}: `{prefix}_{name}`", "", facts.summary, ""]

    lines.append("### Response")
    lines.append("")
    lines += table(["Figure", "Float", "Q15"], [
        [f"Passband ripple, 0..{number(fp)} Hz (dB p-p)", f"{ff.passband_ripple_db:.4f}", f"{fq.passband_ripple_db:.4f}"],
        [f"Stopband attenuation, {number(fst)}..{number(fs / 2)} Hz (dB)", f"{ff.stopband_attenuation_db:.3f}",
         f"{fq.stopband_attenuation_db:.3f}"],
        ["DC gain", f"{ff.dc_gain:.7f}", f"{fq.dc_gain:.7f}"],
    ])
    limits = [f"ripple limit {number(kd.spec.max_passband_ripple_db)} dB"]
    if getattr(kd.spec, "min_stopband_attenuation_db", None) is not None:
        limits.append(f"attenuation required {number(kd.spec.min_stopband_attenuation_db)} dB")
    lines += ["", "Spec: " + ", ".join(limits) + ".", ""]

    lines.append("### Fixed point")
    lines.append("")
    state_bytes = entry["state_bytes"] if entry else facts.state_bytes
    size = f"{state_bytes}" + (f" (compiled sizeof: {compiled_bytes})" if compiled_bytes is not None else "")
    rows = facts.fixed_point_rows + [["State bytes", size]] + [
        ["Error bound, coefficient term (LSB)", number(kd.coefficient_error_lsb)],
        ["Error bound, rounding term (LSB)", number(kd.rounding_error_lsb)],
        ["**Error bound, total (LSB)**", f"**{number(kd.error_bound_lsb)}**"],
    ] + facts.extra_rows
    lines += table(["Item", "Value"], rows)
    lines += ["", f"Manifest bounds: {_manifest_check(kd, entry)}.", ""]
    lines += facts.details

    lines.append("### Measured error of the C")
    lines.append("")
    if measured:
        bound = float(measured.get("bound_lsb", kd.error_bound_lsb))
        rows = []
        for signal_name, st in measured.items():
            if isinstance(st, dict):
                rows.append([f"`{signal_name}`", st["samples"], f"{st['max_abs_error_lsb']:.4f}",
                             f"{st['rms_error_lsb']:.4f}", f"{100.0 * st['max_abs_error_lsb'] / bound:.2f} %"])
        overall = measured["max_abs_error_lsb"]
        rows.append(["**all**", "", f"**{overall:.4f}**", "", f"{100.0 * overall / bound:.2f} %"])
        lines += table(["Test signal", "Samples", "Max abs error (LSB)", "RMS error (LSB)", "Of bound"], rows)
        verdict = "within" if overall <= bound else "**EXCEEDS**"
        lines += ["", f"Every signal is {verdict} the proven bound of {number(kd.error_bound_lsb)} LSB.", ""]
        lines += facts.measured_note
    else:
        lines += ["Not measured (pass the result of `compassgen.verify.measure.measure_errors`).", ""]

    lines.append("### Figures")
    lines.append("")
    lines.append(f"![{name} frequency response]({name}_response.png)")
    lines.append("")
    if error_png is not None:
        lines.append(f"![{name} quantisation error]({Path(error_png).name})")
    else:
        lines.append("(No error figure: no built library.)")
    lines.append("")
    return "\n".join(lines)
