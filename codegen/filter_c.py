"""The C every filter kernel (FIR, IIR, smoothing) shares, named by its FilterApi:
the header's three documented prototypes (templates/filter.h.in) and the step and
block-process definitions around the per-sample core (templates/filter.c.in)."""
from __future__ import annotations

from .kernel import FilterApi, q15_io
from .render import render


def declarations(api: FilterApi, reset: str = "the zero state") -> str:
    """init, step and process prototypes, each with its comment."""
    return render("filter.h.in", reset=reset, init=api.init, step=api.step, process=api.process)


def step_and_process(api: FilterApi, sample_fn: str) -> str:
    """The step wrapper of the sample core and the block function: one loop over the core,
    which the compiler inlines."""
    return render("filter.c.in", step=api.step, process=api.process, sample_fn=sample_fn)


def manifest_head(kind: str, api: FilterApi, header_name: str, output_note: str, state_bytes: int) -> dict:
    """The first entries of a filter's manifest record: its C names, int16 in and out, state size."""
    return {
        "kind": kind,
        "c": {"header": header_name, "state_type": api.state_type, **api.signatures()},
        "input": q15_io("any int16 sequence"),
        "output": q15_io(output_note),
        "state_bytes": state_bytes,
    }
