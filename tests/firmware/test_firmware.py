"""Drop-in proof: examples/firmware/ links the generated libcompass/ sources unchanged into
a bare-metal Cortex-M3 image, runs it under qemu-system-arm (mps2-an385) and every line
it prints over semihosting equals the host cffi build on the same data, bit for bit:

  * the synthetic calibration turn through lc_compass_step (identity calibration),
  * the on-device min/max and ellipse fits of that turn (status, every struct field,
    the CRC), the min/max result being what the firmware then uses,
  * the RepoIMU recording through the whole chain (filters, calibration correction, tilt
    compensation, heading, declination): the first 2000 samples (the default image) on
    the Make route, all 8993 on the CMake route.

Two build routes, both compared: plain Make with libcompass/sources.mk at -O2, and CMake
(add_subdirectory(libcompass), toolchain file) at -Os (MinSizeRel).
Missing tools or data: skip locally, fail under CI=true (tests/helpers/ctools.py)."""
from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from examples.firmware import make_log  # examples/firmware/make_log.py
from tests.helpers import ctools

FIRMWARE = ctools.REPO / "examples" / "firmware"
TOOLCHAIN_FILE = ctools.REPO / "libcompass" / "cmake" / "arm-none-eabi.cmake"
FIRMWARE_DOC = ctools.REPO / "docs" / "firmware.md"
DOC_MARKER = "<!-- compiled by tests/firmware/test_firmware.py -->"
QEMU_TIMEOUT_S = 60
BUILD_TIMEOUT_S = 300
QEMU_ARGS = ["-M", "mps2-an385", "-nographic", "-monitor", "none", "-serial", "none",
             "-chardev", "stdio,id=sh0", "-semihosting-config", "enable=on,target=native,chardev=sh0"]


# --------------------------------------------------------------------------
# the data, as the firmware's header has it
# --------------------------------------------------------------------------
FULL_LOG = 1_000_000   # more than the recording has: every sample


def _load_log(count: int):
    from compassgen.verify.repoimu import DATA_FILE

    ctools.require_data(DATA_FILE)
    return make_log.build_log(count=count)


@pytest.fixture(scope="module")
def log():
    """The image's default: the first 2000 samples of the recording."""
    return _load_log(make_log.DEFAULT_COUNT)


@pytest.fixture(scope="module")
def full_log():
    return _load_log(FULL_LOG)


# --------------------------------------------------------------------------
# the host side: the same calls through the cffi build of libcompass/
# --------------------------------------------------------------------------
def _output_lines(tag: str, got: dict) -> list[str]:
    lines = []
    for i in range(len(got["status"])):
        fields = [i, *got["mag_filtered"][i], *got["mag_corrected"][i], *got["accel_filtered"][i],
                  got["magnetic"][i], got["true_heading"][i], got["pitch"][i], got["roll"][i], got["status"][i],
                  got["step_status"][i]]
        lines.append(" ".join([tag, *(str(int(v)) for v in fields)]))
    return lines


def _params_line(name: str, fit: int, check: int, p) -> str:
    fields = [fit, check, p.version, p.shift, p.method, *list(p.offset), *list(p.matrix), p.reserved, p.checksum]
    return " ".join(["cal", name, *(str(int(v)) for v in fields)])


def _trunc_div4(v: int) -> int:
    """C's v / 4 on int: rounds toward zero."""
    return v // 4 if v >= 0 else -((-v) // 4)


