"""The generated IIR cascade's state (libcompass/src/lc_iir.c), word for word against the
bit-exact model (design/iir.py iir_oracle with its states) after every sample.

The outputs alone see a state's rounding only rarely: the section states keep 15 bits more
than the output (Q30 against Q15), so a rounding of a state word changed by one LSB (the
mutation run's survivors in iir_round, docs/mutation.md) moves the output by about 2^-15
LSB and flips it on few samples. The state itself shows every such change on the sample
that makes it."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from compassgen.design import fixedpoint as fx
from compassgen.design.iir import iir_oracle
from compassgen.verify.c_struct import StateBuffer

pytestmark = pytest.mark.kernel("iir")


def _signals() -> list[np.ndarray]:
    rng = np.random.default_rng(23)
    return [rng.integers(-32768, 32768, 400).astype(np.int16),
            np.r_[np.full(60, 32767), np.full(60, -32768), np.zeros(60)].astype(np.int16),
            rng.integers(-40, 40, 300).astype(np.int16),
            np.round(30000 * np.sin(np.arange(400) * 0.37)).astype(np.int16)]


def expected_state(design, x: np.ndarray, raw: np.ndarray, n: int) -> tuple[list[int], list[int]]:
    """The state after the first n samples as the model defines it: each node's history
    (design.history: the input's words, then each section's), newest first, zero before the
    first sample; the section histories one after the other (hist), the input's in xhist."""
    store = fx.saturate16 if design.state_bits == 16 else (lambda v: ((v + (1 << 31)) & 0xFFFFFFFF) - (1 << 31))
    xhist = [int(x[n - 1 - j]) if n - 1 - j >= 0 else 0 for j in range(design.history[0])]
    hist = []
    for i, words in enumerate(design.history[1:]):
        hist += [store(int(raw[n - 1 - j, i])) if n - 1 - j >= 0 else 0 for j in range(words)]
    return hist, xhist


def test_state_equals_the_model_after_every_sample(designs, library, library_dir):
    design = designs.iir
    c = library.manifest["kernels"]["iir"]["c"]
    header = (library_dir / "include" / c["header"]).read_text()
    init = getattr(library.lib, c["init"].split("(")[0].split()[-1])
    step = getattr(library.lib, c["step"].split("(")[0].split()[-1])
    for x in _signals():
        y, raw = iir_oracle(design, x, return_states=True)
        state = StateBuffer(library.ffi, c["state_type"], header)
        init(state.pointer)
        for n, sample in enumerate(x, start=1):
            assert step(state.pointer, int(sample)) == y[n - 1]
            hist, xhist = expected_state(design, x, raw, n)
            fields = state.fields
            assert list(fields["hist"]) == hist and list(fields["xhist"]) == xhist, n
        assert state.canary_intact()


def _store(design, v: int) -> int:
    return fx.saturate16(v) if design.state_bits == 16 else ((v + (1 << 31)) & 0xFFFFFFFF) - (1 << 31)


def _accumulator(design, history, x: int, i: int) -> int:
    """Section i's accumulator on the next sample x from `history` (the oracle's sum: its
    input u from the sections before, as the oracle quantises them)."""
    s = design.sections[i]
    u = x if i == 0 else _store(design, int(iir_oracle(design, [x], True, history)[1][0, i - 1]))
    return s.b_int[0] * u + sum(b * w for b, w in zip(s.b_int[1:], history[i])) - \
        sum(a * w for a, w in zip(s.a_int, history[i + 1]))


def boundary_states(design, seed: int = 29):
    """(history, x) whose section accumulators lie exactly on, and next to, the quantiser's
    boundaries (toward zero: multiples of 2^c and 1, 2 beyond, both signs; nearest: the
    ties 2^(c-1) and +-1 around them): each section's oldest output word solved for it
    (acc = rest - a w, so w = (rest - r) / a modulo 2^c, the other words random within a
    quarter of their proven bounds)."""
    rng = np.random.default_rng(seed)
    sections = design.sections
    for i, s in enumerate(sections):
        if not s.a_int:
            continue
        c, a = s.frac_bits, s.a_int[-1]
        modulus = 1 << c
        g = math.gcd(abs(int(a)), modulus)
        tie = 1 << (c - 1)
        residues = [0, 1, 2, 3, modulus - 1] if s.quantiser == "toward_zero" else [tie - 1, tie, tie + 1, 0]
        for r, _ in itertools.product(residues, range(3)):
            history = [[int(v) for v in rng.integers(-3000, 3000, design.history[0])]]
            history += [[int(v) for v in rng.integers(-int(t.state_bound) // 4, int(t.state_bound) // 4, n)]
                        for t, n in zip(sections, design.history[1:])]
            x = int(rng.integers(-32768, 32768))
            history[i + 1][-1] = 0
            rest = _accumulator(design, history, x, i)
            if (rest - r) % g:
                continue
            step = modulus // g
            w0 = ((rest - r) // g * pow(int(a) // g, -1, step)) % step
            for w in (w0, w0 - step, w0 + step, w0 - 2 * step):
                if abs(w) <= s.state_bound:
                    history[i + 1][-1] = int(w)
                    assert (_accumulator(design, history, x, i) - r) % modulus == 0
                    yield [list(node) for node in history], x


def test_state_at_the_quantisers_boundaries_equals_the_model(designs, library, library_dir):
    """From states whose next accumulators sit on a rounding boundary of their section: the
    outputs and every state word of three steps equal the model's from the same state."""
    design = designs.iir
    c = library.manifest["kernels"]["iir"]["c"]
    header = (library_dir / "include" / c["header"]).read_text()
    step = getattr(library.lib, c["step"].split("(")[0].split()[-1])
    cases = list(boundary_states(design))
    assert len(cases) >= 12
    for history, x0 in cases:
        state = StateBuffer(library.ffi, c["state_type"], header)
        fields = state.fields
        fields["xhist"] = history[0]
        fields["hist"] = [w for node in history[1:] for w in node]
        x = np.array([x0, -x0 // 2, 7], np.int16)
        y, raw = iir_oracle(design, x, return_states=True, history=history)
        for n, sample in enumerate(x, start=1):
            assert step(state.pointer, int(sample)) == y[n - 1], (history, x0, n)
        want_x = [int(v) for v in x[::-1][:design.history[0]]]
        want_h = [_store(design, int(raw[len(x) - 1 - j, i])) for i, words in enumerate(design.history[1:])
                  for j in range(words)]
        assert list(state.fields["xhist"]) == want_x and list(state.fields["hist"]) == want_h, (history, x0)
