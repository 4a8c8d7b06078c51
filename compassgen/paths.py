"""Default locations the commands read and write: one place for every path.

Outputs go where the user runs the command (relative paths below are taken against
the current folder), never into the installed package; compiled helpers (the cffi
modules, sweep harnesses, variant libraries, fetched CMSIS-DSP sources) go into a cache
folder: $COMPASSGEN_CACHE, else $XDG_CACHE_HOME/compassgen, else ~/.cache/compassgen."""
from __future__ import annotations

import os
from pathlib import Path

DEFAULT_SPEC = Path("compass.toml")
DEFAULT_LIBRARY_DIR = Path("libcompass")
DEFAULT_REPORT_DIR = Path("report")
DEFAULT_SWEEP_DIR = Path("sweep")
DEFAULT_BENCH_DIR = Path("bench")

PACKAGE_DIR = Path(__file__).resolve().parent
# A source checkout (the repository this package was installed from, editable): the
# folder above the package, holding pyproject.toml, data/ and benchmarks/.
CHECKOUT = PACKAGE_DIR.parent if (PACKAGE_DIR.parent / "pyproject.toml").is_file() else None
DATA_ENV = "COMPASSGEN_DATA"
CACHE_ENV = "COMPASSGEN_CACHE"


def cache_dir(*parts: str) -> Path:
    """A folder in the cache (created on use by whoever writes there)."""
    base = os.environ.get(CACHE_ENV)
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = str(Path(xdg) / "compassgen") if xdg else str(Path.home() / ".cache" / "compassgen")
    return Path(base).joinpath(*parts)


def data_dirs() -> list[Path]:
    """Where recordings are looked for: $COMPASSGEN_DATA (os.pathsep-separated), then the
    checkout's data/ folder."""
    dirs = [Path(p) for p in os.environ.get(DATA_ENV, "").split(os.pathsep) if p]
    if CHECKOUT is not None:
        dirs.append(CHECKOUT / "data")
    return dirs


def find_data(name: str) -> Path | None:
    """The recording `name` in the first data folder that has it, or None."""
    for base in data_dirs():
        path = base / name
        if path.is_file():
            return path.resolve()
    return None


def budget_files() -> list[Path]:
    """The cycle budgets the generator may embed (codegen/cycle_budget.py): the checkout's
    committed benchmarks/budget.json first, then ./bench/budget.json (`compassgen bench`)."""
    candidates = [DEFAULT_BENCH_DIR / "budget.json"]
    if CHECKOUT is not None:
        candidates.insert(0, CHECKOUT / "benchmarks" / "budget.json")
    return [p for p in candidates if p.is_file()]


def bench_results(library_dir: Path) -> Path | None:
    """The benchmark results of a library: ./bench/results.json (`compassgen bench`), or for
    the checkout's own library the committed benchmarks/results.json."""
    candidates = [DEFAULT_BENCH_DIR / "results.json"]
    if CHECKOUT is not None and Path(library_dir).resolve() == (CHECKOUT / "libcompass").resolve():
        candidates.insert(0, CHECKOUT / "benchmarks" / "results.json")
    return next((p for p in candidates if p.is_file()), None)
