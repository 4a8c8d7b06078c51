"""The IIR goal rows compare like with like: the q15 structure (measured on the variant
library, rows "lc_iir (q15)") with arm_biquad_cascade_df1_q15, the committed q31 structure
with arm_biquad_cas_df1_32x64_q31, for the cycle ratios and for code size (goals.py,
families.py). Synthetic results: the goals' arithmetic and wiring, not the emulator."""
from __future__ import annotations

from benchmarks import families as F
from benchmarks import goals
from benchmarks.measure import OURS, row_key
from compassgen.design.spec import parse_spec
from compassgen.kernels import VARIANTS

CMSIS_Q15 = "arm_biquad_cascade_df1_q15"
CMSIS_Q31 = "arm_biquad_cas_df1_32x64_q31"
CYCLES = {"lc_iir": 80.0, "lc_iir (q15)": 40.0, CMSIS_Q15: 100.0, CMSIS_Q31: 200.0}
SIZES = {"lc_iir": 400, "lc_iir (q15)": 300, CMSIS_Q15: 328, CMSIS_Q31: 1356}


def _row(function: str, library: str, config: str, mode: str, variant: str | None = None) -> dict:
    per = CYCLES[function] * (1.0 if config.startswith("M3") else 0.5)
    row = {"key": row_key("iir", function, config, mode), "kind": "iir", "function": function,
           "library": library, "config": config, "core": "cortex-m3" if config.startswith("M3") else "cortex-m4",
           "mode": mode, "samples": 64 if mode == "block64" else 1,
           "cycles": per * (64 if mode == "block64" else 1), "cycles_lo": per * (64 if mode == "block64" else 1)}
    if variant:
        row["variant"] = variant
    return row


def _result() -> dict:
    configs = ("M3-O2", "M4-Os")
    rows, sizes = [], []
    for cfg in configs:
        for mode in ("block1", "block64"):
            rows.append(_row("lc_iir", OURS, cfg, mode))
            rows.append(_row("lc_iir (q15)", OURS, cfg, mode, variant="q15"))
            rows += [_row(f, "CMSIS-DSP", cfg, mode) for f in (CMSIS_Q15, CMSIS_Q31)]
        sizes += [{"kind": "iir", "library": OURS, "function": f, "config": cfg, "total": SIZES[f]}
                  for f in ("lc_iir", "lc_iir (q15)")]
        sizes += [{"kind": "iir", "library": "CMSIS-DSP", "function": f, "config": cfg, "total": SIZES[f]}
                  for f in (CMSIS_Q15, CMSIS_Q31)]
    # the atan2 family's error goal reads its CMSIS rows: one, no kernel of ours
    rows.append({"key": row_key("atan2", "arm_atan2_q15", "M3-O2", "block64"), "kind": "atan2",
                 "function": "arm_atan2_q15", "library": "CMSIS-DSP", "config": "M3-O2", "core": "cortex-m3",
                 "mode": "block64", "samples": 64, "cycles": 64.0, "cycles_lo": 64.0, "error_deg": 0.01})
    return {"rows": rows, "sizes": sizes}


def _iir_goals() -> list[dict]:
    return [g for g in goals.goals(_result()) if "IIR" in g["goal"] or "iir" in g["goal"]]


def test_the_q15_goal_rows_use_the_variant_and_df1_q15():
    rows = [g for g in _iir_goals() if "q15 structure vs" in g["goal"]]
    assert {g["config"] for g in rows} == {"M3-O2", "M4-Os"} and len(rows) == 4
    # 40 / 100, not the committed library's 80 / 100
    assert all(g["ratio"] == 0.4 and g["met"] for g in rows)


def test_the_q31_goal_rows_use_the_committed_library_and_the_32x64_function():
    rows = [g for g in _iir_goals() if "(q31) vs arm_biquad_cas_df1_32x64_q31" in g["goal"]]
    assert len(rows) == 4 and all(g["ratio"] == 0.4 for g in rows)    # 80 / 200


def test_no_goal_compares_the_q31_structure_with_df1_q15():
    for g in _iir_goals():
        if CMSIS_Q15 in g["goal"]:
            assert "q15" in g["goal"].split(" vs ")[0].split(" below ")[0]


def test_size_goals_pair_each_structure_with_its_own_cmsis_function():
    sizes = {g["goal"]: g for g in _iir_goals() if g["goal"].startswith("code size")}
    q15 = sizes[f"code size iir, q15 structure below {CMSIS_Q15}"]
    q31 = sizes[f"code size iir (q31) below {CMSIS_Q31}"]
    assert (q15["status"], q15["met"]) == ("300 B vs 328 B", True)
    assert (q31["status"], q31["met"]) == ("400 B vs 1356 B", True)


def test_without_variant_rows_the_q15_goals_are_absent_not_faked():
    result = _result()
    result["rows"] = [r for r in result["rows"] if not r.get("variant")]
    result["sizes"] = [s for s in result["sizes"] if s["function"] != "lc_iir (q15)"]
    labels = {g["goal"] for g in goals.goals(result)}
    assert not any("q15 structure" in label for label in labels)


def test_the_iir_variant_library_forces_the_q15_structure():
    family = F.BY_KIND["iir"]
    data = VARIANTS[family.variant.library]
    assert data["iir"]["structure"] == "q15"
    assert parse_spec(data, source="variant").iir.structure == "q15"
    assert F.variant_label("lc_iir", family) == "lc_iir (q15)"
