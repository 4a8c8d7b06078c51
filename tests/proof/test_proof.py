"""Frama-C/Eva absence-of-runtime-error proofs of the generated kernels (proof/).

For every kernel in proof/run.py's PROVEN list (and, for runs of any length,
PROVEN_UNBOUNDED) the Eva analysis of proof/<kernel>_main.c must report zero alarms
and no unproven property.  Installs nothing: frama-c comes from
scripts/install-tools.sh (Debian package frama-c-base).  Missing frama-c: fail under
CI=true, skip otherwise (tests/helpers/ctools.py policy).
"""

from __future__ import annotations

import subprocess

import pytest

from proof import run as proof_run  # proof/run.py
from tests.helpers import ctools

CASES = ([("bounded", k) for k in proof_run.PROVEN]
         + [("unbounded", k) for k in proof_run.PROVEN_UNBOUNDED])


@pytest.mark.parametrize("mode,kernel", CASES, ids=[f"{k}-{m}" for m, k in CASES])
def test_eva_zero_alarms(mode, kernel):
    exe = ctools.require_tool("frama-c")
    ctools.require_generated()
    # A time limit, not a result: the whole compass step and the 3-D fits take 60-100 s alone
    # on a 2-core machine and more when it is shared; only a hung analysis should hit it.
    res = proof_run.run_kernel(kernel, mode, exe, timeout=600)
    report = "\n".join([
        f"{kernel} ({mode}): {res.alarms} alarm(s), {res.unproven} unproven, {res.seconds:.1f}s",
        *[f"  {d}" for d in res.details],
        *[f"  problem: {p}" for p in res.problems],
        "command: " + " ".join(res.argv),
    ])
    assert res.clean, report + "\n" + res.output[-4000:]


def test_every_generated_source_is_analysed():
    """A new kernel cannot escape the proof: every libcompass/src file is linked by some
    analysis, and the M4 path of the FIR has its own."""
    ctools.require_generated()
    analysed = {s for k in proof_run.KERNELS.values() for s in k.sources}
    generated = {p.name for p in (ctools.REPO / "libcompass" / "src").glob("*.c")}
    assert analysed == generated
    assert "-D__ARM_FEATURE_DSP=1" in proof_run.KERNELS["lc_fir_dsp"].cpp


def test_the_harness_reports_an_alarm(tmp_path):
    """The counting is not vacuous: a driver with a real signed overflow and an
    out-of-bounds index, run through the same options, is reported with both alarms."""
    exe = ctools.require_tool("frama-c")
    bad = tmp_path / "bad_main.c"
    bad.write_text('#include "__fc_builtin.h"\n'
                   "int main(void)\n{\n"
                   "    int a[4] = { 0 };\n"
                   "    int i = Frama_C_interval(0, 4);\n"
                   "    int x = Frama_C_interval(0, 2147483647);\n"
                   "    a[i] = x + 1;\n"
                   "    return a[0];\n}\n")
    argv = [exe, *proof_run.EVA_OPTIONS, "-eva-precision", "3", str(bad)]
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, timeout=120)
    out = proc.stdout + proc.stderr
    assert [int(m.group(1)) for m in proof_run.ALARMS_RE.finditer(out)] == [2], out[-2000:]
    messages = " ".join(a["msg"] for a in proof_run.ALARM_RE.finditer(out))
    assert "signed overflow" in messages and "out of bounds" in messages, out[-2000:]
