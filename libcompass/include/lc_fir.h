/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_fir: 20-tap linear-phase low-pass FIR, Kaiser window (beta = 5.93239796), cutoff
 * 59.99 Hz at fs = 200 Hz.
 *
 *   y[n] = sum_k h[k] x[n-k],  k = 0..19
 *
 * Formats: input x and output y are int16_t Q15 (full range -32768..32767 accepted).
 * Coefficients h are Q15 constants compiled into the code; the accumulator is int32_t
 * Q30.
 *
 * Scaling and overflow behaviour: |acc| <= sum|h| * 32768 + 2^14 = 1620852736 < 2^31
 * for every input sequence (margin 0.406 bits), so the 32-bit accumulator never
 * overflows. The result is rounded to nearest (ties toward +inf) and saturated to
 * int16: sum|h| = 1.50952148 > 1, so a worst-case input can exceed full scale.
 *
 * Exact DC: the Q15 taps sum to exactly 32768, so a constant input x gives exactly x
 * from sample 19 of the constant on (the delay line then holds only x), for every int16
 * x and from any state; zero input gives exactly 0.
 *
 * Error: |y - clip(y_float)| <= 5.183615 LSB for every input, y_float being the
 * unquantised design in exact arithmetic (4.683615 LSB from Q15 coefficients, 0.5 LSB
 * rounding).
 *
 * Response: passband ripple 0.998 dB over 0..50 Hz, stopband attenuation 62.59 dB from
 * 80 Hz (Q15 coefficients). Group delay 9.5 samples.
 *
 * State: 84 bytes (lc_fir_state_t), the same on every core. Call lc_fir_init() before
 * first use. The taps are symmetric, so the portable code folds them: 10 multiplies a
 * sample.
 *
 * Cores with the Arm DSP extension (__ARM_FEATURE_DSP == 1: Cortex-M4, M7, M33/M35P/M55
 * with DSP, ...) compile a second path of the same source (ACLE intrinsics of
 * arm_acle.h): pairs of samples are read as 32-bit words and multiplied by packed
 * coefficient pairs with SMLAD/SMLADX, two outputs at a time in lc_fir_process() (11
 * multiply-accumulate instructions a sample, of two products each but at the window
 * edges). It computes the same int32 accumulator and the same rounding and saturation,
 * so its outputs equal the portable path's bit for bit.
 */
#ifndef LC_FIR_H
#define LC_FIR_H

#include <stdint.h>

#define LC_FIR_TAPS 20u

/* Delay line as a mirrored circular buffer: x[n-k] is delay[head + k] for k < LC_FIR_TAPS.
   head is a uint32_t so that the struct, and delay[] at its start, are 4-byte aligned: the
   DSP path reads the pairs (delay[2j], delay[2j + 1]) as aligned 32-bit words. Same
   layout on every core. */
typedef struct {
    int16_t delay[2u * LC_FIR_TAPS];
    uint32_t head;
} lc_fir_state_t;

/* Reset to the zero state. */
void lc_fir_init(lc_fir_state_t *state);

/* Filter one sample. */
int16_t lc_fir_step(lc_fir_state_t *state, int16_t x);

/* Filter count samples: out[i] = step(in[i]); in and out may be the same array. */
void lc_fir_process(lc_fir_state_t *state, const int16_t *in, int16_t *out, uint32_t count);

#endif /* LC_FIR_H */
