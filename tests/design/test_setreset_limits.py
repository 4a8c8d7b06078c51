"""The set/reset kernel (libcompass/src/lc_setreset.c) at its limits, bit for bit against
the model (design/setreset.py): states whose estimate lies exactly at the corrupted-state
bound +-2^29 and one beyond (the update's restart, the correction's clamp), the saturating
pair counter at its end, and the memory it writes (a canary after each output array and
after the state struct; init gives the model's initial state whatever the memory held).

Random int32 states (tests/design/test_setreset.py) almost never land on the bound itself,
and a correction after a corrupted state needs a sample before the next pair: these draw
exactly there (the mutation run's survivors, docs/mutation.md)."""
from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from compassgen.design.setreset import (ESTIMATE_LIMIT, PAIRS_MAX, correct_model, init_model, offset_model,
                                        update_model)
from compassgen.verify.c_struct import StateBuffer

pytestmark = pytest.mark.kernel("setreset")

EDGES = [-32768, -32767, -1, 0, 1, 32766, 32767]
LIMIT_ESTIMATES = [ESTIMATE_LIMIT + d for d in (-1, 0, 1, 2)] + [-ESTIMATE_LIMIT + d for d in (-2, -1, 0, 1)] \
    + [2**30, -(2**30), 2**31 - 1, -(2**31)]
POLARITIES = [0, 1, 2, 3, 254, 255]      # only bit 0 chooses set (0) or reset (1)


@pytest.fixture(scope="module")
def sr(library):
    return library["setreset"]


def _set_state(sr, offsets, pairs):
    """The C state and its model, both holding (offsets, pairs)."""
    sr.reset()
    for i, v in enumerate(offsets):
        sr.state.offset[i] = v
    sr.state.pairs = pairs
    return dataclasses.replace(init_model(), offset_q=list(offsets), pairs=pairs)


def _states():
    """Each limit estimate on each axis in turn (the other axes holding other limits), with
    a counter at 0, 1 or its end."""
    n = len(LIMIT_ESTIMATES)
    for j, pairs in itertools.product(range(n), (0, 1, PAIRS_MAX)):
        yield [LIMIT_ESTIMATES[j], LIMIT_ESTIMATES[(j + 5) % n], LIMIT_ESTIMATES[(j + 9) % n]], pairs


def test_correction_and_offset_of_a_state_at_the_estimate_bound(sr):
    """The correction clamps the estimate to +-2^29 before subtracting: for estimates at,
    inside and beyond the bound, every edge sample, every polarity: the model."""
    raws = np.array([[a, b, c] for a, b, c in zip(EDGES, EDGES[::-1], EDGES[3:] + EDGES[:3])] +
                    [[e, e, e] for e in EDGES], np.int16)
    for offsets, pairs in _states():
        state = _set_state(sr, offsets, pairs)
        assert np.array_equal(sr.offset(), offset_model(state)), offsets
        for polarity in POLARITIES:
            assert np.array_equal(sr.correct(raws, polarity), correct_model(state, raws, polarity)), \
                (offsets, polarity)


def test_update_of_a_state_at_the_estimate_bound(sr, designs):
    """At +-2^29 the estimate is valid and continues; one beyond it restarts from the pair:
    three pairs on, fields, estimates and counter equal the model's."""
    design = designs["setreset"]
    pairs_in = [([32767, -32768, 5], [32767, -32768, -5]), ([0, 1, -1], [100, -100, 3]),
                ([-32768, 32767, 0], [-32768, 32767, 0])]
    for offsets, pairs in _states():
        state = _set_state(sr, offsets, pairs)
        for s, r in pairs_in:
            assert np.array_equal(sr.update(s, r), update_model(design, state, s, r))
            assert list(sr.state.offset) == state.offset_q and sr.state.pairs == state.pairs, (offsets, pairs)


def test_pair_counter_saturates(sr, designs):
    """A counter one short of its end and at it: it stays at 0xFFFFFFFF, so no later pair is
    taken for a first one (which would restart the estimate)."""
    design = designs["setreset"]
    for start in (PAIRS_MAX - 1, PAIRS_MAX):
        state = _set_state(sr, [1000 << 14, -(2000 << 14), 0], start)
        for s, r in [([4000, -4000, 10], [2000, -6000, 30])] * 3:
            assert np.array_equal(sr.update(s, r), update_model(design, state, s, r))
            assert list(sr.state.offset) == state.offset_q and sr.state.pairs == state.pairs == PAIRS_MAX


def _tail_intact(ffi, array, n: int) -> bool:
    tail = bytes(ffi.buffer(array + n, ffi.sizeof(array) - 2 * n))
    return tail == b"\xa5" * len(tail)


def test_writes_only_its_outputs_and_state(sr, library, designs):
    """split, init, update, offset and correct: nothing past the three outputs of each array
    (inputs followed by other values) or past the state struct; the outputs are the model's."""
    ffi, lib, c, design = library.ffi, library.lib, sr.manifest["c"], designs["setreset"]

    def function(key):
        return getattr(lib, c[key].split("(")[0].split()[-1])

    def array(values=()):
        a = ffi.new("int16_t[]", 3 + 8)
        ffi.memmove(a, b"\xa5" * ffi.sizeof(a), ffi.sizeof(a))
        for i, v in enumerate(values):
            a[i] = v
        return a

    state_buffer = StateBuffer(ffi, c["state_type"])
    function("init")(state_buffer.pointer)
    assert state_buffer.canary_intact(), "init wrote past the state"
    model = init_model()
    for s, r in [([1200, -3100, 250], [-800, 2900, 50]), ([32767, -32768, 0], [-32768, 32767, 7])]:
        field, offset = array(), array()
        function("split")(array(s), array(r), field, offset)
        assert _tail_intact(ffi, field, 3) and _tail_intact(ffi, offset, 3), "split wrote past its outputs"
        field = array()
        function("update")(state_buffer.pointer, array(s), array(r), field)
        want = update_model(design, model, s, r)
        assert _tail_intact(ffi, field, 3) and state_buffer.canary_intact(), "update wrote past its outputs"
        assert list(field[0:3]) == list(want)
        assert list(state_buffer.pointer.offset) == model.offset_q and state_buffer.pointer.pairs == model.pairs
        out = array()
        function("offset")(state_buffer.pointer, out)
        assert _tail_intact(ffi, out, 3) and list(out[0:3]) == list(offset_model(model))
        for polarity in (0, 1):
            out = array()
            function("correct")(state_buffer.pointer, array([100, -100, 0]), polarity, out)
            assert _tail_intact(ffi, out, 3) and list(out[0:3]) == list(correct_model(model, [100, -100, 0], polarity))


def test_init_gives_the_model_state_whatever_the_memory_held(sr, library):
    """init on a struct filled with 0x00, 0xA5 or 0xFF: the model's initial state (no
    estimate, no pair), nothing written past it."""
    ffi, c = library.ffi, sr.manifest["c"]
    init = getattr(library.lib, c["init"].split("(")[0].split()[-1])
    want = init_model()
    for pattern in (0x00, 0xA5, 0xFF):
        buffer = StateBuffer(ffi, c["state_type"])
        ffi.memmove(buffer.raw, bytes([pattern]) * buffer.size, buffer.size)
        init(buffer.pointer)
        assert list(buffer.pointer.offset) == want.offset_q and buffer.pointer.pairs == want.pairs, pattern
        assert buffer.canary_intact(), pattern
