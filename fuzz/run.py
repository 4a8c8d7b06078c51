"""Build the libFuzzer harnesses against libcompass/src/*.c and run each for a bounded time.

    python fuzz/run.py [--seconds 60] [--family filters ...] [--corpus-root fuzz/corpus]

Each family keeps a persistent corpus in <corpus-root>/<family>/ (a small seed corpus is
committed in fuzz/corpus/); libFuzzer adds the new inputs it finds there. Crashes are
written to fuzz/build/artifacts/. Prints the executions per fuzzer
(stat::number_of_executed_units of -print_final_stats=1) and exits non-zero when a
fuzzer failed.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from compassgen.kernels import fuzz_harnesses

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
LIBRARY = REPO / "libcompass"
BUILD = HERE / "build"
CORPUS = HERE / "corpus"

# family -> (harness source, -max_len), for every harness the kernel registry lists.
FAMILIES = {h.name: (h.source, h.max_len) for h in fuzz_harnesses()}
VARIANT_OF = {h.name: h.variant for h in fuzz_harnesses()}


def library_dir(family: str) -> Path:
    """The library a harness is built against: the committed one, or its variant generated
    into the cache (compassgen.pipeline.spec_library, rewritten only on change)."""
    variant = VARIANT_OF[family]
    if variant is None:
        return LIBRARY
    from compassgen.kernels import VARIANTS
    from compassgen.paths import cache_dir
    from compassgen.pipeline import spec_library

    return spec_library(variant, VARIANTS[variant], cache_dir("fuzz-variants"))[1]
SANITIZE = ["-fsanitize=fuzzer,address,undefined", "-fno-sanitize-recover=all"]


def find_clang() -> str | None:
    for name in (os.environ.get("CLANG"), "clang", "clang-14"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def fuzzer_supported(clang: str, build_dir: Path = BUILD) -> bool:
    """True when clang links -fsanitize=fuzzer (the libFuzzer runtime is installed)."""
    build_dir.mkdir(parents=True, exist_ok=True)
    probe = build_dir / "probe.c"
    probe.write_text("#include <stdint.h>\n#include <stddef.h>\n"
                     "int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n")
    proc = subprocess.run([clang, *SANITIZE, str(probe), "-o", str(build_dir / "probe")], capture_output=True, text=True)
    return proc.returncode == 0


def build(family: str, clang: str | None = None, build_dir: Path = BUILD) -> Path:
    clang = clang or find_clang()
    if clang is None:
        raise RuntimeError("clang not found")
    library = library_dir(family)
    bounds_dir = build_dir / family
    bounds_dir.mkdir(parents=True, exist_ok=True)
    subprocess.run([sys.executable, str(HERE / "gen_bounds.py"), str(bounds_dir / "fuzz_bounds.h"), str(library)],
                   check=True)
    source, _ = FAMILIES[family]
    binary = build_dir / f"fuzz_{family}"
    cmd = [clang, "-g", "-O1", "-std=c99", "-D_DEFAULT_SOURCE", *SANITIZE,
           "-I", str(library / "include"), "-I", str(bounds_dir), "-I", str(HERE),
           str(HERE / source), *sorted(str(p) for p in (library / "src").glob("*.c")), "-lm", "-o", str(binary)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"building {family} failed:\n{' '.join(cmd)}\n{proc.stderr}")
    return binary


@dataclass
class Result:
    family: str
    returncode: int
    executions: int
    log: str


def run(family: str, seconds: int, corpus_root: Path = CORPUS, build_dir: Path = BUILD,
        binary: Path | None = None) -> Result:
    binary = binary or build(family, build_dir=build_dir)
    corpus = corpus_root / family
    corpus.mkdir(parents=True, exist_ok=True)
    artifacts = build_dir / "artifacts"
    artifacts.mkdir(parents=True, exist_ok=True)
    _, max_len = FAMILIES[family]
    cmd = [str(binary), str(corpus), f"-max_total_time={seconds}", "-print_final_stats=1",
           f"-max_len={max_len}", "-timeout=10", "-rss_limit_mb=2048",
           f"-artifact_prefix={artifacts}/{family}-"]
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=seconds + 120)
    log = proc.stdout + proc.stderr
    m = re.findall(r"stat::number_of_executed_units:\s*(\d+)", log)
    return Result(family, proc.returncode, int(m[-1]) if m else 0, log)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=int, default=60)
    ap.add_argument("--family", action="append", choices=sorted(FAMILIES), help="default: all")
    ap.add_argument("--corpus-root", type=Path, default=CORPUS)
    args = ap.parse_args(argv)
    failed = False
    for family in args.family or list(FAMILIES):
        r = run(family, args.seconds, args.corpus_root)
        status = "ok" if r.returncode == 0 else f"FAILED (exit {r.returncode})"
        print(f"{family:10s} executions {r.executions:>10d}  {status}", flush=True)
        if r.returncode != 0:
            failed = True
            print("\n".join(r.log.splitlines()[-60:]), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
