/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal3d_online: the online mode of the 3-D calibration; see lc_cal3d.h.
 */

#include "lc_cal3d.h"
#include "lc_cal_num.h"
#include "lc_fixed.h"

#define LC_CAL3D_CELLS 4u
#define LC_CAL3D_REFIT_FRESH 16u
#define LC_CAL3D_BLEND_STEPS 8u
#define LC_CAL3D_ERROR_NONE 65535u

/* v limited to +-(2^31 - 1) (a no-op for the values reached; stated for analysers). */
static int32_t lc_cal3d_online_int32(int64_t v)
{
    int32_t r;
    if (v > 2147483647LL) {
        r = 2147483647;
    } else if (v < -2147483647LL) {
        r = -2147483647;
    } else {
        r = (int32_t)v;
    }
    return r;
}

static uint32_t lc_cal3d_online_bits(const uint32_t set[3])
{
    uint32_t n = 0u;
    uint32_t w;
    for (w = 0u; w < 3u; w++) {
        n = n + lc_cal3d_popcount(set[w]);
    }
    return n;
}

static uint8_t lc_cal3d_online_has(const uint32_t set[3], uint32_t bin)
{
    uint8_t has = 0u;
    if (((set[bin / 32u] >> (bin % 32u)) & 1u) != 0u) {
        has = 1u;
    }
    return has;
}

lc_cal_status_t lc_cal3d_online_init(lc_cal3d_online_t *state, uint16_t radius, uint16_t max_step,
                                       uint8_t max_model)
{
    lc_cal_status_t status = LC_CAL_ERR_PARAMS;
    if ((radius != 0u) && (radius <= LC_CAL_MAX_RADIUS)
        && ((max_model == LC_CAL3D_SPHERE) || (max_model == LC_CAL3D_ELLIPSOID7)
            || (max_model == LC_CAL3D_ELLIPSOID10))) {
        uint32_t i;
        lc_cal_params_identity(&state->params);
        for (i = 0u; i < LC_CAL3D_BINS; i++) {
            state->sample[i][0] = 0;
            state->sample[i][1] = 0;
            state->sample[i][2] = 0;
        }
        for (i = 0u; i < 3u; i++) {
            state->filled[i] = 0u;
            state->fresh[i] = 0u;
            state->box_min[i] = 0;
            state->box_max[i] = 0;
        }
        state->seen = 0u;
        state->radius = radius;
        state->max_step = max_step;
        state->error = LC_CAL3D_ERROR_NONE;
        state->max_model = max_model;
        state->calibrated = 0u;
        status = LC_CAL_OK;
    }
    return status;
}

/* Cube-map bin (6 faces x CELLS x CELLS) of v; BINS for the zero vector. */
static uint32_t lc_cal3d_online_bin(const int32_t v[3])
{
    uint32_t mag[3];
    uint32_t face = 0u;
    uint32_t bin = LC_CAL3D_BINS;
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        mag[i] = lc_magnitude32(v[i]);
    }
    if (mag[1] > mag[face]) {
        face = 1u;
    }
    if (mag[2] > mag[face]) {
        face = 2u;
    }
    {
        const uint32_t top = mag[face];
        if (top != 0u) {
        const int64_t m = (int64_t)top;
        uint32_t cell[2];
        uint32_t side = 2u * face;
        for (i = 0u; i < 2u; i++) {
            const int64_t c = (int64_t)v[(face + 1u + i) % 3u];
            const int64_t scaled = (2 * (c + m)) / m;      /* 0..4: |c| <= m */
            cell[i] = LC_CAL3D_CELLS - 1u;
            if ((scaled >= 0) && (scaled < (int64_t)LC_CAL3D_CELLS)) {
                cell[i] = (uint32_t)scaled;
            }
        }
        if (v[face] < 0) {
            side = side + 1u;
        }
        bin = (((side * LC_CAL3D_CELLS) + cell[0]) * LC_CAL3D_CELLS) + cell[1];
        }
    }
    return bin;
}

static uint8_t lc_cal3d_online_is_due(const lc_cal3d_online_t *state)
{
    uint8_t due = 0u;
    if ((lc_cal3d_online_bits(state->fresh) >= LC_CAL3D_REFIT_FRESH)
        && (lc_cal3d_online_bits(state->filled) >= 24u)) {
        due = 1u;
    }
    return due;
}

uint8_t lc_cal3d_online_due(const lc_cal3d_online_t *state)
{
    return lc_cal3d_online_is_due(state);
}

