"""The kernel registry: one record per kernel family, the one list every stage iterates.

design (pipeline.design_library), generate (pipeline.emit_library), measure
(verify.measure), report (report.full), bindings (pipeline.load_library), the Frama-C
proofs (proof/run.py) and the fuzzers (fuzz/run.py) all walk REGISTRY; none of them
switches on a kernel's name. The order is the generation order: manifest entries,
sources and report sections come out in it.

The registry sits above the layers it joins (design/ imports no codegen, codegen no
bindings): each record only points at the functions and classes of those layers.

Adding a kernel (docs/architecture.md has a worked example): a design module
(design/<name>.py: spec -> frozen design object, and its bit-exact oracle), an emitter
(codegen/<name>_c.py: design -> EmittedKernel), one KernelFamily record below, its tests.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Any, Callable, Mapping

import numpy as np

from .bindings.api import Atan2, Compass, Disturbance, Filter, Heading, SetReset, WmmTable
from .codegen.atan2_c import emit_atan2
from .codegen.calibration3d_c import emit_calibration3d
from .codegen.calibration_c import emit_calibration
from .codegen.compass_c import emit_compass
from .codegen.disturbance_c import emit_disturbance
from .codegen.fir_c import emit_fir
from .codegen.frame_c import emit_frame
from .codegen.heading_c import emit_heading
from .codegen.iir_c import emit_iir
from .codegen.setreset_c import emit_setreset
from .codegen.smoothing_c import emit_smoothing
from .codegen.wmm_table_c import emit_wmm_table
from .design.atan2 import atan2_oracle, design_atan2
from .design.calibration.kernel import check_model, correct_model, design_calibration_kernel, identity_params
from .design.calibration.kernel3d import design_calibration3d_kernel
from .design.compass import chain_period, design_compass, evaluated_steps, status_oracle
from .design.declination import design_declination, design_wmm_table, wmm_table_oracle
from .design.disturbance import FLAGS as DISTURBANCE_FLAGS
from .design.disturbance import design_disturbance, disturbance_oracle
from .design.fir import design_fir, fir_float_reference, fir_oracle
from .design.frame import aligned_model, design_frame, frame_check_model
from .design.heading import design_heading, heading_float64, heading_oracle
from .design.iir import design_iir, iir_float_reference, iir_oracle
from .design.setreset import design_setreset, setreset_oracle
from .design.smoothing import design_smoothing, smoothing_oracle, smoothing_reference
from .design.spec import Spec, load_spec, spec_to_dict
from .design.target import design_target
from .report.calibration_section import calibration_section
from .report.disturbance_section import disturbance_section
from .report.filters import fir_section, iir_section
from .report.heading_section import heading_section
from .report.wmm_table_section import wmm_table_section
from .report.summary import (atan2_summary, calibration3d_summary, calibration_summary, compass_summary,
                             disturbance_summary, filter_summary, frame_summary, heading_summary, setreset_summary,
                             smoothing_summary, wmm_table_summary)
from .verify.measure import fir_worst_cases, iir_worst_cases


@dataclass(frozen=True)
class ProofAnalysis:
    """One Frama-C/Eva analysis (proof/run.py) of the committed library: the library
    sources it links (stems without the prefix: "fir" is src/<prefix>_fir.c), its driver
    in proof/, and preprocessor arguments that select the kernel or a code path.
    `{p}` / `{P}` in cpp stand for the prefix in lower / upper case."""

    name: str
    sources: tuple[str, ...]
    driver: str
    cpp: tuple[str, ...] = ()
    precision: int = 3
    eva: tuple[str, ...] = ()     # extra Eva options (`{p}` / `{P}` filled as in cpp)
    variant: str | None = None    # a library of VARIANTS instead of the committed one


def filter_proof(name: str, run: str, analysis: str | None = None, cpp: tuple[str, ...] = (),
                 precision: int = 3, variant: str | None = None) -> ProofAnalysis:
    """A filter through proof/filter_main.c: `run` steps from init (a C expression), then a
    block call, then the same from a state of arbitrary bytes."""
    return ProofAnalysis(analysis or name, (name,), "filter_main.c",
                         (f"-DLC_PROOF_KERNEL={{p}}_{name}", f"-DLC_PROOF_RUN={run}",
                          f"-include {{p}}_{name}.h", *cpp), precision, variant=variant)


@dataclass(frozen=True)
class FuzzHarness:
    """A libFuzzer harness in fuzz/ (one may serve several kernel families)."""

    name: str
    source: str
    max_len: int
    variant: str | None = None    # a library of VARIANTS instead of the committed one


FILTERS_FUZZ = FuzzHarness("filters", "fuzz_filters.c", 1 + 84 + 2 * 512)


def _thesis_filters(**iir) -> dict:
    """The thesis spec's filter tables (FIR, IIR, smoothing) with the IIR keys changed."""
    thesis = spec_to_dict(load_spec())
    data = {table: thesis[table] for table in ("library", "sampling", "fir", "iir", "smoothing")}
    data["iir"] = {**data["iir"], **iir}
    return data


