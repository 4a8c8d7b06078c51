"""What the benchmarks know about each kernel family: one row per manifest kind.

A row names the adapter that measures our kernel of that kind (kernels.py) and its
modes, whether the CI subset (--quick, --check) includes it, its CMSIS-DSP counterparts
(primary first: the one the goals and the chart compare with) and the CMSIS-DSP sources
they need, the goals of issue 5 it is held to, and where results.md / results.png show
it.  Adding a kernel family is one row here (and an adapter in kernels.py if none fits).

A manifest kernel whose kind has no row is measured as a filter (FILTER) when it has a
state struct and init/step/process, and not at all otherwise. The kinds of
kernels.PER_CALL (disturbance, calibration and the fits' per-sample add, set/reset, frame,
WMM table) are measured per call, for the cycle budget (budget.py).
"""
from __future__ import annotations

from dataclasses import dataclass

from . import kernels as K

BLOCK_MODES = ("block1", "block64")
FILTER_MODES = ("block1", "block64", "step")
FILTER_KEYS = {"state_type", "init", "step", "process"}


@dataclass(frozen=True)
class RatioGoal:
    """Our estimated cycles per sample over the primary CMSIS function's, at most `limit`
    at both ends of the model's range; mode "step" is compared with CMSIS at block 1."""
    label: str
    mode: str
    limit: float
    against: str | None = None    # a CMSIS function other than the primary (equal precision)
    variant: bool = False         # ours: the family's variant library's kernel (Family.variant)


@dataclass(frozen=True)
class SizeGoal:
    """Our init+process smaller than a CMSIS function's init+kernel+coefficients (default:
    the primary), ours from the committed library or from the family's variant library;
    `ours` names it in the goal's label (e.g. " (q31)")."""
    against: str | None = None
    variant: bool = False
    ours: str = ""


@dataclass(frozen=True)
class Variant:
    """The family's kernel of a variant library (compassgen.kernels.VARIANTS, generated
    into the cache) measured beside the committed one, its rows labelled
    "<function> (<tag>)": a structure the committed spec does not choose, held to the
    goals against the CMSIS function of its own precision."""
    library: str
    tag: str


@dataclass(frozen=True)
class CycleGoal:
    """At most `limit` estimated cycles per sample (block 64) on every config of `core`."""
    label: str
    core: str
    limit: int


@dataclass(frozen=True)
class Family:
    kind: str
    ours: type                    # adapter of our kernels: ours.for_kernel(name, entry, manifest, reference)
    modes: tuple[str, ...]
    quick: bool                   # in the CI subset
    cmsis: tuple[str, ...] = ()   # CMSIS-DSP counterparts, primary first
    cmsis_adapter: type | None = None   # cmsis_adapter.beside(function, our first entry or None)
    cmsis_sources: tuple[str, ...] = ()  # in the sdist; compiled and linked in this order
    ratio_goals: tuple[RatioGoal, ...] = ()
    error_goal: bool = False      # our max |error| against the primary's
    cycle_goal: CycleGoal | None = None
    size_goals: tuple[SizeGoal, ...] = ()
    variant: Variant | None = None  # measured in the repository's run (benchmarks.run) only
    ram_table: bool = False       # in results.md's RAM table, beside its CMSIS counterparts
    # Our function drawn beside the primary in results.png; None draws an empty bar
    # labelled "not generated".  atan2 has been drawn that way since before lc_atan2
    # existed; it stays None so that results.png is unchanged.
    chart_ours: str | None = None

    @property
    def primary(self) -> str | None:
        return self.cmsis[0] if self.cmsis else None


