"""Helpers for the C quality checks of the generated libcompass/ sources.

Used by tests/test_c_quality.py and every test that needs a compiler, a tool or a
recording.  Everything here is plain subprocess work so the same commands can be
copied to a shell (see docs/c-style.md).

Policy for missing things (tools, generated sources):
  * CI=true  -> pytest.fail (a green CI must mean the checks really ran)
  * otherwise -> pytest.skip with a reason naming what is missing
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import pytest

from compassgen.paths import find_data

REPO = Path(__file__).resolve().parents[2]
LIBCOMPASS = REPO / "libcompass"
INCLUDE = LIBCOMPASS / "include"
SRC = LIBCOMPASS / "src"

# Strict warning set required for every generated C file (all compilers).
WARN_FLAGS = [
    "-std=c99",
    "-pedantic",
    "-Wall",
    "-Wextra",
    "-Wconversion",
    "-Wsign-conversion",
    "-Werror",
    "-Wshadow",
    "-Wcast-qual",
    "-Wstrict-prototypes",
    "-Wmissing-prototypes",
    "-Wundef",
]

ARM_FLAGS = ["-mcpu=cortex-m3", "-mthumb"]
# Cortex-M4 (DSP extension, soft float): compiles the __ARM_FEATURE_DSP paths.
ARM_M4_FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=soft"]


@dataclass(frozen=True)
class Compiler:
    id: str              # pytest id, e.g. "arm-Os"
    tool: str            # logical tool name used in skip/fail messages
    candidates: tuple    # executable names to look for, first found wins
    flags: tuple         # target / optimisation flags


COMPILERS = [
    Compiler("gcc-O2", "gcc", ("gcc",), ("-O2",)),
    Compiler("clang-O2", "clang", ("clang", "clang-14"), ("-O2",)),
    Compiler("arm-O2", "arm-none-eabi-gcc", ("arm-none-eabi-gcc",), (*ARM_FLAGS, "-O2")),
    Compiler("arm-Os", "arm-none-eabi-gcc", ("arm-none-eabi-gcc",), (*ARM_FLAGS, "-Os")),
    Compiler("arm-m4-O2", "arm-none-eabi-gcc", ("arm-none-eabi-gcc",), (*ARM_M4_FLAGS, "-O2")),
]

INSTALL_HINT = "run `make tools` (scripts/install-tools.sh)"


# --------------------------------------------------------------------------
# environment policy
# --------------------------------------------------------------------------
def in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() in ("1", "true", "yes", "on")


def missing(what: str) -> None:
    """Fail under CI, skip locally. Never returns."""
    if in_ci():
        pytest.fail(f"{what} (CI=true: missing prerequisites are failures)", pytrace=False)
    pytest.skip(what)


def require_data(name: str) -> Path:
    """The recording `name` from the data folders (compassgen.paths.find_data)."""
    path = find_data(name)
    if path is None:
        missing(f"recording not found: {name} (the data folders of compassgen.paths.find_data)")
    return path


def find_tool(candidates) -> str | None:
    for name in candidates:
        path = shutil.which(name)
        if path:
            return path
    return None


def require_tool(tool: str, candidates=None) -> str:
    path = find_tool(candidates or (tool,))
    if path is None:
        missing(f"required tool not found: {tool} ({INSTALL_HINT})")
    return path


def require_arm_newlib(cc: str) -> None:
    """arm-none-eabi-gcc alone has no libc headers; newlib provides stdint.h."""
    proc = subprocess.run(
        [cc, *ARM_FLAGS, "-x", "c", "-c", "-", "-o", os.devnull],
        input="#include <stdint.h>\nint32_t lc_probe_v;\n",
        capture_output=True, text=True, check=False,
    )
    if proc.returncode != 0:
        missing("arm-none-eabi newlib headers not found (stdint.h): install "
                f"libnewlib-arm-none-eabi ({INSTALL_HINT})\n{proc.stderr}")


def require_bench_tools(build, emulator, what: str) -> None:
    """The Cortex-M emulation prerequisites (benchmarks/build.py, benchmarks/emulator.py)."""
    absent = []
    if not build.have_compiler():
        absent.append("arm-none-eabi-gcc with newlib headers")
    if emulator.IMPORT_ERROR is not None:
        absent.append(f"unicorn/capstone/pyelftools: {emulator.IMPORT_ERROR} (pip install -e '.[bench]')")
    if absent:
        missing(f"{what}: " + "; ".join(absent))


# --------------------------------------------------------------------------
# generated sources
# --------------------------------------------------------------------------
NO_SOURCES = "libcompass/ has no generated sources"
NONE_ID = "<no-generated-sources>"


def sources() -> list[Path]:
    return sorted(SRC.glob("*.c")) if SRC.is_dir() else []


def headers() -> list[Path]:
    return sorted(INCLUDE.glob("*.h")) if INCLUDE.is_dir() else []


def params(paths: list[Path]) -> list[str]:
    """Parametrisation values (paths relative to libcompass/), never empty:
    an empty list becomes one sentinel so that CI can fail on it."""
    rel = [p.relative_to(LIBCOMPASS).as_posix() for p in paths]
    return rel or [NONE_ID]


def resolve(rel: str) -> Path:
    if rel == NONE_ID:
        missing(NO_SOURCES + " (run `make` / `compassgen generate` first)")
    return LIBCOMPASS / rel


def require_generated() -> None:
    if not sources():
        missing(NO_SOURCES + " (run `make` / `compassgen generate` first)")


# --------------------------------------------------------------------------
# compiling
# --------------------------------------------------------------------------
def compile_argv(cc: str, compiler: Compiler, extra=(), include: Path = INCLUDE) -> list[str]:
    return [cc, *compiler.flags, *WARN_FLAGS, f"-I{include}", *extra]


def compile_file(cc: str, compiler: Compiler, path: Path, include: Path = INCLUDE) -> subprocess.CompletedProcess:
    """`path` compiled alone with the strict flags against `include` (the committed headers
    unless another library's are given)."""
    argv = compile_argv(cc, compiler, ("-c", str(path), "-o", os.devnull), include)
    return subprocess.run(argv, capture_output=True, text=True, check=False, cwd=REPO)


def compile_header_alone(cc: str, compiler: Compiler, header: Path) -> subprocess.CompletedProcess:
    """A TU whose only content is `#include "<header>"`: proves the header is
    self-contained (includes what it uses, has a working include guard)."""
    tu = f'#include "{header.name}"\n#include "{header.name}"\n'
    argv = compile_argv(cc, compiler, ("-x", "c", "-c", "-", "-o", os.devnull))
    return subprocess.run(argv, input=tu, capture_output=True, text=True, check=False, cwd=REPO)


# --------------------------------------------------------------------------
# cppcheck + MISRA C:2012 addon
# --------------------------------------------------------------------------
CPPCHECK_TEMPLATE = "{file}:{line}:{column}: {severity}: {id}: {message}"
FINDING_RE = re.compile(
    r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<severity>\w+): (?P<id>[\w.\-]+): (?P<msg>.*)$"
)

