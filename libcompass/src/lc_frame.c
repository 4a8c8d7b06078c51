/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_frame: see lc_frame.h.
 */

#include "lc_frame.h"
#include "lc_fixed.h"

/* The methods a kind accepts, one bit per method code (none for an unknown kind). */
static uint32_t lc_frame_methods(uint8_t kind)
{
    uint32_t mask;
    if (kind == LC_FRAME_MAG) {
        mask = ((uint32_t)1u << LC_CAL_METHOD_IDENTITY)
               | ((uint32_t)1u << LC_CAL_METHOD_MINMAX)
               | ((uint32_t)1u << LC_CAL_METHOD_ELLIPSE)
               | ((uint32_t)1u << LC_CAL_METHOD_ELLIPSOID)
               | ((uint32_t)1u << LC_CAL_METHOD_SPHERE);
    } else if (kind == LC_FRAME_ACCEL) {
        mask = ((uint32_t)1u << LC_CAL_METHOD_IDENTITY)
               | ((uint32_t)1u << LC_CAL_METHOD_ACCEL_SIX_POSITION)
               | ((uint32_t)1u << LC_CAL_METHOD_ACCEL_TUMBLE);
    } else if (kind == LC_FRAME_ALIGNMENT) {
        mask = ((uint32_t)1u << LC_CAL_METHOD_IDENTITY)
               | ((uint32_t)1u << LC_CAL_METHOD_ALIGNMENT);
    } else {
        mask = 0u;
    }
    return mask;
}

/* Gains d / 2^(15 - shift) within the spec's limits (d 2^shift in [891290, 1205862]),
   cross-axis terms |m| <= 3277 / 2^16 of their row's d. shift <= 15 (checked). */
static lc_cal_status_t lc_frame_accel_limits(const lc_cal_params_t *params)
{
    lc_cal_status_t status = LC_CAL_OK;
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        const int16_t diagonal = params->matrix[4u * i];
        if (diagonal <= 0) {
            status = LC_CAL_ERR_RANGE;
        } else {
            const uint32_t d = (uint32_t)diagonal;                 /* 1..32767 */
            const uint32_t gain = d << (params->shift & 15u);      /* < 2^30 */
            uint32_t j;
            if ((gain < 891290u) || (gain > 1205862u)) {
                status = LC_CAL_ERR_RANGE;
            }
            for (j = 0u; j < 3u; j++) {
                if (j != i) {
                    const uint32_t m = lc_magnitude32((int32_t)params->matrix[(3u * i) + j]);
                    if ((m << 16u) > (3277u * d)) {   /* <= 2^31, < 2^30 */
                        status = LC_CAL_ERR_RANGE;
                    }
                }
            }
        }
    }
    return status;
}

/* A rotation within quantisation, of at most the spec's angle. The entries are clamped to
   +-16385 first (a larger one is out of range anyway), which bounds every product below. */
static lc_cal_status_t lc_frame_rotation_limits(const lc_cal_params_t *params)
{
    lc_cal_status_t status = LC_CAL_OK;
    int32_t e[9];
    int64_t det;
    int32_t trace;
    uint32_t i;
    for (i = 0u; i < 9u; i++) {
        int32_t v = (int32_t)params->matrix[i];
        if (v > 16385) {
            v = 16385;
            status = LC_CAL_ERR_RANGE;
        } else if (v < -16385) {
            v = -16385;
            status = LC_CAL_ERR_RANGE;
        } else {
            /* a rotation's entry */
        }
        e[i] = v;
    }
    /* columns i, j: |dot| <= 3 (16385)^2 < 2^31 */
    for (i = 0u; i < 3u; i++) {
        uint32_t j;
        for (j = i; j < 3u; j++) {
            const int32_t dot = ((e[i] * e[j]) + (e[3u + i] * e[3u + j])) + (e[6u + i] * e[6u + j]);
            const int32_t target = (i == j) ? 268435456 : 0;
            const int32_t error = dot - target;
            if ((error > 32768) || (error < -32768)) {
                status = LC_CAL_ERR_RANGE;
            }
        }
    }
    det = ((int64_t)e[0] * (((int64_t)e[4] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[7])))
          - ((int64_t)e[1] * (((int64_t)e[3] * (int64_t)e[8]) - ((int64_t)e[5] * (int64_t)e[6])))
          + ((int64_t)e[2] * (((int64_t)e[3] * (int64_t)e[7]) - ((int64_t)e[4] * (int64_t)e[6])));
    trace = (e[0] + e[4]) + e[8];
    if ((det <= 0) || (trace < 48653)) {
        status = LC_CAL_ERR_RANGE;
    }
    return status;
}

