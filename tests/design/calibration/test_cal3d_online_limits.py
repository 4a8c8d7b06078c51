"""The online 3-D calibration (libcompass/src/lc_cal3d_online.c) at its limits, bit for bit
against its model (design/calibration/online3d.py), the whole state compared word for word
after every call and a canary checked after the state and the report.

The recordings of test_calibration3d_c.py exercise the usual path; these set the state
directly where a recording rarely goes: directions exactly on the cube map's cell and face
edges, box centres of odd spans, offsets on a rounding tie, the seen counter at its end, the
refit's bin counts one either side of each model's need, a step limit exactly at the change
(and at the change of the last blend step), calibrations at every shift, and a candidate
whose error equals the adopted one's (the mutation run's survivors, docs/mutation.md)."""
from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from compassgen.design.calibration import kernel3d as k3
from compassgen.design.calibration import online3d as on
from compassgen.design.calibration.kernel import STATUS, CalParams, identity_params
from compassgen.verify.c_struct import StateBuffer

pytestmark = pytest.mark.kernel("calibration3d")

STATE, REPORT = "lc_cal3d_online_t", "lc_cal3d_online_report_t"
RADIUS = 8192


# --- the state as the model's OnlineState -------------------------------------------------------

def bits_of(bins) -> list[int]:
    words = [0, 0, 0]
    for b in bins:
        words[b // 32] |= 1 << (b % 32)
    return words


def bins_of(words) -> set:
    return {32 * w + i for w in range(3) for i in range(32) if (words[w] >> i) & 1}


def params_of(c) -> CalParams:
    return CalParams(shift=c.shift, method=c.method, offset=tuple(c.offset), matrix=tuple(c.matrix),
                     version=c.version, reserved=c.reserved)


def write_params(c, p: CalParams):
    c.version, c.shift, c.method, c.reserved = p.version, p.shift, p.method, p.reserved
    c.offset = list(p.offset)
    c.matrix = list(p.matrix)
    c.checksum = p.checksum


def write_state(c, st: on.OnlineState):
    write_params(c.params, st.params)
    for b, sample in enumerate(st.samples):
        c.sample[b] = [int(v) for v in sample]
    c.filled, c.fresh = bits_of(st.filled), bits_of(st.fresh)
    c.box_min, c.box_max = [int(v) for v in st.box_lo], [int(v) for v in st.box_hi]
    c.seen, c.radius, c.max_step, c.error = st.seen, st.radius, st.max_step, st.error
    c.max_model, c.calibrated = st.max_model, int(st.calibrated)


def assert_state_equals(c, st: on.OnlineState):
    """Every field of the C state equals the model's (calibrated: 0 or non-zero, a flag)."""
    got = on.OnlineState(
        radius=c.radius, max_step=c.max_step, max_model=c.max_model, params=params_of(c.params),
        samples=[tuple(c.sample[b]) for b in range(on.BINS)], filled=bins_of(c.filled), fresh=bins_of(c.fresh),
        box_lo=list(c.box_min), box_hi=list(c.box_max), seen=c.seen, error=c.error,
        calibrated=c.calibrated != 0)
    want = dataclasses.replace(st, samples=[tuple(int(v) for v in s) for s in st.samples],
                               box_lo=[int(v) for v in st.box_lo], box_hi=[int(v) for v in st.box_hi])
    assert got == want
    assert c.params.checksum == st.params.checksum


class Online:
    """A C online state in a buffer with a canary after it, and a report likewise."""

    def __init__(self, library):
        self.ffi, self.lib = library.ffi, library.lib
        self.buffer = StateBuffer(self.ffi, STATE)
        self.report_buffer = StateBuffer(self.ffi, REPORT)
        self.c, self.report = self.buffer.pointer, self.report_buffer.pointer

    def load(self, st: on.OnlineState):
        write_state(self.c, st)
        return self

    def add(self, raw) -> int:
        return self.lib.lc_cal3d_online_add(self.c, self.ffi.new("int16_t[3]", [int(v) for v in raw]))

    def refit(self) -> int:
        return self.lib.lc_cal3d_online_refit(self.c, self.report)

    def intact(self) -> bool:
        return self.buffer.canary_intact() and self.report_buffer.canary_intact()


@pytest.fixture
def online(library):
    return Online(library)


def assert_add_equals_model(online, st, raw):
    assert online.add(raw) == on.add_model(st, raw) == online.lib.lc_cal3d_online_due(online.c), raw
    assert online.intact()


def assert_refit_equals_model(online, st) -> on.OnlineReport:
    """One refit of the C state and of the model st (both holding the same state): status,
    every report field, the whole state and the canaries."""
    online.load(st)
    status = online.refit()
    rep = on.refit_model(st)
    r = online.report
    assert status == r.status == STATUS[rep.status]
    assert (r.bins, r.adopted, r.step, r.change, r.error_before, r.error_after) == \
        (rep.bins, rep.adopted, rep.step, rep.change, rep.error_before, rep.error_after)
    assert (r.fit.model, r.fit.samples, r.fit.covered, r.fit.directions, r.fit.fit_error, r.fit.field) == \
        (rep.fit.model, rep.fit.samples, rep.fit.covered, rep.fit.directions, rep.fit.fit_error, rep.fit.field)
    assert_state_equals(online.c, st)
    assert online.intact()
    return rep


# --- init ----------------------------------------------------------------------------------------

def test_init_gives_the_model_state_whatever_the_memory_held(library):
    """Accepted arguments (radius 1 and 16384, every model, max_step 0 and 65535): the
    model's initial state from memory of any content; refused ones (radius 0, 16385, every
    other model number): ERR_PARAMS and not a byte written."""
    ffi, lib = library.ffi, library.lib
    size = ffi.sizeof(STATE)
    for fill in (0x00, 0xA5, 0xFF):
        for radius, max_step, max_model in itertools.product((0, 1, 2, 16383, 16384, 16385, 65535), (0, 65535),
                                                             range(12)):
            memory = ffi.new("uint8_t[]", size + 64)
            ffi.memmove(memory, bytes([fill]) * (size + 64), size + 64)
            c = ffi.cast(f"{STATE} *", memory)
            want = on.init_model(radius, max_step, max_model)
            status = lib.lc_cal3d_online_init(c, radius, max_step, max_model)
            tail = bytes(ffi.buffer(memory + size, 64))
            assert tail == bytes([fill]) * 64
            if want is None:
                assert status == STATUS["ERR_PARAMS"]
                assert bytes(ffi.buffer(memory, size)) == bytes([fill]) * size
            else:
                assert status == STATUS["OK"], (radius, max_model)
                assert_state_equals(c, want)


# --- add -----------------------------------------------------------------------------------------

def calibrated_at(offset, **fields) -> on.OnlineState:
    """A state with a calibration adopted whose offset (Q8) is `offset`: add's centre is
    round(offset / 256), so v = raw - centre is known exactly."""
    st = on.init_model(RADIUS, 0, k3.ELLIPSOID10)
    return dataclasses.replace(st, params=dataclasses.replace(identity_params(), offset=tuple(offset)),
                               calibrated=True, seen=7, **fields)


def edge_vectors(m: int):
    """Every v with |v| largest exactly m on one axis (each sign) and the other two at the
    cell edges of that face (-m, -m/2, 0, m/2, m and one either side), ties of magnitude
    between axes included."""
    h = m // 2
    others = sorted({c for c in (-m, -m + 1, -h - 1, -h, -h + 1, -1, 0, 1, h - 1, h, h + 1, m - 1, m)
                     if abs(c) <= m})
    for face, sign in itertools.product(range(3), (1, -1)):
        for a, b in itertools.product(others, others):
            v = [0, 0, 0]
            v[face], v[(face + 1) % 3], v[(face + 2) % 3] = sign * m, a, b
            yield v


def test_add_bins_directions_on_the_cube_map_edges(online):
    """Directions on every cell edge of every face, on the edges between faces (equal
    magnitudes: the first axis wins), at full scale and at small magnitudes, and the zero
    vector (no bin): bin, sample, box, counter and the due flag equal the model's."""
    st = calibrated_at((0, 0, 0), fresh=set(range(10)))
    online.load(st)
    for m in (1, 2, 3, 4, 5, 7, 8, 9, 1000, 32767):
        for v in edge_vectors(m):
            st.filled = set(range(30, 52)) if m % 2 else set()       # 22 + the new bin: due either side of 24
            online.c.filled = bits_of(st.filled)
            assert_add_equals_model(online, st, v)
            assert bins_of(online.c.filled) == st.filled and list(online.c.box_min) == st.box_lo, v
            assert list(online.c.box_max) == st.box_hi and online.c.seen == st.seen, v
    for v in ([0, 0, 0], [-32768, 5, -32768], [-32768, -32768, -32768], [32767, -32768, 0]):
        assert_add_equals_model(online, st, v)
    assert_state_equals(online.c, st)


@pytest.mark.parametrize("offset", [(128, -128, 383), (127, -127, -129), (129, -129, 384), (-(1 << 23), 1 << 23, 0),
                                    ((1 << 23) - 128, -(1 << 23) + 128, -385)])
def test_add_centres_on_the_rounded_offset(online, offset):
    """After an adoption the bins are of raw - round(offset / 256) (ties up): offsets on a
    tie, one either side, at the +-2^23 limit; raws on the cell edges about that centre."""
    st = calibrated_at(offset)
    online.load(st)
    centre = [(o + 128) >> 8 for o in offset]
    for m in (1, 2, 4, 5, 6000):
        for v in edge_vectors(m):
            raw = np.clip(np.array(v) + centre, -32768, 32767)
            st.filled, st.fresh = set(), set()
            online.c.filled = online.c.fresh = [0, 0, 0]
            assert_add_equals_model(online, st, raw)
            assert bins_of(online.c.filled) == st.filled, (raw, offset)
    assert_state_equals(online.c, st)


def test_add_centres_on_the_box_before_an_adoption(online):
    """Before an adoption the centre is box_min + (box_max - box_min) / 2 (truncated): boxes
    of odd and even spans, negative and at the int16 edges, then samples that widen them."""
    rng = np.random.default_rng(5)
    boxes = [((-3, -2, -32768), (4, 5, 32767)), ((-32768, 0, 7), (-32767, 1, 8)), ((10, -10, 0), (13, -7, 0)),
             ((-32768, -32768, -32768), (32767, 32767, 32767))]
    for lo, hi in boxes:
        st = dataclasses.replace(on.init_model(RADIUS, 0, k3.SPHERE), box_lo=list(lo), box_hi=list(hi), seen=3)
        online.load(st)
        centre = [a + int((b - a) / 2) for a, b in zip(lo, hi)]
        for v in itertools.chain(edge_vectors(1), edge_vectors(2), rng.integers(-3, 4, (40, 3))):
            raw = np.clip(np.array(v) + centre, -32768, 32767)
            assert_add_equals_model(online, st, raw)
        for raw in rng.integers(-32768, 32768, (60, 3)):
            assert_add_equals_model(online, st, raw)
        assert_state_equals(online.c, st)


def test_add_restarts_the_box_only_at_the_first_sample(online):
    """seen == 0 (init's state, or a corrupted box): the first sample is the whole box; at
    seen 1 the box only widens."""
    for seen in (0, 1, 2):
        st = dataclasses.replace(on.init_model(RADIUS, 0, k3.ELLIPSOID7), box_lo=[-500, 300, -2],
                                 box_hi=[-400, 900, 2], seen=seen)
        online.load(st)
        for raw in ([-100, -100, 5], [-32768, 32767, 0], [3, 3, 3]):
            assert_add_equals_model(online, st, raw)
        assert_state_equals(online.c, st)


def test_seen_saturates(online):
    """The counter stops at 2^32 - 1: a state one short of it and at it keeps counting to
    it and stays, so the box is not restarted as at a first sample."""
    for seen in (0xFFFFFFFD, 0xFFFFFFFE, 0xFFFFFFFF):
        st = dataclasses.replace(on.init_model(RADIUS, 0, k3.ELLIPSOID10), box_lo=[-50, -60, -70],
                                 box_hi=[50, 60, 70], seen=seen)
        online.load(st)
        for raw in ([1000, -20, 3], [-9, 2000, 1], [4, -5, -3000]):
            assert_add_equals_model(online, st, raw)
            assert online.c.seen == st.seen
        assert_state_equals(online.c, st)


def test_due_at_its_thresholds(online):
    """A refit is due from 16 fresh bins among at least 24 filled: 15, 16, 17 fresh against
    23, 24, 25 filled, the bins in each of the three words; due() and add() say the same."""
    rng = np.random.default_rng(3)
    for fresh_n, filled_n in itertools.product((0, 15, 16, 17, 96), (0, 23, 24, 25, 96)):
        for first in (range(0, 96), range(64, 96), range(95, -1, -1)):     # the bins filled first
            order = list(first) + [b for b in range(96) if b not in first]
            filled = set(order[:filled_n])
            fresh = set(rng.permutation(96)[:fresh_n].tolist())
            st = dataclasses.replace(calibrated_at((0, 0, 0)), filled=filled, fresh=fresh)
            online.load(st)
            assert online.lib.lc_cal3d_online_due(online.c) == on.due_model(st), (fresh_n, filled_n)
            assert_add_equals_model(online, st, [0, 0, 0])          # no bin: the flag of the same counts
            assert_state_equals(online.c, st)


# --- refit ---------------------------------------------------------------------------------------

def ellipsoid(n: int, seed: int, centre=(300, -200, 100), radii=(6000, 5500, 6500)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    return np.round(np.array(centre) + d * np.array(radii)).astype(int)


@pytest.fixture(scope="module")
def full_buffer() -> on.OnlineState:
    """The model's state after 1500 samples of an ellipsoid (every bin filled), refit not yet run."""
    st = on.init_model(RADIUS, 0, k3.ELLIPSOID10)
    for p in ellipsoid(1500, 1):
        on.add_model(st, p)
    assert len(st.filled) == on.BINS
    return st


def copy_state(st: on.OnlineState, **fields) -> on.OnlineState:
    fields = {"filled": set(st.filled), "fresh": set(st.fresh), "samples": list(st.samples),
              "box_lo": list(st.box_lo), "box_hi": list(st.box_hi), **fields}
    return dataclasses.replace(st, **fields)


def model_fit(st: on.OnlineState, model: int) -> tuple:
    status, params, _ = k3.finish_model(k3.accumulate3d(on.buffered(st)), model, st.radius)
    return status, params


@pytest.mark.parametrize("max_model", [k3.SPHERE, k3.ELLIPSOID7, k3.ELLIPSOID10])
def test_refit_at_each_models_bin_count(online, full_buffer, max_model):
    """One bin short of a model's need (24, 40, 56 filled bins), at it and one beyond: the
    largest model the count and max_model allow is the one fitted. Each count one short is
    a buffer the model it lacks would fit (checked), so only the count refuses it."""
    needs = {k3.SPHERE: 24, k3.ELLIPSOID7: 40, k3.ELLIPSOID10: 56}
    rng = np.random.default_rng(max_model)
    for model, need in needs.items():
        for n in (need - 1, need, need + 1):
            keep = set(rng.permutation(on.BINS)[:n].tolist())
            st = copy_state(full_buffer, filled=keep, fresh=set(keep), max_model=max_model)
            if n == need - 1:
                assert model_fit(st, model)[0] == "OK"
            rep = assert_refit_equals_model(online, st)
            assert rep.bins == n


def prior_params(fit: CalParams, shift: int, delta=(0, 0, 0)) -> CalParams:
    """fit's matrix expressed at `shift` (entries rounded, saturated to int16; shifts
    16.. are read modulo 16 by the correction, so their entries are those of shift & 15),
    its offset moved by delta (Q8)."""
    scale = 2.0 ** (fit.shift - (shift & 15))
    matrix = tuple(int(np.clip(np.floor(e * scale + 0.5), -32768, 32767)) for e in fit.matrix)
    offset = tuple(o + d for o, d in zip(fit.offset, delta))
    return dataclasses.replace(fit, shift=shift, matrix=matrix, offset=offset)


def calibrated_buffer(full_buffer, prior: CalParams, max_step: int, error: int = 1000) -> on.OnlineState:
    return copy_state(full_buffer, params=prior, calibrated=True, max_step=max_step, error=error)


def step_changes(st: on.OnlineState, fit: CalParams, steps=on.BLEND_STEPS + 2) -> list[int]:
    """The change of every blend step j = 1.. of the model (index j - 1)."""
    samples = on.buffered(st)
    return [on.max_change(st.params, on.blend(st.params, fit, j), samples) for j in range(1, steps + 1)]


def test_refit_at_the_step_limit(online, full_buffer):
    """A calibration whose offset is off by (800, -600, 1200) counts (a change of about
    2000 output counts): max_step 0 (no limit), exactly the change, one either side; exactly the change
    of each blend step j = 1..8 and one below it; below the change of step 8 (no step is
    small enough: nothing adopted), at the change of step 9 and 10 (which the refit must
    not try)."""
    fit = model_fit(full_buffer, k3.ELLIPSOID10)[1]
    prior = prior_params(fit, fit.shift, (800 * 256, -600 * 256, 1200 * 256))
    st = calibrated_buffer(full_buffer, prior, 0)
    change = on.max_change(prior, fit, on.buffered(st))
    steps = step_changes(st, fit)
    assert change > steps[0] > steps[7] > steps[9] > 0, (change, steps)     # distinct limits
    limits = {0, change - 1, change, change + 1, steps[7] - 1, steps[8], steps[9]}
    limits |= {s + d for s in steps[:8] for d in (-1, 0)}
    adopted = set()
    for max_step in sorted(limits):
        rep = assert_refit_equals_model(online, calibrated_buffer(full_buffer, prior, max_step))
        adopted.add((rep.adopted, rep.step))
    assert {(1, 0), (2, 1), (2, 8), (0, 0)} <= adopted, adopted


@pytest.mark.parametrize("shift", list(range(0, 18)))
def test_refit_blends_calibrations_at_every_shift(online, full_buffer, shift):
    """The adopted calibration's matrix at every shift 0..15 (and 16, 17, read modulo 16),
    against fits at shift 0 (radius 3000, gains below 1), 1 (radius 8192) and 2 (radius
    16384), so the blend expresses one side at the other's shift by every difference 0..15,
    either side the larger: step limits that force blend steps (the priors below the fit's
    shift saturate, so their change is large), and then no limit."""
    for radius, fit_shift in ((3000, 0), (RADIUS, 1), (16384, 2)):
        buffer = copy_state(full_buffer, radius=radius)
        fit = model_fit(buffer, k3.ELLIPSOID10)[1]
        assert fit.shift == fit_shift
        prior = prior_params(fit, shift, (2000, -1000, 3000))
        for max_step in (1, 100, 1000, 0):
            st = copy_state(calibrated_buffer(full_buffer, prior, max_step), radius=radius)
            assert_refit_equals_model(online, st)


def test_a_step_takes_the_fits_words_not_the_adopted_ones(online, full_buffer):
    """A blend step is the fit's struct with blended offsets and matrix: a corrupted
    adopted calibration's version, method and reserved words are not carried over."""
    fit = model_fit(full_buffer, k3.ELLIPSOID10)[1]
    prior = dataclasses.replace(prior_params(fit, fit.shift, (2000, -1000, 3000)), version=7, method=5,
                                reserved=0x7FFF)
    rep = assert_refit_equals_model(online, calibrated_buffer(full_buffer, prior, 2))
    assert rep.adopted == 2


def test_refit_keeps_a_calibration_of_equal_error(online, full_buffer):
    """The adopted calibration is the fit itself: the candidate's error equals it, so it is
    not adopted (adoption needs a lower error); with a limit too, and after a blend."""
    fit = model_fit(full_buffer, k3.ELLIPSOID10)[1]
    for max_step in (0, 1, 65535):
        rep = assert_refit_equals_model(online, calibrated_buffer(full_buffer, fit, max_step))
        assert rep.adopted == 0 and rep.error_after == rep.error_before


def test_refit_at_the_smallest_and_largest_radius(online, full_buffer):
    """radius 1 (every corrected sample rounds to a vector of magnitude 1: an error of exactly
    0, checked) and 16384, from the uncalibrated state and over an adopted calibration."""
    for radius in (1, 2, 16384):
        st = copy_state(full_buffer, radius=radius)
        rep = assert_refit_equals_model(online, st)
        assert rep.adopted == 1 and (rep.error_after == 0) == (radius == 1)
        prior = prior_params(st.params, st.params.shift, (5000, 0, -5000))
        for max_step in (0, 1):
            assert_refit_equals_model(online, copy_state(calibrated_buffer(full_buffer, prior, max_step),
                                                         radius=radius))


@pytest.mark.parametrize("keep, radius, zeros, want", [
    (list(range(0, on.BINS, 3)), 1, 18, 49152),
    ([b for b in range(on.BINS) if b % 4 != 3] + [3, 7], 24, 65, 65209)])
def test_error_exactly_at_a_rounding_edge(online, full_buffer, keep, radius, zeros, want):
    """An adopted calibration whose error on the buffer sits exactly where the Q16 scale
    2^32 matters: its gain 2^-15 on each axis and its x offset placed so that `zeros` of the
    buffered samples correct to (0, 0, 0) (deviation -radius) and the others to (1, 0, 0)
    (deviation 1 - radius). 32 samples at radius 1, 18 zeros: ratio 18/32 2^32 = (3 2^14)^2,
    error 49152 exactly (a scale of 2^32 - 1 gives 49151); 74 samples at radius 24, 65
    zeros: a ratio just below 65210^2 (a scale of 2^32 + 1 reaches it). The report's
    error_before equals the model's."""
    st = copy_state(full_buffer, radius=radius, filled=set(keep), fresh=set(keep))
    assert model_fit(st, k3.ELLIPSOID10 if len(keep) >= 56 else k3.SPHERE)[0] == "OK"
    xs = sorted(full_buffer.samples[b][0] for b in keep)
    assert xs[zeros - 1] < xs[zeros]
    c0 = xs[zeros] - 16384                      # C_x = round((x - c0) / 32768): 1 from xs[zeros] up
    prior = CalParams(shift=0, method=0, offset=(256 * c0, 0, 0), matrix=(1, 0, 0, 0, 1, 0, 0, 0, 1))
    rep = assert_refit_equals_model(online, calibrated_buffer(st, prior, 0))
    assert rep.error_before == want


def test_error_of_a_calibration_that_saturates_at_radius_1(online, full_buffer):
    """At radius 1 an adopted calibration that drives every output to the int16 edge has a
    mean squared deviation near 3 2^30: the error's quotient (times 2^32) leaves int64, and
    the error is ERROR_NONE (65535), not a wrapped or zero value."""
    prior = CalParams(shift=15, method=0, offset=(-(1 << 23), 1 << 23, -(1 << 23)),
                      matrix=(32767, 0, 0, 0, -32768, 0, 0, 0, 32767))
    st = calibrated_buffer(copy_state(full_buffer, radius=1), prior, 0)
    rep = assert_refit_equals_model(online, st)
    assert rep.error_before == on.ERROR_NONE and rep.adopted == 1


def test_change_is_the_largest_over_every_bin(online, full_buffer):
    """The change is the largest over the buffer: bin 0's and bin 95's sample moved twice as
    far out as the others, and the adopted calibration's gain 3 % off the fit's: the largest
    change is at that sample (checked), and it is the report's."""
    for far in (0, 95):
        st = copy_state(full_buffer)
        centre = np.array([300, -200, 100])
        st.samples[far] = tuple(int(v) for v in centre + 2 * (np.array(st.samples[far]) - centre))
        fit = model_fit(st, k3.ELLIPSOID10)[1]
        prior = dataclasses.replace(fit, matrix=tuple(int(round(e * 1.03)) for e in fit.matrix))
        others = [st.samples[b] for b in range(on.BINS) if b != far]
        assert on.max_change(prior, fit, [st.samples[far]]) > on.max_change(prior, fit, others)
        for max_step in (0, 1):
            assert_refit_equals_model(online, calibrated_buffer(st, prior, max_step))

