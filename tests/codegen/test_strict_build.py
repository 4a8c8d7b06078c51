"""Every kernel's C of the library under test builds with the strict warning set and -Werror,
on the host (gcc -O2) and for the Cortex-M3 (arm-none-eabi-gcc -O2).

tests/test_c_quality.py proves this for the committed sources (every compiler, both
optimisation levels); this module compiles the library the tests run against
($COMPASSGEN_TEST_LIBRARY: a mutation run's mutant), one case per kernel, marked with it,
so that each kernel's mutation subset holds it. Some wrong lines are seen only here: a loop
run once more over a local array is undefined behaviour that gcc reports at -O2 ("iteration
N invokes undefined behavior") while the compiled code happens to give the same outputs."""
from __future__ import annotations

import json

import pytest

from compassgen.verify.mutant_library import emitted_files
from tests.helpers import ctools

MANIFEST = json.loads((ctools.LIBCOMPASS / "manifest.json").read_text()) if ctools.sources() else {"kernels": {}}
BUILDS = [c for c in ctools.COMPILERS if c.id in ("gcc-O2", "arm-O2")]


@pytest.fixture(scope="module")
def kernel_sources(designs):
    """{kernel: the .c files its emitter writes} (one kernel may write several)."""
    return {k: [rel for rel in rels if rel.startswith("src/")] for k, rels in emitted_files(designs).items()}


@pytest.mark.parametrize("compiler", BUILDS, ids=[c.id for c in BUILDS])
@pytest.mark.parametrize("kernel", [pytest.param(k, marks=pytest.mark.kernel(k)) for k in MANIFEST["kernels"]])
def test_kernel_sources_of_the_library_under_test_build_strict(library_dir, kernel_sources, compiler, kernel):
    cc = ctools.require_tool(compiler.tool, compiler.candidates)
    if compiler.tool == "arm-none-eabi-gcc":
        ctools.require_arm_newlib(cc)
    assert kernel_sources[kernel], kernel
    for rel in kernel_sources[kernel]:
        source = library_dir / rel
        assert source.is_file(), f"{kernel}: no {rel} in {library_dir}"
        proc = ctools.compile_file(cc, compiler, source, include=library_dir / "include")
        assert proc.returncode == 0, " ".join(proc.args) + "\n" + proc.stderr