def host_lines(library, log) -> list[str]:
    ffi, lib = library.ffi, library.lib
    compass = library["compass"]
    lines = []

    # 1. calibration turn with the identity; both on-device fits of the filtered field
    compass.reset()
    turn = compass.process(log["turn_mag"], log["turn_acc"], None)
    lines += _output_lines("turn", turn)
    minmax = ffi.new("lc_cal_minmax_t *")
    ellipse = ffi.new("lc_cal_ellipse_t *")
    lib.lc_cal_minmax_init(minmax)
    lib.lc_cal_ellipse_init(ellipse)
    for row in turn["mag_filtered"]:
        values = [int(v) for v in row]
        lib.lc_cal_minmax_add(minmax, ffi.new("int16_t[3]", values))
        lib.lc_cal_ellipse_add(ellipse, ffi.new("int16_t[3]", [_trunc_div4(v) for v in values]))

    # 2. fit, check, identity fallback (as main.c)
    cal = ffi.new("lc_cal_params_t *")
    fit = lib.lc_cal_minmax_finish(minmax, 2, 0, cal)
    if fit != 0 or lib.lc_cal_params_check(cal) != 0:
        lib.lc_cal_params_identity(cal)
    lines.append(_params_line("minmax", fit, lib.lc_cal_params_check(cal), cal))
    ellipse_params = ffi.new("lc_cal_params_t *")
    fit_e = lib.lc_cal_ellipse_finish(ellipse, 0, ellipse_params)
    lines.append(_params_line("ellipse", fit_e, lib.lc_cal_params_check(ellipse_params), ellipse_params))

    # 3. the recorded log with the fitted parameters (Compass re-seals the same fields)
    params = SimpleNamespace(version=cal.version, shift=cal.shift, method=cal.method,
                             offset=list(cal.offset), matrix=list(cal.matrix), reserved=cal.reserved)
    compass.reset()
    lines += _output_lines("log", compass.process(log["log_mag"], log["log_acc"], params))
    lines.append(f"end {len(log['turn_mag'])} {len(log['log_mag'])}")
    return lines


@pytest.fixture(scope="module")
def expected(library, log):
    return host_lines(library, log)


@pytest.fixture(scope="module")
def expected_full(library, full_log):
    return host_lines(library, full_log)


# --------------------------------------------------------------------------
# tools, build, run
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def arm_gcc():
    cc = ctools.require_tool("arm-none-eabi-gcc")
    ctools.require_arm_newlib(cc)
    return cc


@pytest.fixture(scope="module")
def qemu():
    return ctools.require_tool("qemu-system-arm")


def _run(argv, what: str, timeout=BUILD_TIMEOUT_S, cwd=None) -> subprocess.CompletedProcess:
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, cwd=cwd, check=False)
    if proc.returncode != 0:
        pytest.fail(f"{what} failed ({proc.returncode}):\n$ {' '.join(map(str, argv))}\n"
                    f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}", pytrace=False)
    return proc


def run_firmware(qemu: str, elf: Path) -> tuple[list[str], float]:
    argv = [qemu, *QEMU_ARGS, "-kernel", str(elf)]
    start = time.perf_counter()
    try:
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=QEMU_TIMEOUT_S, check=False,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail(f"firmware did not exit within {QEMU_TIMEOUT_S} s: {' '.join(argv)}", pytrace=False)
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        pytest.fail(f"firmware exited with {proc.returncode}:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}",
                    pytrace=False)
    return proc.stdout.splitlines(), elapsed


def compare(got: list[str], want: list[str], route: str) -> None:
    diffs = [(i, g, w) for i, (g, w) in enumerate(zip(got, want)) if g != w]
    report = "\n".join(f"  line {i}:\n    firmware {g}\n    host     {w}" for i, g, w in diffs[:8])
    assert not diffs, f"{route}: {len(diffs)} of {len(want)} lines differ from the host build:\n{report}"
    assert len(got) == len(want), f"{route}: firmware printed {len(got)} lines, host {len(want)}"


def check_meaningful(lines: list[str]) -> None:
    """The example must exercise the real path: both fits succeed, the fitted (not the
    fallback identity) parameters are used, and the log mostly has valid headings."""
    by_tag = {}
    for line in lines:
        by_tag.setdefault(line.split()[0], []).append(line.split())
    minmax, ellipse = by_tag["cal"]
    assert minmax[1:5] == ["minmax", "0", "0", "1"] and minmax[6] == "1", minmax      # OK, check OK, method
    assert ellipse[1:5] == ["ellipse", "0", "0", "1"] and ellipse[6] == "2", ellipse  # OK, check OK, method
    status = np.array([int(f[-2]) for f in by_tag["log"]])      # the heading's status (then the step's word)
    assert np.mean(status == 0) > 0.95