uint8_t lc_cal3d_online_add(lc_cal3d_online_t *state, const int16_t raw[3])
{
    int32_t v[3];
    uint32_t bin;
    uint32_t i;
    if (state->seen == 0u) {
        for (i = 0u; i < 3u; i++) {
            state->box_min[i] = raw[i];
            state->box_max[i] = raw[i];
        }
    }
    for (i = 0u; i < 3u; i++) {
        int64_t centre;
        if (raw[i] < state->box_min[i]) {
            state->box_min[i] = raw[i];
        }
        if (raw[i] > state->box_max[i]) {
            state->box_max[i] = raw[i];
        }
        if (state->calibrated != 0u) {
            centre = lc_round_shift64((int64_t)state->params.offset[i], 8u);
        } else {
            centre = (int64_t)state->box_min[i]
                     + (((int64_t)state->box_max[i] - (int64_t)state->box_min[i]) / 2);
        }
        v[i] = lc_cal3d_online_int32((int64_t)raw[i] - centre);
    }
    if (state->seen < 0xFFFFFFFFu) {
        state->seen++;
    }
    bin = lc_cal3d_online_bin(v);
    if (bin < LC_CAL3D_BINS) {
        const uint32_t word = bin / 32u;
        const uint32_t bit = (uint32_t)1u << (bin % 32u);
        for (i = 0u; i < 3u; i++) {
            state->sample[bin][i] = raw[i];
        }
        state->filled[word] = state->filled[word] | bit;
        state->fresh[word] = state->fresh[word] | bit;
    }
    return lc_cal3d_online_is_due(state);
}

/* sqrt(mean (|C(p)| - radius)^2) / radius over the buffer, Q16, saturating. */
static uint16_t lc_cal3d_online_error(const lc_cal3d_online_t *state, const lc_cal_params_t *params)
{
    int64_t total = 0;
    int64_t n = 0;
    int64_t ratio = 0;
    uint16_t error = LC_CAL3D_ERROR_NONE;
    uint32_t b;
    for (b = 0u; b < LC_CAL3D_BINS; b++) {
        if (lc_cal3d_online_has(state->filled, b) != 0u) {
            int16_t c[3];
            uint64_t norm2 = 0U;
            uint32_t i;
            int64_t dev;
            lc_cal_correct(params, state->sample[b], c);
            uint64_t magnitude;
            for (i = 0u; i < 3u; i++) {
                const int64_t square = (int64_t)c[i] * (int64_t)c[i];
                norm2 = norm2 + (uint64_t)square;
            }
            magnitude = lc_cal_num_isqrt(norm2) & 0xFFFFU;
            dev = (int64_t)magnitude - (int64_t)state->radius;
            total = total + (dev * dev);
            n++;
        }
    }
    if ((lc_cal_num_muldiv(total, 4294967296LL, (n * (int64_t)state->radius) * (int64_t)state->radius, &ratio)
         != 0u) && (ratio >= 0)) {
        const uint64_t root = lc_cal_num_isqrt((uint64_t)ratio);
        if (root < (uint64_t)LC_CAL3D_ERROR_NONE) {
            error = (uint16_t)root;
        }
    }
    return error;
}

/* max over the buffer of |C_a(p) - C_b(p)|, counts. */
static uint32_t lc_cal3d_online_change(const lc_cal3d_online_t *state, const lc_cal_params_t *a,
                                        const lc_cal_params_t *b)
{
    uint32_t worst = 0u;
    uint32_t bin;
    for (bin = 0u; bin < LC_CAL3D_BINS; bin++) {
        if (lc_cal3d_online_has(state->filled, bin) != 0u) {
            int16_t ca[3];
            int16_t cb[3];
            uint64_t d2 = 0U;
            uint64_t root;
            uint32_t i;
            uint32_t d;
            lc_cal_correct(a, state->sample[bin], ca);
            lc_cal_correct(b, state->sample[bin], cb);
            for (i = 0u; i < 3u; i++) {
                const int64_t e = (int64_t)ca[i] - (int64_t)cb[i];
                const int64_t square = e * e;
                d2 = d2 + (uint64_t)square;
            }
            root = lc_cal_num_isqrt(d2) & 0x3FFFFU;
            d = (uint32_t)root;
            if (d > worst) {
                worst = d;
            }
        }
    }
    return worst;
}

/* An entry of a matrix at shift `from` expressed at shift `to` >= from (shifts 0..15). */
static int64_t lc_cal3d_online_at(int16_t entry, uint32_t from, uint32_t to)
{
    const uint32_t d = to - from;            /* 1..15 exactly when to > from (shifts 0..15) */
    int64_t r = (int64_t)entry;
    if ((d >= 1u) && (d <= 15u)) {
        r = (int64_t)lc_cal3d_online_int32(lc_round_shift64(r, d));
    }
    return r;
}

/* out = cur moved 2^-j of the way to next (the matrix at the larger shift, shifts taken
   modulo 16 as the correction does), sealed. */
