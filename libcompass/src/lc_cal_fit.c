/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal: on-device min/max and ellipse calibration; see lc_cal.h.
 */

#include "lc_cal_num.h"
#include "lc_fixed.h"

#define LC_CAL_FIT_Q24 16777216LL
#define LC_CAL_FIT_Q30 1073741824LL
#define LC_CAL_FIT_E_LIMIT 18014398509481984LL
#define LC_CAL_FIT_K_LIMIT 70368744177664LL
#define LC_CAL_FIT_K_TOTAL_LIMIT 281474976710656LL
#define LC_CAL_FIT_OFFSET_LIMIT 8388608

/* The vertical field of a level turn, Q8 counts: the z level minus the state's z offset. */
static int64_t lc_cal_fit_vertical(int64_t z_level_q8, int32_t z_offset)
{
    return z_level_q8 - (int64_t)z_offset;
}

/* ---- min/max --------------------------------------------------------------------- */

void lc_cal_minmax_init(lc_cal_minmax_t *state)
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        state->min[i] = INT16_MAX;
        state->max[i] = INT16_MIN;
    }
    state->z_offset = 0;
    state->count = 0u;
}

void lc_cal_minmax_add(lc_cal_minmax_t *state, const int16_t raw[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        if (raw[i] < state->min[i]) {
            state->min[i] = raw[i];
        }
        if (raw[i] > state->max[i]) {
            state->max[i] = raw[i];
        }
    }
    if (state->count < 0xFFFFFFFFu) {
        state->count++;
    }
}

lc_cal_status_t lc_cal_minmax_finish(const lc_cal_minmax_t *state, uint8_t axes, uint16_t radius,
                                     lc_cal_params_t *params)
{
    lc_cal_status_t status = LC_CAL_OK;
    if (((axes != 2u) && (axes != 3u)) || (radius > LC_CAL_MAX_RADIUS)
        || (state->z_offset > LC_CAL_FIT_OFFSET_LIMIT) || (state->z_offset < -LC_CAL_FIT_OFFSET_LIMIT)) {
        status = LC_CAL_ERR_PARAMS;
    } else if (state->count < 4u) {
        status = LC_CAL_ERR_TOO_FEW;
    } else {
        int64_t span[3];
        int64_t widest = 0;
        int64_t gain[3] = { 0 };
        int64_t num;
        uint32_t i;
        for (i = 0u; i < 3u; i++) {
            span[i] = (int64_t)state->max[i] - (int64_t)state->min[i];
            if ((i < (uint32_t)axes) && (span[i] > widest)) {
                widest = span[i];
            }
        }
        for (i = 0u; i < (uint32_t)axes; i++) {
            if (span[i] < 2) {
                status = LC_CAL_ERR_DEGENERATE;
            }
        }
        num = widest * LC_CAL_FIT_Q24;
        if (radius != 0u) {
            num = (2 * (int64_t)radius) * LC_CAL_FIT_Q24;
        }
        if ((status == LC_CAL_OK) && (axes == 2u)) {
            /* level check: a z range above sqrt(span_x span_y) / 2 is no level turn */
            const int64_t spans = span[0] * span[1];
            if ((4 * (span[2] * span[2])) > spans) {
                status = LC_CAL_ERR_PLANE;
            } else if (radius != 0u) {
                /* the horizontal radius radius H / F, H^2 = span_x span_y / 4, F^2 = H^2 + V^2 */
                const int64_t z_level = ((int64_t)state->max[2] + (int64_t)state->min[2]) * 128;
                const int64_t v = lc_cal_fit_vertical(z_level, state->z_offset);
                const int64_t horizontal = spans * 16384;
                int64_t ratio2 = 0;
                (void)lc_cal_num_muldiv(horizontal, 281474976710656LL, horizontal + (v * v), &ratio2);
                num = (2 * (int64_t)radius) * lc_cal_num_sqrt(ratio2);
            } else {
                /* thesis scale: the widest span kept */
            }
        }
        if (status == LC_CAL_OK) {
            int16_t entry[4] = { 0 };
            int64_t ordered[4] = { 0 };
            uint8_t shift = 0u;
            for (i = 0u; i < (uint32_t)axes; i++) {
                (void)lc_cal_num_muldiv(num, 1, span[i], &gain[i]);
            }
            if (axes == 2u) {
                /* z: the geometric-mean gain num / sqrt(span_x span_y); the root in Q15 */
                const int64_t root = lc_cal_num_sqrt((span[0] * span[1]) * LC_CAL_FIT_Q30);
                (void)lc_cal_num_muldiv(num, 32768, root, &gain[2]);
            }
            ordered[0] = gain[0];
            ordered[2] = gain[1];
            ordered[3] = gain[2];
            if (lc_cal_num_quantise(ordered, 4u, &shift, entry) == 0u) {
                status = LC_CAL_ERR_RANGE;
            } else {
                int32_t offset[3] = { 0 };
                const int16_t upper[6] = { entry[0], 0, 0, entry[2], 0, entry[3] };
                for (i = 0u; i < (uint32_t)axes; i++) {
                    offset[i] = ((int32_t)state->max[i] + (int32_t)state->min[i]) * 128;
                }
                if (axes == 2u) {
                    offset[2] = state->z_offset;
                }
                lc_cal_num_store(params, LC_CAL_METHOD_MINMAX, shift, offset, upper);
            }
        }
    }
    return status;
}