FAMILIES = (
    Family("fir", K.OurFilter, FILTER_MODES, quick=True,
           cmsis=("arm_fir_q15", "arm_fir_fast_q15"), cmsis_adapter=K.CmsisFir,
           cmsis_sources=("Source/FilteringFunctions/arm_fir_q15.c",
                          "Source/FilteringFunctions/arm_fir_fast_q15.c",
                          "Source/FilteringFunctions/arm_fir_init_q15.c"),
           ratio_goals=(RatioGoal("20-tap FIR, block 64", "block64", 0.7),
                        RatioGoal("20-tap FIR, block 1", "block1", 0.3),
                        RatioGoal("20-tap FIR, one sample via step()", "step", 0.3)),
           size_goals=(SizeGoal(),), ram_table=True, chart_ours="lc_fir"),
    Family("iir", K.OurFilter, FILTER_MODES, quick=True,
           cmsis=("arm_biquad_cascade_df1_q15", "arm_biquad_cascade_df1_fast_q15",
                  "arm_biquad_cas_df1_32x64_q31", "arm_biquad_cascade_df1_q31"),
           cmsis_adapter=K.CmsisBiquad,
           cmsis_sources=("Source/FilteringFunctions/arm_biquad_cascade_df1_q15.c",
                          "Source/FilteringFunctions/arm_biquad_cascade_df1_fast_q15.c",
                          "Source/FilteringFunctions/arm_biquad_cascade_df1_init_q15.c",
                          "Source/FilteringFunctions/arm_biquad_cascade_df1_32x64_q31.c",
                          "Source/FilteringFunctions/arm_biquad_cascade_df1_32x64_init_q31.c",
                          "Source/FilteringFunctions/arm_biquad_cascade_df1_q31.c",
                          "Source/FilteringFunctions/arm_biquad_cascade_df1_init_q31.c"),
           # Like with like: the thesis IIR is the q31 structure (int32 states, 64-bit
           # accumulator), held to the 32x64 function of its precision; the q15 structure
           # (int16 states) is measured on the variant library and held to df1_q15.
           ratio_goals=(RatioGoal("5th-order IIR, q15 structure vs arm_biquad_cascade_df1_q15, block 64", "block64",
                                  0.7, variant=True),
                        RatioGoal("5th-order IIR, q15 structure vs arm_biquad_cascade_df1_q15, block 1", "block1",
                                  0.7, variant=True),
                        RatioGoal("5th-order IIR (q31) vs arm_biquad_cas_df1_32x64_q31, block 64", "block64",
                                  0.7, against="arm_biquad_cas_df1_32x64_q31"),
                        RatioGoal("5th-order IIR (q31) vs arm_biquad_cas_df1_32x64_q31, block 1", "block1",
                                  0.7, against="arm_biquad_cas_df1_32x64_q31")),
           size_goals=(SizeGoal(variant=True, ours=", q15 structure"),
                       SizeGoal(against="arm_biquad_cas_df1_32x64_q31", ours=" (q31)")),
           variant=Variant("filters_iir_q15", "q15"), ram_table=True, chart_ours="lc_iir"),
    Family("atan2", K.OurAtan2, BLOCK_MODES, quick=True,
           cmsis=("arm_atan2_q15",), cmsis_adapter=K.CmsisAtan2,
           cmsis_sources=("Source/FastMathFunctions/arm_atan2_q15.c",
                          "Source/FastMathFunctions/arm_divide_q15.c",
                          "Source/BasicMathFunctions/arm_abs_q15.c"),
           ratio_goals=(RatioGoal("atan2 (per call)", "block64", 0.3),), error_goal=True),
    Family("heading", K.OurHeading, BLOCK_MODES, quick=False),
    # the cycle budget's per-call kernels (kernels.PER_CALL): 64 calls, their mean
    *(Family(kind, K.OurCall, ("block64",), quick=False) for kind in K.PER_CALL),
    Family("compass", K.OurCompass, BLOCK_MODES, quick=False,
           cycle_goal=CycleGoal("compass step", "M3", 1000), variant=Variant("compass_sliding", "sliding chain")),
)
def variant_label(function: str, family: Family) -> str:
    """The function label of the family's variant-library rows, e.g. "lc_iir (q15)"."""
    return f"{function} ({family.variant.tag})"


FILTER = Family("filter", K.OurFilter, FILTER_MODES, quick=False)
BY_KIND = {f.kind: f for f in FAMILIES}


def family_of(kind: str, entry: dict) -> Family | None:
    """The row a manifest kernel is measured by (None: not measured)."""
    if kind in BY_KIND:
        return BY_KIND[kind]
    return FILTER if FILTER_KEYS <= entry["c"].keys() else None
