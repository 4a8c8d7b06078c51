/* libFuzzer harness: lc_frame (which calibration struct may be used for what, the
   alignment in each sensor's axes, the identity test).

   Input: byte 0 selects: bits 0-1 the kind checked (3: an unknown kind); bit 2 a rotation
   built from bytes 1-3 (ZYX yaw, pitch, roll, int8 in 0.1 deg), quantised to Q14; bit 3
   an accelerometer calibration built from bytes 1-9 (gains nominal x (1 + int8/400),
   cross-axis int8/1000 of the gain); otherwise bytes [1, 41) are a struct image, sealed
   when bit 4 is set. Then int16 LE xyz vectors for the identity test.

   Checks: the status is OK or a documented refusal; a built rotation passes the
   ALIGNMENT check exactly when its angle is within the spec's limit (away from the
   boundary by what 3.5 LSB of the Q14 trace are in angle: the check allows 1.5 LSB for
   the rounding of the entries, and the built matrix has its own), whatever the axes; a built accelerometer calibration passes the ACCEL check exactly when every gain
   and cross-axis term is within the limits (0.2 % margins); a struct of another kind is
   refused with ERR_PARAMS; when lc_frame_is_identity says so, lc_cal_correct returns its
   input; lc_frame_alignment_sensor is the same in place, its output is sealed, and a
   struct that passes the ALIGNMENT check gives copies that pass it too. */
#include <math.h>

#include "fuzz_common.h"
#include "fuzz_bounds.h"
#include "lc_frame.h"

#define DEG (M_PI / 180.0)

static int16_t q14(double v) { return (int16_t)floor(v * 16384.0 + 0.5); }

static double build_rotation(const uint8_t *b, lc_cal_params_t *p)
{
    const double y = (int8_t)b[0] * 0.1 * DEG, pt = (int8_t)b[1] * 0.1 * DEG, r = (int8_t)b[2] * 0.1 * DEG;
    const double cy = cos(y), sy = sin(y), cp = cos(pt), sp = sin(pt), cr = cos(r), sr = sin(r);
    const double m[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                         sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                         -sp, cp * sr, cp * cr};
    int i;
    lc_cal_params_identity(p);
    p->method = LC_CAL_METHOD_ALIGNMENT;
    for (i = 0; i < 9; i++) p->matrix[i] = q14(m[i]);
    lc_cal_params_seal(p);
    return acos(fmin(1.0, fmax(-1.0, (m[0] + m[4] + m[8] - 1.0) / 2.0))) / DEG;
}

