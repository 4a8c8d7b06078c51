"""C quality gates for the generated libcompass/ (see docs/c-style.md).

* every src/*.c compiles warning-free (-Werror, strict set) under gcc -O2,
  clang -O2, arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb -O2 and -Os;
* every include/*.h compiles on its own (self-contained, guarded);
* cppcheck 2.10 + MISRA C:2012 addon reports nothing (whole-program run,
  findings reported per file);
* the committed libcompass/ equals a fresh `compassgen.cli generate`.

Under CI=true a missing tool or an empty libcompass/ is a failure; locally it
is a skip naming what is missing.
"""

from __future__ import annotations

import difflib
import filecmp
import importlib.util
import subprocess
from pathlib import Path

import pytest

from tests.helpers import ctools
from tests.helpers.ctools import COMPILERS, LIBCOMPASS

SOURCE_PARAMS = ctools.params(ctools.sources())
HEADER_PARAMS = ctools.params(ctools.headers())
ALL_PARAMS = ctools.params(ctools.sources() + ctools.headers())


def _compiler_exe(compiler):
    cc = ctools.require_tool(compiler.tool, compiler.candidates)
    if compiler.tool == "arm-none-eabi-gcc":
        ctools.require_arm_newlib(cc)
    return cc


def _fail_on(proc: subprocess.CompletedProcess, what: str) -> None:
    if proc.returncode != 0:
        pytest.fail(f"{what} failed (rc={proc.returncode}):\n"
                    f"$ {' '.join(proc.args)}\n{proc.stdout}{proc.stderr}", pytrace=False)


# --------------------------------------------------------------------------
# compilers
# --------------------------------------------------------------------------
@pytest.mark.parametrize("rel", SOURCE_PARAMS)
@pytest.mark.parametrize("compiler", COMPILERS, ids=[c.id for c in COMPILERS])
def test_source_compiles_strict(compiler, rel):
    path = ctools.resolve(rel)
    cc = _compiler_exe(compiler)
    _fail_on(ctools.compile_file(cc, compiler, path), f"{compiler.id} {rel}")


@pytest.mark.parametrize("rel", HEADER_PARAMS)
@pytest.mark.parametrize("compiler", COMPILERS, ids=[c.id for c in COMPILERS])
def test_header_self_contained(compiler, rel):
    path = ctools.resolve(rel)
    cc = _compiler_exe(compiler)
    _fail_on(ctools.compile_header_alone(cc, compiler, path),
             f"{compiler.id} header-only TU for {rel}")


# --------------------------------------------------------------------------
# cppcheck + MISRA C:2012
# --------------------------------------------------------------------------
@pytest.fixture(scope="session")
def cppcheck_exe():
    exe = ctools.require_tool("cppcheck")
    return exe


@pytest.fixture(scope="session")
def misra_addon(tmp_path_factory):
    return ctools.write_misra_addon(tmp_path_factory.mktemp("misra"))


@pytest.fixture(scope="session")
def libcompass_cppcheck(cppcheck_exe, misra_addon, tmp_path_factory):
    """One whole-program run over libcompass/src (+ a stub TU including every
    header); MISRA rules such as 2.5, 5.9 and 8.7 need all TUs at once."""
    ctools.require_generated()
    stub = ctools.write_header_stub(tmp_path_factory.mktemp("stub"), ctools.headers())
    return ctools.run_cppcheck(cppcheck_exe, misra_addon, ctools.INCLUDE,
                               [ctools.SRC, stub], cwd=ctools.REPO)


def _same_file(reported: str, path: Path) -> bool:
    rp = Path(reported)
    if not rp.is_absolute():
        rp = ctools.REPO / rp
    try:
        return rp.resolve() == path.resolve()
    except OSError:
        return False


@pytest.mark.parametrize("rel", ALL_PARAMS)
def test_misra_cppcheck_clean(libcompass_cppcheck, rel):
    path = ctools.resolve(rel)
    mine = [f for f in libcompass_cppcheck.findings if _same_file(f.file, path)]
    if mine:
        pytest.fail(f"{rel}: " + libcompass_cppcheck.report(mine), pytrace=False)


