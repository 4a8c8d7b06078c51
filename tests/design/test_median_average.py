"""The two median-average forms: the sliding one (the window's sum and extremes, the
extremes found again only when the one that left is not replaced) and the thesis's block
form (one output per block of N). The contract every filter keeps (C == oracle on random
and edge signals, the bound, block == steps) is tests/bindings/test_filter_contract.py;
here: the signals that drive the sliding form's rescans (ties, ramps, a few levels) and
what the block form is, against the sliding form and the definition."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from compassgen.design.smoothing import design_smoothing, smoothing_oracle, smoothing_reference

FORMS = ("median_average", "median_average_block")
# Few distinct levels: ties between the leaving sample and the extremes are frequent.
FEW_LEVELS = arrays(np.int16, st.integers(1, 300), elements=st.sampled_from([-32768, -2, -1, 0, 1, 2, 32767]))
RAMPS = st.builds(lambda start, step, n: np.clip(start + step * np.arange(n), -32768, 32767).astype(np.int16),
                  st.integers(-32768, 32767), st.integers(-700, 700), st.integers(1, 300))


def run(library, kind, x):
    library[kind].reset()
    return library[kind].process(x)


def design_of(designs, kind):
    (design,) = [d for d in designs.smoothing if d.kind == kind]
    return design


def definition(window: np.ndarray) -> float:
    """Drop the largest and the smallest sample, average the rest (all, under 3)."""
    w = np.sort(window.astype(float))
    return float(w.mean() if len(w) < 3 else w[1:-1].mean())


@pytest.mark.parametrize("kind", FORMS)
@given(x=st.one_of(FEW_LEVELS, RAMPS))
def test_c_equals_oracle_on_ties_and_ramps(designs, library, kind, x):
    assert np.array_equal(run(library, kind, x), smoothing_oracle(design_of(designs, kind), x))


@pytest.mark.parametrize("direction", [1, -1])
def test_sliding_form_on_a_ramp_rescans_every_sample(designs, library, direction):
    """A monotone ramp: the leaving sample is always an extreme, the worst case of the
    rescans; the output is the mean of the middle samples, exactly."""
    d = design_of(designs, "median_average")
    x = (direction * 40 * np.arange(400) - direction * 8000).astype(np.int16)
    y = run(library, "median_average", x)
    n = d.window
    want = [np.floor(definition(x[i - n + 1: i + 1]) + 0.5) for i in range(n - 1, len(x))]  # ties up
    assert np.array_equal(y[n - 1:], want)


def test_block_form_is_the_sliding_form_at_block_ends_and_held_between(designs, library):
    n = design_of(designs, "median_average_block").window
    assert n == design_of(designs, "median_average").window  # the thesis spec: the same N
    x = np.random.default_rng(18).integers(-32768, 32768, 30 * n).astype(np.int16)
    block = run(library, "median_average_block", x)
    sliding = run(library, "median_average", x)
    assert np.array_equal(block[:n], sliding[:n])                # first block: the samples so far
    assert np.array_equal(block[n - 1::n], sliding[n - 1::n])    # each block end
    for k in range(1, 30):
        assert np.all(block[k * n: (k + 1) * n - 1] == block[k * n - 1])  # held inside the block


def test_block_form_against_the_definition_per_block(designs, library):
    n = design_of(designs, "median_average_block").window
    x = np.random.default_rng(7).integers(-32768, 32768, 20 * n).astype(np.int16)
    y = run(library, "median_average_block", x)
    want = [definition(b) for b in x.reshape(-1, n)]
    assert np.abs(y[n - 1::n] - want).max() <= 0.5


@pytest.mark.parametrize("kind", FORMS)
def test_a_spike_per_block_is_removed(designs, library, kind):
    n = design_of(designs, kind).window
    x = np.full(12 * n, 500, dtype=np.int16)
    x[n + 3::2 * n] = 32767     # one spike up and one down in each window of N at most
    x[n + 5::2 * n] = -32768
    assert np.all(run(library, kind, x)[n:] == 500)


@pytest.mark.parametrize("window", [3, 4, 7, 255])
@given(x=arrays(np.int16, st.integers(1, 600), elements=st.integers(-32768, 32767)))
def test_block_oracle_within_half_an_lsb_of_the_definition(window, x):
    d = design_smoothing("median_average_block", window)
    assert d.error_bound_lsb == 0.5
    assert np.abs(smoothing_oracle(d, x) - smoothing_reference(d, x)).max() <= d.error_bound_lsb


def test_block_oracle_edge_cases():
    d = design_smoothing("median_average_block", 3)
    assert list(smoothing_oracle(d, [7])) == [7]
    assert list(smoothing_oracle(d, [1, 2])) == [1, 2]                # mean 1.5, ties toward +inf
    assert list(smoothing_oracle(d, [1, 2, 9, 4, 4, 4, 0])) == [1, 2, 2, 2, 2, 4, 4]
    assert list(smoothing_oracle(d, [-32768] * 4)) == [-32768] * 4
    with pytest.raises(ValueError):
        design_smoothing("median_average_block", 2)


@pytest.mark.parametrize("field, value", [("pos", 0xFFFF), ("pos", 20), ("sum", 0x7FFFFFF0), ("sum", -400000)])
def test_a_corrupted_sliding_state_restarts_the_window(designs, library, field, value):
    """docs/bad-input.md: a corrupted state (its position or running sum out of range)
    restarts the window: from the next sample on the output is a fresh filter's."""
    d = design_of(designs, "median_average")
    k = library["median_average"]
    rng = np.random.default_rng(7)
    before, after = (rng.integers(-3000, 3000, n).astype(np.int16) for n in (37, 25))
    run(library, "median_average", before)
    raw = k._ffi.buffer(k._state)          # the struct's bytes: sum (int32) first, pos after ring, low, high
    offset, size = (0, 4) if field == "sum" else (4 + 2 * d.window + 4, 2)
    raw[offset:offset + size] = int(value).to_bytes(size, "little", signed=field == "sum")
    assert np.array_equal(k.process(after), smoothing_oracle(d, after))
