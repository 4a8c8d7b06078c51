"""The thesis's filter comparison (Fig 4-8), measured on the generated C."""
from __future__ import annotations

import numpy as np

from compassgen.report import filter_compare as fc


def test_comparison_reproduces_the_filters_roles(library, designs, tmp_path):
    fs = designs.spec.sample_rate_hz
    x, clean, spikes = fc.synthetic_channel(fs)
    rows = fc.compare(library, fs, x, clean, spikes)
    assert set(rows) >= {"fir", "iir", "limit", "median", "mean", "median_average", "moving_average"}
    # Order statistics remove spikes that linear filters smear out.
    for robust in ("median", "median_average"):
        for linear in ("fir", "iir", "moving_average"):
            assert rows[robust]["spike_residual_fraction"] < rows[linear]["spike_residual_fraction"]
    # The linear-phase FIR delays by its group delay, (N - 1) / 2 = 9.5 samples.
    assert abs(rows["fir"]["delay_samples"] - designs.fir.group_delay_samples) <= 1
    # Averaging N samples of white noise cuts its rms by about sqrt(N) (less the signal error).
    assert rows["moving_average"]["noise_reduction_db"] > 0.5 * 10 * np.log10(8)
    png = fc.plot(library, fs, x, clean, tmp_path / "cmp.png", "comparison")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "median_average" in fc.markdown(rows)
