"""The generated atan2 against float64 atan2, its bit-exact integer model and its proof.

The full proof over all 2^32 int16 pairs is `compassgen sweep atan2` (a few
minutes on two cores); here a seeded slice of it runs: 2^24 random pairs plus every edge
pair (axes, diagonals and their neighbours, +-32767/-32768 combinations, all vectors with
|y|, |x| <= 64, and (0, 0)), through the same C harness, with CMSIS-DSP's arm_atan2_q15
measured on the same pairs for comparison.
"""
from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.helpers import ctools
from compassgen.verify import atan2 as atan2_sweep
from compassgen.pipeline import variant_library
from compassgen.design import atan2 as at
from compassgen.design.fixedpoint import LSB_DEG

INT16 = st.one_of(st.integers(-32768, 32767), st.sampled_from([-32768, -32767, -1, 0, 1, 32766, 32767]))
INT32 = st.one_of(st.integers(-(2**31), 2**31 - 1), st.sampled_from([-(2**31), -(2**31) + 1, -1, 0, 1, 2**31 - 1]))


def exact_error_lsb(out, y, x):
    """out - atan2(y, x) in LSB (65536 = 2 pi), wrapped to [-32768, 32768): math.atan2, no numpy."""
    exact = math.atan2(y, x) * 32768.0 / math.pi
    e = (out - exact) % 65536.0
    return e - 65536.0 if e >= 32768.0 else e


@pytest.fixture(scope="session")
def atan2_slice():
    ctools.require_tool("gcc")
    return atan2_sweep.run_slice()


# --- the proof and the design ---------------------------------------------------------------

def test_design_meets_the_issue_target(designs):
    d = designs.atan2
    assert d.spec.max_error_deg == 0.006
    assert d.bound_deg <= 0.006
    # One output LSB of rounding is unavoidable; the proven bound is about that.
    assert 0.5 < d.bound_lsb < 1.0


def test_choice_is_the_best_feasible_candidate(designs):
    d = designs.atan2
    feasible = [c for c in d.candidates if c.valid and c.bound_lsb <= d.spec.max_error_deg / LSB_DEG
                and c.table_bytes <= d.spec.max_table_bytes]
    assert {c.method for c in d.candidates} == {"table", "polynomial"}
    chosen = min(feasible, key=lambda c: c.merit)
    assert (d.method, d.bound_lsb) == (chosen.method, chosen.bound_lsb)
    assert d.method == "table" and d.segment_bits == 7   # 128 segments, 258 bytes


def test_bound_equals_an_independent_evaluation_over_every_ratio(designs):
    """Recompute the design's proof from the C's integer model alone: for each of the 65536
    Q16 ratios t, the worst |g(t) - atan(r) 32768/pi| over the real ratios r that round to
    t, evaluated with math.atan at the two ends of the bin (atan is monotone)."""
    d = designs.atan2
    model = _octant_of_q16(d, np.arange(65536)).tolist()
    k = 32768.0 / math.pi
    worst = 0.0
    for q, g in enumerate(model):
        lo, hi = max(q - 0.5, 0.0) / 65536.0, (q + 0.5) / 65536.0
        worst = max(worst, abs(g - k * math.atan(lo)), abs(g - k * math.atan(hi)))
    assert worst == pytest.approx(d.bound_lsb, abs=1e-9)


def _octant_of_q16(d, t):
    """g(t) through octant_model: with den = 2^16 and num = t the rounded ratio is exactly t
    (the C never sees den = 2^16, but g depends on t alone)."""
    t = np.asarray(t, dtype=np.int64)
    den = np.full_like(t, 65536)
    assert np.array_equal(((t << 16) + (den >> 1)) // den, t)
    return at.octant_model(d, t, den)


# --- the seeded slice of the exhaustive sweep -------------------------------------------------

def test_slice_within_proven_bound_and_target(designs, atan2_slice):
    r = atan2_slice
    ours = r["ours"]
    assert ours["pairs"] >= (1 << 24)
    assert ours["over_bound"] == 0
    assert ours["max_abs_deg"] <= designs.atan2.bound_deg <= 0.006
    # The bound is tight: the slice gets within 0.02 LSB of it.
    assert ours["max_abs_lsb"] >= designs.atan2.bound_lsb - 0.02
    assert ours["zero_pair_result"] == 0
    print(f"\natan2 slice ({ours['pairs']} pairs): ours max {ours['max_abs_deg']:.6f} deg "
          f"({ours['max_abs_lsb']:.4f} LSB), CMSIS max {r['cmsis']['max_abs_deg']:.6f} deg")


def test_slice_worst_pair_rechecked_in_python(library, atan2_slice):
    w = atan2_slice["ours"]["worst_pair"]
    out = library.atan2(w["y"], w["x"])
    assert out == w["out"]
    assert abs(exact_error_lsb(out, w["y"], w["x"])) == pytest.approx(atan2_slice["ours"]["max_abs_lsb"], abs=1e-9)


def test_cmsis_measured_on_the_same_pairs(atan2_slice):
    c = atan2_slice["cmsis"]
    assert c["pairs"] == atan2_slice["ours"]["pairs"]
    assert c["bad_status"] == 0
    # CMSIS's Q2.13 output step is 2^-13 rad = 0.007 deg: it cannot reach 0.006 deg.
    assert c["max_abs_deg"] > 0.5 * math.degrees(2.0 ** -13)


def test_cmsis_harness_path_equals_the_python_api():
    """The harness calls the wheel's arm_atan2_q15 through its C symbol: same results as
    cmsisdsp.arm_atan2_q15 (the documented Python API) on sample pairs."""
    cmsisdsp = pytest.importorskip("cmsisdsp")
    import ctypes

    address, version = atan2_sweep.cmsis_atan2()
    assert address is not None and version
    fn = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_int16, ctypes.c_int16, ctypes.POINTER(ctypes.c_int16))(address)
    rng = np.random.default_rng(3)
    pairs = [(-32768, -32768), (0, 5), (5, 0), (-1, -32768)] + [tuple(p) for p in rng.integers(-32768, 32768, (200, 2))]
    for y, x in pairs:
        r = ctypes.c_int16()
        status = fn(int(y), int(x), ctypes.byref(r))
        py_status, py_result = cmsisdsp.arm_atan2_q15(int(y), int(x))
        assert (status, r.value) == (py_status, py_result)


