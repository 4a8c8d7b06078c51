"""The target matrix (targets/, issue 15): the probe program runs every kernel of the
committed library on every emulated target, and each target's checksums equal the
host's (the host build is the one the rest of the suite checks against the oracles).
One build and one emulator run per target."""
from __future__ import annotations

import json
import shutil

import pytest

from compassgen.targets import matrix, platforms
from compassgen.targets.probe import DRIVERS, probe_source
from compassgen.targets.run import HERE

from tests.helpers.ctools import LIBCOMPASS, missing

RUNNABLE = [t for t in platforms.TARGETS if t.runs and t.name != "host"]
MANIFEST = json.loads((LIBCOMPASS / "manifest.json").read_text())
COMMITTED = json.loads((HERE / "results.json").read_text())
TOLERANCE = 0.02  # as the benchmarks' instruction counts


def require(target: platforms.Target) -> None:
    absent = target.missing_tools()
    if absent:
        missing(f"{target.name}: {', '.join(absent)} not found (run `make tools`: "
                f"apt-get install {' '.join(target.packages)})")


def probe(target: platforms.Target, library, out):
    require(target)
    return matrix.run(target, matrix.build(target, library, out / target.name))


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return probe(platforms.BY_NAME["host"], LIBCOMPASS, tmp_path_factory.mktemp("host"))


def test_host_probe_covers_every_kernel_and_the_fits_succeed(host):
    assert set(host.checksums) == set(MANIFEST["kernels"])
    # the calibration fits must reach their end (status OK), else the probe would only
    # compare an early refusal
    assert host.statuses and all(code == 0 for code in host.statuses.values()), host.statuses


@pytest.mark.parametrize("target", RUNNABLE, ids=lambda t: t.name)
def test_target_is_bit_exact_with_host(target, host, tmp_path):
    run = probe(target, LIBCOMPASS, tmp_path)
    expected = target.expected(host.checksums)
    differ = {k: (v, run.checksums.get(k)) for k, v in expected.items() if run.checksums.get(k) != v}
    assert not differ, f"{target.title}: kernels whose outputs differ from the host's: {differ}"
    assert set(run.checksums) == set(expected)
    assert run.statuses == host.statuses
    assert run.checksums == target.expected(COMMITTED["host_checksums"]), \
        "run `.venv/bin/python -m targets.run` and commit"
    if target.counter:
        assert run.costs and all(unit == target.counter for _, _, unit in run.costs.values())
        committed = COMMITTED["targets"][target.name]["costs"]
        off = {k: (total, committed[k]["total"]) for k, (total, _, _) in run.costs.items()
               if abs(total - committed[k]["total"]) > TOLERANCE * committed[k]["total"]}
        assert not off, f"counts moved by more than 2 % (measured, committed): {off}"


def test_matrix_catches_the_16_bit_shift(tmp_path):
    """The pre-fix lc_fixed.h (`1u << (31u - shift)`) on AVR: the FIR differs from
    the host (every output saturated, the issue's report); the q31 IIR rounds with its own
    64-bit helpers (lc_iir.c), so the same int-width slip is planted there."""
    avr = platforms.BY_NAME["avr"]
    require(avr)
    lib = tmp_path / "libcompass"
    shutil.copytree(LIBCOMPASS, lib)
    fixed = lib / "include" / "lc_fixed.h"
    text = fixed.read_text()
    broken = text.replace("(uint32_t)1u << (31u - shift)", "1u << (31u - shift)")
    assert broken != text
    fixed.write_text(broken)
    iir = lib / "src" / "lc_iir.c"
    iir_text = iir.read_text()
    iir_broken = iir_text.replace("(uint32_t)1u << offset_bit", "1u << offset_bit")
    assert iir_broken != iir_text
    iir.write_text(iir_broken)
    host = probe(platforms.BY_NAME["host"], lib, tmp_path / "host")
    run = probe(avr, lib, tmp_path / "avr")
    differ = {k for k, v in avr.expected(host.checksums).items() if run.checksums[k] != v}
    assert {"fir", "iir"} <= differ


def test_every_manifest_kernel_has_a_driver():
    source = probe_source(MANIFEST)
    for name in MANIFEST["kernels"]:
        assert f"static void probe_{name}(void)" in source and f"probe_{name}();" in source


def test_a_kernel_without_a_driver_is_an_error():
    manifest = json.loads(json.dumps(MANIFEST))
    manifest["kernels"]["newthing"] = {"kind": "newthing", "c": {"header": "lc_newthing.h"}}
    assert "newthing" not in DRIVERS
    with pytest.raises(KeyError, match="newthing.*DRIVERS"):
        probe_source(manifest)


def test_parse_reads_simavr_output():
    text = "\x1b[32mk fir 0123abcd.\n\x1b[0m\x1b[32mc fir_step 1094 1 cycles.\n\x1b[0m\x1b[32mprobe end.\n\x1b[0m"
    run = matrix.parse("avr", text)
    assert run.checksums == {"fir": "0123abcd"} and run.costs == {"fir_step": (1094, 1, "cycles")}
    assert run.complete
