"""The cycle budget (benchmarks/budget.py, codegen/cycle_budget.py): the table rendered
from benchmark results, the CPU load arithmetic, and the manifest entry keyed by the
spec and sources digests (embedded only for the library it was measured on)."""
from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

from benchmarks import budget as B
from compassgen.codegen.cycle_budget import library_sources_sha256, manifest_entry, markdown, sources_sha256
from compassgen.codegen.generate import assemble_library, spec_sha256, write_library

REPO = Path(__file__).resolve().parents[2]


def _row(function, config, instr, cycles, kind="compass", library="libcompass", mode="block64"):
    return {"function": function, "kind": kind, "config": config, "library": library, "mode": mode,
            "instructions_per_sample": instr, "cycles_per_sample": cycles, "cycles_lo_per_sample": cycles - 1}


def _manifest(clock=72_000_000, rate=200.0):
    return {"spec": {"sampling": {"rate_hz": rate}}, "target": {"clock_hz": clock},
            "kernels": {"fir": {}, "compass": {}}, "spec_sha256": "ab" * 32}


def test_cpu_load_is_cycles_times_rate_over_clock():
    # 2712 cycles a sample at 200 Hz on 72 MHz: 542400 of 72e6 cycles a second
    expected = Fraction(2712 * 200, 72_000_000) * 100
    assert abs(B.cpu_load_percent(2712, 200.0, 72_000_000) - float(expected)) < 1e-12
    assert B.cpu_load_percent(1000, 200.0, None) is None


def test_build_takes_our_block64_rows_in_manifest_order(tmp_path):
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "a.c").write_text("int a;\n")
    result = {"compiler": "gcc x", "rows": [
        _row("lc_compass_step", "M3-Os", 1900, 2900.0), _row("lc_compass_step", "M3-O2", 1800, 2700.0),
        _row("lc_fir", "M3-O2", 67.4, 90.9, kind="fir"),
        _row("lc_fir", "M3-O2", 76, 119, kind="fir", mode="block1"),            # not block 64
        _row("arm_fir_q15", "M3-O2", 130, 166, kind="fir", library="CMSIS-DSP")]}  # not ours
    budget = B.build(result, _manifest(), tmp_path)
    assert [(r["function"], r["config"]) for r in budget["rows"]] == [
        ("lc_fir", "M3-O2"), ("lc_compass_step", "M3-O2"), ("lc_compass_step", "M3-Os")]
    step = budget["rows"][1]
    assert step["instructions"] == 1800 and step["cycles"] == 2700.0
    assert step["load_percent"] == 0.75          # 2700 * 200 / 72e6 = 0.0075
    assert budget["sources_sha256"] == library_sources_sha256(tmp_path)
    assert budget["spec_sha256"] == "ab" * 32 and budget["clock_hz"] == 72_000_000


def test_markdown_has_cycles_instructions_and_load_per_config(tmp_path):
    result = {"compiler": "gcc", "rows": [_row("lc_compass_step", "M3-O2", 1800, 2700.0),
                                          _row("lc_compass_step", "M4-O2", 1700, 2500.0)]}
    lines = markdown(B.build(result, _manifest(), tmp_path))
    assert "200 Hz on a 72 MHz clock" in lines[0]
    assert lines[2] == "| kernel | M3-O2 | M4-O2 |"
    assert lines[4] == "| lc_compass_step | 2700 · 1800 · 0.75 % | 2500 · 1700 · 0.69 % |"
    no_clock = markdown(B.build(result, _manifest(clock=None), tmp_path))
    assert "no CPU load" in no_clock[0] and no_clock[4] == "| lc_compass_step | 2700 · 1800 | 2500 · 1700 |"
    assert markdown({"measured": False, "note": "not measured"}) == ["not measured"]


def test_the_entry_is_embedded_only_for_the_library_it_was_measured_on():
    files = assemble_library("lc", [], {"x": 1}, "spec", "0")
    manifest = json.loads(files["manifest.json"])
    assert manifest["cycle_budget"]["measured"] is False
    budget = {"spec_sha256": spec_sha256({"x": 1}), "sources_sha256": sources_sha256(files), "rows": [1]}
    embedded = json.loads(assemble_library("lc", [], {"x": 1}, "spec", "0", budgets=[budget])["manifest.json"])
    assert embedded["cycle_budget"] == {"measured": True, "sources_sha256": budget["sources_sha256"], "rows": [1]}
    # another spec, or other sources (a generator change): not embedded
    other_spec = dict(budget, spec_sha256=spec_sha256({"x": 2}))
    other_sources = dict(budget, sources_sha256="0" * 64)
    assert manifest_entry([other_spec, other_sources], budget["spec_sha256"],
                          budget["sources_sha256"])["measured"] is False


def test_sources_digest_of_a_written_library_equals_the_generators(tmp_path):
    files = assemble_library("lc", [], {"x": 1}, "spec", "0")
    write_library(files, tmp_path / "lib")
    assert library_sources_sha256(tmp_path / "lib") == sources_sha256(files)


def test_the_committed_library_carries_the_committed_budget():
    manifest = json.loads((REPO / "libcompass" / "manifest.json").read_text())
    committed = json.loads((REPO / "benchmarks" / "budget.json").read_text())
    entry = manifest["cycle_budget"]
    assert entry["measured"] is True, entry
    assert committed["sources_sha256"] == library_sources_sha256(REPO / "libcompass")
    assert committed["spec_sha256"] == manifest["spec_sha256"]
    assert entry["rows"] == committed["rows"]
    steps = {r["config"] for r in entry["rows"] if r["function"] == "lc_compass_step"}
    assert steps == {"M3-O2", "M3-Os", "M4-O2", "M4-Os", "M0+-O2", "M0+-Os"}
    for r in entry["rows"]:   # every load is the row's own cycles at the spec's rate and clock
        expected = 100 * r["cycles"] * manifest["spec"]["sampling"]["rate_hz"] / manifest["target"]["clock_hz"]
        assert abs(r["load_percent"] - expected) < 1e-4


def test_per_call_kernels_measure_as_committed(tmp_path):
    """The budget's per-call kernels (benchmarks/kernels.py PER_CALL) run on the emulated
    M3 at -O2 with the instruction counts benchmarks/results.json holds (within 2 %)."""
    from tests.benchmarks.conftest import require_tools
    from benchmarks import build, cmsis_source, emulator, kernels as K, measure

    require_tools()
    library = REPO / "libcompass"
    manifest = json.loads((library / "manifest.json").read_text())
    config = next(c for c in build.CONFIGS if c.name == "M3-O2")
    image = build.build_image(config, manifest, library, cmsis_source.source_dir())
    machine = emulator.Machine(image.elf, config.core)
    committed = measure.index(json.loads((REPO / "benchmarks" / "results.json").read_text())["rows"])
    checked = 0
    for name, entry in manifest["kernels"].items():
        if entry.get("kind", name) not in K.PER_CALL:
            continue
        for adapter in K.OurCall.for_kernel(name, entry, manifest, None):
            run = adapter.run(machine, 64)
            row = committed[measure.row_key(entry["kind"], adapter.label, "M3-O2", "block64")]
            assert abs(run.instructions / 64 - row["instructions_per_sample"]) <= 0.02 * row["instructions_per_sample"]
            checked += 1
    assert checked == 8
