"""Write the whole generated library: headers, sources and manifest.json.

Output is a pure function of the design objects (no dates, no paths, no host names),
so CI can regenerate and compare byte for byte."""
from __future__ import annotations

import hashlib
import json
import shutil
import tempfile
from pathlib import Path

from ..design.target import TargetDesign, design_target
from .build_files import emit_build_files
from .common_c import emit_fixed_header, fixed_header_name
from .cycle_budget import manifest_entry, sources_sha256
from .kernel import EmittedKernel

MANIFEST_VERSION = 1
# Only these paths below the output directory are ours; anything else there is the
# user's and is left alone (top-level files we emit: manifest.json, CMakeLists.txt,
# sources.mk, are overwritten).
GENERATED_DIRS = ("include", "src", "cmake")


def spec_sha256(spec_dict: dict) -> str:
    """SHA-256 of the canonical spec: JSON with sorted keys and no spaces."""
    canonical = json.dumps(spec_dict, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def origin(spec_name: str, version: str, digest: str) -> str:
    """What every banner says the file was generated from."""
    return f"{spec_name} by compassgen {version} (spec SHA-256 {digest})"


def assemble_library(prefix: str, kernels: list[EmittedKernel], spec_dict: dict, spec_name: str,
                     version: str, target: TargetDesign | None = None, budgets: list[dict] = ()) -> dict[str, str]:
    """All generated files as {relative path: text}: the shared fixed-point header (with the
    generator version and spec digest macros), every emitted kernel (in the given order, which the manifest keeps),
    manifest.json and the firmware build files. spec_name is the banner's origin(); target
    (default: the generic core) picks the header's square root and the build files' C dialect;
    budgets: loaded budget files, the one measured on these sources goes into the manifest
    (cycle_budget.py)."""
    target = target or design_target(None)
    digest = spec_sha256(spec_dict)
    files = {f"include/{fixed_header_name(prefix)}": emit_fixed_header(prefix, spec_name, version, digest,
                                                                       rom_tables=True, sqrt=target.sqrt)}
    for kernel in kernels:
        files.update(kernel.files)
    manifest = {
        "manifest_version": MANIFEST_VERSION,
        "generator": "compassgen",
        "generator_version": version,
        "spec_sha256": digest,
        "spec": spec_dict,
        "prefix": prefix,
        "fixed_point_header": fixed_header_name(prefix),
        "target": target.as_dict(),
        "sources": sorted(path for path in files if path.startswith("src/")),
        "kernels": {kernel.name: kernel.manifest for kernel in kernels},
        "cycle_budget": manifest_entry(list(budgets), digest, sources_sha256(files)),
    }
    files["manifest.json"] = json.dumps(manifest, indent=2) + "\n"
    # Firmware build files (CMakeLists.txt, sources.mk): the same source list.
    files.update(emit_build_files(prefix, manifest["sources"], spec_name, target.c_standard))
    return files


def write_library(files: dict[str, str], out_dir: Path) -> list[Path]:
    """Replace the generated part of out_dir atomically enough for a build tree:
    everything is written to a temporary sibling first, then moved into place, so a
    failure half-way leaves the previous library intact."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".staging-", dir=out_dir))
    try:
        for rel, text in files.items():
            path = staging / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8", newline="\n")
        for sub in GENERATED_DIRS:
            if (out_dir / sub).exists():
                shutil.rmtree(out_dir / sub)
        written = []
        for rel in sorted(files):
            target = out_dir / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            (staging / rel).replace(target)
            written.append(target)
        return written
    finally:
        shutil.rmtree(staging, ignore_errors=True)
