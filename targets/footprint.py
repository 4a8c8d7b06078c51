"""The compile-time footprint of every kernel per target: text, rodata, data and bss of
its object (-Os, one section per function and object, as a firmware build would link
it) and its worst stack, with the calls it makes outside the library.

Worst stack: -fstack-usage's frame of each function, summed along the deepest call
chain inside the library (the call graph from the objects' relocations: a call is a
relocation in a function's section naming another function). Calls to functions no
library object defines (symbols undefined in every object) are the compiler's helpers
(libgcc: 64-bit shifts, multiplies and divides the core lacks) and C-library functions
(memset/memcpy, which GCC makes of initialisation loops): listed per kernel, their own
frames not included. Relocations naming the object's own tables or the assembler's
markers (RISC-V's R_RISCV_RELAX against *ABS*) are not calls.

On AVR the linker copies .rodata into RAM (.data) at start-up: there the column `data`
counts it, and `rodata` only the program-memory tables (`__flash`, .progmem)."""
from __future__ import annotations

import json
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path

from .matrix import library_objects, run_argv
from .platforms import TARGETS, Target

OPT = "-Os"
FLAGS = ("-ffunction-sections", "-fdata-sections", "-fstack-usage")
COLUMNS = ("text", "rodata", "data", "bss", "stack")
RELOCATIONS_FOR = re.compile(r"^RELOCATION RECORDS FOR \[(.+)\]:$")
# AVR program-memory tables (__flash / PROGMEM) count as rodata: they stay in flash
SECTION_KIND = (("text", (".text",)), ("rodata", (".rodata", ".srodata", ".progmem")),
                ("data", (".data", ".sdata")), ("bss", (".bss", ".sbss")))
C_LIBRARY = ("memset", "memcpy", "memmove", "memcmp")
CLONE_NUMBER = re.compile(r"\.\d+$")  # GCC clones: the symbol f.constprop.0 is f.constprop in .su


def function_name(symbol: str) -> str:
    return CLONE_NUMBER.sub("", symbol)


@dataclass
class ObjectInfo:
    sizes: dict[str, int]
    frames: dict[str, int]            # function -> -fstack-usage bytes
    calls: dict[str, set[str]]        # function -> called symbols
    defined: set[str]                 # global functions
    undefined: set[str]               # symbols the object needs from elsewhere


def section_sizes(target: Target, obj: Path) -> dict[str, int]:
    sizes = dict.fromkeys(COLUMNS[:-1], 0)
    for line in run_argv([target.tool("size"), "-A", str(obj)]).stdout.splitlines():
        parts = line.split()
        if len(parts) < 2 or not parts[1].isdigit():
            continue
        for kind, prefixes in SECTION_KIND:
            if any(parts[0] == p or parts[0].startswith(p + ".") for p in prefixes):
                in_ram = kind == "rodata" and target.rodata_in_ram and parts[0].startswith(".rodata")
                sizes["data" if in_ram else kind] += int(parts[1])
    return sizes


def stack_frames(su: Path) -> dict[str, int]:
    """function -> bytes, from a .su file (GCC: file:line:col:name, Clang: file:line:name)."""
    frames = {}
    for line in su.read_text().splitlines():
        where, size, _qualifier = line.split("\t")
        frames[function_name(where.rsplit(":", 1)[1])] = int(size)
    return frames


def call_edges(target: Target, obj: Path) -> dict[str, set[str]]:
    calls: dict[str, set[str]] = {}
    current = None
    for line in run_argv([target.tool("objdump"), "-r", str(obj)]).stdout.splitlines():
        m = RELOCATIONS_FOR.match(line.strip())
        if m:
            section = m.group(1)
            current = function_name(section[len(".text."):]) if section.startswith(".text.") else None
            if current is not None:
                calls.setdefault(current, set())
            continue
        parts = line.split()
        if current is None or len(parts) != 3 or parts[0].upper() == "OFFSET":
            continue
        symbol = parts[2].split("+")[0].split("-")[0]
        if symbol.startswith(".text."):
            symbol = symbol[len(".text."):]
        elif symbol.startswith("."):
            continue  # a table or constant
        symbol = function_name(symbol)
        if symbol != current:
            calls[current].add(symbol)
    return calls


def global_functions(target: Target, obj: Path) -> set[str]:
    out = run_argv([target.tool("nm"), "--defined-only", str(obj)]).stdout
    return {parts[2] for parts in (line.split() for line in out.splitlines()) if len(parts) == 3 and parts[1] == "T"}