def _thesis_sliding_chain() -> dict:
    """The thesis spec with both compass chains in the sliding median-average: a new heading
    every sample, the step evaluating every sample."""
    thesis = spec_to_dict(load_spec())
    chain = ["median_average"]
    return {**thesis, "compass": {**thesis["compass"], "mag_filters": chain, "accel_filters": chain}}


# Libraries that the proof, the fuzzers and the benchmarks analyse besides the committed
# one, generated into the cache (compassgen.pipeline.spec_library): the thesis filters with
# the IIR in the structure the thesis design does not choose, so that both IIR structures
# are proven and fuzzed (tests/design/test_iir_structures.py checks the thesis takes the
# other one); the thesis chain in its sliding form (a heading every sample), proven and
# measured beside the block form the thesis spec takes.
VARIANTS: Mapping[str, dict] = {
    "filters_iir_q15": _thesis_filters(structure="q15", max_error_lsb=100.0),
    "compass_sliding": _thesis_sliding_chain(),
}


@dataclass(frozen=True)
class KernelFamily:
    """Everything the pipeline knows about one kernel family, by stage.

    design(spec, designed) returns the family's design object, or None when the spec
    does not ask for it; `designed` holds the families designed before it (heading
    uses atan2's design). emit(design, prefix, spec_name) returns an EmittedKernel.
    oracle(design, ...) is the bit-exact Python model of the C; float_reference(design,
    ...) the unquantised reference its error bound is stated against; worst_cases(design)
    the named int16 signals that realise the bound (measured by verify.measure);
    binding the bindings.api wrapper class; summary(name, design) its one line in
    `compassgen design`; report(context, name, design) its report section (Markdown,
    figures written beside it); proof and fuzz its analyses. target_options(target) gives
    emit's keyword arguments for the spec's target (design.target.TargetDesign), for a
    family whose C depends on it."""

    name: str
    spec_table: str
    design: Callable[[Spec, Mapping[str, Any]], Any]
    emit: Callable[..., Any]
    oracle: Callable[..., Any] | None = None
    float_reference: Callable[..., Any] | None = None
    worst_cases: Callable[[Any], dict] | None = None
    binding: type | None = None
    summary: Callable[[str, Any], str] | None = None
    report: Callable[..., str] | None = None
    proof: tuple[ProofAnalysis, ...] = ()
    fuzz: FuzzHarness | None = None
    target_options: Callable[[Any], dict] | None = None


# --- design adapters: spec (and earlier designs) -> one family's design ---------------

def _design_fir(spec: Spec, designed: Mapping[str, Any]):
    return design_fir(spec.fir, spec.sample_rate_hz) if spec.fir is not None else None


def _design_iir(spec: Spec, designed: Mapping[str, Any]):
    return design_iir(spec.iir, spec.sample_rate_hz) if spec.iir is not None else None


def _design_smoothing(kind: str, spec: Spec, designed: Mapping[str, Any]):
    for f in spec.smoothing:
        if f.kind == kind:
            return design_smoothing(f.kind, f.window, f.threshold, f.max_rejects)
    return None


def _design_atan2(spec: Spec, designed: Mapping[str, Any]):
    # The spec parser supplies [atan2] and [declination] whenever [heading] is present.
    return design_atan2(spec.atan2) if spec.atan2 is not None else None


def _design_heading(spec: Spec, designed: Mapping[str, Any]):
    if spec.heading is None:
        return None
    return design_heading(spec.heading, designed["atan2"], design_declination(spec.declination),
                          long_multiply=design_target(spec.target).long_multiply)


def _design_wmm_table(spec: Spec, designed: Mapping[str, Any]):
    return design_wmm_table(spec.wmm_table) if spec.wmm_table is not None else None


def _design_calibration(spec: Spec, designed: Mapping[str, Any]):
    # Magnetometer correction and on-device fits: always generated (thesis firmware); the
    # compass step's frame checks (frame family) name every method code.
    return design_calibration_kernel(kind_methods=spec.compass is not None)


