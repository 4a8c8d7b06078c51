"""The shared fixed-point header `<prefix>_fixed.h`: rounding shifts and saturation,
magnitudes, bit lengths and a rounded integer square root, emitted once, used by every
kernel. The C is templates/fixed.h.in, its comment templates/fixed_doc.txt.in; the
definitions match design/fixedpoint.py (and design/heading.py's sqrt_round, bit_length
for the geometry primitives)."""
from __future__ import annotations

from . import cfmt
from .render import render


def rom_qualifier(prefix: str) -> str:
    """The fixed-point header's macro for constant tables (program memory on AVR)."""
    return f"{prefix.upper()}_ROM"


def fixed_header_name(prefix: str) -> str:
    return f"{prefix}_fixed.h"


def emit_fixed_header(prefix: str, spec_name: str, version: str, spec_sha256: str,
                      rom_tables: bool = False) -> str:
    """The fixed-point header, with the generator's version and the spec's digest first;
    rom_tables: the <PREFIX>_ROM macro (templates/rom.h.in) for kernels with constant
    tables (left out otherwise: a macro nothing uses is MISRA 2.5)."""
    rom = render("rom.h.in", prefix) if rom_tables else []
    body = (render("version.h.in", prefix, version=version, spec_sha256=spec_sha256) + "\n"
            + render("fixed.h.in", prefix, rom=rom))
    return cfmt.header("fixed", prefix, spec_name, render("fixed_doc.txt.in"), ["<stdint.h>"], body)