/* ---- incremental ellipse fit ----------------------------------------------------- */

void lc_cal_ellipse_init(lc_cal_ellipse_t *state)
{
    uint32_t i;
    for (i = 0u; i < 15u; i++) {
        state->moment[i].lo = 0U;
        state->moment[i].hi = 0U;
    }
    for (i = 0u; i < 3u; i++) {
        state->min[i] = 0;
        state->max[i] = 0;
    }
    state->sum_z = 0;
    state->z_offset = 0;
    state->count = 0u;
    state->rejected = 0u;
}

lc_cal_status_t lc_cal_ellipse_add(lc_cal_ellipse_t *state, const int16_t raw[3])
{
    lc_cal_status_t status = LC_CAL_OK;
    if (state->count >= LC_CAL_ELLIPSE_MAX_SAMPLES) {
        if (state->rejected < 0xFFFFFFFFu) {
            state->rejected++;
        }
        status = LC_CAL_ERR_RANGE;
    } else {
        /* |x|, |y| <= 2^15: every 4th-order term <= 2^60, the sums exact in 128 bits */
        const int64_t x1 = (int64_t)raw[0];
        const int64_t x2 = x1 * x1;
        const int64_t x3 = x2 * x1;
        const int64_t x4 = x2 * x2;
        const int64_t y1 = (int64_t)raw[1];
        const int64_t y2 = y1 * y1;
        const int64_t y3 = y2 * y1;
        const int64_t y4 = y2 * y2;
        uint32_t i;
        lc_cal_num_accumulate(&state->moment[0], 1);
        lc_cal_num_accumulate(&state->moment[1], x1);
        lc_cal_num_accumulate(&state->moment[2], y1);
        lc_cal_num_accumulate(&state->moment[3], x2);
        lc_cal_num_accumulate(&state->moment[4], x1 * y1);
        lc_cal_num_accumulate(&state->moment[5], y2);
        lc_cal_num_accumulate(&state->moment[6], x3);
        lc_cal_num_accumulate(&state->moment[7], x2 * y1);
        lc_cal_num_accumulate(&state->moment[8], x1 * y2);
        lc_cal_num_accumulate(&state->moment[9], y3);
        lc_cal_num_accumulate(&state->moment[10], x4);
        lc_cal_num_accumulate(&state->moment[11], x3 * y1);
        lc_cal_num_accumulate(&state->moment[12], x2 * y2);
        lc_cal_num_accumulate(&state->moment[13], x1 * y3);
        lc_cal_num_accumulate(&state->moment[14], y4);
        state->sum_z = lc_as_int64((uint64_t)state->sum_z + (uint64_t)(int64_t)raw[2]);
        if (state->count == 0u) {
            for (i = 0u; i < 3u; i++) {
                state->min[i] = raw[i];
                state->max[i] = raw[i];
            }
        }
        for (i = 0u; i < 3u; i++) {
            if (raw[i] < state->min[i]) {
                state->min[i] = raw[i];
            }
            if (raw[i] > state->max[i]) {
                state->max[i] = raw[i];
            }
        }
        state->count++;
    }
    return status;
}

