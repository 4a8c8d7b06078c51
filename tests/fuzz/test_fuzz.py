"""libFuzzer runs of the generated C (fuzz/): each harness for a bounded time in the normal
suite, no crash and more than 1000 executions each; then a sample of the filter and
atan2 corpora the fuzzers built is replayed through the cffi build and the Python
oracles, which must agree bit for bit.

The harnesses and their input layouts are described in fuzz/*.c; fuzz/run.py builds and
runs them (python fuzz/run.py --seconds 60 for a longer run on the committed corpus)."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from compassgen.design import atan2 as at
from compassgen.kernels import FAMILIES, FILTERS_FUZZ, REGISTRY
from fuzz import run as fuzz_run  # fuzz/run.py
from tests.helpers import ctools


SECONDS = 15
MIN_EXECUTIONS = 1000
REPLAY_SAMPLE = 300
# The kernel order of fuzz_filters.c (byte 0 % 8) and its state region.
FILTER_KERNELS = ["fir", "iir", "limit", "median", "mean", "median_average", "moving_average",
                  "median_average_block"]
STATE_REGION = 84
MAX_SAMPLES = 512


@pytest.fixture(scope="module")
def fuzzing(tmp_path_factory):
    """Builds each harness once and runs it once (SECONDS) on a copy of the committed seed
    corpus; returns family -> (Result, corpus directory)."""
    clang = fuzz_run.find_clang()
    if clang is None:
        ctools.missing("clang not found (clang 14 with the libFuzzer runtime is needed for the fuzz tests)")
    root = tmp_path_factory.mktemp("fuzz")
    build_dir, corpus_root = root / "build", root / "corpus"
    if not fuzz_run.fuzzer_supported(clang, build_dir):
        ctools.missing("clang cannot link -fsanitize=fuzzer (libFuzzer runtime libclang_rt.fuzzer missing)")
    shutil.copytree(fuzz_run.CORPUS, corpus_root)
    results = {}

    def get(family: str):
        if family not in results:
            binary = fuzz_run.build(family, clang=clang, build_dir=build_dir)
            results[family] = (fuzz_run.run(family, SECONDS, corpus_root, build_dir, binary), corpus_root / family)
        return results[family]

    return get


@pytest.mark.parametrize("family", list(fuzz_run.FAMILIES))
def test_fuzzer_finds_nothing(fuzzing, family):
    result, _ = fuzzing(family)
    tail = "\n".join(result.log.splitlines()[-80:])
    assert result.returncode == 0, f"{family} fuzzer failed (exit {result.returncode}):\n{tail}"
    assert result.executions > MIN_EXECUTIONS, f"{family}: only {result.executions} executions\n{tail}"


def corpus_sample(directory: Path) -> list[bytes]:
    files = sorted(p for p in directory.iterdir() if p.is_file())
    step = max(1, len(files) // REPLAY_SAMPLE)
    return [p.read_bytes() for p in files[::step]]


def decode_filter_input(data: bytes) -> tuple[str, np.ndarray]:
    """fuzz_filters.c's layout: kernel byte, state region, int16 LE samples."""
    kernel = FILTER_KERNELS[data[0] % len(FILTER_KERNELS)]
    body = data[1 + STATE_REGION:]
    body = body[: 2 * min(len(body) // 2, MAX_SAMPLES)]
    return kernel, np.frombuffer(body, dtype="<i2").astype(np.int16)


def test_filter_kernel_order_is_the_harness_and_the_registrys():
    """FILTER_KERNELS is fuzz_filters.c's table, which lists exactly the families the
    registry gives that harness, in registry order."""
    table = re.search(r"KERNELS\[NKERNELS\] = \{(.*?)\};", (fuzz_run.HERE / FILTERS_FUZZ.source).read_text(), re.S)
    assert re.findall(r"K\((\w+)\)", table[1]) == FILTER_KERNELS
    assert FILTER_KERNELS == [f.name for f in REGISTRY if f.fuzz is FILTERS_FUZZ]


def test_filter_corpus_matches_oracles(fuzzing, designs, library):
    _, corpus = fuzzing("filters")
    inputs = corpus_sample(corpus)
    assert len(inputs) >= 8  # at least the committed seeds
    seen = set()
    for data in inputs:
        if not data:
            continue
        kernel, x = decode_filter_input(data)
        seen.add(kernel)
        library[kernel].reset()
        got = library[kernel].process(x)
        want = np.asarray(FAMILIES[kernel].oracle(designs[kernel], x), dtype=np.int16)
        assert np.array_equal(got, want), f"{kernel}: C != oracle for corpus input {data.hex()}"
    assert seen == set(FILTER_KERNELS)


def test_atan2_corpus_matches_oracle(fuzzing, designs, library):
    _, corpus = fuzzing("atan2")
    inputs = corpus_sample(corpus)
    assert len(inputs) >= 2
    for data in inputs:
        pairs = np.frombuffer(data[: 4 * (len(data) // 4)], dtype="<i2").astype(np.int16).reshape(-1, 2)
        if len(pairs):
            y, x = pairs[:, 0], pairs[:, 1]
            assert np.array_equal(library.atan2.process(y, x), at.atan2_oracle(designs.atan2, y, x)), data.hex()
        wide = np.frombuffer(data[: 8 * (len(data) // 8)], dtype="<i4").astype(np.int64).reshape(-1, 2)
        if len(wide):
            got = [library.atan2.atan2_32(int(y), int(x)) for y, x in wide]
            want = at.atan2_32_oracle(designs.atan2, wide[:, 0], wide[:, 1])
            assert np.array_equal(np.asarray(got), np.asarray(want)), data.hex()
