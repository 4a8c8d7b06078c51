"""Log collection end to end, under QEMU with a simulated sensor (examples/firmware):

  1. collect.elf streams the raw sensor triples as CSV over semihosting while the
     (simulated) user tumbles the device;
  2. `compassgen calibrate` fits an ellipsoid to that log and writes the C header;
  3. use.elf compiles the header in (static const lc_cal_params_t cal = LC_CAL_DEVICE_PARAMS)
     and runs lc_compass_step over the use run: a level half turn, a tilted half turn,
     then a magnet;

and checks: the CSV is the sensor's samples exactly; the calibration's verdict is good;
every line use.elf prints equals the host cffi build with the same parameters; the
heading follows the simulated truth (the step's output changes only at evaluating steps,
once a block with the block chain: each output is that block's heading, held until the
next); the magnet is reported (DISTURBED, HELD).
Missing tools: skip locally, fail under CI=true (tests/helpers/ctools.py)."""
from __future__ import annotations

import importlib.util
import subprocess
import sys

import numpy as np
import pytest

from tests.helpers import ctools
from compassgen.cli import main as compassgen
from compassgen.design.calibration.kernel import CalParams
from compassgen.design.compass import evaluated_steps, evaluations_within

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised only on Python 3.10
    import tomli as tomllib

FIRMWARE = ctools.REPO / "examples" / "firmware"
QEMU = ["-M", "mps2-an385", "-nographic", "-monitor", "none", "-serial", "none", "-chardev", "stdio,id=sh0",
        "-semihosting-config", "enable=on,target=native,chardev=sh0"]
FILTER_DELAY = 4.5          # samples before its evaluating step: the median-average of 10 on a steady turn
STEP_MARGIN = 40            # samples either side of the attitude step between the half turns


def _sim():
    spec = importlib.util.spec_from_file_location("firmware_make_sim", FIRMWARE / "make_sim.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_sim = _sim()


def image(build, target: str, **variables) -> subprocess.CompletedProcess:
    """make <target> in examples/firmware, then run <target>.elf under qemu: its stdout."""
    make, cc = ctools.require_tool("make"), ctools.require_tool("arm-none-eabi-gcc")
    ctools.require_arm_newlib(cc)
    qemu = ctools.require_tool("qemu-system-arm")
    extra = [f"{k}={v}" for k, v in variables.items()]
    built = subprocess.run([make, "-C", str(FIRMWARE), f"BUILD={build}", f"PYTHON={sys.executable}", target, *extra],
                           capture_output=True, text=True, timeout=300)
    assert built.returncode == 0, f"make {target}:\n{built.stdout[-3000:]}\n{built.stderr[-3000:]}"
    ran = subprocess.run([qemu, *QEMU, "-kernel", str(build / f"{target}.elf")], capture_output=True, text=True,
                         timeout=60, stdin=subprocess.DEVNULL)
    assert ran.returncode == 0, f"{target}.elf exited {ran.returncode}:\n{ran.stderr[-2000:]}"
    return ran


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    """The three steps; returns the paths and outputs."""
    root = tmp_path_factory.mktemp("collect")
    build = root / "build"
    log = root / "log.csv"
    log.write_text(image(build, "collect").stdout)
    rc = compassgen(["calibrate", str(log), "--method", "ellipsoid", "--name", "device", "--library",
                     str(ctools.LIBCOMPASS), "--out-dir", str(root / "cal"), "--no-plot"])
    lines = image(build, "use", CAL_DIR=root / "cal").stdout.splitlines()
    return {"log": log, "calibrate_rc": rc, "cal": root / "cal", "lines": lines}


def test_the_log_is_the_sensor_s_samples(sequence):
    sim = make_sim.build()["tumble"]
    rows = sequence["log"].read_text().splitlines()
    assert rows[0] == "mx,my,mz,ax,ay,az"
    data = np.array([[int(v) for v in row.split(",")] for row in rows[1:]])
    assert np.array_equal(data, np.c_[sim["mag"], sim["acc"]])


def test_calibrate_fits_the_log_and_writes_the_header(sequence):
    assert sequence["calibrate_rc"] == 0                       # verdict good
    header = (sequence["cal"] / "lc_cal_device_params.h").read_text()
    assert "#define LC_CAL_DEVICE_PARAMS {" in header
    assert sequence["lines"][0] == f"cal 0 {params(sequence).method}"   # checked OK on the device


def params(sequence) -> CalParams:
    c = tomllib.loads((sequence["cal"] / "device_calibration.toml").read_text())["c_params"]
    return CalParams(shift=c["shift"], method=c["method"], offset=tuple(c["offset_q8"]), matrix=tuple(c["matrix"]),
                     version=c["version"], reserved=c["reserved"])


def host_lines(library, p: CalParams) -> list[str]:
    sim = make_sim.build()["use"]
    c = library.compass
    c.reset()
    c.learn_reference(evaluations_within(make_sim.LEARN_SAMPLES, c.period))   # use.c's count
    out = c.process(sim["mag"], sim["acc"], p)
    lines = [f"cal 0 {p.method}"]
    for i in range(len(sim["mag"])):
        fields = [i, out["magnetic"][i], out["true_heading"][i], out["pitch"][i], out["roll"][i], out["status"][i],
                  out["step_status"][i]]
        lines.append("use " + " ".join(str(int(v)) for v in fields))
    return lines + [f"end {len(sim['mag'])}"]


def test_the_firmware_equals_the_host_build(sequence, library):
    assert sequence["lines"] == host_lines(library, params(sequence))


def test_the_heading_follows_the_truth_and_the_magnet_is_reported(sequence, library):
    sim = make_sim.build()["use"]
    rows = np.array([[int(v) for v in line.split()[1:]] for line in sequence["lines"] if line.startswith("use ")])
    magnetic, status = rows[:, 1] * 360.0 / 65536, rows[:, 6]
    n = len(rows)
    i = np.arange(n)
    c = library.compass
    # the evaluating step whose output step i repeats: the heading of that step's block
    source = np.maximum.accumulate(np.where(evaluated_steps(n, c.period), i, 0))
    assert np.array_equal(rows[:, 1:], rows[source, 1:])
    lagged = np.mod(10.0 + 22.5 * (source - FILTER_DELAY) / make_sim.RATE_HZ, 360.0)
    err = np.mod(magnetic - lagged + 180.0, 360.0) - 180.0
    half = n // 2
    steady = (status == 0) & (np.abs(i - half) > STEP_MARGIN)
    assert steady.sum() > 0.8 * n - (make_sim.MAGNET[1] - make_sim.MAGNET[0]) - 400
    assert np.sqrt(np.mean(err[steady] ** 2)) < 0.2 and np.max(np.abs(err[steady])) < 0.5
    start, end = make_sim.MAGNET
    disturbed = (status & c.status_bits["DISTURBED"]) != 0
    held = (status & c.status_bits["HELD"]) != 0
    first = start + int(np.argmax(disturbed[start:]))
    assert not disturbed[:start].any() and first - start <= 0.25 * make_sim.RATE_HZ
    assert held[first:end].all()
    assert abs(np.mod(magnetic[first] - lagged[start - 1] + 180.0, 360.0) - 180.0) < 1.0
    assert not disturbed[end + 200:].any()
