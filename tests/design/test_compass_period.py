"""The compass step with both chains in a block filter (the thesis's block median-average,
the thesis spec's chain): it runs calibration, heading, tilt and disturbance checks on a
block's last step (and on every step of the first block) only, and repeats its last output
in between (design/compass.py, the evaluation period). Tested on the committed library: the
C against the composed oracles bit for bit, the held steps, the design's rates; and the C
quality gates on the sliding variant's own compass source
(compassgen.kernels.VARIANTS["compass_sliding"], the step that evaluates every sample)."""
from __future__ import annotations

import dataclasses
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compassgen.bindings.api import Disturbance
from compassgen.design.calibration.kernel import identity_params
from compassgen.design.compass import chain_period, evaluated_steps, next_evaluation
from compassgen.design.spec import load_spec, parse_spec, spec_to_dict
from compassgen.kernels import FAMILIES, VARIANTS
from compassgen.pipeline import design_library, spec_library
from tests.design.test_compass import OUTPUTS, check_with_model, noisy_turn
from tests.design.test_compass_status import device
from tests.helpers import ctools



@pytest.fixture(scope="module")
def block(designs, library):
    """(designs, library) of the thesis spec, whose chains are the block median-average."""
    assert designs.spec.compass.mag_filters == designs.spec.compass.accel_filters == ("median_average_block",)
    return designs, library

N = spec_to_dict(load_spec())["smoothing"]["median_average_block"]["window"]


def run(block, mag, acc, params=None):
    """test_compass.check on the block library, plus the status word and the detector's fields."""
    designs, library = block
    got, want = check_with_model(designs, library, mag, acc, params)
    assert np.array_equal(got["step_status"].astype(np.int64), np.asarray(want["step_status"], dtype=np.int64))
    for key in Disturbance.FIELDS:
        assert np.array_equal(got[f"disturbance_{key}"].astype(np.int64),
                              np.asarray(want["disturbance"][key], dtype=np.int64)), key
    return got


def test_the_design_evaluates_once_a_block_and_times_the_detector_by_evaluations(block):
    designs, _ = block
    assert designs["compass"].period == N
    assert designs["disturbance"].sample_rate_hz == designs.spec.sample_rate_hz / N
    # the settling length counts steps: the detector's minimum duration in evaluations, times N
    assert dict(designs["compass"].settle_terms)["disturbance minimum duration"] == \
        designs["disturbance"].enter_samples * N
    steps = evaluated_steps(4 * N, N)
    assert list(np.nonzero(steps)[0]) == list(range(N)) + [2 * N - 1, 3 * N - 1, 4 * N - 1]


def test_c_equals_the_composed_oracles(block):
    mag, acc = noisy_turn(n=25 * N + 3)
    run(block, mag, acc)


def test_c_equals_the_composed_oracles_with_a_calibration_and_extreme_inputs(block):
    params = dataclasses.replace(identity_params(), offset=(150 * 256, -80 * 256, 40 * 256),
                                 matrix=(17000, 300, 0, 300, 15800, 0, 0, 0, 16384))
    mag, acc = noisy_turn(n=20 * N, seed=8)
    run(block, mag, acc, params)
    rng = np.random.default_rng(12)
    edges = [-32768, 32767, 0, 1, -1]
    run(block, rng.choice(edges, (30 * N, 3)).astype(np.int16), rng.choice(edges, (30 * N, 3)).astype(np.int16))


def test_between_evaluations_every_output_repeats_the_last_one(block):
    """From the C alone: a step that does not evaluate returns exactly the step before's
    output, and an evaluating step of a changing input changes the heading."""
    _, library = block
    mag, acc = noisy_turn(n=12 * N, seed=5)
    compass = library["compass"]
    compass.reset()
    got = compass.process(mag, acc, None)
    held = ~evaluated_steps(len(mag), N)
    for key in ("mag_corrected", "accel_corrected", "magnetic", "true_heading", "pitch", "roll", "status"):
        values = np.asarray(got[key])
        assert np.array_equal(values[1:][held[1:]], values[:-1][held[1:]]), key
    block_ends = np.nonzero(~held)[0][N:]
    assert len(np.unique(np.asarray(got["magnetic"])[block_ends])) > len(block_ends) // 2


def test_the_period_is_one_unless_both_chains_end_in_the_same_block_length(block):
    designs, _ = block
    spec = spec_to_dict(designs.spec)
    assert chain_period((("median_average_block",), ("median_average_block",)), designs) == N
    assert chain_period((("median_average_block",), ("median_average",)), designs) == 1
    assert chain_period((("median_average_block",), ()), designs) == 1
    assert chain_period((("median_average_block", "fir"), ("median_average_block",)), designs) == 1
    assert chain_period((("mean",), ("mean",)), designs) == designs["mean"].window
    # two block filters of different lengths: their outputs are not in phase
    mixed = {**spec, "compass": {**spec["compass"], "accel_filters": ["mean"]}}
    other = design_library(parse_spec(mixed, source="<mixed>"))
    assert other["mean"].window != N
    assert other["compass"].period == 1
    assert other["disturbance"].sample_rate_hz == other.spec.sample_rate_hz


