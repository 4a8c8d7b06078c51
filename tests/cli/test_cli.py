"""The console command: help on every subcommand, exit codes, errors that name the problem."""
from __future__ import annotations

import subprocess
import sys

import pytest

from compassgen.cli import build_parser, main

SUBCOMMANDS = ["build", "design", "generate", "report", "calibrate", "bench", "sweep"]


def run(*args):
    return subprocess.run([sys.executable, "-m", "compassgen.cli", *args], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_every_subcommand_has_help(command):
    proc = run(command, "--help")
    assert proc.returncode == 0
    assert "usage: compassgen " + command in proc.stdout


def test_top_level_help_lists_the_subcommands():
    proc = run("--help")
    assert proc.returncode == 0
    for command in SUBCOMMANDS:
        assert command in proc.stdout


def test_unknown_subcommand_is_a_usage_error():
    assert run("frobnicate").returncode == 2


def test_bad_spec_exits_1_naming_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[library]\nprefix = "lc"\n[sampling]\nrate_hz = 200.0\n'
                   '[fir]\ntaps = 20\npassband_edge_hz = 50.0\nstopband_edge_hz = 120.0\n')
    proc = run("design", "--spec", str(bad))
    assert proc.returncode == 1
    assert "fir.stopband_edge_hz" in proc.stderr and "Nyquist" in proc.stderr


def test_missing_spec_file_exits_1(tmp_path):
    proc = run("design", "--spec", str(tmp_path / "nope.toml"))
    assert proc.returncode == 1 and "nope.toml" in proc.stderr


def test_report_without_a_library_exits_1(tmp_path):
    assert main(["report", "--library", str(tmp_path), "--report", str(tmp_path / "r")]) == 1


def test_generate_writes_a_library_with_manifest(tmp_path):
    spec = tmp_path / "small.toml"
    spec.write_text('[library]\nprefix = "sm"\n[sampling]\nrate_hz = 100.0\n[smoothing]\nmedian = { window = 3 }\n')
    proc = run("generate", "--spec", str(spec), "--out", str(tmp_path / "lib"))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "lib" / "manifest.json").exists()
    assert (tmp_path / "lib" / "src" / "sm_median.c").exists()
    assert "wrote" in proc.stderr  # progress goes to stderr, results to stdout


def test_design_prints_every_kernel():
    proc = run("design")
    assert proc.returncode == 0
    for name in ("fir:", "iir:", "median_average:", "atan2:", "heading:", "compass:"):
        assert name in proc.stdout


def test_parser_is_importable_without_side_effects():
    assert build_parser().prog == "compassgen"
