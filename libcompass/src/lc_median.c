/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_median: see lc_median.h.
 */

#include "lc_median.h"
#include "lc_fixed.h"

/* Add x to the window (replacing the oldest once full); returns the window size. */
static uint32_t median_push(lc_median_state_t *state, int16_t x)
{
    uint32_t head = (uint32_t)state->head;
    uint32_t m = (uint32_t)state->count;
    uint32_t at;
    if ((head >= LC_MEDIAN_N) || (m > LC_MEDIAN_N)) {
        /* only a corrupted state gets here: restart the window (defined behaviour) */
        head = 0u;
        m = 0u;
    }
    if (m < LC_MEDIAN_N) {
        /* filling: x goes in at the end and moves down past the larger values */
        at = m;
        m++;
        state->count = (uint16_t)m;
        while ((at > 0u) && (state->sorted[at - 1u] > x)) {
            state->sorted[at] = state->sorted[at - 1u];
            at--;
        }
    } else {
        /* full: x takes the oldest sample's place in the sorted window, then moves to its
           own; only the values between the two shift (few on a slowly varying signal) */
        const int16_t oldest = state->ring[head];
        at = 0u;
        while ((at < (m - 1u)) && (state->sorted[at] != oldest)) {
            at++;
        }
        while ((at < (m - 1u)) && (state->sorted[at + 1u] < x)) {
            state->sorted[at] = state->sorted[at + 1u];
            at++;
        }
        while ((at > 0u) && (state->sorted[at - 1u] > x)) {
            state->sorted[at] = state->sorted[at - 1u];
            at--;
        }
    }
    state->sorted[at] = x;
    state->ring[head] = x;
    head++;
    if (head == LC_MEDIAN_N) {
        head = 0u;
    }
    state->head = (uint16_t)head;
    return m;
}

static inline int16_t median_sample(lc_median_state_t *state, int16_t x)
{
    const uint32_t m = median_push(state, x);
    int16_t result;
    if ((m & 1u) != 0u) {
        result = state->sorted[m / 2u];
    } else {
        const int32_t pair = (int32_t)state->sorted[(m / 2u) - 1u] + (int32_t)state->sorted[m / 2u];
        result = lc_mean_round(pair, 2u);
    }
    return result;
}

void lc_median_init(lc_median_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < LC_MEDIAN_N; i++) {
        state->ring[i] = 0;
        state->sorted[i] = 0;
    }
    state->head = 0u;
    state->count = 0u;
}

int16_t lc_median_step(lc_median_state_t *state, int16_t x)
{
    return median_sample(state, x);
}

void lc_median_process(lc_median_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = median_sample(state, in[i]);
    }
}
