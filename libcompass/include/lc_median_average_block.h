/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_median_average_block: block median-average (the thesis's form): of each block of
 * 10 samples, drop the largest and the smallest and average the other 8; the output
 * changes when a block completes and holds in between. Until N samples have arrived the
 * filter works on the samples so far (no zero-filled start-up).
 *
 * Formats: input and output int16_t (any Q format: the filter is scale-free); every
 * int16 value accepted.
 *
 * Scaling and overflow behaviour: sums of at most 10 samples are int32_t (|sum| <= 10 *
 * 32768 < 2^31); no saturation can occur. Error: means are rounded to nearest (ties
 * toward +inf): within 0.5 LSB of the exact value.
 *
 * State: 16 bytes (lc_median_average_block_state_t). Call
 * lc_median_average_block_init() before first use.
 */
#ifndef LC_MEDIAN_AVERAGE_BLOCK_H
#define LC_MEDIAN_AVERAGE_BLOCK_H

#include <stdint.h>

#define LC_MEDIAN_AVERAGE_BLOCK_N 10u

typedef struct {
    int32_t sum;
    int16_t low;
    int16_t high;
    int16_t held;
    uint16_t count;
    uint16_t first_done;
    uint16_t reserved;
} lc_median_average_block_state_t;

/* Reset to the initial (empty) state. */
void lc_median_average_block_init(lc_median_average_block_state_t *state);

/* Filter one sample. */
int16_t lc_median_average_block_step(lc_median_average_block_state_t *state, int16_t x);

/* Filter count samples: out[i] = step(in[i]); in and out may be the same array. */
void lc_median_average_block_process(lc_median_average_block_state_t *state, const int16_t *in, int16_t *out, uint32_t count);

/* 1 when the last step's output was new: the step completed a block, or was in the
   first block (whose output follows the samples so far); 0 while the output holds.
   Inline: the compass step asks it of every axis each step. */
static inline uint8_t lc_median_average_block_fresh(const lc_median_average_block_state_t *state)
{
    return ((state->count == 0u) || (state->first_done == 0u)) ? 1u : 0u;
}

#endif /* LC_MEDIAN_AVERAGE_BLOCK_H */
