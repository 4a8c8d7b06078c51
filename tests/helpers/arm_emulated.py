"""One C file cross-built for a Cortex-M core with the benchmarks' flags plus the strict
warning set (-Werror), linked bare metal and loaded in the benchmarks' Unicorn emulator
(benchmarks/emulator.py): what the FIR and IIR M4-path tests run their kernels in."""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from benchmarks import build, emulator
from tests.helpers import ctools


def emulated(source: Path, include: Path, core: str, opt: str, out: Path, stem: str):
    """`source` built for `core` at `opt` into `out`/<stem>-<config>.elf, as an emulator.Machine."""
    cfg = build.Config(core, opt)
    obj, elf = out / f"{stem}-{cfg.name}.o", out / f"{stem}-{cfg.name}.elf"
    compile_cmd = [build.CC, *cfg.flags, *ctools.WARN_FLAGS, f"-I{include}", "-c", str(source), "-o", str(obj)]
    proc = subprocess.run(compile_cmd, capture_output=True, text=True)
    assert proc.returncode == 0, " ".join(compile_cmd) + "\n" + proc.stderr
    link_cmd = [build.CC, *cfg.flags, "-nostdlib", "-T", str(build.HARNESS / "bench.ld"),
                "-Wl,-e,0", str(obj), *build.LIBS, "-o", str(elf)]
    proc = subprocess.run(link_cmd, capture_output=True, text=True)
    assert proc.returncode == 0, " ".join(link_cmd) + "\n" + proc.stderr
    return emulator.Machine(elf, core)


def instructions_in(machine, functions) -> set[str]:
    """The mnemonics of every instruction inside the named functions of the image."""
    found = set()
    for fn in functions:
        if fn in machine.symbols:
            addr, size, _ = machine.symbols[fn]
            found |= {i.name for a, i in machine.insns.items() if addr <= a < addr + size}
    return found


MIXED_SIZES = (1, 64, 2, 3, 1, 63, 2, 2, 3, 64, 1, 1, 63)


def mixed_calls(machine, process: str, kernel, x, step_every: int) -> np.ndarray:
    """x through `process` in place (in == out), in the block sizes of MIXED_SIZES, every
    step_every-th block through kernel.step() instead (kernel: .state, .inp, .step(v))."""
    got, i, k = [], 0, 0
    while i < len(x):
        n = min(MIXED_SIZES[k % len(MIXED_SIZES)], len(x) - i)
        if k % step_every == step_every - 1:
            got += [kernel.step(v) for v in x[i:i + n]]
        else:
            machine.write_i16(kernel.inp, x[i:i + n])
            machine.call(process, kernel.state, kernel.inp, kernel.inp, n, count=False)
            got += list(machine.read_i16(kernel.inp, n))
        i, k = i + n, k + 1
    return np.asarray(got, dtype=np.int16)
