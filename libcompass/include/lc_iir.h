/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * 8acafbb58c16503dc3c5e1df6be6eff00b9307f010608d70022f82861bad16d5). Do not edit:
 * change the spec and regenerate.
 *
 * lc_iir: order-5 Butterworth low-pass, cutoff 54.2880232 Hz at fs = 200 Hz, as 3
 * direct-form-I sections sharing their histories.
 *
 *   H(z) = prod_i (b_i(z) / 2^c_i) / (1 + a1_i z^-1 + a2_i z^-2) * 2^1
 *
 * Sections in execution order (integers in Q(c)):
 *
 *   1  order 2  Q15  b: 8545 * (1 2 1)  a: 4885 3607  state nearest, |v| <= 32705.4
 *   2  order 2  Q15  b: 8904 * (1 2 1)  a: 6738 17404  state toward_zero, |v| <= 32707.2
 *   3  order 1  Q15  b: 16867 * (1 1)  a: 2210  state nearest, |v| <= 30316.9
 *
 * Formats: input x and output y are int16_t Q15 (full range accepted). Each section
 * accumulates in int32_t Q(c+15) and keeps its output as an int16_t state; section
 * states are L1-scaled (the gain from x to every state has L1 norm below 1, rounding
 * included), the last state holds the output scaled by 2^-1.
 *
 * Scaling and overflow behaviour: for every input sequence no state exceeds int16 and
 * no accumulator exceeds int32 (smallest margin 0.0026 bits); the saturation of the
 * states is therefore never active. The output is taken from the last accumulator,
 * rounded to nearest and saturated: the filter's L1 gain exceeds 1, so a worst-case
 * input can exceed full scale.
 *
 * Error: |y - clip(y_float)| <= 8.35740986 LSB for every input, y_float being the
 * unquantised design in exact arithmetic (2.5738599 LSB from coefficient quantisation,
 * 5.78354996 LSB from rounding). Rounding noise 1.01079619 LSB rms (white-noise model).
 * No zero-input limit cycles (every state checked exhaustively).
 *
 * Response: passband ripple 0.999 dB over 0..50 Hz, stopband attenuation 42.96 dB from
 * 80 Hz (quantised).
 *
 * State: 14 bytes (lc_iir_state_t). Call lc_iir_init() before first use.
 */
#ifndef LC_IIR_H
#define LC_IIR_H

#include <stdint.h>

#define LC_IIR_STATE_WORDS 7u

/* Past values of the input and of every section output (layout in lc_iir.c). */
typedef struct {
    int16_t hist[LC_IIR_STATE_WORDS];
} lc_iir_state_t;

/* Reset to the zero state. */
void lc_iir_init(lc_iir_state_t *state);

/* Filter one sample. */
int16_t lc_iir_step(lc_iir_state_t *state, int16_t x);

/* Filter count samples: out[i] = step(in[i]); in and out may be the same array. */
void lc_iir_process(lc_iir_state_t *state, const int16_t *in, int16_t *out, uint32_t count);

#endif /* LC_IIR_H */
