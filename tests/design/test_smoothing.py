"""The thesis's software filters in C: what each one is for (spikes removed, block means
held, steps accepted after max_rejects) and the oracle against the definitions for other
windows. The contract every filter keeps (C == oracle, within the bound of the exact
definition, block == steps, edge signals) is tests/bindings/test_filter_contract.py."""
from __future__ import annotations

import numpy as np
import pytest

from compassgen.design.smoothing import design_smoothing, smoothing_oracle, smoothing_reference


def run(library, kind, x):
    library[kind].reset()
    return library[kind].process(x)


def generated(library, designs, kind):
    (design,) = [d for d in designs.smoothing if d.kind == kind]
    return design


@pytest.mark.parametrize("kind", ["median", "median_average", "limit"])
def test_single_spike_is_removed(designs, library, kind):
    x = np.full(60, 1000, dtype=np.int16)
    x[30] = 31000
    assert np.all(run(library, kind, x) == 1000)


def test_mean_holds_between_blocks(designs, library):
    n = generated(library, designs, "mean").window
    x = np.arange(5 * n, dtype=np.int16) * 10
    y = run(library, "mean", x)
    for block in range(1, 5):
        held = y[block * n + n - 1 - 1]  # inside block `block`: the previous block's mean
        assert held == round(x[(block - 1) * n: block * n].mean())
        assert y[block * n + n - 1] == round(x[block * n: (block + 1) * n].mean() + 1e-9)


def test_block_median_is_every_nth_sliding_output(designs, library):
    """The thesis's block median of N equals the sliding median at each block end."""
    n = generated(library, designs, "median").window
    x = np.random.default_rng(5).integers(-32768, 32768, 40 * n).astype(np.int16)
    y = run(library, "median", x)
    blocks = x.reshape(-1, n)
    assert np.array_equal(y[n - 1::n], np.median(blocks, axis=1).astype(np.int16))


def test_limit_accepts_a_genuine_step_after_max_rejects(designs, library):
    d = generated(library, designs, "limit")
    x = np.r_[np.zeros(10), np.full(20, d.threshold + 5000)].astype(np.int16)
    y = run(library, "limit", x)
    assert np.all(y[:10 + d.max_rejects] == 0)
    assert np.all(y[10 + d.max_rejects:] == d.threshold + 5000)


@pytest.mark.parametrize("kind,window", [("median", 4), ("median", 1), ("median_average", 3), ("moving_average", 1)])
def test_oracle_matches_definition_for_other_windows(kind, window):
    """Even windows, the smallest windows: oracle within the stated bound of the definition."""
    d = design_smoothing(kind, window)
    x = np.random.default_rng(window).integers(-32768, 32768, 300)
    assert np.abs(smoothing_oracle(d, x) - smoothing_reference(d, x)).max() <= d.error_bound_lsb


@pytest.mark.parametrize("bad", [dict(kind="median_average", window=2), dict(kind="mean", window=0),
                                 dict(kind="median", window=256), dict(kind="notch", window=3)])
def test_bad_designs_are_rejected(bad):
    with pytest.raises(ValueError):
        design_smoothing(**bad)
