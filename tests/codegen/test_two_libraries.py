"""Two generated libraries with different prefixes (the committed `lc` and an `acme`
variant) build side by side into one Cortex-M3 image, through their Make snippets and
through their CMake targets; the library's C standard does not leak into the firmware's
own files (main.c uses GNU `asm volatile`, which -std=c99 rejects)."""
from __future__ import annotations

import shutil
import subprocess
import textwrap

import pytest

from tests.helpers import ctools
from compassgen.codegen.generate import write_library
from compassgen.design.spec import parse_spec, spec_to_dict
from compassgen.design.spec_templates import THESIS
from compassgen.pipeline import design_library, emit_library

MAIN_C = textwrap.dedent("""\
    #include "lc_fir.h"
    #include "lc_fixed.h"
    #include "acme_fir.h"
    #include "acme_compass.h"

    int main(void);
    int main(void)
    {
        lc_fir_state_t a;
        acme_fir_state_t b;
        acme_compass_state_t c;
        lc_fir_init(&a);
        acme_fir_init(&b);
        acme_compass_init(&c);
        asm volatile("nop");   /* GNU C: compiles only without -std=c99 */
        return (int)lc_fir_step(&a, 100) + (int)acme_fir_step(&b, 100) + (int)lc_spec_sha256()[0];
    }
""")


@pytest.fixture(scope="module")
def two_libraries(tmp_path_factory):
    ctools.require_tool("arm-none-eabi-gcc")
    root = tmp_path_factory.mktemp("two")
    shutil.copytree(ctools.REPO / "libcompass", root / "lc")
    data = {**THESIS.values, "library": {"prefix": "acme"}}
    spec = parse_spec(data, source="acme")
    write_library(emit_library(design_library(spec), spec_to_dict(spec), "acme.toml"), root / "acme")
    (root / "main.c").write_text(MAIN_C)
    return root


def test_make_route_links_both(two_libraries):
    root = two_libraries
    (root / "Makefile").write_text(textwrap.dedent("""\
        include lc/sources.mk
        include acme/sources.mk
        CC := arm-none-eabi-gcc
        CFLAGS := -mcpu=cortex-m3 -mthumb -O2 -Wall -Wextra -Werror $(addprefix -I,$(LC_INCLUDES) $(ACME_INCLUDES))
        OBJDIR := obj
        SRCS := main.c $(LC_SOURCES) $(ACME_SOURCES)
        OBJS := $(patsubst %.c,$(OBJDIR)/%.o,$(notdir $(SRCS)))
        vpath %.c . lc/src acme/src
        # each library's C standard for its own objects only
        $(patsubst %.c,$(OBJDIR)/%.o,$(notdir $(LC_SOURCES))): CFLAGS += $(LC_CFLAGS)
        $(patsubst %.c,$(OBJDIR)/%.o,$(notdir $(ACME_SOURCES))): CFLAGS += $(ACME_CFLAGS)
        fw.elf: $(OBJS)
        \t$(CC) -mcpu=cortex-m3 -mthumb --specs=nosys.specs $(OBJS) -o $@
        $(OBJDIR)/%.o: %.c
        \t@mkdir -p $(OBJDIR)
        \t$(CC) $(CFLAGS) -c $< -o $@
    """))
    proc = subprocess.run(["make", "-s", "fw.elf"], cwd=root, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    symbols = subprocess.run(["arm-none-eabi-nm", "fw.elf"], cwd=root, capture_output=True, text=True).stdout
    assert " T lc_fir_step" in symbols and " T acme_fir_step" in symbols and " T acme_compass_init" in symbols


def test_cmake_route_links_both(two_libraries):
    ctools.require_tool("cmake")
    root = two_libraries
    (root / "CMakeLists.txt").write_text(textwrap.dedent("""\
        cmake_minimum_required(VERSION 3.13)
        project(two_libraries LANGUAGES C)
        add_subdirectory(lc)
        add_subdirectory(acme)
        add_executable(fw main.c)
        target_compile_options(fw PRIVATE -Wall -Wextra -Werror)
        target_link_options(fw PRIVATE --specs=nosys.specs)
        target_link_libraries(fw PRIVATE lc::compass acme::compass)
    """))
    build = root / "build"
    configure = subprocess.run(["cmake", "-S", str(root), "-B", str(build),
                                f"-DCMAKE_TOOLCHAIN_FILE={root / 'lc' / 'cmake' / 'arm-none-eabi.cmake'}"],
                               capture_output=True, text=True)
    assert configure.returncode == 0, configure.stdout + configure.stderr
    proc = subprocess.run(["cmake", "--build", str(build)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (build / "lc" / "liblc_compass.a").exists() and (build / "acme" / "libacme_compass.a").exists()
    symbols = subprocess.run(["arm-none-eabi-nm", str(build / "fw")], capture_output=True, text=True).stdout
    assert " T lc_fir_step" in symbols and " T acme_fir_step" in symbols
