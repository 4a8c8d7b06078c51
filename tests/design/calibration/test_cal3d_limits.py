"""The batch 3-D calibration (libcompass/src/lc_cal3d.c) at its limits, bit for bit against
its model (design/calibration/kernel3d.py): status, every report field, the parameters and
the state, with a canary after every struct the C writes.

The recordings of test_calibration3d_c.py exercise the usual path. These set the state
directly where a recording rarely goes (the sample counters at their end, a sample count
one either side of each model's minimum, direction extremes that leave one bin fewer or
more than each model needs, each bin's extent at its 0.8 threshold), and drive the steps
after the least-squares solve onto their limits: the library under test's lc_cal3d.c is
compiled with the solve replaced by coefficients the test sets (cal3d_fit_harness.c; the
model's solve is replaced by the same coefficients), so that every range guard (the
deviations, D E F, G, det Q, the centre, k, the offsets), the field's and the fit error's
saturation and the sphere's judgement of a refused ellipsoid are met exactly and one
beyond (the mutation run's survivors, docs/mutation.md)."""
from __future__ import annotations

import importlib.util
import itertools
import json
from fractions import Fraction
from pathlib import Path
from unittest import mock

import cffi
import numpy as np
import pytest

from compassgen.design import fixedpoint as fx
from compassgen.design.calibration import kernel3d as k3
from compassgen.design.calibration.intmath import box_centre, muldiv, scale_pow2, solve, wrap128
from compassgen.design.calibration.kernel import COUNTER_MAX, MAX_RADIUS, STATUS, CalParams
from compassgen.paths import find_data
from compassgen.verify.c_struct import StateBuffer

pytestmark = pytest.mark.kernel("calibration3d")

HARNESS = Path(__file__).with_name("cal3d_fit_harness.c")
RADIUS = 8192
MODELS = (k3.SPHERE, k3.ELLIPSOID7, k3.ELLIPSOID10)
SIZE = {m: k3.DEVIATIONS_OF[m] + 5 for m in MODELS}       # basis functions of each model (the target last)
MASK64 = 2**64 - 1
ONE_Q24 = 1 << 24


# --- states and reports -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def hamagure_state() -> k3.State3d:
    """Sums of every tenth sample of the full-sphere recording (300 samples)."""
    raw = np.genfromtxt(find_data("hamagure_full_sphere.csv"), delimiter=",", skip_header=1)
    return k3.accumulate3d(np.round(raw / 0.00014).astype(int)[::10])


def copy_state(st: k3.State3d) -> k3.State3d:
    return k3.State3d(moments=list(st.moments), lo=list(st.lo), hi=list(st.hi), count=st.count,
                      rejected=st.rejected)


def write_state(c, st: k3.State3d):
    for i, m in enumerate(st.moments):
        c.moment[i].lo, c.moment[i].hi = m & MASK64, (m >> 64) & MASK64
    c.min, c.max = list(st.lo), list(st.hi)
    c.count, c.rejected = st.count, st.rejected


def read_state(c) -> k3.State3d:
    return k3.State3d(moments=[wrap128(int(w.lo) + (int(w.hi) << 64)) for w in c.moment], lo=list(c.min),
                      hi=list(c.max), count=c.count, rejected=c.rejected)


def report_of(r) -> k3.Report3d:
    return k3.Report3d(model=r.model, samples=r.samples, covered=r.covered, directions=r.directions,
                       fit_error=r.fit_error, field=r.field)


def params_of(c) -> CalParams:
    return CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix),
                     version=c.version, reserved=c.reserved)


class Batch:
    """lc_cal3d_* of a cffi module: the state, params and report each in a buffer with a
    canary after it (params and report start as 0xA5 bytes)."""

    def __init__(self, module):
        self.ffi, self.lib = module.ffi, module.lib
        self.state = StateBuffer(self.ffi, "lc_cal3d_t")
        self.params = StateBuffer(self.ffi, "lc_cal_params_t")
        self.report = StateBuffer(self.ffi, "lc_cal3d_report_t")

    def intact(self) -> bool:
        return all(b.canary_intact() for b in (self.state, self.params, self.report))

    def finish(self, st: k3.State3d, model: int, radius: int) -> tuple:
        """(status, params or None (untouched), report) of lc_cal3d_finish on st."""
        write_state(self.state.pointer, st)
        size = self.params.size
        self.ffi.memmove(self.params.raw, bytes([StateBuffer.PATTERN]) * size, size)
        status = self.lib.lc_cal3d_finish(self.state.pointer, model, radius, self.params.pointer,
                                          self.report.pointer)
        assert self.intact()
        assert read_state(self.state.pointer) == st                    # finish reads the state only
        untouched = bytes(self.ffi.buffer(self.params.raw, size)) == bytes([StateBuffer.PATTERN]) * size
        return status, None if untouched else params_of(self.params.pointer), report_of(self.report.pointer)


def assert_finish_equals_model(batch: Batch, st: k3.State3d, model: int, radius: int = RADIUS) -> tuple:
    """C == model: status, params (untouched on refusal; sealed on OK) and every report field."""
    status, params, report = batch.finish(st, model, radius)
    want_status, want, rep = k3.finish_model(st, model, radius)
    assert (status, report) == (STATUS[want_status], rep), (model, radius)
    assert params == want
    if want is not None:
        assert batch.params.pointer.checksum == want.checksum
    return want_status, rep