def test_the_sliding_chains_compass_source_passes_the_c_gates(tmp_path):
    """-Werror with gcc, clang and arm-none-eabi-gcc, and cppcheck's MISRA addon, on the
    sliding variant's own compass source, the step that evaluates every sample (the
    committed library's is checked by test_c_quality)."""
    _, directory = spec_library("compass_sliding", VARIANTS["compass_sliding"])
    directory = Path(directory)
    for compiler in ctools.COMPILERS:
        cc = ctools.require_tool(compiler.tool, compiler.candidates)
        for name in ("lc_compass.c", "lc_median_average.c"):
            argv = [cc, *compiler.flags, *ctools.WARN_FLAGS, f"-I{directory / 'include'}", "-c",
                    str(directory / "src" / name), "-o", str(tmp_path / "c.o")]
            proc = subprocess.run(argv, capture_output=True, text=True)
            assert proc.returncode == 0, (compiler.id, name, proc.stderr)
    cppcheck = ctools.require_tool("cppcheck")
    addon = ctools.write_misra_addon(tmp_path / "misra")
    result = ctools.run_cppcheck(cppcheck, addon, Path(directory) / "include", [Path(directory) / "src"],
                                 cwd=tmp_path)
    mine = [f for f in result.findings if Path(f.file).name in ("lc_compass.c", "lc_compass.h",
                                                                  "lc_median_average.h")]
    assert not mine, result.report(mine)


int16 = st.integers(-32768, 32767)


@given(st.lists(st.tuples(int16, int16, int16, int16, int16, int16), min_size=1, max_size=6 * N),
       st.booleans(), st.integers(0, 2**32 - 1))
def test_c_equals_the_whole_step_model_on_any_input(block, rows, sealed, checksum):
    designs, library = block
    data = np.array(rows)
    mag, acc = data[:, :3], data[:, 3:]
    params = dataclasses.replace(identity_params(), offset=(100 * 256, -50 * 256, 0))
    compass = library["compass"]
    compass.reset()
    got = compass.process(mag, acc, params, None if sealed else checksum)
    want = FAMILIES["compass"].oracle(designs, mag, acc, params, checksum=None if sealed else checksum)
    for output in OUTPUTS:
        assert np.array_equal(got[output].astype(np.int64), np.asarray(want[output], dtype=np.int64)), output
    assert np.array_equal(got["step_status"].astype(np.int64), want["step_status"])


def test_c_equals_the_model_through_a_disturbance_and_a_hold(block):
    """A turn at the reference field with a 20 % stronger field for 400 steps: the
    detector (counting evaluations) flags it, the heading is held, both as the model."""
    designs, library = block
    n = 3000
    yaw = np.linspace(0, 720, n)
    mag = np.concatenate([device(1, y)[0] for y in yaw])
    acc = np.concatenate([device(1, y)[1] for y in yaw])
    mag[1000:1400] = np.round(mag[1000:1400] * 1.2).astype(np.int16)
    got = run(block, mag, acc)
    held = (np.asarray(got["step_status"]) & library["compass"].status_bits["HELD"]) != 0
    assert held.any() and not held[:1000].any()


@pytest.mark.parametrize("period", [1, 3, 10])
def test_next_evaluation_is_the_first_evaluating_step_at_or_after(period):
    steps = evaluated_steps(80, period)
    for step in range(60):
        n = next_evaluation(step, period)
        assert steps[n] and not steps[step:n].any(), (step, n)


def test_the_settling_length_ends_at_an_evaluation(block):
    """NOT_SETTLED is decided on evaluating steps only: the documented settling length is
    rounded up to one (a median before the block median-average settles mid-block)."""
    designs, _ = block
    spec = spec_to_dict(designs.spec)
    chain = ["median", "median_average_block"]
    longer = design_library(parse_spec({**spec, "compass": {**spec["compass"], "mag_filters": chain,
                                                                         "accel_filters": chain}}, source="<median first>"))
    period = longer["compass"].period
    terms = dict(longer["compass"].settle_terms)
    raw = sum(n for what, n in longer["compass"].settle_terms if what != "the next evaluation")
    assert period == N and raw % N != N - 1
    assert longer["compass"].settle_samples == next_evaluation(raw, N) == raw + terms["the next evaluation"]
    assert evaluated_steps(raw + N, N)[longer["compass"].settle_samples]
