"""The report's design-space section (issue 14): it reads the rows the grid runs recorded
(compassgen/verify/grid_results.py) and never runs the grid; without recorded rows it says
how to produce them."""
from __future__ import annotations

from compassgen.report.context import ReportContext
from compassgen.report.full import write_full_report
from compassgen.verify import filter_grid, grid_results

TITLE = "## Design space of the low-pass filters"


def entry(spec, ok=True, constants=96):
    return {"name": spec.name, "index": filter_grid.GRID.index(spec), "ok": ok, "constants": constants,
            "line": f"| {spec.kind} | row of {spec.name} |"}


def test_without_rows_the_section_says_how_to_produce_them(tmp_path):
    text = grid_results.markdown(grid_results.load(tmp_path / "absent.json"))
    assert text.startswith(TITLE) and "Not run" in text
    assert "python -m compassgen.verify.filter_grid" in text and "tests/verify/test_design_space.py" in text


def test_rows_are_merged_by_name_and_shown_in_grid_order(tmp_path):
    path = tmp_path / "results.json"
    first, second = filter_grid.GRID[3], filter_grid.GRID[1]
    grid_results.record(entry(first), len(filter_grid.GRID), path)
    grid_results.record(entry(second, ok=False), len(filter_grid.GRID), path)
    grid_results.record(entry(first, constants=65536), len(filter_grid.GRID), path)  # a later full run
    text = grid_results.markdown(grid_results.load(path))
    lines = text.splitlines()
    rows = [line for line in lines if "row of" in line]
    assert rows == [f"| {second.kind} | row of {second.name} |", f"| {first.kind} | row of {first.name} |"]
    assert lines[lines.index(rows[0]) - 2] == grid_results.HEADER[0]
    assert f"2 of the {len(filter_grid.GRID)} grid specs" in text
    assert "96 or 65536 constants" in text and f"1 failing: {second.name}" in text


def test_the_full_report_carries_the_recorded_rows(designs, tmp_path, monkeypatch):
    monkeypatch.setenv("COMPASSGEN_CACHE", str(tmp_path / "cache"))
    ctx = ReportContext(designs, None, tmp_path / "empty", {})
    md, _ = write_full_report(ctx, [])
    assert TITLE in md.read_text() and "Not run" in md.read_text()
    spec = filter_grid.GRID[0]
    grid_results.record(entry(spec), len(filter_grid.GRID), grid_results.results_path())
    ctx = ReportContext(designs, None, tmp_path / "with_rows", {})
    md, page = write_full_report(ctx, [])
    assert f"row of {spec.name}" in md.read_text() and spec.name in page.read_text()