@pytest.fixture
def batch(library):
    return Batch(library)


# --- the fit with the solve replaced ------------------------------------------------------------

def build_harness(library_dir: Path, out: Path):
    """cal3d_fit_harness.c (library_dir's lc_cal3d.c, solve replaced) with lc_cal_num.c and
    lc_cal.c of the same library, as a cffi module built in out."""
    library_dir = library_dir.resolve()
    manifest = json.loads((library_dir / "manifest.json").read_text())
    cdef = [line for k in ("calibration", "calibration3d") for line in manifest["kernels"][k]["c"]["cdef"]
            if line.startswith("typedef") or "lc_cal3d_finish(" in line]
    cdef = [line for line in cdef if "lc_cal_params_t" in line or "lc_cal_wide_t;" in line or "lc_cal3d_" in line]
    ffi_declaration = ("void harness_set(uint32_t size, uint8_t status, const int64_t coef[9], int64_t pivot, "
                       "int32_t expo);\n")
    ffi = cffi.FFI()
    ffi.cdef("\n".join(cdef) + "\n" + ffi_declaration)
    name = "_cal3d_fit_harness_" + out.name.replace("-", "_")
    source = out / HARNESS.name
    source.write_text(HARNESS.read_text())
    ffi.set_source(name, '#include "lc_cal3d.h"\n' + ffi_declaration,
                   sources=[str(source)] + [str(library_dir / "src" / f) for f in ("lc_cal_num.c", "lc_cal.c")],
                   include_dirs=[str(library_dir / "include"), str(library_dir / "src")],
                   extra_compile_args=["-std=c99", "-O2"])
    so = ffi.compile(tmpdir=str(out), verbose=False)
    spec = importlib.util.spec_from_file_location(name, so)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def harness(library_dir, tmp_path_factory):
    return build_harness(library_dir, tmp_path_factory.mktemp("harness"))


class Solved:
    """What the replaced solve returns for each basis size: (status, coefficients, last
    pivot, last exponent), set in the C and in the model alike."""

    def __init__(self, module):
        self.module = module
        self.batch = Batch(module)
        self.table = {}

    def set(self, model: int, coef, pivot: int, expo: int, status: str = "OK") -> "Solved":
        coef = [int(c) for c in coef]
        assert len(coef) == SIZE[model] - 1
        self.table[SIZE[model]] = (status, coef, pivot, expo)
        words = self.module.ffi.new("int64_t[9]", coef + [0] * (9 - len(coef)))
        self.module.lib.harness_set(SIZE[model], STATUS[status], words, pivot, expo)
        return self

    def model_solve(self, moments, centre, nvar, basis, formats, trace=None):
        status, coef, pivot, expo = self.table[len(basis)]
        return status, (coef if status == "OK" else None), [[pivot]], [expo]

    def finish(self, st: k3.State3d, model: int, radius: int = RADIUS) -> tuple:
        """C == model on the set coefficients: (status name, report)."""
        with mock.patch.object(k3, "solve", self.model_solve):
            return assert_finish_equals_model(self.batch, st, model, radius)

    def trace(self, st: k3.State3d, model: int, radius: int = RADIUS) -> dict:
        tr = {}
        with mock.patch.object(k3, "solve", self.model_solve):
            k3.finish_model(st, model, radius, tr)
        return tr


@pytest.fixture(scope="module")
def genuine(hamagure_state):
    """{model: (coefficients, pivot, exponent)} of the recording's real solve."""
    box = [box_centre(hamagure_state.lo[j], hamagure_state.hi[j]) for j in range(3)]
    out = {}
    for model in MODELS:
        status, coef, L, e = solve(hamagure_state.moments, box, 3, k3.basis(model), k3.formats(model))
        assert status == "OK"
        out[model] = (coef, L[-1][-1], e[-1])
    return out


@pytest.fixture
def solved(harness, genuine):
    s = Solved(harness)
    for model in MODELS:
        s.set(model, *genuine[model])
    return s


def test_the_harness_gives_the_real_fit(solved, batch, hamagure_state):
    """With the real solve's coefficients the harness's finish is the library's."""
    for model in MODELS:
        status, rep = solved.finish(hamagure_state, model)
        assert status == "OK" and rep.directions == k3.DIRECTIONS
        assert assert_finish_equals_model(batch, hamagure_state, model) == (status, rep)


# --- init, add, popcount --------------------------------------------------------------------

def test_init_gives_the_zero_state_whatever_the_memory_held(library):
    ffi, lib = library.ffi, library.lib
    for fill in (0x00, 0xA5, 0xFF):
        buf = StateBuffer(ffi, "lc_cal3d_t")
        ffi.memmove(buf.raw, bytes([fill]) * buf.size, buf.size)
        lib.lc_cal3d_init(buf.pointer)
        assert read_state(buf.pointer) == k3.State3d()
        assert bytes(ffi.buffer(buf.raw, buf.size)) == bytes(buf.size)        # padding too: all zero
        assert buf.canary_intact()


