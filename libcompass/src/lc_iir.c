/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_iir: see lc_iir.h.
 */

#include "lc_iir.h"
#include "lc_fixed.h"

/*
 * State layout:
 *
 *   hist[0..1]: section 1 output, newest first
 *   hist[2..3]: section 2 output, newest first
 *   hist[4..4]: section 3 output, newest first
 *   xhist[0..1]: input x, newest first
 */

/* The int32_t whose two's-complement bits are `bits`: no out-of-range conversion
   (implementation-defined, C99 6.3.1.3); compilers emit no instruction for it. */
static inline int32_t iir_int32(uint32_t bits)
{
    int32_t value;
    if (bits > 0x7FFFFFFFu) {
        const uint32_t complement = ~bits;
        value = -(int32_t)complement - 1;
    } else {
        value = (int32_t)bits;
    }
    return value;
}

/* acc / 2^shift rounded to nearest (ties toward +infinity), shift 1..32: the low 32 bits
   of the rounded quotient (a logical shift of the two's-complement bits keeps them for
   shift <= 32), exact where the design proves the state fits int32, defined for any acc. */
static inline int32_t iir_round(int64_t acc, uint32_t shift)
{
    const uint32_t half_bit = shift - 1u;   /* named: MISRA 10.7 (no composite 64-bit shift count) */
    const uint64_t biased = (uint64_t)acc + ((uint64_t)1u << half_bit);
    return iir_int32((uint32_t)(biased >> shift));
}


/* acc / 2^shift truncated toward zero, shift 1..32: floor((acc + bias) / 2^shift) with
   bias = 2^shift - 1 for negative acc, as the low 32 bits (see iir_round). */
static inline int32_t iir_toward_zero(int64_t acc, uint32_t shift)
{
    const uint64_t bits = (uint64_t)acc;
    const uint64_t low_mask = ((uint64_t)1u << shift) - 1u;
    const uint64_t bias = ((uint64_t)0u - (bits >> 63u)) & low_mask;
    return iir_int32((uint32_t)((bits + bias) >> shift));
}

/* sat16(round(acc / 2^shift)), ties toward +infinity, for shift 32..62: offset by 2^63 so
   that no negative value is shifted; the quotient then fits 32 bits (|acc| < 2^63, the
   design's bound for any state words), and so does the rounded value. */
static inline int16_t iir_output(int64_t acc, uint32_t shift)
{
    const uint32_t half_bit = shift - 1u;   /* named: MISRA 10.7 */
    const uint32_t offset_bit = 63u - shift;
    const uint64_t biased = ((uint64_t)acc + 0x8000000000000000ULL) + ((uint64_t)1u << half_bit);
    const uint32_t quotient = (uint32_t)(biased >> shift);
    return lc_sat16(iir_int32(quotient - ((uint32_t)1u << offset_bit)));
}

static inline int16_t iir_sample(lc_iir_state_t *state, int16_t x)
{
    int32_t *h = state->hist;
    int16_t *hx = state->xhist;
    int64_t acc;
    int32_t s;
    int32_t v1;
    int32_t v2;
    int32_t v3;
    int16_t y;

    /* section 1: order 2, Q30, numerator 1352011375 * 2^11 * (1 2 1) (sum), state nearest, |v| <= 323411345 */
    s = ((int32_t)x + (2 * (int32_t)hx[0]) + (int32_t)hx[1]) * 2048;
    acc = ((int64_t)1352011375 * (int64_t)s);
    acc += ((int64_t)(-160082217) * (int64_t)h[0]);
    acc += ((int64_t)(-118187334) * (int64_t)h[1]);
    v1 = iir_round(acc, 30u);
    hx[1] = hx[0];
    hx[0] = x;
    /* section 2: order 2, Q30, numerator 932425920 * (1 2 1) (sum), state toward_zero, |v| <= 1.03353535e+09 */
    s = iir_int32((((uint32_t)v1 + (2u * (uint32_t)h[0])) + (uint32_t)h[1]));
    acc = ((int64_t)932425920 * (int64_t)s);
    acc += ((int64_t)(-220804073) * (int64_t)h[2]);
    acc += ((int64_t)(-570305943) * (int64_t)h[3]);
    v2 = iir_toward_zero(acc, 30u);
    h[1] = h[0];
    h[0] = v1;
    /* section 3: order 1, Q30, numerator 1146174468 * (1 1) (sum), state nearest, |v| <= 1.98665463e+09 */
    s = iir_int32(((uint32_t)v2 + (uint32_t)h[2]));
    acc = ((int64_t)1146174468 * (int64_t)s);
    acc += ((int64_t)(-72432644) * (int64_t)h[4]);
    y = iir_output(acc, 45u);
    v3 = iir_round(acc, 30u);
    h[3] = h[2];
    h[2] = v2;
    h[4] = v3;
    return y;
}

void lc_iir_init(lc_iir_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < LC_IIR_NODE_WORDS; i++) {
        state->hist[i] = 0;
    }
    for (i = 0u; i < LC_IIR_INPUT_WORDS; i++) {
        state->xhist[i] = 0;
    }
}

int16_t lc_iir_step(lc_iir_state_t *state, int16_t x)
{
    return iir_sample(state, x);
}

void lc_iir_process(lc_iir_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = iir_sample(state, in[i]);
    }
}
