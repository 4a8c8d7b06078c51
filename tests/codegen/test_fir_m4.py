"""The FIR's two C paths on the cores they are for, bit for bit against fir_oracle.

lc_fir.c is cross-compiled with arm-none-eabi-gcc for the Cortex-M4 (-mcpu=cortex-m4:
__ARM_FEATURE_DSP == 1, the SMLAD path) and the Cortex-M3 (no DSP extension: the portable
path), with the strict warning set and -Werror, and run in the benchmarks' Unicorn
emulator (benchmarks/emulator.py, the same loader and AAPCS harness the cycle figures
come from). Every output of every call is compared with the design's integer oracle
(design/fir.py fir_oracle) from the zero state:

* inputs: seeded random int16, runs of 32767 and -32768, full-scale alternation, and the
  input that drives |acc| to the proven bound (both signs);
* calls: process() in blocks of 1, 2, 3, 63 and 64 samples (each size alone, so every
  window parity and the delay line's wrap meet every block boundary) and a mix of
  process() blocks and step() calls;
* libraries: the committed libcompass/ (20 taps, -O2 and -Os), the 7- and 31-tap designs
  of tests/codegen/test_variants.py, and synthetic tap sets the designer would not produce:
  N = 2, 3, 4, 5, not symmetric, zero taps (words with no non-zero coefficient) and
  extreme coefficients (sum |h| close to the accumulator bound).

Missing tools (arm-none-eabi-gcc + newlib, unicorn/capstone/pyelftools) skip locally and
fail under CI=true (ctools.missing).
"""
from __future__ import annotations

import dataclasses
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import ctools
from tests.helpers.arm_emulated import emulated, instructions_in, mixed_calls

from benchmarks import build, emulator
from compassgen.codegen.common_c import emit_fixed_header
from compassgen.codegen.fir_c import emit_fir
from compassgen.design.fir import design_fir, fir_oracle
from compassgen.design.spec import parse_spec
from compassgen.verify.fir_edges import boundary_outputs, rounding_boundary_input

BLOCKS = (1, 2, 3, 63, 64)
DSP_OPS = {"smlad", "smladx", "smlabb", "smlabt", "smlatb", "smlatt"}

# The FIR sections of tests/codegen/test_variants.py's specs (7 taps: odd, with a centre tap;
# 31 taps: long, a given beta).
VARIANT_FIRS = {
    "taps7": (100.0, {"taps": 7, "passband_edge_hz": 10.0, "stopband_edge_hz": 30.0,
                      "max_passband_ripple_db": 3.0}),
    "taps31": (1000.0, {"taps": 31, "passband_edge_hz": 100.0, "stopband_edge_hz": 200.0,
                        "beta": 6.0}),
}

# Tap sets no Kaiser design gives, for the emitter's corner cases.
SYNTHETIC = {
    "n2": (20000, 12000),
    "n3": (5000, 22000, 5000),
    "n4_asym": (-3000, 12000, 16000, 7000),
    "n5_zero_edges": (0, 16384, 0, 16384, 0),
    "n6_asym_zero": (1200, 0, 30000, -9000, 0, 700),
    # sum |h| = 65534: |acc| + 2^14 reaches 2^31 - 49152, the edge of the proof.
    "n4_extreme": (32767, -16383, 0, -16384),
    "n5_extreme": (-16000, 16767, 0, 16767, -16000),
}


def _require_tools() -> None:
    ctools.require_bench_tools(build, emulator, "FIR Cortex-M tests")


# --------------------------------------------------------------------------- libraries
@dataclasses.dataclass(frozen=True)
class FirLib:
    name: str
    root: Path            # holds include/ and src/
    prefix: str
    design: object        # the FirDesign the C was generated from (taps_int, output_shift)

    @property
    def source(self) -> Path:
        return self.root / "src" / f"{self.prefix}_fir.c"


def _write_fir_lib(root: Path, design, prefix: str) -> None:
    kernel = emit_fir(design, prefix, "test_fir_m4")
    files = dict(kernel.files)
    files[f"include/{prefix}_fixed.h"] = emit_fixed_header(prefix, "test_fir_m4", "0.0.0", "0" * 64)
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