def add_equals_model(batch: Batch, st: k3.State3d, raw) -> None:
    write_state(batch.state.pointer, st)
    status = batch.lib.lc_cal3d_add(batch.state.pointer, batch.ffi.new("int16_t[3]", [int(v) for v in raw]))
    assert status == STATUS[k3.add_model(st, raw)], raw
    assert read_state(batch.state.pointer) == st, raw
    assert batch.state.canary_intact()


@pytest.mark.parametrize("count", [COUNTER_MAX - 2, COUNTER_MAX - 1, COUNTER_MAX])
@pytest.mark.parametrize("rejected", [0, COUNTER_MAX - 1, COUNTER_MAX])
def test_the_counters_at_their_end(batch, hamagure_state, count, rejected):
    """count below, one below and at 2^32 - 1 (where a sample is refused and counted in
    rejected, which saturates): two adds, the whole state against the model."""
    st = copy_state(hamagure_state)
    st.count, st.rejected = count, rejected
    for raw in ((32767, -32768, 5), (-1, 0, 1)):
        add_equals_model(batch, st, raw)


def test_extremes_from_the_first_sample_whatever_the_state_held(batch):
    """count 0 takes the first sample's projections as min and max, whatever min/max held;
    later samples equal to, one beyond and one inside the extremes (every axis, both
    ends); the moments wrapping at 2^128."""
    rng = np.random.default_rng(3)
    for fill in (-2**31, 0, 2**31 - 1):
        st = k3.State3d(lo=[fill] * 13, hi=[fill] * 13)
        st.moments = [wrap128(2**127 - 1 - i) for i in range(35)]
        add_equals_model(batch, st, (100, -200, 300))
        for step in range(40):
            base = np.array((100, -200, 300)) + rng.integers(-2, 3, size=3)
            add_equals_model(batch, st, base)
        for raw in ((32767, 32767, 32767), (-32768, -32768, -32768), (32767, -32768, 32767),
                    (-32768, 32767, -32768), (0, 0, 0)):
            add_equals_model(batch, st, raw)


def test_popcount_of_every_bit_and_pattern(library):
    lib = library.lib
    rng = np.random.default_rng(1)
    values = [0, 0xFFFFFFFF, 0x55555555, 0xAAAAAAAA, 0x33333333, 0xCCCCCCCC, 0x0F0F0F0F, 0xF0F0F0F0,
              0x00FF00FF, 0xFF00FF00, 0x0000FFFF, 0xFFFF0000, (1 << 26) - 1]
    values += [1 << b for b in range(32)] + [(1 << b) - 1 for b in range(33)]
    values += [int(v) for v in rng.integers(0, 2**32, size=2000, dtype=np.uint64)]
    for v in values:
        assert lib.lc_cal3d_popcount(v) == bin(v).count("1"), hex(v)


# --- arguments, sample counts, directions ----------------------------------------------------------

def test_refused_arguments_write_the_report_and_not_the_params(batch, hamagure_state):
    """Every model number 0..12 and 255 with radius 0, 1, 16384, 16385, 65535: ERR_PARAMS
    (params untouched, the report from 0xA5 bytes: the model asked, the samples, nothing
    else) or the model's fit."""
    for model, radius in itertools.product(list(range(13)) + [255], (0, 1, MAX_RADIUS, MAX_RADIUS + 1, 65535)):
        size = batch.report.size
        batch.ffi.memmove(batch.report.raw, bytes([StateBuffer.PATTERN]) * size, size)
        status, _ = assert_finish_equals_model(batch, hamagure_state, model, radius)
        assert (status == "ERR_PARAMS") == (model not in MODELS or not 1 <= radius <= MAX_RADIUS)


@pytest.mark.parametrize("model", MODELS)
def test_sample_counts_around_each_models_minimum(batch, hamagure_state, model):
    """The recording's sums with count one short of, at and one beyond each model's
    minimum (and every other model asked of them)."""
    need = k3.MIN_SAMPLES[model]
    for count in (0, need - 1, need, need + 1):
        st = copy_state(hamagure_state)
        st.count = count
        for asked in MODELS:
            status, _ = assert_finish_equals_model(batch, st, asked)
            assert (status == "ERR_TOO_FEW") == (count < k3.MIN_SAMPLES[asked])


def bin_extent_threshold(tr: dict, st: k3.State3d, j: int, plus: bool) -> int:
    """The smallest max (plus) or the largest min of axis j whose bin is reached, from the
    fit's trace (the model's coverage rule)."""
    box = [box_centre(st.lo[i], st.hi[i]) for i in range(3)]
    lo, hi = -2**31, 2**31 - 1
    probe = copy_state(st)

    def reached(v):
        (probe.hi if plus else probe.lo)[j] = v
        covered = k3.coverage_model(probe, box, tr["centre_q16"], tr["Z"], k3.isqrt(tr["k_q16"] << 16),
                                    k3.Flagged())
        return bool((covered >> (2 * j + (0 if plus else 1))) & 1)

    if plus:                                                  # reached for v >= threshold
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (lo, mid) if reached(mid) else (mid, hi)
        return hi
    while hi - lo > 1:                                        # reached for v <= threshold
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if reached(mid) else (lo, mid)
    return lo


