"""What the spec's [target] changes in the generated library: the fixed-point header's
square root, the build files' C dialect and whether the on-device fits exist, with the
committed (Cortex-M3) library and the small-target library (AVR, no fits) as examples."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest

from compassgen.codegen.build_files import emit_build_files
from compassgen.codegen.calibration_c import emit_calibration
from compassgen.codegen.common_c import emit_fixed_header
from compassgen.design.fixedpoint import LSB_DEG
from compassgen.design.heading import angle_difference_deg, heading_float64, heading_oracle
from compassgen.pipeline import load_library

from tests.helpers.ctools import LIBCOMPASS

SQRT = re.compile(r"static inline uint32_t lc_sqrt_round32\(uint32_t v\)\n\{\n(.*?)\n\}\n", re.S)


def sqrt_body(header: str) -> str:
    return SQRT.search(header).group(1)


def test_square_root_per_method():
    newton = sqrt_body(emit_fixed_header("lc", "t", "0", "0" * 64, sqrt="newton"))
    bitwise = sqrt_body(emit_fixed_header("lc", "t", "0", "0" * 64, sqrt="bitwise"))
    assert "v / x" in newton
    assert "/" not in re.sub(r"/\*.*?\*/", "", bitwise, flags=re.S) and "i < 16u" in bitwise
    with pytest.raises(ValueError, match="square root"):
        emit_fixed_header("lc", "t", "0", "0" * 64, sqrt="cordic")


def test_committed_library_is_the_cortex_m3s():
    manifest = json.loads((LIBCOMPASS / "manifest.json").read_text())
    assert manifest["target"]["core"] == "cortex-m3"
    assert manifest["target"]["choices"]["sqrt"]["method"] == "newton"
    assert "v / x" in sqrt_body((LIBCOMPASS / "include" / "lc_fixed.h").read_text())
    assert "LC_CFLAGS := -std=c99" in (LIBCOMPASS / "sources.mk").read_text()
    assert "C_EXTENSIONS OFF" in (LIBCOMPASS / "CMakeLists.txt").read_text()


@pytest.mark.parametrize("standard,flag,extensions", [("c99", "-std=c99", "OFF"), ("gnu99", "-std=gnu99", "ON")])
def test_build_files_take_the_targets_dialect(standard, flag, extensions):
    files = emit_build_files("lc", ["src/lc_fir.c"], "t", standard)
    assert f"LC_CFLAGS := {flag}\n" in files["sources.mk"]
    assert "C_STANDARD 99\n" in files["CMakeLists.txt"] and f"C_EXTENSIONS {extensions}\n" in files["CMakeLists.txt"]


# (the method codes MINMAX/ELLIPSE and ERR_RANGE stay: lc_frame_check uses them to tell a
# magnetometer struct from an accelerometer one, fit or no fit)
FIT_NAMES = ("_minmax_", "_ellipse_", "CAL_ERR_TOO_FEW", "CAL_ERR_COVERAGE", "CAL_ERR_DEGENERATE", "CAL_MAX_RADIUS")


def test_without_the_fits_nothing_of_them_is_declared(designs):
    full = emit_calibration(designs.calibration, "lc", "t")
    bare = emit_calibration(designs.calibration, "lc", "t", on_device_fit=False)
    assert "src/lc_cal_fit.c" in full.files and "src/lc_cal_fit.c" not in bare.files
    header, full_header = bare.files["include/lc_cal.h"], full.files["include/lc_cal.h"]
    code = header.split("*/", 1)[1]          # the doc comment still explains what is left out
    assert not [n for n in FIT_NAMES if n in code]
    assert all(n in full_header.split("*/", 1)[1] for n in FIT_NAMES)
    assert "target.on_device_fit = false" in header.split("*/", 1)[0]
    cdef = " ".join(bare.manifest["c"]["cdef"])
    assert "minmax" not in cdef and "ellipse" not in cdef and "lc_cal_correct" in cdef
    assert bare.manifest["on_device"]["generated"] is False
    # the correction part is the same in both headers
    for line in header.split("*/", 1)[1].splitlines():
        assert line in full_header, line


def test_small_library_computes_what_the_committed_one_does(small_library, designs, library, tmp_path):
    """The small library (bit-by-bit root, no fits) compiled on the host through the
    bindings (whose cdef then has no fit function to link): its heading is bit-exact with
    its oracle on random and edge vectors and, as the AVR has no 32 x 32 -> 64 multiply,
    takes the int32 path (design/heading.py): pitch, roll and status equal the committed
    library's, the heading differs from it by at most the two paths' bounds; its filters
    equal the committed ones."""
    small_designs, path = small_library
    assert small_designs.heading.path == "int32" and designs.heading.path == "int64"
    small = load_library(path, build_dir=tmp_path / "cffi")
    rng = np.random.default_rng(15)
    mag = rng.integers(-32768, 32768, (4000, 3))
    acc = rng.integers(-32768, 32768, (4000, 3))
    acc[:8] = [[0, 0, -16384], [1, 0, 0], [0, -32768, 0], [-32768, -32768, -32768], [1, 1, 1], [0, 0, 1],
               [32767, -32768, 32767], [3, -4, 12]]
    got = small["heading"].process(mag, acc)
    want = library["heading"].process(mag, acc)
    oracle = heading_oracle(small_designs.heading, mag, acc)
    for field in ("magnetic", "true_heading", "pitch", "roll", "status"):
        assert np.array_equal(np.asarray(got[field], dtype=np.int64), np.asarray(oracle[field], dtype=np.int64)), field
    for field in ("pitch", "roll"):
        assert np.array_equal(got[field], want[field]), field
    f = heading_float64(designs.heading, mag, acc)
    finite = np.isfinite(small_designs.heading.bound_deg_at_pitch(f["pitch"]))
    assert np.array_equal(got["status"][finite], want["status"][finite])
    ok = (got["status"] == 0) & (want["status"] == 0)
    diff = np.abs(angle_difference_deg(got["magnetic"] * LSB_DEG, want["magnetic"] * LSB_DEG))
    limit = small_designs.heading.bound_deg_at_pitch(f["pitch"]) + designs.heading.heading_bound_deg
    assert np.sum(ok) > 3000 and np.all(diff[ok] <= limit[ok])
    x = rng.integers(-32768, 32768, 512).astype(np.int16)
    for name in ("fir", "iir", "median_average"):
        small[name].reset()
        library[name].reset()
        assert np.array_equal(small[name].process(x), library[name].process(x)), name