def test_misra_cppcheck_run_clean(libcompass_cppcheck):
    """Whole run sanity: nothing unparsed (addon crash, bad suppression, ...),
    no finding outside the files covered per file above (e.g. in the header
    stub), and a non-zero exit code only when findings explain it."""
    run = libcompass_cppcheck
    known = [LIBCOMPASS / r for r in ALL_PARAMS if r != ctools.NONE_ID]
    stray = [f for f in run.findings if not any(_same_file(f.file, k) for k in known)]
    unexplained_rc = run.returncode != 0 and not run.findings
    if stray or run.other or unexplained_rc:
        pytest.fail(f"cppcheck rc={run.returncode}; " + run.report(stray), pytrace=False)


# Canary: the same invocation must report known violations, so a broken addon
# setup (no python, addon not found, silently ignored) cannot pass as "clean".
CANARY_H = """#ifndef LC_CANARY_H
#define LC_CANARY_H
#include <stdint.h>
int32_t lc_canary(uint16_t u, int32_t a);
int32_t lc_canary_ok(int32_t a);
#endif
"""
CANARY_C = """#include "lc_canary.h"
int32_t lc_canary(uint16_t u, int32_t a)
{
    int32_t r = a >> 3u;
    if (u == 0) r = 4;
    return r;
}
int32_t lc_canary_ok(int32_t a)
{
    if (a > 0) {
        /* cppcheck-suppress misra-c2012-15.5 ; canary: inline suppression must work */
        return 1;
    }
    return 0;
}
"""


def test_misra_addon_canary(cppcheck_exe, misra_addon, tmp_path):
    (tmp_path / "include").mkdir()
    (tmp_path / "src").mkdir()
    (tmp_path / "include" / "lc_canary.h").write_text(CANARY_H)
    (tmp_path / "src" / "lc_canary.c").write_text(CANARY_C)
    run = ctools.run_cppcheck(cppcheck_exe, misra_addon, tmp_path / "include",
                              [tmp_path / "src"], cwd=tmp_path)
    got = {(f.line, f.id) for f in run.findings}
    # 10.1: signed >>; 10.4: uint16 == signed 0; 15.6: no braces -- the last two
    # on the same line prove the rule-texts file defeats cppcheck's de-duplication.
    want = {(4, "misra-c2012-10.1"), (5, "misra-c2012-10.4"), (5, "misra-c2012-15.6")}
    assert want <= got, run.report()
    assert not any(f.id == "misra-c2012-15.5" for f in run.findings), \
        "inline suppression ignored:\n" + run.report()
    assert run.returncode == 1, run.report()


# --------------------------------------------------------------------------
# committed libcompass/ == freshly generated
# --------------------------------------------------------------------------
def _tree(root: Path) -> dict[str, Path]:
    return {p.relative_to(root).as_posix(): p
            for p in sorted(root.rglob("*")) if p.is_file()}


def test_generated_up_to_date(tmp_path):
    ctools.require_generated()
    if importlib.util.find_spec("compassgen.cli") is None:
        ctools.missing("compassgen.cli not importable (generator CLI not written yet?)")
    out = tmp_path / "libcompass"
    proc = subprocess.run([ctools.python(), "-m", "compassgen.cli", "generate", "--out", str(out)],
                          capture_output=True, text=True, check=False, cwd=ctools.REPO,
                          timeout=1800)
    _fail_on(proc, "compassgen.cli generate")
    fresh, committed = _tree(out), _tree(LIBCOMPASS)
    problems = []
    for rel in sorted(set(fresh) | set(committed)):
        if rel not in committed:
            problems.append(f"only in fresh output (not committed): libcompass/{rel}")
        elif rel not in fresh:
            problems.append(f"committed but no longer generated: libcompass/{rel}")
        elif not filecmp.cmp(fresh[rel], committed[rel], shallow=False):
            diff = difflib.unified_diff(
                committed[rel].read_text(errors="replace").splitlines(),
                fresh[rel].read_text(errors="replace").splitlines(),
                f"committed/libcompass/{rel}", f"generated/libcompass/{rel}", lineterm="", n=2)
            problems.append("\n".join(list(diff)[:60]))
    if problems:
        pytest.fail("libcompass/ is stale; run `make` (or compassgen generate) and commit:\n"
                    + "\n".join(problems), pytrace=False)