def undefined_symbols(target: Target, obj: Path) -> set[str]:
    out = run_argv([target.tool("nm"), "--undefined-only", str(obj)]).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


def object_info(target: Target, obj: Path) -> ObjectInfo:
    return ObjectInfo(section_sizes(target, obj), stack_frames(obj.with_suffix(".su")), call_edges(target, obj),
                      global_functions(target, obj), undefined_symbols(target, obj))


def measure_target(target: Target, library: Path, out: Path) -> dict:
    """{kernel source stem: {text, rodata, data, bss, stack, calls}} for one target."""
    manifest = json.loads((library / "manifest.json").read_text())
    prefix = manifest["prefix"] + "_"
    objects = library_objects(target, library, out, OPT, FLAGS)
    infos = {o.stem: object_info(target, o) for o in objects}
    frames = {f: s for info in infos.values() for f, s in info.frames.items()}
    calls: dict[str, set[str]] = {}
    for info in infos.values():
        for f, callees in info.calls.items():
            calls.setdefault(f, set()).update(callees)
    # outside the library: needed by an object, defined by none
    outside = set().union(*(i.undefined for i in infos.values())) - set().union(*(i.defined for i in infos.values()))

    def worst(function: str, seen: tuple[str, ...] = ()) -> int:
        if function in seen:
            raise ValueError(f"{target.name}: recursion through {function}")
        inner = [worst(c, (*seen, function)) for c in calls.get(function, ()) if c in frames]
        return frames.get(function, 0) + max(inner, default=0)

    def external(function: str, seen: frozenset = frozenset()) -> set[str]:
        found = set()
        for c in calls.get(function, ()):
            if c in outside:
                found.add(c)
            elif c in frames and c not in seen:
                found |= external(c, seen | {function})
        return found

    table = {}
    for stem, info in infos.items():
        stack = max((worst(f) for f in info.defined), default=0)
        helpers = set().union(*(external(f) for f in info.defined)) if info.defined else set()
        table[stem.removeprefix(prefix)] = {**info.sizes, "stack": stack, "calls": sorted(helpers)}
    return table


def measure(library: Path, out: Path, targets=None) -> dict:
    manifest = json.loads((library / "manifest.json").read_text())
    chosen = [t for t in (targets or TARGETS) if t.name != "host"]
    return {
        "spec_sha256": manifest["spec_sha256"],
        "options": f"{OPT} {' '.join(FLAGS)}",
        "targets": {t.name: measure_target(t, library, out / t.name) for t in chosen},
    }


def totals(kernels: dict) -> dict[str, int]:
    return {c: sum(k[c] for k in kernels.values()) for c in COLUMNS[:-1]}


def markdown(footprint: dict, titles: dict[str, str]) -> str:
    """The full table (one row per kernel and target) and the per-target helper calls."""
    lines = ["| target | kernel | text | rodata | data | bss | worst stack | calls outside the library |",
             "|---|---|---:|---:|---:|---:|---:|---|"]
    for name, kernels in footprint["targets"].items():
        for kernel, row in kernels.items():
            calls = ", ".join(f"`{c}`" for c in row["calls"]) or "-"
            lines.append(f"| {titles.get(name, name)} | {kernel} | {row['text']} | {row['rodata']} | {row['data']} "
                         f"| {row['bss']} | {row['stack']} | {calls} |")
        t = totals(kernels)
        lines.append(f"| {titles.get(name, name)} | **all** | **{t['text']}** | **{t['rodata']}** | **{t['data']}** "
                     f"| **{t['bss']}** | | |")
    return "\n".join(lines)


def summary(footprint: dict, titles: dict[str, str]) -> str:
    """The README's table: code (text + rodata) and worst stack per kernel and target."""
    names = list(footprint["targets"])
    kernels = list(next(iter(footprint["targets"].values())))
    lines = ["| kernel | " + " | ".join(titles.get(n, n) for n in names) + " |",
             "|---|" + "---:|" * len(names)]
    for k in kernels:
        cells = []
        for n in names:
            row = footprint["targets"][n][k]
            cells.append(f"{row['text'] + row['rodata']} / {row['stack']}")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def libc_calls(footprint: dict) -> dict[str, list[str]]:
    """target -> the C-library functions any kernel calls (a -nostdlib firmware supplies them)."""
    return {name: sorted({c for row in kernels.values() for c in row["calls"] if c in C_LIBRARY})
            for name, kernels in footprint["targets"].items()}
