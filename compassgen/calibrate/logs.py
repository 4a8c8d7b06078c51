"""Reading magnetometer (or accelerometer: `sensor="accel"`) logs (CSV) for `compassgen
calibrate` and the report.

The delimiter (`,` `;` or tab) is sniffed from the first line; header rows are the
leading rows with a non-numeric cell (several header rows are joined column by column, a
group name carried over the empty cells to its right, so the repoimu layout gives "IMU
Magnetometer X"). Columns come from a column map (`x=NAME,y=NAME[,z=NAME]`, NAME a
header text, case-insensitive, or a 1-based column number) or are detected: the one
column per axis whose header mentions "mag" and the axis letter. Every data line is
checked: a missing, empty, non-numeric or non-finite value in a used column is a bad
line, reported as `file:line: column 'NAME': reason`. Blank lines are counted.
"""
from __future__ import annotations

import itertools
import math
import re
from array import array
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class LogError(ValueError):
    """The log cannot be read as asked; the message names file, line and column."""


@dataclass(frozen=True)
class BadLine:
    line: int
    column: str | None
    reason: str

    def format(self, path) -> str:
        where = f"{path}:{self.line}:"
        return f"{where} column '{self.column}': {self.reason}" if self.column else f"{where} {self.reason}"


@dataclass
class MagLog:
    path: Path
    delimiter: str
    header_lines: int
    columns: dict                      # axis -> (1-based column number, header name)
    data: np.ndarray                   # N x (2 or 3), float64, in file units
    lines: np.ndarray                  # the file line number of each row
    bad: list = field(default_factory=list)
    blank_lines: int = 0


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _sniff_delimiter(first_line: str) -> str:
    counts = {d: first_line.count(d) for d in (";", ",", "\t")}
    best = max(counts, key=counts.get)
    return best if counts[best] else ","


def _header_names(rows: list[list[str]], width: int) -> list[str]:
    names = [""] * width
    for row in rows:
        carried = ""
        for i in range(width):
            cell = row[i].strip() if i < len(row) else ""
            if cell:
                carried = cell
            elif len(rows) > 1 and row is not rows[-1]:
                cell = carried                    # a group name spans the empty cells after it
            names[i] = (names[i] + " " + cell).strip() if cell else names[i]
    return names


def parse_column_map(text: str) -> dict:
    """'x=Magnetometer X (uT),y=...,z=...' or 'x=12,y=13,z=14' -> {axis: spec}."""
    out = {}
    for part in re.split(r",(?=\s*[xyzXYZ]\s*=)", text.strip()):
        if "=" not in part:
            raise LogError(f"--columns: {part!r} is not AXIS=COLUMN (axes x, y, z)")
        axis, _, spec = part.partition("=")
        axis = axis.strip().lower()
        if axis not in ("x", "y", "z"):
            raise LogError(f"--columns: unknown axis {axis!r}; use x, y and z")
        if axis in out:
            raise LogError(f"--columns: axis {axis} given twice")
        out[axis] = spec.strip().strip('"').strip("'")
    if not {"x", "y"} <= out.keys():
        raise LogError("--columns: x and y are required (z for 3-D methods)")
    return out


def _resolve_columns(names: list[str], column_map: dict | None, axes, path, sensor: str = "mag") -> dict:
    resolved = {}
    if column_map:
        for axis in axes:
            if axis not in column_map:
                raise LogError(f"{path}: --columns gives no column for axis {axis}")
            spec = column_map[axis]
            if spec.isdigit():
                idx = int(spec) - 1
                if not 0 <= idx < len(names):
                    raise LogError(f"{path}: --columns {axis}={spec}: the file has {len(names)} columns")
            else:
                hits = [i for i, n in enumerate(names) if n.lower() == spec.lower()]
                if len(hits) != 1:
                    shown = ", ".join(repr(n) for n in names if n)
                    raise LogError(f"{path}: --columns {axis}={spec!r}: "
                                   f"{'no' if not hits else 'more than one'} column has that header "
                                   f"(headers: {shown})")
                idx = hits[0]
            resolved[axis] = (idx + 1, names[idx] or f"column {idx + 1}")
        return resolved
    for axis in axes:
        hits = axis_columns(names, axis, sensor)
        if len(hits) != 1:
            shown = ", ".join(repr(n) for n in names if n)
            found = "no candidate" if not hits else f"{len(hits)} candidates: " + ", ".join(repr(names[i]) for i in hits)
            raise LogError(f"{path}: cannot tell which column is the {SENSOR_NAMES[sensor]} {axis} ({found}; "
                           f"headers: {shown}); "
                           "name them with --columns x=...,y=...,z=...")
        resolved[axis] = (hits[0] + 1, names[hits[0]])
    return resolved