int32_t lc_cal_ellipse_z_mean(const lc_cal_ellipse_t *state)
{
    int64_t mean = 0;
    int32_t result = 0;
    if (state->count != 0u) {
        (void)lc_cal_num_muldiv(state->sum_z, 256, (int64_t)state->count, &mean);
    }
    if ((mean <= LC_CAL_FIT_OFFSET_LIMIT) && (mean >= -LC_CAL_FIT_OFFSET_LIMIT)) {
        result = (int32_t)mean;
    }
    return result;
}

/* Centre, shape, level check, scale and coverage of the conic; params on success.
   box[] = xlo, xhi, ylo, yhi, cx, cy (the integer box centre), zrange = z max - min;
   the state's z sum and z offset give the vertical field. */
static lc_cal_status_t lc_cal_fit_map(const int64_t conic[5], const int32_t box[6], int64_t zrange,
                                      const lc_cal_ellipse_t *state, uint16_t radius, lc_cal_params_t *params)
{
    const int64_t a = conic[0];
    const int64_t b = conic[1];
    const int64_t c = conic[2];
    const int64_t d = conic[3];
    const int64_t e = conic[4];
    lc_cal_status_t status = LC_CAL_OK;
    uint8_t ok = 1u;
    int64_t det4 = 0;
    if (b <= 0) {
        status = LC_CAL_ERR_NOT_ELLIPSE;
    } else if ((a >= 268435456LL) || (a <= -268435456LL) || (b >= 1073741824LL) || (c >= 1099511627776LL)
               || (c <= -1099511627776LL) || (d >= 1099511627776LL) || (d <= -1099511627776LL)
               || (e >= LC_CAL_FIT_E_LIMIT) || (e <= -LC_CAL_FIT_E_LIMIT)) {
        status = LC_CAL_ERR_RANGE;
    } else {
        det4 = (4 * b) - lc_round_shift64(a * a, 24u);
        if (det4 <= 0) {
            status = LC_CAL_ERR_NOT_ELLIPSE;
        } else {
            /* Axis ratio <= 8: tr(Q)^2 / det(Q) <= 65^2 / 64, i.e. 256 (1 + B)^2 <= 4225 det4. */
            const int64_t trace = LC_CAL_FIT_Q24 + b;
            int64_t trace2 = 0;
            if ((lc_cal_num_muldiv(trace, trace, LC_CAL_FIT_Q24, &trace2) == 0u) || ((256 * trace2) > (4225 * det4))) {
                status = LC_CAL_ERR_RANGE;
            }
        }
    }
    if (status == LC_CAL_OK) {
        const int64_t u0 = lc_cal_num_add(lc_cal_num_md(a, d, det4, &ok), -lc_cal_num_md(2 * b, c, det4, &ok), &ok);
        const int64_t v0 = lc_cal_num_add(lc_cal_num_md(a, c, det4, &ok),
                                          -lc_cal_num_md(2 * LC_CAL_FIT_Q24, d, det4, &ok), &ok);
        int64_t k = 0;
        int64_t s = 0;
        if ((ok == 0u) || (u0 >= LC_CAL_FIT_Q30) || (u0 <= -LC_CAL_FIT_Q30) || (v0 >= LC_CAL_FIT_Q30)
            || (v0 <= -LC_CAL_FIT_Q30)) {
            status = LC_CAL_ERR_RANGE;
        } else {
            k = lc_cal_num_md(u0, u0, 65536, &ok);
            k = lc_cal_num_add(k, lc_cal_num_md(lc_cal_num_md(a, u0, LC_CAL_FIT_Q24, &ok), v0, 65536, &ok), &ok);
            k = lc_cal_num_add(k, lc_cal_num_md(lc_cal_num_md(b, v0, LC_CAL_FIT_Q24, &ok), v0, 65536, &ok), &ok);
            k = lc_cal_num_add(k, -(e * 256), &ok);
            s = lc_cal_num_sqrt(det4 * 4194304);
            if (k <= 0) {
                status = LC_CAL_ERR_NOT_ELLIPSE;
            } else if ((ok == 0u) || (k >= LC_CAL_FIT_K_LIMIT)) {
                status = LC_CAL_ERR_RANGE;
            } else if (lc_cal_num_md(zrange * zrange, s, 256, &ok) > k) {
                /* the z range exceeds the horizontal radius sqrt(k / sqrt(det Q)) */
                status = LC_CAL_ERR_PLANE;
            } else {
                /* nothing to reject */
            }
        }
        if (status == LC_CAL_OK) {
            const int64_t t = lc_cal_num_sqrt(((LC_CAL_FIT_Q24 + b) + (2 * s)) * LC_CAL_FIT_Q24);
            int64_t scale = 0;
            if (radius != 0u) {
                /* the total field F sqrt(k + sqrt(det Q) V^2) mapped to radius; V from the mean z */
                int64_t mean_z = 0;
                int64_t k_total = 0;
                if ((lc_cal_num_muldiv(state->sum_z, 256, (int64_t)state->count, &mean_z) == 0u)
                    || (mean_z > LC_CAL_FIT_OFFSET_LIMIT) || (mean_z < -LC_CAL_FIT_OFFSET_LIMIT)) {
                    ok = 0u;                       /* no mean of int16 samples */
                } else {
                    const int64_t v = lc_cal_fit_vertical(mean_z, state->z_offset);
                    k_total = lc_cal_num_add(k, lc_cal_num_md(s, v * v, LC_CAL_FIT_Q24, &ok), &ok);
                }
                if ((ok == 0u) || (k_total >= LC_CAL_FIT_K_TOTAL_LIMIT)) {
                    status = LC_CAL_ERR_RANGE;
                } else {
                    const uint64_t root = lc_cal_num_isqrt((uint64_t)k_total << 16U) & 0xFFFFFFFFU;
                    scale = lc_cal_num_md((int64_t)radius * LC_CAL_FIT_Q24, 65536, (int64_t)root, &ok);
                }
            } else {
                const int64_t diff = LC_CAL_FIT_Q24 - b;
                const int64_t spread = lc_cal_num_sqrt((diff * diff) + (a * a));
                const int64_t lambda = ((LC_CAL_FIT_Q24 + b) - spread) / 2;
                if (lambda <= 0) {
                    status = LC_CAL_ERR_NOT_ELLIPSE;
                } else {
                    scale = lc_cal_num_md(LC_CAL_FIT_Q24, LC_CAL_FIT_Q24, lc_cal_num_sqrt(lambda * LC_CAL_FIT_Q24),
                                          &ok);
                }
            }
            if (status == LC_CAL_OK) {
                int64_t gain[4];
                int16_t entry[4] = { 0 };
                uint8_t shift = 0u;
                gain[0] = lc_cal_num_md(scale, lc_cal_num_md(LC_CAL_FIT_Q24 + s, LC_CAL_FIT_Q24, t, &ok),
                                        LC_CAL_FIT_Q24, &ok);
                gain[1] = lc_cal_num_md(scale, lc_cal_num_md(a, 8388608, t, &ok), LC_CAL_FIT_Q24, &ok);
                gain[2] = lc_cal_num_md(scale, lc_cal_num_md(b + s, LC_CAL_FIT_Q24, t, &ok), LC_CAL_FIT_Q24, &ok);
                gain[3] = lc_cal_num_md(scale, lc_cal_num_sqrt(s * LC_CAL_FIT_Q24), LC_CAL_FIT_Q24, &ok);
                const uint8_t fits = lc_cal_num_quantise(gain, 4u, &shift, entry);
                /* Coverage: the samples reach 0.8 of the half-extent on all four sides. */
                const int64_t wx = lc_cal_num_sqrt(lc_cal_num_md(k, 4 * b, det4, &ok)) * 256;
                const int64_t wy = lc_cal_num_sqrt(lc_cal_num_md(k, 4 * LC_CAL_FIT_Q24, det4, &ok)) * 256;
                if ((ok == 0u) || (fits == 0u)) {
                    status = LC_CAL_ERR_RANGE;
                } else {
                    const int64_t reach[4] = {
                        (((int64_t)box[1] - (int64_t)box[4]) * 65536) - u0,
                        (((int64_t)box[4] - (int64_t)box[0]) * 65536) + u0,
                        (((int64_t)box[3] - (int64_t)box[5]) * 65536) - v0,
                        (((int64_t)box[5] - (int64_t)box[2]) * 65536) + v0
                    };
                    const int64_t half[4] = { wx, wx, wy, wy };
                    uint32_t i;
                    for (i = 0u; i < 4u; i++) {
                        if ((10 * reach[i]) < (8 * half[i])) {
                            status = LC_CAL_ERR_COVERAGE;
                        }
                    }
                    if (status == LC_CAL_OK) {
                        /* |box centre| <= 2^15 and |u0|, |v0| < 2^30: |ox|, |oy| < 2^24 */
                        const int64_t ox = ((int64_t)box[4] * 256) + lc_round_shift64(u0, 8u);
                        const int64_t oy = ((int64_t)box[5] * 256) + lc_round_shift64(v0, 8u);
                        if ((ox > LC_CAL_FIT_OFFSET_LIMIT) || (ox < -LC_CAL_FIT_OFFSET_LIMIT)
                            || (oy > LC_CAL_FIT_OFFSET_LIMIT) || (oy < -LC_CAL_FIT_OFFSET_LIMIT)) {
                            status = LC_CAL_ERR_RANGE;
                        } else {
                            int32_t offset[3] = { 0 };
                            const int16_t upper[6] = { entry[0], entry[1], 0, entry[2], 0, entry[3] };
                            offset[0] = (int32_t)ox;
                            offset[1] = (int32_t)oy;
                            offset[2] = state->z_offset;
                            lc_cal_num_store(params, LC_CAL_METHOD_ELLIPSE, shift, offset, upper);
                        }
                    }
                }
            }
        }
    }
    return status;
}