def report(route: str, elf: Path, lines: list[str], elapsed: float) -> None:
    print(f"\n[firmware {route}] {elf}: {len(lines)} lines identical to the host "
          f"({sum(line.startswith('log ') for line in lines)} log samples, "
          f"{sum(line.startswith('turn ') for line in lines)} turn samples, 2 fits); qemu {elapsed:.2f} s")


# --------------------------------------------------------------------------
# the tests
# --------------------------------------------------------------------------
def test_build_files_list_the_manifest_sources():
    """libcompass/CMakeLists.txt and sources.mk name exactly the generated sources, and
    set no optimisation, warning or target flags (the firmware's own apply)."""
    lib_dir = ctools.LIBCOMPASS
    manifest = json.loads((lib_dir / "manifest.json").read_text())
    cmake = (lib_dir / "CMakeLists.txt").read_text()
    make = (lib_dir / "sources.mk").read_text()
    assert sorted(re.findall(r"^\s+(src/\S+\.c)$", cmake, re.M)) == manifest["sources"]
    assert sorted(re.findall(r"\$\(LC_DIR\)/(src/\S+\.c)", make)) == manifest["sources"]
    assert "add_library(lc_compass STATIC" in cmake
    code = "\n".join(line for text in (cmake, make) for line in text.splitlines() if not line.startswith("#"))
    for flag in ("-O", "-m", "-W", "-f", "-g"):
        assert not re.search(rf"(^|\s){flag}", code), f"host/target flag {flag}... in the build files"


def test_firmware_make_route_bit_exact(tmp_path_factory, arm_gcc, qemu, expected):
    make = ctools.require_tool("make")
    build = tmp_path_factory.mktemp("fw-make")
    _run([make, "-C", str(FIRMWARE), f"BUILD={build}", f"PYTHON={sys.executable}", f"CC={arm_gcc}", "OPT=-O2"],
         "make (examples/firmware)")
    elf = build / "fw.elf"
    lines, elapsed = run_firmware(qemu, elf)
    compare(lines, expected, "make -O2")
    check_meaningful(lines)
    report("make -O2", elf, lines, elapsed)


def test_firmware_cmake_route_bit_exact(tmp_path_factory, arm_gcc, qemu, expected_full):
    """CMake route, at -Os, with the whole recording built into the image."""
    cmake = ctools.require_tool("cmake")
    build = tmp_path_factory.mktemp("fw-cmake")
    _run([cmake, "-S", str(FIRMWARE), "-B", str(build), f"-DCMAKE_TOOLCHAIN_FILE={TOOLCHAIN_FILE}",
          "-DCMAKE_BUILD_TYPE=MinSizeRel", f"-DPython3_EXECUTABLE={sys.executable}",
          f"-DCMAKE_C_COMPILER={arm_gcc}", f"-DLOG_COUNT={FULL_LOG}"], "cmake configure (examples/firmware)")
    _run([cmake, "--build", str(build)], "cmake --build (examples/firmware)")
    assert (build / "libcompass" / "liblc_compass.a").exists(), "add_subdirectory(libcompass) built no liblc_compass.a"
    elf = build / "fw.elf"
    lines, elapsed = run_firmware(qemu, elf)
    compare(lines, expected_full, "cmake MinSizeRel")
    check_meaningful(lines)
    report("cmake -Os", elf, lines, elapsed)


def test_docs_stm32f103_example_compiles(tmp_path, arm_gcc):
    """The 200 Hz STM32F103 example in docs/firmware.md compiles against libcompass/
    for the Cortex-M3 with the firmware's warning set."""
    text = FIRMWARE_DOC.read_text()
    assert DOC_MARKER in text
    block = text.split(DOC_MARKER, 1)[1].split("```c\n", 1)[1].split("```", 1)[0]
    source = tmp_path / "stm32f103_example.c"
    source.write_text(block)
    _run([arm_gcc, *ctools.ARM_FLAGS, "-O2", "-std=c99", "-Wall", "-Wextra", "-Werror",
          f"-I{ctools.INCLUDE}", "-c", str(source), "-o", str(tmp_path / "example.o")],
         "compiling the docs/firmware.md STM32F103 example")
