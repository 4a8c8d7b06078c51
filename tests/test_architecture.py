"""Module structure: no import cycle and no import of another module's private name, as
tools/import_graph.py checks them, over every Python package of the generator (CHECKED)."""
from __future__ import annotations

import subprocess
import sys

from tests.helpers import ctools

CHECKED = ["design", "codegen", "bindings", "compassgen", "benchmarks", "targets"]
TOOL = ctools.REPO / "tools" / "import_graph.py"


def run_tool(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, check=False)


def test_no_import_cycle_and_no_private_import():
    result = run_tool("--root", str(ctools.REPO), *CHECKED)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "cycles: none" in result.stdout and "private imports across modules: none" in result.stdout


def test_the_tool_finds_a_cycle_and_a_private_import(tmp_path):
    """Not vacuous: a two-module cycle closed by a function-level relative import, and a
    private name imported from the other module, are both reported (exit status 1)."""
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from . import b\n\n\ndef _helper():\n    return b\n")
    (package / "b.py").write_text("def f():\n    from .a import _helper\n    return _helper()\n")
    result = run_tool("--root", str(tmp_path), "pkg")
    assert result.returncode == 1, result.stdout + result.stderr
    assert "cycles: 1\n  pkg.a, pkg.b\n" in result.stdout
    assert "pkg/b.py:2: pkg.b uses pkg.a._helper" in result.stdout


def test_the_repository_stands_on_its_own():
    """No tracked file names a path of this machine or reads a sibling folder of the
    repository (the recordings live in data/, the thesis facts in docs/thesis.md)."""
    files = subprocess.run(["git", "ls-files"], cwd=ctools.REPO, capture_output=True, text=True, check=True).stdout
    offenders = []
    for rel in files.split():
        path = ctools.REPO / rel
        if path.suffix in (".png", ".csv", ".json") or not path.is_file():
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        # spelled in two pieces, so that this test does not find itself
        for needle in ("/wo" "rk/", "../sha" "red", "sha" "red/data", "sha" "red/thesis"):
            if needle in text:
                offenders.append(f"{rel}: {needle}")
    assert offenders == []


def test_no_c_text_of_more_than_a_few_lines_inside_python():
    """The emitters' fixed C lives in codegen/templates/; a string literal in codegen/ with
    more than five lines that look like C (a ';', '{' or '}' ending a line, or a
    preprocessor line) would be C text kept in Python. Docstrings are not C."""
    import ast

    found = []
    for path in sorted((ctools.REPO / "codegen").glob("*.py")):
        tree = ast.parse(path.read_text())
        docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                      if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef)) and node.body
                      and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
                c_lines = [line for line in node.value.splitlines()
                           if line.rstrip().endswith((";", "{", "}")) or line.lstrip().startswith("#")]
                if len(c_lines) > 5:
                    found.append(f"{path.name}:{node.lineno}: {len(c_lines)} lines of C")
    assert found == []


def test_no_switch_on_a_kernel_name_outside_the_registry():
    """Per-kernel behaviour comes from the registry (compassgen/kernels.py): no comparison
    of a value with a kernel family's name (`kind == "fir"`, `name in ("fir", "iir")`)
    anywhere else in the generator's packages or the proof and fuzz runners."""
    import ast

    from compassgen.kernels import FAMILIES

    names = set(FAMILIES)
    found = []
    for folder in [*CHECKED, "proof", "fuzz"]:
        for path in sorted((ctools.REPO / folder).rglob("*.py")):
            if path == ctools.REPO / "compassgen" / "kernels.py":
                continue
            for node in ast.walk(ast.parse(path.read_text())):
                if not isinstance(node, ast.Compare):
                    continue
                operands = [node.left, *node.comparators]
                if isinstance(node.ops[0], (ast.In, ast.NotIn)) and isinstance(node.left, ast.Constant):
                    operands = []   # `"heading" in data`: a lookup of a key, not a switch on a value
                for operand in operands:
                    literals = operand.elts if isinstance(operand, (ast.Tuple, ast.List, ast.Set)) else [operand]
                    hits = [e.value for e in literals if isinstance(e, ast.Constant) and e.value in names]
                    if hits:
                        found.append(f"{path.relative_to(ctools.REPO)}:{node.lineno}: {hits}")
    assert found == []
