"""Boundary values: inputs exactly at every threshold the manifest lists for a kernel (the
constants its C guards compare against: kernels.<name>.thresholds) and one either side,
bit for bit against the Python models (heading, atan2_32, the compass chain, the fits).

Random inputs almost never land on a threshold (the issue's surviving mutant `v[1] > -128`
-> `>=` changes the heading by 1 LSB only there), so each test builds its inputs from the
manifest's values: the generator knows its thresholds, the tests draw exactly there."""
from __future__ import annotations

import re

import numpy as np
import pytest

from compassgen.design.atan2 import atan2_32_oracle
from compassgen.design.calibration.kernel import (STATUS, EllipseState, ellipse_accumulate, ellipse_finish_model,
                                                  identity_params, minmax_finish_model)
from compassgen.design import fixedpoint as fx
from compassgen.design.heading import final_pair, heading_oracle
from compassgen.design.smoothing import smoothing_oracle
from compassgen.kernels import compass_oracle
from compassgen.verify.heading_edges import axis_pairs, reduction_pairs
from compassgen.verify.mutant_library import emitted_files
from compassgen.verify.mutate import tokenize

FIELDS = ("magnetic", "true_heading", "pitch", "roll", "status")


def values(library, kernel: str, name: str) -> list[int]:
    return library.manifest["kernels"][kernel]["thresholds"][name]["values"]


def around(value: int) -> list[int]:
    return [value - 1, value, value + 1]


def boundary_vectors(limits: list[int], rows: int, seed: int) -> np.ndarray:
    """For each limit t: vectors with one component at +-t or +-t +- 1 (each component in
    turn) and the others strictly inside (-t, t), so the comparison with t decides."""
    rng = np.random.default_rng(seed)
    out = []
    for t in limits:
        for value in around(t) + around(-t):
            for k in range(3):
                v = rng.integers(-t + 1, t, (rows, 3))
                v[:, k] = value
                out.append(v)
    return np.clip(np.concatenate(out), -32768, 32767)


# --- the manifest's thresholds are the C's ------------------------------------------------

def compared_constants(text: str, macros: dict[str, int]) -> set[int]:
    """Every constant a comparison of the C text has on one side (macros resolved; a
    parenthesised product of two constants, `(2u * N)`, on the right counts too)."""
    tokens = [t.text for t in tokenize(text)]

    def value(operand: str) -> int | None:
        digits = operand.rstrip("uUlL")
        if digits.isdigit() or digits.lower().startswith("0x"):
            return int(digits, 0)
        return macros.get(operand)

    found = set()
    for i, t in enumerate(tokens):
        if t not in ("<", "<=", ">", ">=", "==", "!="):
            continue
        for j, sign in ((i + 1, 1), (i - 1, 1)):
            operand = tokens[j] if 0 <= j < len(tokens) else ""
            if j == i + 1 and operand == "-":
                operand, sign = tokens[j + 1], -1
            if j == i + 1 and operand == "(" and tokens[j + 2:j + 5:2] == ["*", ")"]:
                factors = [value(tokens[j + 1]), value(tokens[j + 3])]
                if None not in factors:
                    found.add(sign * factors[0] * factors[1])
            elif value(operand) is not None:
                found.add(sign * value(operand))
    return found


def _macros(library_dir) -> dict[str, int]:
    macros = {}
    for path in sorted((library_dir / "include").glob("*.h")) + sorted((library_dir / "src").glob("*.c")):
        for name, value in re.findall(r"^#define\s+(\w+)\s+\(?(-?(?:0x[0-9A-Fa-f]+|\d+))[uUlL]*\)?", path.read_text(), re.M):
            macros[name] = int(value, 0)
    return macros


def test_every_threshold_is_a_constant_the_c_compares_against(designs, library, library_dir):
    """Each value the manifest lists (or its negation) is a constant of a comparison in the
    kernel's own C (the sources its emitter writes): the boundary tests draw where the C
    decides."""
    macros = _macros(library_dir)
    files = emitted_files(designs)
    checked = 0
    for kernel, entry in library.manifest["kernels"].items():
        sources = [library_dir / rel for rel in files[kernel] if rel.startswith("src/")]
        constants = set().union(*(compared_constants(p.read_text(), macros) for p in sources)) if sources else set()
        for name, item in entry.get("thresholds", {}).items():
            if item.get("decided_by") == "bit_length":
                # the C decides on a bit length: it changes exactly at the powers of two
                assert all(v > 0 and v & (v - 1) == 0 for v in item["values"]), (kernel, name)
                assert any("_bit_length32(" in p.read_text() for p in sources), (kernel, name, sources)
                checked += len(item["values"])
                continue
            for v in item["values"]:
                assert v in constants or -v in constants, (kernel, name, v, sources)
                checked += 1
    assert checked >= 20


