/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_iir: order-5 Butterworth low-pass, cutoff 54.2880232 Hz at fs = 200 Hz, structure
 * q31: direct form I cascade of int32 states, Q30 coefficients, 64-bit accumulator, 3
 * sections sharing their histories.
 *
 *   H(z) = prod_i (b_i(z) / 2^c_i) / (1 + a1_i z^-1 + a2_i z^-2) / 2^f_last
 *
 * Sections in execution order (integers in Q(c)):
 *
 *   1  order 2  Q30  b: 1352011375 * 2^11 * (1 2 1)  a: 160082217 118187334  state nearest, |v| <= 323411345
 *   2  order 2  Q30  b: 932425920 * (1 2 1)  a: 220804073 570305943  state toward_zero, |v| <= 1.03353535e+09
 *   3  order 1  Q30  b: 1146174468 * (1 1)  a: 72432644  state nearest, |v| <= 1.98665463e+09
 *
 * Formats: input x and output y are int16_t Q15 (full range accepted). Each section
 * accumulates in int64_t, coefficients Q30 in int32_t, and keeps its output as an
 * int32_t state holding 2^f times its DC-normalised value (f = 13, 14, 15); the
 * numerator constants follow from unit DC gain in integer arithmetic. The output is the
 * last accumulator / 2^45, rounded to nearest and saturated.
 *
 * Scaling and overflow behaviour: for every input sequence no state leaves its word and
 * no accumulator overflows (smallest margin 0.0551 bits); for any state words at all (a
 * corrupted state) every operation stays defined.
 *
 * Exact DC: a constant input x gives exactly x from sample 40 of the constant on, for
 * every int16 x and from any state reached from init (no dead band). Zero input gives
 * exactly 0 from then on; every section's state reaches exactly 0 (no zero-input limit
 * cycle, checked exhaustively).
 *
 * Error: |y - clip(y_float)| <= 0.50030149 LSB for every input, y_float being the
 * unquantised design in exact arithmetic (4.4161193e-05 LSB from coefficient
 * quantisation, 0.500257329 LSB from rounding). Rounding noise 0.288675138 LSB rms
 * (white-noise model).
 *
 * Response: passband ripple 0.998 dB over 0..50 Hz, stopband attenuation 42.96 dB from
 * 80 Hz (quantised).
 *
 * State: 24 bytes (lc_iir_state_t). Call lc_iir_init() before first use.
 */
#ifndef LC_IIR_H
#define LC_IIR_H

#include <stdint.h>

#define LC_IIR_NODE_WORDS 5u
#define LC_IIR_INPUT_WORDS 2u

/* Past values of every section output (int32) and of the input (int16); layout in
   lc_iir.c. */
typedef struct {
    int32_t hist[LC_IIR_NODE_WORDS];
    int16_t xhist[LC_IIR_INPUT_WORDS];
} lc_iir_state_t;

/* Reset to the zero state. */
void lc_iir_init(lc_iir_state_t *state);

/* Filter one sample. */
int16_t lc_iir_step(lc_iir_state_t *state, int16_t x);

/* Filter count samples: out[i] = step(in[i]); in and out may be the same array. */
void lc_iir_process(lc_iir_state_t *state, const int16_t *in, int16_t *out, uint32_t count);

#endif /* LC_IIR_H */
