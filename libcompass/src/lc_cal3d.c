/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal3d: on-device sphere and ellipsoid calibration; see lc_cal3d.h.
 */

#include "lc_cal3d.h"
#include "lc_cal_num.h"
#include "lc_fixed.h"

#define LC_CAL3D_Q24 16777216LL
#define LC_CAL3D_Q30 1073741824LL
#define LC_CAL3D_LIN_LIMIT 1099511627776LL
#define LC_CAL3D_G_LIMIT 70368744177664LL
#define LC_CAL3D_CENTRE_LIMIT 4294967296LL
#define LC_CAL3D_K_LIMIT 281474976710656LL
#define LC_CAL3D_DET_MIN 17592186044416LL
#define LC_CAL3D_DET_MAX 1125899906842624LL
#define LC_CAL3D_NS_LIMIT 68719476736LL
#define LC_CAL3D_NS_ITERATIONS 14u
#define LC_CAL3D_SQRT2_Q30 1518500250LL
#define LC_CAL3D_SQRT2_Q15 46341LL
#define LC_CAL3D_OFFSET_LIMIT 8388608LL
#define LC_CAL3D_SPHERE_PLAUSIBLE 6554u
#define LC_CAL3D_AXES (LC_CAL3D_DIRECTIONS / 2u)

/* The coverage axes d (components -1, 0, 1): x, y, z, the face and the body diagonals. */
static const LC_ROM int8_t lc_cal3d_axis[13][3] = {
    { 1, 0, 0 },
    { 0, 1, 0 },
    { 0, 0, 1 },
    { 1, 1, 0 },
    { 1, -1, 0 },
    { 1, 0, 1 },
    { 1, 0, -1 },
    { 0, 1, 1 },
    { 0, 1, -1 },
    { 1, 1, 1 },
    { 1, 1, -1 },
    { 1, -1, 1 },
    { 1, -1, -1 }
};

/* v limited to [-limit, limit] (a no-op for every value a real fit reaches; it states the
   range for analysers). */
static int64_t lc_cal3d_clamp(int64_t v, int64_t limit)
{
    int64_t r = v;
    if (r > limit) {
        r = limit;
    } else if (r < -limit) {
        r = -limit;
    } else {
        /* in range */
    }
    return r;
}

void lc_cal3d_init(lc_cal3d_t *state)
{
    uint32_t i;
    for (i = 0u; i < 35u; i++) {
        state->moment[i].lo = 0U;
        state->moment[i].hi = 0U;
    }
    for (i = 0u; i < LC_CAL3D_AXES; i++) {
        state->min[i] = 0;
        state->max[i] = 0;
    }
    state->count = 0u;
    state->rejected = 0u;
}

