"""CMSIS-DSP reference filters (PyPI ``cmsisdsp`` 1.10.3) and bit-exact integer models.

Two things live here:

* ``cmsis_fir_q15`` / ``cmsis_biquad_df1_q15`` drive the real CMSIS-DSP kernels
  ``arm_fir_q15`` and ``arm_biquad_cascade_df1_q15`` through the ``cmsisdsp`` wheel,
  taking coefficients in *our* conventions and converting them to CMSIS's.
* ``model_fir_q15`` / ``model_biquad_df1_q15`` are integer-only Python models of what
  those kernels compute, written from the 1.10.3 source distribution.  The tests in
  ``test_cmsis_reference.py`` check that model and wheel agree bit for bit.

Which code path the wheel runs
------------------------------
``setup.py`` of the sdist builds the C library with CMake ``-DHOST=YES
-DLOOPUNROLL=ON``; ``Source/configDsp.cmake`` turns those into ``__GNUC_PYTHON__``
and ``ARM_MATH_LOOPUNROLL``.  ``Include/arm_math_types.h`` only defines
``ARM_MATH_DSP`` when ``__GNUC_PYTHON__`` is *not* defined, and NEON is only
enabled for aarch64 hosts, MVE/Helium never.  So the x86-64 wheel runs the
portable C code: no ARM_MATH_DSP, no NEON, no MVE, but with loop unrolling.

* ``arm_fir_q15.c`` has no separate "no DSP" body in this version: the non-MVE
  branch is the unrolled SIMD-style code whose intrinsics (``__SMLALD``,
  ``__SMLALDX``, ``__PKHBT``, ``__SSAT``) come as plain C from
  ``Include/dsp/none.h``.
* ``arm_biquad_cascade_df1_q15.c`` runs its ``#else`` (not ARM_MATH_DSP) branch,
  a plain C loop, one sample at a time.

How CMSIS's arithmetic differs from a round-to-nearest, 32-bit-accumulator design
---------------------------------------------------------------------------------
(Our own generated C rounds with ``(acc + 2^14) >> 15``, i.e. to nearest with ties
toward +inf, and saturates to int16; see design/fixedpoint.py.)

1. Truncation, not rounding.  Both kernels end with ``__SSAT((acc >> shift), 16)``
   on a signed 64-bit ``q63_t`` accumulator: an arithmetic right shift, i.e.
   *floor*.  ``ARM_MATH_ROUNDING`` is not used by either kernel.  The
   quantisation error ``y - exact`` lies in ``(-1, 0]`` LSB, with mean about
   -0.5 LSB (a DC bias), where round-to-nearest gives ``[-0.5, 0.5)`` with mean
   about 0.  Example: h = 1000 (Q15), x = 32767 gives 999, not 1000.
2. 64-bit accumulator.  Products are q15*q15 -> 2.30 and summed in a ``q63_t``,
   so the full sum is exact and saturation applies to the true sum.  A 32-bit
   accumulator must either be proven not to overflow, or it wraps and then
   saturates a wrong value.  One exception in the wheel, see 4.
3. FIR coefficient order.  ``arm_fir_init_q15.c``: ``pCoeffs`` holds the taps
   *time reversed*, ``{b[numTaps-1], ..., b[1], b[0]}``, and the kernel computes
   ``sum_i pCoeffs[i] * state[n+i]`` over a state buffer that runs oldest to
   newest.  So for our ``y[n] = sum_k h[k] x[n-k]`` we pass ``h[::-1]``.  (Checked
   with an impulse on the wheel: its response is the reversed array.)
4. FIR pair wrap (an artefact of the C emulation of the DSP intrinsics).  The
   unrolled loop computes 4 outputs at a time and adds products two at a
   time with ``__SMLALD``/``__SMLALDX``.  In ``none.h`` they are
   ``(q31 product + q31 product) + (q63_t)sum``: the two products are added in
   32 bits before widening.  The only pair that overflows is
   (-32768*-32768) + (-32768*-32768) = 2^31, which wraps to -2^31.  The pairs
   are coefficient indices (2m, 2m+1) of the CMSIS (reversed) array.  The
   remainder loop (the last ``blockSize % 4`` outputs of every call) adds
   products one at a time into 64 bits and never wraps.  So the result depends
   on where a sample falls inside a block.  Seen in the wheel:
   h = [-32768]*4 and constant x = -32768 give -32768 where the exact saturated
   result is +32767.  A real Cortex-M4 SMLALD accumulates in 64 bits and would
   not wrap.
5. FIR tap count.  The doc of ``arm_fir_init_q15.c`` says numTaps "must be even
   and greater than or equal to 4".  Only an ARM_MATH_DSP build rejects odd
   numTaps (and even it never checks >= 4).  The portable init accepts anything.
   In the kernel, the remainder loop does ``numTaps >> 1`` pairs and the
   unrolled loop ``4*(numTaps >> 2)`` taps, plus 2 more if ``numTaps & 3``.  For
   odd numTaps this either drops the last array entry, b[0] (numTaps % 4 == 3,
   and always in the remainder loop), or reads one coefficient past the end of
   the array (numTaps % 4 == 1: garbage was seen in the wheel).  numTaps = 2
   does work in the portable code.  The CMSIS doc's advice is "increase numTaps
   by 1 and set the *last* coefficient to zero".  Because the array is reversed,
   that last entry is b[0], so this delays the output by one sample.  We
   instead *append* zero taps to h (that is, *prepend* zeros to the reversed
   array) up to an even count >= 4.  This gives the same filter with no delay.
6. FIR state/block size.  The state is ``numTaps + blockSize - 1`` long
   (``numTaps + blockSize`` in ARM_MATH_DSP builds).  The Python wrapper
   (PythonWrapper/cmsisdsp_pkg/src/cmsisdsp_filtering.c) derives the init
   blockSize from ``len(state) - numTaps + 1`` and then calls arm_fir_q15 with
   ``len(block)`` samples.  A block longer than the init blockSize would write
   past the state buffer (heap overflow), so every block must be <= block_size.
   The wrapper *copies* coefficients and state into the instance, and the state
   carries over between calls inside the instance.
7. Biquad DF1 layout and signs.  ``arm_biquad_cascade_df1_init_q15.c``: per
   stage ``{b0, 0, b1, b2, a1, a2}`` (the 0 is only padding for SIMD) and state
   ``{x[n-1], x[n-2], y[n-1], y[n-2]}``.  The kernel computes
   ``acc = b0 x[n] + b1 x[n-1] + b2 x[n-2] + a1 y[n-1] + a2 y[n-2]``: the
   feedback coefficients are *added*, so they are the negatives of scipy's a1,
   a2 (``arm_biquad_cascade_df1_f32.c``: "must be negated").  A scipy a = -32768
   cannot be negated in int16 and is rejected.
8. Biquad post-shift and coefficient format.  Coefficients are
   Q(15-postShift), real value ``c / 2^(15-postShift)``, range
   ``[-2^postShift, 2^postShift)``.  The kernel computes
   ``acc = __SSAT((acc >> (15 - postShift)), 16)``, a floor again.  (The doc
   comment's "shifted by postShift bits ... discarding the low 16 bits" is
   loose.)  ``__SSAT`` takes an ``int32_t``, so the shifted 64-bit value is first
   cut to 32 bits (two's complement wrap) and then saturated.  This only
   matters for postShift >= 14, where |acc >> shift| can exceed 2^31 (up to
   5*2^30).
9. Biquad saturation and feedback.  Each stage's output is saturated to int16.
   That *saturated* value is stored as y[n-1] (fed back) and is the input of the
   next stage (stages run in place over the output buffer).  A design that keeps
   wider internal states, or only clips at the end, gives a different result
   once any stage clips.  The floor error of each stage is also fed back:
   its -0.5 LSB mean comes out multiplied by the DC gain of 1/A(z) and of the
   later stages.  For narrow low-pass sections this is much more than 0.5 LSB.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

import cmsisdsp as dsp

INT16_MIN, INT16_MAX = -32768, 32767


# ---------------------------------------------------------------------------
# Small integer helpers (mirror the C semantics used by the kernels)
# ---------------------------------------------------------------------------

def _wrap32(v):
    """Two's-complement truncation to int32 (C conversion int64 -> int32 on GCC)."""
    return ((np.asarray(v, dtype=np.int64) + (1 << 31)) & 0xFFFFFFFF) - (1 << 31)


