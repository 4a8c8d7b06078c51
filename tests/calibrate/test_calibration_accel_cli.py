"""`compassgen calibrate --sensor accel`: static runs found in a tumble log, the fit, the
parameter file, the accelerometer and alignment headers (compiled with the library's C:
lc_frame_check accepts them, the step installs them), the refusals (a missing position,
a fit outside the spec's limits, a mounting rotation beyond max_alignment_deg), and the
real x-io recording, whose static parts do not cover the sphere."""
from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from tests.helpers import ctools
from tests.helpers.frontend_sim import Accelerometer
from compassgen import cli
from compassgen.calibrate.accel import static_means
from compassgen.design.calibration.alignment import level_angles
from compassgen.design.calibration.kernel import CalParams
from compassgen.design.calibration.quality import fibonacci_directions
from compassgen.paths import find_data

LIBRARY = ["--library", str(ctools.LIBCOMPASS)]


def write_log(path, rows):
    with open(path, "w") as fh:
        fh.write("time (s),Accel X,Accel Y,Accel Z\n")
        for i, r in enumerate(rows):
            fh.write(f"{i / 100:.2f},{r[0]},{r[1]},{r[2]}\n")
    return path


def static_log(acc: Accelerometer, ups, rng, hold=80, moves=30):
    """Each specific-force direction held for `hold` samples, with a hand motion of
    `moves` samples (|a| swinging by 30 %) between them."""
    rows = []
    for k, u in enumerate(ups):
        rows += list(acc.read(np.tile(u, (hold, 1)), rng))
        if k + 1 < len(ups):
            for t in np.linspace(0, 1, moves):
                v = (1 - t) * u + t * ups[k + 1]
                rows += list(acc.read(v / np.linalg.norm(v) * (1 + 0.3 * np.sin(np.pi * t)), rng))
    return np.array(rows)


def run(args, capsys):
    code = cli.main(["calibrate", "--sensor", "accel", *LIBRARY, *map(str, args)])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def device():
    return Accelerometer.adxl345(np.random.default_rng(21))


@pytest.fixture(scope="module")
def tumble_log(tmp_path_factory, device):
    rng = np.random.default_rng(22)
    ups = fibonacci_directions(26)
    return write_log(tmp_path_factory.mktemp("accel") / "tumble.csv", static_log(device, ups, rng))


def level_log(path, acc, roll, pitch, rng):
    """The body level at rest, the board turned by (roll, pitch)."""
    from compassgen.design.calibration.alignment import alignment_from_angles

    force = alignment_from_angles(roll, pitch).T @ np.array([0.0, 0.0, -1.0])
    return write_log(path, acc.read(np.tile(force, (300, 1)), rng))


def test_static_runs_are_the_holds():
    rng = np.random.default_rng(0)
    acc = Accelerometer.adxl345(rng)
    ups = fibonacci_directions(10)
    means, runs = static_means(static_log(acc, ups, rng).astype(float), 20, None)
    assert len(runs) == 10
    expected = acc.read(ups, np.random.default_rng(1)).astype(float)
    assert np.abs(means - expected).max() < 4.0                   # 80-sample means vs one noisy reading


def test_tumble_log_to_headers_that_the_step_installs(tumble_log, device, tmp_path, capsys):
    level = level_log(tmp_path / "level.csv", device, 0.3, 3.0, np.random.default_rng(3))
    code, out, err = run([tumble_log, "--level", level, "--out-dir", tmp_path, "--name", "dev"], capsys)
    assert code == 0, err
    assert "26 static run(s)" in out and "verdict: good" in out
    doc = tomllib.loads((tmp_path / "dev_accel_calibration.toml").read_text())
    assert doc["calibration"]["method"] == "accel_tumble" and doc["calibration"]["radius"] == 8192
    assert doc["alignment"]["roll_deg"] == pytest.approx(0.3, abs=0.05)
    assert doc["alignment"]["pitch_deg"] == pytest.approx(3.0, abs=0.05)
    assert (tmp_path / "dev_accel_calibration.png").stat().st_size > 10000
    # both headers compile with the library and pass the checks the step applies
    cc = ctools.require_tool("gcc")
    main = tmp_path / "main.c"
    main.write_text(
        '#include <stdio.h>\n#include "lc_cal_dev_accel_params.h"\n#include "lc_cal_dev_alignment_params.h"\n'
        '#include "lc_compass.h"\n'
        "static const lc_cal_params_t accel = LC_CAL_DEV_ACCEL_PARAMS;\n"
        "static const lc_cal_params_t alignment = LC_CAL_DEV_ALIGNMENT_PARAMS;\n"
        "int main(void)\n{\n    static lc_compass_state_t state;\n    lc_compass_init(&state);\n"
        '    printf("%u %u %u %u\\n", (unsigned)lc_frame_check(&accel, LC_FRAME_ACCEL),\n'
        "           (unsigned)lc_frame_check(&alignment, LC_FRAME_ALIGNMENT),\n"
        "           (unsigned)lc_compass_set_accel_cal(&state, &accel), (unsigned)lc_compass_set_alignment(&state, "
        "&alignment));\n    return 0;\n}\n")
    stdout = ctools.build_and_run(cc, main, sorted(ctools.SRC.glob("*.c")), [ctools.INCLUDE, tmp_path], tmp_path / "dev")
    assert stdout.split() == ["0"] * 4


