"""The [target] flash/RAM budget check (targets/budget.py), which `compassgen build` and
`compassgen report` run: the library compiled for the spec's core and compared with
target.flash_bytes / target.ram_bytes; over budget is an error naming the field."""
from __future__ import annotations

from pathlib import Path

from compassgen import cli
from compassgen.design.spec import load_spec, spec_to_dict
from compassgen.pipeline import target_library
from compassgen.targets import budget, platforms

from tests.helpers import ctools
from tests.helpers.ctools import LIBCOMPASS, REPO, missing


def require(core: str) -> None:
    absent = platforms.BY_NAME[budget.CORE_TARGETS[core]].missing_tools()
    if absent:
        missing(f"{core}: {', '.join(absent)} not found ({ctools.INSTALL_HINT})")


def test_the_thesis_library_fits_the_stm32f103rc(tmp_path):
    """The committed library on its own target: measured with arm-none-eabi-gcc, within
    256 KB / 48 KB, and the figures add up."""
    require("cortex-m3")
    b = budget.check_budget(LIBCOMPASS, tmp_path)
    assert b.measured and b.target == "cortex-m3"
    assert (b.flash_budget, b.ram_budget) == (262144, 49152)
    assert b.problems() == []
    assert 0 < b.flash < b.flash_budget and 0 < b.ram < b.ram_budget
    assert b.flash == sum(b.by_source.values())
    assert b.ram == b.static_ram + b.stack + sum(b.structs.values())
    # the fit's int64 matrices make the deepest stack (about 1.1 KB, as the issue measured)
    assert b.stack > 1000
    assert {"lc_compass_state_t", "lc_cal_params_t", "lc_fir_state_t"} <= set(b.structs)


def test_small_avr_library_keeps_its_tables_out_of_sram(small_library, tmp_path):
    """AVR is measured in the GNU99 build the generated build files ask for: the tables
    are in program memory, so the library's only static RAM is the heading's run-time
    declination (one uint16_t, lc_heading_set_declination); a 4 KB flash budget is
    exceeded and said so, with the largest source."""
    require("avr")
    b = budget.check_budget(small_library[1], tmp_path, flash_bytes=4096, ram_bytes=100_000)
    assert b.measured and b.target == "avr-flash"
    assert b.static_ram == 2
    [problem] = b.problems()
    assert problem.startswith("target.flash_bytes: ") and "over the budget of 4096 B" in problem
    largest = max(b.by_source, key=b.by_source.get)
    assert f"largest: {largest}.c" in problem


def test_a_core_without_a_compiler_here_is_reported_not_guessed(tmp_path):
    spec = spec_to_dict(load_spec(REPO / "compass.toml"))
    _, lib = target_library("budget-generic", {"core": "generic", "flash_bytes": 1, "ram_bytes": 1},
                            build_root=tmp_path, base={k: spec[k] for k in ("library", "sampling", "fir")})
    b = budget.check_budget(lib, tmp_path / "work")
    assert not b.measured and b.problems() == []
    assert b.summary().startswith("budget not checked for generic: ")


def test_over_budget_spec_fails_the_report_naming_both_fields(tmp_path, capsys):
    """A FIR-only library for a Cortex-M0+ with 200 B of flash and 16 B of RAM: the report
    is still written, the command exits 1 and stderr names target.flash_bytes and
    target.ram_bytes with the measured figures."""
    require("cortex-m0plus")
    spec = spec_to_dict(load_spec(REPO / "compass.toml"))
    _, lib = target_library("budget-tiny", {"core": "cortex-m0plus", "flash_bytes": 200, "ram_bytes": 16},
                            build_root=tmp_path, base={k: spec[k] for k in ("library", "sampling", "fir")})
    report = tmp_path / "report"
    assert cli.main(["report", "--library", str(lib), "--report", str(report)]) == 1
    out, err = capsys.readouterr()
    assert "budget on cortex-m0plus (arm-none-eabi-gcc -Os): flash " in out
    errors = [line for line in err.splitlines() if line.startswith("error: ")]
    assert len(errors) == 2, err
    flash, ram = errors
    assert flash.startswith("error: target.flash_bytes: the library takes ")
    assert "over the budget of 200 B" in flash
    assert ram.startswith("error: target.ram_bytes: the library takes ")
    assert "over the budget of 16 B" in ram
    assert (Path(report) / "report.md").is_file()
