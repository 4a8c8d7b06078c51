"""`compassgen mutants`: mutation testing of the generated C against the behavioural tests.

    compassgen mutants                       every mutant of every kernel file (the full run)
    compassgen mutants --sample 3 --seed 7   3 mutants per file, drawn with seed 7
    compassgen mutants --file lc_mean.c      one file (repeatable); --operator OP likewise
    compassgen mutants --rerun OLD.json      only the mutants that survived an earlier run
    compassgen mutants --resume OLD.json     finish a stopped run: the mutants it had not judged
    compassgen mutants --only ID             one mutant (repeatable), e.g. lc_mean.c:mean_sample:3

The library is generated afresh from the spec into a work folder in the cache (never the
committed libcompass/). Each kernel family's files are found through the registry (the
files its emitter writes), each mutant (compassgen/verify/mutate.py) is one change to one
file, and the verdict is:

    invalid      the mutated file does not compile (not counted)
    equivalent   object code identical to the original's on every shipped build
                 (verify/object_code.py), or a listed equivalent whose stated check passes
                 (verify/equivalents.py) - not counted
    killed       a behavioural test of the kernel fails, crashes or times out on it
    survived     every behavioural test passes

The behavioural tests of kernel K are those of the checkout's tests/ that
verify/mutant_subsets.py picks (marked kernel("K"), or running the library and named after
K); they run once on the unmutated library (they must pass) and then on each mutant, with
$COMPASSGEN_TEST_LIBRARY naming it, in a forked child of a warm process
(verify/forked_pytest.py). The generated == committed check is in no subset: it would kill
every mutant trivially.

The score of a file is killed / (killed + survived). Results: --out (default ./mutants)
mutants.json (every mutant and its verdict) and mutants.md (the per-file table, the
survivors, the equivalents); --doc FILE replaces the block between the
`<!-- mutants:begin -->` and `<!-- mutants:end -->` lines of FILE with that Markdown.
The exit code is 1 when a file scores below --min-score or a run had an error."""
from __future__ import annotations

import argparse
import json
import random
import shutil
import signal
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from .. import __version__
from ..codegen.generate import write_library
from ..design.spec import SpecError, load_spec, spec_to_dict
from ..outputs import write_atomic
from ..paths import CACHE_ENV, CHECKOUT, cache_dir
from ..pipeline import design_library, emit_library
from ..progress import progress_message
from .equivalents import find_equivalent
from .forked_pytest import ForkedPytest, Outcome
from .mutate import OPERATORS, Mutant, find_mutants
from .mutation_report import render_markdown, replace_block, scores
from .mutant_library import LIBRARY_ENV, emitted_files, needed_kernels, owners, write_copy
from .mutant_subsets import subset
from .sanitizer_run import run_sanitized
from .table_mutants import PatchLoop, TableMutant, table_mutant, tables
from .object_code import BUILDS, CompileError, first_difference, missing_compilers, object_codes

PYTEST_OPTIONS = ["-q", "-x", "-p", "no:cacheprovider", "--hypothesis-profile=mutants", "-W", "ignore"]
DEFAULT_OUT = Path("mutants")
DEFAULT_MIN_SCORE = 95.0
SAVE_EVERY = 20
TABLE_BATCH = 1000          # table mutants per forked child of the fast path
TABLE_CHECKS = 2            # of each table's fast-path kills, also run the ordinary way