# --- heading, atan2_32, compass ---------------------------------------------------------------

def assert_heading_is_the_model(designs, library, mag, acc):
    out = library.heading.process(mag, acc)
    model = heading_oracle(designs.heading, mag, acc)
    for key in FIELDS:
        assert np.array_equal(out[key], model[key]), key


@pytest.mark.kernel("heading")
@pytest.mark.parametrize("which", ["mag", "acc"])
def test_heading_at_the_normalisation_thresholds(designs, library, which):
    """One vector at a normalisation threshold (every component, both signs, +-1), the
    other anywhere: every output field equals the model's."""
    near = boundary_vectors(values(library, "heading", "normalise"), 60, 19 if which == "mag" else 23)
    other = np.random.default_rng(5).integers(-32768, 32768, near.shape)
    mag, acc = (near, other) if which == "mag" else (other, near)
    assert_heading_is_the_model(designs, library, mag, acc)


@pytest.mark.kernel("heading")
def test_heading_with_both_vectors_at_thresholds(designs, library):
    limits = values(library, "heading", "normalise")
    mag = boundary_vectors(limits, 30, 29)
    acc = np.roll(boundary_vectors(limits, 30, 31), 7, axis=0)
    assert_heading_is_the_model(designs, library, mag, acc)


@pytest.mark.kernel("heading")
def test_heading_at_its_reduction_threshold_and_on_the_axes(designs, library):
    """The final (east, north) pair at every bit length from 15 to 22 (the manifest's
    "reduce" threshold is 16), and pairs with east or north exactly 0, every sign: every
    output field equals the model's."""
    assert designs.heading.mag_map.axes == designs.heading.accel_map.axes == ("+x", "+y", "+z")
    limit = values(library, "heading", "reduce")[0]
    mag, acc = reduction_pairs()
    east, north = final_pair(designs.heading, mag, acc)
    assert set(around(limit)) <= set(fx.bit_length(np.maximum(np.abs(east), np.abs(north))).tolist())
    assert_heading_is_the_model(designs, library, mag, acc)
    assert_heading_is_the_model(designs, library, *axis_pairs())


@pytest.mark.kernel("atan2")
def test_atan2_32_at_the_reduction_threshold(designs, library):
    """Magnitudes at 2^16 +- 1 (where the pair is shifted down to 16 bits), both signs, the
    other component below, at and above it."""
    limit = values(library, "atan2", "reduce")[0] + 1       # the first magnitude that is reduced
    rng = np.random.default_rng(3)
    pairs = []
    for big in around(limit) + around(2 * limit):
        for other in [0, 1, big - 1, big, *rng.integers(0, 2 * limit, 6)]:
            for sy in (1, -1):
                for sx in (1, -1):
                    pairs += [(sy * big, sx * int(other)), (sy * int(other), sx * big)]
    y, x = np.array(pairs).T
    got = [library.atan2.atan2_32(int(a), int(b)) for a, b in pairs]
    assert np.array_equal(got, atan2_32_oracle(designs.atan2, y, x))


@pytest.mark.kernel("atan2")
def test_atan2_32_one_above_the_reduction_threshold(designs, library):
    """The larger magnitude exactly one above the threshold (2^16: shifted by one bit, so
    an odd other magnitude loses its last bit) with the other one every value up to it,
    both orders, the four signs in turn: a few random others rarely meet a ratio where
    that bit moves the angle."""
    limit = values(library, "atan2", "reduce")[0] + 1
    other = np.arange(limit + 1)
    sy = np.where(other % 4 < 2, 1, -1)
    sx = np.where(other % 2 == 0, 1, -1)
    for y, x in ((sy * limit, sx * other), (sy * other, sx * limit)):
        got = [library.atan2.atan2_32(int(a), int(b)) for a, b in zip(y, x)]
        assert np.array_equal(got, atan2_32_oracle(designs.atan2, y, x))


