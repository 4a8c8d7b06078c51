/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_limit: limit (jump-rejection) filter: y[n] = x[n] if |x[n] - y[n-1]| <= 2000, else
 * y[n-1]; after 5 consecutive rejections the new level is accepted.
 *
 * Formats: input and output int16_t (any Q format: the filter is scale-free); every
 * int16 value accepted.
 *
 * Scaling and overflow behaviour: sums of at most 1 samples are int32_t (|sum| <= 1 *
 * 32768 < 2^31); no saturation can occur. Error: exact: the output is always one of the
 * input samples.
 *
 * State: 6 bytes (lc_limit_state_t). Call lc_limit_init() before first use.
 */
#ifndef LC_LIMIT_H
#define LC_LIMIT_H

#include <stdint.h>

typedef struct {
    int16_t last;
    uint16_t rejects;
    uint16_t started;
} lc_limit_state_t;

/* Reset to the initial (empty) state. */
void lc_limit_init(lc_limit_state_t *state);

/* Filter one sample. */
int16_t lc_limit_step(lc_limit_state_t *state, int16_t x);

/* Filter count samples: out[i] = step(in[i]); in and out may be the same array. */
void lc_limit_process(lc_limit_state_t *state, const int16_t *in, int16_t *out, uint32_t count);

#endif /* LC_LIMIT_H */