def _design_setreset(spec: Spec, designed: Mapping[str, Any]):
    return design_setreset(spec.setreset, spec.sample_rate_hz) if spec.setreset is not None else None


def _design_frame(spec: Spec, designed: Mapping[str, Any]):
    # The compass step checks and applies the accelerometer calibration and the alignment.
    if spec.compass is None:
        return None
    heading = designed["heading"]
    return design_frame(heading.mag_map, heading.accel_map, spec.accelerometer)


def _calibration_options(target) -> dict:
    # target.on_device_fit = false: the correction only, no <prefix>_cal_fit.c / _cal_num.c
    return {"on_device_fit": target.on_device_fit}


def _design_disturbance(spec: Spec, designed: Mapping[str, Any]):
    if spec.disturbance is None:
        return None
    # the compass step runs the detector once every `period` steps (design/compass.py)
    period = (chain_period((spec.compass.mag_filters, spec.compass.accel_filters), designed)
              if spec.compass is not None else 1)
    return design_disturbance(spec.disturbance, designed["heading"], spec.sample_rate_hz / period)


def _design_calibration3d(spec: Spec, designed: Mapping[str, Any]):
    # On-device sphere/ellipsoid fits and their online mode: generated with the 2-D fits
    # (left out, like them, when target.on_device_fit = false).
    return design_calibration3d_kernel() if design_target(spec.target).on_device_fit else None


def _design_compass(spec: Spec, designed: Mapping[str, Any]):
    return design_compass(spec, designed) if spec.compass is not None else None


def compass_oracle(designs, mag, acc, params, accel_cal=None, alignment=None, checksum: int | None = None,
                   declination_lsb: int | None = None) -> dict:
    """The compass step from init as the composition of its kernels' oracles: each axis
    through the chain's filters in order, the magnetometer calibration (refused when
    check_model fails for `checksum`, default the params' own), the accelerometer
    calibration (accel_cal None: the identity), the alignment (None: the identity) in each
    sensor's axes, the heading (with the declination last set, None: the spec's), the
    disturbance detector and the status word with the hold (design.compass.status_oracle)."""
    def chain(names, samples):
        out = np.asarray(samples, dtype=np.int64).copy()
        for name in names:
            oracle, design = FAMILIES[name].oracle, designs[name]
            out = np.stack([oracle(design, out[:, k]) for k in range(3)], axis=1).astype(np.int64)
        return out

    mag_f = chain(designs["compass"].mag_filters, mag)
    acc_f = chain(designs["compass"].accel_filters, acc)
    # the stages after the filters run on the evaluated steps only; the others repeat the
    # last evaluated step's output (design.compass: the evaluation period)
    mask = evaluated_steps(len(mag_f), designs["compass"].period)
    evaluated = np.nonzero(mask)[0]
    rows = np.searchsorted(evaluated, np.maximum.accumulate(np.where(mask, np.arange(len(mag_f)), 0)))
    stages = _compass_stages(designs, mag_f[evaluated], acc_f[evaluated], evaluated, params, accel_cal, alignment,
                             checksum, declination_lsb)
    held = {key: _rows(value, rows) for key, value in stages.items()}
    return {"mag_filtered": mag_f, "accel_filtered": acc_f, **held}


def _rows(value, rows):
    """A per-evaluation output (array or dict of arrays) at the given evaluation rows."""
    if isinstance(value, dict):
        return {key: _rows(v, rows) for key, v in value.items()}
    return np.asarray(value)[rows]


def _compass_stages(designs, mag_f, acc_f, steps, params, accel_cal, alignment, checksum, declination_lsb) -> dict:
    """Calibration, alignment, heading, disturbance and status of the evaluated steps
    (`steps`: their indices since init), from the filters' outputs there."""
    frame = designs["frame"]
    cal_valid = check_model(params, params.checksum if checksum is None else checksum) == "OK"
    mag_c = correct_model(params, mag_f).astype(np.int64) if cal_valid else mag_f
    acc_c = correct_model(accel_cal or identity_params(), acc_f).astype(np.int64)
    if alignment is not None:
        mag_c = aligned_model(frame, alignment, "MAG", mag_c).astype(np.int64)
        acc_c = aligned_model(frame, alignment, "ACCEL", acc_c).astype(np.int64)
    heading = heading_oracle(designs["heading"], mag_c, acc_c, declination_lsb)
    out = {"mag_corrected": mag_c, "accel_corrected": acc_c, **heading}
    flags = None
    if designs.get("disturbance") is not None:
        disturbance = disturbance_oracle(designs["disturbance"], mag_c, acc_c)
        out["disturbance"] = disturbance
        flags = disturbance["flags"]
    offset = designs["heading"].declination_offset if declination_lsb is None else declination_lsb % 65536
    step = status_oracle(designs["compass"], heading, acc_c, cal_valid, flags, offset,
                         DISTURBANCE_FLAGS["FIELD"] | DISTURBANCE_FLAGS["INCLINATION"], DISTURBANCE_FLAGS["DISTURBED"],
                         steps)
    out.update(magnetic=step["magnetic"], true_heading=step["true_heading"], step_status=step["status"])
    return out


