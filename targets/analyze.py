"""The 16-bit-int gate: the Clang static analyzer on the generated C for AVR and MSP430.

GCC, avr-gcc and Clang warn about nothing in `1u << (31u - shift)` (the shift count is
not a constant where the warning looks), but the analyzer follows the constant shift
counts of the callers into lc_fixed.h's inline functions and reports a shift at or
beyond the width of a 16-bit unsigned int (core.UndefinedBinaryOperatorResult).
-ffreestanding: Clang's own <stdint.h>, no C library headers needed."""
from __future__ import annotations

import subprocess
from pathlib import Path

ANALYZE_TARGETS = {
    "avr": ("--target=avr", "-mmcu=atmega1284p"),
    "msp430": ("--target=msp430",),
}


def analyze_argv(target: str, source: Path, include: Path) -> list[str]:
    return ["clang", "--analyze", *ANALYZE_TARGETS[target], "-ffreestanding", "-std=c99", f"-I{include}",
            "--analyzer-output", "text", "-Xclang", "-analyzer-werror", str(source), "-o", "/dev/null"]


def clang_analyze(target: str, source: Path, include: Path) -> list[str]:
    """The analyzer's warnings (and errors) for one source; [] when it finds nothing."""
    proc = subprocess.run(analyze_argv(target, source, include), capture_output=True, text=True, check=False)
    lines = [line for line in proc.stderr.splitlines() if " warning: " in line or " error: " in line]
    if proc.returncode != 0 and not lines:
        lines = [f"clang exited {proc.returncode}: {proc.stderr.strip()}"]
    return lines
