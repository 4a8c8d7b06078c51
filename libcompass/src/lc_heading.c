/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_heading: see lc_heading.h.
 */

#include "lc_heading.h"
#include "lc_atan2.h"
#include "lc_fixed.h"

/* The declination added to the magnetic heading, as a uint16_t binary angle (mod 65536):
   the spec's until lc_heading_set_declination() changes it. */
static uint16_t lc_heading_declination_offset = 65354u;

/*
 * Scale v (not all zero, |v_i| <= 32768) by 2^k so that max |v_i| is in [2^14, 2^15]:
 * b = the bit length of the largest |v_i| (that of the OR of the magnitudes), k = 15 - b
 * when b < 15, else 0 (-32768 stays). A multiplication by 2^k (exact: no shift of a
 * signed value); every scaled value is within int16_t, so the saturation changes nothing
 * (one SSAT on ARMv7-M) and states the bound for static analysers: every product of two
 * normalised values fits int32_t.
 */
static void lc_heading_normalise(int32_t v[3])
{
    const uint32_t bits = lc_bit_length32((lc_magnitude32(v[0]) | lc_magnitude32(v[1])) | lc_magnitude32(v[2]));
    if (bits < 15u) {
        const uint32_t power = (uint32_t)1u << (15u - bits);   /* 2^k <= 2^15 */
        const int32_t scale = (int32_t)power;
        v[0] = (int32_t)lc_sat16(v[0] * scale);
        v[1] = (int32_t)lc_sat16(v[1] * scale);
        v[2] = (int32_t)lc_sat16(v[2] * scale);
    }
}

/* A binary angle in [-90, 90] deg (from atan2 with x >= 0) as int16_t. */
static int16_t lc_heading_signed(uint16_t angle)
{
    int32_t value = (int32_t)angle;
    if (value > 32767) {
        value = value - 65536;
    }
    return (int16_t)value;
}

/* Thesis (2-5) pitch and roll from the normalised down vector d. */
static void lc_heading_tilt(const int32_t d[3], lc_heading_t *out)
{
    const uint32_t ax = lc_magnitude32(d[0]);
    const uint32_t ay = lc_magnitude32(d[1]);
    const uint32_t az = lc_magnitude32(d[2]);
    const uint32_t sx = ax * ax;
    const uint32_t sy = ay * ay;
    const uint32_t sz = az * az;
    /* each square <= 2^30, so a sum of two fits uint32_t */
    const uint32_t r_yz = lc_sqrt_round32(sy + sz);
    const uint32_t r_xz = lc_sqrt_round32(sx + sz);
    out->pitch = lc_heading_signed(lc_atan2_32(-d[0], (int32_t)r_yz));
    out->roll = lc_heading_signed(lc_atan2_32(d[1], (int32_t)r_xz));
}

/* atan2 of an int64 pair (not both 0): truncate the magnitudes to their top 16 bits. */
static uint16_t lc_heading_atan2_64(int64_t y, int64_t x)
{
    uint64_t my = lc_magnitude64(y);
    uint64_t mx = lc_magnitude64(x);
    uint64_t big = my;
    uint32_t bits;
    int32_t ys;
    int32_t xs;
    if (mx > big) {
        big = mx;
    }
    bits = lc_bit_length64(big);
    if (bits > 16u) {
        const uint32_t shift = bits - 16u;
        my = my >> shift;
        mx = mx >> shift;
    }
    /* both < 2^16 now: the masks change nothing and state the bound for analysers */
    my = my & 0xFFFFu;
    mx = mx & 0xFFFFu;
    ys = (int32_t)my;
    xs = (int32_t)mx;
    if (y < 0) {
        ys = -ys;
    }
    if (x < 0) {
        xs = -xs;
    }
    return lc_atan2_32(ys, xs);
}

