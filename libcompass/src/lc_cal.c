/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal: parameter struct and correction; see lc_cal.h.
 */

#include "lc_cal.h"
#include "lc_fixed.h"

/* CRC-32 (reflected, polynomial 0xEDB88320) of the low `bytes` bytes of value, LSB first. */
static uint32_t lc_cal_crc_update(uint32_t crc, uint32_t value, uint32_t bytes)
{
    uint32_t c = crc;
    uint32_t v = value;
    uint32_t i;
    for (i = 0u; i < bytes; i++) {
        uint32_t k;
        c = c ^ (v & 0xFFu);
        for (k = 0u; k < 8u; k++) {
            if ((c & 1u) != 0u) {
                c = (c >> 1u) ^ 0xEDB88320u;
            } else {
                c = c >> 1u;
            }
        }
        v = v >> 8u;
    }
    return c;
}

static uint32_t lc_cal_checksum_impl(const lc_cal_params_t *params)
{
    uint32_t crc = 0xFFFFFFFFu;
    uint32_t i;
    crc = lc_cal_crc_update(crc, (uint32_t)params->version, 2u);
    crc = lc_cal_crc_update(crc, (uint32_t)params->shift, 1u);
    crc = lc_cal_crc_update(crc, (uint32_t)params->method, 1u);
    for (i = 0u; i < 3u; i++) {
        crc = lc_cal_crc_update(crc, (uint32_t)params->offset[i], 4u);
    }
    for (i = 0u; i < 9u; i++) {
        const uint16_t m = (uint16_t)params->matrix[i];
        crc = lc_cal_crc_update(crc, (uint32_t)m, 2u);
    }
    crc = lc_cal_crc_update(crc, (uint32_t)params->reserved, 2u);
    return crc ^ 0xFFFFFFFFu;
}

static int16_t lc_cal_sat16_64(int64_t value)
{
    int16_t result;
    if (value > (int64_t)INT16_MAX) {
        result = INT16_MAX;
    } else if (value < (int64_t)INT16_MIN) {
        result = (int16_t)INT16_MIN;  /* cast: an int expression where int has 16 bits (MISRA 10.3) */
    } else {
        result = (int16_t)value;
    }
    return result;
}

uint32_t lc_cal_params_checksum(const lc_cal_params_t *params)
{
    return lc_cal_checksum_impl(params);
}

void lc_cal_params_seal(lc_cal_params_t *params)
{
    params->checksum = lc_cal_checksum_impl(params);
}

void lc_cal_params_identity(lc_cal_params_t *params)
{
    uint32_t i;
    params->version = LC_CAL_PARAMS_VERSION;
    params->shift = 1u;
    params->method = LC_CAL_METHOD_IDENTITY;
    for (i = 0u; i < 3u; i++) {
        params->offset[i] = 0;
    }
    for (i = 0u; i < 9u; i++) {
        params->matrix[i] = 0;
    }
    params->matrix[0] = 16384;
    params->matrix[4] = 16384;
    params->matrix[8] = 16384;
    params->reserved = 0u;
    params->checksum = lc_cal_checksum_impl(params);
}

lc_cal_status_t lc_cal_params_check(const lc_cal_params_t *params)
{
    lc_cal_status_t status = LC_CAL_OK;
    if (params->version != LC_CAL_PARAMS_VERSION) {
        status = LC_CAL_ERR_VERSION;
    } else if (params->checksum != lc_cal_checksum_impl(params)) {
        status = LC_CAL_ERR_CHECKSUM;
    } else if ((params->shift > 15u) || (params->method >= LC_CAL_METHOD_COUNT) || (params->reserved != 0u)) {
        status = LC_CAL_ERR_PARAMS;
    } else {
        uint32_t i;
        for (i = 0u; i < 3u; i++) {
            if ((params->offset[i] > 8388608) || (params->offset[i] < -8388608)) {
                status = LC_CAL_ERR_PARAMS;
            }
        }
    }
    return status;
}

/* d_j = 256 raw_j - offset_j for offsets within +-2^23 (every struct that passes
   lc_cal_params_check): |d| <= 2^24 fits int32_t, so each product of a row is one
   32 x 32 -> 64-bit multiply (SMULL/SMLAL on the Cortex-M3), not a 64 x 64 one. Written
   out beside the general path below: a row helper shared by both, taking int64_t d, loses
   that (measured: no saving). */
static void lc_cal_correct_small(const lc_cal_params_t *params, const int16_t raw[3], uint32_t shift,
                                 int16_t out[3])
{
    int32_t d[3];
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        d[i] = ((int32_t)raw[i] * 256) - params->offset[i];
    }
    for (i = 0u; i < 3u; i++) {
        const uint32_t row = 3u * i;
        int64_t acc = (int64_t)params->matrix[row] * (int64_t)d[0];
        acc += (int64_t)params->matrix[row + 1u] * (int64_t)d[1];
        acc += (int64_t)params->matrix[row + 2u] * (int64_t)d[2];
        out[i] = lc_cal_sat16_64(lc_round_shift64(acc, shift));
    }
}

/* The same for any offset (|d| < 2^32 in int64_t): defined for every struct content. */
static void lc_cal_correct_any(const lc_cal_params_t *params, const int16_t raw[3], uint32_t shift,
                               int16_t out[3])
{
    int64_t d[3];
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        d[i] = ((int64_t)raw[i] * 256) - (int64_t)params->offset[i];
    }
    for (i = 0u; i < 3u; i++) {
        const uint32_t row = 3u * i;
        int64_t acc = (int64_t)params->matrix[row] * d[0];
        acc += (int64_t)params->matrix[row + 1u] * d[1];
        acc += (int64_t)params->matrix[row + 2u] * d[2];
        out[i] = lc_cal_sat16_64(lc_round_shift64(acc, shift));
    }
}

void lc_cal_correct(const lc_cal_params_t *params, const int16_t raw[3], int16_t out[3])
{
    const uint32_t shift = 23u - ((uint32_t)params->shift & 15u);
    const int32_t limit = 8388608;
    if ((params->offset[0] <= limit) && (params->offset[0] >= -limit) && (params->offset[1] <= limit)
        && (params->offset[1] >= -limit) && (params->offset[2] <= limit) && (params->offset[2] >= -limit)) {
        lc_cal_correct_small(params, raw, shift, out);
    } else {
        lc_cal_correct_any(params, raw, shift, out);
    }
}
