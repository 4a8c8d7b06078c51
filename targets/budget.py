"""The spec's flash and RAM budgets ([target] flash_bytes, ram_bytes) against the library
compiled for its core, when that core's compiler is installed (`compassgen build` and
`compassgen report` run it; docs/portability.md).

What is measured, with the footprint's compiler and flags (footprint.py: -Os, one section
per function and object, -fstack-usage), for every source of the library:

- flash = text + rodata + data of every object: all of the library's functions and
  tables, as if a firmware called every one (a link with --gc-sections keeps less), the
  compiler's helpers (libgcc) and C-library calls not included (they are listed);
- RAM = data + bss (the library's static data) + the worst stack of any library call
  (-fstack-usage frames along the library's deepest call chain, helper frames not
  included: a lower bound) + one object of every struct type the library's API declares
  (kernel states, calibration parameters and fit states, heading and compass outputs),
  sized by the same compiler: what a firmware that uses every kernel once holds.

A core with no compiler set up here (the generic core, the host, the Cortex-M23) is not
measured; neither is one whose compiler is missing. Both are reported, never guessed."""
from __future__ import annotations

import json
import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from . import footprint
from .platforms import BY_NAME, Target

# spec target.core -> the matrix target whose compiler and flags measure it (AVR: the
# GNU99 build the generated build files ask for, with the tables in program memory)
CORE_TARGETS = {
    "cortex-m0": "cortex-m0plus", "cortex-m0plus": "cortex-m0plus", "cortex-m3": "cortex-m3",
    "cortex-m4": "cortex-m4", "cortex-m7": "cortex-m7", "cortex-m33": "cortex-m33",
    "rv32imc": "rv32imc", "rv32ec": "rv32ec", "avr": "avr-flash", "msp430": "msp430",
}
STRUCT = re.compile(r"^typedef struct \{.*\} (\w+);$")


@dataclass
class Budget:
    core: str
    target: str | None                 # the matrix target measured; None: not measured
    flash_budget: int | None
    ram_budget: int | None
    reason: str = ""                   # why not measured
    flash: int = 0
    static_ram: int = 0
    stack: int = 0
    structs: dict[str, int] = field(default_factory=dict)
    by_source: dict[str, int] = field(default_factory=dict)   # flash per source stem

    @property
    def measured(self) -> bool:
        return self.target is not None

    @property
    def ram(self) -> int:
        return self.static_ram + self.stack + sum(self.structs.values())

    def problems(self) -> list[str]:
        """One message per budget exceeded, naming the spec field."""
        out = []
        if not self.measured:
            return out
        if self.flash_budget is not None and self.flash > self.flash_budget:
            largest = max(self.by_source, key=self.by_source.get)
            out.append(f"target.flash_bytes: the library takes {self.flash} B of flash on {self.core}, "
                       f"{self.flash - self.flash_budget} B over the budget of {self.flash_budget} B "
                       f"(largest: {largest}.c, {self.by_source[largest]} B)")
        if self.ram_budget is not None and self.ram > self.ram_budget:
            out.append(f"target.ram_bytes: the library takes {self.ram} B of RAM on {self.core} (stack "
                       f"{self.stack} B, one of each struct {sum(self.structs.values())} B, static "
                       f"{self.static_ram} B), {self.ram - self.ram_budget} B over the budget of {self.ram_budget} B")
        return out

    def summary(self) -> str:
        if not self.measured:
            return f"budget not checked for {self.core}: {self.reason}"

        def share(used: int, budget: int | None) -> str:
            return f"{used} B" if budget is None else f"{used} B of {budget} B ({100.0 * used / budget:.1f} %)"

        return (f"budget on {self.core} ({BY_NAME[self.target].cc} {footprint.OPT}): flash "
                f"{share(self.flash, self.flash_budget)}; RAM {share(self.ram, self.ram_budget)} (stack "
                f"{self.stack} B, one of each struct {sum(self.structs.values())} B, static {self.static_ram} B)")

    def as_dict(self) -> dict:
        return {"core": self.core, "target": self.target, "measured": self.measured, "reason": self.reason,
                "flash": self.flash, "flash_budget": self.flash_budget, "ram": self.ram, "ram_budget": self.ram_budget,
                "stack": self.stack, "static_ram": self.static_ram, "structs": dict(self.structs),
                "flash_by_source": dict(self.by_source), "problems": self.problems()}


def struct_types(manifest: dict) -> list[str]:
    """Every struct type the library's API declares (the manifest's cdef lines), once."""
    names = [m.group(1) for entry in manifest["kernels"].values() for line in entry["c"].get("cdef", [])
             for m in [STRUCT.match(line)] if m]
    return list(dict.fromkeys(names))


def struct_sizes(target: Target, library: Path, manifest: dict, out: Path) -> dict[str, int]:
    """sizeof of each API struct on the target: one array of that many chars per type,
    compiled by the target's compiler, its size read back from the symbol table."""
    types = struct_types(manifest)
    out.mkdir(parents=True, exist_ok=True)
    src = out / "sizes.c"
    src.write_text("".join(f'#include "{entry["c"]["header"]}"\n' for entry in manifest["kernels"].values())
                   + "".join(f"char lcb_size_{t}[sizeof({t})];\n" for t in types))
    obj = out / "sizes.o"
    subprocess.run([target.cc, *target.arch, f"-std={target.std}", "-fno-common", f"-I{library / 'include'}", "-c",
                    str(src), "-o", str(obj)], capture_output=True, text=True, check=True)
    listing = subprocess.run([target.tool("nm"), "-S", str(obj)], capture_output=True, text=True, check=True).stdout
    sizes = {parts[3].removeprefix("lcb_size_"): int(parts[1], 16)
             for parts in (line.split() for line in listing.splitlines()) if len(parts) == 4}
    return {t: sizes[t] for t in types}


def check_budget(library: Path, out: Path, flash_bytes: int | None = None, ram_bytes: int | None = None) -> Budget:
    """The library against its manifest's budgets (or the ones given), compiled in `out`."""
    library = Path(library)
    manifest = json.loads((library / "manifest.json").read_text())
    spec = manifest.get("target", {})
    core = spec.get("core", "generic")
    budget = Budget(core, None, flash_bytes if flash_bytes is not None else spec.get("flash_bytes"),
                    ram_bytes if ram_bytes is not None else spec.get("ram_bytes"))
    if core not in CORE_TARGETS:
        budget.reason = "no compiler for this core is set up in targets/platforms.py"
        return budget
    target = BY_NAME[CORE_TARGETS[core]]
    absent = target.missing_tools()
    if absent:
        budget.reason = f"{', '.join(absent)} not installed (scripts/install-tools.sh)"
        return budget
    prefix = manifest["prefix"] + "_"
    sizes = footprint.measure_target(target, library, Path(out) / "objects")
    budget.target = target.name
    budget.by_source = {prefix + k: v["text"] + v["rodata"] + v["data"] for k, v in sizes.items()}
    budget.flash = sum(budget.by_source.values())
    budget.static_ram = sum(v["data"] + v["bss"] for v in sizes.values())
    budget.stack = max(v["stack"] for v in sizes.values())
    budget.structs = struct_sizes(target, library, manifest, Path(out) / "sizes")
    return budget
