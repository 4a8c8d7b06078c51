"""The user's workflow, as the README's "Use it in your own firmware project" section
gives it: the wheel of this repository installed (not editable) into a fresh virtual
environment, then, in an empty folder of one's own, `init`, a prefix of one's own,
`build`, `calibrate` a log against that library and compile its header with it, and
`bench --quick --library`; nothing may be written into site-packages.

The fresh environment gets the project's dependencies from the test's own environment
through a .pth file (no download, and the repository's editable install is not visible
there: .pth files of an added folder are not run), so only the wheel provides compassgen."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import ctools

TIMEOUT = 900


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(compassgen executable, its site-packages folder, environment) of a fresh venv
    with the wheel installed."""
    root = tmp_path_factory.mktemp("wheel")
    # The tracked files, copied: building in the repository would leave a build/ folder there.
    source = root / "src"
    tracked = subprocess.run(["git", "ls-files"], cwd=ctools.REPO, capture_output=True, text=True, check=True)
    for rel in tracked.stdout.split():
        if (ctools.REPO / rel).is_file():
            (source / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ctools.REPO / rel, source / rel)
    wheel_dir = root / "dist"
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                            "-w", str(wheel_dir), str(source)], capture_output=True, text=True, timeout=TIMEOUT)
    assert built.returncode == 0, built.stdout + built.stderr
    (wheel,) = wheel_dir.glob("libcompass_gen-*.whl")
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=TIMEOUT)
    python = venv / "bin" / "python"
    site = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    (site / "zz_project_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    install = subprocess.run([str(python), "-m", "pip", "install", "--no-deps", "-q", str(wheel)],
                             capture_output=True, text=True, timeout=TIMEOUT)
    assert install.returncode == 0, install.stdout + install.stderr
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env['PATH']}"
    return venv / "bin" / "compassgen", site, env


def run(installed, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    exe, _, env = installed
    proc = subprocess.run([str(exe), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    assert proc.returncode == 0, f"compassgen {' '.join(args)}:\n{proc.stdout}\n{proc.stderr}"
    return proc


def test_the_wheel_has_what_the_commands_need(installed, tmp_path):
    _, site, _ = installed
    package = site / "compassgen"
    assert (package / "codegen" / "templates" / "fixed.h.in").is_file()
    assert (package / "verify" / "csrc" / "atan2_sweep.c").is_file()
    assert (package / "benchmarks" / "harness" / "bench.ld").is_file()
    assert not (site / "design").exists() and not (site / "libcompass").exists()
    imported = subprocess.run([str(site.parents[2] / "bin" / "python"), "-c",
                               "import compassgen, compassgen.kernels; print(compassgen.__file__)"],
                              capture_output=True, text=True, env=installed[2], check=True, cwd=tmp_path).stdout
    assert imported.strip().startswith(str(site))


def test_init_build_calibrate_bench_in_an_empty_folder(installed, tmp_path):
    ctools.require_tool("arm-none-eabi-gcc")
    _, site, _ = installed
    before = snapshot(site)
    project = tmp_path / "my_firmware"
    project.mkdir()

    run(installed, project, "init")
    spec = project / "compass.toml"
    spec.write_text(spec.read_text().replace('prefix = "lc"', 'prefix = "acme"'))
    run(installed, project, "build")
    library = project / "libcompass"
    assert (library / "include" / "acme_fir.h").is_file() and (library / "manifest.json").is_file()
    assert (project / "report" / "report.html").is_file()

    angle = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    log = project / "turn.csv"
    log.write_text("time,mag_x,mag_y\n" + "".join(
        f"{i * 0.05:.2f},{900 * np.cos(a) - 120:.1f},{700 * np.sin(a) + 40:.1f}\n" for i, a in enumerate(angle)))
    run(installed, project, "calibrate", "turn.csv", "--library", "libcompass", "--name", "bench_unit", "--no-plot")
    header = project / "acme_cal_bench_unit_params.h"
    assert '#include "acme_cal.h"' in header.read_text()
    (project / "use_params.c").write_text(textwrap.dedent("""\
        #include "acme_cal_bench_unit_params.h"
        const acme_cal_params_t device_calibration = ACME_CAL_BENCH_UNIT_PARAMS;
    """))
    compiled = subprocess.run(["arm-none-eabi-gcc", "-mcpu=cortex-m3", "-mthumb", "-std=c99", "-Wall", "-Werror",
                               "-I", str(library / "include"), "-I", str(project), "-c", "use_params.c",
                               "-o", "use_params.o"], cwd=project, capture_output=True, text=True)
    assert compiled.returncode == 0, compiled.stderr

    bench = run(installed, project, "bench", "--quick", "--library", "libcompass")
    assert "acme_fir" in bench.stdout

    assert snapshot(site) == before, "a command wrote into site-packages"
    written = sorted(p.name for p in project.iterdir())
    assert written == ["acme_cal_bench_unit_params.h", "bench_unit_calibration.toml", "compass.toml", "libcompass",
                       "report", "turn.csv", "use_params.c", "use_params.o"], written
