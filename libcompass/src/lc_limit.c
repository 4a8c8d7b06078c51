/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_limit: see lc_limit.h.
 */

#include "lc_limit.h"
#include "lc_fixed.h"

static inline int16_t limit_sample(lc_limit_state_t *state, int16_t x)
{
    const int32_t jump = (int32_t)x - (int32_t)state->last;
    uint32_t magnitude;
    if (jump < 0) {
        magnitude = (uint32_t)(-jump);
    } else {
        magnitude = (uint32_t)jump;
    }
    if ((state->started == 0u) || (magnitude <= 2000u) || (state->rejects >= 5u)) {
        state->last = x;
        state->rejects = 0u;
        state->started = 1u;
    } else {
        state->rejects++;
    }
    return state->last;
}

void lc_limit_init(lc_limit_state_t *state)
{
    state->last = 0;
    state->rejects = 0u;
    state->started = 0u;
}

int16_t lc_limit_step(lc_limit_state_t *state, int16_t x)
{
    return limit_sample(state, x);
}

void lc_limit_process(lc_limit_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = limit_sample(state, in[i]);
    }
}
