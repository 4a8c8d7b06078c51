/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_fir: see lc_fir.h.
 */

#include "lc_fir.h"
#include "lc_fixed.h"

#if defined(__ARM_FEATURE_DSP) && (__ARM_FEATURE_DSP == 1)
#include <arm_acle.h>
#endif

/*
 * Q15 coefficients h[0..19] (symmetric):
 *
 *   -14 -22 183 -118 -571 989 628 -3449 2011 16747 16747 2011 -3449 628 989 -571 -118 183 -22 -14
 */

/* A GCC/Clang function attribute (both define __GNUC__; a language extension, MISRA C:2012
   Rule 1.2 advisory): it keeps the block loop out of lc_fir_process(), so that a
   one-sample call does not pay the loop's register frame. Other compilers may inline the
   loop: same results. */
#if defined(__GNUC__)
#define LC_FIR_NOINLINE __attribute__((noinline))
#else
#define LC_FIR_NOINLINE
#endif

#if defined(__ARM_FEATURE_DSP) && (__ARM_FEATURE_DSP == 1)

/*
 * Arm DSP-extension path (Cortex-M4/M7/M33 with DSP ...): the ACLE intrinsics of
 * arm_acle.h.
 *
 * Window of the newest sample: x[n-i] = delay[s + i], s = head. Only even indices are
 * read as 32-bit words (delay[] is 4-byte aligned, so each is one aligned LDR): word j
 * is (delay[a + 2j], delay[a + 2j + 1]), low half first, with a = s for s even and a =
 * s - 1 for s odd. For s even word j holds (x[n-2j], x[n-2j-1]) and is multiplied by
 * the packed constant (h[2j], h[2j+1]); for s odd it holds (x[n-2j+1], x[n-2j]) and
 * takes (h[2j-1], h[2j]); h[-1] = h[N] = 0, so the halves of words beyond the window
 * are multiplied by 0. SMLAD adds both products; SMLADX swaps the halves of the
 * constant, which lets a word needing (h[k+1], h[k]) reuse (h[k], h[k+1]) (with
 * symmetric taps: the far half of the window reuses the near half's constants). A word
 * with one non-zero coefficient uses SMLABB/SMLABT/SMLATB/SMLATT.
 *
 * Exactness: the accumulator starts at LC_FIR_ACC0 = 2^14 - 2^31 and receives every
 * product h[k] x[n-k] exactly once, so, whatever the order, its final value is
 * congruent modulo 2^32 to T - 2^31, T = acc + 2^14 being the portable path's
 * accumulator plus its rounding constant. SMLAD and SMLAxy add modulo 2^32
 * (intermediate sums wrap, defined: the Q flag they set is never read), and the design
 * proves |T| <= 1620852736 < 2^31, so T + 2^31 lies in 1 .. 2^32 - 1 and is the final
 * register read as unsigned, exactly. The output is sat16(floor(T / 2^15)) =
 * lc_sat16(lc_round_shift(acc, 15u)) of the portable path: bit-exact outputs on every
 * input.
 *
 * Block function: a sample whose window starts at an odd s is paired with the next one
 * (start s - 1, same a): both read the same words, so each word loaded feeds two
 * multiply-accumulates. Word 0 of the pair, (x1, x0), comes from the registers. Word
 * N/2 holds delay[s - 1 + N], where x1's mirror copy goes and which the first output
 * still reads: it is loaded before the pair stores its samples. With N even every
 * sample of a call is paired but possibly its first and its last; with N odd one sample
 * in N more goes alone.
 *
 * Coefficient words: (low, high) halves, as int32_t.
 */

#define LC_FIR_ACC0 (-2147467264)  /* 2^14 - 2^31 */
#define LC_FIR_K0 (-1376270)  /* (-14, -22): h[0..1], h[18..19] */
#define LC_FIR_K1 (-7733065)  /* (183, -118): h[2..3], h[16..17] */
#define LC_FIR_K2 64880069  /* (-571, 989): h[4..5], h[14..15] */
#define LC_FIR_K3 (-226033036)  /* (628, -3449): h[6..7], h[12..13] */
#define LC_FIR_K4 1097533403  /* (2011, 16747): h[8..9], h[10..11] */
#define LC_FIR_K5 12058602  /* (-22, 183): h[1..2], h[17..18] */
#define LC_FIR_K6 (-37355638)  /* (-118, -571): h[3..4], h[15..16] */
#define LC_FIR_K7 41157597  /* (989, 628): h[5..6], h[13..14] */
#define LC_FIR_K8 131854983  /* (-3449, 2011): h[7..8], h[11..12] */
#define LC_FIR_K9 1097548139  /* (16747, 16747): h[9..10] */

