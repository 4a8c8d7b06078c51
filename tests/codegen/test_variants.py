"""The generator, not just one output: other valid specs generate C that is still
warning-free, MISRA-clean and bit-exact with the Python oracles."""
from __future__ import annotations

import subprocess

import numpy as np
import pytest

from compassgen.bindings.api import Filter
from compassgen.codegen.generate import write_library
from compassgen.design.spec import parse_spec, spec_to_dict
from compassgen.kernels import REGISTRY, VARIANTS as KERNEL_VARIANTS
from compassgen.pipeline import design_library, emit_library, load_library
from tests.helpers import ctools

VARIANTS = {
    # odd taps (a centre tap), low orders, windows that pad the struct, the thesis limit form
    "odd_small": {
        "library": {"prefix": "va"},
        "sampling": {"rate_hz": 100.0},
        "fir": {"taps": 7, "passband_edge_hz": 10.0, "stopband_edge_hz": 30.0, "max_passband_ripple_db": 3.0},
        "iir": {"order": 2, "passband_edge_hz": 10.0, "stopband_edge_hz": 40.0, "min_stopband_attenuation_db": 10.0},
        "smoothing": {"limit": {"threshold": 100}, "median": {"window": 4}, "mean": {"window": 1},
                      "median_average": {"window": 3}, "moving_average": {"window": 5}},
    },
    # long FIR with a given beta, a high-order IIR with a narrow passband
    "long_high_order": {
        "library": {"prefix": "vb"},
        "sampling": {"rate_hz": 1000.0},
        "fir": {"taps": 31, "passband_edge_hz": 100.0, "stopband_edge_hz": 200.0, "beta": 6.0},
        "iir": {"order": "auto", "passband_edge_hz": 100.0, "stopband_edge_hz": 200.0,
                "min_stopband_attenuation_db": 50.0},  # auto: order 8
    },
    # the q15 IIR structure (its Arm DSP path and SSAT helpers included): the thesis filters'
    # variant library of the proofs and benchmarks, under another prefix
    "iir_q15": {**KERNEL_VARIANTS["filters_iir_q15"], "library": {"prefix": "vc"}},
}


@pytest.fixture(scope="module", params=sorted(VARIANTS))
def variant(request, tmp_path_factory):
    spec = parse_spec(VARIANTS[request.param], source=request.param)
    designs = design_library(spec)
    out = tmp_path_factory.mktemp(request.param)
    write_library(emit_library(designs, spec_to_dict(spec), f"{request.param}.toml"), out)
    return designs, out


@pytest.mark.parametrize("compiler", ctools.COMPILERS, ids=[c.id for c in ctools.COMPILERS])
def test_variant_compiles_strict(variant, compiler):
    _, out = variant
    cc = ctools.require_tool(compiler.tool, compiler.candidates)
    if compiler.tool == "arm-none-eabi-gcc":
        ctools.require_arm_newlib(cc)
    for source in sorted((out / "src").glob("*.c")):
        argv = [cc, *compiler.flags, *ctools.WARN_FLAGS, f"-I{out / 'include'}", "-c", str(source), "-o", "/dev/null"]
        proc = subprocess.run(argv, capture_output=True, text=True, check=False)
        assert proc.returncode == 0, f"{source.name}:\n{proc.stderr}"


def test_variant_is_misra_clean(variant, tmp_path):
    _, out = variant
    cppcheck = ctools.require_tool("cppcheck")
    addon = ctools.write_misra_addon(tmp_path / "misra")
    stub = ctools.write_header_stub(tmp_path / "stub", sorted((out / "include").glob("*.h")))
    run = ctools.run_cppcheck(cppcheck, addon, out / "include", [out / "src", stub], cwd=tmp_path)
    assert not run.findings and not run.other and run.returncode == 0, run.report()


def test_variant_matches_oracles(variant):
    designs, out = variant
    library = load_library(out)
    rng = np.random.default_rng(11)
    x = np.r_[rng.integers(-32768, 32768, 800), np.full(50, 32767), np.full(50, -32768)].astype(np.int16)
    filters = [f for f in REGISTRY if f.binding is Filter and designs.get(f.name) is not None]
    assert {"fir", "iir"} <= {f.name for f in filters}
    for family in filters:
        library[family.name].reset()
        assert np.array_equal(library[family.name].process(x), family.oracle(designs[family.name], x)), family.name
