"""`compassgen mutants` (compassgen/verify/mutate.py, object_code.py, mutation_report.py,
mutant_subsets.py, mutants.py): the mutation operators on C text, equivalence by object
code, the report, the test subsets, and the sampled mutation run CI keeps above its score
(docs/mutation.md)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest

from compassgen.verify.mutant_subsets import Collected, subset
from compassgen.verify.mutate import OPERATORS, find_mutants, tokenize
from compassgen.verify.mutation_report import BEGIN, END, render_markdown, replace_block, scores
from compassgen.verify.object_code import BUILDS, first_difference, object_codes
from tests.helpers import ctools

SNIPPET = """\
#include "x.h"
#define LIMIT 100u  /* a constant the code uses */
#if defined(FLAG) && (FLAG == 1)
#define UNUSED 1
#endif

/* a comment: a < b && c */
static int32_t table_sum(const int16_t v[4], int32_t s)
{
    static const int16_t k[4] = { 3, -2, 0, 7 };
    int32_t acc = -(int32_t)v[0];
    uint32_t i;
    for (i = 0u; i < 4u; i++) {
        acc += k[i] * v[i];
    }
    if ((acc >= 0) && (s != 2)) {
        acc = acc - (s >> 1u);
    }
    state->count++;
    return acc << s;
}
"""


def changes(text=SNIPPET, operators=OPERATORS):
    return [(m.operator, m.describe(text)) for m in find_mutants("x.c", text, operators)]


def test_tokens_skip_comments_strings_and_directives_but_not_define_values():
    texts = [t.text for t in tokenize('#include <a.h>\n#define N 5u\nx = "a < b"; /* < */ y = 1; // <\n')]
    assert texts == ["5u", "x", "=", '"a < b"', ";", "y", "=", "1", ";"]


def test_each_operator_finds_its_sites():
    found = changes()
    for operator, change in [
        ("relational", "for (i = 0u; i [< -> <=] 4u; i++) {"),
        ("relational", "if ((acc [>= -> >] 0) && (s != 2)) {"),
        ("equality", "if ((acc >= 0) && (s [!= -> ==] 2)) {"),
        ("logical", "if ((acc >= 0) [&& -> ||] (s != 2)) {"),
        ("arith", "acc [+= -> -=] k[i] * v[i];"),
        ("arith", "acc = acc [- -> +] (s >> 1u);"),
        ("constant", "static const int16_t k[4] = { 3, -2, 0, [7 -> 8] };"),
        ("constant", "static const int16_t k[4] = { 3, -2, 0, [7 -> 6] };"),
        ("constant", "#define LIMIT [100u -> 101u]  /* a constant the code uses */"),
        ("shift", "acc = acc - (s >> [1u -> 2u]);"),
        ("shift", "acc = acc - (s >> [1u -> 0u]);"),
        ("shift", "return acc << [s -> (s + 1u)];"),
        ("shift", "return acc << [s -> (s - 1u)];"),
        ("delete", "[state->count++; -> ;]"),
        ("delete", "[acc += k[i] * v[i]; -> ;]"),
        ("delete", "[acc = acc - (s >> 1u); -> ;]"),
    ]:
        assert (operator, change) in found, (operator, change)


def test_what_is_not_mutated():
    found = [change for _, change in changes()]
    lines = {m.line for m in find_mutants("x.c", SNIPPET)}
    assert not lines & {1, 3, 5, 6, 7}                                               # #include, #if, comments
    assert not any("[- -> +](int32_t)v[0]" in c for c in found)                     # unary minus
    assert not any("k[[4" in c or "v[[4" in c for c in found)                        # declared sizes
    grid = "static const int8_t g[2][3] = { { 1, 2, 3 }, { 4, 5, 6 } };\nint8_t f(void) { return g[1][2]; }\n"
    described = [(m.line, m.describe(grid)) for m in find_mutants("g.c", grid, ("constant",))]
    assert not any(c.startswith("static const int8_t g[[") or "g[2][[" in c for _, c in described)  # every dimension
    assert len([c for line, c in described if line == 1]) == 12                     # the six entries +-1
    assert len([c for line, c in described if line == 2]) == 4                      # the indices +-1
    assert not any(c.startswith("[int32_t acc") or c.startswith("[uint32_t i") for c in found)  # declarations
    assert not any("[0 -> -1]" in c for c in found)                                  # no negative literal


def test_mutant_names_survive_edits_elsewhere():
    before = {m.id: m.describe(SNIPPET) for m in find_mutants("x.c", SNIPPET)}
    edited = SNIPPET.replace("/* a comment", "static int32_t other(int32_t a)\n{\n    return a + 1;\n}\n\n/* a comment")
    after = {m.id: m.describe(edited) for m in find_mutants("x.c", edited)}
    assert {k: v for k, v in after.items() if k.startswith("x.c:table_sum:")} == \
        {k: v for k, v in before.items() if k.startswith("x.c:table_sum:")}


@pytest.mark.parametrize("rel", ctools.params(ctools.sources()))
def test_every_mutant_of_the_library_is_one_change(rel):
    path = ctools.resolve(rel)
    text = path.read_text()
    mutants = find_mutants(path.name, text)
    assert mutants and len({m.id for m in mutants}) == len(mutants)
    for m in mutants:
        mutated = m.apply(text)
        assert mutated != text
        assert mutated[:m.start] == text[:m.start] and mutated.endswith(text[m.end:])


def test_equivalence_by_object_code(tmp_path):
    """A comment changed: identical object code on every build; a change in the portable
    path of the FIR: different on the host; in its DSP path: identical on the host,
    different on the Cortex-M4."""
    for tool in {b.compiler for b in BUILDS}:
        ctools.require_tool(tool)
    source = (ctools.SRC / "lc_fir.c").read_text()
    original = object_codes(ctools.INCLUDE, ctools.SRC / "lc_fir.c")
    mutants = find_mutants("lc_fir.c", source, ("constant",))
    dsp = next(m for m in mutants if m.function == "fir_acc_even").apply(source)
    portable_path = source.index("#else /* portable")
    portable = next(m for m in mutants if m.function == "fir_sample" and m.start > portable_path).apply(source)
    comment = source.replace("/* >= TAPS only from a corrupted state */", "/* changed comment */")
    assert comment != source
    for name, text, differs in (("comment", comment, None), ("dsp", dsp, "cortex-m4-O2"),
                                ("portable", portable, "host-gcc-O2")):
        folder = tmp_path / name
        folder.mkdir()
        (folder / "lc_fir.c").write_text(text)
        assert first_difference(original, ctools.INCLUDE, folder / "lc_fir.c") == differs, name
    assert set(original) == {b.name for b in BUILDS} == {"host-gcc-O2", "cortex-m3-O2", "cortex-m4-O2"}


def test_report_scores_and_block():
    document = {"generator_version": "x", "seconds": 60.0, "builds": ["b"],
                "selection": {"sample_per_file": 0, "seed": None, "files": [], "operators": [], "rerun": None,
                              "only": []},
                "mutants": [{"id": f"a.c:f:{i}", "file": "a.c", "kernel": "k", "operator": "arith", "line": i,
                             "change": "x [+ -> -] y", "status": s, "detail": ""}
                            for i, s in enumerate(["killed"] * 19 + ["survived", "equivalent", "invalid"])]}
    rows = {r["file"]: r for r in scores(document)}
    assert rows["a.c"]["score"] == pytest.approx(95.0) and rows["all"]["mutants"] == 22
    markdown = render_markdown(document)
    assert "| a.c | k | 22 | 1 | 1 | 19 | 1 | 0 | 95.0 % |" in markdown
    assert "## Survivors" in markdown and "## Equivalent mutants" in markdown
    doc = f"intro\n{BEGIN}\nold\n{END}\nafter\n"
    assert replace_block(doc, "new\n") == f"intro\n{BEGIN}\nnew\n{END}\nafter\n"
    with pytest.raises(ValueError):
        replace_block("no markers", "new\n")


def test_subsets_by_mark_or_by_name():
    """A kernel's subset: its marked tests, and the tests that run the library and are named
    after it (module or parameter id); never the generated == committed check."""
    collected = [
        Collected("tests/design/test_heading.py::test_a", ("designs", "library"), ()),
        Collected("tests/design/test_heading.py::test_design_only", ("designs",), ()),
        Collected("tests/bindings/test_filter_contract.py::test_c_equals_oracle[mean-chirp]", ("library",), ()),
        Collected("tests/bindings/test_filter_contract.py::test_c_equals_oracle[median_average-chirp]",
                  ("library",), ()),
        Collected("tests/codegen/test_thresholds.py::test_x", ("library",), ("heading", "compass")),
        Collected("tests/test_c_quality.py::test_generated_up_to_date", ("tmp_path",), ()),
    ]
    assert subset(collected, "heading") == ["tests/design/test_heading.py::test_a",
                                            "tests/codegen/test_thresholds.py::test_x"]
    assert subset(collected, "mean") == ["tests/bindings/test_filter_contract.py::test_c_equals_oracle[mean-chirp]"]
    assert subset(collected, "compass") == ["tests/codegen/test_thresholds.py::test_x"]
    assert subset(collected, "decimate") == []


# CI's sample: a fixed seed (the same mutants on every commit, so that a drop in the score is
# the tests' or the C's, not the draw's), TOTAL mutants drawn over the kernel files the last
# full run holds at >= 95 % (docs/mutation.md; a file joins when its full run does). The
# entries of the large tables (16 000 of the WMM grid's alone) would be most of any draw:
# they are left out of it, and tests/verify/test_table_mutants.py runs two of them.
CI_FILES = ("lc_limit.c", "lc_mean.c", "lc_median.c", "lc_median_average.c", "lc_median_average_block.c",
            "lc_moving_average.c", "lc_setreset.c", "lc_iir.c", "lc_cal.c", "lc_compass.c", "lc_heading.c",
            "lc_atan2.c", "lc_fir.c", "lc_disturbance.c", "lc_frame.c", "lc_cal3d_online.c", "lc_wmm_table.c",
            "lc_cal_fit.c")
TOTAL = 10
SEED = 19


def test_sampled_mutation_run_scores_at_least_95_percent(tmp_path):
    """CI's mutation run: TOTAL mutants of CI_FILES, each against its kernel's behavioural
    tests; together they must score >= 95 % with the justified equivalents left out."""
    for tool in {b.compiler for b in BUILDS}:
        ctools.require_tool(tool)
    files = [arg for name in CI_FILES for arg in ("--file", name)]
    argv = [sys.executable, "-m", "compassgen.cli", "mutants", "--total", str(TOTAL), "--seed", str(SEED), *files,
            "--no-table-entries", "--jobs", "2", "--no-sanitize", "--min-score", "0", "--out", str(tmp_path / "out")]
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=ctools.REPO, timeout=1800,
                          env=dict(os.environ, COMPASSGEN_CACHE=str(tmp_path / "cache")))
    rerun = "rerun: compassgen mutants " + " ".join(argv[4:-2])
    assert proc.returncode == 0, f"{rerun}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    document = json.loads((tmp_path / "out" / "mutants.json").read_text())
    table = (tmp_path / "out" / "mutants.md").read_text()
    assert len(document["mutants"]) == TOTAL and {v["file"] for v in document["mutants"]} <= set(CI_FILES), rerun
    assert all(v["status"] != "error" for v in document["mutants"]), rerun
    total = scores(document)[-1]
    assert total["file"] == "all" and total["killed"] + total["survived"] >= TOTAL // 2, table
    assert total["score"] >= 95.0, f"{rerun}\n{table}"


def _mutants_cli(tmp_path, *args):
    argv = [sys.executable, "-m", "compassgen.cli", "mutants", *args, "--no-sanitize"]
    return subprocess.run(argv, capture_output=True, text=True, cwd=ctools.REPO, timeout=900,
                          env=dict(os.environ, COMPASSGEN_CACHE=str(tmp_path / "cache")))


def _stopped_run(path, verdicts, only):
    """A mutants.json as a run of `only` (lc_limit.c's) writes it when stopped after `verdicts`."""
    selection = {"sample_per_file": 0, "total": 0, "seed": None, "files": ["lc_limit.c"], "operators": [],
                 "rerun": None, "only": only, "table_entries": True, "resume": None}
    path.write_text(json.dumps({"complete": False, "selection": selection, "mutants": verdicts}))
    return path


def test_a_stopped_run_saves_its_verdicts_and_resume_finishes_it(tmp_path):
    """SIGTERM after the first verdict: the run saves every verdict so far (complete: false);
    --resume judges only the rest of its selection, keeps those verdicts as they are and
    writes the document complete; verdicts of another C are refused."""
    for tool in {b.compiler for b in BUILDS}:
        ctools.require_tool(tool)
    text = (ctools.LIBCOMPASS / "src" / "lc_limit.c").read_text()
    chosen = find_mutants("lc_limit.c", text)[:4]
    only = [arg for m in chosen for arg in ("--only", m.id)]
    argv = [sys.executable, "-m", "compassgen.cli", "mutants", "--file", "lc_limit.c", *only, "--no-sanitize",
            "--out", str(tmp_path / "stopped")]
    run = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ctools.REPO,
                           env=dict(os.environ, COMPASSGEN_CACHE=str(tmp_path / "cache")))
    output = []
    for line in run.stdout:
        output.append(line)
        if "[mutants] 1/4 " in line:
            run.send_signal(signal.SIGTERM)
    assert run.wait(timeout=600) == 1 and "stopped by SIGTERM" in "".join(output), "".join(output)[-3000:]
    stopped = json.loads((tmp_path / "stopped" / "mutants.json").read_text())
    judged = {v["id"]: v for v in stopped["mutants"]}
    assert not stopped["complete"] and 1 <= len(judged) < 4, "".join(output)[-3000:]

    proc = _mutants_cli(tmp_path, "--resume", str(tmp_path / "stopped" / "mutants.json"),
                        "--out", str(tmp_path / "out"))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert f"--resume: {4 - len(judged)} mutants not judged yet" in proc.stderr + proc.stdout
    document = json.loads((tmp_path / "out" / "mutants.json").read_text())
    assert document["complete"] and document["selection"]["files"] == ["lc_limit.c"]
    by_id = {v["id"]: v for v in document["mutants"]}
    assert set(by_id) == {m.id for m in chosen} and all(by_id[k] == v for k, v in judged.items())
    assert all(by_id[m.id]["change"] == m.describe(text) for m in chosen)

    first = next(iter(judged))
    other = dict(stopped, mutants=[dict(v, change="a line of another C") if v["id"] == first else v
                                   for v in stopped["mutants"]])
    (tmp_path / "other.json").write_text(json.dumps(other))
    proc = _mutants_cli(tmp_path, "--resume", str(tmp_path / "other.json"), "--out", str(tmp_path / "other"))
    assert proc.returncode == 1 and "the earlier run judged another C" in proc.stderr, proc.stderr[-2000:]
    assert not (tmp_path / "other" / "mutants.json").exists()


@pytest.mark.parametrize("extra, message", [
    (("--file", "lc_mean.c"), "leave out --file"),
    (("--rerun", "x.json"), "leave out --rerun"),
    (("--no-table-entries",), "leave out --table-entries"),
])
def test_resume_refuses_a_selection_of_its_own(tmp_path, extra, message):
    earlier = _stopped_run(tmp_path / "stopped.json", [], [])
    proc = _mutants_cli(tmp_path, "--resume", str(earlier), *extra)
    assert proc.returncode == 1 and message in proc.stderr, proc.stderr[-2000:]


def test_resume_refuses_a_complete_run(tmp_path):
    earlier = _stopped_run(tmp_path / "done.json", [], [])
    earlier.write_text(json.dumps(dict(json.loads(earlier.read_text()), complete=True)))
    proc = _mutants_cli(tmp_path, "--resume", str(earlier))
    assert proc.returncode == 1 and "is of a complete run" in proc.stderr, proc.stderr[-2000:]