def _ssat16(v):
    """CMSIS ``__SSAT(v, 16)`` (none.h): clamp to [-32768, 32767]."""
    return np.clip(v, INT16_MIN, INT16_MAX)


def _as_int16(a, what: str) -> np.ndarray:
    """Check that every value fits in int16 and return an int16 array (no silent wrap)."""
    arr = np.asarray(a)
    if arr.ndim != 1:
        raise ValueError(f"{what} must be one-dimensional")
    if arr.size and (arr.min() < INT16_MIN or arr.max() > INT16_MAX):
        raise ValueError(f"{what} out of int16 range")
    return arr.astype(np.int16)


# ---------------------------------------------------------------------------
# FIR
# ---------------------------------------------------------------------------

def _cmsis_fir_coeffs(coeffs) -> np.ndarray:
    """Our taps h[0..N-1] -> the CMSIS pCoeffs array (time reversed, even, >= 4).

    Zero taps are appended to h (h[N] = 0, ...), so after the reversal they sit at the
    front of pCoeffs.  The filter is the same, with no extra delay (point 5 of the
    module docstring).
    """
    h = _as_int16(coeffs, "coeffs")
    if h.size == 0:
        raise ValueError("FIR needs at least one tap")
    n = max(4, h.size + (h.size & 1))
    h = np.concatenate([h, np.zeros(n - h.size, dtype=np.int16)])
    return h[::-1].copy()