def test_six_position_log_and_level_angles(device, tmp_path, capsys):
    rng = np.random.default_rng(5)
    ups = np.vstack([np.eye(3), -np.eye(3)])
    log = write_log(tmp_path / "six.csv", static_log(device, ups, rng, hold=200))
    code, out, err = run([log, "--method", "six-position", "--level-angles", "0.3,3", "--out-dir", tmp_path,
                          "--format", "json", "--no-plot"], capsys)
    assert code == 0, err
    doc = json.loads((tmp_path / "six_accel_calibration.json").read_text())
    assert doc["calibration"]["method"] == "accel_six_position"
    assert doc["geometry"]["positions"] == {p: 1 for p in ("+x", "-x", "+y", "-y", "+z", "-z")}
    c = doc["alignment"]["c_params"]
    assert c["shift"] == 1 and c["method"] == 7
    assert level_angles(np.array(doc["alignment"]["matrix"]).T @ [0, 0, -1.0]) == pytest.approx((0.3, 3.0))
    K = np.array(doc["calibration"]["matrix"])
    assert np.abs(K - 32.0 * np.linalg.inv(device.W)).max() < 0.02 * 32


def test_refusals(device, tmp_path, capsys):
    rng = np.random.default_rng(6)
    ups = np.vstack([np.eye(3), -np.eye(3)])[[0, 3, 1, 4, 2, 2]]          # +z twice, never -z
    five = write_log(tmp_path / "five.csv", static_log(device, ups, rng))
    code, _, err = run([five, "--method", "six-position", "--out-dir", tmp_path], capsys)
    assert code == 1 and "no reading with -z pointing up" in err
    # a sensor at twice the spec's counts_per_g: every gain 50 % off the nominal
    loud = Accelerometer(device.W * 2.0, device.offset, 256.0, 1.0)
    log = write_log(tmp_path / "loud.csv", static_log(loud, fibonacci_directions(26), rng))
    code, _, err = run([log, "--out-dir", tmp_path / "loud"], capsys)
    assert code == 1 and "would refuse this calibration (ERR_RANGE)" in err and "gain of x is -5" in err
    assert not (tmp_path / "loud").exists()
    tumble = write_log(tmp_path / "t.csv", static_log(device, fibonacci_directions(26), rng))
    code, _, err = run([tumble, "--level-angles", "2,11", "--out-dir", tmp_path / "tilted"], capsys)
    assert code == 1 and "beyond the spec's max_alignment_deg = 10.0" in err
    code, _, err = run([tumble, "--method", "ellipse", "--out-dir", tmp_path], capsys)
    assert code == 1 and "magnetometer method" in err


def test_the_fusion_recording_is_refused(tmp_path, capsys):
    """x-io's recording (accelerometer in g; x 256 as an ADXL345 would count): its static
    parts are mostly level, so the tumble is ill-conditioned and its gains are far off:
    the C would refuse it, and nothing is written."""
    path = find_data("fusion_sensor_data.csv")
    if path is None:
        ctools.missing("data/fusion_sensor_data.csv not found")
    code, out, err = run([path, "--scale", "256", "--out-dir", tmp_path / "fusion"], capsys)
    assert code == 1
    assert "poor coverage" in err and "ill-conditioned" in err and "out of limits" in err
    assert not (tmp_path / "fusion").exists()


def test_magnetometer_command_rejects_accelerometer_methods(tmp_path, capsys, tumble_log):
    code = cli.main(["calibrate", *LIBRARY, str(tumble_log), "--method", "tumble", "--out-dir", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 1 and "add --sensor accel" in err


def test_header_params_round_trip(tumble_log, tmp_path, capsys):
    code, _, err = run([tumble_log, "--out-dir", tmp_path, "--name", "rt", "--no-plot"], capsys)
    assert code == 0, err
    c = tomllib.loads((tmp_path / "rt_accel_calibration.toml").read_text())["c_params"]
    p = CalParams(shift=c["shift"], method=c["method"], offset=tuple(c["offset_q8"]), matrix=tuple(c["matrix"]))
    assert p.checksum == c["checksum"] and p.method == 6
    assert f"0x{p.checksum:08X}u" in (tmp_path / "lc_cal_rt_accel_params.h").read_text()