lc_cal_status_t lc_cal3d_add(lc_cal3d_t *state, const int16_t raw[3])
{
    lc_cal_status_t status = LC_CAL_OK;
    if (state->count >= 0xFFFFFFFFu) {
        if (state->rejected < 0xFFFFFFFFu) {
            state->rejected++;
        }
        status = LC_CAL_ERR_RANGE;
    } else {
        /* |x|, |y|, |z| <= 2^15: every 4th-order term <= 2^60, the sums exact in 128 bits */
        const int64_t x1 = (int64_t)raw[0];
        const int64_t x2 = x1 * x1;
        const int64_t x3 = x2 * x1;
        const int64_t x4 = x2 * x2;
        const int64_t y1 = (int64_t)raw[1];
        const int64_t y2 = y1 * y1;
        const int64_t y3 = y2 * y1;
        const int64_t y4 = y2 * y2;
        const int64_t z1 = (int64_t)raw[2];
        const int64_t z2 = z1 * z1;
        const int64_t z3 = z2 * z1;
        const int64_t z4 = z2 * z2;
        uint32_t j;
        lc_cal_num_accumulate(&state->moment[0], 1);
        lc_cal_num_accumulate(&state->moment[1], x1);
        lc_cal_num_accumulate(&state->moment[2], y1);
        lc_cal_num_accumulate(&state->moment[3], z1);
        lc_cal_num_accumulate(&state->moment[4], x2);
        lc_cal_num_accumulate(&state->moment[5], x1 * y1);
        lc_cal_num_accumulate(&state->moment[6], x1 * z1);
        lc_cal_num_accumulate(&state->moment[7], y2);
        lc_cal_num_accumulate(&state->moment[8], y1 * z1);
        lc_cal_num_accumulate(&state->moment[9], z2);
        lc_cal_num_accumulate(&state->moment[10], x3);
        lc_cal_num_accumulate(&state->moment[11], x2 * y1);
        lc_cal_num_accumulate(&state->moment[12], x2 * z1);
        lc_cal_num_accumulate(&state->moment[13], x1 * y2);
        lc_cal_num_accumulate(&state->moment[14], x1 * y1 * z1);
        lc_cal_num_accumulate(&state->moment[15], x1 * z2);
        lc_cal_num_accumulate(&state->moment[16], y3);
        lc_cal_num_accumulate(&state->moment[17], y2 * z1);
        lc_cal_num_accumulate(&state->moment[18], y1 * z2);
        lc_cal_num_accumulate(&state->moment[19], z3);
        lc_cal_num_accumulate(&state->moment[20], x4);
        lc_cal_num_accumulate(&state->moment[21], x3 * y1);
        lc_cal_num_accumulate(&state->moment[22], x3 * z1);
        lc_cal_num_accumulate(&state->moment[23], x2 * y2);
        lc_cal_num_accumulate(&state->moment[24], x2 * y1 * z1);
        lc_cal_num_accumulate(&state->moment[25], x2 * z2);
        lc_cal_num_accumulate(&state->moment[26], x1 * y3);
        lc_cal_num_accumulate(&state->moment[27], x1 * y2 * z1);
        lc_cal_num_accumulate(&state->moment[28], x1 * y1 * z2);
        lc_cal_num_accumulate(&state->moment[29], x1 * z3);
        lc_cal_num_accumulate(&state->moment[30], y4);
        lc_cal_num_accumulate(&state->moment[31], y3 * z1);
        lc_cal_num_accumulate(&state->moment[32], y2 * z2);
        lc_cal_num_accumulate(&state->moment[33], y1 * z3);
        lc_cal_num_accumulate(&state->moment[34], z4);
        for (j = 0u; j < LC_CAL3D_AXES; j++) {
            const int32_t d = ((((int32_t)lc_cal3d_axis[j][0] * (int32_t)raw[0])
                                + ((int32_t)lc_cal3d_axis[j][1] * (int32_t)raw[1]))
                               + ((int32_t)lc_cal3d_axis[j][2] * (int32_t)raw[2]));
            if ((state->count == 0u) || (d < state->min[j])) {
                state->min[j] = d;
            }
            if ((state->count == 0u) || (d > state->max[j])) {
                state->max[j] = d;
            }
        }
        state->count++;
    }
    return status;
}

/* out = round(a b 2^-30) entry by entry (one rounding of each exact sum), entries checked
   below 64 (Q30). */
static void lc_cal3d_matmul(const int64_t a[9], const int64_t b[9], int64_t out[9], uint8_t *ok)
{
    uint32_t i;
    for (i = 0u; i < 9u; i++) {
        const uint32_t row = i / 3u;
        const uint32_t col = i % 3u;
        lc_cal_wide_t sum;
        uint32_t k;
        sum.lo = 0U;
        sum.hi = 0U;
        for (k = 0u; k < 3u; k++) {
            lc_cal_wide_t term;
            lc_cal_num_product(a[(3u * row) + k], b[(3u * k) + col], &term);
            lc_cal_num_wide_add(&sum, &term);
        }
        if (lc_cal_num_wide_scale(&sum, 30, LC_CAL3D_NS_LIMIT - 1, &out[i]) == 0u) {
            *ok = 0u;
        }
    }
}

/* Coupled Newton-Schulz on A (Q30, eigenvalues in (0, 1.5)): Y -> sqrtm(A), Z -> A^(-1/2). */
static void lc_cal3d_newton_schulz(const int64_t a[9], int64_t y[9], int64_t z[9], uint8_t *ok)
{
    uint32_t n;
    uint32_t i;
    for (i = 0u; i < 9u; i++) {
        y[i] = lc_cal3d_clamp(a[i], LC_CAL3D_NS_LIMIT);
        z[i] = 0;
    }
    z[0] = LC_CAL3D_Q30;
    z[4] = LC_CAL3D_Q30;
    z[8] = LC_CAL3D_Q30;
    for (n = 0u; n < LC_CAL3D_NS_ITERATIONS; n++) {
        int64_t p[9];
        int64_t t[9];
        int64_t next_y[9];
        int64_t next_z[9];
        lc_cal3d_matmul(z, y, p, ok);
        for (i = 0u; i < 9u; i++) {
            int64_t three = 0;
            if ((i % 4u) == 0u) {
                three = 3 * LC_CAL3D_Q30;
            }
            t[i] = lc_round_shift64(three - p[i], 1u);
        }
        lc_cal3d_matmul(y, t, next_y, ok);
        lc_cal3d_matmul(t, z, next_z, ok);
        for (i = 0u; i < 9u; i++) {
            y[i] = next_y[i];
            z[i] = next_z[i];
        }
    }
}