/* GCC/Clang (MISRA C:2012 Rule 1.2 advisory, as LC_FIR_NOINLINE): always inline the word and
   accumulation helpers. Their source is larger than what they compile to (a word is one
   LDR), and GCC's early size estimate would otherwise keep them out of line. */
#if defined(__GNUC__)
#define LC_FIR_ALWAYS_INLINE __attribute__((always_inline))
#else
#define LC_FIR_ALWAYS_INLINE
#endif

/* The word (pair[0], pair[1]), pair[0] in the low half, composed from the two int16
   values: defined on any core and byte order, no pointer cast (MISRA 11.3) or memcpy
   (21.15), and the bits read back as int32_t by two's complement, not by an out-of-range
   conversion (implementation-defined, C99 6.3.1.3), written out here: a shared helper in
   the fixed-point header is not inlined by GCC -Os into this always-inlined one. GCC
   merges it all into one LDR; Clang 14 keeps two LDRH and an ORR. */
static inline LC_FIR_ALWAYS_INLINE int32_t fir_word(const int16_t *pair)
{
    const uint32_t lo = (uint32_t)(uint16_t)pair[0];
    const uint32_t hi = (uint32_t)(uint16_t)pair[1];
    const uint32_t word = lo | (hi << 16u);
    int32_t value;
    if (word > 0x7FFFFFFFu) {
        const uint32_t complement = ~word;
        value = -(int32_t)complement - 1;
    } else {
        value = (int32_t)word;
    }
    return value;
}

/* sat16(floor(T / 2^15)) of the exact sum T = acc + 2^14 (|T| < 2^31). The
   accumulator started at LC_FIR_ACC0 = 2^14 - 2^31, so its bits read as unsigned are
   T + 2^31, in 0 .. 2^32 - 1, and a logical shift gives q = floor(T / 2^15) + 2^16: no
   signed shift (MISRA 10.1), nothing implementation-defined. USAT clamps q - 2^16 + 32768
   to 0 .. 65535, i.e. sat16(floor(T / 2^15)) + 32768. */
static inline int16_t fir_output(int32_t acc)
{
    const uint32_t biased = (uint32_t)acc;
    const uint32_t shifted = biased >> 15u;
    const uint32_t offset = __usat((int32_t)shifted - 32768, 16);
    return (int16_t)((int32_t)offset - 32768);
}

/* s odd: p = &delay[s - 1]; x = delay[s] */
static inline LC_FIR_ALWAYS_INLINE int32_t fir_acc_odd(const int16_t *p, int16_t x)
{
    int32_t acc = LC_FIR_ACC0;
    int32_t u;

    acc = __smlabb((int32_t)x, LC_FIR_K0, acc);
    u = fir_word(&p[10]);
    acc = __smlad(u, LC_FIR_K9, acc);
    u = fir_word(&p[20]);
    acc = __smlabb(u, LC_FIR_K0, acc);
    u = fir_word(&p[2]);
    acc = __smlad(u, LC_FIR_K5, acc);
    u = fir_word(&p[18]);
    acc = __smladx(u, LC_FIR_K5, acc);
    u = fir_word(&p[4]);
    acc = __smlad(u, LC_FIR_K6, acc);
    u = fir_word(&p[16]);
    acc = __smladx(u, LC_FIR_K6, acc);
    u = fir_word(&p[6]);
    acc = __smlad(u, LC_FIR_K7, acc);
    u = fir_word(&p[14]);
    acc = __smladx(u, LC_FIR_K7, acc);
    u = fir_word(&p[8]);
    acc = __smlad(u, LC_FIR_K8, acc);
    u = fir_word(&p[12]);
    acc = __smladx(u, LC_FIR_K8, acc);
    return acc;
}

