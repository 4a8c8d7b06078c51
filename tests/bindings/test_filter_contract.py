"""The contract every generated filter keeps, checked once for every family of the kernel
registry whose binding is bindings.api.Filter (fir, iir and the smoothing filters):

(a) the C equals the family's bit-exact oracle;
(b) the C stays within the design's proven bound (error_bound_lsb) of the family's
    float reference;
(c) a block `process` equals per-sample `step`, and splitting a block over several
    calls changes nothing;
(d) all of that on every named edge signal (full-scale steps, impulses, alternation...).

Family-specific properties (the FIR worst case, IIR node bounds and limit cycles, the
smoothing filters' own behaviour) stay in tests/design/."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compassgen.bindings.api import Filter
from compassgen.kernels import REGISTRY
from tests.helpers.signals import int16_arrays, int16_signals

FILTER_FAMILIES = tuple(f for f in REGISTRY if f.binding is Filter)
SIGNALS = int16_arrays(400)
EDGE_SIGNALS = int16_signals()

by_family = pytest.mark.parametrize("family", FILTER_FAMILIES, ids=[f.name for f in FILTER_FAMILIES])


def design_of(designs, family):
    design = designs.get(family.name)
    if design is None:
        pytest.skip(f"the spec has no {family.spec_table}")
    return design


def run(kernel, x) -> np.ndarray:
    kernel.reset()
    return kernel.process(x)


def check_against_design(family, design, y, x) -> None:
    """(a) and (b) for one input x and the C output y."""
    assert np.array_equal(y, family.oracle(design, x)), f"{family.name}: C != oracle"
    error = np.abs(y - family.float_reference(design, x))
    assert error.max() <= design.error_bound_lsb, (
        f"{family.name}: |C - float| = {error.max():.6f} LSB > bound {design.error_bound_lsb:.6f} LSB")


def test_every_filter_family_has_what_the_contract_needs():
    assert {f.name for f in FILTER_FAMILIES} >= {"fir", "iir", "limit", "median", "mean", "median_average",
                                                  "moving_average"}
    for family in FILTER_FAMILIES:
        assert family.oracle is not None and family.float_reference is not None, family.name


@by_family
@given(x=SIGNALS)
def test_c_equals_oracle(designs, library, family, x):
    design = design_of(designs, family)
    assert np.array_equal(run(library[family.name], x), family.oracle(design, x))


@by_family
@given(x=SIGNALS)
def test_c_within_proven_bound_of_float_reference(designs, library, family, x):
    design = design_of(designs, family)
    error = np.abs(run(library[family.name], x) - family.float_reference(design, x))
    assert error.max() <= design.error_bound_lsb


@by_family
@given(x=SIGNALS, split=st.integers(0, 400), chunk=st.integers(1, 50))
def test_process_equals_step_and_split_calls(designs, library, family, x, split, chunk):
    design_of(designs, family)
    kernel = library[family.name]
    whole = run(kernel, x)
    kernel.reset()
    stepped = np.array([kernel.step(v) for v in x], dtype=np.int16)
    kernel.reset()
    halves = np.concatenate([kernel.process(x[:split]), kernel.process(x[split:])])
    kernel.reset()
    chunks = np.concatenate([kernel.process(x[i:i + chunk]) for i in range(0, len(x), chunk)])
    assert np.array_equal(whole, stepped)
    assert np.array_equal(whole, halves)
    assert np.array_equal(whole, chunks)


@pytest.mark.parametrize("name", sorted(EDGE_SIGNALS))
@by_family
def test_edge_signal(designs, library, family, name):
    design = design_of(designs, family)
    x = EDGE_SIGNALS[name]
    check_against_design(family, design, run(library[family.name], x), x)


@by_family
def test_state_size_and_bound_match_the_manifest(designs, library, family):
    design = design_of(designs, family)
    entry = library.manifest["kernels"][family.name]
    assert library[family.name].state_bytes == entry["state_bytes"]
    assert entry["error_bound_lsb"] == pytest.approx(design.error_bound_lsb, rel=1e-8)
