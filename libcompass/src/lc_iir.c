/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * 8acafbb58c16503dc3c5e1df6be6eff00b9307f010608d70022f82861bad16d5). Do not edit:
 * change the spec and regenerate.
 *
 * lc_iir: see lc_iir.h.
 */

#include "lc_iir.h"
#include "lc_fixed.h"

/*
 * State layout:
 *
 *   hist[0..1]: input x, newest first
 *   hist[2..3]: section 1 output, newest first
 *   hist[4..5]: section 2 output, newest first
 *   hist[6..6]: section 3 output, newest first
 */

static inline int16_t iir_sample(lc_iir_state_t *state, int16_t x)
{
    int16_t *h = state->hist;
    int32_t acc;
    int16_t v1;
    int16_t v2;
    int16_t v3;
    int16_t y;

    /* section 1: order 2, Q15, state nearest */
    acc = 8545 * ((int32_t)x + (2 * (int32_t)h[0]) + (int32_t)h[1]);
    acc -= (4885 * (int32_t)h[2]);
    acc -= (3607 * (int32_t)h[3]);
    v1 = lc_sat16(lc_round_shift(acc, 15u));
    h[1] = h[0];
    h[0] = x;
    /* section 2: order 2, Q15, state toward_zero */
    acc = 8904 * ((int32_t)v1 + (2 * (int32_t)h[2]) + (int32_t)h[3]);
    acc -= (6738 * (int32_t)h[4]);
    acc -= (17404 * (int32_t)h[5]);
    v2 = lc_sat16(lc_shift_toward_zero(acc, 15u));
    h[3] = h[2];
    h[2] = v1;
    /* section 3: order 1, Q15, state nearest */
    acc = 16867 * ((int32_t)v2 + (int32_t)h[4]);
    acc -= (2210 * (int32_t)h[6]);
    y = lc_sat16(lc_round_shift(acc, 14u));
    v3 = lc_sat16(lc_round_shift(acc, 15u));
    h[5] = h[4];
    h[4] = v2;
    h[6] = v3;
    return y;
}

void lc_iir_init(lc_iir_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < LC_IIR_STATE_WORDS; i++) {
        state->hist[i] = 0;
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
