"""The on-device 3-D calibration (libcompass/src/lc_cal3d.c, lc_cal3d_online.c) through cffi:
bit for bit against its Python models (design/calibration/kernel3d.py, online3d.py), and
against the float fits of the same estimator (design/calibration/fit3d.py,
algorithm="algebraic") to 1 LSB of every parameter, on the full-sphere HamaguRe
recording (data/hamagure_full_sphere.csv, 7142.857 counts per gauss) and on random hard
and soft iron; the recordings that do not cover the sphere are refused for coverage.

Why 1 LSB (as for the 2-D fit, tests/test_calibration_c.py): each final rounding costs up
to 1/2 LSB and the integer pipeline adds far less (exact 128-bit sums, Q30 Cholesky with
pivots >= 2^-10, Q30 Newton-Schulz), so only a value within that of a rounding tie can
come out one LSB apart."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers.calibration_synth import random_rotations
from compassgen.design.calibration import CalibrationError, fit_ellipsoid, fit_sphere
from compassgen.design.calibration import kernel3d as k3
from compassgen.design.calibration import online3d as on
from compassgen.design.calibration.intmath import wrap128
from compassgen.design.calibration.kernel import STATUS, CalParams, correct_model, quantize
from compassgen.paths import find_data

COUNTS_PER_GAUSS = 1 / 0.00014                 # the HamaguRe grid: 7142.857 counts per gauss
MODELS = (k3.SPHERE, k3.ELLIPSOID7, k3.ELLIPSOID10)


def recording(name: str) -> np.ndarray:
    path = find_data(name)
    assert path is not None, f"data/{name} is part of the repository"
    return path


@pytest.fixture(scope="module")
def hamagure() -> np.ndarray:
    raw = np.genfromtxt(recording("hamagure_full_sphere.csv"), delimiter=",", skip_header=1)
    counts = raw * COUNTS_PER_GAUSS
    assert np.max(np.abs(counts - np.round(counts))) < 1e-3          # the values are on the grid
    return np.round(counts).astype(int)


@pytest.fixture(scope="module")
def fusion() -> np.ndarray:
    m = np.genfromtxt(recording("fusion_sensor_data.csv"), delimiter=",", skip_header=1)[:, [7, 8, 9]]
    keep = np.r_[True, np.any(np.diff(m, axis=0) != 0, axis=1)]      # the magnetometer is slower than the log
    return m[keep]


class Cal3d:
    """Thin cffi wrapper of lc_cal3d_* / lc_cal3d_online_*."""

    def __init__(self, library):
        self.ffi, self.lib = library.ffi, library.lib

    def vec(self, v):
        return self.ffi.new("int16_t[3]", [int(x) for x in v])

    def sums(self, samples):
        s = self.ffi.new("lc_cal3d_t *")
        self.lib.lc_cal3d_init(s)
        adds = [self.lib.lc_cal3d_add(s, self.vec(p)) for p in samples]
        return s, adds

    def finish(self, s, model, radius):
        params = self.ffi.new("lc_cal_params_t *")
        report = self.ffi.new("lc_cal3d_report_t *")
        status = self.lib.lc_cal3d_finish(s, model, radius, params, report)
        return status, params, report

    def fit(self, samples, model, radius=8192):
        s, _ = self.sums(samples)
        return self.finish(s, model, radius)

    @staticmethod
    def params(c) -> CalParams:
        return CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix),
                         version=c.version, reserved=c.reserved)


@pytest.fixture(scope="module")
def cal(library):
    return Cal3d(library)


def report_tuple(r) -> tuple:
    return (r.model, r.samples, r.covered, r.directions, r.fit_error, r.field)


def assert_equals_model(cal, samples, model, radius):
    """C == model: status, parameters (and checksum) and report; returns both."""
    status, c, report = cal.fit(samples, model, radius)
    want_status, want, rep = k3.finish_model(k3.accumulate3d(samples), model, radius)
    assert status == STATUS[want_status]
    assert report_tuple(report) == report_tuple(rep)
    if want is None:
        assert c.version == 0 and c.checksum == 0                    # not written on refusal
    else:
        assert cal.params(c) == want and c.checksum == want.checksum
        assert cal.lib.lc_cal_params_check(c) == STATUS["OK"]
    return want_status, want, rep


def float_fit(samples, model, radius):
    pts = np.asarray(samples, float)
    if model == k3.SPHERE:
        return fit_sphere(pts, radius, "algebraic")
    return fit_ellipsoid(pts, radius, "algebraic", "full" if model == k3.ELLIPSOID10 else "diagonal")


def assert_within_1_lsb(p: CalParams, samples, model, radius, rep=None):
    flt = float_fit(samples, model, radius)
    q = quantize(flt)
    assert p.shift == q.shift and p.method == q.method
    assert np.max(np.abs(np.array(p.matrix) - np.array(q.matrix))) <= 1, (p, q)
    assert np.max(np.abs(np.array(p.offset) - np.array(q.offset))) <= 1, (p, q)
    if rep is not None:                                   # the fit error: a few 1e-5 plus 1 %
        want = flt.geometry["fit_error"] * 65536
        assert abs(rep.fit_error - want) <= 3 + 0.01 * want, (rep.fit_error, want)
    return flt


# --- the full-sphere recording -----------------------------------------------------------

@pytest.mark.parametrize("radius", [1000, 8192, 16384])
@pytest.mark.parametrize("model", MODELS)
def test_hamagure_matches_the_float_fit(cal, hamagure, model, radius):
    status, p, rep = assert_equals_model(cal, hamagure, model, radius)
    assert status == "OK" and rep.directions == k3.DIRECTIONS and rep.samples == len(hamagure)
    flt = assert_within_1_lsb(p, hamagure, model, radius, rep)
    # field strength: sqrt(k) of the quadric, about 0.41 gauss here
    assert rep.field == pytest.approx(math.sqrt(flt.geometry["k"]), abs=1)
    assert rep.field / COUNTS_PER_GAUSS == pytest.approx(0.41, abs=0.01)


def test_hamagure_is_close_to_the_geometric_fit(cal, hamagure):
    """The algebraic estimator (the C's) against the geometric ellipsoid of fit3d.py on the
    same recording: measured 6.3 counts of offset (0.2 % of the field) and 0.3 % of gain
    apart; the test holds them to 10 counts and 0.5 %."""
    _, p, _ = assert_equals_model(cal, hamagure, k3.ELLIPSOID10, 8192)
    geo = fit_ellipsoid(hamagure.astype(float), 8192)
    assert np.max(np.abs(p.offset_counts - np.array(geo.offset))) <= 10.0
    assert np.max(np.abs(p.gains - geo.M)) <= 0.005 * np.max(np.abs(geo.M))


def test_hamagure_corrected_field_is_a_sphere(cal, hamagure):
    """Corrected in C, the recording's field magnitude spreads 2.6 % rms about 8192 (the
    recording's own noise: the geometric fit reaches 2.6 % too); raw, the magnitude spreads
    25 % (std / mean)."""
    _, p, _ = assert_equals_model(cal, hamagure, k3.ELLIPSOID10, 8192)
    corrected = correct_model(p, hamagure).astype(float)
    spread = np.sqrt(np.mean((np.linalg.norm(corrected, axis=1) / 8192 - 1) ** 2))
    raw = np.linalg.norm(hamagure, axis=1)
    assert spread < 0.027 and raw.std() / raw.mean() > 0.25


@pytest.mark.parametrize("scale", [1, 100])
@pytest.mark.parametrize("model", MODELS)
def test_fusion_is_refused_for_coverage(cal, fusion, model, scale):
    """The x-io Fusion recording leaves most of the sphere empty (a 116-degree empty cap):
    every model is refused, with the reason ERR_COVERAGE, at 1 count per uT and at 100."""
    samples = np.round(fusion * scale).astype(int)
    status, _, rep = assert_equals_model(cal, samples, model, 8192)
    assert status == "ERR_COVERAGE"
    assert rep.directions < k3.MIN_DIRECTIONS[model]


@pytest.mark.parametrize("model", MODELS)
def test_repoimu_roll_is_refused_for_coverage(cal, model):
    """RepoIMU rolls about one axis: a ring of directions, refused for coverage."""
    r = np.genfromtxt(recording("repoimu_tstick_roll.csv"), delimiter=";", skip_header=2)[:, [11, 12, 13]]
    status, _, rep = assert_equals_model(cal, np.round(r * 8000).astype(int), model, 8192)
    assert status == "ERR_COVERAGE" and rep.directions < k3.MIN_DIRECTIONS[model]


# --- random hard and soft iron --------------------------------------------------------------

def random_distortion(rng, field: float, ratio: float):
    """A symmetric soft iron with eigenvalues in [1, ratio] (det 1) and an offset that keeps
    every sample inside int16."""
    R = random_rotations(1, rng)[0]
    W = R @ np.diag(np.exp(rng.uniform(0, math.log(ratio), 3))) @ R.T
    W /= np.linalg.det(W) ** (1 / 3)
    reach = field * np.abs(W).sum(axis=1).max() * 1.05
    return rng.uniform(-1, 1, 3) * max(0.0, 32767 - reach), W


def sphere_samples(rng, n: int, field: float, offset, W, noise: float) -> np.ndarray:
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    raw = offset + field * u @ W.T + rng.normal(0, noise, (n, 3))
    return np.clip(np.round(raw), -32768, 32767).astype(int)


@settings(max_examples=40, deadline=None)
@given(field=st.floats(100, 20000), ratio=st.floats(1.0, 2.0), noise=st.floats(0.0, 4.0),
       n=st.integers(40, 300), radius=st.sampled_from([1000, 8192, 16384]), model=st.sampled_from(MODELS),
       seed=st.integers(0, 2**32 - 1))
def test_random_hard_and_soft_iron(cal, field, ratio, noise, n, radius, model, seed):
    rng = np.random.default_rng(seed)
    offset, W = random_distortion(rng, field, ratio)
    samples = sphere_samples(rng, n, field, offset, W, noise)
    status, p, rep = assert_equals_model(cal, samples, model, radius)
    if status != "OK":
        # uniformly random directions can leave a bin empty; nothing else may go wrong
        assert status == "ERR_COVERAGE" and rep.directions < k3.MIN_DIRECTIONS[model], status
        return
    assert_within_1_lsb(p, samples, model, radius, rep)


@pytest.mark.parametrize("model", [k3.ELLIPSOID7, k3.ELLIPSOID10])
def test_soft_iron_is_undone(cal, model):
    """Axis gains (7) and a rotated soft iron (10) without noise: the C's correction puts
    every sample within 0.1 % of the radius (the 7-parameter model can only undo the
    diagonal distortion)."""
    rng = np.random.default_rng(3)
    W = np.diag([1.3, 0.9, 1 / (1.3 * 0.9)])
    if model == k3.ELLIPSOID10:
        R = random_rotations(1, rng)[0]
        W = R @ W @ R.T
    samples = sphere_samples(rng, 400, 5000.0, np.array([1200.0, -800.0, 300.0]), W, 0.0)
    status, p, _ = assert_equals_model(cal, samples, model, 8192)
    assert status == "OK"
    magnitude = np.linalg.norm(correct_model(p, samples).astype(float), axis=1)
    assert np.max(np.abs(magnitude / 8192 - 1)) < 1e-3


@pytest.mark.parametrize("model", MODELS)
def test_algebraic_float_fit_recovers_the_distortion(model):
    """The float reference itself, independently: exact samples of a known distortion
    (diagonal for 7, a sphere for 4) give back the offset and M W = (radius / field) I."""
    rng = np.random.default_rng(1)
    W = {k3.SPHERE: np.eye(3), k3.ELLIPSOID7: np.diag([1.2, 0.8, 1 / 0.96])}.get(model)
    if W is None:
        R = random_rotations(1, rng)[0]
        W = R @ np.diag([1.2, 0.8, 1 / 0.96]) @ R.T
    offset = np.array([-300.0, 450.0, 120.0])
    u = rng.normal(size=(300, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    cal = float_fit(offset + 2000.0 * u @ W.T, model, 1000.0)
    assert cal.offset == pytest.approx(offset, abs=1e-6)
    assert cal.M @ W == pytest.approx(0.5 * np.eye(3), abs=1e-9)


# --- the whole int16 range -------------------------------------------------------------------

def wide_value(w) -> int:
    return wrap128(int(w.lo) + (int(w.hi) << 64))


def test_every_int16_sample_is_summed_exactly(cal):
    """Full-scale samples (every 4th-order term at 2^60): the C's 128-bit sums equal the
    model's exact integers, and the direction extremes are exact."""
    corners = [(sx, sy, sz) for sx in (32767, -32768) for sy in (32767, -32768) for sz in (32767, -32768)]
    samples = [corners[i % 8] for i in range(5000)]
    s, adds = cal.sums(samples)
    model = k3.accumulate3d(samples)
    assert set(adds) == {STATUS["OK"]} and s.count == 5000 and s.rejected == 0
    assert [wide_value(w) for w in s.moment] == model.moments
    assert max(abs(m) for m in model.moments) > 2**71
    assert list(s.min) == model.lo and list(s.max) == model.hi


@pytest.mark.parametrize("model", MODELS)
def test_a_field_spanning_int16_is_calibrated(cal, model):
    """A sensor whose field fills int16 (radius 32767 about 0, samples clipped at full
    scale) and one with a half-scale offset: fitted, within 1 LSB of the float fit."""
    rng = np.random.default_rng(7)
    u = rng.normal(size=(2000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    for centre, field in (((0, 0, 0), 32767.0), ((-16000, 16000, 0), 16000.0)):
        samples = np.clip(np.round(np.array(centre) + field * u), -32768, 32767).astype(int)
        status, p, rep = assert_equals_model(cal, samples, model, 8192)
        assert status == "OK", status
        assert_within_1_lsb(p, samples, model, 8192, rep)


@settings(max_examples=150, deadline=None)
@given(changes=st.lists(st.tuples(st.integers(0, 34), st.integers(-2**127, 2**127 - 1)), max_size=3),
       extremes=st.lists(st.tuples(st.integers(0, 25), st.integers(-2**31, 2**31 - 1)), max_size=3),
       scale=st.sampled_from([1, 2**20, 2**40, 2**80]), model=st.integers(0, 12), radius=st.integers(0, 20000))
def test_finish_on_a_corrupted_state(cal, hamagure, changes, extremes, scale, model, radius):
    """finish on sums no sample run produces (a genuine run's sums scaled or replaced, any
    direction extremes, any model and radius argument): always a documented status, params
    written only on OK, and the model's status, params and report bit for bit."""
    genuine = k3.accumulate3d(hamagure[::10])
    corrupted = k3.State3d(moments=[wrap128(m * scale) for m in genuine.moments], lo=list(genuine.lo),
                           hi=list(genuine.hi), count=genuine.count)
    for i, value in changes:
        corrupted.moments[i] = value
    for j, value in extremes:
        (corrupted.lo if j < 13 else corrupted.hi)[j % 13] = value
    s = cal.ffi.new("lc_cal3d_t *")
    for i, m in enumerate(corrupted.moments):
        s.moment[i].lo, s.moment[i].hi = m & (2**64 - 1), (m >> 64) & (2**64 - 1)
    s.min, s.max, s.count = corrupted.lo, corrupted.hi, corrupted.count
    status, c, report = cal.finish(s, model, radius)
    want_status, want, rep = k3.finish_model(corrupted, model, radius)
    assert status == STATUS[want_status] and report_tuple(report) == report_tuple(rep)
    if want is None:
        assert c.version == 0 and c.checksum == 0
    else:
        assert cal.params(c) == want


# --- refusals -------------------------------------------------------------------------------

@pytest.mark.parametrize("case, want", [
    ("model", "ERR_PARAMS"), ("radius_zero", "ERR_PARAMS"), ("radius_big", "ERR_PARAMS"),
    ("too_few", "ERR_TOO_FEW"), ("constant", "ERR_DEGENERATE"), ("level_turn", "ERR_DEGENERATE"),
    ("cigar", "ERR_RANGE"), ("hemisphere", "ERR_COVERAGE"),
])
def test_refusals_name_the_reason(cal, hamagure, case, want):
    samples, model, radius = hamagure, k3.ELLIPSOID10, 8192
    rng = np.random.default_rng(0)
    if case == "model":
        model = 5
    elif case == "radius_zero":
        radius = 0
    elif case == "radius_big":
        radius = 16385
    elif case == "too_few":
        samples = hamagure[:k3.MIN_SAMPLES[model] - 1]
    elif case == "constant":
        samples = np.full((50, 3), 123)
    elif case == "level_turn":                 # a plane of samples: the quadric is undetermined
        t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
        samples = np.round(np.column_stack([900 * np.cos(t), 900 * np.sin(t), np.full(60, 400.0)])).astype(int)
    elif case == "cigar":                      # an 8:1 ellipsoid: beyond the supported shapes
        samples = sphere_samples(rng, 2000, 2000.0, np.zeros(3), np.diag([4.0, 0.5, 0.5]), 0.0)
    else:                                      # one hemisphere of the field directions
        centre = np.array([-1770, 1925, -4853])
        samples = hamagure[(hamagure - centre)[:, 2] > 0]
    status, _, rep = assert_equals_model(cal, samples, model, radius)
    assert status == want
    if case == "hemisphere":
        assert rep.directions < k3.DIRECTIONS


def test_state_sizes_match_the_manifest(cal, library):
    entry = library.manifest["kernels"]["calibration3d"]
    assert cal.ffi.sizeof("lc_cal3d_t") == entry["state_bytes"]
    assert cal.ffi.sizeof("lc_cal3d_online_t") == entry["online"]["state_bytes"]


# --- the online mode ---------------------------------------------------------------------------

def online_run(cal, samples, radius, max_step, max_model):
    """Feed samples to the C online mode and its model together; refit whenever add says
    so; check every step bit for bit. Returns the model state and, per refit, (report,
    calibration before, calibration after, the buffered samples)."""
    model = on.init_model(radius, max_step, max_model)
    c = cal.ffi.new("lc_cal3d_online_t *")
    assert cal.lib.lc_cal3d_online_init(c, radius, max_step, max_model) == STATUS["OK"]
    report = cal.ffi.new("lc_cal3d_online_report_t *")
    refits = []
    for i, p in enumerate(samples):
        due = cal.lib.lc_cal3d_online_add(c, cal.vec(p))
        assert due == on.add_model(model, p) == cal.lib.lc_cal3d_online_due(c)
        if due:
            before = model.params
            rep = on.refit_model(model)
            status = cal.lib.lc_cal3d_online_refit(c, report)
            assert status == report.status == STATUS[rep.status]
            assert (report.bins, report.adopted, report.step, report.change, report.error_before,
                    report.error_after) == (rep.bins, rep.adopted, rep.step, rep.change, rep.error_before,
                                            rep.error_after)
            assert report_tuple(report.fit) == report_tuple(rep.fit)
            assert cal.params(c.params) == model.params and c.params.checksum == model.params.checksum
            refits.append((rep, before, model.params, on.buffered(model)))
    return model, refits


@pytest.fixture(scope="module")
def changing_field(hamagure):
    """The recording, then the same motion with the hard iron moved by (300, -200, 100)
    counts (a magnet placed near the sensor)."""
    return np.vstack([hamagure, hamagure + np.array([300, -200, 100])])


@pytest.mark.parametrize("max_model", MODELS)
def test_online_equals_model_and_converges(cal, hamagure, max_model):
    """Without a step limit, after the recording: on its buffer (one sample per direction
    bin) the online calibration fits at least as well as the batch fit of all 3000 samples
    (measured 3.2 % / 4.1 % rms for 7 parameters, 3.1 % / 3.9 % for 10, 4.6 % / 5.1 % for
    the sphere); on the recording itself, whose directions are unevenly dense (which
    favours the batch fit there), the corrected magnitude spreads below 5 % (raw: 25 %)."""
    model, refits = online_run(cal, hamagure, 8192, 0, max_model)
    assert model.calibrated and sum(1 for r in refits if r[0].adopted) >= 5
    _, batch, _ = k3.finish_model(k3.accumulate3d(hamagure), max_model, 8192)
    buffer = np.array(on.buffered(model))

    def spread(p, samples):
        magnitude = np.linalg.norm(correct_model(p, samples).astype(float), axis=1)
        return np.sqrt(np.mean((magnitude / 8192 - 1) ** 2))

    assert spread(model.params, buffer) <= spread(batch, buffer)
    assert spread(model.params, hamagure) < 0.05


def test_online_adopts_only_lower_errors_and_bounded_steps(cal, changing_field):
    """Each adoption lowers the error on the buffer, and with max_step 64 no buffered
    sample's corrected vector moves by more than 64 counts; nor does any field in the
    convex hull of the buffered samples move by more than 64 + 2 (the change is affine in
    the field; 2 covers the rounding of the outputs), recomputed here in float from the two
    parameter sets."""
    rng = np.random.default_rng(11)
    _, refits = online_run(cal, changing_field, 8192, 64, k3.ELLIPSOID10)
    adopted = [r for r in refits if r[0].adopted]
    assert len(adopted) >= 20 and any(r[0].adopted == 2 for r in adopted)
    for rep, before, after, buffer in adopted[1:]:            # the first adoption has no predecessor
        assert rep.error_after < rep.error_before and rep.change <= 64
        samples = np.array(buffer, float)
        fields = np.vstack([samples, rng.dirichlet(np.full(len(samples), 0.3), 50) @ samples])
        delta = np.linalg.norm((fields - before.offset_counts) @ before.gains.T
                               - (fields - after.offset_counts) @ after.gains.T, axis=1)
        assert np.max(delta) <= 64 + 2


def test_online_follows_a_new_hard_iron(cal, changing_field):
    """After the hard iron moved, the online calibration moves towards the new centre,
    step by step, and without a step limit it gets there."""
    new_centre = k3.finish_model(k3.accumulate3d(changing_field[3000:]), k3.ELLIPSOID10, 8192)[1].offset_counts
    old_centre = k3.finish_model(k3.accumulate3d(changing_field[:3000]), k3.ELLIPSOID10, 8192)[1].offset_counts
    free, _ = online_run(cal, changing_field, 8192, 0, k3.ELLIPSOID10)
    limited, _ = online_run(cal, changing_field, 8192, 64, k3.ELLIPSOID10)
    moved = np.linalg.norm(new_centre - old_centre)
    assert np.linalg.norm(free.params.offset_counts - new_centre) < 0.2 * moved
    assert np.linalg.norm(limited.params.offset_counts - new_centre) < 0.8 * moved


def test_online_init_refuses_bad_arguments(cal):
    c = cal.ffi.new("lc_cal3d_online_t *")
    for radius, model in ((0, 10), (16385, 10), (8192, 5), (8192, 0)):
        assert cal.lib.lc_cal3d_online_init(c, radius, 0, model) == STATUS["ERR_PARAMS"]
        assert on.init_model(radius, 0, model) is None
    assert c.radius == 0 and c.params.version == 0                       # left alone


def test_online_bins_spread_over_the_sphere(cal, hamagure):
    """After the full-sphere recording the buffer holds samples from all over the sphere:
    95 of the 96 direction bins (measured; the test asks for 90), and they reach all 26
    coverage bins of the fit."""
    model, refits = online_run(cal, hamagure, 8192, 0, k3.ELLIPSOID10)
    assert len(model.filled) >= 90
    assert refits[-1][0].fit.directions == k3.DIRECTIONS