@pytest.fixture(scope="module")
def thresholds(hamagure_state):
    """{model: [(axis, plus, threshold)]} for the diagonal axes (3..12: they do not move the box)."""
    out = {}
    for model in MODELS:
        tr = {}
        assert k3.finish_model(hamagure_state, model, RADIUS, tr)[0] == "OK"
        out[model] = [(j, plus, bin_extent_threshold(tr, hamagure_state, j, plus))
                      for j in range(3, 13) for plus in (True, False)]
    return out


@pytest.mark.parametrize("model", MODELS)
def test_each_bin_at_its_threshold(batch, hamagure_state, thresholds, model):
    """Each diagonal bin's extreme exactly at its 0.8 extent threshold and one short of it
    (the other bins reached)."""
    for j, plus, t in thresholds[model]:
        for v in (t, t - 1 if plus else t + 1):
            st = copy_state(hamagure_state)
            (st.hi if plus else st.lo)[j] = v
            status, rep = assert_finish_equals_model(batch, st, model)
            assert rep.directions == (k3.DIRECTIONS if v == t else k3.DIRECTIONS - 1)


@pytest.mark.parametrize("model", MODELS)
def test_directions_around_each_models_need(batch, hamagure_state, thresholds, model):
    """Bins left unreached one by one (their extreme one short of its threshold) down to
    two fewer than the model needs: OK from the need on, ERR_COVERAGE below; every other
    model asked of the same sums."""
    st = copy_state(hamagure_state)
    for j, plus, t in thresholds[model][:k3.DIRECTIONS - k3.MIN_DIRECTIONS[k3.SPHERE] + 2]:
        (st.hi if plus else st.lo)[j] = t - 1 if plus else t + 1
        for asked in MODELS:
            status, rep = assert_finish_equals_model(batch, st, asked)
            if asked == model:
                assert (status == "OK") == (rep.directions >= k3.MIN_DIRECTIONS[model])


# --- the steps after the solve, on set coefficients --------------------------------------------

def with_coef(coef, **changes) -> list[int]:
    out = list(coef)
    for index, value in changes.items():
        out[int(index[1:])] = value
    return out


@pytest.mark.parametrize("model", [k3.ELLIPSOID7, k3.ELLIPSOID10])
def test_each_deviation_at_its_range_limit(solved, genuine, hamagure_state, model):
    """Each deviation a, b (|.| < 4), d, e, f (|.| < 8, Q24) at its limit and one inside,
    both signs (the others the recording's): ERR_RANGE at the limit, the shape's verdict
    (an indefinite Q) inside."""
    coef, pivot, expo = genuine[model]
    for i in range(k3.DEVIATIONS_OF[model]):
        limit = k3.DEV_LIMIT[i]
        for value in (limit, limit - 1, -limit, -limit + 1):
            solved.set(model, with_coef(coef, **{f"c{i}": value}), pivot, expo)
            status, _ = solved.finish(hamagure_state, model)
            assert (status == "ERR_RANGE") == (abs(value) == limit), (i, value, status)


@pytest.mark.parametrize("model", MODELS)
def test_linear_terms_and_constant_at_their_range_limit(solved, genuine, hamagure_state, model):
    """D, E, F at +-2^40 and one inside, G at +-2^46 and one inside, with the recording's
    deviations and (ellipsoids) with q00 = 0, where inside the limits the verdict is the
    shape's (ERR_NOT_ELLIPSE), not the range's."""
    coef, pivot, expo = genuine[model]
    nd = k3.DEVIATIONS_OF[model]
    shapes = [coef] if model == k3.SPHERE else [coef, with_coef(coef, c0=-ONE_Q24)]
    for base, (i, limit) in itertools.product(shapes, [(nd, k3.LIN_LIMIT), (nd + 1, k3.LIN_LIMIT),
                                                        (nd + 2, k3.LIN_LIMIT), (nd + 3, k3.G_LIMIT)]):
        for value in (limit, limit - 1, -limit, -limit + 1):
            solved.set(model, with_coef(base, **{f"c{i}": value}), pivot, expo)
            status, _ = solved.finish(hamagure_state, model)
            if base is not coef:
                assert status == ("ERR_RANGE" if abs(value) == limit else "ERR_NOT_ELLIPSE")
    solved.set(model, with_coef(coef, **{f"c{nd + 3}": k3.G_LIMIT - 1}), pivot, expo)
    assert solved.finish(hamagure_state, model)[0] == "ERR_NOT_ELLIPSE"          # k < 0, not refused by G's range


def test_refusals_of_the_solve_are_passed_on(solved, genuine, hamagure_state):
    for model in MODELS:
        coef, pivot, expo = genuine[model]
        for status in ("ERR_DEGENERATE", "ERR_RANGE"):
            solved.set(model, coef, pivot, expo, status)
            assert solved.finish(hamagure_state, model)[0] == status or model != k3.SPHERE


def sphere_coef(lin, g) -> list[int]:
    return [int(v) for v in lin] + [int(g)]


