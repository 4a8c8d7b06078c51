"""Both square roots the generator can put in the fixed-point header (design/target.py:
Newton's for cores with a hardware divide, bit-by-bit without) against round(sqrt(v)) on
the sweep's quick slice, and the slice shown to catch a wrong bit-by-bit root. The
committed library's root (Newton) is swept over all 2^32 inputs by test_fixed_sqrt.py;
the bit-by-bit root's exhaustive run is `compassgen sweep sqrt --library <a library
generated for a core without divide>` (docs/portability.md gives its result)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from compassgen.codegen.common_c import emit_fixed_header
from compassgen.design.target import SQRT_METHODS
from compassgen.verify.sqrt import build_sqrt_harness, run_sqrt, sqrt_slice_ranges

from tests.helpers import ctools


def header_library(root: Path, method: str, edit=None) -> Path:
    """A library folder holding only the fixed-point header with `method`'s root (all the
    sqrt harness needs), optionally edited."""
    (root / "include").mkdir(parents=True)
    header = emit_fixed_header("lc", "test", "0.0.0", "0" * 64, sqrt=method)
    (root / "include" / "lc_fixed.h").write_text(edit(header) if edit else header)
    (root / "manifest.json").write_text(json.dumps({"prefix": "lc", "sources": []}))
    return root


@pytest.mark.parametrize("method", sorted(SQRT_METHODS))
def test_each_square_root_is_exact_on_the_slice(method, tmp_path):
    ctools.require_tool("gcc")
    lib = build_sqrt_harness(header_library(tmp_path / "lib", method), build_dir=tmp_path / "build")
    result = run_sqrt(sqrt_slice_ranges(), lib=lib)
    assert result["values"] > 5_000_000
    assert result["mismatches"] == 0, result


def test_the_slice_catches_a_wrong_bitwise_root(tmp_path):
    """Rounding up at rest == root (v = x^2 + x, where sqrt(v) < x + 1/2) must mismatch."""
    ctools.require_tool("gcc")
    rounding = "if (rest > root) {"

    def wrong(text: str) -> str:
        assert text.count(rounding) == 1
        return text.replace(rounding, "if (rest >= root) {")

    lib = build_sqrt_harness(header_library(tmp_path / "lib", "bitwise", wrong), build_dir=tmp_path / "build")
    result = run_sqrt(sqrt_slice_ranges(), lib=lib)
    assert result["mismatches"] > 0 and result["first_mismatch"] is not None