/* Heading from the normalised down vector d and field m (both non-zero). */
static uint8_t lc_heading_compass(const int32_t d[3], const int32_t m[3], lc_heading_t *out)
{
    /* e = d x m: |d_i m_j| <= 2^30 fits int32_t, the differences need int64_t */
    const int32_t p0 = d[1] * m[2];
    const int32_t q0 = d[2] * m[1];
    const int32_t p1 = d[2] * m[0];
    const int32_t q1 = d[0] * m[2];
    const int32_t p2 = d[0] * m[1];
    const int32_t q2 = d[1] * m[0];
    const int64_t ex = (int64_t)p0 - (int64_t)q0;
    const int64_t ey = (int64_t)p1 - (int64_t)q1;
    const int64_t ez = (int64_t)p2 - (int64_t)q2;
    uint8_t status;
    if ((ex == 0) && (ey == 0) && (ez == 0)) {
        status = LC_HEADING_FIELD_VERTICAL;
    } else {
        const uint32_t ax = lc_magnitude32(d[0]);
        const uint32_t ay = lc_magnitude32(d[1]);
        const uint32_t az = lc_magnitude32(d[2]);
        /* |d|^2 <= 3 * 2^30 < 2^32; g = round(|d|) <= 56756 */
        const uint32_t g = lc_sqrt_round32(((ax * ax) + (ay * ay)) + (az * az));
        /* east = e_x |d|, north = (e x d)_x: both < 2^48 in magnitude, exact */
        const int64_t east = ex * (int64_t)g;
        const int64_t north = (ey * (int64_t)d[2]) - (ez * (int64_t)d[1]);
        if ((east == 0) && (north == 0)) {
            status = LC_HEADING_AXIS_VERTICAL;
        } else {
            const uint16_t angle = lc_heading_atan2_64(east, north);
            out->magnetic = angle;
            out->true_heading = (uint16_t)(((uint32_t)angle + (uint32_t)lc_heading_declination_offset) & 0xFFFFu);
            status = LC_HEADING_OK;
        }
    }
    return status;
}

static uint8_t lc_heading_impl(const int16_t mag[3], const int16_t acc[3], lc_heading_t *out)
{
    int32_t d[3];
    int32_t m[3];
    uint8_t status;
    /* down = -(accelerometer), both mapped to body axes */
    d[0] = -(int32_t)acc[0];
    d[1] = -(int32_t)acc[1];
    d[2] = -(int32_t)acc[2];
    m[0] = (int32_t)mag[0];
    m[1] = (int32_t)mag[1];
    m[2] = (int32_t)mag[2];
    out->magnetic = 0u;
    out->true_heading = 0u;
    out->pitch = 0;
    out->roll = 0;
    if ((d[0] == 0) && (d[1] == 0) && (d[2] == 0)) {
        status = LC_HEADING_NO_GRAVITY;
    } else {
        lc_heading_normalise(d);
        lc_heading_tilt(d, out);
        if ((m[0] == 0) && (m[1] == 0) && (m[2] == 0)) {
            status = LC_HEADING_NO_FIELD;
        } else {
            lc_heading_normalise(m);
            status = lc_heading_compass(d, m, out);
        }
    }
    out->status = status;
    return status;
}

uint8_t lc_heading(const int16_t mag[3], const int16_t acc[3], lc_heading_t *out)
{
    return lc_heading_impl(mag, acc, out);
}

void lc_heading_set_declination(int16_t declination)
{
    /* the two's complement bits of the signed angle, without an out-of-range conversion */
    const int32_t offset = (int32_t)declination + 65536;   /* > 0 */
    lc_heading_declination_offset = (uint16_t)((uint32_t)offset & 0xFFFFu);
}

int16_t lc_heading_declination(void)
{
    int32_t value = (int32_t)lc_heading_declination_offset;
    if (value > 32767) {
        value = value - 65536;
    }
    return (int16_t)value;
}

void lc_heading_process(const int16_t *mag, const int16_t *acc, lc_heading_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        (void)lc_heading_impl(&mag[3u * i], &acc[3u * i], &out[i]);
    }
}
