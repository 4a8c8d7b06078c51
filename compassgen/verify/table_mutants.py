"""The table fast path of a mutation run: mutants of one entry of a constant table, judged
on one loaded library with that entry changed in memory.

A constant mutant inside the initializer of a `static const` integer table changes nothing
but one element of read-only data: the code, and every other byte of the library, stay the
original's. So instead of compiling a library per mutant (16 000 of them in the WMM
tables), one forked child loads the original library once and, for each test of the
kernel's subset (quickest first) and each mutant not yet killed, writes the mutated
value over the element in the process's copy of the library (/proc/self/mem: the
mapping is private, the file is untouched), calls the test function with its fixtures,
and puts the original value back. A mutant is killed when one of the subset's tests fails
on it; every other one goes the ordinary way (compiled, every test run), so the fast path
decides only kills, never survival or equivalence.

It is checked three ways: the table's bytes occur exactly once in each loaded library
(else the mutant goes the ordinary way); each test runs once more unpatched after its
loop and must pass as in the baseline (else the batch's kills are dropped); and a seeded
sample of the fast path's kills, two per table, is also run the ordinary way, where it must
be killed too (else the run reports an error).

Only tables of at least MIN_ENTRIES elements take the fast path: the node and coefficient
tables (the WMM grid, the atan2 table), where the cost is. The small ones (at most 105
entries in this library) are index and exponent tables among others, and a changed index
can read or write out of bounds, which the shared test process must not risk."""
from __future__ import annotations

import inspect
import os
import re
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from .mutate import Mutant, tokenize

MIN_ENTRIES = 128
_DECLARATION = re.compile(r"static\s+const\s+(?:LC_ROM\s+)?(?P<type>u?int(?:8|16|32)_t)\s+(?P<name>\w+)"
                          r"(?P<dims>(?:\[\d+\])+)\s*=\s*\{")
_LITERAL = re.compile(r"(?P<digits>0[xX][0-9A-Fa-f]+|[0-9]+)[uUlL]*$")
_LIBRARY_FILE = re.compile(r"/_libcompass_[^/]*\.so$")


@dataclass(frozen=True)
class Table:
    name: str
    ctype: str                       # int16_t, uint8_t, ...
    values: tuple[int, ...]          # the elements in memory order
    spans: tuple[tuple[int, int], ...]   # each element's literal [start, end) in the file text
    signs: tuple[int, ...]           # -1 where the literal follows a unary minus

    @property
    def dtype(self) -> np.dtype:
        return np.dtype(self.ctype.removesuffix("_t"))

    def image(self, values=None) -> bytes:
        """The table's bytes as the compiler lays them out (native order, no padding)."""
        return np.asarray(self.values if values is None else values, dtype=self.dtype).tobytes()


@dataclass(frozen=True)
class TableMutant:
    mutant: Mutant
    table: Table
    index: int                       # the element changed
    value: int                       # its mutated value


def tables(text: str) -> list[Table]:
    """The `static const` integer tables of a C file with every element a literal."""
    tokens = tokenize(text)
    found = []
    for match in _DECLARATION.finditer(text):
        size = int(np.prod([int(d) for d in re.findall(r"\d+", match["dims"])]))
        first = next(i for i, t in enumerate(tokens) if t.start >= match.end())
        values, spans, signs = [], [], []
        depth, i = 1, first
        while depth > 0 and i < len(tokens):
            t = tokens[i]
            depth += {"{": 1, "}": -1}.get(t.text, 0) if t.kind == "punct" else 0
            if t.kind == "number":
                literal = _LITERAL.match(t.text)
                if literal is None:
                    break
                sign = -1 if tokens[i - 1].text == "-" else 1
                values.append(sign * int(literal["digits"], 0))
                spans.append((t.start, t.start + len(t.text)))
                signs.append(sign)
            elif t.kind == "ident":
                break                # a named constant: not a plain table
            i += 1
        if depth == 0 and len(values) == size:
            found.append(Table(match["name"], match["type"], tuple(values), tuple(spans), tuple(signs)))
    return found


def table_mutant(m: Mutant, file_tables: list[Table]) -> TableMutant | None:
    """The table entry the mutant changes, if it takes the fast path: a constant mutant of
    an element of a table of at least MIN_ENTRIES, its new value within the element type."""
    if m.operator != "constant":
        return None
    for table in file_tables:
        if len(table.values) < MIN_ENTRIES:
            continue
        for index, (start, end) in enumerate(table.spans):
            if (start, end) == (m.start, m.end):
                value = table.signs[index] * int(_LITERAL.match(m.replacement)["digits"], 0)
                info = np.iinfo(table.dtype)
                return TableMutant(m, table, index, value) if info.min <= value <= info.max else None
    return None