@pytest.mark.kernel("compass")
def test_compass_at_the_heading_thresholds(designs, library):
    """Boundary vectors held for longer than every filter window (so they reach the heading
    unchanged through the median-average), identity and a real calibration: the chain
    equals the composed oracles bit for bit."""
    limits = values(library, "heading", "normalise")
    hold = 12
    mag = np.repeat(boundary_vectors(limits, 2, 37), hold, axis=0).astype(np.int16)
    acc = np.repeat(np.roll(boundary_vectors(limits, 2, 41), 3, axis=0), hold, axis=0).astype(np.int16)
    compass = library["compass"]
    for params in (None, identity_params()):
        compass.reset()
        got = compass.process(mag, acc, params)
        model = compass_oracle(designs.kernels, mag, acc, params or identity_params())
        for key in ("mag_filtered", "accel_filtered", "mag_corrected"):
            assert np.array_equal(got[key], model[key]), key
        for key in FIELDS:
            assert np.array_equal(got[key].astype(np.int64), np.asarray(model[key], np.int64)), key


# --- the limit filter: its jump threshold and its rejection count ------------------------------

@pytest.mark.kernel("limit")
def test_limit_at_its_jump_threshold(designs, library):
    """Jumps of exactly the threshold, one less and one more, up and down, from several
    levels (full scale included): the outputs are the model's (accepted at the threshold,
    held beyond it)."""
    jump = values(library, "limit", "jump")[0]
    x = [0]
    for level in (0, 1000, -32768 + jump + 1, 32767 - jump - 1, -5, 32767, -32768):
        for d in around(jump):
            for sign in (1, -1):
                x += [level, level, int(np.clip(level + sign * d, -32768, 32767)), level, level]
    x = np.array(x, dtype=np.int16)
    library["limit"].reset()
    got = library["limit"].process(x)
    want = smoothing_oracle(designs.kernels["limit"], x)
    assert np.array_equal(got, want)
    accepted = sum(1 for a, b in zip(want[:-1], want[1:]) if abs(int(b) - int(a)) == jump)
    assert accepted > 0                                    # the threshold itself is accepted


@pytest.mark.kernel("limit")
def test_limit_after_exactly_its_rejection_count(designs, library):
    """A genuine step held for k = rejects - 1, rejects, rejects + 1 samples (and longer):
    it is accepted only after the rejection count, as the model says."""
    rejects = values(library, "limit", "rejects")[0]
    jump = values(library, "limit", "jump")[0]
    x = []
    for k in (rejects - 1, rejects, rejects + 1, rejects + 2, 3 * rejects):
        x += [0] * 4 + [jump + 500] * k
    x = np.array(x, dtype=np.int16)
    library["limit"].reset()
    got = library["limit"].process(x)
    want = smoothing_oracle(designs.kernels["limit"], x)
    assert np.array_equal(got, want)
    assert set(np.unique(want)) == {0, jump + 500}


# --- the fits: minimum counts, spans, radius ---------------------------------------------------

class Fits:
    def __init__(self, library):
        self.ffi, self.lib = library.ffi, library.lib

    def vec(self, v):
        return self.ffi.new("int16_t[3]", [int(a) for a in v])

    def minmax(self, samples, axes, radius):
        state = self.ffi.new("lc_cal_minmax_t *")
        self.lib.lc_cal_minmax_init(state)
        for s in samples:
            self.lib.lc_cal_minmax_add(state, self.vec(list(s) + [0] * (3 - len(s))))
        params = self.ffi.new("lc_cal_params_t *")
        return self.lib.lc_cal_minmax_finish(state, axes, radius, params), params

    def ellipse(self, samples, radius):
        state = self.ffi.new("lc_cal_ellipse_t *")
        self.lib.lc_cal_ellipse_init(state)
        adds = [self.lib.lc_cal_ellipse_add(state, self.vec([x, y, 0])) for x, y in samples]
        params = self.ffi.new("lc_cal_params_t *")
        return self.lib.lc_cal_ellipse_finish(state, radius, params), params, adds


def _params(c):
    return (c.shift, c.method, tuple(c.offset), tuple(c.matrix), c.version, c.reserved, c.checksum)


def _model_params(p):
    return None if p is None else (p.shift, p.method, p.offset, p.matrix, p.version, p.reserved, p.checksum)


@pytest.fixture(scope="module")
def fits(library):
    return Fits(library)


