"""Generated state structs as bytes with named fields, for the tests and the equivalence
checks (verify/equivalents.py) that set what the bindings do not expose (corrupted states,
canaries).

The bindings declare the state structs opaque (`typedef struct { ...; } T;`), so a field's
place is read from the struct's definition in the generated header (integer members and
arrays sized by the header's macros), laid out with natural alignment, and checked against
the compiler's sizeof before anything is read or written."""
from __future__ import annotations

import re

import numpy as np

_MEMBER = re.compile(r"^\s*(u?int(?:8|16|32|64))_t\s+(\w+)(?:\[([^\]]+)\])?;\s*(?:/\*.*\*/)?\s*$")
_DEFINE = re.compile(r"^#define\s+(\w+)\s+\(?(-?\d+)[uUlL]*\)?\s*$", re.M)


def _count(expression: str | None, macros: dict[str, int]) -> int:
    if expression is None:
        return 1
    total = 1
    for factor in expression.split("*"):
        factor = factor.strip().rstrip("uU")
        total *= macros[factor] if factor in macros else int(factor)
    return total


def struct_layout(header_text: str, type_name: str) -> tuple[np.dtype, int]:
    """The numpy dtype of struct `type_name` (fields at their offsets) and its size."""
    macros = {name: int(value) for name, value in _DEFINE.findall(header_text)}
    body = re.search(r"typedef struct \{\n([^}]*?)\n\} " + re.escape(type_name) + ";", header_text)
    if body is None:
        raise ValueError(f"no definition of {type_name}")
    names, formats, offsets, offset, align = [], [], [], 0, 1
    for line in body.group(1).splitlines():
        match = _MEMBER.match(line)
        if match is None:
            raise ValueError(f"{type_name}: not an integer member: {line.strip()}")
        base, name, size = match.groups()
        scalar = np.dtype(base)
        count = _count(size, macros)
        offset = -(-offset // scalar.itemsize) * scalar.itemsize
        names.append(name)
        formats.append((scalar, (count,)) if size is not None else scalar)
        offsets.append(offset)
        offset += scalar.itemsize * count
        align = max(align, scalar.itemsize)
    size = -(-offset // align) * align
    return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": size}), size


class StateBuffer:
    """A state struct of a generated kernel in a larger buffer: `canary` bytes of a known
    pattern after it, fields readable and writable by name."""

    PATTERN = 0xA5

    def __init__(self, ffi, type_name: str, header_text: str | None = None, canary: int = 64):
        """Without header_text the struct stays opaque: only its canary is checked."""
        self.ffi = ffi
        self.dtype, self.size = (struct_layout(header_text, type_name) if header_text is not None
                                 else (None, ffi.sizeof(type_name)))
        if self.size != ffi.sizeof(type_name):
            raise ValueError(f"{type_name}: the header's layout has {self.size} bytes, the compiler's {ffi.sizeof(type_name)}")
        self.canary = canary
        self.raw = ffi.new("uint8_t[]", self.size + canary)
        ffi.memmove(self.raw, bytes([self.PATTERN]) * (self.size + canary), self.size + canary)
        self.pointer = ffi.cast(f"{type_name} *", self.raw)

    @property
    def fields(self) -> np.ndarray:
        """The struct as a writable numpy record (a view of the buffer)."""
        return np.frombuffer(self.ffi.buffer(self.raw, self.size), dtype=self.dtype)[0]

    def canary_intact(self) -> bool:
        tail = bytes(self.ffi.buffer(self.raw + self.size, self.canary))
        return tail == bytes([self.PATTERN]) * self.canary
