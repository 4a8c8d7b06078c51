"""Compile a generated libcompass directory into a cffi (API mode) extension.

The declarations come from manifest.json (the signatures the generator wrote), the
code from the library's own src/*.c, compiled exactly as shipped. Builds are cached
in the user's cache folder (compassgen.paths.cache_dir("cffi")/<hash>): the hash covers
every input, so a regenerated library gets a fresh module and an unchanged one is not
rebuilt, and nothing is written next to the installed package."""
from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import sys
from pathlib import Path

import cffi

from ..paths import cache_dir

# Host build flags: optimised like firmware; the strict warning set is checked by
# tests/test_c_quality.py on the sources alone (cffi's own glue is not ours).
COMPILE_ARGS = ["-std=c99", "-O2"]
# COMPASSGEN_SANITIZE=address,undefined builds the extension with those sanitizers
# (every error fatal), for running the whole C test suite under them; AddressSanitizer
# also needs its runtime preloaded into Python (see tests/sanitizers/test_sanitizers.py).
SANITIZE_ENV = "COMPASSGEN_SANITIZE"


def sanitizer_args() -> list[str]:
    wanted = os.environ.get(SANITIZE_ENV, "").strip()
    if not wanted:
        return []
    return [f"-fsanitize={wanted}", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g"]


def cdef_from_manifest(manifest: dict) -> str:
    """C declarations for cffi, as each kernel's manifest entry lists them ("cdef":
    state structs with `...;` so cffi takes their layout from the real header)."""
    lines = []
    for entry in manifest["kernels"].values():
        lines.extend(entry["c"]["cdef"])
    return "\n".join(lines) + "\n"


def build(library_dir: Path, build_dir: Path | None = None, extra_args=()):
    """Compile (if needed) and import the extension; returns the cffi module (.ffi, .lib)."""
    library_dir = Path(library_dir).resolve()
    manifest_path = library_dir / "manifest.json"
    if not manifest_path.exists():
        raise FileNotFoundError(f"{manifest_path} not found: generate the library first")
    manifest = json.loads(manifest_path.read_text())
    sources = [library_dir / rel for rel in manifest["sources"]]
    headers = sorted((library_dir / "include").glob("*.h"))
    cdef = cdef_from_manifest(manifest)
    args = COMPILE_ARGS + sanitizer_args() + list(extra_args)

    digest = hashlib.sha256()
    for part in [cdef, " ".join(args), sys.version, cffi.__version__]:
        digest.update(part.encode())
    for path in sources + headers:
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    tag = digest.hexdigest()[:16]
    module_name = f"_libcompass_{tag}"
    out_dir = Path(build_dir if build_dir is not None else cache_dir("cffi")) / tag

    existing = sorted(out_dir.glob(f"{module_name}*.so")) + sorted(out_dir.glob(f"{module_name}*.pyd"))
    if not existing:
        ffi = cffi.FFI()
        ffi.cdef(cdef)
        includes = "".join(f'#include "{h["c"]["header"]}"\n' for h in manifest["kernels"].values())
        ffi.set_source(
            module_name,
            includes,
            sources=[str(s) for s in sources],
            include_dirs=[str(library_dir / "include")],
            extra_compile_args=args,
            extra_link_args=sanitizer_args(),
        )
        out_dir.mkdir(parents=True, exist_ok=True)
        ffi.compile(tmpdir=str(out_dir), verbose=False)
        existing = sorted(out_dir.glob(f"{module_name}*.so")) + sorted(out_dir.glob(f"{module_name}*.pyd"))
    if module_name in sys.modules:
        return sys.modules[module_name]
    spec = importlib.util.spec_from_file_location(module_name, existing[0])
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules[module_name] = module
    return module
