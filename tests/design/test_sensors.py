"""docs/sensors.md against design/sensors.py, its C snippets compiled and run on register
bytes, and `compassgen init --mag/--accel`.

The expected triples are decoded here from the documented register layout with Python's
int.from_bytes, not by the code under test; the byte patterns include both ends of the
int16 range and each part's overflow marker."""
from __future__ import annotations

import json
import re
import subprocess

import numpy as np
import pytest

from tests.helpers import ctools
from compassgen.cli import main
from compassgen.design.sensors import SENSORS
from compassgen.design.spec import load_spec
from compassgen.paths import CHECKOUT

DOC = CHECKOUT / "docs" / "sensors.md"
FUNCTIONS = {"hmc5883l": "hmc5883l_triple", "qmc5883l": "qmc5883l_triple", "lis3mdl": "lis3mdl_triple",
             "mmc5983ma": "mmc5983ma_triple", "hmc102x_ad7795": "ad7795_triple", "adxl345": "adxl345_triple",
             "mpu6050": "mpu6050_triple"}
BUFFER = {"qmc5883l": 7}
ROWS = {"hmc5883l": "HMC5883L", "qmc5883l": "QMC5883L", "lis3mdl": "LIS3MDL", "mmc5983ma": "MMC5983MA",
        "hmc102x_ad7795": "HMC1021 + HMC1022", "adxl345": "ADXL345", "mpu6050": "MPU-6050"}


def s16(b: bytes, order: str) -> int:
    return int.from_bytes(b, order, signed=True)


def decode(name: str, buf: bytes):
    """The documented layout, in Python: the triple (x, y, z) or None for a dropped sample."""
    if name == "hmc5883l":
        x, z, y = (s16(buf[i:i + 2], "big") for i in (0, 2, 4))
        return None if -4096 in (x, y, z) else (x, y, z)
    if name == "qmc5883l":
        return None if buf[6] & 0x02 else tuple(s16(buf[i:i + 2], "little") for i in (0, 2, 4))
    if name in ("lis3mdl", "adxl345"):
        return tuple(s16(buf[i:i + 2], "little") for i in (0, 2, 4))
    if name == "mpu6050":
        return tuple(s16(buf[i:i + 2], "big") for i in (0, 2, 4))
    codes = [int.from_bytes(buf[i:i + 2], "big") for i in (0, 2, 4)]
    if name == "hmc102x_ad7795" and any(c in (0, 0xFFFF) for c in codes):
        return None
    return tuple(c - 32768 for c in codes)


def snippets() -> dict[str, str]:
    text = DOC.read_text()
    found = dict(re.findall(r"<!-- sensor snippet: (\w+) -->\n```c\n(.*?)```", text, re.S))
    assert set(found) == set(SENSORS), sorted(found)
    return found


def test_every_part_has_its_row_with_the_module_s_numbers():
    text = DOC.read_text()
    assert set(ROWS) == set(SENSORS)
    for s in SENSORS.values():
        rows = [line for line in text.splitlines() if line.startswith(f"| {ROWS[s.name]}")]
        assert len(rows) == 1, s.name
        row = rows[0]
        assert f"`{json.dumps(list(s.axes))}`" in row, s.name
        for counts in s.ranges.values():
            assert str(int(round(counts))) in row, (s.name, counts)
        assert re.search(rf"\*\*[^*]*{int(round(s.counts_per_unit))}\*\*", row), s.name


@pytest.fixture(scope="module")
def runner(tmp_path_factory):
    """Each snippet compiled with the library's warning set and a main that decodes the
    byte rows of stdin."""
    cc = ctools.require_tool("gcc")
    folder = tmp_path_factory.mktemp("sensors")
    binaries = {}
    for name, code in snippets().items():
        size = BUFFER.get(name, 6)
        main_c = (f"{code}\n#include <stdio.h>\nint main(void);\nint main(void)\n{{\n"
                  f"    unsigned v[{size}];\n    while (1) {{\n        uint8_t buf[{size}];\n        int16_t out[3];\n"
                  f"        int k;\n        for (k = 0; k < {size}; k++) {{\n"
                  f"            if (scanf(\"%u\", &v[k]) != 1) {{\n                return 0;\n            }}\n"
                  f"            buf[k] = (uint8_t)v[k];\n        }}\n"
                  f"        if ({FUNCTIONS[name]}(buf, out) != 0) {{\n"
                  f"            printf(\"%d %d %d\\n\", out[0], out[1], out[2]);\n        }} else {{\n"
                  f"            printf(\"drop\\n\");\n        }}\n    }}\n}}\n")
        source = folder / f"{name}.c"
        source.write_text(main_c)
        binary = folder / name
        proc = subprocess.run([cc, *ctools.WARN_FLAGS, "-Wno-missing-prototypes", "-O2", str(source), "-o", str(binary)],
                              capture_output=True, text=True)
        assert proc.returncode == 0, f"{name}:\n{proc.stderr}"
        binaries[name] = binary
    return binaries


@pytest.mark.parametrize("name", sorted(SENSORS))
def test_snippet_decodes_register_bytes(runner, name):
    size = BUFFER.get(name, 6)
    rng = np.random.default_rng(len(name))
    rows = [bytes(rng.integers(0, 256, size, dtype=np.uint8)) for _ in range(300)]
    ends = [b"\x7f\xff", b"\x80\x00", b"\xff\xff", b"\x00\x00", b"\x00\x01", b"\xf0\x00", b"\x07\xff", b"\xf8\x00"]
    for a in ends:
        for b in ends[:4]:
            rows.append((a + b + a + b * 2)[:size].ljust(size, b"\x00"))
    if name == "qmc5883l":
        rows += [b"\x01\x02\x03\x04\x05\x06\x02", b"\x01\x02\x03\x04\x05\x06\x01"]
    if name == "hmc5883l":
        rows += [b"\xf0\x00\x00\x10\x00\x20", b"\x00\x10\x00\x20\xf0\x00", b"\x07\xff\xf8\x00\x00\x00"]
    stdin = "\n".join(" ".join(str(v) for v in row) for row in rows) + "\n"
    proc = subprocess.run([str(runner[name])], input=stdin, capture_output=True, text=True, check=True)
    got = proc.stdout.splitlines()
    want = [("drop" if d is None else " ".join(str(v) for v in d)) for d in (decode(name, r) for r in rows)]
    assert got == want
    assert "drop" in want or name not in ("hmc5883l", "qmc5883l", "hmc102x_ad7795")


def test_init_writes_the_parts_lines(tmp_path, capsys):
    path = tmp_path / "compass.toml"
    assert main(["init", "--spec", str(path), "--mag", "qmc5883l", "--accel", "mpu6050"]) == 0
    spec = load_spec(path)
    assert spec.heading.mag_axes == SENSORS["qmc5883l"].axes
    assert spec.heading.accel_axes == SENSORS["mpu6050"].axes
    assert spec.disturbance.gravity_counts == 8192
    text = path.read_text()
    assert "QST QMC5883L" in text and "docs/sensors.md" in text
    other = tmp_path / "other.toml"
    assert main(["init", "--spec", str(other), "--mag", "hmc5883l", "--accel", "adxl345"]) == 0
    spec = load_spec(other)
    assert (spec.heading.mag_axes, spec.heading.accel_axes) == (("+x", "-y", "-z"), ("+x", "-y", "-z"))
    assert spec.disturbance.gravity_counts == 256


def test_init_rejects_an_unknown_part(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["init", "--spec", str(tmp_path / "x.toml"), "--mag", "adxl345"])
    assert info.value.code == 2
    assert "invalid choice" in capsys.readouterr().err