/* sqrt(SSR / N) / (2 k) in Q16, saturating: SSR = pivot^2 2^(2 e_last - 30). */
static uint16_t lc_cal3d_fit_error(int64_t pivot, int32_t expo_last, uint32_t count, int64_t k)
{
    uint16_t result = 65535u;
    int64_t root_ssr = 0;
    if (lc_cal_num_scale(pivot, expo_last - 7, &root_ssr) != 0u) {
        const uint64_t root_n = lc_cal_num_isqrt((uint64_t)count << 32U) & 0xFFFFFFFFFFFFU;
        int64_t rms = 0;
        int64_t err = 0;
        if ((lc_cal_num_muldiv(root_ssr, 65536, (int64_t)root_n, &rms) != 0u)
            && (lc_cal_num_muldiv(rms, 8388608, k, &err) != 0u) && (err <= 65535)) {
            result = (uint16_t)err;
        }
    }
    return result;
}

/* Bitmap of the reached direction bins: bin +d when max d.p - d.c reaches 0.8 of the
   ellipsoid's extent sqrt(k) |Z d| / sqrt 2 along d (-d likewise with the min). */
static uint32_t lc_cal3d_coverage(const lc_cal3d_t *state, const int64_t box[3], const int64_t centre[3],
                                   const int64_t z[9], int64_t root_k)
{
    uint32_t covered = 0u;
    uint32_t j;
    for (j = 0u; j < LC_CAL3D_AXES; j++) {
        int64_t dc = 0;
        int64_t db = 0;
        int64_t w2 = 0;
        uint8_t ok = 1u;
        uint32_t i;
        for (i = 0u; i < 3u; i++) {
            const int64_t d = (int64_t)lc_cal3d_axis[j][i];
            int64_t zd = 0;
            uint32_t m;
            dc = dc + (d * centre[i]);
            db = db + (d * box[i]);
            for (m = 0u; m < 3u; m++) {
                zd = zd + (z[(3u * i) + m] * (int64_t)lc_cal3d_axis[j][m]);
            }
            zd = lc_cal3d_clamp(lc_round_shift64(zd, 15u), 16777216LL);
            w2 = w2 + (zd * zd);
        }
        {
            const int64_t norm = lc_cal_num_sqrt(w2);
            const int64_t extent = lc_cal3d_clamp(lc_cal_num_md(root_k, norm, LC_CAL3D_SQRT2_Q15, &ok),
                                                   288230376151711744LL);
            const int64_t reach_plus = ((((int64_t)state->max[j]) - db) * 65536) - dc;
            const int64_t reach_minus = ((db - ((int64_t)state->min[j])) * 65536) + dc;
            const uint32_t bit = 2u * j;
            if ((10 * reach_plus) >= (8 * extent)) {
                covered = covered | ((uint32_t)1u << bit);
            }
            if ((10 * reach_minus) >= (8 * extent)) {
                covered = covered | ((uint32_t)1u << (bit + 1u));
            }
        }
    }
    return covered;
}

uint32_t lc_cal3d_popcount(uint32_t v)
{
    /* the bit count of v without a loop (pairs, nibbles, then a multiply by 0x01010101) */
    const uint32_t pairs = v - ((v >> 1U) & 0x55555555U);
    const uint32_t quads = (pairs & 0x33333333U) + ((pairs >> 2U) & 0x33333333U);
    const uint32_t bytes = (quads + (quads >> 4U)) & 0x0F0F0F0FU;
    return (bytes * 0x01010101U) >> 24U;
}

/* The samples a model needs at least. */
static uint32_t lc_cal3d_min_samples(uint8_t model)
{
    uint32_t n = 16u;
    if (model == LC_CAL3D_SPHERE) {
        n = 8u;
    } else if (model == LC_CAL3D_ELLIPSOID7) {
        n = 12u;
    } else {
        /* the full ellipsoid */
    }
    return n;
}

/* The required bins of a model. */
static uint8_t lc_cal3d_min_directions(uint8_t model)
{
    uint8_t n = 26u;
    if (model == LC_CAL3D_SPHERE) {
        n = 20u;
    } else if (model == LC_CAL3D_ELLIPSOID7) {
        n = 24u;
    } else {
        /* the full ellipsoid */
    }
    return n;
}

