"""Equivalent mutants by object code: a mutant whose object file is byte-identical to the
original's for every build the library ships for cannot behave differently there.

The builds: the host build of the bindings (bindings/build.py's flags, gcc) and the
firmware targets, Cortex-M3 (the portable path) and Cortex-M4 (the __ARM_FEATURE_DSP path
of lc_fir.c), with arm-none-eabi-gcc -O2. A mutant inside a path one target compiles out
is identical there and different on the other, so it is not called equivalent. Each file
is compiled alone (-c) in a folder of its own under the same name, so the object files of
original and mutant differ only where the code does."""
from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from ..bindings.build import COMPILE_ARGS


@dataclass(frozen=True)
class ObjectBuild:
    name: str
    compiler: str
    flags: tuple[str, ...]


# In the order they are tried: most mutants differ on the first already.
BUILDS = (
    ObjectBuild("host-gcc-O2", "gcc", tuple(COMPILE_ARGS)),
    ObjectBuild("cortex-m4-O2", "arm-none-eabi-gcc",
                ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=soft", "-std=c99", "-O2")),
    ObjectBuild("cortex-m3-O2", "arm-none-eabi-gcc", ("-mcpu=cortex-m3", "-mthumb", "-std=c99", "-O2")),
)


class CompileError(RuntimeError):
    """The mutated file does not compile (a stillborn mutant)."""


def missing_compilers(builds=BUILDS) -> list[str]:
    return sorted({b.compiler for b in builds if shutil.which(b.compiler) is None})


def compile_object(build: ObjectBuild, include_dir: Path, source: Path) -> bytes:
    """The object file of `source` (compiled in its own folder, under its own name)."""
    out = source.with_suffix(f".{build.name}.o")
    argv = [build.compiler, *build.flags, f"-I{Path(include_dir).resolve()}", "-c", source.name, "-o", out.name]
    proc = subprocess.run(argv, cwd=source.parent, capture_output=True, text=True)
    if proc.returncode != 0:
        raise CompileError(f"{' '.join(argv)}:\n{proc.stderr.strip()}")
    data = out.read_bytes()
    out.unlink()
    return data


def object_codes(include_dir: Path, source: Path, builds=BUILDS) -> dict[str, bytes]:
    """{build name: object file bytes} of one C file."""
    return {b.name: compile_object(b, include_dir, source) for b in builds}


def first_difference(original: dict[str, bytes], include_dir: Path, source: Path, builds=BUILDS) -> str | None:
    """The first build on which `source` compiles to other object code than `original`
    ({build name: bytes}, object_codes() of the unmutated file), or None: equivalent by
    object code. Raises CompileError for a file that does not compile."""
    for build in builds:
        if compile_object(build, include_dir, source) != original[build.name]:
            return build.name
    return None