@pytest.fixture(scope="session")
def fir_libs(designs, library_dir, tmp_path_factory) -> dict[str, FirLib]:
    ctools.require_generated()
    libs = {"thesis": FirLib("thesis", Path(library_dir), designs.prefix, designs.fir)}
    for i, (name, (fs, fir)) in enumerate(sorted(VARIANT_FIRS.items())):
        prefix = f"v{chr(ord('a') + i)}"
        spec = parse_spec({"library": {"prefix": prefix}, "sampling": {"rate_hz": fs}, "fir": fir},
                          source=name)
        design = design_fir(spec.fir, fs)
        root = tmp_path_factory.mktemp(name)
        _write_fir_lib(root, design, prefix)
        libs[name] = FirLib(name, root, prefix, design)
    for i, (name, taps) in enumerate(sorted(SYNTHETIC.items())):
        assert sum(abs(t) for t in taps) * 32768 + 16384 < 2**31, name   # the accumulator proof
        design = dataclasses.replace(designs.fir, taps_int=tuple(taps), symmetric=taps == taps[::-1])
        prefix = f"s{chr(ord('a') + i)}"
        root = tmp_path_factory.mktemp(name)
        _write_fir_lib(root, design, prefix)
        libs[name] = FirLib(name, root, prefix, design)
    return libs


# --------------------------------------------------------------------------- building
_ELF_CACHE: dict = {}


def _machine(lib: FirLib, core: str, opt: str, out: Path):
    """lc_fir.c of `lib` built for `core` with the benchmark's flags plus the strict
    warning set (-Werror), linked bare metal, loaded in the emulator."""
    key = (lib.name, core, opt, lib.source.read_text())     # by content: a mutation run's forks share this
    if key not in _ELF_CACHE:
        _ELF_CACHE[key] = emulated(lib.source, lib.root / "include", core, opt, out, lib.name)
    return _ELF_CACHE[key]


@pytest.fixture(scope="module")
def elf_dir(tmp_path_factory):
    _require_tools()
    return tmp_path_factory.mktemp("fir_m4_elf")


# --------------------------------------------------------------------------- inputs
def fir_input(design, seed: int = 5) -> np.ndarray:
    """Random full-scale samples, saturating runs, alternation, the inputs whose last
    N samples give the largest |acc| the proof allows (both signs), each twice in a row,
    and samples whose accumulators sit on the output rounding's boundary and one below it
    (verify/fir_edges.py: where LC_FIR_ACC0 one off changes an output)."""
    rng = np.random.default_rng(seed)
    taps = np.asarray(design.taps_int)
    worst = np.where(taps > 0, -32768, 32767)[::-1]          # time order: x[n-k] = window[k]
    alternating = np.where(np.arange(64) % 2 == 0, 32767, -32768)
    parts = [rng.integers(-32768, 32768, 300), np.full(70, 32767), np.full(70, -32768),
             alternating, np.tile(worst, 2), rng.integers(-32768, 32768, 97), np.tile(-worst - 1, 2),
             rng.choice([-32768, -32767, -1, 0, 1, 32766, 32767], 120), rng.integers(-32768, 32768, 131)]
    head = np.concatenate(parts).astype(np.int16)
    # the boundary samples are solved for the history before them: the parts above
    boundary = rounding_boundary_input(design.taps_int, design.output_shift, seed=seed, history=head)
    return np.concatenate([head, boundary]).astype(np.int16)


def test_inputs_reach_the_rounding_boundary(fir_libs):
    """fir_input puts 24 accumulators on the output rounding's boundary or one below it for
    every tap set with an odd coefficient (checked on the oracle's accumulator)."""
    for lib in fir_libs.values():
        x = fir_input(lib.design)
        odd = any(t % 2 != 0 for t in lib.design.taps_int)
        assert len(boundary_outputs(lib.design.taps_int, lib.design.output_shift, x)) >= (24 if odd else 0), lib.name


