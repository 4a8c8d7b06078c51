/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_median_average_block: see lc_median_average_block.h.
 */

#include "lc_median_average_block.h"
#include "lc_fixed.h"

/* lc_mean_round(middle, N - 2) written out with its count a constant, for a full
   window: the division is a shift or a multiply even where the compiler does not inline. */
static inline int16_t median_average_block_full_mean(int32_t middle)
{
    const uint32_t count = (uint32_t)LC_MEDIAN_AVERAGE_BLOCK_N - 2u;   /* uint32_t: 32768 * count exceeds a 16-bit int */
    const uint32_t offset_sum = (uint32_t)middle + (32768u * count);
    const uint32_t quotient = ((2u * offset_sum) + count) / (2u * count);
    return lc_sat16((int32_t)quotient - 32768);
}

/* The median-average of the first m (1 <= m <= N) samples, of sum `sum` and extremes low
   and high: the mean of all of them while there are fewer than three. */
static int16_t median_average_block_warm_mean(int32_t sum, int16_t low, int16_t high, uint32_t m)
{
    int16_t result;
    if (m >= 3u) {
        result = lc_mean_round(sum - (int32_t)low - (int32_t)high, m - 2u);
    } else {
        result = lc_mean_round(sum, m);
    }
    return result;
}

/* The thesis's block form: the block's sum and extremes; at the block's last sample the
   output becomes its median-average and holds until the next block completes. */
static inline int16_t median_average_block_sample(lc_median_average_block_state_t *state, int16_t x)
{
    uint32_t m = (uint32_t)state->count;
    if ((m >= LC_MEDIAN_AVERAGE_BLOCK_N) || (state->sum > 327670) || (state->sum < -327680)) {
        /* only a corrupted state gets here: restart the block (defined behaviour) */
        m = 0u;
        state->sum = 0;
    }
    if ((m == 0u) || (x < state->low)) {
        state->low = x;
    }
    if ((m == 0u) || (x > state->high)) {
        state->high = x;
    }
    state->sum += (int32_t)x;
    m++;
    if (m == LC_MEDIAN_AVERAGE_BLOCK_N) {
        state->held = median_average_block_full_mean(state->sum - (int32_t)state->low - (int32_t)state->high);
        state->first_done = 1u;
        state->sum = 0;
        m = 0u;
    } else if (state->first_done == 0u) {
        /* the first block: the median-average of the samples so far */
        state->held = median_average_block_warm_mean(state->sum, state->low, state->high, m);
    } else {
        /* hold the last block's output */
    }
    state->count = (uint16_t)m;
    return state->held;
}

void lc_median_average_block_init(lc_median_average_block_state_t *state)
{
    state->sum = 0;
    state->low = 0;
    state->high = 0;
    state->held = 0;
    state->count = 0u;
    state->first_done = 0u;
}

int16_t lc_median_average_block_step(lc_median_average_block_state_t *state, int16_t x)
{
    return median_average_block_sample(state, x);
}

void lc_median_average_block_process(lc_median_average_block_state_t *state, const int16_t *in, int16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        out[i] = median_average_block_sample(state, in[i]);
    }
}
