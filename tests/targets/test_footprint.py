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
    """Every kernel has code on every target, and the fits' stacks (their int64 Gram and
    Cholesky matrices) are the largest, as the issue measured (about 1.1 KB for the 2-D
    fit): the online 3-D refit deepest (it holds a lc_cal3d_t and calls the 3-D finish),
    above the 3-D finish, above the 2-D fit."""
    for name, kernels in COMMITTED["targets"].items():
        assert all(row["text"] > 0 for row in kernels.values()), name
        by_stack = sorted(kernels, key=lambda k: kernels[k]["stack"], reverse=True)
        assert by_stack[:3] == ["cal3d_online", "cal3d", "cal_fit"], (name, by_stack[:3])
        assert kernels["cal_fit"]["stack"] > 1000, name


def test_readme_shows_the_committed_tables():
    text = (REPO / "README.md").read_text()
    assert readme_block(RESULTS, COMMITTED) in text


@pytest.mark.parametrize("name", sorted(RESULTS["targets"]))
def test_results_every_target_bit_exact(name):
    assert RESULTS["targets"][name]["bit_exact"]