class Fir:
    """init/step/process of one build, called through the emulator."""

    def __init__(self, machine, prefix: str, n_in: int):
        self.m, self.p = machine, prefix
        self.m.reset_heap()
        self.state = self.m.alloc(4 * n_in + 64)     # generous: struct size is 4N + 4
        self.inp = self.m.alloc(2 * n_in)
        self.out = self.m.alloc(2 * n_in)
        self.m.call(f"{prefix}_fir_init", self.state, count=False)

    def process(self, x: np.ndarray) -> np.ndarray:
        self.m.write_i16(self.inp, x)
        self.m.write_i16(self.out, np.full(len(x), 0x5A5A, dtype=np.int16))   # canary
        self.m.call(f"{self.p}_fir_process", self.state, self.inp, self.out, len(x), count=False)
        return self.m.read_i16(self.out, len(x))

    def step(self, v: int) -> int:
        r = self.m.call(f"{self.p}_fir_step", self.state, int(v), count=False)
        return int(np.int16(np.uint16(r.ret & 0xFFFF)))


def _dsp_in_fir(machine, prefix: str) -> bool:
    names = [f"{prefix}_fir_process", f"{prefix}_fir_step"] + \
        [s for s in machine.symbols if s.startswith("fir_")]
    return bool(instructions_in(machine, names) & DSP_OPS)


CASES = [("thesis", "cortex-m4", "-O2"), ("thesis", "cortex-m4", "-Os"), ("thesis", "cortex-m3", "-O2"),
         ("thesis", "cortex-m3", "-Os")]
CASES += [(name, core, "-O2") for name in (*VARIANT_FIRS, *SYNTHETIC) for core in ("cortex-m4", "cortex-m3")]
IDS = [f"{n}-{c[7:]}{o}" for n, c, o in CASES]
# The thesis cases run the library under test: they join the fir subset of `compassgen mutants`
# (the only tests of the M4-only DSP path of lc_fir.c).
PARAMS = [pytest.param(*case, id=i, marks=[pytest.mark.kernel("fir")] if case[0] == "thesis" else [])
          for case, i in zip(CASES, IDS)]


@pytest.mark.parametrize("name,core,opt", PARAMS)
def test_fir_bit_exact_in_blocks(fir_libs, elf_dir, name, core, opt):
    lib = fir_libs[name]
    m = _machine(lib, core, opt, elf_dir)
    # The path the test is about is the one compiled: SMLAD & co. on the M4 only.
    assert _dsp_in_fir(m, lib.prefix) == (core == "cortex-m4"), "wrong FIR path compiled"
    x = fir_input(lib.design)
    expected = fir_oracle(lib.design, x)
    for block in BLOCKS:
        fir = Fir(m, lib.prefix, len(x))
        got = np.concatenate([fir.process(x[i:i + block]) for i in range(0, len(x), block)])
        bad = np.flatnonzero(got != expected)
        assert bad.size == 0, (f"block {block}: {bad.size} outputs differ, first at sample {bad[0]}: "
                               f"got {got[bad[0]]}, oracle {expected[bad[0]]}")


@pytest.mark.parametrize("name,core,opt", PARAMS)
def test_fir_bit_exact_mixed_calls(fir_libs, elf_dir, name, core, opt):
    """step() and process() of every block size interleaved on one state, in place
    (in == out is allowed)."""
    lib = fir_libs[name]
    m = _machine(lib, core, opt, elf_dir)
    x = fir_input(lib.design, seed=17)
    expected = fir_oracle(lib.design, x)
    got = mixed_calls(m, f"{lib.prefix}_fir_process", Fir(m, lib.prefix, len(x)), x, step_every=4)
    bad = np.flatnonzero(got != expected)
    assert bad.size == 0, f"{bad.size} outputs differ, first at sample {bad[0]}"


def _unaligned_word_reads(machine, run) -> list[int]:
    """The addresses of the reads of 4 bytes or more that run() makes at an address not a
    multiple of 4: the loads an Armv7-M core faults on when it traps unaligned accesses
    (CCR.UNALIGN_TRP), and pays extra cycles for when it does not. The machine must not
    have run code yet: Unicorn does not apply a memory hook to code it has translated."""
    import unicorn

    found = []

    def hook(uc, access, address, size, value, user_data):
        if size >= 4 and address % 4 != 0:
            found.append(address)

    handle = machine.uc.hook_add(unicorn.UC_HOOK_MEM_READ, hook)
    try:
        run()
    finally:
        machine.uc.hook_del(handle)
    return found


