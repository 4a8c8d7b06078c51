/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_mean: arithmetic mean of consecutive blocks of 8 samples: the output changes when
 * a block completes and holds in between (the thesis's mean of N). Until N samples have
 * arrived the filter works on the samples so far (no zero-filled start-up).
 *
 * Formats: input and output int16_t (any Q format: the filter is scale-free); every
 * int16 value accepted.
 *
 * Scaling and overflow behaviour: sums of at most 8 samples are int32_t (|sum| <= 8 *
 * 32768 < 2^31); no saturation can occur. Error: means are rounded to nearest (ties
 * toward +inf): within 0.5 LSB of the exact value.
 *
 * State: 12 bytes (lc_mean_state_t). Call lc_mean_init() before first use.
 */
#ifndef LC_MEAN_H
#define LC_MEAN_H

#include <stdint.h>

#define LC_MEAN_N 8u

typedef struct {
    int32_t sum;
    uint16_t count;
    int16_t held;
    uint16_t first_done;
    uint16_t reserved;
} lc_mean_state_t;

/* Reset to the initial (empty) state. */
void lc_mean_init(lc_mean_state_t *state);

/* Filter one sample. */
int16_t lc_mean_step(lc_mean_state_t *state, int16_t x);

/* Filter count samples: out[i] = step(in[i]); in and out may be the same array. */
void lc_mean_process(lc_mean_state_t *state, const int16_t *in, int16_t *out, uint32_t count);

/* 1 when the last step's output was new: the step completed a block, or was in the
   first block (whose output follows the samples so far); 0 while the output holds.
   Inline: the compass step asks it of every axis each step. */
static inline uint8_t lc_mean_fresh(const lc_mean_state_t *state)
{
    return ((state->count == 0u) || (state->first_done == 0u)) ? 1u : 0u;
}

#endif /* LC_MEAN_H */
