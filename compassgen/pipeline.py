"""The steps the command line chains: spec -> designs -> C files -> compiled library ->
measured errors -> report. Each walks the kernel registry (compassgen/kernels.py)."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

from .bindings.api import Library
from . import __version__
from .codegen.cycle_budget import load as load_budgets
from .codegen.generate import GENERATED_DIRS, assemble_library, origin, spec_sha256, write_library
from .design.library import LibraryDesign
from .design.spec import Spec, SpecError, load_spec, parse_spec, spec_to_dict
from .kernels import REGISTRY
from .paths import budget_files, cache_dir, find_data
from .report.context import ReportContext
from .outputs import staged_folder
from .report.full import REPORT_NAME, write_full_report
from .verify.measure import measure_errors as measure_with
from .verify.repoimu import DATA_FILE as REPOIMU_FILE
from .verify.repoimu import REPOIMU_AXES, run_repoimu


def design_library(spec: Spec) -> LibraryDesign:
    """Design every kernel family the spec asks for, in registry order (a family may
    use the designs of the ones before it)."""
    designed: dict = {}
    for family in REGISTRY:
        design = family.design(spec, designed)
        if design is not None:
            designed[family.name] = design
    return LibraryDesign(spec=spec, kernels=designed, families=tuple(f.name for f in REGISTRY))


def emit_library(designs: LibraryDesign, spec_dict: dict, spec_name: str) -> dict[str, str]:
    """Every generated file of the library as {relative path: text}, for the spec's target
    (a family's target_options turn the target into its emitter's keyword arguments)."""
    families = {f.name: f for f in REGISTRY}
    stamp = origin(spec_name, __version__, spec_sha256(spec_dict))
    target = designs.target
    kernels = []
    for name, design in designs.kernels.items():
        family = families[name]
        options = family.target_options(target) if family.target_options is not None else {}
        kernels.append(family.emit(design, designs.prefix, stamp, **options))
    return assemble_library(designs.prefix, kernels, spec_dict, stamp, __version__, target,
                            budgets=load_budgets(budget_files()))


def load_library(library_dir: Path, **build_options) -> Library:
    """Compile (cached) and load a generated library, each kernel in its registry wrapper."""
    return Library(library_dir, {f.name: f.binding for f in REGISTRY if f.binding is not None}, **build_options)


def measure_errors(designs: LibraryDesign, library: Library, seed: int = 0) -> dict:
    """The C against the float designs on the test and worst-case signals (verify.measure)."""
    return measure_with(designs, library, REGISTRY, seed)


def report_sections(designs: LibraryDesign) -> list[tuple[str, Callable]]:
    """(kernel name, its report section) for every designed kernel that has one."""
    return [(f.name, f.report) for f in REGISTRY if f.report is not None and designs.get(f.name) is not None]


def write_report(designs: LibraryDesign, library: Library | None, out_dir: Path, measured: dict | None = None,
                 progress: Callable[[str], None] = lambda message: None) -> tuple[Path, Path]:
    """report.md and report.html for the library (see report.full), with the RepoIMU
    recording check when the library has a heading kernel and the recording is there.
    Everything is rendered into a staging folder first and moved into out_dir at the end:
    a failed or interrupted run leaves the previous report as it was."""
    checks = {}
    if library is not None and designs.get("heading") is not None and find_data(REPOIMU_FILE) is not None:
        progress("RepoIMU recording through the heading")
        checks["repoimu"] = repoimu_check(base=spec_to_dict(designs.spec))
    out_dir = Path(out_dir)
    if (out_dir / REPORT_NAME).exists():
        progress(f"replacing the report in {out_dir}")
    with staged_folder(out_dir) as staging:
        ctx = ReportContext(designs, library, staging, measured or {}, checks)
        md, page = write_full_report(ctx, report_sections(designs), progress)
    return out_dir / md.name, out_dir / page.name


def variant_library(name: str, heading: dict | None = None, atan2: dict | None = None,
                    declination: dict | None = None, build_root: Path | None = None, base: dict | None = None):
    """Generate and compile a heading-only library with the given [heading] / [atan2] /
    [declination] tables (e.g. remapped axes), the others taken from `base` (a spec dict;
    default: the thesis spec), in the cache folder. Returns (LibraryDesign,
    bindings.api.Library, library directory)."""
    build_root = Path(build_root) if build_root is not None else cache_dir("variants")
    base = base if base is not None else spec_to_dict(load_spec())
    data = {"library": base["library"], "sampling": base["sampling"],
            "heading": heading if heading is not None else base.get("heading", {}),
            "atan2": atan2 if atan2 is not None else base.get("atan2", {}),
            "declination": declination if declination is not None else base.get("declination", {"degrees": 0.0})}
    designs, out = spec_library(name, data, build_root)
    return designs, load_library(out, build_dir=Path(build_root) / name / "cffi"), out


def spec_library(name: str, data: dict, build_root: Path | None = None) -> tuple[LibraryDesign, Path]:
    """Generate the library of a spec dict into <build_root>/<name>/libcompass (default
    root: the cache's variants folder), rewritten only when a file would change. Returns
    (LibraryDesign, library directory)."""
    build_root = Path(build_root) if build_root is not None else cache_dir("variants")
    spec = parse_spec(data, source=f"<variant {name}>")
    designs = design_library(spec)
    out = build_root / name / "libcompass"
    refresh_library(emit_library(designs, spec_to_dict(spec), f"variant {name}"), out)
    return designs, out


def target_library(name: str, target: dict, build_root: Path | None = None, base: dict | None = None):
    """The whole library of `base` (a spec dict; default: the thesis spec) generated for
    another [target] table (e.g. {"core": "avr", "on_device_fit": False}), in the cache
    folder, not compiled. Returns (LibraryDesign, library directory)."""
    build_root = Path(build_root) if build_root is not None else cache_dir("targets")
    base = base if base is not None else spec_to_dict(load_spec())
    spec = parse_spec({**base, "target": target}, source=f"<target {name}>")
    designs = design_library(spec)
    out = build_root / name / "libcompass"
    refresh_library(emit_library(designs, spec_to_dict(spec), f"target {name}"), out)
    return designs, out


def refresh_library(files: dict[str, str], out: Path) -> None:
    """Write the library's files into out unless they are there already, unchanged and with
    no other generated file beside them (the build caches keep their timestamps)."""
    out = Path(out)
    present = {str(p.relative_to(out)) for folder in GENERATED_DIRS if (out / folder).is_dir()
               for p in (out / folder).rglob("*") if p.is_file()}
    ours = {rel for rel in files if rel.split("/")[0] in GENERATED_DIRS}
    current = {rel: (out / rel).read_text() for rel in files if (out / rel).exists()}
    if current != files or present != ours:
        write_library(files, out)


def repoimu_check(path: Path | None = None, write_csv: Path | None = None, base: dict | None = None) -> dict:
    """The RepoIMU roll recording through a heading library generated for its axes, the
    other heading settings from `base` (a spec dict; default: the thesis spec)."""
    heading = dict((base or spec_to_dict(load_spec())).get("heading", {}))
    heading.update(mag_axes=REPOIMU_AXES, accel_axes=REPOIMU_AXES)
    designs, library, _ = variant_library("repoimu", heading=heading, base=base)
    return run_repoimu(library, designs.heading, path, write_csv)


def library_designs(library_dir: Path, spec_path: Path | None = None) -> tuple[LibraryDesign, dict]:
    """The designs of a generated library, from the spec its manifest.json records, and that
    manifest. With spec_path, the spec file must be the one the library was generated from."""
    manifest_path = Path(library_dir) / "manifest.json"
    if not manifest_path.is_file():
        raise FileNotFoundError(f"{manifest_path} not found: generate the library first (compassgen generate "
                                f"--out {library_dir})")
    manifest = json.loads(manifest_path.read_text())
    spec = parse_spec(manifest["spec"], source=str(manifest_path))
    if spec_path is not None and load_spec(spec_path) != spec:
        raise SpecError("<spec>", f"{library_dir} was generated from a different spec than {spec_path}: "
                                  f"regenerate it (compassgen generate --spec {spec_path} --out {library_dir})",
                        str(spec_path))
    return design_library(spec), manifest