@pytest.mark.parametrize("g, want_k", [(0, 0), (-1, 256), (-(1 << 40), k3.K_LIMIT), (-(1 << 40) + 1, k3.K_LIMIT - 256)])
def test_k_at_zero_and_at_its_limit(solved, genuine, hamagure_state, g, want_k):
    """A sphere about the box centre (D = E = F = 0): k = -256 G exactly, at 0, 256, 2^48
    and 2^48 - 256; and k = 1 (D = 512: k = 512^2 / 2^18)."""
    _, pivot, expo = genuine[k3.SPHERE]
    solved.set(k3.SPHERE, sphere_coef((0, 0, 0), g), pivot, expo)
    assert solved.trace(hamagure_state, k3.SPHERE)["k_q16"] == want_k
    status, _ = solved.finish(hamagure_state, k3.SPHERE)
    assert (status == "ERR_NOT_ELLIPSE") == (want_k == 0)
    if want_k >= k3.K_LIMIT - 256:
        assert (status == "ERR_RANGE") == (want_k == k3.K_LIMIT)
    for lin, k in (((512, 0, 0), 1), ((0, -512, 0), 1), ((0, 0, 724), 2)):
        solved.set(k3.SPHERE, sphere_coef(lin, g), pivot, expo)
        assert solved.trace(hamagure_state, k3.SPHERE)["k_q16"] == want_k + k
        solved.finish(hamagure_state, k3.SPHERE)