/* Cofactors of the symmetric Q (Q48) from its Q24 diagonal q and its off-diagonal
   coefficients h = 2 Q_ij; adj[] = a00 a01 a02 a11 a12 a22. */
static void lc_cal3d_adjugate(const int64_t q[3], const int64_t h[3], int64_t adj[6])
{
    adj[0] = (q[1] * q[2]) - lc_round_shift64(h[2] * h[2], 2u);
    adj[1] = lc_round_shift64(h[1] * h[2], 2u) - lc_round_shift64(h[0] * q[2], 1u);
    adj[2] = lc_round_shift64(h[0] * h[2], 2u) - lc_round_shift64(h[1] * q[1], 1u);
    adj[3] = (q[0] * q[2]) - lc_round_shift64(h[1] * h[1], 2u);
    adj[4] = lc_round_shift64(h[0] * h[1], 2u) - lc_round_shift64(h[2] * q[0], 1u);
    adj[5] = (q[0] * q[1]) - lc_round_shift64(h[0] * h[0], 2u);
}

/* One model's fit; *report gets the field, fit error and coverage as far as computed. */
static lc_cal_status_t lc_cal3d_fit(const lc_cal3d_t *state, uint8_t model, uint16_t radius,
                                      lc_cal_params_t *params, lc_cal3d_report_t *report)
{
    /* Basis of the trace-3 quadric: the deviations x^2 - z^2, y^2 - z^2, xy, xz, yz (Q24), then
       x, y, z (Q16), 1 (Q8) and the target x^2 + y^2 + z^2. */
    static const lc_cal_basis_t table[10] = {
        { 2u, { { 2u, 0u, 0u }, { 0u, 0u, 2u }, { 0u, 0u, 0u } }, { 1, -1, 0 }, 24u },
        { 2u, { { 0u, 2u, 0u }, { 0u, 0u, 2u }, { 0u, 0u, 0u } }, { 1, -1, 0 }, 24u },
        { 1u, { { 1u, 1u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 24u },
        { 1u, { { 1u, 0u, 1u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 24u },
        { 1u, { { 0u, 1u, 1u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 24u },
        { 1u, { { 1u, 0u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 16u },
        { 1u, { { 0u, 1u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 16u },
        { 1u, { { 0u, 0u, 1u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 16u },
        { 1u, { { 0u, 0u, 0u }, { 0u, 0u, 0u }, { 0u, 0u, 0u } }, { 1, 0, 0 }, 8u },
        { 3u, { { 2u, 0u, 0u }, { 0u, 2u, 0u }, { 0u, 0u, 2u } }, { 1, 1, 1 }, 0u }
    };
    lc_cal_basis_t basis[10];
    int64_t coef[9] = { 0 };
    int64_t box[3];
    int64_t pivot = 0;
    int32_t expo_last = 0;
    uint32_t deviations = 5u;
    uint32_t size = 0u;
    uint32_t i;
    uint8_t ok = 1u;
    lc_cal_status_t status;
    if (model == LC_CAL3D_SPHERE) {
        deviations = 0u;
    } else if (model == LC_CAL3D_ELLIPSOID7) {
        deviations = 2u;
    } else {
        /* all five */
    }
    for (i = 0u; i < 10u; i++) {
        if ((i < deviations) || (i >= 5u)) {
            basis[size] = table[i];
            size++;
        }
    }
    for (i = 0u; i < 3u; i++) {
        box[i] = (int64_t)state->min[i] + (((int64_t)state->max[i] - (int64_t)state->min[i]) / 2);
    }
    status = lc_cal_num_solve(state->moment, 3u, box, basis, size, coef, &pivot, &expo_last);
    if (status == LC_CAL_OK) {
        const int64_t *lin = &coef[deviations];
        const int64_t g = coef[deviations + 3u];
        int64_t dev[5] = { 0 };
        for (i = 0u; i < deviations; i++) {
            dev[i] = coef[i];
        }
        if ((dev[0] >= 67108864LL) || (dev[0] <= -67108864LL) || (dev[1] >= 67108864LL)
            || (dev[1] <= -67108864LL) || (dev[2] >= 134217728LL) || (dev[2] <= -134217728LL)
            || (dev[3] >= 134217728LL) || (dev[3] <= -134217728LL)
            || (dev[4] >= 134217728LL) || (dev[4] <= -134217728LL)
            || (lin[0] >= LC_CAL3D_LIN_LIMIT) || (lin[0] <= -LC_CAL3D_LIN_LIMIT)
            || (lin[1] >= LC_CAL3D_LIN_LIMIT) || (lin[1] <= -LC_CAL3D_LIN_LIMIT)
            || (lin[2] >= LC_CAL3D_LIN_LIMIT) || (lin[2] <= -LC_CAL3D_LIN_LIMIT)
            || (g >= LC_CAL3D_G_LIMIT) || (g <= -LC_CAL3D_G_LIMIT)) {
            status = LC_CAL_ERR_RANGE;
        } else {
            /* Q in Q24: q the diagonal, h the off-diagonal coefficients (2 Q_ij) */
            const int64_t q[3] = { LC_CAL3D_Q24 + dev[0], LC_CAL3D_Q24 + dev[1], (LC_CAL3D_Q24 - dev[0]) - dev[1] };
            const int64_t h[3] = { dev[2], dev[3], dev[4] };
            int64_t adj[6];
            int64_t det;
            lc_cal3d_adjugate(q, h, adj);
            det = lc_cal_num_add(lc_cal_num_add(lc_cal_num_md(q[0], adj[0], LC_CAL3D_Q24, &ok),
                                                lc_cal_num_md(h[0], adj[1], 33554432, &ok), &ok),
                                  lc_cal_num_md(h[1], adj[2], 33554432, &ok), &ok);
            if ((q[0] <= 0) || (adj[5] <= 0) || (det <= 0)) {
                status = LC_CAL_ERR_NOT_ELLIPSE;
            } else if ((ok == 0u) || (det < LC_CAL3D_DET_MIN) || (det > LC_CAL3D_DET_MAX)) {
                status = LC_CAL_ERR_RANGE;
            } else {
                /* centre about the box centre: c = -adj(Q) l / (2 det Q), Q16 counts */
                static const LC_ROM uint8_t row[9] = { 0u, 1u, 2u, 1u, 3u, 4u, 2u, 4u, 5u };
                int64_t centre[3];
                int64_t k = 0;
                for (i = 0u; i < 3u; i++) {
                    const int64_t sum = lc_cal_num_add(
                        lc_cal_num_add(lc_cal_num_md(adj[row[3u * i]], lin[0], 2 * det, &ok),
                                        lc_cal_num_md(adj[row[(3u * i) + 1u]], lin[1], 2 * det, &ok), &ok),
                        lc_cal_num_md(adj[row[(3u * i) + 2u]], lin[2], 2 * det, &ok), &ok);
                    centre[i] = -sum;
                    if ((centre[i] >= LC_CAL3D_CENTRE_LIMIT) || (centre[i] <= -LC_CAL3D_CENTRE_LIMIT)) {
                        ok = 0u;
                        centre[i] = 0;
                    }
                }
                if (ok == 0u) {
                    status = LC_CAL_ERR_RANGE;
                } else {
                    /* k = c' Q c - G = -c.l / 2 - G, Q16 counts^2 */
                    for (i = 0u; i < 3u; i++) {
                        k = lc_cal_num_add(k, -lc_cal_num_md(centre[i], lin[i], 131072, &ok), &ok);
                    }
                    k = lc_cal_num_add(k, -(g * 256), &ok);
                    if (k <= 0) {
                        status = LC_CAL_ERR_NOT_ELLIPSE;
                    } else if ((ok == 0u) || (k >= LC_CAL3D_K_LIMIT)) {
                        status = LC_CAL_ERR_RANGE;
                    } else {
                        /* nothing to reject */
                    }
                }
                if (status == LC_CAL_OK) {
                    const uint64_t root = lc_cal_num_isqrt((uint64_t)k << 16U) & 0xFFFFFFFFU;
                    const int64_t root_k = (int64_t)root;
                    const uint64_t field = (lc_cal_num_isqrt((uint64_t)k) + 128U) >> 8U;
                    int64_t a[9];
                    int64_t y[9];
                    int64_t z[9];
                    int64_t gain[6];
                    int16_t upper[6] = { 0 };
                    int32_t offset[3] = { 0 };
                    uint8_t shift = 0u;
                    uint8_t fits;
                    report->field = 65535u;
                    if (field < 65535U) {
                        report->field = (uint16_t)field;
                    }
                    report->fit_error = lc_cal3d_fit_error(pivot, expo_last, state->count, k);
                    /* Newton-Schulz on A = Q / 2 in Q30: diagonal q 2^5, off-diagonal h 2^4 */
                    a[0] = q[0] * 32;
                    a[4] = q[1] * 32;
                    a[8] = q[2] * 32;
                    a[1] = h[0] * 16;
                    a[3] = a[1];
                    a[2] = h[1] * 16;
                    a[6] = a[2];
                    a[5] = h[2] * 16;
                    a[7] = a[5];
                    lc_cal3d_newton_schulz(a, y, z, &ok);
                    {
                        static const LC_ROM uint8_t at[6] = { 0u, 1u, 2u, 4u, 5u, 8u };
                        for (i = 0u; i < 6u; i++) {
                            const int64_t s = lc_cal_num_md(y[at[i]], LC_CAL3D_SQRT2_Q30, LC_CAL3D_Q30, &ok);
                            gain[i] = lc_cal_num_md((int64_t)radius * lc_cal3d_clamp(s, LC_CAL3D_NS_LIMIT * 2),
                                                    1024, root_k, &ok);
                        }
                    }
                    fits = lc_cal_num_quantise(gain, 6u, &shift, upper);
                    for (i = 0u; i < 3u; i++) {
                        const int64_t o = (box[i] * 256) + lc_round_shift64(centre[i], 8u);
                        if ((o > LC_CAL3D_OFFSET_LIMIT) || (o < -LC_CAL3D_OFFSET_LIMIT)) {
                            ok = 0u;
                        } else {
                            offset[i] = (int32_t)o;
                        }
                    }
                    if ((ok == 0u) || (fits == 0u)) {
                        status = LC_CAL_ERR_RANGE;
                    } else {
                        report->covered = lc_cal3d_coverage(state, box, centre, z, root_k);
                        report->directions = (uint8_t)lc_cal3d_popcount(report->covered);
                        if (report->directions < lc_cal3d_min_directions(model)) {
                            status = LC_CAL_ERR_COVERAGE;
                        } else {
                            uint8_t method = LC_CAL_METHOD_ELLIPSOID;
                            if (model == LC_CAL3D_SPHERE) {
                                method = LC_CAL_METHOD_SPHERE;
                            }
                            lc_cal_num_store(params, method, shift, offset, upper);
                        }
                    }
                }
            }
        }
    }
    return status;
}

static void lc_cal3d_report_init(lc_cal3d_report_t *report, uint8_t model, uint32_t samples)
{
    report->samples = samples;
    report->covered = 0u;
    report->fit_error = 65535u;
    report->field = 0u;
    report->model = model;
    report->directions = 0u;
}

lc_cal_status_t lc_cal3d_finish(const lc_cal3d_t *state, uint8_t model, uint16_t radius,
                                 lc_cal_params_t *params, lc_cal3d_report_t *report)
{
    lc_cal_status_t status = LC_CAL_OK;
    lc_cal3d_report_init(report, model, state->count);
    if (((model != LC_CAL3D_SPHERE) && (model != LC_CAL3D_ELLIPSOID7) && (model != LC_CAL3D_ELLIPSOID10))
        || (radius == 0u) || (radius > LC_CAL_MAX_RADIUS)) {
        status = LC_CAL_ERR_PARAMS;
    } else if (state->count < lc_cal3d_min_samples(model)) {
        status = LC_CAL_ERR_TOO_FEW;
    } else {
        status = lc_cal3d_fit(state, model, radius, params, report);
        if (((status == LC_CAL_ERR_DEGENERATE) || (status == LC_CAL_ERR_NOT_ELLIPSE)
             || (status == LC_CAL_ERR_RANGE)) && (model != LC_CAL3D_SPHERE)) {
            /* why is the ellipsoid undetermined? near a sphere but too few bins: coverage */
            lc_cal_params_t scratch;
            lc_cal3d_report_t sphere;
            lc_cal_status_t sphere_status;
            lc_cal3d_report_init(&sphere, model, state->count);
            sphere_status = lc_cal3d_fit(state, LC_CAL3D_SPHERE, radius, &scratch, &sphere);
            if (((sphere_status == LC_CAL_OK) || (sphere_status == LC_CAL_ERR_COVERAGE))
                && (sphere.fit_error < LC_CAL3D_SPHERE_PLAUSIBLE)
                && (sphere.directions < lc_cal3d_min_directions(model))) {
                report->covered = sphere.covered;
                report->directions = sphere.directions;
                status = LC_CAL_ERR_COVERAGE;
            }
        }
    }
    return status;
}
