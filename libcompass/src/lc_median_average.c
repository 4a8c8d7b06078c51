/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * 7bbe58f410c2e1319859d36ed5590068386a95f682d401e89e314968c33002c6). Do not edit:
 * change the spec and regenerate.
 *
 * lc_median_average: see lc_median_average.h.
 */

#include "lc_median_average.h"
#include "lc_fixed.h"

/* lc_mean_round(middle, N - 2) written out with its count a constant, for a full
   window: the division is a shift or a multiply even where the compiler does not inline. */
static inline int16_t median_average_full_mean(int32_t middle)
{
    const uint32_t count = (uint32_t)LC_MEDIAN_AVERAGE_N - 2u;   /* uint32_t: 32768 * count exceeds a 16-bit int */
    const uint32_t offset_sum = (uint32_t)middle + (32768u * count);
    const uint32_t quotient = ((2u * offset_sum) + count) / (2u * count);
    return lc_sat16((int32_t)quotient - 32768);
}

/* The median-average of the first m (1 <= m < N) samples, of sum `sum` and extremes low
   and high: the mean of all of them while there are fewer than three. */
static int16_t median_average_warm_mean(int32_t sum, int16_t low, int16_t high, uint32_t m)
{
    int16_t result;
    if (m >= 3u) {
        result = lc_mean_round(sum - (int32_t)low - (int32_t)high, m - 2u);
    } else {
        result = lc_mean_round(sum, m);
    }
    return result;
}

/* The smallest of sign * sample over the window, times sign: its smallest sample for
   sign = 1, its largest for sign = -1. Needed only when the sample that left was that
   extreme and the new one does not take its place (rare on a noisy or slow signal). */
static int16_t median_average_extreme(const lc_median_average_state_t *state, int32_t sign)
{
    int32_t best = sign * (int32_t)state->ring[0];
    uint32_t i;
    for (i = 1u; i < LC_MEDIAN_AVERAGE_N; i++) {
        const int32_t v = sign * (int32_t)state->ring[i];
        if (v < best) {
            best = v;
        }
    }
    return (int16_t)(sign * best);
}

/* The median-average needs the window's sum, smallest and largest sample only: the sum
   less the two extremes is the sum of the sorted window's middle N - 2. */
static inline int16_t median_average_sample(lc_median_average_state_t *state, int16_t x)
{
    uint32_t head = (uint32_t)state->head;
    uint32_t m = (uint32_t)state->count;
    int16_t result;
    if ((head >= LC_MEDIAN_AVERAGE_N) || (m > LC_MEDIAN_AVERAGE_N) || (state->sum > 327670) || (state->sum < -327680)) {
        /* only a corrupted state gets here: restart the window (defined behaviour) */
        head = 0u;
        m = 0u;
        state->sum = 0;
    }
    if (m < LC_MEDIAN_AVERAGE_N) {
        /* filling: the extremes of the samples so far */
        if ((m == 0u) || (x < state->low)) {
            state->low = x;
        }
        if ((m == 0u) || (x > state->high)) {
            state->high = x;
        }
        state->sum += (int32_t)x;
        state->ring[head] = x;
        m++;
        state->count = (uint16_t)m;
    } else {
        /* full: x replaces the oldest sample */
        const int16_t oldest = state->ring[head];
        state->sum += (int32_t)x - (int32_t)oldest;
        state->ring[head] = x;
        if ((oldest == state->low) && (x > oldest)) {
            state->low = median_average_extreme(state, 1);
        } else if (x < state->low) {
            state->low = x;
        } else {
            /* the smallest sample stays */
        }
        if ((oldest == state->high) && (x < oldest)) {
            state->high = median_average_extreme(state, -1);
        } else if (x > state->high) {
            state->high = x;
        } else {
            /* the largest sample stays */
        }
    }
    head++;
    if (head == LC_MEDIAN_AVERAGE_N) {
        head = 0u;
    }
    state->head = (uint16_t)head;
    if (m == LC_MEDIAN_AVERAGE_N) {
        result = median_average_full_mean(state->sum - (int32_t)state->low - (int32_t)state->high);
    } else {
        result = median_average_warm_mean(state->sum, state->low, state->high, m);
    }
    return result;
}

void lc_median_average_init(lc_median_average_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < LC_MEDIAN_AVERAGE_N; i++) {
        state->ring[i] = 0;
    }
    state->head = 0u;
    state->count = 0u;
    state->sum = 0;
    state->low = 0;
    state->high = 0;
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
