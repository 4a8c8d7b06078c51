"""Cortex-M0+ (ARMv6-M) rows of the benchmark: our FIR, IIR, atan2, heading and compass
step beside CMSIS-DSP built for ARMv6-M, at -O2 and -Os, in the committed
benchmarks/results.json; the M0+-O2 quick families re-measured here must give the
committed instruction counts (the runs are deterministic)."""
from __future__ import annotations

import json

import pytest

from tests.helpers.ctools import LIBCOMPASS, REPO

from benchmarks import measure

from .conftest import require_tools

RESULTS = json.loads((REPO / "benchmarks" / "results.json").read_text())
ROWS = {r["key"]: r for r in RESULTS["rows"]}
OURS = {"fir": "lc_fir", "iir": "lc_iir", "atan2": "lc_atan2", "heading": "lc_heading",
        "compass": "lc_compass_step"}
CMSIS = {"fir": "arm_fir_q15", "iir": "arm_biquad_cascade_df1_q15", "atan2": "arm_atan2_q15"}
CONFIGS = ("M0+-O2", "M0+-Os")


@pytest.mark.parametrize("config", CONFIGS)
@pytest.mark.parametrize("kind", sorted(OURS))
def test_every_asked_kernel_has_an_m0plus_row(kind, config):
    row = ROWS[measure.row_key(kind, OURS[kind], config, "block64")]
    assert row["core"] == "cortex-m0plus"
    # every ARMv6-M rule (V1..V7) costs at least one cycle per instruction
    assert 0 < row["instructions"] <= row["cycles"] == row["cycles_lo"]
    assert row["verified"] is not False


@pytest.mark.parametrize("config", CONFIGS)
@pytest.mark.parametrize("kind", sorted(CMSIS))
def test_cmsis_for_armv6m_beside_ours(kind, config):
    row = ROWS[measure.row_key(kind, CMSIS[kind], config, "block64")]
    assert row["verified"] is True and row["instructions"] > 0


def test_m0plus_is_held_to_no_goal_and_not_in_the_quick_subset():
    assert not any(g["config"].startswith("M0+") for g in RESULTS["goals"])
    assert not any(c.startswith("M0+") for c in measure.QUICK_CONFIGS)


def test_m0plus_quick_families_measure_as_committed():
    require_tools()
    fresh = measure.measure(LIBCOMPASS, quick=True, configs=("M0+-O2",))
    assert fresh["rows"]
    for row in fresh["rows"]:
        assert row["verified"] is not False, row["key"]
        assert row["instructions"] == ROWS[row["key"]]["instructions"], row["key"]
