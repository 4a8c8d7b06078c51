"""A pytest subset against a build with AddressSanitizer and UndefinedBehaviorSanitizer
(bindings/build.py's COMPASSGEN_SANITIZE), in a subprocess with the ASan runtime preloaded
(as tests/test_sanitizers.py runs the C suites).

`compassgen mutants` runs a survivor's tests this way to say why no behavioural test sees
it: a mutant that only reads or writes out of bounds, overflows or shifts too far has
undefined behaviour the compiled code happens to hide; the sanitizers report it."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from ..bindings.build import SANITIZE_ENV
from .forked_pytest import Outcome

SANITIZERS = "address,undefined"


def asan_runtime() -> str | None:
    """gcc's libasan.so, or None without one."""
    try:
        path = subprocess.run(["gcc", "-print-file-name=libasan.so"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return None
    return path if os.path.isabs(path) and os.path.exists(path) else None


def sanitized_env(runtime: str) -> dict[str, str]:
    """The environment of a pytest run against sanitized builds: every finding fatal,
    leaks not checked (CPython's own allocations are not ours)."""
    return {SANITIZE_ENV: SANITIZERS, "LD_PRELOAD": runtime, "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=1",
            "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}


def run_sanitized(rootdir: Path, args: list[str], env: dict[str, str], timeout: float) -> Outcome:
    """pytest args in rootdir under the sanitizers: "failed" with the sanitizer's report line,
    "passed", or "error" (no runtime, a timeout)."""
    runtime = asan_runtime()
    if runtime is None:
        return Outcome("error", 0.0, detail="no libasan.so for gcc")
    full_env = dict(os.environ, **env, **sanitized_env(runtime))
    started = time.monotonic()
    try:
        # --capture=no: the sanitizers abort the process, their report must reach our stderr
        proc = subprocess.run([sys.executable, "-m", "pytest", "--capture=no", *args], cwd=rootdir, env=full_env,
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return Outcome("error", time.monotonic() - started, detail=f"no result after {timeout:.0f} s")
    seconds = time.monotonic() - started
    if proc.returncode == 0:
        return Outcome("passed", seconds)
    report = [line.strip() for line in (proc.stderr + proc.stdout).splitlines()
              if "runtime error" in line or "ERROR: AddressSanitizer" in line or "SUMMARY:" in line]
    return Outcome("failed", seconds, detail=(report[0] if report else f"pytest exit code {proc.returncode}")[:240])
