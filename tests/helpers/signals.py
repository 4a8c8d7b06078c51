"""int16 test inputs shared by the filter tests: named edge signals and Hypothesis
strategies that draw the extremes often."""
from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

INT16_MIN, INT16_MAX = -32768, 32767
# Random samples with the extremes drawn often: Hypothesis' integer strategy favours
# boundary values, and the explicit choice makes runs of -32768/32767 likely.
SAMPLES = st.one_of(st.integers(INT16_MIN, INT16_MAX), st.sampled_from([INT16_MIN, INT16_MAX, 0, -1, 1]))


def int16_arrays(max_len: int, min_len: int = 1):
    """int16 signals of min_len..max_len samples drawn from SAMPLES."""
    return arrays(np.int16, st.integers(min_len, max_len), elements=SAMPLES)


def int16_signals() -> dict[str, np.ndarray]:
    """Named deterministic edge-case inputs every filter test runs."""
    n = 600
    t = np.arange(n)
    chirp = 32000.0 * np.sin(np.pi * 0.5 * t * t / n)  # 0 .. fs/2 over n samples
    square = np.where((t // 7) % 2 == 0, INT16_MAX, INT16_MIN)
    return {
        "zeros": np.zeros(n, dtype=np.int16),
        "impulse_max": np.r_[INT16_MAX, np.zeros(n - 1)].astype(np.int16),
        "impulse_min": np.r_[INT16_MIN, np.zeros(n - 1)].astype(np.int16),
        "step_max": np.full(n, INT16_MAX, dtype=np.int16),
        "step_min": np.full(n, INT16_MIN, dtype=np.int16),
        "chirp": np.round(chirp).astype(np.int16),
        "square_full_scale": square.astype(np.int16),
        "alternating_full_scale": np.where(t % 2 == 0, INT16_MAX, INT16_MIN).astype(np.int16),
    }