lc_cal_status_t lc_frame_check(const lc_cal_params_t *params, uint8_t kind)
{
    lc_cal_status_t status = lc_cal_params_check(params);
    if (status == LC_CAL_OK) {
        /* method < LC_CAL_METHOD_COUNT after the check: the test states it for analysers */
        if ((params->method >= LC_CAL_METHOD_COUNT)
            || (((lc_frame_methods(kind) >> params->method) & 1u) == 0u)) {
            status = LC_CAL_ERR_PARAMS;
        } else if (kind == LC_FRAME_ACCEL) {
            if (params->method != LC_CAL_METHOD_IDENTITY) {
                status = lc_frame_accel_limits(params);
            }
        } else if (kind == LC_FRAME_ALIGNMENT) {
            if ((params->shift != 1u) || (params->offset[0] != 0) || (params->offset[1] != 0)
                || (params->offset[2] != 0)) {
                status = LC_CAL_ERR_PARAMS;
            } else {
                status = lc_frame_rotation_limits(params);
            }
        } else {
            /* a magnetometer struct: the method is all there is to check */
        }
    }
    return status;
}

/* sign * v as int16_t (sign +1 or -1); -(-32768) saturates (no checked alignment has it). */
static int16_t lc_frame_signed(int16_t v, int32_t sign)
{
    return lc_sat16(sign * (int32_t)v);
}

void lc_frame_alignment_sensor(const lc_cal_params_t *alignment, uint8_t sensor, lc_cal_params_t *out)
{
    int16_t r[9];
    uint32_t i;
    for (i = 0u; i < 9u; i++) {
        r[i] = alignment->matrix[i];
    }
    out->version = LC_CAL_PARAMS_VERSION;
    out->shift = alignment->shift;
    out->method = alignment->method;
    for (i = 0u; i < 3u; i++) {
        out->offset[i] = 0;
    }
    if (sensor == LC_FRAME_MAG) {
        /* P^T R P for the magnetometer's axis map (+x, +y, +z) */
        out->matrix[0] = lc_frame_signed(r[0], 1);
        out->matrix[1] = lc_frame_signed(r[1], 1);
        out->matrix[2] = lc_frame_signed(r[2], 1);
        out->matrix[3] = lc_frame_signed(r[3], 1);
        out->matrix[4] = lc_frame_signed(r[4], 1);
        out->matrix[5] = lc_frame_signed(r[5], 1);
        out->matrix[6] = lc_frame_signed(r[6], 1);
        out->matrix[7] = lc_frame_signed(r[7], 1);
        out->matrix[8] = lc_frame_signed(r[8], 1);
    } else {
        /* P^T R P for the accelerometer's axis map (+x, +y, +z) */
        out->matrix[0] = lc_frame_signed(r[0], 1);
        out->matrix[1] = lc_frame_signed(r[1], 1);
        out->matrix[2] = lc_frame_signed(r[2], 1);
        out->matrix[3] = lc_frame_signed(r[3], 1);
        out->matrix[4] = lc_frame_signed(r[4], 1);
        out->matrix[5] = lc_frame_signed(r[5], 1);
        out->matrix[6] = lc_frame_signed(r[6], 1);
        out->matrix[7] = lc_frame_signed(r[7], 1);
        out->matrix[8] = lc_frame_signed(r[8], 1);
    }
    out->reserved = 0u;
    lc_cal_params_seal(out);
}

uint8_t lc_frame_is_identity(const lc_cal_params_t *params)
{
    uint8_t identity = 0u;
    if ((params->shift >= 1u) && (params->shift <= 15u) && (params->offset[0] == 0) && (params->offset[1] == 0)
        && (params->offset[2] == 0)) {
        const uint32_t unit_bits = (uint32_t)1u << (15u - (uint32_t)params->shift);   /* 1..16384 */
        const int16_t one = (int16_t)unit_bits;
        uint32_t i;
        identity = 1u;
        for (i = 0u; i < 9u; i++) {
            const int16_t unit = ((i == 0u) || (i == 4u) || (i == 8u)) ? one : (int16_t)0;
            if (params->matrix[i] != unit) {
                identity = 0u;
            }
        }
    }
    return identity;
}
