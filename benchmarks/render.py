"""The results on disk: benchmarks/results.json, results.md, results.png, and the tables
between the ``<!-- results:begin -->`` / ``<!-- results:end -->`` markers of
benchmarks/README.md (comparison + goals) and of the project README.md (goals and the
cycle budget, budget.py), and budget.json.
"""
from __future__ import annotations

import json
from pathlib import Path

from compassgen.codegen.cycle_budget import markdown as budget_markdown

from . import budget as B
from . import families as F
from .measure import OURS, config_order, index, log, row_key

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
RESULTS_JSON = BENCH / "results.json"
RESULTS_MD = BENCH / "results.md"
RESULTS_PNG = BENCH / "results.png"
README = BENCH / "README.md"
PROJECT_README = REPO / "README.md"


def _fmt(v, nd=1):
    return "—" if v is None else (f"{v:.{nd}f}" if isinstance(v, float) else str(v))


def _configs(result: dict) -> list[str]:
    return sorted({r["config"] for r in result["rows"]}, key=config_order)


def comparison_table(result: dict) -> list[str]:
    """Every family with CMSIS-DSP counterparts: each of our functions beside each of them."""
    idx = index(result["rows"])
    lines = ["| kernel | config | block | ours instr/sample | ours est. cycles/sample (model) | "
             "CMSIS-DSP | CMSIS instr/sample | CMSIS est. cycles/sample (model) | ratio ours/CMSIS (cycles) |",
             "|---|---|---|---:|---:|---|---:|---:|---:|"]
    configs = _configs(result)
    for family in F.FAMILIES:
        if not family.cmsis:
            continue
        kind, cm = family.kind, family.primary
        rows = [r for r in result["rows"] if r["kind"] == kind]
        ours_fns = sorted({r["function"] for r in rows if r["library"] == OURS})
        present = {r["function"] for r in rows}
        cmsis_fns = [cm] + [f for f in family.cmsis[1:] if f in present]
        if not ours_fns:
            for cfg in configs:
                for mode in F.BLOCK_MODES:
                    c = idx.get(row_key(kind, cm, cfg, mode))
                    if c:
                        lines.append(f"| {kind}: not generated yet | {cfg} | {mode[5:]} | — | — | {cm} | "
                                     f"{_fmt(c['instructions_per_sample'])} | {_fmt(c['cycles_per_sample'])} | — |")
            continue
        for fn in ours_fns:
            for cfg in configs:
                for mode in F.BLOCK_MODES:
                    o = idx.get(row_key(kind, fn, cfg, mode))
                    if not o:
                        continue
                    for cmf in cmsis_fns:
                        c = idx.get(row_key(kind, cmf, cfg, mode))
                        if not c:
                            continue
                        ratio = o["cycles_per_sample"] / c["cycles_per_sample"]
                        lines.append(f"| {fn} | {cfg} | {mode[5:]} | {_fmt(o['instructions_per_sample'])} | "
                                     f"{_fmt(o['cycles_per_sample'])} | {cmf} | {_fmt(c['instructions_per_sample'])} | "
                                     f"{_fmt(c['cycles_per_sample'])} | **{ratio:.2f}** |")
    return lines


M0PLUS = "cortex-m0plus"
M0PLUS_NOTE = ("Cortex-M0+ (ARMv6-M: no divide, 32 x 32 -> 32 multiply, no DSP extension): the same "
               "library and CMSIS-DSP built with `-mcpu=cortex-m0plus` (CMSIS-DSP's C path for the M0 "
               "family), run on Unicorn's Cortex-M0 and priced by the ARMv6-M rules V1..V7 of "
               "`benchmarks/timing_model.py`; block 64, per sample (atan2 and heading per call). "
               "No goal is set for this core.")


def core_table(result: dict, core: str) -> list[str]:
    """One core's block-64 figures: each of our measured functions at every optimisation,
    its family's primary CMSIS-DSP function beside it where there is one."""
    idx = index(result["rows"])
    configs = [c for c in _configs(result) if any(r["config"] == c and r["core"] == core for r in result["rows"])]
    lines = ["| kernel | config | ours instr | ours est. cycles (model) | CMSIS-DSP | CMSIS instr | "
             "CMSIS est. cycles (model) |", "|---|---|---:|---:|---|---:|---:|"]
    for family in F.FAMILIES:
        ours = sorted({r["function"] for r in result["rows"] if r["kind"] == family.kind and r["library"] == OURS})
        for fn, cfg in ((fn, cfg) for fn in ours for cfg in configs):
            o = idx.get(row_key(family.kind, fn, cfg, "block64"))
            c = idx.get(row_key(family.kind, family.primary, cfg, "block64")) if family.primary else None
            if o is None:
                continue
            beside = (f"{family.primary} | {_fmt(c['instructions_per_sample'])} | {_fmt(c['cycles_per_sample'])}"
                      if c else "— | — | —")
            lines.append(f"| {fn} | {cfg} | {_fmt(o['instructions_per_sample'])} | "
                         f"{_fmt(o['cycles_per_sample'])} | {beside} |")
    return lines