def test_edge_pairs_cover_the_named_cases():
    y, x = atan2_sweep.edge_pairs()
    pairs = set(zip(y.tolist(), x.tolist()))
    for p in [(0, 0), (0, -32768), (-32768, 0), (-32768, -32768), (32767, -32768), (-32768, 32767),
              (32767, 32767), (1, 0), (0, 1), (-1, 0), (0, -1), (12345, 12345), (-12345, 12345), (12345, 12346)]:
        assert p in pairs


# --- bit-exact model and properties (Hypothesis) ---------------------------------------------

@given(st.lists(st.tuples(INT16, INT16), min_size=1, max_size=300))
def test_c_equals_integer_model(designs, library, pairs):
    y, x = np.array(pairs).T
    assert np.array_equal(library.atan2.process(y, x), at.atan2_oracle(designs.atan2, y, x))


def test_c_equals_integer_model_on_edge_pairs(designs, library):
    y, x = atan2_sweep.edge_pairs()
    assert np.array_equal(library.atan2.process(y, x), at.atan2_oracle(designs.atan2, y, x))


def test_c_equals_integer_model_at_every_ratio(designs, library):
    """Every Q16 ratio t (0..65535) of the octant through the C, bit for bit against the
    model: random pairs leave some table segments' ends and interpolation fractions
    unvisited, so a table entry one off can hide from them. lc_atan2_32 with magnitudes
    below 2^16 (not reduced) reaches every t with denominators 65535 and 65534, in the
    flat and the steep octant and all four quadrants; lc_atan2 (its process form) every
    pair with one component at +-32767 or -32768."""
    d = designs.atan2
    num = np.concatenate([np.arange(65535), np.arange(65534)])
    den = np.concatenate([np.full(65535, 65535), np.full(65534, 65534)])
    ratios = ((num << 16) + (den >> 1)) // den          # the design's rounding of num / den
    assert set(ratios.tolist()) == set(range(65536))
    signs = np.where(np.arange(num.size) % 4 < 2, 1, -1), np.where(np.arange(num.size) % 2 == 0, 1, -1)
    for y, x in ((num * signs[0], den * signs[1]), (den * signs[0], num * signs[1])):
        got = [library.atan2.atan2_32(int(a), int(b)) for a, b in zip(y, x)]
        assert np.array_equal(got, at.atan2_32_oracle(d, y, x))
    every = np.arange(-32768, 32768)
    for edge in (32767, -32767, -32768):
        side = np.full_like(every, edge)
        for y, x in ((every, side), (side, every)):
            assert np.array_equal(library.atan2.process(y, x), at.atan2_oracle(d, y, x))


@given(INT16, INT16)
def test_error_within_bound(designs, library, y, x):
    out = library.atan2(y, x)
    if (y, x) == (0, 0):
        assert out == 0
    else:
        assert abs(exact_error_lsb(out, y, x)) <= designs.atan2.bound_lsb


@given(INT16, INT16)
def test_reflections_are_exact(library, y, x):
    """Octant and quadrant reflections are exact integer identities (magnitudes only)."""
    if (y, x) == (0, 0):
        return
    a = library.atan2(y, x)
    if y != -32768:
        assert library.atan2(-y, x) == (65536 - a) % 65536
    if x != -32768:
        assert library.atan2(y, -x) == (32768 - a) % 65536
    assert library.atan2(x, y) == (16384 - a) % 65536


