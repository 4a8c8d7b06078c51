/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_mean: see lc_mean.h.
 */

#include "lc_mean.h"
#include "lc_fixed.h"

static inline int16_t mean_sample(lc_mean_state_t *state, int16_t x)
{
    if (((uint32_t)state->count >= LC_MEAN_N) || (state->sum > 262136) || (state->sum < -262144)) {
        /* only a corrupted state gets here: restart the block (defined behaviour) */
        state->sum = 0;
        state->count = 0u;
    }
    state->sum += (int32_t)x;
    state->count++;
    if ((uint32_t)state->count == LC_MEAN_N) {
        state->held = lc_mean_round(state->sum, LC_MEAN_N);
        state->sum = 0;
        state->count = 0u;
        state->first_done = 1u;
    } else if (state->first_done == 0u) {
        state->held = lc_mean_round(state->sum, (uint32_t)state->count);
    } else {
        /* inside a block: hold the last block's mean */
    }
    return state->held;
}

void lc_mean_init(lc_mean_state_t *state)
{
    state->sum = 0;
    state->count = 0u;
    state->held = 0;
    state->first_done = 0u;
}

int16_t lc_mean_step(lc_mean_state_t *state, int16_t x)
{
    return mean_sample(state, x);
}

void lc_mean_process(lc_mean_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = mean_sample(state, in[i]);
    }
}
