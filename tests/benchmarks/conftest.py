"""The `snippet` fixture of the timing-model tests: assemble a Thumb body as function f,
run it in the benchmark's emulator (benchmarks/emulator.py) and price the call."""
from __future__ import annotations

import subprocess

import pytest

from tests.helpers import ctools

from benchmarks import build, emulator


def require_tools() -> None:
    ctools.require_bench_tools(build, emulator, "benchmark tools missing")


def assemble(out, name: str, body: str, cpu: str):
    """An image whose function f is `body`, assembled for -mcpu=`cpu`."""
    src = out / f"{name}.s"
    src.write_text(".syntax unified\n.thumb\n.text\n.align 2\n.global f\n.type f, %function\n"
                   ".thumb_func\nf:\n" + body + "\n.size f, .-f\n")
    elf = out / f"{name}.elf"
    subprocess.run([build.CC, f"-mcpu={cpu}", "-mthumb", "-nostdlib", "-T", str(build.HARNESS / "bench.ld"),
                    "-Wl,-e,f", str(src), "-o", str(elf)], check=True, capture_output=True, text=True)
    return elf


@pytest.fixture(scope="module")
def snippet(tmp_path_factory):
    """run(body, core, *args): f(*args) on `core` (assembled for it), its CallResult."""
    require_tools()
    out = tmp_path_factory.mktemp("snippets")
    machines = {}

    def run(body: str, core: str, *args: int):
        key = (body, core)
        if key not in machines:
            machines[key] = emulator.Machine(assemble(out, f"s{len(machines)}", body, core), core)
        return machines[key].call("f", *args)

    return run