/* 1 inside the limits, 0 outside, -1 too close to a limit to tell. */
static int build_accel(const uint8_t *b, lc_cal_params_t *p)
{
    const double g = FB_FRAME_NOMINAL_GAIN;
    unsigned shift = 0u;
    int i, j, inside = 1;
    double m[9];
    for (i = 0; i < 3; i++) {
        const double gain = g * (1.0 + (int8_t)b[i] / 400.0);
        const double rel = fabs(gain / g - 1.0);
        m[4 * i] = gain;
        if (rel > FB_FRAME_MAX_GAIN_ERROR * 1.002) inside = 0;
        else if (rel > FB_FRAME_MAX_GAIN_ERROR * 0.998 && inside) inside = -1;
    }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (i != j) {
                const double c = (int8_t)b[3 + 2 * i + j - (j > i)] / 1000.0;
                m[3 * i + j] = c * m[4 * i];
                if (fabs(c) > FB_FRAME_MAX_CROSS_AXIS * 1.002 + 1e-4) inside = 0;
                else if (fabs(c) > FB_FRAME_MAX_CROSS_AXIS * 0.998 - 1e-4 && inside) inside = -1;
            }
    while (shift < 15u) {
        int fits = 1;
        for (i = 0; i < 9; i++) if (fabs(m[i]) * (double)(1u << (15u - shift)) > 32767.0) fits = 0;
        if (fits) break;
        shift++;
    }
    lc_cal_params_identity(p);
    p->method = LC_CAL_METHOD_ACCEL_SIX_POSITION;
    p->shift = (uint8_t)shift;
    for (i = 0; i < 9; i++) p->matrix[i] = (int16_t)floor(m[i] * (double)(1u << (15u - shift)) + 0.5);
    lc_cal_params_seal(p);
    return inside;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t region[41];
    lc_cal_params_t p, out, again;
    const uint8_t kind = size > 0 ? (uint8_t)(data[0] & 3u) : 0u;
    uint8_t st;
    size_t i, start = 41;
    memset(region, 0, sizeof region);
    memcpy(region, data, size < sizeof region ? size : sizeof region);
    if (region[0] & 4u) {
        /* the check accepts a Q14 trace down to 1.5 LSB below the limit's, and this matrix's
           own rounding moves its trace by up to 1.5 LSB: 3.5 LSB of margin in angle */
        const double margin = (3.5 / 16384.0) / (2.0 * sin(FB_FRAME_MAX_ALIGNMENT_DEG * DEG)) / DEG;
        const double angle = build_rotation(region + 1, &p);
        st = lc_frame_check(&p, LC_FRAME_ALIGNMENT);
        if (angle < FB_FRAME_MAX_ALIGNMENT_DEG - margin)
            FUZZ_CHECK(st == LC_CAL_OK, "rotation of %f deg refused (%u)", angle, st);
        if (angle > FB_FRAME_MAX_ALIGNMENT_DEG + margin)
            FUZZ_CHECK(st == LC_CAL_ERR_RANGE, "rotation of %f deg gave %u", angle, st);
        FUZZ_CHECK(lc_frame_check(&p, LC_FRAME_ACCEL) == LC_CAL_ERR_PARAMS, "an alignment passed as ACCEL");
        start = 4;
    } else if (region[0] & 8u) {
        const int inside = build_accel(region + 1, &p);
        st = lc_frame_check(&p, LC_FRAME_ACCEL);
        if (inside == 1) FUZZ_CHECK(st == LC_CAL_OK, "accelerometer calibration inside the limits refused (%u)", st);
        if (inside == 0) FUZZ_CHECK(st == LC_CAL_ERR_RANGE, "accelerometer calibration outside the limits gave %u", st);
        FUZZ_CHECK(lc_frame_check(&p, LC_FRAME_MAG) == LC_CAL_ERR_PARAMS, "an accelerometer struct passed as MAG");
        start = 10;
    } else {
        memcpy(&p, region + 1, sizeof p);
        if (region[0] & 16u) lc_cal_params_seal(&p);
    }
    st = lc_frame_check(&p, kind);
    FUZZ_CHECK(st <= LC_CAL_ERR_RANGE, "status %u", st);
    if (kind == 3u) FUZZ_CHECK(st != LC_CAL_OK, "unknown kind accepted");
    if (st == LC_CAL_OK) FUZZ_CHECK(lc_cal_params_check(&p) == LC_CAL_OK, "frame OK but cal check fails");

    lc_frame_alignment_sensor(&p, LC_FRAME_MAG, &out);
    again = p;
    lc_frame_alignment_sensor(&again, LC_FRAME_MAG, &again);
    FUZZ_CHECK(memcmp(&out, &again, sizeof out) == 0, "in place differs");
    FUZZ_CHECK(out.checksum == lc_cal_params_checksum(&out), "copy not sealed");
    if (lc_frame_check(&p, LC_FRAME_ALIGNMENT) == LC_CAL_OK) {
        FUZZ_CHECK(lc_frame_check(&out, LC_FRAME_ALIGNMENT) == LC_CAL_OK, "mag copy of a valid alignment refused");
        lc_frame_alignment_sensor(&p, LC_FRAME_ACCEL, &out);
        FUZZ_CHECK(lc_frame_check(&out, LC_FRAME_ALIGNMENT) == LC_CAL_OK, "accel copy of a valid alignment refused");
    }
    if (lc_frame_is_identity(&p)) {
        for (i = start; i + 6 <= size; i += 6) {
            int16_t v[3], w[3];
            int j;
            for (j = 0; j < 3; j++) v[j] = fz_i16(data + i + 2 * j);
            lc_cal_correct(&p, v, w);
            FUZZ_CHECK(memcmp(v, w, sizeof v) == 0, "identity struct changed a vector");
        }
    }
    return 0;
}