@pytest.mark.parametrize("y, x, expected", [
    (0, 1, 0), (1, 0, 16384), (0, -1, 32768), (-1, 0, 49152), (0, 0, 0),
    (1, 1, 8192), (1, -1, 24576), (-1, -1, 40960), (-1, 1, 57344),
    (-32768, -32768, 40960), (32767, 32767, 8192), (-32768, 0, 49152), (0, -32768, 32768),
    (-32768, 32767, None), (32767, -32768, None), (-1, 32767, None), (1, -32768, None),
])
def test_named_angles(designs, library, y, x, expected):
    out = library.atan2(y, x)
    if expected is not None:
        assert out == expected
    else:
        assert abs(exact_error_lsb(out, y, x)) <= designs.atan2.bound_lsb


@given(INT32, INT32)
def test_atan2_32_model_and_bound(designs, library, y, x):
    out = library.atan2.atan2_32(y, x)
    assert out == int(at.atan2_32_oracle(designs.atan2, [y], [x])[0])
    if (y, x) == (0, 0):
        assert out == 0
    else:
        assert abs(exact_error_lsb(out, y, x)) <= designs.atan2.bound32_lsb


@given(INT16, INT16)
def test_atan2_32_equals_atan2_on_int16(library, y, x):
    assert library.atan2.atan2_32(y, x) == library.atan2(y, x)


def test_binding_rejects_bad_arrays(library):
    with pytest.raises(ValueError):
        library.atan2.process([1, 2], [1])
    with pytest.raises(ValueError):
        library.atan2.process([40000], [1])
    with pytest.raises(ValueError):
        library.atan2(0, -32769)


# --- manifest and header ----------------------------------------------------------------------

def test_manifest_matches_design(designs, library):
    e = library.manifest["kernels"]["atan2"]
    d = designs.atan2
    assert e["error_bound_lsb"] == pytest.approx(d.bound_lsb, rel=1e-8)
    assert e["error_bound_deg"] == pytest.approx(d.bound_deg, rel=1e-8)
    assert e["fixed_point"]["table"] == list(d.table)
    assert len(e["design"]["candidates"]) == len(d.candidates)
    header = (ctools.INCLUDE / e["c"]["header"]).read_text()
    assert f"{e['error_bound_lsb']:.9g} LSB" in header and "(0, 0)" in header


def test_table_entries_against_math_atan(designs):
    """Every table entry is the nearest integer to atan(i/2^b) 32768/pi 2^s (math.atan)."""
    d = designs.atan2
    n = 1 << d.segment_bits
    for i, v in enumerate(d.table):
        exact = math.atan(i / n) * 32768.0 / math.pi * (1 << d.table_scale_bits)
        assert abs(v - exact) <= 0.5


# --- the polynomial variant of the emitter -----------------------------------------------------

@pytest.fixture(scope="module")
def poly_variant():
    designs, lib, path = variant_library("atan2_poly", heading={}, atan2={"method": "polynomial"})
    return designs, lib, path


def test_polynomial_variant_is_exact_model_and_within_bound(poly_variant):
    designs, lib, path = poly_variant
    d = designs.atan2
    assert d.method == "polynomial" and d.bound_deg <= 0.006
    y, x = atan2_sweep.slice_pairs(1 << 18, seed=11)
    assert np.array_equal(lib.atan2.process(y, x), at.atan2_oracle(d, y, x))
    r = atan2_sweep.run_slice(1 << 20, seed=12, library_dir=path, use_cmsis=False)
    assert r["ours"]["over_bound"] == 0 and r["ours"]["max_abs_deg"] <= d.bound_deg


def test_polynomial_variant_c_quality(poly_variant):
    """The polynomial path of the emitter passes the same compiler and MISRA gates."""
    _, _, path = poly_variant
    src = path / "src" / "lc_atan2.c"
    for compiler in ctools.COMPILERS:
        cc = ctools.find_tool(compiler.candidates)
        if cc is None:
            ctools.missing(f"required tool not found: {compiler.tool}")
        if compiler.tool == "arm-none-eabi-gcc":
            ctools.require_arm_newlib(cc)
        argv = [cc, *compiler.flags, *ctools.WARN_FLAGS, f"-I{path / 'include'}", "-c", str(src), "-o", "/dev/null"]
        proc = subprocess.run(argv, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
    cppcheck = ctools.require_tool("cppcheck")
    addon = ctools.write_misra_addon(path.parent / "misra")
    stub = ctools.write_header_stub(path.parent / "stub", sorted((path / "include").glob("*.h")))
    run = ctools.run_cppcheck(cppcheck, addon, path / "include", [path / "src", stub], cwd=path)
    assert not run.findings and not run.other, run.report()


def test_sweep_command_runs(tmp_path):
    """The command line of the exhaustive sweep, on a small slice (the full run is the same
    code over all 2^32 pairs)."""
    import sys

    proc = subprocess.run([sys.executable, "-m", "compassgen.cli", "sweep", "atan2", "--slice", "4096", "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=ctools.REPO, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "ours : max |err|" in proc.stdout and "CMSIS: max |err|" in proc.stdout
