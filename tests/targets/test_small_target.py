"""The spec's [target] choices on the target matrix (issue 15): the small-target library
(tests/conftest.py `small_library`: AVR, no on-device fits, hence the bit-by-bit square root)
passes the same C gates as the committed library on every target — bit-exact with its
host build under every emulator, zero findings of the Clang analyzer for AVR and MSP430
and of cppcheck's MISRA addon with 16- and 32-bit int — and AVR's constant tables go to
program memory with the build flags the generator gives an AVR target."""
from __future__ import annotations

import dataclasses

import json
import re
import subprocess
from pathlib import Path

import pytest

from compassgen.design.spec import TargetSpec
from compassgen.design.target import CORES, design_target
from compassgen.targets import matrix, platforms
from compassgen.targets.analyze import ANALYZE_TARGETS, clang_analyze
from compassgen.targets.matrix import library_objects

from tests.helpers import ctools
from tests.helpers.ctools import LIBCOMPASS, missing

RUNNABLE = [t for t in platforms.TARGETS if t.runs and t.name != "host"]
AVR_SRAM = 0x800000          # avr-gcc's ELF address of the data space: below it is flash
TABLE = re.compile(r"static const \w+_ROM \w+ (\w+)\[")


def require(target: platforms.Target) -> None:
    absent = target.missing_tools()
    if absent:
        missing(f"{target.name}: {', '.join(absent)} not found ({ctools.INSTALL_HINT})")


def probe(target, library: Path, out: Path):
    require(target)
    return matrix.run(target, matrix.build(target, library, out / target.name))


@pytest.fixture(scope="module")
def small_host(small_library, tmp_path_factory):
    return probe(platforms.BY_NAME["host"], small_library[1], tmp_path_factory.mktemp("small-host"))


def test_small_library_is_what_the_target_asks_for(small_library):
    designs, lib = small_library
    manifest = json.loads((lib / "manifest.json").read_text())
    assert manifest["target"]["choices"]["sqrt"]["method"] == "bitwise"
    assert not (lib / "src" / "lc_cal_fit.c").exists()
    assert "lc_cal_fit.c" not in (lib / "sources.mk").read_text()
    assert "-std=gnu99" in (lib / "sources.mk").read_text()
    # the host probe of the small library covers every kernel of its manifest
    assert set(manifest["kernels"]) == set(designs.kernels)


@pytest.mark.parametrize("target", RUNNABLE, ids=lambda t: t.name)
def test_small_library_bit_exact_on_every_target(target, small_library, small_host, tmp_path):
    run = probe(target, small_library[1], tmp_path)
    # the host's checksums of the kernels this target runs (Target.omits: the strict-C99 AVR
    # row leaves out the WMM table, which does not fit its SRAM)
    expected = target.expected(small_host.checksums)
    differ = {k: (v, run.checksums.get(k)) for k, v in expected.items() if run.checksums.get(k) != v}
    assert not differ, f"{target.title}: kernels whose outputs differ from the host's: {differ}"
    assert run.statuses == small_host.statuses and run.statuses


def test_small_library_compiles_strictly_for_msp430(small_library, tmp_path):
    msp430 = platforms.BY_NAME["msp430"]
    require(msp430)
    objects = library_objects(msp430, small_library[1], tmp_path, "-O2")
    assert len(objects) == len(list((small_library[1] / "src").glob("*.c")))


def _code(path: Path) -> str:
    """A generated file without its banner (the first comment names the spec digest)."""
    return path.read_text().split("*/", 1)[1]


def _new_code(lib: Path) -> list[Path]:
    """The small library's sources whose code differs from the committed library's, and
    those calling the fixed-point header's square root (the other sources, and the header
    functions they call, are the committed library's, analysed by test_portability.py)."""
    return [src for src in sorted((lib / "src").glob("*.c"))
            if not (LIBCOMPASS / "src" / src.name).exists() or _code(src) != _code(LIBCOMPASS / "src" / src.name)
            or "_sqrt_round32(" in src.read_text()]


@pytest.mark.parametrize("target", sorted(ANALYZE_TARGETS))
def test_small_library_clang_analyze_finds_nothing(target, small_library):
    ctools.require_tool("clang")
    lib = small_library[1]
    sources = _new_code(lib)
    assert any(src.name == "lc_heading.c" for src in sources), sources
    findings = [f for src in sources for f in clang_analyze(target, src, lib / "include")]
    assert not findings, "\n".join(findings)