def goals_table(gs: list[dict]) -> list[str]:
    lines = ["| goal | config | limit | ratio (model worst case) | ratio (model best case) | status |",
             "|---|---|---:|---:|---:|---|"]
    for g in gs:
        lines.append(f"| {g['goal']} | {g['config']} | {g['limit']} | {_fmt(g['ratio'], 2)} | "
                     f"{_fmt(g['ratio_lo'], 2)} | {g['status']} |")
    return lines


def other_kernels_table(result: dict) -> list[str]:
    idx = index(result["rows"])
    lines = ["| kernel | config | step() instr | step() est. cycles (model) | block 1 instr | block 1 est. cycles | "
             "block 64 instr/sample | block 64 est. cycles/sample (model) | RAM state bytes |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    fns = sorted({(r["kind"], r["function"]) for r in result["rows"] if r["library"] == OURS})
    for kind, fn in fns:
        for cfg in _configs(result):
            s, b1, b64 = (idx.get(row_key(kind, fn, cfg, m)) for m in ("step", "block1", "block64"))
            if not b64:
                continue
            lines.append(f"| {fn} | {cfg} | {_fmt(s and s['instructions'])} | {_fmt(s and s['cycles'])} | "
                         f"{_fmt(b1 and b1['instructions'])} | {_fmt(b1 and b1['cycles'])} | "
                         f"{_fmt(b64['instructions_per_sample'])} | "
                         f"{_fmt(b64['cycles_per_sample'])} | {b64['ram_bytes']} |")
    return lines


def size_table(result: dict) -> list[str]:
    lines = ["| work | library | config | functions | .text | .rodata | .data | .bss | coefficient array | total (text+rodata+data+coeffs) | libc calls |",
             "|---|---|---|---|---:|---:|---:|---:|---:|---:|---|"]
    for s in sorted(result["sizes"], key=lambda s: (s["kind"], config_order(s["config"]), s["library"], s["function"])):
        lines.append(f"| {s['kind']} | {s['library']} | {s['config']} | {', '.join(s['functions'])} | {s['text']} | "
                     f"{s['rodata']} | {s['data']} | {s['bss']} | {s['coefficient_bytes']} | {s['total']} | "
                     f"{', '.join(s['libc']) or '—'} |")
    return lines


def ram_table(result: dict) -> list[str]:
    idx = index(result["rows"])
    kinds = {f.kind for f in F.FAMILIES if f.ram_table}
    lines = ["| function | config | RAM bytes at block 1 | RAM bytes at block 64 |", "|---|---|---:|---:|"]
    seen = set()
    for r in result["rows"]:
        if r["kind"] not in kinds or r["mode"] != "block64" or not r["config"].endswith("O2"):
            continue
        k = (r["function"], r["config"])
        if k in seen:
            continue
        seen.add(k)
        b1 = idx.get(row_key(r["kind"], r["function"], r["config"], "block1"))
        lines.append(f"| {r['function']} | {r['config']} | {b1['ram_bytes'] if b1 else '—'} | {r['ram_bytes']} |")
    return lines


def markdown(result: dict, budget: dict | None = None) -> str:
    host = result.get("host_throughput") or {}
    parts = [
        "# Benchmark results",
        "",
        "Generated by `python benchmarks/run.py`. **Instruction counts are exact** (Unicorn "
        "emulation of the arm-none-eabi-gcc build); **cycles are estimated cycles (model)** from "
        "`benchmarks/timing_model.py` (ARM TRM timings, zero wait states), worst case of the "
        "model's ranges unless marked best case. Not measured on silicon.",
        "",
        f"Compiler: `{result['compiler']}`; flags `-mthumb -mfloat-abi=soft -O2|-Os` plus "
        f"`{' '.join(f for f in result['flags'] if f not in ('-mthumb', '-mfloat-abi=soft'))}`; "
        f"{result['cmsis_dsp']}. Every emulated output is checked bit for bit against a host "
        "reference.",
        "",
        "## Ours vs CMSIS-DSP (per sample; atan2 per call)",
        "",
        *comparison_table(result),
        "",
        "## Goals (issue 5)",
        "",
        *goals_table(result["goals"]),
        "",
        *budget_section(budget),
        "## Cortex-M0+",
        "",
        M0PLUS_NOTE,
        "",
        *core_table(result, M0PLUS),
        "",
        "## Every generated kernel",
        "",
        *other_kernels_table(result),
        "",
        "## Code size (bytes, `--gc-sections` closure of the functions listed)",
        "",
        *size_table(result),
        "",
        "CMSIS-DSP keeps its coefficients in a user array (counted in the column \"coefficient "
        "array\"); ours compiles them into the code. libc functions (newlib) are listed, not counted.",
        "",
        "## RAM state bytes",
        "",
        *ram_table(result),
        "",
        "## Host throughput (host-dependent, not part of the regression check)",
        "",
    ]
    if "samples_per_second" in host:
        parts.append(f"`{host['kernel']}` through bindings/ (cffi, host gcc -O2) on {host['samples']:,} "
                     f"samples: **{host['samples_per_second'] / 1e6:.1f} M samples/s** "
                     f"({host['machine']}, Python {host['python']}; {host['note']}).")
    else:
        parts.append(f"not measured: {host.get('error', 'skipped')}")
    parts.append("")
    return "\n".join(parts)


def chart(result: dict, path: Path) -> None:
    """Block-64 estimated cycles per sample, ours beside each family's primary CMSIS function."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    idx = index(result["rows"])
    pairs = [(f.kind, f.chart_ours, f.primary) for f in F.FAMILIES if f.cmsis]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
    for ax, cfg in zip(axes, ("M3-O2", "M4-O2")):
        labels, ours, cms = [], [], []
        for kind, o, c in pairs:
            cr = idx.get(row_key(kind, c, cfg, "block64"))
            orow = idx.get(row_key(kind, o, cfg, "block64")) if o else None
            if not cr:
                continue
            labels.append(f"{kind}\n{o or 'not generated'}")
            ours.append(orow["cycles_per_sample"] if orow else 0)
            cms.append(cr["cycles_per_sample"])
        x = range(len(labels))
        ax.bar([i - 0.2 for i in x], ours, 0.4, label="libcompass")
        ax.bar([i + 0.2 for i in x], cms, 0.4, label="CMSIS-DSP")
        ax.set_xticks(list(x))
        ax.set_xticklabels(labels, fontsize=8)
        ax.set_title(f"{cfg}, block 64")
        ax.set_ylabel("estimated cycles per sample (model)")
        ax.legend(fontsize=8)
    fig.suptitle("Estimated cycles (model), zero wait states — not silicon measurements", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def budget_section(budget: dict | None, level: str = "##") -> list[str]:
    """The cycle budget (budget.py) under its heading, or nothing without one."""
    if budget is None:
        return []
    return [f"{level} Cycle budget (issue 18)", "", *budget_markdown(budget), ""]


def update_readme(md_table: str, readme: Path = README) -> None:
    """Replace the text between the results markers of a README (if it has them)."""
    begin, end = "<!-- results:begin -->", "<!-- results:end -->"
    if not readme.exists():
        return
    text = readme.read_text()
    if begin not in text or end not in text:
        return
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(head + begin + "\n" + md_table + "\n" + end + tail)


def write(result: dict, out_dir: Path = BENCH, budget: dict | None = None) -> None:
    """results.json, results.md, results.png (and budget.json) into out_dir; for the
    repository's own run (out_dir = benchmarks/) also both READMEs' tables."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / RESULTS_JSON.name).write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    (out_dir / RESULTS_MD.name).write_text(markdown(result, budget))
    if budget is not None:
        B.write(budget, out_dir)
    chart(result, out_dir / RESULTS_PNG.name)
    log(f"wrote results.json, results.md, results.png in {out_dir}")
    if out_dir.resolve() != BENCH.resolve():
        return
    update_readme("\n".join(comparison_table(result) + ["", *goals_table(result["goals"])]))
    # The project README shows the goals; the full tables live in benchmarks/.
    update_readme("\n".join(goals_table(result["goals"]) + ["", *budget_section(budget, "###"), M0PLUS_NOTE, "",
                                                           *core_table(result, M0PLUS)] + [
        "", "Full tables: [benchmarks/results.md](benchmarks/results.md) (`compassgen bench`). "
        "Instruction counts are exact; cycles are estimated cycles (model), zero-wait-state memory."]),
        PROJECT_README)