@pytest.mark.kernel("fir")
@pytest.mark.parametrize("opt", ["-O2", "-Os"])
def test_dsp_path_reads_only_aligned_words(fir_libs, elf_dir, opt):
    """The M4 path reads the delay line as aligned 32-bit words only (what the choice
    between fir_acc_even and fir_acc_odd by the window start's parity, and the pairs'
    starts, are for): process() in every block size and step(), every window start."""
    lib = fir_libs["thesis"]
    m = emulated(lib.source, lib.root / "include", "cortex-m4", opt, elf_dir, f"{lib.name}-aligned")
    x = fir_input(lib.design)[:160]

    def run():
        for block in BLOCKS:
            fir = Fir(m, lib.prefix, len(x))
            for i in range(0, len(x), block):
                fir.process(x[i:i + block])
        fir = Fir(m, lib.prefix, len(x))
        for v in x[:3 * len(lib.design.taps_int)]:
            fir.step(int(v))

    assert _unaligned_word_reads(m, run) == []


@pytest.mark.kernel("fir")
@pytest.mark.parametrize("core", ["cortex-m4", "cortex-m3"])
def test_process_of_no_samples_changes_nothing(fir_libs, elf_dir, core):
    """process() with count 0, at every window start: the state and the output array keep
    their bytes, and the next outputs are the oracle's."""
    lib = fir_libs["thesis"]
    m = _machine(lib, core, "-O2", elf_dir)
    x = fir_input(lib.design)[:3 * len(lib.design.taps_int)]
    fir = Fir(m, lib.prefix, len(x))
    size = 4 * len(lib.design.taps_int) + 4
    got = []
    for v in x:
        before = bytes(m.uc.mem_read(fir.state, size)), bytes(m.uc.mem_read(fir.out, 8))
        m.call(f"{lib.prefix}_fir_process", fir.state, fir.inp, fir.out, 0, count=False)
        assert (bytes(m.uc.mem_read(fir.state, size)), bytes(m.uc.mem_read(fir.out, 8))) == before
        got.append(fir.step(int(v)))
    assert np.array_equal(got, fir_oracle(lib.design, x))


def test_state_size_is_the_manifests(fir_libs, elf_dir):
    """One ABI: sizeof(state) as the manifest says, whatever the core."""
    import json
    manifest = json.loads((ctools.LIBCOMPASS / "manifest.json").read_text())
    n = manifest["kernels"]["fir"]["design"]["taps"]
    assert manifest["kernels"]["fir"]["state_bytes"] == 4 * n + 4


@pytest.mark.parametrize("name", sorted(SYNTHETIC))
def test_synthetic_taps_are_misra_clean(fir_libs, name, tmp_path):
    """The corner-case tap sets go through the same cppcheck + MISRA run as libcompass/
    (the DSP configuration included: cppcheck evaluates both #if branches)."""
    lib = fir_libs[name]
    cppcheck = ctools.require_tool("cppcheck")
    addon = ctools.write_misra_addon(tmp_path / "misra")
    stub = ctools.write_header_stub(tmp_path / "stub", sorted((lib.root / "include").glob("*.h")))
    run = ctools.run_cppcheck(cppcheck, addon, lib.root / "include", [lib.root / "src", stub], cwd=tmp_path)
    assert not run.findings and not run.other and run.returncode == 0, run.report()


@pytest.mark.parametrize("name", sorted(SYNTHETIC))
@pytest.mark.parametrize("compiler", ctools.COMPILERS, ids=[c.id for c in ctools.COMPILERS])
def test_synthetic_taps_compile_strict(fir_libs, name, compiler):
    lib = fir_libs[name]
    cc = ctools.require_tool(compiler.tool, compiler.candidates)
    if compiler.tool == "arm-none-eabi-gcc":
        ctools.require_arm_newlib(cc)
    argv = [cc, *compiler.flags, *ctools.WARN_FLAGS, f"-I{lib.root / 'include'}", "-c", str(lib.source),
            "-o", "/dev/null"]
    proc = subprocess.run(argv, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
