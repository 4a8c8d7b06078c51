/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_atan2: four-quadrant arctangent as a binary angle.
 *
 *   lc_atan2(y, x) = atan2(y, x) mapped to [0, 360) deg,  65536 = 360 deg,  1 LSB = 0.00549316406 deg
 *
 * the direction of the vector (x, y) counter-clockwise from +x, as C's atan2(y, x) but
 * in [0, 360): (1, 0) -> 0, (0, 1) -> 16384 (90 deg), (-1, 0) -> 32768, (0, -1) ->
 * 49152.
 *
 * Formats: y and x are int16_t (any value, -32768 included; only their ratio matters,
 * any scale) for lc_atan2, int32_t (any value, INT32_MIN included) for lc_atan2_32. The
 * result is uint16_t, unsigned binary angle (Q16 of a turn).
 *
 * Defined for every input pair. (0, 0) has no direction and returns 0 by definition.
 * There is no overflow anywhere: magnitudes are taken in uint32_t (|-32768| = 32768),
 * all arithmetic is unsigned and no negative value is shifted.
 *
 * Method: octant reduction to a ratio t = min(|y|, |x|) / max(|y|, |x|) in [0, 1],
 * rounded to Q16 by one unsigned division, then a 129-entry uint16 table of atan over
 * [0, 1] (128 segments, entries in 1/4 LSB) with linear interpolation, 258 bytes of
 * flash; the octant angle is rounded to the nearest LSB and reflected into the right
 * octant and quadrant exactly. lc_atan2_32 first truncates both magnitudes to their top
 * 16 bits (the larger in [2^15, 2^16)), so it is exact in direction up to asin(2^-15).
 *
 * Error (proven at design time over every ratio that rounds to each of the 65536 Q16
 * values of t, so for all 2^32 int16 pairs): |lc_atan2(y, x) - atan2(y, x)| <=
 * 0.728133555 LSB = 0.00399975708 deg. lc_atan2_32: <= 1.04644344 LSB = 0.00574828551
 * deg for all int32 pairs (0.318309886 LSB of it from the truncation). The exhaustive
 * sweep of all 2^32 int16 pairs (compassgen sweep atan2) measures the actual maximum.
 *
 * Cost: one 32-bit unsigned division (UDIV on Cortex-M3), about 49 cycles by the
 * design's static Cortex-M3 model (not a measurement). No state; reentrant.
 */
#ifndef LC_ATAN2_H
#define LC_ATAN2_H

#include <stdint.h>

/* Binary angle of (x, y): atan2(y, x) in [0, 65536) = [0, 360) deg; (0, 0) gives 0. */
uint16_t lc_atan2(int16_t y, int16_t x);

/* The same for int32_t inputs (magnitudes truncated to 16 significant bits first). */
uint16_t lc_atan2_32(int32_t y, int32_t x);

/* out[i] = lc_atan2(y[i], x[i]) for i < count. */
void lc_atan2_process(const int16_t *y, const int16_t *x, uint16_t *out, uint32_t count);

#endif /* LC_ATAN2_H */
