"""The filter report sections (compassgen/report/filters.py): figures, the manifest's
bounds and figures of merit, the measured errors (tests/verify/test_measure.py checks
those numbers against the bounds), determinism, and a report without a library."""
from __future__ import annotations

import json

import pytest

from compassgen.codegen import cfmt
from compassgen.kernels import REGISTRY
from compassgen.report.context import ReportContext
from compassgen.report.filters import fir_section, iir_section
from compassgen.report.full import write_kernel_report

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
# The families whose report section is a filter section (response and error figures).
KERNELS = tuple(f.name for f in REGISTRY if f.report in (fir_section, iir_section))
SECTIONS = {f.name: f.report for f in REGISTRY}


def write_report(designs, library, out_dir, measured=None):
    """report.md with the filter kernels' sections only."""
    ctx = ReportContext(designs, library, out_dir, measured or {})
    return write_kernel_report(ctx, [(k, SECTIONS[k]) for k in KERNELS])


@pytest.fixture(scope="module")
def report(designs, library, measured, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    path = write_report(designs, library, out, measured)
    return path


@pytest.fixture(scope="module")
def manifest(library):
    return json.loads((library.directory / "manifest.json").read_text())


# --- files ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", [f"{k}_{what}.png" for k in KERNELS for what in ("response", "error")])
def test_png_written_and_valid(report, name):
    path = report.parent / name
    assert path.exists(), name
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 30_000, f"{name} is suspiciously small ({len(data)} bytes)"
    # IHDR: width and height of a readable figure
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width >= 1000 and height >= 450


def test_report_path_and_name(report):
    assert report.name == "report.md" and report.exists()


def test_report_names_kernels_and_links_figures(report):
    text = report.read_text()
    for kind in KERNELS:
        assert f"## {kind}: `lc_{kind}`" in text
        assert f"]({kind}_response.png)" in text
        assert f"]({kind}_error.png)" in text
    assert "Manifest bounds: equal to the design's." in text
    assert "differ" not in text


def test_report_has_manifest_bounds_and_figures(report, manifest):
    text = report.read_text()
    for kind in KERNELS:
        entry = manifest["kernels"][kind]
        for value in (entry["error_bound_lsb"], *entry["error_bound_terms_lsb"].values()):
            assert cfmt.number(value) in text, (kind, value)
        assert f"| State bytes | {entry['state_bytes']} (compiled sizeof: {entry['state_bytes']}) |" in text
        for label in ("float", "q15"):
            figures = entry["figures"][label]
            assert f"{figures['passband_ripple_db']:.4f}" in text
            assert f"{figures['stopband_attenuation_db']:.3f}" in text
    iir = manifest["kernels"]["iir"]
    assert cfmt.number(iir["noise_rms_lsb"]) in text
    assert "free of zero-input limit cycles" in text
    for s in iir["fixed_point"]["sections"]:
        assert s["state_quantiser"] in text
    assert f"{manifest['kernels']['fir']['fixed_point']['overflow_margin_bits']:.4f}" in text


def test_report_lists_measured_errors(report, measured):
    text = report.read_text()
    for kind in KERNELS:
        for name, stats in measured[kind].items():
            if isinstance(stats, dict):
                assert f"| `{name}` | {stats['samples']} | {stats['max_abs_error_lsb']:.4f} |" in text


def test_report_is_deterministic_and_leaves_other_files(designs, library, measured, report, tmp_path):
    (tmp_path / "notes.txt").write_text("not the report's")
    again = write_report(designs, library, tmp_path, measured)
    assert again.read_text() == report.read_text()
    assert (tmp_path / "notes.txt").read_text() == "not the report's"
    assert str(tmp_path) not in again.read_text()


def test_report_without_library(designs, tmp_path):
    path = write_report(designs, None, tmp_path / "new" / "dir")
    names = sorted(p.name for p in path.parent.iterdir())
    assert names == ["fir_response.png", "iir_response.png", "report.md"]
    text = path.read_text()
    assert "Not measured" in text and "No built library" in text
    assert cfmt.number(designs.fir.error_bound_lsb) in text
