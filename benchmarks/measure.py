"""What is measured and how: the plan (an adapter per manifest kernel and per CMSIS-DSP
counterpart, families.py), every config built and run in the emulator, every output
checked against a host reference, and the code-size closures.

The result is the dict written to results.json: one row per (kind, function, config,
mode), keyed by ``row_key``.
"""
from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

from . import build, cmsis_source, emulator, kernels as K, timing_model as tm
from . import families as F

QUICK_CONFIGS = ("M3-O2", "M4-O2")
OURS = "libcompass"                                # the library field of our rows
BLOCK = {"block1": 1, "block64": 64, "step": 1}     # samples per measured call


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def check_tools() -> list[str]:
    missing = []
    if not build.have_compiler():
        missing.append("arm-none-eabi-gcc with newlib (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)")
    if emulator.IMPORT_ERROR is not None:
        missing.append(f"unicorn/capstone/pyelftools ({emulator.IMPORT_ERROR}); pip install -e '.[bench]'")
    return missing


def row_key(kind: str, function: str, config: str, mode: str) -> str:
    return f"{kind}|{function}|{config}|{mode}"


def index(rows: list[dict]) -> dict:
    return {r["key"]: r for r in rows}


def config_order(cfg: str) -> int:
    order = [c.name for c in build.CONFIGS]
    return order.index(cfg) if cfg in order else 99


def kernels_by_kind(manifest: dict) -> dict:
    out: dict = {}
    for name, entry in manifest["kernels"].items():
        out.setdefault(entry.get("kind", name), []).append((name, entry))
    return out


def plan(manifest: dict, quick: bool, reference) -> list:
    """[(kind, adapter, modes)]: what is measured on every config: our kernels in manifest
    order, then the CMSIS-DSP counterparts family by family (the primary only if quick)."""
    items = []
    by_kind = kernels_by_kind(manifest)
    for kind, entries in by_kind.items():
        for name, entry in entries:
            family = F.family_of(kind, entry)
            if family is None or (quick and not family.quick):
                continue
            adapters = family.ours.for_kernel(name, entry, manifest, reference)
            for adapter in adapters if isinstance(adapters, list) else [adapters]:   # OurCall: several
                items.append((kind, adapter, family.modes))
    for family in F.FAMILIES:
        if quick and not family.quick:
            continue
        ours = by_kind[family.kind][0][1] if family.kind in by_kind else None
        for func in family.cmsis[: 1 if quick else None]:
            adapter = family.cmsis_adapter.beside(func, ours)
            if adapter is not None:
                items.append((family.kind, adapter, F.BLOCK_MODES))
    return items


def variant_plans(quick: bool) -> list:
    """[(family, library directory, manifest, [(kind, adapter, modes)])]: every family's
    variant-library kernel (families.Variant), generated into the cache, its rows
    labelled by families.variant_label and marked with the variant's tag."""
    from compassgen.kernels import VARIANTS
    from compassgen.pipeline import spec_library

    out = []
    for family in F.FAMILIES:
        if family.variant is None or (quick and not family.quick):
            continue
        _, directory = spec_library(family.variant.library, VARIANTS[family.variant.library])
        manifest = json.loads((directory / "manifest.json").read_text())
        reference = K.HostReference(directory)
        items = []
        for name, entry in kernels_by_kind(manifest).get(family.kind, []):
            adapter = family.ours.for_kernel(name, entry, manifest, reference)
            adapter.label = F.variant_label(adapter.label, family)
            adapter.variant = family.variant.tag
            items.append((family.kind, adapter, family.modes))
        out.append((family, directory, manifest, items))
    return out


