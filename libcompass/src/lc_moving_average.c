/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_moving_average: see lc_moving_average.h.
 */

#include "lc_moving_average.h"
#include "lc_fixed.h"

static inline int16_t moving_average_sample(lc_moving_average_state_t *state, int16_t x)
{
    uint32_t head = (uint32_t)state->head;
    if ((head >= LC_MOVING_AVERAGE_N) || ((uint32_t)state->count > LC_MOVING_AVERAGE_N) || (state->sum > 262136) || (state->sum < -262144)) {
        /* only a corrupted state gets here: restart the window (defined behaviour) */
        head = 0u;
        state->count = 0u;
        state->sum = 0;
    }
    if ((uint32_t)state->count < LC_MOVING_AVERAGE_N) {
        state->count++;
    } else {
        state->sum -= (int32_t)state->ring[head];
    }
    state->sum += (int32_t)x;
    state->ring[head] = x;
    head++;
    if (head == LC_MOVING_AVERAGE_N) {
        head = 0u;
    }
    state->head = (uint16_t)head;
    return lc_mean_round(state->sum, (uint32_t)state->count);
}

void lc_moving_average_init(lc_moving_average_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < LC_MOVING_AVERAGE_N; i++) {
        state->ring[i] = 0;
    }
    state->head = 0u;
    state->count = 0u;
    state->sum = 0;
}

int16_t lc_moving_average_step(lc_moving_average_state_t *state, int16_t x)
{
    return moving_average_sample(state, x);
}

void lc_moving_average_process(lc_moving_average_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = moving_average_sample(state, in[i]);
    }
}
