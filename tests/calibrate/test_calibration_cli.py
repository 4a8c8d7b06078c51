"""`compassgen calibrate`: CSV reading (both recordings' formats, column maps, every bad
line reported with its number), the command end to end (parameter file, C header of
compiled-in constants that builds and checks in C, plot), and its verdicts on the real
recordings. Under CI=true missing recordings or compilers fail instead of skipping."""
from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import ctools
from tests.helpers.calibration_synth import level_turn_clean, readings, tumble
from compassgen import cli
from compassgen.calibrate.logs import LogError, parse_column_map, read_log
from compassgen.design.calibration.kernel import CalParams

FUSION = "fusion_sensor_data.csv"
REPOIMU = "repoimu_tstick_roll.csv"


def write_csv(path: Path, header: str, rows, delimiter=",") -> Path:
    lines = [header] + [delimiter.join(str(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def thesis_csv(tmp_path_factory):
    """Table 5-6 turn: 10 integer readings at each 15-degree position, plus a time column."""
    _, clean = level_turn_clean("table_5_6")
    r = readings(clean, np.random.default_rng(0)).reshape(-1, 2).astype(int)
    rows = [(i * 0.1, x, y, 0) for i, (x, y) in enumerate(r)]
    return write_csv(tmp_path_factory.mktemp("csv") / "thesis_turn.csv", "t (s),mag x,mag y,mag z", rows)


# --- reading -----------------------------------------------------------------------------

def test_reads_the_fusion_recording():
    log = read_log(ctools.require_data(FUSION))
    assert log.delimiter == "," and log.header_lines == 1
    assert log.columns == {"x": (8, "Magnetometer X (uT)"), "y": (9, "Magnetometer Y (uT)"),
                           "z": (10, "Magnetometer Z (uT)")}
    assert log.data.shape == (13514, 3) and not log.bad
    assert log.data[0] == pytest.approx([15.3017, 0.4328527, -41.06483])
    assert log.lines[0] == 2 and log.lines[-1] == 13515


def test_reads_the_repoimu_recording():
    log = read_log(ctools.require_data(REPOIMU))
    assert log.delimiter == ";" and log.header_lines == 2
    assert log.columns == {"x": (12, "IMU Magnetometer X"), "y": (13, "IMU Magnetometer Y"),
                           "z": (14, "IMU Magnetometer Z")}
    assert log.data.shape == (8993, 3)
    assert log.data[0] == pytest.approx([-0.33533, 0.19856, -0.88708])


def test_column_map_by_name_and_number():
    fusion = ctools.require_data(FUSION)
    by_name = read_log(fusion, parse_column_map("x=magnetometer x (ut),y=Magnetometer Y (uT)"), ("x", "y"))
    by_number = read_log(fusion, parse_column_map("x=8,y=9"), ("x", "y"))
    assert np.array_equal(by_name.data, by_number.data) and by_name.data.shape == (13514, 2)
    with pytest.raises(LogError, match="no column has that header"):
        read_log(fusion, parse_column_map("x=compass x,y=9"), ("x", "y"))
    with pytest.raises(LogError, match="the file has 10 columns"):
        read_log(fusion, parse_column_map("x=11,y=9"), ("x", "y"))
    with pytest.raises(LogError, match="AXIS=COLUMN"):
        parse_column_map("nonsense")
    with pytest.raises(LogError, match="x and y are required"):
        parse_column_map("x=1")


def test_every_bad_line_is_reported(tmp_path):
    rows = [(0, 1.0, 2.0, 3.0), (1, "abc", 2.0, 3.0), (2, 1.0, "", 3.0), (3, 1.0, 2.0), (4, "nan", 2, 3),
            (5, 4.0, 5.0, 6.0)]
    path = write_csv(tmp_path / "bad.csv", "time,mag x,mag y,mag z", rows)
    with pytest.raises(LogError) as info:
        read_log(path)
    text = str(info.value)
    assert "4 bad value(s) in 4 line(s)" in text
    for line, column, reason in ((3, "mag x", "not a number: 'abc'"), (4, "mag y", "empty"),
                                 (5, "mag z", "missing (the line has 3 fields)"), (6, "mag x", "not finite")):
        assert f"{path}:{line}: column '{column}': {reason}" in text
    log = read_log(path, skip_bad=True)
    assert log.lines.tolist() == [2, 7] and [b.line for b in log.bad] == [3, 4, 5, 6]


def test_blank_lines_and_headerless_files(tmp_path):
    path = tmp_path / "blank.csv"
    path.write_text("mag x;mag y\n1;2\n\n3;4\n\n")
    log = read_log(path, axes=("x", "y"))
    assert log.blank_lines == 2 and log.data.tolist() == [[1, 2], [3, 4]]
    (tmp_path / "plain.csv").write_text("1,2\n3,4\n")
    with pytest.raises(LogError, match="no header row"):
        read_log(tmp_path / "plain.csv", axes=("x", "y"))
    log = read_log(tmp_path / "plain.csv", parse_column_map("x=1,y=2"), ("x", "y"))
    assert log.data.tolist() == [[1, 2], [3, 4]]


# --- the command ---------------------------------------------------------------------------

def run(args, capsys):
    code = cli.main(["calibrate", *map(str, args)])
    out = capsys.readouterr()
    return code, out.out, out.err


def load_params(path: Path) -> dict:
    doc = tomllib.loads(path.read_text())
    c = doc["c_params"]
    p = CalParams(shift=c["shift"], method=c["method"], offset=tuple(c["offset_q8"]), matrix=tuple(c["matrix"]),
                  version=c["version"], reserved=c["reserved"])
    assert p.checksum == c["checksum"]
    return doc


@pytest.mark.parametrize("method", ["ellipse", "ellipse-thesis", "minmax"])
def test_calibrate_thesis_turn(thesis_csv, tmp_path, capsys, method):
    code, out, err = run([thesis_csv, "--method", method, "--out-dir", tmp_path, "--name", "dev"], capsys)
    assert code == 0, err
    assert "240 samples" in out and "verdict: good" in out
    doc = load_params(tmp_path / "dev_calibration.toml")
    assert doc["calibration"]["method"] == method.split("-")[0]
    assert doc["verdict"]["ok"] is True
    assert doc["calibration"]["offset"][:2] == pytest.approx([-309.3336, -61.5721], abs=1.0)
    assert doc["c_params"]["correction_error_bound_lsb"] < 2.0
    assert (tmp_path / "lc_cal_dev_params.h").exists()
    png = tmp_path / "dev_calibration.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000


def test_json_format_and_thesis_radius(thesis_csv, tmp_path, capsys):
    import json

    code, _, err = run([thesis_csv, "--format", "json", "--radius", "thesis", "--out-dir", tmp_path, "--no-plot"],
                       capsys)
    assert code == 0, err
    doc = json.loads((tmp_path / "thesis_turn_calibration.json").read_text())
    assert doc["calibration"]["radius"] == pytest.approx(306.6696, abs=1.0)
    assert not (tmp_path / "thesis_turn_calibration.png").exists()


def test_compiled_in_header_builds_and_checks(thesis_csv, tmp_path, capsys):
    """The header's constants, compiled with the library's lc_cal.c under the strict
    flags, pass lc_cal_params_check and correct a sample as the Python model does."""
    cc = ctools.require_tool("gcc")
    code, _, err = run([thesis_csv, "--out-dir", tmp_path, "--name", "bench", "--no-plot"], capsys)
    assert code == 0, err
    doc = load_params(tmp_path / "bench_calibration.toml")
    c = doc["c_params"]
    p = CalParams(shift=c["shift"], method=c["method"], offset=tuple(c["offset_q8"]), matrix=tuple(c["matrix"]))
    main = tmp_path / "main.c"
    main.write_text(
        '#include <stdio.h>\n#include "lc_cal_bench_params.h"\n'
        "static const lc_cal_params_t cal = LC_CAL_BENCH_PARAMS;\n"
        "int main(void)\n{\n    const int16_t raw[3] = { -120, 180, 7 };\n    int16_t out[3];\n"
        "    lc_cal_correct(&cal, raw, out);\n"
        '    printf("%u %d %d %d\\n", (unsigned)lc_cal_params_check(&cal), out[0], out[1], out[2]);\n'
        "    return 0;\n}\n")
    stdout = ctools.build_and_run(cc, main, [ctools.SRC / "lc_cal.c"], [ctools.INCLUDE, tmp_path], tmp_path / "bench")
    status, *out = map(int, stdout.split())
    assert status == 0
    assert out == p.correct(np.array([-120, 180, 7])).tolist()


def test_calibrate_ellipsoid_on_a_tumble(tmp_path, capsys):
    raw = np.round(tumble("table_5_2", 300, np.random.default_rng(4), noise=True)).astype(int)
    path = write_csv(tmp_path / "tumble.csv", "mag_x,mag_y,mag_z", raw.tolist())
    code, out, err = run([path, "--method", "ellipsoid", "--out-dir", tmp_path, "--no-plot"], capsys)
    assert code == 0, err
    doc = load_params(tmp_path / "tumble_calibration.toml")
    assert doc["calibration"]["offset"] == pytest.approx([-185.5492, -10.2168, 50.0], abs=1.5)


def test_calibrate_fusion_recording_is_honest(tmp_path, capsys):
    """The real recording with incomplete coverage: the sphere fit is written with its
    'poor coverage' verdict (exit 3); the ellipsoid says ill-conditioned (exit 3, or 1
    when its absurd centre does not even fit the C struct); the repeated
    rows of the slower magnetometer are collapsed and counted."""
    fusion = ctools.require_data(FUSION)
    code, out, err = run([fusion, "--method", "sphere", "--scale", "100", "--out-dir", tmp_path, "--no-plot"],
                         capsys)
    assert code == 3
    assert "10845 consecutive repeats collapsed" in out and "poor coverage" in err
    doc = load_params(tmp_path / "fusion_sensor_data_calibration.toml")
    assert doc["verdict"]["ok"] is False and doc["source"]["samples_fitted"] == 13514 - 10845
    assert 0.030 < doc["quality"]["magnitude_spread_after"] <= 0.038
    code, _, err = run([fusion, "--method", "ellipsoid", "--out-dir", tmp_path, "--no-plot",
                        "--name", "fusion_ellipsoid"], capsys)
    assert code == 3 and "ill-conditioned" in err
    # At 0.01 uT a count, that nonsense centre is not even representable: refused.
    code, _, err = run([fusion, "--method", "ellipsoid", "--scale", "100", "--out-dir", tmp_path, "--no-plot",
                        "--name", "fusion_ellipsoid_fine"], capsys)
    assert code == 1 and "no C parameters can hold this fit" in err and "ill-conditioned" in err


def test_calibrate_errors(tmp_path, capsys):
    path = write_csv(tmp_path / "bad.csv", "mag x,mag y", [(1, 2), ("x", 3), (4, 5)])
    code, _, err = run([path, "--out-dir", tmp_path], capsys)
    assert code == 1 and f"{path}:3: column 'mag x': not a number: 'x'" in err
    assert not list(tmp_path.glob("*calibration*"))
    code, _, err = run([tmp_path / "missing.csv"], capsys)
    assert code == 1 and "missing.csv" in err
    code, _, err = run([path, "--radius", "-3"], capsys)
    assert code == 1 and "--radius" in err
    line = write_csv(tmp_path / "line.csv", "mag x,mag y", [(i, 2 * i) for i in range(30)])
    code, _, err = run([line, "--out-dir", tmp_path], capsys)
    assert code == 1 and "on a line" in err
    big = write_csv(tmp_path / "big.csv", "mag x,mag y", [(i, i * i) for i in range(30)])
    code, _, err = run([big, "--scale", "100", "--out-dir", tmp_path], capsys)
    assert code == 1 and "beyond int16" in err


def test_cli_entry_point(thesis_csv, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "compassgen.cli", "calibrate", str(thesis_csv), "--out-dir",
                           str(tmp_path), "--no-plot"], capture_output=True, text=True, cwd=ctools.REPO)
    assert proc.returncode == 0, proc.stderr
    assert "verdict: good" in proc.stdout


def test_rerun_announces_replacement_and_a_failed_run_keeps_previous_outputs(thesis_csv, tmp_path, capsys):
    """No data lost: outputs are replaced atomically and never silently; a run that fails
    (here: a log with a bad line, without --skip-bad-lines) leaves them byte for byte."""
    args = [thesis_csv, "--method", "ellipse", "--out-dir", tmp_path, "--name", "dev"]
    code, _, err = run(args, capsys)
    assert code == 0 and "replacing" not in err
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    code, _, err = run(args, capsys)
    assert code == 0
    for name in before:
        assert f"replacing existing {tmp_path / name}" in err
    broken = tmp_path / "broken.csv"
    broken.write_text(Path(thesis_csv).read_text() + "12,not-a-number\n")
    code, _, err = run([broken, "--method", "ellipse", "--out-dir", tmp_path, "--name", "dev"], capsys)
    assert code == 1 and "line" in err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.name in before} == before
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


@pytest.mark.parametrize("name, text, options, message", [
    ("missing_columns.csv", "time,gx,gy\n0,1,2\n", {}, "cannot tell which column is the magnetometer x"),
    ("empty.csv", "", {}, "the file is empty"),
    ("wrong_delimiter.csv", "mag x;mag y\n1;2\n3;4\n", {"delimiter": ","}, "is that the file's delimiter"),
    ("truncated.csv", "mag x,mag y\n1,2\n3,4\n5,", {}, "truncated.csv:4: column 'mag y': empty"),
    ("infinite.csv", "mag x,mag y\n1,2\ninf,4\n", {}, "infinite.csv:3: column 'mag x': not finite"),
    ("text.csv", "mag x,mag y\n1,2\n3,four\n", {}, "text.csv:3: column 'mag y': not a number"),
])
def test_bad_logs_are_errors_that_name_file_and_line(tmp_path, name, text, options, message):
    """docs/bad-input.md: each bad CSV class gets an error naming the problem."""
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(LogError) as info:
        read_log(path, axes=("x", "y"), **options)
    assert message in str(info.value)


def test_large_log_reads_every_line(tmp_path):
    """A 200 000-line log: every sample read, none dropped."""
    n = 200_000
    path = tmp_path / "large.csv"
    path.write_text("mag x,mag y\n" + "".join(f"{i % 1000},{-(i % 777)}\n" for i in range(n)))
    log = read_log(path, axes=("x", "y"))
    assert len(log.data) == n and not log.bad
    assert log.data[-1].tolist() == [(n - 1) % 1000, -((n - 1) % 777)]
