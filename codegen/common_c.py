"""The shared fixed-point header `<prefix>_fixed.h`: rounding shifts and saturation,
magnitudes, bit lengths and a rounded integer square root, emitted once, used by every
kernel. The C is templates/fixed.h.in, its comment templates/fixed_doc.txt.in, the square
root the target's (design/target.py: templates/sqrt_newton.h.in with a hardware divide,
sqrt_bitwise.h.in without; both equal round(sqrt(v)) for every input); the definitions
match design/fixedpoint.py."""
from __future__ import annotations

from ..design.target import SQRT_METHODS
from . import cfmt
from .render import render


# Preprocessor conditions of the inline-assembly paths (GCC and Clang on Arm cores that
# have the instruction; every other core and compiler takes the portable C beside it).
SSAT_GUARD = "defined(__GNUC__) && defined(__ARM_FEATURE_SAT)"
CLZ_GUARD = "defined(__GNUC__) && defined(__ARM_FEATURE_CLZ)"


def rom_qualifier(prefix: str) -> str:
    """The fixed-point header's macro for constant tables (program memory on AVR)."""
    return f"{prefix.upper()}_ROM"


def fixed_header_name(prefix: str) -> str:
    return f"{prefix}_fixed.h"


def emit_fixed_header(prefix: str, spec_name: str, version: str, spec_sha256: str,
                      rom_tables: bool = False, sqrt: str = "newton") -> str:
    """The fixed-point header, with the generator's version and the spec's digest first;
    rom_tables: the <PREFIX>_ROM macro (templates/rom.h.in) for kernels with constant
    tables (left out otherwise: a macro nothing uses is MISRA 2.5); sqrt: the square
    root's method, a key of design.target.SQRT_METHODS."""
    if sqrt not in SQRT_METHODS:
        raise ValueError(f"unknown square root {sqrt!r}: one of {', '.join(SQRT_METHODS)}")
    rom = render("rom.h.in", prefix) if rom_tables else []
    body = (render("version.h.in", prefix, version=version, spec_sha256=spec_sha256) + "\n"
            + render("fixed.h.in", prefix, rom=rom, sqrt=render(f"sqrt_{sqrt}.h.in", prefix),
                     ssat_guard=SSAT_GUARD, clz_guard=CLZ_GUARD))
    return cfmt.header("fixed", prefix, spec_name, render("fixed_doc.txt.in"), ["<stdint.h>"], body)
