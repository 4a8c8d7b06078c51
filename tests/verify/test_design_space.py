"""The design space of the low-pass filters (issue 14): the CI subset of the grid in
compassgen/verify/filter_grid.py, each spec designed, generated, compiled and measured
from the C. Every spec must design within 20 s of CPU, hold DC exactly (+-0 LSB) for the
constants from +-1 to full scale after its settling time, give exactly 0 after zero input,
meet its response spec (the quantised design on the reported grid, and tones measured
from the C within the error bound of the float design), and stay within its proven
bound. The full grid (every int16 constant, more specs): python -m compassgen.verify.filter_grid."""
from __future__ import annotations

import pytest

from compassgen.verify import filter_grid as grid

CI_SPECS = [g for g in grid.GRID if g.ci]


def test_the_grid_spans_the_issue_s_design_space():
    assert len(CI_SPECS) >= 30
    iir = [g for g in CI_SPECS if g.kind == "iir"]
    fir = [g for g in CI_SPECS if g.kind == "fir"]
    assert {g.size for g in iir} >= {"auto", 1, 2, 3, 4, 5, 6, 7, 8}
    assert "auto" in {g.size for g in fir} and any(isinstance(g.size, int) for g in fir)
    fractions = [g.passband / g.fs for g in CI_SPECS]
    assert min(fractions) <= 0.005 + 1e-12 and max(fractions) >= 0.4 - 1e-12
    assert min(g.fs for g in CI_SPECS) <= 25 and max(g.fs for g in CI_SPECS) >= 1000
    ratios = [g.stopband / g.passband for g in CI_SPECS]
    assert min(r for r in ratios if r >= 1.5) <= 1.5 + 1e-9 and max(ratios) >= 5.0 - 1e-9
    assert {20.0, 60.0} <= {g.attenuation for g in CI_SPECS}
    assert all(g.stopband < g.fs / 2 for g in grid.GRID)


@pytest.mark.parametrize("spec", CI_SPECS, ids=[g.name for g in CI_SPECS])
def test_grid_spec(spec, tmp_path_factory):
    result = grid.run_spec(spec, build_root=tmp_path_factory.mktemp("grid"))
    assert result["dc"]["constants"] == grid.CI_CONSTANTS
    assert result["measured"]["tones"] >= grid.PASS_TONES + 1
    grid.record(result)  # the report's design-space section reads the recorded rows
    assert grid.verdicts(result) == [], grid.table([result])[-1]
