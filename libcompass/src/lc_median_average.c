/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * ac481e03394677fecac3bf81c116e8a6ee2e146f3f67a81d450dc941e0802a25). Do not edit:
 * change the spec and regenerate.
 *
 * lc_median_average: see lc_median_average.h.
 */

#include "lc_median_average.h"
#include "lc_fixed.h"

/* Add x to the window (replacing the oldest once full); returns the window size. */
static uint32_t median_average_push(lc_median_average_state_t *state, int16_t x)
{
    uint32_t head = (uint32_t)state->head;
    uint32_t m = (uint32_t)state->count;
    uint32_t at;
    if ((head >= LC_MEDIAN_AVERAGE_N) || (m > LC_MEDIAN_AVERAGE_N) || (state->sum > 327670) || (state->sum < -327680)) {
        /* only a corrupted state gets here: restart the window (defined behaviour) */
        head = 0u;
        m = 0u;
        state->sum = 0;
    }
    if (m < LC_MEDIAN_AVERAGE_N) {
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
        state->sum -= (int32_t)oldest;
    }
    state->sorted[at] = x;
    state->sum += (int32_t)x;
    state->ring[head] = x;
    head++;
    if (head == LC_MEDIAN_AVERAGE_N) {
        head = 0u;
    }
    state->head = (uint16_t)head;
    return m;
}

static inline int16_t median_average_sample(lc_median_average_state_t *state, int16_t x)
{
    const uint32_t m = median_average_push(state, x);
    int32_t total = state->sum;
    uint32_t used = m;
    if (m >= 3u) {
        total -= (int32_t)state->sorted[0] + (int32_t)state->sorted[m - 1u];
        used = m - 2u;
    }
    return lc_mean_round(total, used);
}

void lc_median_average_init(lc_median_average_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < LC_MEDIAN_AVERAGE_N; i++) {
        state->ring[i] = 0;
        state->sorted[i] = 0;
    }
    state->head = 0u;
    state->count = 0u;
    state->sum = 0;
}

int16_t lc_median_average_step(lc_median_average_state_t *state, int16_t x)
{
    return median_average_sample(state, x);
}

void lc_median_average_process(lc_median_average_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = median_average_sample(state, in[i]);
    }
}
