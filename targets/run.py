"""`python -m compassgen.targets.run` (in the repo: `.venv/bin/python -m targets.run`):
run the target matrix on a library, measure its footprint, and write
targets/results.json (bit-exactness and the counted costs per target),
targets/footprint.json + footprint.md and the README's tables between
<!-- targets:begin --> and <!-- targets:end -->."""
from __future__ import annotations

import argparse
import json
import re
import tempfile
from pathlib import Path

from . import footprint, matrix
from .platforms import BY_NAME, TARGETS

HERE = Path(__file__).resolve().parent
# the costs the README shows: (probe name, what)
COSTS = (("fir_block", "FIR, a sample of a 64-sample block"), ("fir_step", "FIR, one step() call"),
         ("iir_block", "IIR, a sample of a 64-sample block"), ("iir_step", "IIR, one step() call"),
         ("atan2", "atan2, one call"), ("heading", "heading, one call"), ("compass_step", "compass step, one sample"),
         ("compass_step_front_end", "compass step with an accelerometer calibration and the mounting alignment"),
         ("disturbance_update", "disturbance check, one sample"), ("wmm_table_lookup", "WMM table, one lookup"),
         ("calibration_correct", "calibration correct, one sample"),
         ("calibration_ellipse_finish", "ellipse fit finish"),
         ("setreset_update", "set/reset, one pulse pair"), ("setreset_correct", "set/reset, one sample between pulses"),
         ("frame_check_alignment", "mounting alignment check"))
MARKERS = ("<!-- targets:begin -->", "<!-- targets:end -->")


def run_matrix(library: Path, work: Path) -> dict:
    host = matrix.run(BY_NAME["host"], matrix.build(BY_NAME["host"], library, work / "host"))
    rows = {}
    for t in TARGETS:
        if not t.runs or t.name == "host":
            continue
        run = matrix.run(t, matrix.build(t, library, work / t.name))
        rows[t.name] = {
            "bit_exact": run.checksums == t.expected(host.checksums) and run.statuses == host.statuses,
            "kernels": sorted(run.checksums),
            "costs": {name: {"total": total, "calls": count, "unit": unit}
                      for name, (total, count, unit) in run.costs.items()},
        }
    return {"host_checksums": host.checksums, "targets": rows}


def cost_table(results: dict) -> str:
    counted = [(n, r) for n, r in results["targets"].items() if r["costs"]]
    lines = ["| | " + " | ".join(f"{BY_NAME[n].title}, {next(iter(r['costs'].values()))['unit']}" for n, r in counted)
             + " |", "|---|" + "---:|" * len(counted)]
    for name, what in COSTS:
        cells = []
        for _, r in counted:
            c = r["costs"].get(name)
            cells.append(f"{c['total'] / c['calls']:.0f}" if c else "-")
        lines.append(f"| {what} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def matrix_table(results: dict) -> str:
    lines = ["| target | int | how | every kernel bit-exact with the host |", "|---|---:|---|---|"]
    for t in TARGETS:
        if t.name == "host":
            continue
        row = results["targets"].get(t.name)
        verdict = ("yes" if row["bit_exact"] else "**no**") if row else "compiled and analysed only"
        verdict += "".join(f"; {name} not run: {why}" for name, why in t.omits)
        lines.append(f"| {t.title} | {t.int_bits} | {t.note} | {verdict} |")
    return "\n".join(lines)


def readme_block(results: dict, fp: dict) -> str:
    titles = {t.name: t.name for t in TARGETS}
    libc = footprint.libc_calls(fp)
    libc_text = "; ".join(f"{n}: {', '.join(c) or 'none'}" for n, c in libc.items())
    return "\n".join([
        MARKERS[0],
        matrix_table(results), "",
        "Counted costs (`probe` lines of the same run; RISC-V: retired instructions, QEMU `-icount`; "
        "AVR: cycles, simavr Timer1), -O2:", "",
        cost_table(results), "",
        f"Footprint in bytes, code (text + rodata) / worst stack, {fp['options']} "
        "([targets/footprint.md](targets/footprint.md) has text, rodata, data, bss and the helper calls "
        "per kernel):", "",
        footprint.summary(fp, titles), "",
        f"C-library calls the compiler makes of initialisation loops (a `-nostdlib` firmware supplies "
        f"them): {libc_text}.",
        MARKERS[1],
    ])


def replace_block(text: str, block: str) -> str:
    pattern = re.compile(re.escape(MARKERS[0]) + ".*?" + re.escape(MARKERS[1]), re.S)
    if not pattern.search(text):
        raise ValueError(f"README has no {MARKERS[0]} ... {MARKERS[1]} block")
    return pattern.sub(lambda m: block, text)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--library", type=Path, default=Path("libcompass"))
    parser.add_argument("--out", type=Path, default=HERE, help="where results.json and footprint.* go")
    parser.add_argument("--readme", type=Path, default=Path("README.md"))
    args = parser.parse_args(argv)
    titles = {t.name: t.title for t in TARGETS}
    with tempfile.TemporaryDirectory() as tmp:
        results = run_matrix(args.library, Path(tmp) / "matrix")
        fp = footprint.measure(args.library, Path(tmp) / "footprint")
    (args.out / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    (args.out / "footprint.json").write_text(json.dumps(fp, indent=1) + "\n")
    (args.out / "footprint.md").write_text(
        "# Footprint of every kernel per target (generated by `python -m targets.run`)\n\n"
        f"Bytes, {fp['options']}; worst stack: -fstack-usage frames along the deepest call chain "
        "inside the library, helper frames not included (docs/portability.md).\n\n"
        + footprint.markdown(fp, titles) + "\n")
    if args.readme.exists():
        args.readme.write_text(replace_block(args.readme.read_text(), readme_block(results, fp)))
    bad = [n for n, r in results["targets"].items() if not r["bit_exact"]]
    print(f"targets: {len(results['targets'])} run, not bit-exact: {bad or 'none'}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