@pytest.mark.parametrize("root", [768127, 768128, 16776831, 16776832, 16777087, 16777088, (1 << 24) - 1])
def test_field_at_its_rounding_and_saturation(solved, genuine, hamagure_state, root):
    """A sphere about the box centre with isqrt(k) = root (k = -256 G: the multiple of 256
    at or above root^2): the field (isqrt(k) + 128) >> 8 on both sides of a rounding half
    (3000, 3001) and at 65534, 65535 and 65536 (reported 65535)."""
    _, pivot, expo = genuine[k3.SPHERE]
    k = -(-root * root // 256) * 256
    solved.set(k3.SPHERE, sphere_coef((0, 0, 0), -(k // 256)), pivot, expo)
    tr = solved.trace(hamagure_state, k3.SPHERE)
    assert tr["k_q16"] == k < k3.K_LIMIT and k3.isqrt(k) == root
    status, rep = solved.finish(hamagure_state, k3.SPHERE)
    assert rep.field == min((root + 128) >> 8, 65535)


def centre_for_offset(box: int, offset_q8: int) -> int:
    """The centre (Q16, about the box centre) whose rounded offset is offset_q8."""
    return (offset_q8 - 256 * box) * 256


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_offsets_at_their_limit(solved, genuine, hamagure_state, axis):
    """A sphere whose offset on one axis is exactly +-2^23 (Q8: 32768 counts; accepted) and
    one beyond (refused), k kept at the recording's; every report field."""
    coef, pivot, expo = genuine[k3.SPHERE]
    st = hamagure_state
    box = [box_centre(st.lo[j], st.hi[j]) for j in range(3)]
    k_genuine = solved.trace(st, k3.SPHERE)["k_q16"]
    for offset in (k3.OFFSET_LIMIT, k3.OFFSET_LIMIT + 1, -k3.OFFSET_LIMIT, -k3.OFFSET_LIMIT - 1):
        lin = [0, 0, 0]
        lin[axis] = -2 * centre_for_offset(box[axis], offset)
        solved.set(k3.SPHERE, sphere_coef(lin, 0), pivot, expo)
        k0 = solved.trace(st, k3.SPHERE)["k_q16"]
        solved.set(k3.SPHERE, sphere_coef(lin, (k0 - k_genuine) // 256), pivot, expo)
        tr = solved.trace(st, k3.SPHERE)
        assert tr["centre_q16"][axis] == centre_for_offset(box[axis], offset)
        status, rep = solved.finish(st, k3.SPHERE)
        assert (status == "ERR_RANGE") == (abs(offset) > k3.OFFSET_LIMIT), (offset, status)
        assert rep.field > 0


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_centre_at_its_limit(solved, genuine, hamagure_state, axis):
    """A sphere whose centre on one axis is +-2^32 (Q16, about the box centre: refused) and
    one inside (then refused for its offset, later: the report differs). Both take the
    constant G that puts the inside one's k near 2^31: a centre let through at the limit
    (the limit one larger) would reach the offset check too, not fail on a huge k."""
    coef, pivot, expo = genuine[k3.SPHERE]
    for sign in (1, -1):
        def line(centre):
            lin = [0, 0, 0]
            lin[axis] = -2 * centre
            return lin
        inside = sign * (k3.CENTRE_LIMIT - 1)
        solved.set(k3.SPHERE, sphere_coef(line(inside), 0), pivot, expo)
        g = (solved.trace(hamagure_state, k3.SPHERE)["k_q16"] >> 8) - 2**31
        for centre in (sign * k3.CENTRE_LIMIT, inside):
            solved.set(k3.SPHERE, sphere_coef(line(centre), g), pivot, expo)
            status, rep = solved.finish(hamagure_state, k3.SPHERE)
            assert status == "ERR_RANGE"
            assert (rep.field == 0) == (centre != inside), (centre, rep)


def raw_error(pivot: int, expo: int, count: int, k: int) -> int:
    """The fit error before its saturation: sqrt(SSR / N) / (2 k), Q16 (the model's steps,
    fit_error_model, without the clamp at 65535)."""
    rms = muldiv(scale_pow2(pivot, expo - 7), 1 << 16, k3.isqrt(count << 32))
    return muldiv(rms, 1 << 23, k)


def pivot_for_error(k: int, count: int, expo: int, want: int) -> int:
    """The smallest last pivot whose unsaturated fit error is want."""
    lo, hi = -1, 1 << 40
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if raw_error(mid, expo, count, k) >= want else (mid, hi)
    assert raw_error(hi, expo, count, k) == want
    return hi


@pytest.mark.parametrize("want", [0, 1, 65534, 65535, 65536])
def test_fit_error_at_its_ends(solved, genuine, hamagure_state, want):
    """Last pivots (a Cholesky diagonal: >= 0) whose fit error is 0, 1, 65534, 65535 and
    65536 (saturated: 65535) and one below each, for every model."""
    st = hamagure_state
    for model in MODELS:
        coef, _, expo = genuine[model]
        k = solved.trace(st, model)["k_q16"]
        pivot = pivot_for_error(k, st.count, expo, want)
        for p in (pivot, max(pivot - 1, 0)):
            solved.set(model, coef, p, expo)
            status, rep = solved.finish(st, model)
            assert rep.fit_error == min(raw_error(p, expo, st.count, k), 65535)


@pytest.mark.parametrize("model", [k3.ELLIPSOID7, k3.ELLIPSOID10])
@pytest.mark.parametrize("refusal", ["ERR_DEGENERATE", "ERR_RANGE", "deviation"])
def test_a_refused_ellipsoid_is_judged_by_the_sphere(solved, genuine, hamagure_state, thresholds, model, refusal):
    """An ellipsoid refused for its shape (by the solve, or a deviation at its limit) with
    the sphere's fit error at 10 % (6554) and one either side, and the sphere's bins one
    short of and at the ellipsoid's need (and short of its own: the sphere's ERR_COVERAGE):
    ERR_COVERAGE with the sphere's bins only when both are below; a sphere that is refused
    itself (G at its limit) judges nothing."""
    coef, pivot, expo = genuine[model]
    if refusal == "deviation":
        solved.set(model, with_coef(coef, c0=k3.DEV_LIMIT[0]), pivot, expo)
    else:
        solved.set(model, coef, pivot, expo, refusal)
    s_coef, _, s_expo = genuine[k3.SPHERE]
    need = k3.MIN_DIRECTIONS[model]
    for missing in (k3.DIRECTIONS - need + 1, k3.DIRECTIONS - need, k3.DIRECTIONS - k3.MIN_DIRECTIONS[k3.SPHERE] + 1):
        st = copy_state(hamagure_state)
        for j, plus, t in thresholds[k3.SPHERE][:missing]:
            (st.hi if plus else st.lo)[j] = t - 1 if plus else t + 1
        solved.set(k3.SPHERE, s_coef, pivot, s_expo)
        k = solved.trace(st, k3.SPHERE)["k_q16"]
        for error in (k3.SPHERE_PLAUSIBLE - 1, k3.SPHERE_PLAUSIBLE, k3.SPHERE_PLAUSIBLE + 1):
            solved.set(k3.SPHERE, s_coef, pivot_for_error(k, st.count, s_expo, error), s_expo)
            status, rep = solved.finish(st, model)
            judged = error < k3.SPHERE_PLAUSIBLE and missing > k3.DIRECTIONS - need
            assert (status == "ERR_COVERAGE") == judged, (missing, error, status)
            assert rep.directions == (k3.DIRECTIONS - missing if judged else 0)
        solved.set(k3.SPHERE, with_coef(s_coef, c3=k3.G_LIMIT), pivot, s_expo)
        assert solved.finish(st, model)[0] != "ERR_COVERAGE"
    solved.set(k3.SPHERE, s_coef, pivot, s_expo, "ERR_DEGENERATE")
    assert solved.finish(hamagure_state, k3.SPHERE)[0] == "ERR_DEGENERATE"


@pytest.mark.parametrize("model", MODELS)
def test_random_coefficients_equal_the_model(solved, genuine, hamagure_state, model):
    """Coefficients drawn about the recording's (deviations up to an eighth (a, b) or a
    sixteenth (d, e, f) of their limits, D, E, F, G and the pivot scaled), on the
    recording's sums with direction extremes far out (every bin reached, the box
    unchanged): every status and report field, params bit for bit (the adjugate, det Q,
    the centre, k, Newton-Schulz and the gains of shapes no recording has)."""
    rng = np.random.default_rng(11 + model)
    st = copy_state(hamagure_state)
    for j in range(13):
        middle = box_centre(st.lo[j], st.hi[j]) if j < 3 else 0
        st.lo[j], st.hi[j] = middle - (1 << 20), middle + (1 << 20)
    coef, pivot, expo = genuine[model]
    nd = k3.DEVIATIONS_OF[model]
    seen = []
    for _ in range(60):
        c = list(coef)
        for i in range(nd):
            part = k3.DEV_LIMIT[i] // (8 if i < 2 else 16)
            c[i] = int(rng.integers(-part, part))
        for i in range(3):
            c[nd + i] = int(coef[nd + i] * rng.uniform(0.5, 1.5))
        c[nd + 3] = int(coef[nd + 3] * rng.uniform(0.8, 1.2))
        solved.set(model, c, int(pivot * rng.uniform(0.1, 10)), expo)
        seen.append(solved.finish(st, model)[0])
    assert seen.count("OK") >= 30, seen


# (dev b, d, q22) with a = e = f = 0, so that det Q = q11 q22 - round(d^2 q22 / 2^26) (Q48)
# is exactly 2^44 - 1, 2^44 and 2^44 + 1: found by a search over q22 (q11 = 2 - q22)
DET_EDGES = {(1 << 44) - 1: (15332519, 36574008), 1 << 44: (11695926, 40969004), (1 << 44) + 1: (15699806, 32920022)}


@pytest.mark.parametrize("det", sorted(DET_EDGES))
def test_det_at_its_lower_limit(solved, genuine, hamagure_state, det):
    """det Q one below, at and one above 1/16 (2^44 in Q48): refused (ERR_RANGE) only below."""
    coef, pivot, expo = genuine[k3.ELLIPSOID10]
    b, d = DET_EDGES[det]
    solved.set(k3.ELLIPSOID10, [0, b, d, 0, 0] + list(coef[5:]), pivot, expo)
    assert solved.trace(hamagure_state, k3.ELLIPSOID10)["det_q48"] == det
    status, rep = solved.finish(hamagure_state, k3.ELLIPSOID10)
    assert (status == "ERR_RANGE") == (det < k3.DET_MIN_Q24 << 24)


# Deviations (ELLIPSOID7: a, b, Q24) whose Z = Q^(-1/2) (Newton-Schulz, Q30) puts component 1
# of Z d for the axis d = (1, -1, 0) one below a rounding tie of its Q15 value (the sum is
# 2^14 - 1 modulo 2^15), where one more would make |Z d| one less: found by a search over
# random deviations with the model's newton_schulz.
NORM_EDGE = (k3.ELLIPSOID7, (4444990, 111664), 4, 1)


def test_a_bin_decided_by_the_last_unit_of_its_extent(solved, genuine, hamagure_state):
    """The bin +d of that axis with its reach between 8 times the extents of |Z d| and of
    |Z d| - 1 (G moved so that sqrt(k) puts it there): the bin is not reached, as the model
    says; the sums' rounding tie is asserted from the model's Z."""
    model, devs, j, comp = NORM_EDGE
    coef, pivot, expo = genuine[model]
    coef = list(devs) + list(coef[len(devs):])
    st = copy_state(hamagure_state)
    solved.set(model, coef, pivot, expo)
    tr = solved.trace(st, model)
    axis = k3.AXES[j]
    sums = [sum(tr["Z"][i][m] * axis[m] for m in range(3)) for i in range(3)]
    assert sums[comp] % (1 << 15) == (1 << 14) - 1
    w = [fx.round_shift(v, 15) for v in sums]
    norm = k3.isqrt(sum(v * v for v in w))
    w[comp] = fx.round_shift(sums[comp] + 1, 15)
    assert k3.isqrt(sum(v * v for v in w)) == norm - 1
    box = [box_centre(st.lo[i], st.hi[i]) for i in range(3)]
    dc = sum(d * c for d, c in zip(axis, tr["centre_q16"]))
    db = sum(d * b for d, b in zip(axis, box))
    reach = (st.hi[j] - db) * 65536 - dc
    # sqrt(k) (Q16) with 8 md(sqrt k, norm - 1, SQRT2) <= 10 reach < 8 md(sqrt k, norm, SQRT2)
    root = (10 * reach * k3.SQRT2_Q15) // (8 * norm) + 1 + (10 * reach * k3.SQRT2_Q15) // (8 * norm * norm) // 2
    k_target = -(-root * root // 65536)
    coef[-1] += (tr["k_q16"] - k_target) // 256
    solved.set(model, coef, pivot, expo)
    tr = solved.trace(st, model)
    root_k = k3.isqrt(tr["k_q16"] << 16)
    extents = [muldiv(root_k, n, k3.SQRT2_Q15) for n in (norm - 1, norm)]
    assert 8 * extents[0] <= 10 * reach < 8 * extents[1], (extents, reach)
    status, rep = solved.finish(st, model)
    assert not (rep.covered >> (2 * j)) & 1 and rep.field > 0



@pytest.mark.parametrize("devs, q00, m2, det", [
    ((-ONE_Q24, 0, 0, 0, 0), 0, None, None),                       # q00 = 0
    ((-ONE_Q24 + 1, 0, 0, 0, 0), 1, None, None),                   # q00 = 1 (det tiny: out of range)
    ((-ONE_Q24 + 1, -ONE_Q24 + 1, 2, 0, 0), 1, 0, None),           # q00 q11 - d^2 / 4 = 0
    ((-ONE_Q24 + 1, -ONE_Q24 + 1, 0, 0, 0), 1, 1, None),           # ... = 1
    ((ONE_Q24 // 2, ONE_Q24 // 2, 0, 0, 0), None, None, 0),        # q22 = 0: det Q = 0
    ((ONE_Q24 // 2, ONE_Q24 // 2 - 1, 0, 0, 0), None, None, None),  # q22 = 2^-24: det Q tiny
])
def test_positive_definiteness_at_zero_and_one(solved, genuine, hamagure_state, devs, q00, m2, det):
    """Q's leading minors exactly 0 and 1 (Q24, Q48): 0 is no ellipsoid (ERR_NOT_ELLIPSE), a
    positive minor passes to the det range test (ERR_RANGE for these tiny ones)."""
    coef, pivot, expo = genuine[k3.ELLIPSOID10]
    solved.set(k3.ELLIPSOID10, list(devs) + list(coef[5:]), pivot, expo)
    tr = solved.trace(hamagure_state, k3.ELLIPSOID10)
    a, b, d = devs[:3]
    assert q00 is None or ONE_Q24 + a == q00
    assert m2 is None or (ONE_Q24 + a) * (ONE_Q24 + b) - fx.round_shift(d * d, 2) == m2
    assert det is None or tr["det_q48"] == det
    status, _ = solved.finish(hamagure_state, k3.ELLIPSOID10)
    zero = 0 in (q00, m2, det)
    assert status == ("ERR_NOT_ELLIPSE" if zero else "ERR_RANGE"), status


def bin_terms(tr: dict, st: k3.State3d, j: int, plus: bool) -> tuple[int, int]:
    """(reach, norm) of bin +-AXES[j] from the fit's trace: the coverage rule's two sides are
    10 reach and 8 md(sqrt k, norm, SQRT2_Q15)."""
    axis = k3.AXES[j]
    box = [box_centre(st.lo[i], st.hi[i]) for i in range(3)]
    dc = sum(d * c for d, c in zip(axis, tr["centre_q16"]))
    db = sum(d * b for d, b in zip(axis, box))
    reach = (st.hi[j] - db) * 65536 - dc if plus else (db - st.lo[j]) * 65536 + dc
    w = [fx.round_shift(sum(tr["Z"][i][m] * axis[m] for m in range(3)), 15) for i in range(3)]
    return reach, k3.isqrt(sum(v * v for v in w))


@pytest.mark.parametrize("j, plus", [(3, True), (3, False), (12, True), (12, False)])
def test_a_bin_reached_exactly_at_its_threshold(solved, genuine, hamagure_state, j, plus):
    """A sphere fit whose bin +-d has 10 reach == 8 extent exactly (D and the extreme moved
    so that reach is a multiple of 4 and some sqrt(k) gives the extent 10 reach / 8, G so
    that k has that root): reached."""
    genuine_coef, pivot, expo = genuine[k3.SPHERE]
    for shift, further in itertools.product(range(8), range(4)):   # D by 2: the centre's x by 1 (Q16)
        coef = [genuine_coef[0] + 2 * shift] + list(genuine_coef[1:])
        st = copy_state(hamagure_state)
        (st.hi if plus else st.lo)[j] += further if plus else -further
        solved.set(k3.SPHERE, coef, pivot, expo)
        reach, norm = bin_terms(solved.trace(st, k3.SPHERE), st, j, plus)
        extent = 10 * reach // 8
        roots = [r for r in range(extent * k3.SQRT2_Q15 // norm - 2, extent * k3.SQRT2_Q15 // norm + 3)
                 if muldiv(r, norm, k3.SQRT2_Q15) == extent]
        if reach % 4 == 0 and roots:
            break
    assert reach % 4 == 0 and roots, (reach, norm)
    k0 = solved.trace(st, k3.SPHERE)["k_q16"]
    k = -(-roots[0] ** 2 // 65536)
    k += (k0 - k) % 256                                     # k0 - 256 dG
    coef[3] += (k0 - k) // 256
    solved.set(k3.SPHERE, coef, pivot, expo)
    tr = solved.trace(st, k3.SPHERE)
    assert k3.isqrt(tr["k_q16"] << 16) == roots[0] and bin_terms(tr, st, j, plus) == (reach, norm)
    status, rep = solved.finish(st, k3.SPHERE)
    assert (rep.covered >> (2 * j + (0 if plus else 1))) & 1


def error_fraction(pivot: int, expo: int, count: int, k: int) -> Fraction:
    """rms 2^23 / k before the fit error's last rounding (rms itself rounded, as the model)."""
    rms = muldiv(scale_pow2(pivot, expo - 7), 1 << 16, k3.isqrt(count << 32))
    return Fraction(rms << 23, k)


@pytest.mark.parametrize("model", MODELS)
def test_fit_error_rounding_at_its_half(solved, genuine, hamagure_state, model):
    """Pivots whose fit error rms 2^23 / k lies within 10^-4 below and above a half (count
    301: sqrt(N) 2^16 odd), about 3 %: the rounding of each step and its constants decide."""
    st = copy_state(hamagure_state)
    st.count = 301
    coef, _, expo = genuine[model]
    k = solved.trace(st, model)["k_q16"]
    start = pivot_for_error(k, st.count, expo, 2000)
    found = {}
    for pivot in range(start, start + 200000):
        part = error_fraction(pivot, expo, st.count, k) % 1
        side = "below" if Fraction(1, 2) - Fraction(1, 10000) <= part < Fraction(1, 2) else \
            "above" if Fraction(1, 2) <= part < Fraction(1, 2) + Fraction(1, 10000) else None
        if side is not None and side not in found:
            found[side] = pivot
            if len(found) == 2:
                break
    assert len(found) == 2, found
    for pivot in found.values():
        solved.set(model, coef, pivot, expo)
        status, rep = solved.finish(st, model)
        assert rep.fit_error == int(error_fraction(pivot, expo, st.count, k) + Fraction(1, 2))     # halves up