def _smoothing_family(kind: str, run: str) -> KernelFamily:
    return KernelFamily(
        name=kind, spec_table=f"smoothing.{kind}", design=partial(_design_smoothing, kind),
        emit=emit_smoothing, oracle=smoothing_oracle, float_reference=smoothing_reference,
        binding=Filter, summary=smoothing_summary, proof=(filter_proof(kind, run),), fuzz=FILTERS_FUZZ)


REGISTRY: tuple[KernelFamily, ...] = (
    KernelFamily(
        name="fir", spec_table="fir", design=_design_fir, emit=emit_fir, oracle=fir_oracle,
        float_reference=fir_float_reference, worst_cases=fir_worst_cases, binding=Filter,
        summary=filter_summary, report=fir_section,
        proof=(filter_proof("fir", "2u*{P}_FIR_TAPS"),
               # the Cortex-M4 path of lc_fir.c, its ACLE intrinsics modelled in proof/acle/
               filter_proof("fir", "2u*{P}_FIR_TAPS", "fir_dsp", ("-D__ARM_FEATURE_DSP=1", "-I{proof}/acle"), 5)),
        fuzz=FILTERS_FUZZ),
    KernelFamily(
        name="iir", spec_table="iir", design=_design_iir, emit=emit_iir, oracle=iir_oracle,
        float_reference=iir_float_reference, worst_cases=iir_worst_cases, binding=Filter,
        summary=filter_summary, report=iir_section,
        # 32 steps: several times the history of either structure (the macros differ).
        # The committed IIR is fuzzed by FILTERS_FUZZ with the other filters; the other
        # structure is proven here and fuzzed by VARIANT_FUZZ, on a variant library.
        proof=(filter_proof("iir", "32u"), filter_proof("iir", "32u", "iir_q15", variant="filters_iir_q15")),
        fuzz=FILTERS_FUZZ),
    _smoothing_family("limit", "20u"),
    _smoothing_family("median", "4u*{P}_MEDIAN_N"),
    _smoothing_family("mean", "4u*{P}_MEAN_N"),
    _smoothing_family("median_average", "4u*{P}_MEDIAN_AVERAGE_N"),
    _smoothing_family("moving_average", "4u*{P}_MOVING_AVERAGE_N"),
    _smoothing_family("median_average_block", "4u*{P}_MEDIAN_AVERAGE_BLOCK_N"),
    KernelFamily(
        name="atan2", spec_table="atan2", design=_design_atan2, emit=emit_atan2, oracle=atan2_oracle,
        binding=Atan2, summary=atan2_summary, proof=(ProofAnalysis("atan2", ("atan2",), "lc_atan2_main.c"),),
        fuzz=FuzzHarness("atan2", "fuzz_atan2.c", 2048)),
    KernelFamily(
        name="heading", spec_table="heading", design=_design_heading, emit=emit_heading,
        oracle=heading_oracle, float_reference=heading_float64, binding=Heading, summary=heading_summary,
        report=heading_section,
        proof=(ProofAnalysis("heading", ("heading", "atan2"), "lc_heading_main.c"),),
        fuzz=FuzzHarness("heading", "fuzz_heading.c", 12 * 64)),
    KernelFamily(
        name="disturbance", spec_table="disturbance", design=_design_disturbance, emit=emit_disturbance,
        oracle=disturbance_oracle, binding=Disturbance, summary=disturbance_summary, report=disturbance_section,
        # precision 1: zero alarms as at 3, in a fifth of the time (a clean run at any precision is a proof)
        proof=(ProofAnalysis("disturbance", ("disturbance", "atan2"), "lc_disturbance_main.c", precision=1),),
        fuzz=FuzzHarness("disturbance", "fuzz_disturbance.c", 8 + 12 * 256)),
    KernelFamily(
        name="wmm_table", spec_table="wmm_table", design=_design_wmm_table, emit=emit_wmm_table,
        oracle=wmm_table_oracle, binding=WmmTable, summary=wmm_table_summary, report=wmm_table_section,
        proof=(ProofAnalysis("wmm_table", ("wmm_table",), "lc_wmm_table_main.c"),),
        fuzz=FuzzHarness("wmm_table", "fuzz_wmm_table.c", 8 * 64)),
    KernelFamily(
        name="calibration", spec_table="(always generated)", design=_design_calibration,
        emit=emit_calibration, oracle=correct_model, summary=calibration_summary,
        report=calibration_section,
        proof=(ProofAnalysis("cal", ("cal",), "lc_cal_main.c"),
               ProofAnalysis("cal_fit", ("cal_fit", "cal_num", "cal"), "lc_cal_fit_main.c")),
        fuzz=FuzzHarness("cal", "fuzz_cal.c", 49 + 6 * 2048), target_options=_calibration_options),
    KernelFamily(
        name="calibration3d", spec_table="(always generated)", design=_design_calibration3d,
        emit=emit_calibration3d, summary=calibration3d_summary,
        # A short widening delay: these loops have no ring heads to settle (the filters' reason
        # for 60), and it keeps the analyses within the test's time limit.
        proof=(ProofAnalysis("cal3d", ("cal3d", "cal_num", "cal"), "lc_cal3d_main.c",
                             eva=("-eva-widening-delay", "3")),
               # the online mode on the contracts of the functions the analyses "cal" and
               # "cal3d" prove for every argument (proof/lc_cal3d_online_main.c says why)
               ProofAnalysis("cal3d_online", ("cal3d_online", "cal3d", "cal_num", "cal"), "lc_cal3d_online_main.c",
                             eva=("-eva-widening-delay", "3",
                                  "-eva-use-spec", "{p}_cal3d_finish,{p}_cal3d_add,{p}_cal_correct"))),
        fuzz=FuzzHarness("cal3d", "fuzz_cal3d.c", 5 + 6 * 4096)),
    KernelFamily(
        name="setreset", spec_table="setreset", design=_design_setreset, emit=emit_setreset,
        oracle=setreset_oracle, binding=SetReset, summary=setreset_summary,
        proof=(ProofAnalysis("setreset", ("setreset",), "lc_setreset_main.c"),),
        fuzz=FuzzHarness("setreset", "fuzz_setreset.c", 1 + 16 + 13 * 128)),
    KernelFamily(
        name="frame", spec_table="accelerometer", design=_design_frame, emit=emit_frame, oracle=frame_check_model,
        summary=frame_summary, proof=(ProofAnalysis("frame", ("frame", "cal"), "lc_frame_main.c"),),
        fuzz=FuzzHarness("frame", "fuzz_frame.c", 41 + 6 * 64)),
    # Last: its C uses the filter, heading, calibration and frame types declared before it.
    KernelFamily(
        name="compass", spec_table="compass", design=_design_compass, emit=emit_compass,
        oracle=compass_oracle, binding=Compass, summary=compass_summary,
        proof=(ProofAnalysis("compass", ("compass", "median_average_block", "cal", "frame", "heading", "atan2",
                                         "disturbance"), "lc_compass_main.c", precision=1),
               # the step that evaluates every sample (the sliding chain), on its variant library
               ProofAnalysis("compass_sliding", ("compass", "median_average", "cal", "frame", "heading", "atan2",
                                                 "disturbance"), "lc_compass_main.c", precision=1,
                             variant="compass_sliding")),
        fuzz=FuzzHarness("compass", "fuzz_compass.c", 121 + 12 * 128)),
)

FAMILIES: Mapping[str, KernelFamily] = {f.name: f for f in REGISTRY}


# Harnesses run on a variant library (VARIANTS) besides the registry's: the same harness
# source, so fuzz_filters.c's kernel table stays the families that list FILTERS_FUZZ.
VARIANT_FUZZ: tuple[FuzzHarness, ...] = (
    FuzzHarness("filters_iir_q15", "fuzz_filters.c", FILTERS_FUZZ.max_len, variant="filters_iir_q15"),
    FuzzHarness("compass_sliding", "fuzz_compass.c", 121 + 12 * 128, variant="compass_sliding"),
)


def fuzz_harnesses() -> tuple[FuzzHarness, ...]:
    """Every harness once, in registry order, then the variant libraries' ones."""
    return tuple(dict.fromkeys(f.fuzz for f in REGISTRY if f.fuzz is not None)) + VARIANT_FUZZ


def proof_analyses() -> tuple[ProofAnalysis, ...]:
    return tuple(a for f in REGISTRY for a in f.proof)
