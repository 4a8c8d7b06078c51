"""What every kernel emitter returns, and the parts of the manifest entry they share."""
from __future__ import annotations

from dataclasses import dataclass, field

from . import cfmt


@dataclass(frozen=True)
class EmittedKernel:
    name: str                        # e.g. "fir": names the files and the manifest entry
    files: dict[str, str]            # relative path (include/x.h, src/x.c) -> text
    manifest: dict = field(default_factory=dict)


@dataclass(frozen=True)
class FilterApi:
    """The C names of a filter kernel: state struct, init, per-sample step, block process."""

    prefix: str
    name: str

    @property
    def base(self) -> str:
        return f"{self.prefix}_{self.name}"

    @property
    def state_type(self) -> str:
        return f"{self.base}_state_t"

    @property
    def init(self) -> str:
        return f"void {self.base}_init({self.state_type} *state)"

    @property
    def step(self) -> str:
        return f"int16_t {self.base}_step({self.state_type} *state, int16_t x)"

    @property
    def process(self) -> str:
        return (f"void {self.base}_process({self.state_type} *state, const int16_t *in, "
                f"int16_t *out, uint32_t count)")

    @property
    def fresh(self) -> str:
        """A block form's query (inline, in its header): did the last step give a new output?
        The compass step runs its later stages only then (design/compass.py, the period)."""
        return f"uint8_t {self.base}_fresh(const {self.state_type} *state)"

    def signatures(self) -> dict:
        """The manifest's "c" entry: names, and the declarations bindings need (cdef)."""
        return {
            "init": self.init,
            "step": self.step,
            "process": self.process,
            "cdef": [f"typedef struct {{ ...; }} {self.state_type};", f"{self.init};",
                     f"{self.step};", f"{self.process};"],
        }


def threshold(values, rule: str, decided_by: str = "comparison") -> dict:
    """A manifest "thresholds" item: the values where one guard of the C decides, and its
    rule. Boundary-value tests draw inputs at each value and its neighbours (+-1).
    decided_by "comparison": each value is a constant the C compares against;
    "bit_length": the C compares a bit length (<prefix>_bit_length32), which changes at
    each value (powers of two)."""
    if decided_by not in ("comparison", "bit_length"):
        raise ValueError(f"unknown threshold kind {decided_by!r}")
    item = {"values": [int(v) for v in values], "rule": rule}
    if decided_by != "comparison":
        item["decided_by"] = decided_by
    return item


def q15_io(range_note: str) -> dict:
    """Manifest description of an int16 Q15 input or output."""
    return {"type": "int16_t", "q_format": "Q15", "range": [-32768, 32767], "note": range_note}


def figures_entry(float_figures, quantised_figures) -> dict:
    return {"float": float_figures.as_dict(), "q15": quantised_figures.as_dict()}


def round_floats(values) -> list[float]:
    """Floats as the manifest stores them: 9 significant digits, stable across platforms."""
    return [float(cfmt.number(v)) for v in values]
