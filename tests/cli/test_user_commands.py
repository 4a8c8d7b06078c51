"""The commands as a firmware engineer uses them in a folder of their own: `init`, paths
relative to the current folder, names that become files, log column spellings and a
log reader whose memory does not grow with the file."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from compassgen import cli
from compassgen.calibrate.logs import LogError, axis_columns, read_log
from compassgen.design.spec import load_spec
from compassgen.design.spec_templates import THESIS


def run_cli(*argv, cwd):
    old = os.getcwd()
    os.chdir(cwd)
    try:
        return cli.main(list(argv))
    finally:
        os.chdir(old)


def test_init_writes_the_commented_thesis_spec_and_refuses_to_overwrite(tmp_path, capsys):
    assert run_cli("init", cwd=tmp_path) == 0
    written = tmp_path / "compass.toml"
    assert written.read_text() == THESIS.render()
    assert load_spec(written) == load_spec()
    assert "# taps: Number of taps" in written.read_text()
    written.write_text("# mine\n")
    assert run_cli("init", cwd=tmp_path) == 1
    assert "exists already" in capsys.readouterr().err
    assert written.read_text() == "# mine\n"


def test_commands_without_a_spec_say_how_to_get_one(tmp_path, capsys):
    assert run_cli("design", cwd=tmp_path) == 1
    err = capsys.readouterr().err
    assert "compass.toml not found" in err and "compassgen init" in err


def test_design_in_an_empty_folder_writes_nothing(tmp_path):
    assert run_cli("init", cwd=tmp_path) == 0
    assert run_cli("design", cwd=tmp_path) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["compass.toml"]


@pytest.mark.parametrize("header, axis", [
    ("mx,my,mz", "x"), ("mag_x,mag_y,mag_z", "y"), ("MagX,MagY,MagZ", "z"), ("m_x,m_y,m_z", "x"),
    ("time,Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)", "y"),
    ("t;IMU Magnetometer X;IMU Magnetometer Y;IMU Magnetometer Z", "z"), ("x,y,z", "x"),
    ("ax,ay,az,mx,my,mz", "x"), ("compass_x,compass_y,compass_z", "z"), ("magX,magY,magZ", "x"),
])
def test_common_column_spellings_are_detected(header, axis):
    names = header.replace(";", ",").split(",")
    hits = axis_columns(names, axis)
    assert len(hits) == 1
    chosen = names[hits[0]].lower()
    assert axis in chosen and not chosen.startswith("a")


def test_accelerometer_columns_are_not_taken_for_the_magnetometer():
    assert axis_columns(["ax", "ay", "az"], "x") == []
    assert axis_columns(["accel_x", "max", "x_acc"], "x") == []


def test_unknown_columns_name_the_candidates(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("mag_x,mx,my,mz\n1,2,3,4\n")
    with pytest.raises(LogError) as info:
        read_log(log)
    assert "2 candidates: 'mag_x', 'mx'" in str(info.value)


@pytest.mark.parametrize("name", ["../../x", "a*/ int x; /*", "UPPER", "1abc", "", "a" * 32])
def test_calibrate_rejects_names_that_are_no_file_or_c_name(tmp_path, capsys, name):
    log = tmp_path / "turn.csv"
    angle = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    log.write_text("mx,my\n" + "".join(f"{1000 * np.cos(a):.1f},{800 * np.sin(a):.1f}\n" for a in angle))
    out = tmp_path / "out"
    assert run_cli("calibrate", str(log), "--name", name, "--out-dir", str(out), "--no-plot",
                   "--spec", str(tmp_path / "none.toml"), cwd=tmp_path) == 1
    assert "--name" in capsys.readouterr().err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["turn.csv"]


def test_calibrate_header_is_for_the_library_prefix(tmp_path):
    spec = tmp_path / "acme.toml"
    spec.write_text(THESIS.render().replace('prefix = "lc"', 'prefix = "acme"'))
    log = tmp_path / "turn.csv"
    angle = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    log.write_text("mx,my\n" + "".join(f"{1000 * np.cos(a) + 30:.1f},{800 * np.sin(a) - 20:.1f}\n" for a in angle))
    assert run_cli("calibrate", str(log), "--spec", str(spec), "--name", "bench", "--no-plot", cwd=tmp_path) == 0
    header = (tmp_path / "acme_cal_bench_params.h").read_text()
    assert '#include "acme_cal.h"' in header and "lc_" not in header


def test_log_reader_memory_does_not_grow_with_the_text(tmp_path):
    """1 000 000 rows of 7 columns (about 45 MB of text): the reader keeps 3 floats and a
    line number a row (32 MB) and nothing of the text."""
    rows = 1_000_000
    path = tmp_path / "big.csv"
    rng = np.random.default_rng(0)
    values = rng.normal(0, 300, (rows, 7))
    with path.open("w") as f:
        f.write("t,ax,ay,az,mx,my,mz\n")
        np.savetxt(f, values, fmt="%.3f", delimiter=",")
    script = textwrap.dedent(f"""
        import resource, json
        from compassgen.calibrate.logs import read_log
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        log = read_log({str(path)!r})
        after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(json.dumps({{"rows": len(log.data), "grown_kb": after - before}}))
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, timeout=300)
    result = json.loads(proc.stdout)
    assert result["rows"] == rows
    assert path.stat().st_size > 40e6
    assert result["grown_kb"] < 120_000, result   # data 32 MB + copies; the old reader took > 700 MB


