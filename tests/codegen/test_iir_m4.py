"""The q15 IIR structure's two C paths on the cores they are for, bit for bit against
iir_oracle.

lc_iir.c of q15-structure libraries is cross-compiled with arm-none-eabi-gcc for the
Cortex-M4 (__ARM_FEATURE_DSP == 1: the SMLAD block path) and the Cortex-M3 (the portable
path), -O2 and -Os, with the strict warning set and -Werror, and run in the benchmarks'
Unicorn emulator (tests/helpers/arm_emulated.py). Every output of every call is compared
with the design's integer oracle (design/iir.py iir_oracle) from the zero state:

* inputs: seeded random int16, full-scale runs and steps of both signs, full-scale
  alternation (the largest accumulators), small values near 0 (the quantisers' rounding
  edges);
* calls: process() in blocks of 1, 2, 3, 63 and 64 samples, and process() blocks mixed
  with step() calls on one state (the DSP block keeps the state in registers and writes
  it back at its end; step() is the portable code on every core);
* libraries: the benchmarks' and proofs' variant (thesis filters, `iir.structure = "q15"`,
  VARIANTS in compassgen/kernels.py) and two other q15 designs (a low cutoff at order 4
  and an order-3 design: other section counts, orders and quantisers).

Missing tools skip locally and fail under CI=true (ctools.missing).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.helpers import ctools
from tests.helpers.arm_emulated import emulated, instructions_in, mixed_calls

from benchmarks import build, emulator
from compassgen.codegen.iir_dsp import IirDspPlan, numerator
from compassgen.design.iir import iir_oracle
from compassgen.kernels import VARIANTS
from compassgen.pipeline import spec_library

BLOCKS = (1, 2, 3, 63, 64)
DSP_OPS = {"smlad", "smlabb", "smlatb", "pkhbt"}


def _q15_spec(fs: float, iir: dict) -> dict:
    return {"library": {"prefix": "lc"}, "sampling": {"rate_hz": fs},
            "iir": {"structure": "q15", "max_error_lsb": 5000.0, **iir}}   # bit-exactness, not accuracy


SPECS = {
    "variant": VARIANTS["filters_iir_q15"],
    "low_cutoff": _q15_spec(100.0, {"order": 4, "passband_edge_hz": 2.0, "stopband_edge_hz": 10.0}),
    "order3": _q15_spec(200.0, {"order": 3, "passband_edge_hz": 20.0, "stopband_edge_hz": 60.0,
                                      "min_stopband_attenuation_db": 30.0}),
}


@dataclasses.dataclass(frozen=True)
class IirLib:
    name: str
    root: object
    design: object


@pytest.fixture(scope="module")
def iir_libs(tmp_path_factory):
    ctools.require_bench_tools(build, emulator, "IIR Cortex-M tests")
    root = tmp_path_factory.mktemp("iir_m4_libs")
    libs = {}
    for name, data in SPECS.items():
        designs, directory = spec_library(name, data, root)
        assert designs.iir.structure == "q15"
        libs[name] = IirLib(name, directory, designs.iir)
    return libs


_MACHINES: dict = {}


def _machine(lib: IirLib, core: str, opt: str, out):
    key = (lib.name, core, opt)
    if key not in _MACHINES:
        _MACHINES[key] = emulated(lib.root / "src" / "lc_iir.c", lib.root / "include", core, opt, out, lib.name)
    return _MACHINES[key]


@pytest.fixture(scope="module")
def elf_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("iir_m4_elf")


def iir_input(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    alternating = np.where(np.arange(96) % 2 == 0, 32767, -32768)
    parts = [rng.integers(-32768, 32768, 300), np.full(150, 32767), np.full(150, -32768), alternating,
             np.full(120, 0), rng.integers(-3, 4, 200), np.full(100, -1), np.full(100, 1),
             rng.choice([-32768, -32767, -1, 0, 1, 32766, 32767], 160), rng.integers(-32768, 32768, 131)]
    return np.concatenate(parts).astype(np.int16)


class Iir:
    """init/step/process of one build, called through the emulator."""

    def __init__(self, machine, n_in: int):
        self.m = machine
        self.m.reset_heap()
        self.state = self.m.alloc(256)
        self.inp = self.m.alloc(2 * n_in)
        self.out = self.m.alloc(2 * n_in)
        self.m.call("lc_iir_init", self.state, count=False)

    def process(self, x: np.ndarray) -> np.ndarray:
        self.m.write_i16(self.inp, x)
        self.m.write_i16(self.out, np.full(len(x), 0x5A5A, dtype=np.int16))   # canary
        self.m.call("lc_iir_process", self.state, self.inp, self.out, len(x), count=False)
        return self.m.read_i16(self.out, len(x))

    def step(self, v: int) -> int:
        r = self.m.call("lc_iir_step", self.state, int(v), count=False)
        return int(np.int16(np.uint16(r.ret & 0xFFFF)))


CASES = [(name, core, opt) for name in SPECS for core in ("cortex-m4", "cortex-m3") for opt in ("-O2", "-Os")]
IDS = [f"{n}-{c[7:]}{o}" for n, c, o in CASES]


def _first_difference(got, expected) -> str:
    bad = np.flatnonzero(got != expected)
    if bad.size == 0:
        return ""
    return f"{bad.size} outputs differ, first at sample {bad[0]}: got {got[bad[0]]}, oracle {expected[bad[0]]}"


@pytest.mark.parametrize("name,core,opt", CASES, ids=IDS)
def test_iir_bit_exact_in_blocks(iir_libs, elf_dir, name, core, opt):
    lib = iir_libs[name]
    m = _machine(lib, core, opt, elf_dir)
    # The path the test is about is the one compiled: SMLAD & co. in process() on the M4 only.
    assert bool(instructions_in(m, ["lc_iir_process"]) & DSP_OPS) == (core == "cortex-m4")
    x = iir_input(seed=11)
    expected = iir_oracle(lib.design, x)
    for block in BLOCKS:
        iir = Iir(m, len(x))
        got = np.concatenate([iir.process(x[i:i + block]) for i in range(0, len(x), block)])
        assert not _first_difference(got, expected), f"block {block}: {_first_difference(got, expected)}"


@pytest.mark.parametrize("name,core,opt", CASES, ids=IDS)
def test_iir_bit_exact_mixed_calls(iir_libs, elf_dir, name, core, opt):
    """step() and process() of every block size interleaved on one state, in place."""
    lib = iir_libs[name]
    m = _machine(lib, core, opt, elf_dir)
    x = iir_input(seed=23)
    expected = iir_oracle(lib.design, x)
    got = mixed_calls(m, "lc_iir_process", Iir(m, len(x)), x, step_every=3)
    assert not _first_difference(got, expected), _first_difference(got, expected)


def test_every_variant_has_a_dsp_plan_whose_numerators_are_the_designs(iir_libs):
    """The plan expands each numerator form (pattern, differenced, plain) into b_int."""
    for lib in iir_libs.values():
        plan = IirDspPlan.build(lib.design)
        assert plan is not None, lib.name
        for s, (b0, words) in zip(lib.design.sections, plan.sections):
            assert numerator(s) == tuple(s.b_int) and b0 == s.b_int[0]
            assert dict(words).get(lib.design.sections.index(s) + 1, (0, 0))[0] == -s.a_int[0]


def test_a_coefficient_beyond_int16_leaves_the_portable_path_only(iir_libs):
    design = iir_libs["variant"].design
    s = design.sections[1]
    wide = dataclasses.replace(s, pattern=None, differenced=False, b_int=(40000, *s.b_int[1:]))
    assert IirDspPlan.build(dataclasses.replace(design, sections=(design.sections[0], wide,
                                                                   *design.sections[2:]))) is None