def _library_regions() -> dict[str, list[tuple[int, int]]]:
    """{path: readable address ranges} of the libcompass extension modules mapped here."""
    regions: dict[str, list[tuple[int, int]]] = {}
    for line in Path("/proc/self/maps").read_text().splitlines():
        parts = line.split(maxsplit=5)
        if len(parts) == 6 and parts[1].startswith("r") and _LIBRARY_FILE.search(parts[5]):
            start, end = (int(x, 16) for x in parts[0].split("-"))
            regions.setdefault(parts[5], []).append((start, end))
    return regions


def _where(error: BaseException, item) -> str:
    """`test_x.py:84: AssertionError`: the test's line that raised, as pytest reports it."""
    frames = [f for f in traceback.extract_tb(error.__traceback__) if Path(f.filename) == Path(item.path)]
    at = f"{item.nodeid.split('::')[0]}:{frames[-1].lineno}: " if frames else ""
    return at + type(error).__name__


def _fresh_fixtures(item) -> list[str]:
    """The function-scoped fixtures a test requests (its parameters aside): pytest makes
    them anew for each call, a loop would reuse one (a setter's state, say)."""
    params = getattr(getattr(item, "callspec", None), "params", {})
    return [name for name, defs in item._fixtureinfo.name2fixturedefs.items()   # pytest's own record
            if name not in params and any(d.scope == "function" for d in defs)]


def table_addresses(table: Table) -> list[int]:
    """Where the table lies in each loaded libcompass module (libraries that do not hold it
    exactly once are left out: they are not this library)."""
    image = table.image()
    found = []
    with open("/proc/self/mem", "rb", buffering=0) as memory:
        for ranges in _library_regions().values():
            hits = []
            for start, end in ranges:
                memory.seek(start)
                data = memory.read(end - start)
                at = data.find(image)
                while at >= 0:
                    hits.append(start + at)
                    at = data.find(image, at + 1)
            if len(hits) == 1:
                found.append(hits[0])
    return found


@dataclass
class PatchLoop:
    """A pytest plugin for the forked child: before pytest calls a test, the test runs once
    per live mutant with the mutant's element written into every loaded copy of its
    table. kills: mutant id -> (node id, the error's last line)."""

    mutants: list[TableMutant]
    kills: dict = field(default_factory=dict)
    disturbed: list = field(default_factory=list)    # tests that failed unpatched after their loop
    unlocated: set = field(default_factory=set)      # tables not found in any loaded library

    @pytest.hookimpl(tryfirst=True)
    def pytest_pyfunc_call(self, pyfuncitem):
        live = [t for t in self.mutants if t.mutant.id not in self.kills]
        if not live or _fresh_fixtures(pyfuncitem):
            return None
        names = inspect.signature(pyfuncitem.obj).parameters
        args = {name: pyfuncitem.funcargs[name] for name in names if name in pyfuncitem.funcargs}
        addresses = {}
        fd = os.open("/proc/self/mem", os.O_RDWR)
        try:
            for t in live:
                if t.table.name not in addresses:
                    addresses[t.table.name] = table_addresses(t.table)
                    if not addresses[t.table.name]:
                        self.unlocated.add(t.table.name)
                if addresses[t.table.name]:
                    self._try(pyfuncitem, args, t, addresses[t.table.name], fd)
        finally:
            os.close(fd)
        return None                  # pytest now calls the test unpatched, as the baseline did

    def _try(self, item, args, t: TableMutant, addresses: list[int], fd: int) -> None:
        size = t.table.dtype.itemsize
        new = np.asarray([t.value], dtype=t.table.dtype).tobytes()
        old = t.table.image()[t.index * size:(t.index + 1) * size]
        for address in addresses:
            os.pwrite(fd, new, address + t.index * size)
        try:
            item.obj(**args)
        except pytest.skip.Exception:
            pass
        except (Exception, pytest.fail.Exception) as error:   # noqa: BLE001 - any failure kills
            self.kills[t.mutant.id] = (item.nodeid, _where(error, item))
        finally:
            for address in addresses:
                os.pwrite(fd, old, address + t.index * size)

    def pytest_runtest_logreport(self, report):
        if report.failed:
            self.disturbed.append(report.nodeid)

    def results(self) -> dict:
        return {"kills": self.kills, "disturbed": self.disturbed, "unlocated": sorted(self.unlocated)}