def cmsis_fir_q15(coeffs_q15: np.ndarray, x: np.ndarray, block_size: int = 64) -> np.ndarray:
    """Filter ``x`` with CMSIS ``arm_fir_q15`` from the wheel: y[n] = sum_k h[k] x[n-k].

    ``coeffs_q15`` are our taps h[k] in Q15 (any count >= 1; padded as in
    ``_cmsis_fir_coeffs``).  The signal goes through in blocks of ``block_size``
    (the last one may be shorter), and the state carries over inside the CMSIS
    instance.  The block size matters only for the pair-wrap quirk (point 4).
    """
    if block_size < 1:
        raise ValueError("block_size must be >= 1")
    pcoeffs = _cmsis_fir_coeffs(coeffs_q15)
    xs = _as_int16(x, "x")
    num_taps = pcoeffs.size
    inst = dsp.arm_fir_instance_q15()
    # numTaps + blockSize is enough for DSP builds as well.  The wrapper's init
    # blockSize becomes block_size + 1 >= every block we pass (point 6).
    state = np.zeros(num_taps + block_size, dtype=np.int16)
    status = dsp.arm_fir_init_q15(inst, num_taps, pcoeffs, state)
    if status != 0:
        raise RuntimeError(f"arm_fir_init_q15 failed with status {status}")
    out = [dsp.arm_fir_q15(inst, xs[i:i + block_size]) for i in range(0, xs.size, block_size)]
    return np.concatenate(out).astype(np.int16) if out else np.zeros(0, dtype=np.int16)