/* s even: p = &delay[s] */
static inline LC_FIR_ALWAYS_INLINE int32_t fir_acc_even(const int16_t *p)
{
    int32_t acc = LC_FIR_ACC0;
    int32_t u;

    u = fir_word(&p[0]);
    acc = __smlad(u, LC_FIR_K0, acc);
    u = fir_word(&p[18]);
    acc = __smladx(u, LC_FIR_K0, acc);
    u = fir_word(&p[2]);
    acc = __smlad(u, LC_FIR_K1, acc);
    u = fir_word(&p[16]);
    acc = __smladx(u, LC_FIR_K1, acc);
    u = fir_word(&p[4]);
    acc = __smlad(u, LC_FIR_K2, acc);
    u = fir_word(&p[14]);
    acc = __smladx(u, LC_FIR_K2, acc);
    u = fir_word(&p[6]);
    acc = __smlad(u, LC_FIR_K3, acc);
    u = fir_word(&p[12]);
    acc = __smladx(u, LC_FIR_K3, acc);
    u = fir_word(&p[8]);
    acc = __smlad(u, LC_FIR_K4, acc);
    u = fir_word(&p[10]);
    acc = __smladx(u, LC_FIR_K4, acc);
    return acc;
}

static inline int16_t fir_sample(lc_fir_state_t *state, int16_t x)
{
    uint32_t head = state->head;
    int32_t acc;

    if ((head == 0u) || (head >= LC_FIR_TAPS)) {  /* >= TAPS only from a corrupted state */
        head = LC_FIR_TAPS - 1u;
    } else {
        head = head - 1u;
    }
    state->head = head;
    state->delay[head] = x;
    state->delay[head + LC_FIR_TAPS] = x;
    if ((head & 1u) != 0u) {
        acc = fir_acc_odd(&state->delay[head - 1u], x);
    } else {
        acc = fir_acc_even(&state->delay[head]);
    }
    return fir_output(acc);
}

/* Two samples in[0], in[1]: in[0] at an odd window start s, in[1] at s - 1 (no wrap:
   s >= 1); d = &delay[s - 1]. */
static inline void fir_pair(int16_t *d, const int16_t *in, int16_t *out)
{
    const int16_t x0 = in[0];
    const int16_t x1 = in[1];
    int32_t a0 = LC_FIR_ACC0;
    int32_t a1 = LC_FIR_ACC0;
    int32_t u;

    a0 = __smlabb((int32_t)x0, LC_FIR_K0, a0);
    a1 = __smlabt((int32_t)x0, LC_FIR_K0, a1);
    a1 = __smlabb((int32_t)x1, LC_FIR_K0, a1);
    u = fir_word(&d[20]);
    a0 = __smlabb(u, LC_FIR_K0, a0);
    d[1] = x0;
    d[1u + LC_FIR_TAPS] = x0;
    d[0] = x1;
    d[LC_FIR_TAPS] = x1;
    u = fir_word(&d[18]);
    a0 = __smladx(u, LC_FIR_K5, a0);
    a1 = __smladx(u, LC_FIR_K0, a1);
    u = fir_word(&d[2]);
    a0 = __smlad(u, LC_FIR_K5, a0);
    a1 = __smlad(u, LC_FIR_K1, a1);
    u = fir_word(&d[16]);
    a0 = __smladx(u, LC_FIR_K6, a0);
    a1 = __smladx(u, LC_FIR_K1, a1);
    u = fir_word(&d[4]);
    a0 = __smlad(u, LC_FIR_K6, a0);
    a1 = __smlad(u, LC_FIR_K2, a1);
    u = fir_word(&d[14]);
    a0 = __smladx(u, LC_FIR_K7, a0);
    a1 = __smladx(u, LC_FIR_K2, a1);
    u = fir_word(&d[6]);
    a0 = __smlad(u, LC_FIR_K7, a0);
    a1 = __smlad(u, LC_FIR_K3, a1);
    u = fir_word(&d[12]);
    a0 = __smladx(u, LC_FIR_K8, a0);
    a1 = __smladx(u, LC_FIR_K3, a1);
    u = fir_word(&d[8]);
    a0 = __smlad(u, LC_FIR_K8, a0);
    a1 = __smlad(u, LC_FIR_K4, a1);
    u = fir_word(&d[10]);
    a0 = __smlad(u, LC_FIR_K9, a0);
    a1 = __smladx(u, LC_FIR_K4, a1);
    out[0] = fir_output(a0);
    out[1] = fir_output(a1);
}

