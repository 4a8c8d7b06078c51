/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_moving_average: recursive moving average of the last 8 samples (running sum).
 * Until N samples have arrived the filter works on the samples so far (no zero-filled
 * start-up).
 *
 * Formats: input and output int16_t (any Q format: the filter is scale-free); every
 * int16 value accepted.
 *
 * Scaling and overflow behaviour: sums of at most 8 samples are int32_t (|sum| <= 8 *
 * 32768 < 2^31); no saturation can occur. Error: means are rounded to nearest (ties
 * toward +inf): within 0.5 LSB of the exact value.
 *
 * State: 24 bytes (lc_moving_average_state_t). Call lc_moving_average_init() before
 * first use.
 */
#ifndef LC_MOVING_AVERAGE_H
#define LC_MOVING_AVERAGE_H

#include <stdint.h>

#define LC_MOVING_AVERAGE_N 8u

typedef struct {
    int32_t sum;
    int16_t ring[LC_MOVING_AVERAGE_N];
    uint16_t head;
    uint16_t count;
} lc_moving_average_state_t;

/* Reset to the initial (empty) state. */
void lc_moving_average_init(lc_moving_average_state_t *state);

/* Filter one sample. */
int16_t lc_moving_average_step(lc_moving_average_state_t *state, int16_t x);

/* Filter count samples: out[i] = step(in[i]); in and out may be the same array. */
void lc_moving_average_process(lc_moving_average_state_t *state, const int16_t *in, int16_t *out, uint32_t count);

#endif /* LC_MOVING_AVERAGE_H */