def measure(library_dir: Path, quick: bool = False, configs: tuple[str, ...] | None = None,
            variants: bool = False) -> dict:
    """Every config (quick: QUICK_CONFIGS; or the ones named in `configs`) on the plan;
    with `variants`, the families' variant libraries too (the repository's run)."""
    missing = check_tools()
    if missing:
        raise SystemExit("benchmark tools missing:\n  " + "\n  ".join(missing))
    manifest = json.loads((Path(library_dir) / "manifest.json").read_text())
    log(f"fetching CMSIS-DSP sources (cached in {cmsis_source.CACHE}) ...")
    root = cmsis_source.source_dir()
    chosen = configs if configs is not None else QUICK_CONFIGS if quick else None
    configs = [c for c in build.CONFIGS if chosen is None or c.name in chosen]
    reference = K.HostReference(library_dir)
    items = plan(manifest, quick, reference)
    extra = variant_plans(quick) if variants else []
    total = len(configs) * sum(len(m) for _, _, m in items + [i for *_, its in extra for i in its])
    done = 0
    t0 = time.time()
    rows, sizes = [], []
    for cfg in configs:
        log(f"building {cfg.name} ({' '.join(cfg.flags)}) ...")
        image = build.build_image(cfg, manifest, library_dir, root, log=log)
        runs = [(image, items)]
        for _, directory, vmanifest, vitems in extra:
            runs.append((build.build_image(cfg, vmanifest, directory, root, log=log), vitems))
        for image, its in runs:
            machine = emulator.Machine(image.elf, cfg.core)
            for kind, adapter, modes in its:
                for mode in modes:
                    done += 1
                    log(f"[{done:3d}/{total}] {cfg.name:6s} {adapter.label:34s} {mode:8s} "
                        f"({time.time() - t0:5.1f} s)")
                    rows.append(measured_row(machine, cfg, kind, adapter, mode))
                if not quick:
                    sizes.append(size_row(image, kind, adapter))
    by_kind = kernels_by_kind(manifest)
    return {
        "schema": 1,
        "what": "instructions: exact (Unicorn emulation); cycles: estimated cycles (model), "
                "benchmarks/timing_model.py, zero wait states; 'cycles' = worst case of the "
                "model's ranges (hi), 'cycles_lo' = best case",
        "compiler": build.compiler_version(),
        "flags": build.COMMON_FLAGS,
        "cmsis_dsp": f"cmsisdsp {cmsis_source.CMSIS_VERSION} (PyPI sdist), ARM_MATH_LOOPUNROLL",
        "quick": quick,
        "manifest_kernels": sorted(manifest["kernels"]),
        "missing_kinds": [f.kind for f in F.FAMILIES if f.kind not in by_kind],
        "rows": rows,
        "sizes": sizes,
        "model_rules": tm.RULES,
        "host_reference": reference.error or "bindings/ (cffi) build of libcompass/",
    }


def measured_row(machine, cfg, kind: str, adapter, mode: str) -> dict:
    """One (kernel, config, mode) run in the emulator: the results.json row."""
    block = BLOCK[mode]
    run = adapter.run(machine, block, step=True) if mode == "step" else adapter.run(machine, block)
    row = {
        "key": row_key(kind, adapter.label, cfg.name, mode),
        "kind": kind, "library": adapter.library, "function": adapter.label,
        "config": cfg.name, "core": cfg.core, "opt": cfg.opt, "mode": mode,
        "samples": run.samples, "instructions": run.instructions,
        "cycles": run.hi, "cycles_lo": run.lo,
        "instructions_per_sample": round(run.instructions / run.samples, 3),
        "cycles_per_sample": round(run.hi / run.samples, 3),
        "cycles_lo_per_sample": round(run.lo / run.samples, 3),
        "ram_bytes": adapter.ram_bytes(machine, block),
        "verified": run.verified, "note": run.note,
        "error_deg": getattr(run, "error_deg", None),
        "by_rule": {k: list(v) for k, v in sorted(run.by_rule.items())},
    }
    if getattr(adapter, "variant", None):
        row["variant"] = adapter.variant
    return row


def size_row(image, kind, adapter) -> dict:
    if adapter.library == "CMSIS-DSP":
        groups = ["cmsis"]
        funcs = adapter.functions
    else:
        groups = ["ours"]
        funcs = [adapter.init, adapter.process] if hasattr(adapter, "process") else list(adapter.functions)
    closure = image.closure(funcs, groups)
    row = {"kind": kind, "library": adapter.library, "function": adapter.label,
           "config": image.config.name, "functions": funcs, **closure,
           "coefficient_bytes": adapter.const_bytes() if hasattr(adapter, "const_bytes") else 0,
           "libc": image.libc_calls(funcs, groups)}
    row["total"] = row["text"] + row["rodata"] + row["data"] + row["coefficient_bytes"]
    per_fn = {}
    for f in funcs + ([adapter.step] if hasattr(adapter, "step") else []):
        per_fn[f] = image.closure([f], groups)
    row["per_function"] = per_fn
    return row


def host_throughput(library_dir: Path, n: int = 1_000_000) -> dict | None:
    """lc_fir_process through bindings/ on the host: host-dependent, never checked."""
    try:
        from compassgen.pipeline import load_library
        lib = load_library(library_dir)
        fir = lib["fir"]
        x = K.test_signal(n)
        best = float("inf")
        for _ in range(5):
            fir.reset()
            t = time.perf_counter()
            fir.process(x)
            best = min(best, time.perf_counter() - t)
        return {"kernel": "lc_fir_process", "samples": n, "seconds": best,
                "samples_per_second": n / best, "machine": platform.processor() or platform.machine(),
                "python": platform.python_version(), "note": "host-dependent; best of 5; not checked"}
    except Exception as exc:  # reported, not hidden
        return {"error": f"{type(exc).__name__}: {exc}"}