# Short paraphrases (our own words, not the MISRA texts) for the rules the
# rulebook docs/c-style.md discusses; every other rule gets a generic line.
# Why a rule-texts file at all: without one, every MISRA finding has the same
# message, and cppcheck 2.10 drops a second finding on the same source line
# when file, line and message are equal (e.g. 15.6 hidden behind 10.4).
RULE_HINTS = {
    "2.3": "unused typedef",
    "2.5": "macro defined but never used",
    "2.7": "unused function parameter",
    "3.1": "'/*' or '//' inside a comment",
    "5.9": "internal-linkage identifier not unique across TUs",
    "7.1": "octal constant",
    "7.2": "unsigned constant needs a 'u' suffix",
    "7.3": "lowercase 'l' literal suffix",
    "8.2": "function not in prototype form (use (void))",
    "8.4": "external definition without a visible prior declaration",
    "8.7": "external linkage but only referenced in one TU (make an internal static helper)",
    "8.9": "file-scope object used by one function only (move it to block scope)",
    "9.3": "array partially initialised",
    "10.1": "operand of inappropriate essential type (e.g. shift/bitwise on signed)",
    "10.3": "assignment to narrower or different essential type category",
    "10.4": "operands of different essential type category (signed vs unsigned)",
    "10.6": "composite expression assigned to wider essential type",
    "10.7": "composite expression combined with operand of wider essential type",
    "10.8": "composite expression cast to wider type or other category",
    "11.5": "conversion from pointer to void",
    "11.8": "cast removes const/volatile",
    "12.1": "implicit operator precedence (add parentheses)",
    "12.2": "shift amount out of range for essential type",
    "12.4": "constant expression wraps around",
    "13.3": "++/-- combined with other side effects",
    "14.1": "floating-point loop counter",
    "14.2": "for loop not well-formed",
    "14.4": "controlling expression not essentially Boolean",
    "15.1": "goto",
    "15.4": "more than one break/goto terminating a loop",
    "15.5": "more than one return (single exit point)",
    "15.6": "body of if/else/loop not a compound statement (braces)",
    "15.7": "if ... else if without terminating else",
    "16.3": "switch clause without break",
    "16.4": "switch without default",
    "17.2": "recursion",
    "17.7": "return value of non-void function unused (cast to (void))",
    "17.8": "function parameter modified",
    "18.4": "pointer arithmetic with + or -",
    "18.8": "variable-length array",
    "19.2": "union",
    "20.7": "macro parameter not parenthesised",
    "21.1": "reserved identifier #defined (e.g. _X_H include guard)",
    "21.6": "stdio.h used",
}


