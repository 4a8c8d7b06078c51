/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_atan2: see lc_atan2.h.
 */

#include "lc_atan2.h"
#include "lc_fixed.h"
#include <stdbool.h>

/*
 * Octant angle in LSB (0..8192 = 0..45 deg) of num / den, 0 <= num < den <= 65535 (the
 * quadrant handles num == den): t = round(num * 2^16 / den) <= 65535, num * 2^16 + den / 2 < 2^32.
 */
static uint32_t lc_atan2_octant(uint32_t num, uint32_t den)
{
    /* round(atan(i / 128) * 32768 / pi * 4), i = 0..128 */
    static const LC_ROM uint16_t lc_atan2_table[129] = {
            0,   326,   652,   978,  1303,  1629,  1954,  2279,  2604,  2929,
         3253,  3577,  3900,  4223,  4545,  4867,  5188,  5509,  5829,  6148,
         6467,  6784,  7101,  7418,  7733,  8047,  8361,  8673,  8985,  9296,
         9605,  9914, 10221, 10527, 10832, 11136, 11439, 11740, 12040, 12339,
        12637, 12933, 13228, 13522, 13814, 14105, 14394, 14682, 14968, 15253,
        15537, 15819, 16100, 16379, 16656, 16932, 17206, 17479, 17750, 18020,
        18288, 18554, 18819, 19083, 19344, 19604, 19862, 20119, 20374, 20627,
        20879, 21129, 21378, 21624, 21870, 22113, 22355, 22595, 22834, 23070,
        23306, 23539, 23771, 24001, 24230, 24457, 24682, 24906, 25128, 25349,
        25568, 25785, 26001, 26215, 26427, 26638, 26848, 27056, 27262, 27467,
        27670, 27871, 28072, 28270, 28467, 28663, 28857, 29050, 29241, 29430,
        29619, 29805, 29991, 30175, 30357, 30538, 30718, 30896, 31073, 31248,
        31423, 31595, 31767, 31937, 32106, 32273, 32439, 32604, 32768
    };
    const uint32_t t = ((num << 16u) + (den >> 1u)) / den;
    /* t <= 65535, so the mask changes nothing: it states the table bound for analysers */
    const uint32_t i = (t >> 9u) & 127u;
    const uint32_t f = t & 511u;
    const uint32_t lo = (uint32_t)lc_atan2_table[i];
    const uint32_t hi = (uint32_t)lc_atan2_table[i + 1u];
    const uint32_t acc = ((lo << 9u) + ((hi - lo) * f)) + 1024u;
    const uint32_t angle = acc >> 11u;
    return angle;
}

/*
 * First-quadrant angle of magnitudes (ay, ax), each <= 65535, reflected into the quadrant
 * of the signs. The octant reduction keeps the ratio < 1; equal magnitudes are 45 deg
 * here (no test in the octant on the common path); (0, 0) gives 0.
 */
static uint16_t lc_atan2_quadrant(uint32_t ay, uint32_t ax, bool y_negative, bool x_negative)
{
    uint32_t angle;
    if (ay > ax) {
        angle = 16384u - lc_atan2_octant(ax, ay);
    } else if (ay < ax) {
        angle = lc_atan2_octant(ay, ax);
    } else if (ax != 0u) {
        angle = 8192u;
    } else {
        angle = 0u;
    }
    if (x_negative) {
        angle = 32768u - angle;
    }
    if (y_negative) {
        angle = 65536u - angle;
    }
    return (uint16_t)(angle & 0xFFFFu);
}

uint16_t lc_atan2(int16_t y, int16_t x)
{
    const uint32_t ay = lc_magnitude32((int32_t)y);
    const uint32_t ax = lc_magnitude32((int32_t)x);
    return lc_atan2_quadrant(ay, ax, y < 0, x < 0);
}

uint16_t lc_atan2_32(int32_t y, int32_t x)
{
    uint32_t ay = lc_magnitude32(y);
    uint32_t ax = lc_magnitude32(x);
    uint32_t big = ay;
    if (ax > big) {
        big = ax;
    }
    /* magnitudes < 2^16 (the tilt's pairs) go to the core as they are: no bit length */
    if (big > 0xFFFFu) {
        const uint32_t shift = lc_bit_length32(big) - 16u;
        ay = ay >> shift;
        ax = ax >> shift;
    }
    return lc_atan2_quadrant(ay, ax, y < 0, x < 0);
}

void lc_atan2_process(const int16_t *y, const int16_t *x, uint16_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        /* the body of lc_atan2 (calling it would give it a caller in this file: MISRA 8.7) */
        out[i] = lc_atan2_quadrant(lc_magnitude32((int32_t)y[i]), lc_magnitude32((int32_t)x[i]),
                                   y[i] < 0, x[i] < 0);
    }
}
