"""The libraries a mutation run tests: which generated files belong to which kernel family
(through the registry: what each family's emitter writes), and copies of the fresh
library reduced to the kernels one family's C needs, with one file mutated.

A reduced library holds the family's sources and those of every family whose header they
include (transitively: the compass needs the filters, the calibration and the heading,
which needs atan2), all headers, and a manifest listing only those kernels. It compiles
in a fraction of the time of the whole library; the run checks that the family's tests
pass on the reduced original before it relies on it (else the whole library is used)."""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

from .. import __version__
from ..codegen.generate import origin
from ..kernels import FAMILIES

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


# Names the library a test session loads instead of the committed libcompass/
# (tests/conftest.py's `library` fixture, tests/helpers/ctools.py's LIBCOMPASS).
LIBRARY_ENV = "COMPASSGEN_TEST_LIBRARY"


def emitted_files(designs) -> dict[str, list[str]]:
    """{kernel family: the relative paths its emitter writes (include/..., src/...)}, for
    the spec's target as pipeline.emit_library emits them."""
    stamp = origin("mutants", __version__, "0" * 64)
    found = {}
    for name, design in designs.kernels.items():
        family = FAMILIES[name]
        options = family.target_options(designs.target) if family.target_options is not None else {}
        found[name] = sorted(family.emit(design, designs.prefix, stamp, **options).files)
    return found


def owners(files: dict[str, list[str]], folder: str = "src") -> dict[str, str]:
    """{file name in `folder`: the family that writes it}."""
    return {Path(rel).name: name for name, rels in files.items() for rel in rels if rel.startswith(folder + "/")}


def needed_kernels(library: Path, files: dict[str, list[str]], kernel: str) -> list[str]:
    """The families whose sources `kernel`'s C needs: itself and, through the headers its
    sources (and theirs) include, the families that write those headers, in registry order."""
    headers = owners(files, "include")
    needed, todo = {kernel}, [kernel]
    while todo:
        name = todo.pop()
        for rel in files[name]:
            for included in _includes(library, rel):
                family = headers.get(included)
                if family is not None and family not in needed:
                    needed.add(family)
                    todo.append(family)
    return [name for name in files if name in needed]


def _includes(library: Path, rel: str, seen: set | None = None) -> set[str]:
    """The quoted includes of one file, followed through the library's own headers."""
    seen = set() if seen is None else seen
    path = library / rel
    if not path.is_file():
        return seen
    for name in _INCLUDE.findall(path.read_text()):
        if name not in seen:
            seen.add(name)
            _includes(library, f"include/{name}", seen)
    return seen


def write_copy(original: Path, out: Path, kernels: list[str] | None, files: dict[str, list[str]],
               mutated: tuple[str, str] | None = None) -> Path:
    """A copy of the library at `original` in `out`: every header, the sources and manifest
    entries of `kernels` (None: all), and `mutated` = (source file name, its new text)."""
    manifest = json.loads((original / "manifest.json").read_text())
    keep = list(manifest["kernels"]) if kernels is None else kernels
    sources = sorted(rel for name in keep for rel in files[name] if rel.startswith("src/"))
    manifest["kernels"] = {name: entry for name, entry in manifest["kernels"].items() if name in keep}
    manifest["sources"] = sources
    shutil.copytree(original / "include", out / "include")
    (out / "src").mkdir(parents=True)
    for rel in sources:
        shutil.copyfile(original / rel, out / rel)
    if mutated is not None:
        name, text = mutated
        (out / "src" / name).write_text(text)
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return out