@pytest.mark.parametrize("platform", ["arm32-wchar_t4", "avr8"])
def test_small_library_misra_finds_nothing(platform, small_library, tmp_path):
    """The header without the fits declares only what the library defines: no unused
    macro (2.5) or type (2.3) is left behind."""
    exe = ctools.require_tool("cppcheck")
    lib = small_library[1]
    addon = ctools.write_misra_addon(tmp_path / "misra")
    stub = ctools.write_header_stub(tmp_path / "stub", sorted((lib / "include").glob("*.h")))
    run = ctools.run_cppcheck(exe, addon, lib / "include", [lib / "src", stub], cwd=lib, platform=platform)
    assert not run.findings and not run.other, run.report()


def test_the_avr_square_root_choice_is_cheaper_on_avr(small_library, tmp_path):
    """simavr's cycle counts of one heading call: the small library's bit-by-bit root
    against the committed library's Newton root (two __udivmodsi4 calls a root)."""
    avr = platforms.BY_NAME["avr"]
    newton = probe(avr, LIBCOMPASS, tmp_path / "newton").cost_per_call("heading")
    bitwise = probe(avr, small_library[1], tmp_path / "bitwise").cost_per_call("heading")
    assert bitwise < 0.8 * newton, (bitwise, newton)


def _symbols(target: platforms.Target, elf: Path) -> dict[str, int]:
    out = subprocess.run([target.tool("nm"), str(elf)], capture_output=True, text=True, check=True).stdout
    return {parts[2]: int(parts[0], 16) for parts in (line.split() for line in out.splitlines()) if len(parts) == 3}


def _section(target: platforms.Target, elf: Path, name: str) -> int:
    out = subprocess.run([target.tool("size"), "-A", str(elf)], capture_output=True, text=True, check=True).stdout
    return sum(int(line.split()[1]) for line in out.splitlines() if line.split()[:1] == [name])


def test_avr_tables_in_program_memory_with_the_generated_flags(tmp_path):
    """The committed library's constant tables (atan2's, the ellipse fit's) linked for the
    ATmega1284P twice: in C99 every table is in .data (copied to SRAM at start-up); with
    the C dialect the generator gives an AVR target (GNU99, the `avr-flash` target of the
    matrix) every table is in flash and .data shrinks by at least their bytes. Both images
    are bit-exact with the host (test_targets.py)."""
    avr, flash = platforms.BY_NAME["avr"], platforms.BY_NAME["avr-flash"]
    avr_target = design_target(TargetSpec("avr", None, None, None, None, None, on_device_fit=True))
    assert flash.std == avr_target.c_standard == "gnu99"
    assert CORES["avr"].program_memory
    require(avr)
    tables = [m for src in sorted((LIBCOMPASS / "src").glob("*.c")) for m in TABLE.findall(src.read_text())]
    assert len(tables) >= 2, tables
    # one probe program in both dialects: the flash image leaves out what the strict row
    # omits (the WMM table, which does not fit its SRAM), so .data differs by the tables only
    same_flash = dataclasses.replace(flash, omits=avr.omits)
    images = {t.name: matrix.build(t, LIBCOMPASS, tmp_path / t.name) for t in (avr, same_flash)}
    placed = {}
    for name, elf in images.items():
        symbols = _symbols(avr, elf)
        placed[name] = {table: [a for s, a in symbols.items() if s == table or s.startswith(table + ".")]
                        for table in tables}
    # the tables of the kernels left out are linked in neither image
    omitted = [m for name in avr.omitted for src in sorted((LIBCOMPASS / "src").glob(f"lc_{name}.c"))
               for m in TABLE.findall(src.read_text())]
    for table in tables:
        if table not in omitted:
            assert placed["avr"][table] and all(a >= AVR_SRAM for a in placed["avr"][table]), (table, placed)
            assert placed["avr-flash"][table] and all(a < AVR_SRAM for a in placed["avr-flash"][table]), \
                (table, placed)
    sizes = subprocess.run([avr.tool("nm"), "-S", str(images["avr"])], capture_output=True, text=True,
                           check=True).stdout.split("\n")
    table_bytes = sum(int(parts[1], 16) for parts in (line.split() for line in sizes) if len(parts) == 4
                      and any(parts[3] == t or parts[3].startswith(t + ".") for t in tables if t not in omitted))
    # avr-ld pads .data to a multiple of 2 bytes: an odd total of table bytes can come out one short
    assert _section(avr, images["avr"], ".data") - _section(flash, images["avr-flash"], ".data") \
        >= table_bytes - table_bytes % 2
