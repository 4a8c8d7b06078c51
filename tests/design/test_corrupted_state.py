"""Corrupted states and memory bounds of the generated filters (docs/bad-input.md).

The smoothing filters guard their state: a head, count or running sum no run from init
can give makes the filter restart its window (the mean: its block). The manifest names
each guard and its bound (kernels.<kind>.thresholds: head, count, sum). For every guard:

* one step beyond the bound (and far beyond): the window restarts, so the outputs are
  those of the filter from its initial state; the mean keeps the output it holds (and
  whether a first block is done), so until the new block completes it outputs that held
  value, or while no block was ever done the running mean as from init;
* exactly at the bound, in a state a real history reaches (a full window, the last head,
  a sum of full-scale samples): nothing restarts, the outputs continue that history.

The FIR takes a head >= TAPS (only a corrupted state) as head 0. Then, for every kernel
with a state (filters, compass, calibration fits) and every block function: nothing is
written outside the state struct or the output array (a canary after each), the behaviour
the sanitizer run also checks, here seen by the outputs themselves.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from compassgen.bindings.api import c_function_name
from compassgen.design import fixedpoint as fx
from compassgen.design.smoothing import smoothing_oracle
from compassgen.kernels import FAMILIES
from tests.helpers import ctools
from compassgen.verify.c_struct import StateBuffer

MANIFEST = json.loads((ctools.LIBCOMPASS / "manifest.json").read_text()) if ctools.sources() else {"kernels": {}}
FILTERS = [k for k, e in MANIFEST["kernels"].items() if {"state_type", "step", "process"} <= set(e["c"])]
# The guards whose documented outcome is a restart (the manifest's rule says so).
RESTARTS = [(k, g) for k in FILTERS for g, item in MANIFEST["kernels"][k].get("thresholds", {}).items()
            if "restarts" in item["rule"]]
# The kinds that work in blocks: a restart begins a new block, the output held meanwhile.
BLOCKS = {k for k, g in RESTARTS if "restarts the block" in MANIFEST["kernels"][k]["thresholds"][g]["rule"]}
RNG_SEED = 19
# The fields a restart sets as init does (the others - a held output, the window's old
# samples - it leaves: nothing reads them before they are written again).
RESTARTED_FIELDS = {"head", "count", "pos", "sum"}


def marked(cases):
    """Each case a behavioural test of its kernel (the first value): the mutation subset."""
    return [pytest.param(*case, marks=pytest.mark.kernel(case[0])) for case in cases]


class RawFilter:
    """A filter kernel called through cffi on a state buffer of our own (fields settable)."""

    def __init__(self, library, library_dir, kind: str):
        self.entry = library.manifest["kernels"][kind]
        c = self.entry["c"]
        self.ffi, self.lib = library.ffi, library.lib
        self.header = (library_dir / "include" / c["header"]).read_text()
        self.type = c["state_type"]
        self.init, self.step = getattr(self.lib, c_function_name(c["init"])), getattr(self.lib, c_function_name(c["step"]))
        self.block = getattr(self.lib, c_function_name(c["process"]))

    def state(self, history=()) -> StateBuffer:
        buffer = StateBuffer(self.ffi, self.type, self.header)
        self.init(buffer.pointer)
        if len(history):
            self.process(buffer, history)
        return buffer

    def process(self, buffer: StateBuffer, x) -> np.ndarray:
        x = np.ascontiguousarray(x, dtype=np.int16)
        out = self.ffi.new("int16_t[]", len(x) + 8)
        self.ffi.memmove(out, b"\x5a" * (2 * (len(x) + 8)), 2 * (len(x) + 8))
        self.block(buffer.pointer, self.ffi.from_buffer("int16_t[]", x), out, len(x))
        result = np.frombuffer(self.ffi.buffer(out), dtype=np.int16).copy()
        assert np.all(result[len(x):] == 0x5A5A), "process wrote past its output array"
        return result[:len(x)]


@pytest.fixture(scope="module")
def raw(library, library_dir):
    """The filters of the library under test (a mutation run's library may hold fewer)."""
    return {kind: RawFilter(library, library_dir, kind) for kind in FILTERS if kind in library.manifest["kernels"]}


def _design(designs, kind):
    return designs.kernels[kind]


def _signal(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.concatenate([rng.integers(-32768, 32768, 3 * n), np.full(n, 32767), np.full(n, -32768),
                           rng.integers(-300, 300, 2 * n)]).astype(np.int16)


def _corrupt_values(kind: str, guard: str, bounds: list[int], field_dtype) -> list[int]:
    """Field values one step and far beyond the guard's bound (all the field's type holds)."""
    top = int(np.iinfo(field_dtype).max)
    if guard == "sum":
        low, high = bounds
        return [high + 1, high + 2, int(np.iinfo(field_dtype).max), low - 1, low - 2, int(np.iinfo(field_dtype).min)]
    first = bounds[0] if (guard in ("head", "pos") or kind in BLOCKS) else bounds[0] + 1  # head >= N, pos >= 2N
    return [first, first + 1, top]


def _restarted(kind: str, design, state_fields, x) -> np.ndarray:
    """The documented outcome of a restart: the filter as from its initial state; the mean
    holds its held output until the new block completes, if a block was ever done."""
    expected = smoothing_oracle(design, x)
    if kind in BLOCKS and int(state_fields["first_done"]) != 0:
        expected[:design.window - 1] = int(state_fields["held"])
    return expected


@pytest.mark.parametrize("kind,guard", marked(RESTARTS))
def test_a_state_beyond_a_guard_restarts_exactly(designs, library, raw, kind, guard):
    filt = raw[kind]
    bounds = library.manifest["kernels"][kind]["thresholds"][guard]["values"]
    design = _design(designs, kind)
    x = _signal(design.window, 7)
    for history_seed in (1, 2):
        for done in ((0, 1) if kind in BLOCKS else (None,)):
            history = _signal(design.window, history_seed)[: 3 * design.window + history_seed]
            field_dtype = filt.state().fields.dtype[guard].base
            for value in _corrupt_values(kind, guard, bounds, field_dtype):
                state = filt.state(history)
                fields = state.fields
                fields[guard] = value
                if done is not None:
                    fields["first_done"] = done
                expected = _restarted(kind, design, fields, x)
                for k in (1, design.window - 1, len(x)):
                    state = filt.state(history)
                    state.fields[guard] = value
                    if done is not None:
                        state.fields["first_done"] = done
                    got = filt.process(state, x[:k])
                    assert np.array_equal(got, expected[:k]), (kind, guard, value, done, k)
                    assert state.canary_intact()
                    # a restart is the initial state's window: its position and counters too
                    fresh = filt.state(x[:k])
                    for name in RESTARTED_FIELDS & set(fresh.fields.dtype.names):
                        assert int(state.fields[name]) == int(fresh.fields[name]), (kind, guard, value, k, name)


def _at_bound_histories(kind: str, guard: str, n: int, bounds: list[int]) -> list[np.ndarray]:
    """Histories after which the guarded field is exactly at its bound (a reachable state)."""
    rng = np.random.default_rng(RNG_SEED)
    if guard == "sum":
        return [np.full(n if kind not in BLOCKS else n - 1, 32767, np.int16),
                np.full(n if kind not in BLOCKS else n - 1, -32768, np.int16),
                np.r_[rng.integers(-32768, 32768, 2 * n), np.full(n, 32767)].astype(np.int16)]
    # head == N - 1 after k N + N - 1 samples; the largest count: N - 1 for the mean (its
    # block count after k N + N - 1 samples), N for a full window
    if guard == "pos":                                    # pos == 2N - 1 after k N + N - 1 samples, k >= 1
        return [rng.integers(-32768, 32768, k * n + n - 1).astype(np.int16) for k in (1, 2, 3)]
    lengths = [k * n + n - 1 for k in (0, 1, 2)] if guard == "head" or kind in BLOCKS else [n, 2 * n + 1, 5 * n]
    return [rng.integers(-32768, 32768, length).astype(np.int16) for length in lengths]


# A block kind's sum bound is no state a history reaches (N - 1 samples at most are in
# its sum): test_mean_block_at_the_sum_bound_completes.
AT_BOUND = [(k, g) for k, g in RESTARTS if not (k in BLOCKS and g == "sum")]


@pytest.mark.parametrize("kind,guard", marked(AT_BOUND))
def test_a_state_at_a_guard_continues(designs, library, raw, kind, guard):
    """At the bound (a state a history reaches) nothing restarts: the outputs continue the history."""
    design = _design(designs, kind)
    n = design.window
    bounds = library.manifest["kernels"][kind]["thresholds"][guard]["values"]
    x = _signal(n, 11)
    for history in _at_bound_histories(kind, guard, n, bounds):
        state = raw[kind].state(history)
        field = int(state.fields[guard])
        if guard == "sum":
            assert field in bounds, (kind, field, bounds)
        elif guard in ("head", "pos"):
            assert field == bounds[0] - 1
        else:
            assert field == (bounds[0] - 1 if kind in BLOCKS else bounds[0])
        got = raw[kind].process(state, x)
        assert np.array_equal(got, smoothing_oracle(design, np.r_[history, x])[len(history):]), (kind, guard)


@pytest.mark.kernel("mean")
def test_mean_block_at_the_sum_bound_completes(designs, library, raw):
    """The mean's sum bound with count N - 1 (a corrupted state the guard lets through, as
    every state inside it): the block completes with that sum, sat16(mean_round(sum + x, N)).
    Only sums the rounding division is defined for (>= -32768 N, see docs/bad-input.md: a
    sum inside the bound but beyond what count samples give is not detected)."""
    design = _design(designs, "mean")
    n = design.window
    low, high = library.manifest["kernels"]["mean"]["thresholds"]["sum"]["values"]
    cases = [(total, x0) for total in (high, high - 1) for x0 in (-32768, -1, 0, 1, 32767)]
    cases += [(total, x0) for total in (low, low + 1) for x0 in (0, 1, 32767)]
    for total, x0 in cases:
        state = raw["mean"].state()
        fields = state.fields
        fields["sum"], fields["count"], fields["first_done"], fields["held"] = total, n - 1, 1, 77
        x = np.r_[x0, _signal(n, 3)].astype(np.int16)
        got = raw["mean"].process(state, x)
        first = int(fx.saturate16(fx.mean_round(total + x0, n)))
        assert got[0] == first, (total, x0)
        following = smoothing_oracle(design, x[1:])
        following[:n - 1] = first
        assert np.array_equal(got[1:], following)


@pytest.mark.kernel("fir")
def test_fir_head_beyond_taps_is_head_zero(library, raw):
    """lc_fir.c: a head >= TAPS (only a corrupted state) is taken as head 0, whatever the
    delay line holds: the same outputs as the same state with head 0."""
    fir = raw["fir"]
    taps = library.manifest["kernels"]["fir"]["thresholds"]["head"]["values"][0]
    rng = np.random.default_rng(RNG_SEED)
    x = rng.integers(-32768, 32768, 5 * taps).astype(np.int16)
    top = int(np.iinfo(fir.state().fields.dtype["head"]).max)
    for history_length in (taps + 3, 3 * taps):
        history = rng.integers(-32768, 32768, history_length).astype(np.int16)
        reference = fir.state(history)
        reference.fields["head"] = 0
        expected = fir.process(reference, x)
        for head in (taps, taps + 1, 2 * taps, top):
            state = fir.state(history)
            state.fields["head"] = head
            assert np.array_equal(fir.process(state, x), expected), head
            assert state.canary_intact()
        for head in range(1, taps):                          # a valid head is not head 0
            state = fir.state(history)
            state.fields["head"] = head
            assert not np.array_equal(fir.process(state, x[:taps]), expected[:taps]), head


@pytest.mark.parametrize("kind", marked([(k,) for k in FILTERS]))
def test_filters_write_only_their_state_and_outputs(designs, library, raw, kind):
    """init, step and process of every block size: the canary after the state and after
    the output array stay intact, and the outputs are the oracle's."""
    filt = raw[kind]
    x = _signal(16, 5)
    for block in (1, 2, 3, 7, len(x)):
        state = filt.state()
        assert state.canary_intact(), "init wrote past the state"
        outs = [filt.process(state, x[i:i + block]) for i in range(0, len(x), block)]
        assert state.canary_intact(), f"process wrote past the state (blocks of {block})"
        assert np.array_equal(np.concatenate(outs), filt_oracle(designs, kind, x))
    state = filt.state()
    stepped = [int(filt.step(state.pointer, int(v))) for v in x]
    assert state.canary_intact(), "step wrote past the state"
    assert np.array_equal(stepped, filt_oracle(designs, kind, x))


def filt_oracle(designs, kind, x):
    return FAMILIES[kind].oracle(designs.kernels[kind], x)


@pytest.mark.parametrize("kind", marked([(k,) for k in FILTERS]))
def test_init_gives_the_zero_state_whatever_the_memory_held(raw, kind):
    """init resets every field (the header's zero / initial empty state: no history, no
    count, no sum) whatever the struct held before; only a `reserved` field is not ours."""
    for pattern in (0x00, 0xA5, 0xFF):
        state = StateBuffer(raw[kind].ffi, raw[kind].type, raw[kind].header)
        raw[kind].ffi.memmove(state.raw, bytes([pattern]) * state.size, state.size)
        raw[kind].init(state.pointer)
        fields = state.fields
        for name in fields.dtype.names:
            if name != "reserved":
                assert np.all(fields[name] == 0), (kind, name, pattern)


def _valid(kind: str, fields, thresholds: dict) -> bool:
    """Whether a state passes every guard of its kernel (no restart on the next sample)."""
    ok = True
    for guard, item in thresholds.items():
        values = item["values"]
        if guard == "sum":
            ok &= values[0] <= int(fields["sum"]) <= values[1]
        elif guard in ("head", "pos"):
            ok &= int(fields[guard]) < values[0]
        elif guard == "count":
            ok &= int(fields["count"]) < values[0] if kind in BLOCKS else int(fields["count"]) <= values[0]
    return ok


@pytest.mark.parametrize("kind", marked([(k,) for k, _ in dict.fromkeys(RESTARTS)]))
def test_no_run_from_init_reaches_a_guarded_state(raw, library, kind):
    """The guards are for corrupted states only ("only a corrupted state gets here"): after
    every sample of full-scale, random and constant runs the state passes every guard."""
    thresholds = {g: v for g, v in library.manifest["kernels"][kind]["thresholds"].items() if (kind, g) in RESTARTS}
    x = np.r_[_signal(16, 13), np.full(40, 32767), np.full(40, -32768)].astype(np.int16)
    state = raw[kind].state()
    for i, v in enumerate(x):
        raw[kind].step(state.pointer, int(v))
        assert _valid(kind, state.fields, thresholds), (kind, i, state.fields)


# --- the other kernels' arrays and structs ---------------------------------------------------

def _pattern_array(ffi, ctype: str, n: int, extra: int = 8):
    """An array of n + extra elements, every byte 0xA5."""
    array = ffi.new(f"{ctype}[]", n + extra)
    ffi.memmove(array, b"\xa5" * ffi.sizeof(array), ffi.sizeof(array))
    return array


def _tail_intact(ffi, array, n: int) -> bool:
    element = ffi.sizeof(ffi.typeof(array).item)
    tail = bytes(ffi.buffer(array + n, ffi.sizeof(array) - n * element))
    return tail == b"\xa5" * len(tail)


@pytest.mark.kernel("atan2")
def test_atan2_process_writes_count_outputs(designs, library):
    ffi, lib = library.ffi, library.lib
    process = getattr(lib, c_function_name(library.manifest["kernels"]["atan2"]["c"]["process"]))
    y = np.array([0, 1, -1, 32767, -32768, 5, -7], dtype=np.int16)
    x = np.array([1, 0, -1, -32768, 32767, -9, 3], dtype=np.int16)
    for n in range(len(y) + 1):
        out = _pattern_array(ffi, "uint16_t", n)
        process(ffi.from_buffer("int16_t[]", y), ffi.from_buffer("int16_t[]", x), out, n)
        assert _tail_intact(ffi, out, n), n
        assert [out[i] for i in range(n)] == [library.atan2(int(a), int(b)) for a, b in zip(y[:n], x[:n])]


@pytest.mark.kernel("heading")
def test_heading_process_writes_count_results(designs, library):
    ffi, lib = library.ffi, library.lib
    entry = library.manifest["kernels"]["heading"]["c"]
    process = getattr(lib, c_function_name(entry["process"]))
    rng = np.random.default_rng(3)
    mag = rng.integers(-32768, 32768, (6, 3)).astype(np.int16)
    acc = rng.integers(-32768, 32768, (6, 3)).astype(np.int16)
    for n in range(len(mag) + 1):
        out = _pattern_array(ffi, entry["result_type"], n)
        process(ffi.from_buffer("int16_t[]", mag), ffi.from_buffer("int16_t[]", acc), out, n)
        assert _tail_intact(ffi, out, n), n
        assert [out[i].magnetic for i in range(n)] == [library.heading(mag[i], acc[i])["magnetic"] for i in range(n)]


@pytest.mark.kernel("compass")
def test_compass_writes_only_its_state_and_outputs(designs, library):
    """init and process: nothing past the state struct or the n output records."""
    ffi, lib = library.ffi, library.lib
    compass = library["compass"]
    base = c_function_name(library.manifest["kernels"]["compass"]["c"]["init"]).removesuffix("_init")
    state = StateBuffer(ffi, f"{base}_state_t")
    getattr(lib, f"{base}_init")(state.pointer)
    assert state.canary_intact()
    rng = np.random.default_rng(4)
    mag = rng.integers(-32768, 32768, (9, 3)).astype(np.int16)
    acc = rng.integers(-32768, 32768, (9, 3)).astype(np.int16)
    cal = compass.cal_struct()
    for n in (0, 1, 4):
        out = _pattern_array(ffi, f"{base}_output_t", n)
        getattr(lib, f"{base}_process")(state.pointer, cal, ffi.from_buffer("int16_t[]", mag),
                                        ffi.from_buffer("int16_t[]", acc), out, n)
        assert _tail_intact(ffi, out, n) and state.canary_intact(), n


@pytest.mark.kernel("calibration")
def test_fits_write_only_their_state_and_params(library):
    """The min/max and ellipse states (init, add, finish) and the parameter struct (identity,
    seal, finish): nothing past them; identity on any prior content is the model's identity."""
    from compassgen.design.calibration.kernel import identity_params

    ffi, lib = library.ffi, library.lib
    prefix = library.manifest["prefix"]
    params = StateBuffer(ffi, f"{prefix}_cal_params_t")
    getattr(lib, f"{prefix}_cal_params_identity")(params.pointer)
    assert params.canary_intact()
    p = params.pointer
    want = identity_params()
    assert (p.version, p.shift, p.method, tuple(p.offset), tuple(p.matrix), p.reserved, p.checksum) == \
        (want.version, want.shift, want.method, want.offset, want.matrix, want.reserved, want.checksum)
    t = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    samples = np.round(np.column_stack([-200 + 900 * np.cos(t), 50 + 700 * np.sin(t), 30 + 0 * t])).astype(np.int16)
    for kind in ("minmax", "ellipse"):
        state = StateBuffer(ffi, f"{prefix}_cal_{kind}_t")      # cffi knows these structs' fields
        getattr(lib, f"{prefix}_cal_{kind}_init")(state.pointer)
        assert state.canary_intact() and state.pointer.count == 0, kind
        for s in samples:
            getattr(lib, f"{prefix}_cal_{kind}_add")(state.pointer, ffi.from_buffer("int16_t[]", s))
        out = StateBuffer(ffi, f"{prefix}_cal_params_t")
        finish = getattr(lib, f"{prefix}_cal_{kind}_finish")
        status = finish(state.pointer, 2, 8192, out.pointer) if kind == "minmax" else \
            finish(state.pointer, 8192, out.pointer)
        assert status == 0 and state.canary_intact() and out.canary_intact(), kind


@pytest.mark.kernel("median")
def test_median_window_without_its_oldest_sample(designs, library, raw):
    """A corrupted median state that passes the guards but whose sorted window lacks the
    ring's oldest sample (docs/bad-input.md: not detected, defined): a new sample replaces
    the oldest one where the sorted window holds it, else the window's largest entry, and is
    sorted in; the output is the middle of that window; head and count go on as in a
    consistent state."""
    filt = raw["median"]
    n = _design(designs, "median").window
    history = np.arange(1, n + 1, dtype=np.int16) * 10           # ring = 10, 20, ...; head back at 0
    x = np.array([25, -7, 32767, 12, 12, -32768, 5], dtype=np.int16)
    state = filt.state(history)
    assert int(state.fields["head"]) == 0 and int(state.fields["count"]) == n
    window = sorted(int(v) for v in history)
    window[0] += 1                                               # the oldest (10) is missing
    state.fields["sorted"][:] = window
    ring = [int(v) for v in history]
    for k, v in enumerate(x):
        got = filt.process(state, x[k:k + 1])[0]
        oldest = ring[k % n]
        window.remove(oldest if oldest in window else window[-1])
        window = sorted(window + [int(v)])
        ring[k % n] = int(v)
        middle = window[n // 2] if n % 2 else fx.mean_round(window[n // 2 - 1] + window[n // 2], 2)
        assert got == middle, (k, v, window)
        assert list(state.fields["sorted"]) == window and int(state.fields["count"]) == n
        assert int(state.fields["head"]) == (k + 1) % n
        assert state.canary_intact()


@pytest.mark.parametrize("kind", marked([(k,) for k in sorted(BLOCKS)]))
def test_a_block_at_the_sum_bound_continues(library, raw, kind):
    """A block kind with N - 1 samples in and its running sum exactly at a bound (a state
    inside every guard that no history gives): nothing restarts, the block completes with
    that sum. Seen from outside: the same outputs as the state one unit inside the bound
    whose next sample is one unit further out (the same block total, the same extremes)."""
    n = int(library.manifest["kernels"][kind]["design"]["window"])
    low, high = library.manifest["kernels"][kind]["thresholds"]["sum"]["values"]
    history = np.resize(np.array([0, 2000], dtype=np.int16), n - 1)
    after = _signal(n, 17)[: 2 * n]
    for bound, inward in ((high, -1), (low, 1)):
        outputs = []
        for total, x in ((bound, 1000), (bound + inward, 1000 - inward)):
            state = raw[kind].state(np.r_[np.zeros(n, np.int16), history])   # a first block done, N - 1 in
            assert int(state.fields["count"]) == n - 1
            state.fields["sum"] = total
            outputs.append(raw[kind].process(state, np.r_[x, after].astype(np.int16)))
        assert np.array_equal(outputs[0], outputs[1]), (kind, bound)