def rule_texts() -> str:
    """A rule-texts file in the format misra.py's --rule-texts parser reads:
    'Rule N.M' then one text line. Category left empty (no Required/Advisory
    claims). Text lines must not start with 'Rule N.M' themselves."""
    lines = ["Appendix A Summary of guidelines"]
    for major in range(1, 23):
        for minor in range(1, 25):
            key = f"{major}.{minor}"
            hint = RULE_HINTS.get(key, "see docs/c-style.md")
            lines += [f"Rule {key}", f"MISRA C:2012 Rule {key}: {hint}"]
    lines.append("Appendix B")
    return "\n".join(lines) + "\n"


def write_misra_addon(directory: Path) -> Path:
    """Write rule texts + the addon json next to each other, return json path."""
    directory.mkdir(parents=True, exist_ok=True)
    texts = directory / "misra_rule_texts.txt"
    texts.write_text(rule_texts())
    addon = directory / "misra.json"
    addon.write_text('{"script": "misra.py", "args": ["--rule-texts=%s"]}\n' % texts)
    return addon


def cppcheck_argv(cppcheck: str, addon: Path, include: Path, targets,
                  platform: str = "arm32-wchar_t4", build_dir: Path | None = None) -> list[str]:
    # build_dir: where cppcheck writes its .dump/.ctu-info files (without one it writes them
    # beside the sources, where two concurrent runs on one folder corrupt each other's).
    return [
        cppcheck,
        f"--addon={addon}",
        *([f"--cppcheck-build-dir={build_dir}"] if build_dir is not None else []),
        "--enable=style,warning,portability",
        "--inline-suppr",
        "--error-exitcode=1",
        "--std=c99",
        f"--platform={platform}",   # arm32-wchar_t4: Cortex-M, ILP32; avr8: 16-bit int
        "-q",
        f"--template={CPPCHECK_TEMPLATE}",
        f"-I{include}",
        *[str(t) for t in targets],
    ]


@dataclass
class Finding:
    file: str
    line: int
    col: int
    severity: str
    id: str
    msg: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}: [{self.id}] {self.msg}"


@dataclass
class CppcheckRun:
    argv: list
    returncode: int
    findings: list      # list[Finding]
    other: list         # output lines that are not findings (errors, crashes)

    def report(self, findings=None) -> str:
        items = self.findings if findings is None else findings
        out = [f"{len(items)} cppcheck/MISRA finding(s):"]
        out += [f"  {f}" for f in items]
        if self.other:
            out.append("unparsed cppcheck output:")
            out += [f"  {line}" for line in self.other]
        out.append("command: " + " ".join(self.argv))
        out.append("rulebook: docs/c-style.md")
        return "\n".join(out)


def run_cppcheck(cppcheck: str, addon: Path, include: Path, targets, cwd: Path,
                 platform: str = "arm32-wchar_t4") -> CppcheckRun:
    with tempfile.TemporaryDirectory(prefix="cppcheck-build-") as build_dir:
        argv = cppcheck_argv(cppcheck, addon, include, targets, platform, Path(build_dir))
        proc = subprocess.run(argv, capture_output=True, text=True, check=False, cwd=cwd)
    findings, other = [], []
    for line in (proc.stderr + "\n" + proc.stdout).splitlines():
        if not line.strip():
            continue
        m = FINDING_RE.match(line)
        if m:
            findings.append(Finding(m["file"], int(m["line"]), int(m["col"]),
                                    m["severity"], m["id"], m["msg"]))
        else:
            other.append(line)
    return CppcheckRun(argv, proc.returncode, findings, other)


def write_header_stub(directory: Path, hdrs: list[Path]) -> Path:
    """A TU including every public header, so headers that no source includes
    are still analysed (cppcheck only analyses .c files and what they include)."""
    directory.mkdir(parents=True, exist_ok=True)
    stub = directory / "lc_all_headers_stub.c"
    stub.write_text("".join(f'#include "{h.name}"\n' for h in hdrs))
    return stub


def build_and_run(cc: str, main: Path, sources, includes, exe: Path) -> str:
    """Compile a test program (main.c, the strict warnings but missing-prototypes) with
    library sources, run it, return its stdout; a compile error fails with the log."""
    flags = [f for f in WARN_FLAGS if f != "-Wmissing-prototypes"]
    proc = subprocess.run([cc, *flags, "-O2", *(f"-I{d}" for d in includes), str(main), *map(str, sources),
                           "-o", str(exe)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout


def python() -> str:
    return sys.executable