# Header words that name the magnetometer: "mx", "mag_x", "MagX", "m_x", "Magnetometer X
# (uT)", "IMU Magnetometer X", "compass_x"; plain "x" / "y" / "z" count when no column
# names the magnetometer.
_MAG_WORDS = ("m", "mag", "magn", "magnetometer", "magnetic", "compass")
# ... and the accelerometer: "ax", "acc_x", "AccelX", "Accelerometer X (g)", "IMU Accelerometer X".
_ACCEL_WORDS = ("a", "acc", "accel", "accelerometer", "acceleration")
SENSOR_WORDS = {"mag": (_MAG_WORDS, "mag"), "accel": (_ACCEL_WORDS, "acc")}
SENSOR_NAMES = {"mag": "magnetometer", "accel": "accelerometer"}


def header_words(name: str) -> list[str]:
    """Lower-case words of a header: units in (...) or [...] dropped, split at anything
    that is not a letter or digit and at camelCase boundaries ("MagX" -> mag, x)."""
    name = re.sub(r"[(\[].*?[)\]]", " ", name)
    name = re.sub(r"([a-z])([A-Z])", r"\1 \2", name)
    return [w for w in re.split(r"[^a-z0-9]+", name.lower()) if w]


def axis_columns(names: list[str], axis: str, sensor: str = "mag") -> list[int]:
    """Indices of the columns that name the sensor's `axis`."""
    sensor_words, stem = SENSOR_WORDS[sensor]

    def names_sensor_axis(words: list[str]) -> bool:
        if "".join(words) in {w + axis for w in sensor_words}:
            return True
        return axis in words and any(w.startswith(stem) for w in words)

    words = [header_words(n) for n in names]
    hits = [i for i, w in enumerate(words) if names_sensor_axis(w)]
    return hits or [i for i, w in enumerate(words) if w == [axis]]


def read_log(path, column_map: dict | None = None, axes=("x", "y", "z"), delimiter: str | None = None,
             header_rows: int | None = None, skip_bad: bool = False, sensor: str = "mag") -> MagLog:
    """Read the sensor's columns of a CSV log (see the module doc), streaming: the file
    is read a line at a time and only the used columns are kept (8 bytes a value and 8 a
    line number), so memory does not grow with the file's other columns or its text."""
    path = Path(path)
    with path.open(encoding="utf-8-sig", errors="replace", newline="") as stream:
        lines = (line.rstrip("\r\n") for line in stream)
        first = next(lines, None)
        if first is None:
            raise LogError(f"{path}: the file is empty")
        delim = delimiter or _sniff_delimiter(first)
        header, data_first = _read_header(itertools.chain([first], lines), delim, header_rows)
        if data_first is None:
            raise LogError(f"{path}: no data lines after {len(header)} header line(s) (no line has numbers in "
                           f"every field when split at {delim!r}: is that the file's delimiter? see --delimiter)")
        number, cells = data_first
        width = max([len(c) for c in header] + [len(cells)])
        names = _header_names(header, width) if header else [""] * width
        if not header and not column_map:
            raise LogError(f"{path}: no header row: name the columns by number with --columns x=1,y=2,z=3")
        columns = _resolve_columns(names, column_map, axes, path, sensor)
        used = [columns[axis] for axis in axes]
        values, line_numbers, bad, blank = array("d"), array("q"), [], 0
        for number, line in enumerate(itertools.chain([delim.join(cells)], lines), start=number):
            cells = line.split(delim)
            if not "".join(cells).strip():
                blank += 1
                continue
            row, problems = _parse_row(number, cells, used)
            if problems:
                bad.extend(problems)
            else:
                values.extend(row)
                line_numbers.append(number)
    if bad and not skip_bad:
        shown = "\n".join(b.format(path) for b in bad)
        raise LogError(f"{path}: {len(bad)} bad value(s) in {len({b.line for b in bad})} line(s) "
                       f"(use --skip-bad-lines to leave those lines out):\n{shown}")
    data = np.frombuffer(values, dtype=np.float64).reshape(-1, len(axes)).copy()
    return MagLog(path, delim, len(header), columns, data, np.frombuffer(line_numbers, dtype=np.int64).copy(),
                  bad, blank)


def _read_header(lines, delim: str, header_rows: int | None):
    """(header rows as cell lists, (line number, cells) of the first data line or None).
    Without header_rows: the leading rows that have a non-numeric cell."""
    header = []
    for number, line in enumerate(lines, start=1):
        cells = line.split(delim)
        is_header = (len(header) < header_rows if header_rows is not None
                     else any(c.strip() and not _is_number(c.strip()) for c in cells))
        if not is_header:
            return header, (number, cells)
        header.append(cells)
    return header, None


def _parse_row(number: int, cells: list[str], used) -> tuple[list[float], list[BadLine]]:
    values, problems = [], []
    for col, name in used:
        if col > len(cells):
            problems.append(BadLine(number, name, f"missing (the line has {len(cells)} fields)"))
            continue
        cell = cells[col - 1].strip()
        if not cell:
            problems.append(BadLine(number, name, "empty"))
            continue
        try:
            value = float(cell)
        except ValueError:
            problems.append(BadLine(number, name, f"not a number: {cell!r}"))
            continue
        if not math.isfinite(value):
            problems.append(BadLine(number, name, f"not finite: {cell!r}"))
            continue
        values.append(value)
    return values, problems
