"""C-formatting helpers shared by every emitter: one place for literals, arrays,
comment blocks, header guards and file banners, so the emitters stay text-only."""
from __future__ import annotations

import textwrap

BANNER = "Generated from {spec}. Do not edit: change the spec and regenerate."


def number(value: float) -> str:
    """A float for comments and JSON: 9 significant digits (stable across platforms)."""
    return f"{value:.9g}"


def int_literal(value: int) -> str:
    """A signed integer literal that is safe in any expression (negatives parenthesised)."""
    return f"({value})" if value < 0 else str(value)


def int32_term(coefficient: int, operand: str) -> str:
    """`coefficient * operand` evaluated in int32_t (operand already int32_t)."""
    return f"({int_literal(coefficient)} * {operand})"


def int16_pair_value(lo: int, hi: int) -> int:
    """The int32_t whose low halfword is `lo` and high halfword is `hi` (two's complement
    int16 each): the packed operand of the Arm DSP dual 16-bit instructions (SMLAD, ...),
    whose bottom half (bits 15..0) is `lo`."""
    for v in (lo, hi):
        if not -32768 <= v <= 32767:
            raise ValueError(f"{v} is not an int16")
    word = (lo & 0xFFFF) | ((hi & 0xFFFF) << 16)
    return word - (1 << 32) if word >= (1 << 31) else word


def int32_literal(value: int) -> str:
    """A signed int32 literal of essential type signed, safe in any expression. INT32_MIN
    has no literal (2147483648 does not fit int32) and is written (-2147483647 - 1)."""
    if not -(1 << 31) <= value < (1 << 31):
        raise ValueError(f"{value} is not an int32")
    return "(-2147483647 - 1)" if value == -(1 << 31) else int_literal(value)


def int16_pair_literal(lo: int, hi: int) -> str:
    """`int16_pair_value(lo, hi)` as an int32_t literal (decimal, signed: an int16x2_t
    argument of the ACLE intrinsics is int32_t, so no signed/unsigned conversion)."""
    return int32_literal(int16_pair_value(lo, hi))


def int_array(ctype: str, name: str, values, per_line: int = 8, static: bool = True, qualifier: str = "") -> str:
    """A constant array definition, aligned, `per_line` values a line; `qualifier` (e.g.
    the fixed-point header's <PREFIX>_ROM) goes before the type."""
    width = max(len(str(v)) for v in values)
    rows = []
    for i in range(0, len(values), per_line):
        rows.append("    " + ", ".join(str(v).rjust(width) for v in values[i:i + per_line]))
    storage = ("static const" if static else "const") + (f" {qualifier}" if qualifier else "")
    return f"{storage} {ctype} {name}[{len(values)}] = {{\n" + ",\n".join(rows) + "\n};\n"


def block_comment(text: str, width: int = 88) -> str:
    """A /* ... */ block; paragraphs separated by blank lines are re-wrapped, lines
    starting with two spaces (tables, formulas) are kept as they are."""
    out = []
    for paragraph in text.strip("\n").split("\n\n"):
        lines = paragraph.split("\n")
        if any(line.startswith("  ") or line.startswith("- ") for line in lines):
            out.extend(lines)
        else:
            out.extend(textwrap.wrap(" ".join(lines), width - 3) or [""])
        out.append("")
    body = "\n".join((" * " + line).rstrip() for line in out[:-1])
    return "/*\n" + body + "\n */\n"


def line_comment(text: str) -> str:
    return f"/* {text} */"


def header(name: str, prefix: str, spec_name: str, doc: str, includes, body: str) -> str:
    """A self-contained header: banner and doc block, include guard, includes, body."""
    guard = f"{prefix}_{name}_H".upper()
    incs = "".join(f"#include {inc}\n" for inc in includes) + ("\n" if includes else "")
    return (
        block_comment(BANNER.format(spec=spec_name) + "\n\n" + doc)
        + f"#ifndef {guard}\n#define {guard}\n\n{incs}{body.rstrip()}\n\n#endif /* {guard} */\n"
    )


def source(spec_name: str, doc: str, includes, body: str) -> str:
    incs = "".join(f"#include {inc}\n" for inc in includes)
    return block_comment(BANNER.format(spec=spec_name) + "\n\n" + doc) + f"\n{incs}\n{body.rstrip()}\n"


def indent(code: str, levels: int = 1) -> str:
    return textwrap.indent(code, "    " * levels)
