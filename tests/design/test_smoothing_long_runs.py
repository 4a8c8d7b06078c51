"""Long seeded signals through every smoothing kind, bit for bit against the model
(design/smoothing.py): ties (a three-value alphabet: equal samples decide where a sorted
window inserts and removes), full-scale random samples, and held runs with steps.

The Hypothesis signals of test_smoothing.py are at most 200 samples of mostly distinct
values; a wrong index in the sorted window's update (found by `compassgen mutants`, e.g.
the oldest sample searched one place short) shows only after many replacements, and a
wrong tie rule only with equal samples."""
from __future__ import annotations

import numpy as np
import pytest

from compassgen.design.smoothing import smoothing_oracle

KINDS = ("limit", "median", "mean", "median_average", "median_average_block", "moving_average")


def signals(seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    steps = np.repeat(rng.integers(-32768, 32768, 300), rng.integers(1, 25, 300))
    return {"ties": rng.integers(-1, 2, 6000), "full_scale": rng.integers(-32768, 32768, 6000),
            "held_steps": steps, "few_levels": rng.choice([-32768, -1, 0, 1, 32767], 6000)}


@pytest.mark.parametrize("kind", [pytest.param(k, marks=pytest.mark.kernel(k)) for k in KINDS])
def test_long_runs_equal_the_model(designs, library, kind):
    for name, x in signals(19).items():
        x = x.astype(np.int16)
        library[kind].reset()
        assert np.array_equal(library[kind].process(x), smoothing_oracle(designs.kernels[kind], x)), name
