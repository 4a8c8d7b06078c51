"""Estimated Cortex-M cycles per sample of a designed IIR structure, from its shape.

The design chooses the cheapest structure whose proven bound meets the spec, before any C
exists, so the cost is a linear model of what the generated code does per sample:

    cycles = base + per_section * sections + per_multiply * multiplies
             + per_toward_zero * (sections rounding toward zero) + per_word * history words

(multiplies: one per numerator gain or coefficient and per feedback coefficient). The
coefficients are fitted to the benchmark's model cycles (benchmarks/timing_model.py,
worst case, process() over a block of 64 samples, arm-none-eabi-gcc -O2) of generated
libraries; docs/iir-structures.md gives the fit and its residuals, measured by
`python -m benchmarks.iir_fit`. The M3 figures decide; the M4 ones are reported.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CostModel:
    base: float
    per_section: float
    per_multiply: float
    per_toward_zero: float
    per_word: float


# Fitted by `python -m benchmarks.iir_fit` (non-negative least squares over 30 generated
# designs; largest residual 11.5 cycles for q15, 24 for q31 on M3: docs/iir-structures.md).
MODELS = {
    ("q15", "M3"): CostModel(base=11.5, per_section=0.9, per_multiply=5.66, per_toward_zero=3.1, per_word=2.33),
    ("q31", "M3"): CostModel(base=0.0, per_section=0.0, per_multiply=16.5, per_toward_zero=0.6, per_word=0.0),
    ("q15", "M4"): CostModel(base=9.8, per_section=0.0, per_multiply=4.48, per_toward_zero=2.7, per_word=3.52),
    ("q31", "M4"): CostModel(base=0.0, per_section=3.35, per_multiply=8.83, per_toward_zero=0.1, per_word=0.84),
}
CORES = ("M3", "M4")


def features(sections, history) -> dict:
    """What the model counts, from the designed sections (IirSection objects or the
    structure modules' dicts) and the history words."""
    multiplies = 0
    toward_zero = 0
    for s in sections:
        get = s.get if isinstance(s, dict) else lambda key, s=s: getattr(s, key)
        multiplies += get("numerator_multiplies") + sum(1 for a in get("a_int") if a != 0)
        toward_zero += get("quantiser") == "toward_zero"
    return {"sections": len(sections), "multiplies": multiplies, "toward_zero": toward_zero,
            "words": int(sum(history))}


def estimate(structure: str, sections, history, core: str = "M3") -> float:
    m = MODELS[(structure, core)]
    f = features(sections, history)
    return (m.base + m.per_section * f["sections"] + m.per_multiply * f["multiplies"]
            + m.per_toward_zero * f["toward_zero"] + m.per_word * f["words"])
