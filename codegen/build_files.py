"""Build files shipped with the generated library, for firmware projects:

  CMakeLists.txt            `add_subdirectory(<library>)` gives a static library target
                            `<prefix>_compass` (alias `<prefix>::compass`), C99 for its own
                            sources only, include/ public.
  sources.mk                plain Make: <PREFIX>_SOURCES, <PREFIX>_INCLUDES, <PREFIX>_CFLAGS
                            (the C standard, for the library's objects only).

The C standard is the target's (design/target.py): C99, or GNU99 for AVR, where avr-gcc
needs GNU C for the `__flash` address space that keeps the constant tables in program
memory (the sources themselves are strict C99 either way).
  cmake/arm-none-eabi.cmake a toolchain file for Cortex-M with arm-none-eabi-gcc.

Names derive from the prefix, so two libraries with different prefixes build side by side
in one firmware. The build files list exactly the manifest's "sources" (templates:
CMakeLists.txt.in, sources.mk.in, arm-none-eabi.cmake.in) and set no optimisation,
warning or target flags: the firmware's toolchain and flags apply. Output is a pure
function of the prefix and the source list (stable bytes, CI compares them)."""
from __future__ import annotations

from . import cfmt
from .render import render


C_STANDARDS = {"c99": ("99", "OFF"), "gnu99": ("99", "ON")}   # -std -> CMake C_STANDARD, C_EXTENSIONS


def emit_cmake(prefix: str, sources: list[str], spec_name: str, c_standard: str = "c99") -> str:
    standard, extensions = C_STANDARDS[c_standard]
    return render("CMakeLists.txt.in", prefix=prefix, banner=cfmt.BANNER.format(spec=spec_name),
                  sources=sorted(sources), c_standard=standard, c_extensions=extensions)


def emit_make(prefix: str, sources: list[str], spec_name: str, c_standard: str = "c99") -> str:
    # one source a line, each but the last continued with a backslash
    listed = " \\\n".join(f"$({prefix.upper()}_DIR)/{path}" for path in sorted(sources))
    return render("sources.mk.in", prefix=prefix, banner=cfmt.BANNER.format(spec=spec_name), sources=listed,
                  c_standard=c_standard)


def emit_build_files(prefix: str, sources: list[str], spec_name: str, c_standard: str = "c99") -> dict[str, str]:
    """{relative path: text} of the build files for the given src/ paths, the library's
    own objects compiled as `c_standard` (a key of C_STANDARDS)."""
    return {
        "CMakeLists.txt": emit_cmake(prefix, sources, spec_name, c_standard),
        "sources.mk": emit_make(prefix, sources, spec_name, c_standard),
        "cmake/arm-none-eabi.cmake": render("arm-none-eabi.cmake.in", banner=cfmt.BANNER.format(spec=spec_name)),
    }
