/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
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

/* The median-average of the first m (1 <= m <= N) samples, of sum `sum` and extremes low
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

/* The window's smallest and largest samples, searched again only when the sample that
   left was that extreme and the new one does not take its place (rare on a noisy or
   slow signal). Written out per sample (N is a constant): no loop branch per sample. */
static int16_t median_average_lowest(const lc_median_average_state_t *state)
{
    int16_t best = state->ring[0];
    best = (state->ring[1] < best) ? state->ring[1] : best;
    best = (state->ring[2] < best) ? state->ring[2] : best;
    best = (state->ring[3] < best) ? state->ring[3] : best;
    best = (state->ring[4] < best) ? state->ring[4] : best;
    best = (state->ring[5] < best) ? state->ring[5] : best;
    best = (state->ring[6] < best) ? state->ring[6] : best;
    best = (state->ring[7] < best) ? state->ring[7] : best;
    best = (state->ring[8] < best) ? state->ring[8] : best;
    best = (state->ring[9] < best) ? state->ring[9] : best;
    return best;
}

static int16_t median_average_highest(const lc_median_average_state_t *state)
{
    int16_t best = state->ring[0];
    best = (state->ring[1] > best) ? state->ring[1] : best;
    best = (state->ring[2] > best) ? state->ring[2] : best;
    best = (state->ring[3] > best) ? state->ring[3] : best;
    best = (state->ring[4] > best) ? state->ring[4] : best;
    best = (state->ring[5] > best) ? state->ring[5] : best;
    best = (state->ring[6] > best) ? state->ring[6] : best;
    best = (state->ring[7] > best) ? state->ring[7] : best;
    best = (state->ring[8] > best) ? state->ring[8] : best;
    best = (state->ring[9] > best) ? state->ring[9] : best;
    return best;
}

/* The median-average needs the window's sum, smallest and largest sample only: the sum
   less the two extremes is the sum of the sorted window's middle N - 2. One position
   field says both how full the window is and where the oldest sample sits: pos < N:
   pos samples so far, the next goes to ring[pos]; N <= pos < 2N: full, the oldest is
   ring[pos - N]. So one comparison checks it (and the wrap is one comparison). */
static inline int16_t median_average_sample(lc_median_average_state_t *state, int16_t x)
{
    uint32_t pos = (uint32_t)state->pos;
    int16_t result;
    if ((pos >= (2u * LC_MEDIAN_AVERAGE_N)) || (state->sum > 327670) || (state->sum < -327680)) {
        /* only a corrupted state gets here: restart the window (defined behaviour) */
        pos = 0u;
        state->sum = 0;
    }
    if (pos < LC_MEDIAN_AVERAGE_N) {
        /* filling: the extremes of the samples so far */
        if ((pos == 0u) || (x < state->low)) {
            state->low = x;
        }
        if ((pos == 0u) || (x > state->high)) {
            state->high = x;
        }
        state->sum += (int32_t)x;
        state->ring[pos] = x;
        pos++;
        state->pos = (uint16_t)pos;
        result = median_average_warm_mean(state->sum, state->low, state->high, pos);
    } else {
        /* full: x replaces the oldest sample */
        const uint32_t head = pos - LC_MEDIAN_AVERAGE_N;
        const int16_t oldest = state->ring[head];
        state->sum += (int32_t)x - (int32_t)oldest;
        state->ring[head] = x;
        if (x <= state->low) {
            state->low = x;
        } else if (oldest == state->low) {
            state->low = median_average_lowest(state);
        } else {
            /* the smallest sample stays */
        }
        if (x >= state->high) {
            state->high = x;
        } else if (oldest == state->high) {
            state->high = median_average_highest(state);
        } else {
            /* the largest sample stays */
        }
        pos = (pos == ((2u * LC_MEDIAN_AVERAGE_N) - 1u)) ? LC_MEDIAN_AVERAGE_N : (pos + 1u);
        state->pos = (uint16_t)pos;
        result = median_average_full_mean(state->sum - (int32_t)state->low - (int32_t)state->high);
    }
    return result;
}

void lc_median_average_init(lc_median_average_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < LC_MEDIAN_AVERAGE_N; i++) {
        state->ring[i] = 0;
    }
    state->pos = 0u;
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
