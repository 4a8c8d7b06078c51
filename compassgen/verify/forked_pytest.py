"""Running a pytest subset many times, fast and isolated: a warm parent and one forked
child per run.

The parent imports pytest, the test modules and their fixtures' heavy work once (the
baseline run on the original library happens in-process, so session-level caches such
as the designed thesis library are filled); each run is a fork of it that executes
pytest.main on the same subset with other environment variables (the library under test)
and reports through its exit status. A run that crashes the process (a signal) or outlives
its timeout is killed with its process group (the compilers it started included).

A test module that caches anything across sessions must key the cache by content, not by
name: the forked children inherit the baseline's module state (tests/codegen/test_fir_m4.py
keys its emulator builds by the source text)."""
from __future__ import annotations

import json
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import pytest

from .mutant_subsets import Collected


@dataclass
class Outcome:
    status: str                  # "passed", "failed", "crashed", "timeout", "error"
    seconds: float
    failed: str = ""             # the first failing test's node id
    detail: str = ""             # its error's last line, the signal, or pytest's exit code
    durations: dict = field(default_factory=dict)   # node id -> seconds (setup, call, teardown)
    results: dict = field(default_factory=dict)     # what an extra plugin reported (start(plugin=...))


@dataclass
class _Recorder:
    """A pytest plugin: which tests ran, how long each took, which failed first; with
    `order` (node id -> seconds of an earlier run) it runs the quickest tests first, so
    that a failing run (a killed mutant) ends early."""

    order: dict = field(default_factory=dict)
    items: list = field(default_factory=list)
    durations: dict = field(default_factory=dict)
    failed: str = ""
    detail: str = ""

    def pytest_collection_modifyitems(self, items):
        if self.order:
            items.sort(key=lambda item: self.order.get(item.nodeid, float("inf")))

    def pytest_collection_finish(self, session):
        self.items = [Collected(item.nodeid, tuple(sorted(getattr(item, "fixturenames", ()))),
                                tuple(sorted({n for m in item.iter_markers("kernel") for n in m.args})))
                      for item in session.items]

    def pytest_runtest_logreport(self, report):
        self.durations[report.nodeid] = self.durations.get(report.nodeid, 0.0) + report.duration
        if report.failed and not self.failed:
            self.failed = report.nodeid
            lines = [line for line in str(report.longreprtext).splitlines() if line.strip()]
            self.detail = lines[-1].strip()[:300] if lines else ""


class ForkedPytest:
    """pytest.main runs in `rootdir` (the checkout: its pyproject.toml configures pytest)."""

    def __init__(self, rootdir: Path, options: list[str]):
        self.rootdir = Path(rootdir).resolve()
        self.options = list(options)

    def _main(self, args: list[str], recorder: _Recorder, plugin=None) -> int:
        os.chdir(self.rootdir)
        plugins = [recorder] if plugin is None else [recorder, plugin]
        return int(pytest.main([*self.options, *args], plugins=plugins))

    def collect(self, paths: list[str]) -> list[Collected]:
        """Every test under paths (node id, fixtures, kernel marks), in-process."""
        recorder = _Recorder()
        code = self._main(["--collect-only", "-q", *paths], recorder)
        if code != 0:
            raise RuntimeError(f"collecting {' '.join(paths)} failed (pytest exit code {code})")
        return recorder.items

    def run_here(self, args: list[str], env: dict[str, str]) -> Outcome:
        """One run in this process (the baseline: it warms the caches the forks inherit)."""
        recorder = _Recorder()
        saved = {k: os.environ.get(k) for k in env}
        os.environ.update(env)
        started = time.monotonic()
        try:
            code = self._main(args, recorder)
        finally:
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value
        status = "passed" if code == 0 else "failed"
        return Outcome(status, time.monotonic() - started, recorder.failed, recorder.detail or f"exit code {code}",
                       recorder.durations)

    def start(self, args: list[str], env: dict[str, str], log: Path, timeout: float,
              order: dict | None = None, plugin=None) -> "Running":
        """Fork a child that runs pytest.main(args) with `env` added, its output into `log`,
        the tests in `order` (quickest first) if given, and `plugin` too if given (its
        results() reach the Outcome)."""
        result_file = Path(log).with_suffix(".result.json")

        def child() -> int:
            os.environ.update(env)
            recorder = _Recorder(order=order or {})
            code = self._main(args, recorder, plugin)
            result_file.write_text(json.dumps({"failed": recorder.failed, "detail": recorder.detail,
                                               "results": plugin.results() if plugin is not None else {}}))
            return code

        return fork_call(child, log, timeout, result_file)

    def call(self, target: Callable[[], int], log: Path, timeout: float) -> Outcome:
        """target() in a forked child, to its end: "passed" if it returns 0."""
        return fork_call(target, log, timeout).wait()


def fork_call(target: Callable[[], int], log: Path, timeout: float, result_file: Path | None = None) -> "Running":
    """Fork a child that runs target() (its output into `log`) and exits with its result."""
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:                                       # the child: never returns
        code = 98
        try:
            os.setpgid(0, 0)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            fd = os.open(str(log), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(fd, 1)
            os.dup2(fd, 2)
            code = int(target())
        except BaseException:                          # noqa: BLE001 - the child must exit, whatever happened
            code = 99
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    try:
        os.setpgid(pid, pid)
    except OSError:
        pass                                           # the child did it first
    return Running(pid, time.monotonic(), timeout, Path(log), result_file)


@dataclass
class Running:
    """A forked pytest run: poll() gives its Outcome once it has ended (or timed out)."""

    pid: int
    started: float
    timeout: float
    log: Path
    result_file: Path | None = None

    def wait(self) -> Outcome:
        while True:
            outcome = self.poll()
            if outcome is not None:
                return outcome
            time.sleep(0.02)

    def stop(self) -> None:
        """Kill the run (its process group) and reap it."""
        _kill_group(self.pid)
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:
            pass                                       # reaped already

    def poll(self) -> Outcome | None:
        done, status = os.waitpid(self.pid, os.WNOHANG)
        seconds = time.monotonic() - self.started
        if not done:
            if seconds <= self.timeout:
                return None
            self.stop()                                # the child's compilers too
            return Outcome("timeout", seconds, detail=f"no result after {self.timeout:.0f} s")
        if os.WIFSIGNALED(status):
            return Outcome("crashed", seconds, detail=signal.Signals(os.WTERMSIG(status)).name)
        code = os.WEXITSTATUS(status)
        found = self.result_file is not None and self.result_file.exists()
        result = json.loads(self.result_file.read_text()) if found else {}
        if code == 0:
            return Outcome("passed", seconds, results=result.get("results", {}))
        if code == 1:
            return Outcome("failed", seconds, result.get("failed", ""), result.get("detail", ""),
                           results=result.get("results", {}))
        return Outcome("error", seconds, result.get("failed", ""), f"pytest exit code {code}; see {self.log}")


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
