"""16-bit int (issue 15): the generated C under the checks that see int's width — the
Clang static analyzer for AVR and MSP430, cppcheck with its 16-bit-int platform (avr8)
and the MISRA addon — and canaries proving each check catches the bug class it is here
for (the pre-fix `1u << (31u - shift)` of lc_fixed.h)."""
from __future__ import annotations

import subprocess

import pytest

from compassgen.targets import platforms
from compassgen.targets.analyze import ANALYZE_TARGETS, clang_analyze
from compassgen.targets.matrix import library_objects

from tests.helpers import ctools

PRE_FIX = """#include <stdint.h>
static inline int32_t round_shift(int32_t acc, uint32_t shift)
{
    const uint32_t biased = ((uint32_t)acc + 0x80000000u) + (1u << (shift - 1u));
    const uint32_t shifted = biased >> shift;
    const uint32_t offset = 1u << (31u - shift);
    return (int32_t)shifted - (int32_t)offset;
}

int32_t scaled(int32_t acc);

int32_t scaled(int32_t acc)
{
    return round_shift(acc, 14u);
}
"""


def clang() -> None:
    ctools.require_tool("clang", ("clang",))


@pytest.mark.parametrize("target", sorted(ANALYZE_TARGETS))
@pytest.mark.parametrize("rel", ctools.params(ctools.sources()))
def test_clang_analyze_16_bit_targets_finds_nothing(target, rel):
    clang()
    findings = clang_analyze(target, ctools.resolve(rel), ctools.INCLUDE)
    assert not findings, "\n".join(findings)


@pytest.mark.parametrize("target", sorted(ANALYZE_TARGETS))
def test_clang_analyze_catches_the_pre_fix_shift(target, tmp_path):
    clang()
    src = tmp_path / "pre_fix.c"
    src.write_text(PRE_FIX)
    findings = clang_analyze(target, src, tmp_path)
    assert any("UndefinedBinaryOperatorResult" in f or "left shift" in f for f in findings), findings


@pytest.fixture(scope="module")
def misra_addon(tmp_path_factory):
    return ctools.write_misra_addon(tmp_path_factory.mktemp("misra16"))


def test_cppcheck_avr8_misra_finds_nothing(misra_addon, tmp_path):
    """The whole library with int = 16 bits (cppcheck's avr8 platform): no MISRA or
    cppcheck finding (the arm32 run of test_c_quality.py assumes int = 32 bits, where
    the 10.x essential-type rules see nothing narrower)."""
    exe = ctools.require_tool("cppcheck")
    ctools.require_generated()
    stub = ctools.write_header_stub(tmp_path, ctools.headers())
    run = ctools.run_cppcheck(exe, misra_addon, ctools.INCLUDE, [ctools.SRC, stub], cwd=ctools.REPO,
                              platform="avr8")
    assert not run.findings and not run.other, run.report()


def test_cppcheck_avr8_catches_the_pre_fix_shift(misra_addon, tmp_path):
    """Why the MISRA run did not fire: with int = 32 bits `1u << (31u - shift)` is
    fine; only with int = 16 bits is its int result narrower than the uint32_t it
    initialises (truncLongCastAssignment)."""
    exe = ctools.require_tool("cppcheck")
    (tmp_path / "inc").mkdir()
    src = tmp_path / "pre_fix.c"
    src.write_text(PRE_FIX)
    on_avr = ctools.run_cppcheck(exe, misra_addon, tmp_path / "inc", [src], cwd=tmp_path, platform="avr8")
    on_arm = ctools.run_cppcheck(exe, misra_addon, tmp_path / "inc", [src], cwd=tmp_path)
    assert any(f.id == "truncLongCastAssignment" for f in on_avr.findings), on_avr.report()
    assert not any(f.id == "truncLongCastAssignment" for f in on_arm.findings)


def _text_bytes(target: platforms.Target, obj) -> int:
    out = subprocess.run([target.tool("size"), "-A", str(obj)], capture_output=True, text=True, check=True).stdout
    return sum(int(line.split()[1]) for line in out.splitlines() if line.startswith(".text"))


def test_msp430_compiles_the_iir_to_real_code(tmp_path):
    """Clang for MSP430 deleted the IIR arithmetic of the pre-fix header (undefined
    shift: lc_iir.o 194 B at -O2); fixed, the strict build of every source succeeds and
    lc_iir.o holds the arithmetic: at least half of AVR's (the other 16-bit-int core)."""
    msp430, avr = platforms.BY_NAME["msp430"], platforms.BY_NAME["avr"]
    for t in (msp430, avr):
        absent = t.missing_tools()
        if absent:
            ctools.missing(f"{t.name}: {', '.join(absent)} ({ctools.INSTALL_HINT})")
    sizes = {}
    for t in (msp430, avr):
        objects = library_objects(t, ctools.LIBCOMPASS, tmp_path / t.name, "-O2")
        sizes[t.name] = {o.stem: _text_bytes(t, o) for o in objects}
    iir = next(k for k in sizes["msp430"] if k.endswith("_iir"))
    assert sizes["msp430"][iir] >= sizes["avr"][iir] / 2, sizes