@dataclass
class Verdict:
    id: str
    file: str
    kernel: str
    function: str
    operator: str
    line: int
    change: str                 # the source line with [original -> replacement] written in
    status: str                 # invalid, equivalent, killed, survived, error
    detail: str = ""            # the killing test, the equivalence method, the error
    seconds: float = 0.0


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """The command's own arguments (the command line adds --spec)."""
    parser.add_argument("--tests", type=Path, default=None,
                        help="the test suite (default: tests/ of the source checkout)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="results folder; default: %(default)s")
    parser.add_argument("--file", action="append", default=[], metavar="NAME",
                        help="mutate only this generated file, e.g. lc_mean.c (repeatable)")
    parser.add_argument("--operator", action="append", default=[], choices=OPERATORS,
                        help="only this mutation operator (repeatable)")
    parser.add_argument("--sample", type=int, default=0, metavar="N", help="N mutants per file, drawn at random")
    parser.add_argument("--total", type=int, default=0, metavar="N",
                        help="N mutants drawn at random over all files (instead of --sample)")
    parser.add_argument("--seed", type=int, default=19, help="the sample's seed; default: %(default)s")
    parser.add_argument("--rerun", type=Path, default=None, metavar="JSON",
                        help="only the mutants that survived (or erred) in this earlier mutants.json; the "
                             "results keep its other verdicts")
    parser.add_argument("--resume", type=Path, default=None, metavar="JSON",
                        help="finish the run that wrote this mutants.json and was stopped: the same "
                             "selection, only the mutants it has no verdict for; the results keep its verdicts")
    parser.add_argument("--only", action="append", default=[], metavar="ID",
                        help="only this mutant, e.g. lc_mean.c:mean_sample:3 (repeatable)")
    parser.add_argument("--jobs", type=int, default=1, help="mutants tested at once; default: %(default)s")
    parser.add_argument("--min-score", type=float, default=DEFAULT_MIN_SCORE,
                        help="lowest acceptable score of a file, in percent; default: %(default)s")
    parser.add_argument("--doc", type=Path, default=None,
                        help="also write the Markdown between the mutants:begin/end markers of this file")
    parser.add_argument("--keep", action="store_true", help="keep the work folder (mutant libraries, logs)")
    parser.add_argument("--table-fast-path", action=argparse.BooleanOptionalAction, default=True,
                        help="judge the mutants of large constant tables on one loaded library, the entry "
                             "patched in memory (verify/table_mutants.py); default: on")
    parser.add_argument("--table-entries", action=argparse.BooleanOptionalAction, default=True,
                        help="include the mutants of the fast path's table entries (CI draws its sample of "
                             "the code without them and tests the tables on their own); default: on")
    parser.add_argument("--sanitize", action=argparse.BooleanOptionalAction, default=True,
                        help="run each survivor's tests again under ASan + UBSan, to note undefined behaviour "
                             "no behavioural test sees; default: on")


def _progress(message: str) -> None:
    progress_message(message, tag="mutants")


def select(mutants: list[Mutant], sample: int, seed: int, rerun: set[str] | None, total: int = 0) -> list[Mutant]:
    """The mutants to test: those of an earlier run's list, or `total` of all, or `sample`
    per file, or all."""
    if rerun is not None:
        return [m for m in mutants if m.id in rerun]
    rng = random.Random(seed)
    if total:
        return sorted(rng.sample(mutants, min(total, len(mutants))), key=lambda m: (m.file, m.start))
    if not sample:
        return mutants
    chosen = []
    for name in sorted({m.file for m in mutants}):
        of_file = [m for m in mutants if m.file == name]
        chosen.extend(sorted(rng.sample(of_file, min(sample, len(of_file))), key=lambda m: m.start))
    return chosen


def _rerun_ids(earlier: dict | None, only: list[str]) -> set[str] | None:
    """The mutants an earlier run left alive (survived or erred), and/or the ones named."""
    if earlier is None and not only:
        return None
    ids = set(only)
    if earlier is not None:
        ids |= {v["id"] for v in earlier["mutants"] if v["status"] in ("survived", "error")}
    return ids


class ResumeError(ValueError):
    """--resume given a results file it cannot finish (named in the message)."""


def unjudged(chosen: list[Mutant], earlier: dict, texts: dict[str, str]) -> list[Mutant]:
    """Of the chosen mutants, those the earlier (stopped) run's document has no verdict for.
    Each verdict it has for a chosen mutant must describe the same change of the same file
    (`texts`: the fresh library's sources by name): a mutant name kept across an edit of the
    C could name another change, whose verdict would be stale."""
    known = {v["id"]: v for v in earlier["mutants"]}
    stale = [m.id for m in chosen if m.id in known and known[m.id]["change"] != m.describe(texts[m.file])]
    if stale:
        raise ResumeError(f"--resume: the earlier run judged another C: {len(stale)} of its mutants name other "
                          f"changes now (first: {stale[0]}); start a new run")
    return [m for m in chosen if m.id not in known]


# The arguments that choose the mutants: (their key in results_document's selection, their default).
_SELECTION = {"file": ("files", []), "operator": ("operators", []), "sample": ("sample_per_file", 0),
              "total": ("total", 0), "only": ("only", []), "table_entries": ("table_entries", True)}


def _take_selection(args, earlier: dict) -> None:
    """--resume: the stopped run's selection becomes this run's (a selection given as well
    would judge other mutants than the ones it left)."""
    given = [name for name, (_, default) in _SELECTION.items() if getattr(args, name) != default] + \
        (["rerun"] if args.rerun is not None else [])
    if given:
        raise ResumeError(f"--resume takes the stopped run's selection: leave out --{given[0].replace('_', '-')}")
    if earlier["complete"]:
        raise ResumeError(f"--resume: {args.resume} is of a complete run (--rerun it for its survivors)")
    selection = earlier["selection"]
    if selection.get("rerun") is not None:
        raise ResumeError(f"--resume: {args.resume} is of a stopped --rerun: --rerun that file again")
    for name, (key, default) in _SELECTION.items():
        setattr(args, name, selection.get(key, default))
    if selection["seed"] is not None:
        args.seed = selection["seed"]


def _checkout_tests(tests: Path | None) -> Path:
    tests = Path(tests) if tests is not None else (CHECKOUT / "tests" if CHECKOUT is not None else None)
    if tests is None or not (tests / "conftest.py").is_file():
        raise FileNotFoundError("compassgen mutants needs the test suite of a source checkout: "
                                "pass --tests DIR (the folder holding conftest.py)")
    return tests.resolve()


def _suite_spec(spec_path: Path, root: Path):
    """The spec to mutate: it must be the one the suite's fixtures design (root/compass.toml)."""
    spec = load_spec(spec_path)
    suite = root / "compass.toml"
    if not suite.is_file() or load_spec(suite) != spec:
        raise SpecError("<spec>", f"the test suite checks the library of {suite}: mutate that spec "
                                  f"(run in {root}, or pass --spec {suite})", str(spec_path))
    return spec


class MutationRun:
    """One run: the fresh library, its mutants, the warm test runner."""

    def __init__(self, args, spec, tests: Path, work: Path):
        self.args, self.tests, self.work = args, tests, work
        self.root = tests.parent
        self.designs = design_library(spec)
        self.files = emit_library(self.designs, spec_to_dict(spec), Path(args.spec).name)
        self.original = work / "original" / "libcompass"
        write_library(self.files, self.original)
        self.emitted = emitted_files(self.designs)
        self.owners = owners(self.emitted)
        self.runner = ForkedPytest(self.root, PYTEST_OPTIONS)
        self.subsets: dict[str, list[str]] = {}     # kernel -> its tests' node ids
        self.needs: dict[str, list[str] | None] = {}  # kernel -> the kernels its tests' library holds (None: all)
        self.timeouts: dict[str, float] = {}
        self.durations: dict[str, dict] = {}        # kernel -> {test: seconds} of its baseline
        self.baselines: dict[str, Path] = {}        # kernel -> the unmutated library its baseline passed on
        self.seconds: dict[str, float] = {}         # kernel -> its baseline's seconds
        self.table_of: dict[str, str] = {}          # table mutant id -> "file:table"
        self.objects: dict[str, dict[str, bytes]] = {}

    def mutants(self) -> list[Mutant]:
        wanted = set(self.args.file)
        unknown = wanted - set(self.owners)
        if unknown:
            raise FileNotFoundError(f"not a generated kernel file: {', '.join(sorted(unknown))} "
                                    f"(the files: {', '.join(sorted(self.owners))})")
        operators = tuple(self.args.operator) or OPERATORS
        found = []
        for name in sorted(self.owners):
            if not wanted or name in wanted:
                text = self.source(name)
                of_file = find_mutants(name, text, operators)
                if not self.args.table_entries:
                    file_tables = tables(text)
                    of_file = [m for m in of_file if table_mutant(m, file_tables) is None]
                found.extend(of_file)
        return found

    def prepare_tests(self, kernels: set[str]) -> None:
        """Each kernel's behavioural tests (verify/mutant_subsets.py): collected, then run
        once on the original library reduced to the kernels its C needs (or, if they need
        more, the whole one)."""
        items = self.runner.collect([str(self.tests)])
        for kernel in sorted(kernels):
            files = subset(items, kernel)
            self.subsets[kernel] = files
            if not files:
                continue
            for needs in (needed_kernels(self.original, self.emitted, kernel), None):
                library = write_copy(self.original, self.work / f"baseline-{kernel}-{bool(needs)}" / "libcompass",
                                     needs, self.emitted)
                held = ", ".join(needs) if needs else "all kernels"
                _progress(f"baseline: the {kernel} tests on the unmutated library ({held})")
                outcome = self.runner.run_here(files, {LIBRARY_ENV: str(library)})
                if outcome.status == "passed":
                    break
            if outcome.status != "passed":
                raise RuntimeError(f"the {kernel} tests fail on the unmutated library: {outcome.failed} "
                                   f"({outcome.detail}); fix that first")
            self.needs[kernel] = needs
            self.baselines[kernel] = library
            self.seconds[kernel] = outcome.seconds
            self.durations[kernel] = outcome.durations
            self.timeouts[kernel] = max(60.0, 10.0 * outcome.seconds)
            _progress(f"baseline: {kernel} passed in {outcome.seconds:.1f} s")

    def source(self, name: str) -> str:
        """The fresh library's text of the source file `name`."""
        return (self.original / "src" / name).read_text()

    def verdict(self, m: Mutant, status: str, detail: str = "", seconds: float = 0.0) -> Verdict:
        text = self.source(m.file)
        return Verdict(m.id, m.file, self.owners[m.file], m.function, m.operator, m.line, m.describe(text),
                       status, detail, round(seconds, 2))

    def stage(self, m: Mutant, index: int) -> tuple[Path, Verdict | None]:
        """Write the mutant's library; a verdict already if it is invalid or equivalent."""
        folder = self.work / f"m{index:05d}"
        library = folder / "libcompass"
        text = m.apply(self.source(m.file))
        write_copy(self.original, library, self.needs.get(self.owners[m.file]), self.emitted, (m.file, text))
        try:
            differs = first_difference(self.original_objects(m.file), library / "include", library / "src" / m.file)
        except CompileError as error:
            return folder, self.verdict(m, "invalid", str(error).splitlines()[-1][:200])
        if differs is None:
            return folder, self.verdict(m, "equivalent", "object code identical: " + ", ".join(b.name for b in BUILDS))
        return folder, None

    def original_objects(self, name: str) -> dict[str, bytes]:
        if name not in self.objects:
            self.objects[name] = object_codes(self.original / "include", self.original / "src" / name)
        return self.objects[name]

    def judge(self, m: Mutant, outcome: Outcome, folder: Path) -> Verdict:
        if outcome.status == "passed":
            return self.explain(m, folder, outcome.seconds)
        if outcome.status == "error":
            return self.verdict(m, "error", outcome.detail, outcome.seconds)
        detail = {"failed": f"{outcome.failed}: {outcome.detail}", "crashed": f"the test process crashed "
                  f"({outcome.detail})", "timeout": outcome.detail}[outcome.status]
        return self.verdict(m, "killed", detail, outcome.seconds)

    def explain(self, m: Mutant, folder: Path, seconds: float) -> Verdict:
        """A survivor: equivalent if it is listed and its check passes (verify/equivalents.py);
        else survived, with what the sanitizers say about it (--sanitize)."""
        text = self.source(m.file)
        listed = find_equivalent(m, self.designs.prefix, text)
        if listed is not None:
            outcome = self.runner.call(lambda: 0 if listed.holds(self.original, folder / "libcompass") else 1,
                                       folder / "check.log", self.timeouts[self.owners[m.file]])
            if outcome.status == "passed":
                return self.verdict(m, "equivalent", f"{listed.reason} (checked: {listed.method})", seconds)
            note = f"listed as equivalent, but its check fails ({outcome.status}: {outcome.detail})"
        else:
            note = "every behavioural test passes"
        if self.args.sanitize:
            kernel = self.owners[m.file]
            sanitized = run_sanitized(self.root, [*PYTEST_OPTIONS, f"--basetemp={folder / 'asan'}",
                                                  *self.subsets[kernel]],
                                      {LIBRARY_ENV: str(folder / "libcompass"), CACHE_ENV: str(folder / "cache")},
                                      10 * self.timeouts[kernel])
            if sanitized.status == "failed":
                note += f"; ASan/UBSan report it: {sanitized.detail.replace(str(folder / 'libcompass') + '/', '')}"
        return self.verdict(m, "survived", note, seconds)

    def test(self, chosen: list[Mutant], save) -> list[Verdict]:
        """Every chosen mutant's verdict: the table fast path's kills first, then `jobs`
        forked test runs at a time for the rest (and for a sample of those kills, which
        the ordinary way must kill too)."""
        fast = self.table_fast_path(chosen) if self.args.table_fast_path else {}
        save(list(fast.values()))
        checks = self.fast_path_checks(fast)
        ordinary = [m for m in chosen if m.id not in fast or m.id in checks]
        verdicts: list[Verdict | None] = [None] * len(ordinary)
        running: dict[int, tuple] = {}
        try:
            self._test(ordinary, verdicts, running, lambda judged: save([*fast.values(), *judged]))
        except Stopped:
            save([*fast.values(), *(v for v in verdicts if v is not None)])  # every verdict so far, for --resume
            raise
        finally:
            for _, run in running.values():
                run.stop()
        judged = {v.id: v for v in verdicts if v is not None}
        for mutant_id in checks:
            v = judged[mutant_id]
            if v.status == "killed":
                v.detail += "; the table fast path killed it too"
            else:
                v.status, v.detail = "error", (f"the table fast path killed it ({fast[mutant_id].detail}), "
                                               f"the compiled mutant is {v.status}: {v.detail}")
        return [judged.get(m.id) or fast[m.id] for m in chosen]

    def table_fast_path(self, chosen: list[Mutant]) -> dict[str, Verdict]:
        """The kills of the table fast path (verify/table_mutants.py), each kernel's table
        mutants in batches of TABLE_BATCH, `jobs` forked children at a time."""
        file_tables = {name: tables(self.source(name)) for name in {m.file for m in chosen}}
        found = [t for t in (table_mutant(m, file_tables[m.file]) for m in chosen) if t is not None]
        self.table_of = {t.mutant.id: f"{t.mutant.file}:{t.table.name}" for t in found}
        by_kernel: dict[str, list[TableMutant]] = {}
        for t in found:
            if self.subsets.get(self.owners[t.mutant.file]):
                by_kernel.setdefault(self.owners[t.mutant.file], []).append(t)
        batches = [(kernel, group[i:i + TABLE_BATCH]) for kernel, group in sorted(by_kernel.items())
                   for i in range(0, len(group), TABLE_BATCH)]
        if batches:
            _progress(f"table fast path: {len(found)} mutants of constant tables in {len(batches)} batches")
        kills: dict[str, Verdict] = {}
        running: dict[int, tuple] = {}
        queue = list(range(len(batches)))
        try:
            while queue or running:
                while queue and len(running) < max(1, self.args.jobs):
                    i = queue.pop(0)
                    running[i] = self._start_batch(i, *batches[i])
                for i in list(running):
                    folder, run, loop = running[i]
                    outcome = run.poll()
                    if outcome is not None:
                        del running[i]
                        kills.update(self._batch_kills(batches[i], outcome, folder))
                        _progress(f"table fast path: batch {i + 1}/{len(batches)} {outcome.status}, "
                                  f"{len(kills)} killed so far")
                time.sleep(0.05)
        finally:
            for _, run, _ in running.values():
                run.stop()
        return kills

    def _start_batch(self, index: int, kernel: str, batch: list[TableMutant]):
        folder = self.work / f"tables{index:03d}"
        folder.mkdir(parents=True)
        loop = PatchLoop(batch)
        timeout = max(600.0, len(batch) * self.seconds[kernel])
        run = self.runner.start([f"--basetemp={folder / 'tmp'}", *self.subsets[kernel]],
                                {LIBRARY_ENV: str(self.baselines[kernel])}, folder / "pytest.log", timeout,
                                self.durations.get(kernel), plugin=loop)
        return folder, run, loop

    def _batch_kills(self, batch: tuple[str, list[TableMutant]], outcome: Outcome, folder: Path) -> dict[str, Verdict]:
        """A batch's kills, if its run is sound (every test passed unpatched after its loop);
        else none: its mutants go the ordinary way."""
        kernel, mutants = batch
        results = outcome.results
        if outcome.status != "passed" or results.get("disturbed"):
            _progress(f"table fast path: a {kernel} batch is not used ({outcome.status}: "
                      f"{outcome.failed or outcome.detail}); its mutants go the ordinary way")
            return {}
        self._clean(folder)
        each = outcome.seconds / max(1, len(mutants))
        return {t.mutant.id: self.verdict(t.mutant, "killed", f"{results['kills'][t.mutant.id][0]}: "
                                          f"{results['kills'][t.mutant.id][1]} (table fast path)", each)
                for t in mutants if t.mutant.id in results["kills"]}

    def fast_path_checks(self, fast: dict[str, Verdict]) -> set[str]:
        """TABLE_CHECKS of each table's fast-path kills, drawn with the run's seed."""
        rng = random.Random(self.args.seed)
        groups: dict[str, list[str]] = {}
        for mutant_id in sorted(fast):
            groups.setdefault(self.table_of[mutant_id], []).append(mutant_id)
        return {i for ids in groups.values() for i in rng.sample(ids, min(TABLE_CHECKS, len(ids)))}

    def _test(self, chosen, verdicts, running, save) -> None:
        queue = list(range(len(chosen)))
        done = 0
        while queue or running:
            while queue and len(running) < max(1, self.args.jobs):
                i = queue.pop(0)
                m = chosen[i]
                folder, early = self.stage(m, i)
                kernel = self.owners[m.file]
                if early is None and not self.subsets.get(kernel):
                    early = self.verdict(m, "survived", f"no behavioural test of {kernel} (verify/mutant_subsets.py)")
                if early is not None:
                    verdicts[i] = early
                    done += 1
                    self._report(done, len(chosen), early)
                    self._clean(folder)
                    continue
                env = {LIBRARY_ENV: str(folder / "libcompass"), CACHE_ENV: str(folder / "cache")}
                args = [f"--basetemp={folder / 'tmp'}", *self.subsets[kernel]]
                running[i] = (folder, self.runner.start(args, env, folder / "pytest.log", self.timeouts[kernel],
                                                        self.durations.get(kernel)))
            for i in list(running):
                folder, run = running[i]
                outcome = run.poll()
                if outcome is None:
                    continue
                del running[i]
                verdicts[i] = self.judge(chosen[i], outcome, folder)
                done += 1
                self._report(done, len(chosen), verdicts[i])
                if verdicts[i].status != "error":
                    self._clean(folder)
                if done % SAVE_EVERY == 0:
                    save([v for v in verdicts if v is not None])
            time.sleep(0.02)

    def _report(self, done: int, total: int, v: Verdict) -> None:
        _progress(f"{done}/{total} {v.id} {v.operator} line {v.line}: {v.status}"
                  + (f" ({v.detail[:100]})" if v.status in ("survived", "error", "invalid") else ""))

    def _clean(self, folder: Path) -> None:
        if not self.args.keep:
            shutil.rmtree(folder, ignore_errors=True)


def results_document(run_args, verdicts: list[Verdict], seconds: float, complete: bool,
                     earlier: list[dict] | None = None) -> dict:
    return {"generator_version": __version__, "complete": complete, "seconds": round(seconds, 1),
            "selection": {"sample_per_file": run_args.sample, "total": run_args.total,
                          "seed": run_args.seed if run_args.sample or run_args.total else None,
                          "files": run_args.file, "operators": run_args.operator,
                          "rerun": str(run_args.rerun) if run_args.rerun else None, "only": run_args.only,
                          "table_entries": run_args.table_entries,
                          "resume": str(run_args.resume) if run_args.resume else None},
            "builds": [b.name for b in BUILDS],
            "mutants": _with_earlier(earlier, [asdict(v) for v in verdicts])}


def _with_earlier(earlier: list[dict] | None, judged: list[dict]) -> list[dict]:
    """With --rerun or --resume: the earlier run's verdicts of the mutants not judged again,
    then the new ones (so the tables cover the earlier run's whole selection)."""
    if earlier is None:
        return judged
    again = {v["id"] for v in judged}
    return [v for v in earlier if v["id"] not in again] + judged


def run(args) -> int:
    tests = _checkout_tests(args.tests)
    # read once, before anything is written: with --out the folder it came from, the first save replaces it
    earlier_path = args.resume if args.resume is not None else args.rerun
    earlier = json.loads(Path(earlier_path).read_text()) if earlier_path is not None else None
    if args.resume is not None:
        _take_selection(args, earlier)
    absent = missing_compilers()
    if absent:
        raise FileNotFoundError(f"compassgen mutants needs {', '.join(absent)} (the object-code builds "
                                f"that tell equivalent mutants)")
    spec = _suite_spec(args.spec, tests.parent)
    started = time.monotonic()
    work = Path(tempfile.mkdtemp(prefix="run-", dir=_mkdir(cache_dir("mutants"))))
    out = Path(args.out)

    def save(verdicts, complete=False):
        document = results_document(args, verdicts, time.monotonic() - started, complete,
                                    earlier["mutants"] if earlier is not None else None)
        write_atomic(out / "mutants.json", json.dumps(document, indent=1) + "\n", announce=False)
        return document

    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    try:
        _progress(f"generating a fresh library into {work}")
        mutation = MutationRun(args, spec, tests, work)
        alive = _rerun_ids(earlier if args.rerun is not None else None, args.only)
        chosen = select(mutation.mutants(), args.sample, args.seed, alive, args.total)
        if args.resume is not None:
            chosen = unjudged(chosen, earlier, {m.file: mutation.source(m.file) for m in chosen})
            _progress(f"--resume: {len(chosen)} mutants not judged yet")
        _progress(f"{len(chosen)} mutants of {len({m.file for m in chosen})} files")
        mutation.prepare_tests({mutation.owners[m.file] for m in chosen})
        verdicts = mutation.test(chosen, save)
    except Stopped as stopped:
        print(f"error: stopped by {stopped}; the mutants judged so far are in {out / 'mutants.json'} "
              f"(--resume {out / 'mutants.json'} finishes the run)")
        return 1
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    document = save(verdicts, complete=True)
    markdown = render_markdown(document)
    write_atomic(out / "mutants.md", markdown, announce=False)
    if args.doc is not None:
        write_atomic(args.doc, replace_block(Path(args.doc).read_text(), markdown), announce=False)
    table = scores(document)
    print(markdown.split("\n\n## ")[0])
    print(f"results: {out / 'mutants.json'}, {out / 'mutants.md'}")
    low = [row for row in table if row["score"] is not None and row["score"] < args.min_score]
    errors = [v for v in verdicts if v.status == "error"]
    for row in low:
        print(f"error: {row['file']} scores {row['score']:.1f} % < {args.min_score} %")
    for v in errors:
        print(f"error: {v.id}: {v.detail}")
    return 1 if low or errors else 0


class Stopped(Exception):
    """SIGTERM or SIGINT: the running children are killed and the work folder removed."""


def _stop(signum, frame):
    raise Stopped(signal.Signals(signum).name)


def _mkdir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path
