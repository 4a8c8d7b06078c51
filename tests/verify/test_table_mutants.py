"""The table fast path of `compassgen mutants` (compassgen/verify/table_mutants.py): which
mutants take it, that the element it patches is the one the library reads, and a run
through it whose kills the ordinary way confirms."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from compassgen.design.declination import POSITION_SCALE
from compassgen.verify.mutate import find_mutants
from compassgen.verify.table_mutants import MIN_ENTRIES, table_addresses, table_mutant, tables
from tests.helpers import ctools

# A table one entry larger than the fast path's threshold (negative, zero and full-scale
# entries among its values), a small one, and a constant in code.
VALUES = [((-1) ** k) * (k * 257 % 32768) for k in range(MIN_ENTRIES + 1)]
VALUES[3], VALUES[4], VALUES[5] = 32767, 0, -32768
SOURCE = (
    "static const LC_ROM int16_t big[%d] = {\n    %s\n};\n" % (len(VALUES), ", ".join(str(v) for v in VALUES))
    + "static const uint8_t small[3] = { 1u, 2u, 3u };\n"
    + "int32_t f(uint32_t i) { return (int32_t)big[i] + (int32_t)small[i % 3u] + 5; }\n")


def test_the_tables_of_a_file_and_their_values():
    found = {t.name: t for t in tables(SOURCE)}
    assert list(found) == ["big", "small"]
    assert found["big"].values == tuple(VALUES) and found["big"].ctype == "int16_t"
    assert found["small"].values == (1, 2, 3) and found["small"].dtype == np.uint8
    assert found["big"].image() == np.asarray(VALUES, dtype=np.int16).tobytes()


def test_which_mutants_take_the_fast_path_and_what_they_change():
    file_tables = tables(SOURCE)
    taken = {}
    for m in find_mutants("x.c", SOURCE):
        t = table_mutant(m, file_tables)
        if t is None:
            continue
        assert t.table.name == "big" and m.operator == "constant"
        taken.setdefault(t.index, []).append(t.value)
    # every entry of the big table, each +-1 in value (a literal after a minus moves the
    # other way), except beyond the type (32767 + 1; -32768 - 1) and below a literal of 0
    want = {k: sorted(v + d for d in (1, -1) if -32768 <= v + d <= 32767 and not (v == 0 and d == -1))
            for k, v in enumerate(VALUES)}
    assert {k: sorted(v) for k, v in taken.items()} == want


def test_the_patched_entry_is_what_the_library_reads(library, library_dir, designs):
    """The declination node at row 3, column 10, patched in this process's library: the
    lookup at the node gives the patched value, and the original once restored."""
    text = (library_dir / "src" / "lc_wmm_table.c").read_text()
    table = next(t for t in tables(text) if t.name.endswith("_declination"))
    design = designs.wmm_table
    assert table.values == tuple(design.declination)
    row, col = 3, 10
    index = row * design.cols + col
    lat = (design.south_mdeg + row * design.spacing_mdeg) * (POSITION_SCALE // 1000)
    lon = (-180_000 + col * design.spacing_mdeg) * (POSITION_SCALE // 1000)
    original = library.wmm_table(lat, lon)["declination"]
    assert original == design.declination[index]
    addresses = table_addresses(table)
    assert addresses
    new = np.asarray([original + 1], dtype=np.int16).tobytes()
    fd = os.open("/proc/self/mem", os.O_RDWR)
    try:
        for address in addresses:
            os.pwrite(fd, new, address + 2 * index)
        assert library.wmm_table(lat, lon)["declination"] == original + 1
    finally:
        for address in addresses:
            os.pwrite(fd, table.image()[2 * index:2 * index + 2], address + 2 * index)
        os.close(fd)
    assert library.wmm_table(lat, lon)["declination"] == original


def test_a_run_through_the_fast_path_is_confirmed_the_ordinary_way(tmp_path):
    """Two mutants of the WMM declination table: the fast path kills them, and (two per
    table are drawn for the check) the compiled mutants are killed too."""
    for tool in ("gcc", "arm-none-eabi-gcc"):
        ctools.require_tool(tool)
    text = (ctools.LIBCOMPASS / "src" / "lc_wmm_table.c").read_text()
    file_tables = tables(text)
    found = [table_mutant(m, file_tables) for m in find_mutants("lc_wmm_table.c", text)]
    declination = [t.mutant for t in found if t is not None and t.table.name.endswith("_declination")]
    chosen = [declination[0], declination[len(declination) // 2]]
    argv = [sys.executable, "-m", "compassgen.cli", "mutants", "--file", "lc_wmm_table.c",
            *[a for m in chosen for a in ("--only", m.id)], "--no-sanitize", "--out", str(tmp_path / "out")]
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=ctools.REPO, timeout=900,
                          env=dict(os.environ, COMPASSGEN_CACHE=str(tmp_path / "cache")))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "table fast path: 2 mutants of constant tables in 1 batches" in proc.stderr + proc.stdout
    verdicts = json.loads((tmp_path / "out" / "mutants.json").read_text())["mutants"]
    assert sorted(v["id"] for v in verdicts) == sorted(m.id for m in chosen)
    assert all(v["status"] == "killed" for v in verdicts), verdicts
    assert all(v["detail"].endswith("the table fast path killed it too") for v in verdicts)
