"""What the figures must meet: issue 5's goals (the rows of families.py), evaluated at the
model's worst case (hi) and best case (lo), and the regression check of the quick subset
against the committed results.json (> 2 % more instructions fails).
"""
from __future__ import annotations

import json
from pathlib import Path

from . import families as F
from .measure import OURS, config_order, index, log, row_key

TOLERANCE = 0.02
GOAL_CORES = ("cortex-m3", "cortex-m4")


def _entry(goal: str, config, limit, ratio=None, ratio_lo=None, met=None, status="not generated yet") -> dict:
    return {"goal": goal, "config": config, "limit": limit, "ratio": ratio, "ratio_lo": ratio_lo,
            "met": met, "status": status}


def ratio_goals(result: dict, family: F.Family, ours: str | None, configs: list[str]) -> list[dict]:
    idx = index(result["rows"])

    def ratio(cfg, mode, field, against, fn):
        cmode = "block1" if mode == "step" else mode        # our step() vs CMSIS(…, 1)
        o = idx.get(row_key(family.kind, fn, cfg, mode))
        c = idx.get(row_key(family.kind, against, cfg, cmode))
        if not o or not c:
            return None
        return (o[field] / o["samples"]) / (c[field] / c["samples"])

    out = []
    for goal in family.ratio_goals:
        fn = F.variant_label(ours, family) if goal.variant and ours is not None else ours
        for cfg in configs:
            if fn is None:
                out.append(_entry(goal.label, cfg, goal.limit))
                continue
            against = goal.against or family.primary
            r, rl = ratio(cfg, goal.mode, "cycles", against, fn), ratio(cfg, goal.mode, "cycles_lo", against, fn)
            if r is None:
                continue
            met = r <= goal.limit and rl <= goal.limit
            status = "met" if met else ("met at the model's worst case only" if r <= goal.limit else "missed")
            out.append(_entry(goal.label, cfg, goal.limit, round(r, 3), round(rl, 3), met, status))
    return out


def error_goal(result: dict, family: F.Family, ours: str | None) -> dict:
    cm_err = max((r["error_deg"] or 0) for r in result["rows"] if r["function"] == family.primary)
    status = "not generated yet" if ours is None else f"see {family.kind} rows"
    return _entry(f"{family.kind} error smaller than {family.primary}'s", "all", round(cm_err, 4),
                  status=status)


def cycle_goal(result: dict, family: F.Family) -> list[dict]:
    goal = family.cycle_goal
    label = f"{goal.label} ≤ {goal.limit} est. cycles on {goal.core}"
    # the committed spec's kernel only: a variant is measured beside it, not held to its goal
    rows = [r for r in result["rows"] if r["kind"] == family.kind and r["mode"] == "block64"
            and r["config"].startswith(goal.core) and not r.get("variant")]
    if not rows:
        return [_entry(label, goal.core, goal.limit)]
    out = []
    for r in rows:
        per, per_lo = r["cycles"] / r["samples"], r["cycles_lo"] / r["samples"]
        met = per <= goal.limit
        out.append(_entry(label, r["config"], goal.limit, round(per / goal.limit, 3),
                          round(per_lo / goal.limit, 3), met,
                          f"{per:.0f} est. cycles/sample, {r['instructions'] / r['samples']:.0f} instructions "
                          f"({'met' if met else 'missed'})"))
    return out


def size_goals(result: dict, family: F.Family, ours: str | None, configs: list[str]) -> list[dict]:
    """Ours (init+process) below CMSIS's (init+kernel+coefficients), per SizeGoal."""
    out = []
    for goal in family.size_goals:
        against = goal.against or family.primary
        fn = F.variant_label(ours, family) if goal.variant and ours is not None else ours
        label = f"code size {family.kind}{goal.ours} below {against}"
        for cfg in configs:
            o = next((s for s in result["sizes"] if s["kind"] == family.kind and s["library"] == OURS
                      and s["function"] == fn and s["config"] == cfg), None)
            c = next((s for s in result["sizes"] if s["function"] == against and s["config"] == cfg), None)
            if o and c:
                out.append(_entry(label, cfg, c["total"], round(o["total"] / c["total"], 3), None,
                                  o["total"] < c["total"], f"{o['total']} B vs {c['total']} B"))
    return out


def goals(result: dict) -> list[dict]:
    """Every family's goals, grouped by goal type in the order of families.FAMILIES."""
    # issue 5 set the goals for the thesis's cores; the Cortex-M0+ rows are shown, not held to them
    configs = sorted({r["config"] for r in result["rows"] if r["core"] in GOAL_CORES}, key=config_order)
    ours = {f.kind: next((r["function"] for r in result["rows"]
                          if r["kind"] == f.kind and r["library"] == OURS and not r.get("variant")), None)
            for f in F.FAMILIES}
    out = []
    for f in F.FAMILIES:
        out += ratio_goals(result, f, ours[f.kind], configs)
    for f in F.FAMILIES:
        if f.error_goal:
            out.append(error_goal(result, f, ours[f.kind]))
    for f in F.FAMILIES:
        if f.cycle_goal:
            out += cycle_goal(result, f)
    for f in F.FAMILIES:
        out += size_goals(result, f, ours[f.kind], configs)
    return out


def check(current: dict, committed_path: Path) -> list[str]:
    """Regressions (> 2 % more instructions) of the quick rows against the committed file."""
    if not committed_path.exists():
        return [f"{committed_path} missing: run `python benchmarks/run.py` and commit it"]
    committed = index(json.loads(committed_path.read_text())["rows"])
    problems = []
    for row in current["rows"]:
        old = committed.get(row["key"])
        if old is None:
            log(f"new row (not in committed results): {row['key']}")
            continue
        if row["verified"] is False:
            problems.append(f"{row['key']}: emulated output differs from the host reference")
        change = (row["instructions"] - old["instructions"]) / old["instructions"]
        if change > TOLERANCE:
            problems.append(f"{row['key']}: {old['instructions']} -> {row['instructions']} instructions "
                            f"(+{100 * change:.1f} % > {100 * TOLERANCE:.0f} %)")
        elif change < -TOLERANCE:
            log(f"improvement: {row['key']}: {old['instructions']} -> {row['instructions']} "
                "(rerun benchmarks/run.py and commit results.json)")
    return problems
