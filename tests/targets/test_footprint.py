"""The footprint table (targets/footprint.json, footprint.md, the README's block) is the
measurement of the committed library: regenerate with `.venv/bin/python -m targets.run`."""
from __future__ import annotations

import json

import pytest

from compassgen.targets import footprint, platforms
from compassgen.targets.run import HERE, readme_block

from tests.helpers.ctools import LIBCOMPASS, REPO, missing

COMMITTED = json.loads((HERE / "footprint.json").read_text())
RESULTS = json.loads((HERE / "results.json").read_text())


def test_footprint_is_the_committed_librarys():
    manifest = json.loads((LIBCOMPASS / "manifest.json").read_text())
    assert COMMITTED["spec_sha256"] == manifest["spec_sha256"]
    stems = {s.split("/")[-1].removesuffix(".c").removeprefix(manifest["prefix"] + "_") for s in manifest["sources"]}
    for name, kernels in COMMITTED["targets"].items():
        assert set(kernels) == stems, name


def test_footprint_measures_as_committed(tmp_path):
    chosen = [t for t in platforms.TARGETS if t.name != "host"]
    for t in chosen:
        absent = t.missing_tools()
        if absent:
            missing(f"{t.name}: {', '.join(absent)} (run `make tools`)")
    fresh = footprint.measure(LIBCOMPASS, tmp_path, chosen)
    assert fresh == COMMITTED, "footprint changed: run `.venv/bin/python -m targets.run` and commit"


def test_footprint_figures_are_plausible():
    """Every kernel has code on every target, and the fit's stack (its 36-entry int64
    matrices) is the largest, as the issue measured (about 1.1 KB)."""
    for name, kernels in COMMITTED["targets"].items():
        assert all(row["text"] > 0 for row in kernels.values()), name
        worst = max(kernels, key=lambda k: kernels[k]["stack"])
        assert worst == "cal_fit" and kernels[worst]["stack"] > 1000, (name, worst)


def test_readme_shows_the_committed_tables():
    text = (REPO / "README.md").read_text()
    assert readme_block(RESULTS, COMMITTED) in text


@pytest.mark.parametrize("name", sorted(RESULTS["targets"]))
def test_results_every_target_bit_exact(name):
    assert RESULTS["targets"][name]["bit_exact"]
