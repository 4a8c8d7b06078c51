"""Build the probe for one target, run it under the target's emulator, read its lines.

A build compiles the library's sources with the strict warning set, the generated probe
and the target glue, and links one image; a run is one emulator process. Output lines:
"k NAME HASH" (a kernel's checksum), "s NAME CODE" (a status that must be 0),
"c NAME TOTAL COUNT UNIT" (counter advance for COUNT calls)."""
from __future__ import annotations

import json
import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from compassgen.codegen.render import fill

from .platforms import HARNESS, Target, libgcc
from .probe import csrc, probe_source

ANSI = re.compile(r"\x1b\[[0-9;]*m")
RUN_TIMEOUT_S = 120


@dataclass
class ProbeRun:
    target: str
    checksums: dict[str, str] = field(default_factory=dict)
    statuses: dict[str, int] = field(default_factory=dict)
    costs: dict[str, tuple[int, int, str]] = field(default_factory=dict)
    complete: bool = False
    output: str = ""

    def cost_per_call(self, name: str) -> float:
        total, count, _ = self.costs[name]
        return total / count


def run_argv(argv: list[str], cwd: Path | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=cwd, timeout=timeout, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"failed ({proc.returncode}): {' '.join(argv)}\n{proc.stdout}\n{proc.stderr}")
    return proc


def library_objects(target: Target, library: Path, out: Path, opt: str, extra: tuple[str, ...] = ()) -> list[Path]:
    """Every library source compiled for the target (strict warnings), one object each."""
    manifest = json.loads((library / "manifest.json").read_text())
    out.mkdir(parents=True, exist_ok=True)
    objects = []
    for rel in manifest["sources"]:
        src = library / rel
        obj = out / (Path(rel).stem + ".o")
        run_argv([target.cc, *target.arch, opt, *target.strict(), *extra, f"-I{library / 'include'}", "-c", str(src),
                  "-o", str(obj)])
        objects.append(obj)
    return objects


def build(target: Target, library: Path, out: Path, opt: str = "-O2") -> Path:
    """The probe image for `target` from the library in `library`; returns the ELF."""
    manifest = json.loads((library / "manifest.json").read_text())
    out.mkdir(parents=True, exist_ok=True)
    # every source is compiled; an omitted kernel's object (its header's name) is not linked
    unlinked = {Path(manifest["kernels"][name]["c"]["header"]).stem for name in target.omitted}
    objects = [o for o in library_objects(target, library, out / "lib", opt) if o.stem not in unlinked]
    probe = out / "probe.c"
    probe.write_text(probe_source(manifest, target.omitted))
    glue = [probe, *(csrc() / name for name in target.io)]
    for src in glue:
        obj = out / (src.stem + ".o")
        flags = ["-fno-tree-loop-distribute-patterns"] if src.name == "mem.c" else []
        run_argv([target.cc, *target.arch, opt, *HARNESS, *flags, f"-I{library / 'include'}", f"-I{csrc()}", "-c",
                  str(src), "-o", str(obj)])
        objects.append(obj)
    link = list(target.link)
    if target.board is not None:
        script = out / "probe.ld"
        b = target.board
        script.write_text(fill("probe.ld.in", (csrc() / "probe.ld.in").read_text(), None, {
            "board": b.name, "flash_origin": b.flash_origin, "flash_length": b.flash_length,
            "ram_origin": b.ram_origin, "ram_length": b.ram_length,
            "entry": "_start" if "start_riscv.S" in target.io else "probe_reset"}))
        link = [f"-T{script}", *link]
    elf = out / "probe.elf"
    run_argv([target.cc, *target.arch, opt, *(str(o) for o in objects), *link, *libgcc(target), "-o", str(elf)])
    return elf


def parse(target: str, text: str) -> ProbeRun:
    run = ProbeRun(target, output=text)
    for raw in ANSI.sub("", text).splitlines():
        # simavr prints its UART output line by line with a '.' appended
        line = raw.strip().removesuffix(".") if target.startswith("avr") else raw.strip()
        parts = line.split()
        if len(parts) == 3 and parts[0] == "k":
            run.checksums[parts[1]] = parts[2]
        elif len(parts) == 3 and parts[0] == "s":
            run.statuses[parts[1]] = int(parts[2])
        elif len(parts) == 5 and parts[0] == "c":
            run.costs[parts[1]] = (int(parts[2]), int(parts[3]), parts[4])
        elif line == "probe end":
            run.complete = True
    return run


def run(target: Target, elf: Path) -> ProbeRun:
    """One emulator run of the probe image."""
    argv = [str(elf) if a == "{elf}" else a for a in target.emulator]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=RUN_TIMEOUT_S, check=False,
                          stdin=subprocess.DEVNULL)
    result = parse(target.name, proc.stdout + proc.stderr)  # simavr prints the UART on stderr
    if proc.returncode != 0 or not result.complete:
        raise RuntimeError(f"{target.name}: probe failed (exit {proc.returncode}): {' '.join(argv)}\n"
                           f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return result