lc_cal_status_t lc_cal_ellipse_finish(const lc_cal_ellipse_t *state, uint16_t radius, lc_cal_params_t *params)
{
    lc_cal_status_t status = LC_CAL_OK;
    if ((radius > LC_CAL_MAX_RADIUS) || (state->z_offset > LC_CAL_FIT_OFFSET_LIMIT)
        || (state->z_offset < -LC_CAL_FIT_OFFSET_LIMIT)) {
        status = LC_CAL_ERR_PARAMS;
    } else if (state->count < 6u) {
        status = LC_CAL_ERR_TOO_FEW;
    } else {
        /* The basis of the thesis's (5-4) conic: xy, y^2, x, y, 1 | x^2 (the target). */
        static const lc_cal_basis_t basis[6] = {
            { 1u, { { 1u, 1u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 24u },
            { 1u, { { 0u, 2u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 24u },
            { 1u, { { 1u, 0u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 16u },
            { 1u, { { 0u, 1u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 16u },
            { 1u, { { 0u, 0u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 8u },
            { 1u, { { 2u, 0u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 0u }
        };
        int64_t conic[5];
        int64_t pivot = 0;
        int32_t expo_last = 0;
        int32_t box[6];
        int64_t centre[3] = { 0 };
        box[0] = (int32_t)state->min[0];
        box[1] = (int32_t)state->max[0];
        box[2] = (int32_t)state->min[1];
        box[3] = (int32_t)state->max[1];
        box[4] = box[0] + ((box[1] - box[0]) / 2);
        box[5] = box[2] + ((box[3] - box[2]) / 2);
        centre[0] = box[4];
        centre[1] = box[5];
        status = lc_cal_num_solve(state->moment, 2u, centre, basis, 6u, conic, &pivot, &expo_last);
        if (status == LC_CAL_OK) {
            const int64_t zrange = (int64_t)state->max[2] - (int64_t)state->min[2];
            status = lc_cal_fit_map(conic, box, zrange, state, radius, params);
        }
    }
    return status;
}
