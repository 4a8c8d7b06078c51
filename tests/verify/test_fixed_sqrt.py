"""The rounded integer square root of the fixed-point header (<prefix>_sqrt_round32,
used by the tilt and heading code) against round(sqrt(v)) for every one of the 2^32
inputs, through tools/sweep/sqrt_sweep.c (compassgen sweep sqrt; ~15 s on 2 threads),
and the harness shown to catch a wrong root."""
from __future__ import annotations

import shutil

from tests.helpers import ctools
from compassgen.verify.sqrt import build_sqrt_harness, run_sqrt, sqrt_exhaustive_ranges, sqrt_slice_ranges


def test_sqrt_round32_is_exact_for_every_input():
    ctools.require_tool("gcc")
    ctools.require_generated()
    result = run_sqrt(sqrt_exhaustive_ranges())
    assert result["values"] == 1 << 32
    assert result["mismatches"] == 0, result


def test_the_sweep_catches_a_wrong_root(tmp_path):
    """The same header with its rounding test moved by one (rounding up at v = x^2 + x,
    where sqrt(v) < x + 1/2) must give mismatches in the quick slice."""
    ctools.require_tool("gcc")
    ctools.require_generated()
    library = tmp_path / "libcompass"
    shutil.copytree(ctools.REPO / "libcompass", library)
    header = library / "include" / "lc_fixed.h"
    text = header.read_text()
    rounding = "if ((v - (x * x)) > x) {"
    assert text.count(rounding) == 1
    header.write_text(text.replace(rounding, "if ((v - (x * x)) >= x) {"))
    lib = build_sqrt_harness(library, build_dir=tmp_path / "build")
    result = run_sqrt(sqrt_slice_ranges(), lib=lib)
    assert result["mismatches"] > 0 and result["first_mismatch"] is not None