def model_fir_q15(coeffs, x, block_size: int = 64) -> np.ndarray:
    """Bit-exact model of the wheel's ``arm_fir_q15`` (portable C, ARM_MATH_LOOPUNROLL).

    For each output: acc = sum_i pCoeffs[i] * state[n+i] in 64 bits.  In the unrolled
    part of each block the products are first added in pairs (2m, 2m+1) with int32
    wrap (point 4).  Then y = SSAT16(int32(acc >> 15)), with ``>>`` a floor.
    """
    if block_size < 1:
        raise ValueError("block_size must be >= 1")
    c = _cmsis_fir_coeffs(coeffs).astype(np.int64)
    xs = _as_int16(x, "x").astype(np.int64)
    n_taps, n_out = c.size, xs.size
    if n_out == 0:
        return np.zeros(0, dtype=np.int16)
    # State buffer seen by output n: history[n : n + n_taps], oldest sample first.
    history = np.concatenate([np.zeros(n_taps - 1, dtype=np.int64), xs])
    windows = np.lib.stride_tricks.sliding_window_view(history, n_taps)  # (n_out, n_taps)
    pair_sums = (windows * c).reshape(n_out, n_taps // 2, 2).sum(axis=2)  # exact, |.| <= 2^31

    # Which outputs go through the 4-at-a-time unrolled loop (pair sums wrap to int32)
    # and which through the remainder loop (exact): a call with L samples unrolls the
    # first 4*(L//4) of them.
    pos = np.arange(n_out)
    in_block = pos % block_size
    block_len = np.minimum(block_size, n_out - (pos - in_block))
    unrolled = in_block < 4 * (block_len // 4)

    pair_sums = np.where(unrolled[:, None], _wrap32(pair_sums), pair_sums)
    acc = pair_sums.sum(axis=1)                      # q63 accumulator (no overflow possible)
    return _ssat16(_wrap32(acc >> 15)).astype(np.int16)


# ---------------------------------------------------------------------------
# Biquad cascade, direct form I
# ---------------------------------------------------------------------------

Section = Sequence[int]  # (b0, b1, b2, a1, a2), scipy sign convention, Q(15 - post_shift)


def _cmsis_biquad_coeffs(sections: Sequence[Section], post_shift: int) -> np.ndarray:
    """Our (b0, b1, b2, a1, a2) sections -> the CMSIS array {b0, 0, b1, b2, -a1, -a2, ...}."""
    if not 0 <= post_shift <= 15:
        # shift = 15 - postShift must be a valid non-negative shift of the q63 accumulator.
        raise ValueError("post_shift must be in 0..15")
    if not 1 <= len(sections) <= 255:          # numStages is uint8_t in the init function
        raise ValueError("need 1..255 sections")
    flat = []
    for sec in sections:
        b0, b1, b2, a1, a2 = (int(v) for v in sec)
        # CMSIS adds a1*y[n-1] + a2*y[n-2]: negate scipy's denominator coefficients.
        flat += [b0, 0, b1, b2, -a1, -a2]
    return _as_int16(flat, "biquad coefficients (after negating a1, a2)")


def cmsis_biquad_df1_q15(sections: Sequence[Section], post_shift: int, x, block_size: int = 64) -> np.ndarray:
    """Filter ``x`` with CMSIS ``arm_biquad_cascade_df1_q15`` from the wheel.

    ``sections``: (b0, b1, b2, a1, a2) integers in Q(15 - post_shift), denominator
    1 + a1 z^-1 + a2 z^-2 as in scipy.  The signal goes through in blocks, and the
    state carries over inside the instance.  Any block size works for this kernel.
    """
    if block_size < 1:
        raise ValueError("block_size must be >= 1")
    pcoeffs = _cmsis_biquad_coeffs(sections, post_shift)
    xs = _as_int16(x, "x")
    n_stages = len(sections)
    inst = dsp.arm_biquad_casd_df1_inst_q15()
    state = np.zeros(4 * n_stages, dtype=np.int16)
    dsp.arm_biquad_cascade_df1_init_q15(inst, n_stages, pcoeffs, state, post_shift)
    out = [dsp.arm_biquad_cascade_df1_q15(inst, xs[i:i + block_size]) for i in range(0, xs.size, block_size)]
    return np.concatenate(out).astype(np.int16) if out else np.zeros(0, dtype=np.int16)


def model_biquad_df1_q15(sections: Sequence[Section], post_shift: int, x) -> np.ndarray:
    """Bit-exact model of the portable ``arm_biquad_cascade_df1_q15`` (Python ints).

    Per stage and sample (arm_biquad_cascade_df1_q15.c, non-ARM_MATH_DSP branch):
        acc = b0*x[n] + b1*x[n-1] + b2*x[n-2] + A1*y[n-1] + A2*y[n-2]   (q63, A = -a)
        y[n] = SSAT16(int32(acc >> (15 - postShift)))                      (floor)
    The saturated y[n] is both the fed-back state and the next stage's input.
    """
    pcoeffs = _cmsis_biquad_coeffs(sections, post_shift).astype(np.int64).reshape(-1, 6)
    shift = 15 - post_shift
    signal = [int(v) for v in _as_int16(x, "x")]
    for b0, _zero, b1, b2, a1, a2 in (map(int, row) for row in pcoeffs):
        x1 = x2 = y1 = y2 = 0                      # init clears the state
        out = []
        for xn in signal:
            acc = b0 * xn + b1 * x1 + b2 * x2 + a1 * y1 + a2 * y2
            yn = int(_ssat16(_wrap32(acc >> shift)))
            x2, x1, y2, y1 = x1, xn, y1, yn
            out.append(yn)
        signal = out                               # cascade: next stage filters this one
    return np.asarray(signal, dtype=np.int16)