def test_generation_is_deterministic_and_traceable(tmp_path):
    """Same spec and generator version: identical bytes, whatever the output folder; every
    file names the generator version and the spec's SHA-256, as the manifest does."""
    import hashlib

    from compassgen import __version__

    (tmp_path / "compass.toml").write_text(THESIS.render())
    assert run_cli("generate", "--out", "one", cwd=tmp_path) == 0
    assert run_cli("generate", "--out", "other/two", cwd=tmp_path) == 0
    one = {p.relative_to(tmp_path / "one"): p.read_bytes() for p in (tmp_path / "one").rglob("*") if p.is_file()}
    two = {p.relative_to(tmp_path / "other" / "two"): p.read_bytes()
           for p in (tmp_path / "other" / "two").rglob("*") if p.is_file()}
    assert one == two and len(one) > 20
    manifest = json.loads(one[Path("manifest.json")])
    canonical = json.dumps(manifest["spec"], sort_keys=True, separators=(",", ":"))
    digest = hashlib.sha256(canonical.encode()).hexdigest()
    assert manifest["spec_sha256"] == digest and manifest["generator_version"] == __version__
    for rel, data in one.items():
        if rel.suffix in (".c", ".h") or rel.name in ("CMakeLists.txt", "sources.mk"):
            text = data.decode()
            assert f"compassgen {__version__}" in text and digest in text.replace("\n * ", "").replace("\n# ", ""), rel
    fixed = one[Path("include/lc_fixed.h")].decode()
    assert f'#define LC_SPEC_SHA256 "{digest}"' in fixed and f'#define LC_GENERATOR_VERSION "{__version__}"' in fixed


def test_a_failing_report_leaves_the_previous_one(tmp_path, monkeypatch, designs, library):
    """The report is rendered into a staging folder and moved into place only when whole."""
    from compassgen import pipeline
    from compassgen.kernels import FAMILIES

    out = tmp_path / "report"
    out.mkdir()
    (out / "report.md").write_text("previous\n")
    (out / "notes.txt").write_text("the user's\n")

    def broken(ctx, name, design):
        (ctx.out_dir / "iir_response.png").write_bytes(b"half")
        raise RuntimeError("boom")

    monkeypatch.setattr(pipeline, "report_sections", lambda d: [("fir", FAMILIES["fir"].report), ("iir", broken)])
    with pytest.raises(RuntimeError):
        pipeline.write_report(designs, library, out)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "report.md"]
    assert (out / "report.md").read_text() == "previous\n"
    assert [p for p in tmp_path.iterdir() if p.name.startswith(".")] == []


@pytest.mark.parametrize("interrupt_after", ["designing", "measuring the C"])
def test_ctrl_c_leaves_no_half_written_output(tmp_path, interrupt_after):
    """SIGINT while designing: nothing is written; while measuring (the library is whole by
    then): no report folder, not a partial one. Exit status 130 either way."""
    import signal
    import time

    (tmp_path / "compass.toml").write_text(THESIS.render())
    proc = subprocess.Popen([sys.executable, "-m", "compassgen.cli", "build"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = ""
    deadline = time.monotonic() + 600
    while interrupt_after not in seen and time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line:
            break
        seen += line
    assert interrupt_after in seen, seen
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 130, seen + err
    names = sorted(p.name for p in tmp_path.iterdir())
    if interrupt_after == "designing":
        assert names == ["compass.toml"], names
    else:
        assert names == ["compass.toml", "libcompass"], names
        assert (tmp_path / "libcompass" / "manifest.json").is_file()