static void lc_cal3d_online_blend(const lc_cal_params_t *cur, const lc_cal_params_t *next, uint32_t j,
                                   lc_cal_params_t *out)
{
    const uint32_t from_cur = (uint32_t)cur->shift & 15u;
    const uint32_t from_next = (uint32_t)next->shift & 15u;
    uint32_t shift = from_cur;
    uint32_t i;
    if (from_next > shift) {
        shift = from_next;
    }
    *out = *next;
    out->shift = (uint8_t)shift;
    for (i = 0u; i < 9u; i++) {
        const int64_t c = lc_cal3d_online_at(cur->matrix[i], from_cur, shift);
        const int64_t n = lc_cal3d_online_at(next->matrix[i], from_next, shift);
        const int64_t m = c + (int64_t)lc_cal3d_online_int32(lc_round_shift64(n - c, j));
        out->matrix[i] = lc_sat16(lc_cal3d_online_int32(m));
    }
    for (i = 0u; i < 3u; i++) {
        const int64_t c = (int64_t)cur->offset[i];
        const int64_t m = c + (int64_t)lc_cal3d_online_int32(lc_round_shift64((int64_t)next->offset[i] - c, j));
        out->offset[i] = lc_cal3d_online_int32(m);
    }
    lc_cal_params_seal(out);
}

static void lc_cal3d_online_report_init(lc_cal3d_online_report_t *report, uint32_t bins)
{
    report->fit.samples = 0u;
    report->fit.covered = 0u;
    report->fit.fit_error = 65535u;
    report->fit.field = 0u;
    report->fit.model = 0u;
    report->fit.directions = 0u;
    report->change = 0u;
    report->error_before = LC_CAL3D_ERROR_NONE;
    report->error_after = LC_CAL3D_ERROR_NONE;
    report->status = LC_CAL_ERR_TOO_FEW;
    report->bins = (uint8_t)bins;
    report->adopted = 0u;
    report->step = 0u;
}

lc_cal_status_t lc_cal3d_online_refit(lc_cal3d_online_t *state, lc_cal3d_online_report_t *report)
{
    static const LC_ROM uint8_t models[3] = { LC_CAL3D_ELLIPSOID10, LC_CAL3D_ELLIPSOID7, LC_CAL3D_SPHERE };
    static const LC_ROM uint8_t needs[3] = { 56u, 40u, 24u };
    const uint32_t bins = lc_cal3d_online_bits(state->filled);
    lc_cal3d_t sums;
    lc_cal_params_t fit;
    uint8_t found = 0u;
    uint32_t i;
    lc_cal3d_online_report_init(report, bins);
    lc_cal_params_identity(&fit);
    lc_cal3d_init(&sums);
    for (i = 0u; i < LC_CAL3D_BINS; i++) {
        if (lc_cal3d_online_has(state->filled, i) != 0u) {
            (void)lc_cal3d_add(&sums, state->sample[i]);
        }
    }
    for (i = 0u; i < 3u; i++) {
        state->fresh[i] = 0u;
    }
    for (i = 0u; i < 3u; i++) {
        if ((found == 0u) && (models[i] <= state->max_model) && (bins >= (uint32_t)needs[i])) {
            report->status = lc_cal3d_finish(&sums, models[i], state->radius, &fit, &report->fit);
            if (report->status == LC_CAL_OK) {
                found = 1u;
            }
        }
    }
    if (found != 0u) {
        lc_cal_params_t candidate = fit;
        uint16_t error = lc_cal3d_online_error(state, &fit);
        uint8_t usable = 1u;
        if (state->calibrated != 0u) {
            const uint32_t change = lc_cal3d_online_change(state, &state->params, &fit);
            report->error_before = lc_cal3d_online_error(state, &state->params);
            report->change = change;
            if ((state->max_step != 0u) && (change > (uint32_t)state->max_step)) {
                /* a step 2^-j of the way, the first j within max_step */
                uint32_t j;
                usable = 0u;
                for (j = 1u; j <= LC_CAL3D_BLEND_STEPS; j++) {
                    if (usable == 0u) {
                        lc_cal_params_t step;
                        uint32_t step_change;
                        lc_cal3d_online_blend(&state->params, &fit, j, &step);
                        step_change = lc_cal3d_online_change(state, &state->params, &step);
                        if (step_change <= (uint32_t)state->max_step) {
                            candidate = step;
                            error = lc_cal3d_online_error(state, &step);
                            report->change = step_change;
                            report->step = (uint8_t)j;
                            usable = 1u;
                        }
                    }
                }
            }
        }
        if (usable != 0u) {
            report->error_after = error;
            if ((state->calibrated == 0u) || (error < report->error_before)) {
                state->params = candidate;
                state->error = error;
                state->calibrated = 1u;
                report->adopted = 1u;
                if (report->step != 0u) {
                    report->adopted = 2u;
                }
            }
        }
    }
    return report->status;
}