/* count >= 2 samples: runs of pairs (window starts s, s - 2, ..., 1) up to the wrap of
   the delay line; a sample at an even start, or the last one, goes alone. */
static LC_FIR_NOINLINE void fir_block(lc_fir_state_t *state, const int16_t *in, int16_t *out,
                                      uint32_t count)
{
    uint32_t i = 0u;
    while (i < count) {
        const uint32_t head = state->head;
        uint32_t s;
        if ((head == 0u) || (head >= LC_FIR_TAPS)) {
            s = LC_FIR_TAPS - 1u;
        } else {
            s = head - 1u;
        }
        /* ACSL for Frama-C/Eva (proof/run.py): analyse each window start on its own, since
           the pair bounds below relate s, k, i and count */
        /*@ split s; */
        if (((s & 1u) == 0u) || ((i + 1u) == count)) {
            out[i] = fir_sample(state, in[i]);
            i += 1u;
        } else {
            const uint32_t by_count = (count - i) / 2u;
            const uint32_t by_wrap = (s + 1u) / 2u;
            uint32_t pairs;
            uint32_t k;
            if (by_count < by_wrap) {
                pairs = by_count;
            } else {
                pairs = by_wrap;
            }
            for (k = 0u; k < pairs; k++) {
                const uint32_t j = i + (2u * k);
                fir_pair(&state->delay[s - 1u - (2u * k)], &in[j], &out[j]);
            }
            state->head = (s + 1u) - (2u * pairs);
            i += 2u * pairs;
        }
    }
}

void lc_fir_process(lc_fir_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    if (count == 1u) {
        out[0] = fir_sample(state, in[0]);
    } else {
        fir_block(state, in, out, count);
    }
}

#else /* portable C99: every core */

static inline int16_t fir_sample(lc_fir_state_t *state, int16_t x)
{
    uint32_t head = state->head;
    const int16_t *w;
    int32_t acc;

    /* Newest sample goes one slot down (wrapping), written twice so that the window
       delay[head .. head + TAPS - 1] is always contiguous. */
    if ((head == 0u) || (head >= LC_FIR_TAPS)) {  /* >= TAPS only from a corrupted state */
        head = LC_FIR_TAPS - 1u;
    } else {
        head = head - 1u;
    }
    state->head = head;
    state->delay[head] = x;
    state->delay[head + LC_FIR_TAPS] = x;
    w = &state->delay[head];

    acc = ((-14) * ((int32_t)w[0] + (int32_t)w[19]));
    acc += ((-22) * ((int32_t)w[1] + (int32_t)w[18]));
    acc += (183 * ((int32_t)w[2] + (int32_t)w[17]));
    acc += ((-118) * ((int32_t)w[3] + (int32_t)w[16]));
    acc += ((-571) * ((int32_t)w[4] + (int32_t)w[15]));
    acc += (989 * ((int32_t)w[5] + (int32_t)w[14]));
    acc += (628 * ((int32_t)w[6] + (int32_t)w[13]));
    acc += ((-3449) * ((int32_t)w[7] + (int32_t)w[12]));
    acc += (2011 * ((int32_t)w[8] + (int32_t)w[11]));
    acc += (16747 * ((int32_t)w[9] + (int32_t)w[10]));
    return lc_sat16(lc_round_shift(acc, 15u));
}

static LC_FIR_NOINLINE void fir_block(lc_fir_state_t *state, const int16_t *in, int16_t *out,
                                      uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = fir_sample(state, in[i]);
    }
}

void lc_fir_process(lc_fir_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    if (count == 1u) {
        out[0] = fir_sample(state, in[0]);
    } else {
        fir_block(state, in, out, count);
    }
}
#endif /* __ARM_FEATURE_DSP */

void lc_fir_init(lc_fir_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < (2u * LC_FIR_TAPS); i++) {
        state->delay[i] = 0;
    }
    state->head = 0u;
}

int16_t lc_fir_step(lc_fir_state_t *state, int16_t x)
{
    return fir_sample(state, x);
}
