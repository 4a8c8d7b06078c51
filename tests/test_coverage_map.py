"""No generated C file escapes the tests.

Every libcompass/src/*.c is mapped to the registry family that emits it (each family's
emitter run on the default designs; the map must agree with manifest.json's "sources"
and "kernels"). The suite is then collected in a subprocess, and each such family must
be exercised: at least one collected test that requests the compiled `library` fixture
(it runs the committed C) and names the family, either as its module
(test_<family>.py, test_<family>_c.py) or as a parameter id (`[fir]`, `[fir-chirp]`:
the filter contract's parametrisation over the registry). A new kernel therefore needs a
test module of its own unless it is a bindings.api.Filter, which the contract picks up."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pytest

from compassgen.kernels import REGISTRY
from tests.bindings.test_filter_contract import FILTER_FAMILIES
from tests.helpers import ctools
from tests.helpers.collection import ENV

CONTRACT_CHECKS = {f"test_filter_contract.py::{name}" for name in (
    "test_c_equals_oracle", "test_c_within_proven_bound_of_float_reference",
    "test_process_equals_step_and_split_calls", "test_edge_signal")}
NODE = re.compile(r"^(?P<path>[^:]+)::[^\[]+(?:\[(?P<ids>.*)\])?$")


@pytest.fixture(scope="module")
def source_families(designs):
    """libcompass/src file name -> the family whose emitter writes it."""
    ctools.require_generated()
    owners: dict[str, list[str]] = {}
    for family in REGISTRY:
        design = designs.get(family.name)
        if design is not None:
            emitted = family.emit(design, designs.prefix, "coverage map")
            for rel in emitted.files:
                if rel.startswith("src/") and rel.endswith(".c"):
                    owners.setdefault(rel.removeprefix("src/"), []).append(family.name)
    assert all(len(names) == 1 for names in owners.values()), owners
    return {name: names[0] for name, names in owners.items()}


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    """(node id, fixtures) of every test the suite collects."""
    out = tmp_path_factory.mktemp("collection") / "collected.jsonl"
    proc = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
                           "-p", "tests.helpers.collection", "tests"],
                          cwd=ctools.REPO, env=dict(os.environ, **{ENV: str(out)}),
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    return [json.loads(line) for line in out.read_text().splitlines()]


def exercising(collected, family: str) -> list[str]:
    """The collected tests that run the compiled library and name `family`."""
    found = []
    for test in collected:
        match = NODE.match(test["nodeid"])
        assert match, test["nodeid"]
        stem = match["path"].rsplit("/", 1)[-1].removesuffix(".py")
        ids = (match["ids"] or "").split("-")
        named = stem in (f"test_{family}", f"test_{family}_c") or family in ids
        if named and "library" in test["fixtures"]:
            found.append(test["nodeid"])
    return found


def test_every_source_is_emitted_by_one_family(source_families, library):
    manifest = library.manifest
    on_disk = sorted(p.name for p in ctools.SRC.glob("*.c"))
    assert sorted(source_families) == on_disk
    assert sorted(s.removeprefix("src/") for s in manifest["sources"]) == on_disk
    assert set(source_families.values()) == set(manifest["kernels"])


def test_every_source_family_is_exercised_by_a_test(source_families, collected):
    unexercised = {src: family for src, family in sorted(source_families.items())
                   if not exercising(collected, family)}
    assert not unexercised, f"generated C without a test that runs it: {unexercised}"


def test_every_filter_family_runs_the_whole_contract(collected):
    """The filter contract's parametrisation reaches every Filter family of the
    registry with each of its checks, so those families need no test module of their own."""
    for family in FILTER_FAMILIES:
        tests = {NODE.match(n)["path"].rsplit("/", 1)[-1] + "::" + n.split("::")[1].split("[")[0]
                 for n in exercising(collected, family.name)}
        assert CONTRACT_CHECKS <= tests, (family.name, sorted(CONTRACT_CHECKS - tests))


def test_a_family_without_tests_is_reported(collected):
    assert exercising(collected, "decimate") == []