@pytest.mark.kernel("calibration")
def test_minmax_at_its_minimum_count_span_and_radius(library, fits):
    """min/max with exactly the minimum sample count (and one fewer), an axis spanning exactly
    the minimum (and one less), the largest radius (and one more): C = model bit for bit."""
    least = values(library, "calibration", "minmax_samples")[0]
    span = values(library, "calibration", "minmax_span")[0]
    radius_max = values(library, "calibration", "radius")[0]
    rng = np.random.default_rng(7)
    cases = []
    for count in around(least):
        base = rng.integers(-2000, 2000, (count, 2))
        cases.append((base, 2, 8192))
    for s in around(span):
        pts = np.array([(0, 0), (s, 100), (s // 2, -100), (0, 50)])
        cases += [(pts, 2, 1000), (pts[:, ::-1], 2, 1000)]
    for radius in (0, 1, radius_max - 1, radius_max, radius_max + 1):
        cases.append((rng.integers(-3000, 3000, (8, 3)), 3, radius))
    statuses = set()
    for samples, axes, radius in cases:
        arr = np.asarray(samples)
        status, c = fits.minmax(arr, axes, radius)
        padded = np.column_stack([arr, np.zeros((len(arr), 3 - arr.shape[1]), int)]) if arr.shape[1] < 3 else arr
        want_status, want = minmax_finish_model(padded.min(0), padded.max(0), len(arr), axes, radius)
        assert status == STATUS[want_status], (len(arr), axes, radius)
        assert (_params(c) if want is not None else None) == _model_params(want)
        statuses.add(want_status)
    assert {"OK", "ERR_TOO_FEW", "ERR_DEGENERATE", "ERR_PARAMS"} <= statuses


def _turn(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    return np.round(np.column_stack([-150 + 900 * np.cos(t), 60 + 600 * np.sin(t + 0.3)])).astype(int)


@pytest.mark.kernel("calibration")
def test_ellipse_at_its_minimum_count_and_radius(library, fits):
    """The ellipse fit with exactly the minimum sample count (a status of the fit, not
    ERR_TOO_FEW), one fewer (ERR_TOO_FEW) and one more; the largest radius and one more."""
    least = values(library, "calibration", "ellipse_samples")[0]
    radius_max = values(library, "calibration", "radius")[0]
    seen = set()
    for count in around(least):
        for seed in range(6):
            samples = _turn(count, seed)
            status, c, _ = fits.ellipse(samples, 8192)
            want_status, want = ellipse_finish_model(ellipse_accumulate(samples)[0], 8192)
            assert status == STATUS[want_status], (count, seed)
            assert (_params(c) if want is not None else None) == _model_params(want)
            seen.add((count >= least, want_status == "ERR_TOO_FEW"))
    assert seen == {(True, False), (False, True)}
    samples = _turn(40, 1)
    for radius in (radius_max, radius_max + 1):
        status, c, _ = fits.ellipse(samples, radius)
        want_status, want = ellipse_finish_model(ellipse_accumulate(samples)[0], radius)
        assert status == STATUS[want_status] and (_params(c) if want is not None else None) == _model_params(want)


@pytest.mark.kernel("calibration")
def test_params_check_at_its_limits(library, fits):
    """params_check: the largest shift, method and offsets pass, one beyond each fails."""
    shift = values(library, "calibration", "shift")[0]
    methods = values(library, "calibration", "method")[0]
    low, high = values(library, "calibration", "offset")
    cases = [({"shift": shift}, "OK"), ({"shift": shift + 1}, "ERR_PARAMS"),
             ({"method": methods - 1}, "OK"), ({"method": methods}, "ERR_PARAMS")]
    for k in range(3):
        for v, want in ((high, "OK"), (low, "OK"), (high + 1, "ERR_PARAMS"), (low - 1, "ERR_PARAMS")):
            offset = [0, 0, 0]
            offset[k] = v
            cases.append(({"offset": offset}, want))
    for change, want in cases:
        c = fits.ffi.new("lc_cal_params_t *")
        fits.lib.lc_cal_params_identity(c)
        for key, value in change.items():
            if key == "offset":
                c.offset = value
            else:
                setattr(c, key, value)
        fits.lib.lc_cal_params_seal(c)
        assert fits.lib.lc_cal_params_check(c) == STATUS[want], change
