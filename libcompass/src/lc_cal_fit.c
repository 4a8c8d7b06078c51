/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * 7bbe58f410c2e1319859d36ed5590068386a95f682d401e89e314968c33002c6). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal: on-device min/max and ellipse calibration; see lc_cal.h.
 */

#include "lc_cal.h"
#include "lc_fixed.h"

#define LC_CAL_FIT_Q24 16777216LL
#define LC_CAL_FIT_Q30 1073741824LL
#define LC_CAL_FIT_2_61 2305843009213693952LL
#define LC_CAL_FIT_2_62 4611686018427387904LL
#define LC_CAL_FIT_CHOL_LIMIT 1207959552LL
#define LC_CAL_FIT_E_LIMIT 18014398509481984LL

/* value * 2^e: a left shift (fails when |value| 2^e >= 2^62) or a rounding right shift. */
static uint8_t lc_cal_fit_scale(int64_t value, int32_t e, int64_t *result)
{
    uint8_t ok = 1u;
    if (e >= 0) {
        const uint32_t s = (uint32_t)e;
        if (s >= 62u) {
            if (value != 0) {
                ok = 0u;
            }
            *result = 0;
        } else {
            /* s guarded doublings: |scaled| < 2^61 before each, so none overflows, and
               one is refused exactly when |value| 2^s >= 2^62 */
            int64_t scaled = value;
            uint32_t i;
            if ((scaled >= LC_CAL_FIT_2_62) || (scaled <= -LC_CAL_FIT_2_62)) {
                ok = 0u;
            }
            for (i = 0u; i < s; i++) {
                if ((scaled < LC_CAL_FIT_2_61) && (scaled > -LC_CAL_FIT_2_61)) {
                    scaled = scaled * 2;
                } else {
                    ok = 0u;
                }
            }
            *result = (ok != 0u) ? scaled : 0;
        }
    } else {
        const int32_t negated = -e;
        const uint32_t s = (uint32_t)negated;
        if (s > 62u) {
            *result = 0;
        } else {
            *result = lc_round_shift64(value, s);
        }
    }
    return ok;
}

/* 128-bit product of two uint64. */
static void lc_cal_fit_mul128(uint64_t a, uint64_t b, uint64_t *hi, uint64_t *lo)
{
    const uint64_t a0 = a & 0xFFFFFFFFU;
    const uint64_t a1 = a >> 32U;
    const uint64_t b0 = b & 0xFFFFFFFFU;
    const uint64_t b1 = b >> 32U;
    const uint64_t p00 = a0 * b0;
    const uint64_t p01 = a0 * b1;
    const uint64_t p10 = a1 * b0;
    const uint64_t p11 = a1 * b1;
    const uint64_t mid = (p00 >> 32U) + (p01 & 0xFFFFFFFFU) + (p10 & 0xFFFFFFFFU);
    *lo = (p00 & 0xFFFFFFFFU) | (mid << 32U);
    *hi = p11 + (p01 >> 32U) + (p10 >> 32U) + (mid >> 32U);
}

/* round(a b / c), halves away from zero, exact through a 128-bit product; c > 0.
   Returns 0 (and *result = 0) when |result| >= 2^63. */
static uint8_t lc_cal_fit_muldiv(int64_t a, int64_t b, int64_t c, int64_t *result)
{
    const uint64_t d = (uint64_t)c;
    uint64_t hi;
    uint64_t lo;
    uint8_t ok = 0u;
    lc_cal_fit_mul128(lc_magnitude64(a), lc_magnitude64(b), &hi, &lo);
    {
        const uint64_t sum = lo + (d >> 1U);
        if (sum < lo) {
            hi = hi + 1U;
        }
        lo = sum;
    }
    *result = 0;
    if (hi < d) {
        uint64_t rem = hi;
        uint64_t quo = 0U;
        uint32_t i;
        for (i = 0u; i < 64u; i++) {
            const uint64_t top = rem >> 63U;
            const uint32_t position = 63U - i;
            const uint64_t next = (lo >> position) & 1U;
            rem = (rem << 1U) | next;
            quo = quo << 1U;
            if ((top != 0U) || (rem >= d)) {
                rem = rem - d;
                quo = quo | 1U;
            }
        }
        if (quo <= 0x7FFFFFFFFFFFFFFFU) {
            if ((a < 0) != (b < 0)) {
                *result = -(int64_t)quo;
            } else {
                *result = (int64_t)quo;
            }
            ok = 1u;
        }
    }
    return ok;
}

static uint64_t lc_cal_fit_isqrt(uint64_t value)
{
    uint64_t rem = value;
    uint64_t root = 0U;
    uint64_t bit = 0x4000000000000000U;
    while (bit > rem) {
        bit = bit >> 2U;
    }
    while (bit != 0U) {
        if (rem >= (root + bit)) {
            rem = rem - (root + bit);
            root = (root >> 1U) + bit;
        } else {
            root = root >> 1U;
        }
        bit = bit >> 2U;
    }
    return root;
}

/* floor(sqrt(value)) for a non-negative int64: below 2^32, which the mask (no-op) states
   for analysers. */
static int64_t lc_cal_fit_sqrt(int64_t value)
{
    int64_t result = 0;
    if (value > 0) {
        const uint64_t root = lc_cal_fit_isqrt((uint64_t)value) & 0xFFFFFFFFU;
        result = (int64_t)root;
    }
    return result;
}

/* The smallest shift with every rshift_round(gain, 9 + shift) in int16, and the entries. */
static uint8_t lc_cal_fit_quantise(const int64_t gain[4], uint8_t *shift, int16_t entry[4])
{
    uint8_t found = 0u;
    uint32_t s;
    *shift = 0u;
    for (s = 0u; s <= 15u; s++) {
        if (found == 0u) {
            int16_t candidate[4] = { 0 };
            uint8_t fits = 1u;
            uint32_t i;
            for (i = 0u; i < 4u; i++) {
                const int64_t q = lc_round_shift64(gain[i], 9u + s);
                if ((q > 32767) || (q < -32768)) {
                    fits = 0u;
                } else {
                    candidate[i] = (int16_t)q;
                }
            }
            if (fits != 0u) {
                for (i = 0u; i < 4u; i++) {
                    entry[i] = candidate[i];
                }
                *shift = (uint8_t)s;
                found = 1u;
            }
        }
    }
    return found;
}

/* Fill params: offset (Q8), M = [[g0, g1, 0], [g1, g2, 0], [0, 0, g3]] and seal it. */
static void lc_cal_fit_store(lc_cal_params_t *params, uint8_t method, uint8_t shift, const int32_t offset[3],
                             const int16_t entry[4])
{
    uint32_t i;
    params->version = LC_CAL_PARAMS_VERSION;
    params->shift = shift;
    params->method = method;
    for (i = 0u; i < 3u; i++) {
        params->offset[i] = offset[i];
    }
    for (i = 0u; i < 9u; i++) {
        params->matrix[i] = 0;
    }
    params->matrix[0] = entry[0];
    params->matrix[1] = entry[1];
    params->matrix[3] = entry[1];
    params->matrix[4] = entry[2];
    params->matrix[8] = entry[3];
    params->reserved = 0u;
    lc_cal_params_seal(params);
}

/* *sum += term modulo 2^64: exact for every state reached from init (|sum| < 2^62), and
   defined (wrapping) for a corrupted state, which finish then refuses or fits. */
static void lc_cal_fit_accumulate(int64_t *sum, int64_t term)
{
    *sum = lc_as_int64((uint64_t)*sum + (uint64_t)term);
}

/* ---- min/max --------------------------------------------------------------------- */

void lc_cal_minmax_init(lc_cal_minmax_t *state)
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        state->min[i] = INT16_MAX;
        state->max[i] = INT16_MIN;
    }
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
    if (((axes != 2u) && (axes != 3u)) || (radius > LC_CAL_MAX_RADIUS)) {
        status = LC_CAL_ERR_PARAMS;
    } else if (state->count < 4u) {
        status = LC_CAL_ERR_TOO_FEW;
    } else {
        int64_t span[3];
        int64_t widest = 0;
        int64_t gain[4] = { 0 };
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
        if (status == LC_CAL_OK) {
            int64_t num = widest;
            if (radius != 0u) {
                num = 2 * (int64_t)radius;
            }
            for (i = 0u; i < (uint32_t)axes; i++) {
                (void)lc_cal_fit_muldiv(num, LC_CAL_FIT_Q24, span[i], &gain[i]);
            }
            if (axes == 2u) {
                /* z: the geometric-mean gain num / sqrt(span_x span_y); the root in Q15 */
                const int64_t root = lc_cal_fit_sqrt(span[0] * span[1] * LC_CAL_FIT_Q30);
                (void)lc_cal_fit_muldiv(num, 549755813888LL, root, &gain[2]);
            }
            {
                int16_t entry[4] = { 0 };
                uint8_t shift = 0u;
                const int64_t ordered[4] = { gain[0], 0, gain[1], gain[2] };
                if (lc_cal_fit_quantise(ordered, &shift, entry) == 0u) {
                    status = LC_CAL_ERR_RANGE;
                } else {
                    int32_t offset[3] = { 0 };
                    for (i = 0u; i < (uint32_t)axes; i++) {
                        offset[i] = ((int32_t)state->max[i] + (int32_t)state->min[i]) * 128;
                    }
                    lc_cal_fit_store(params, LC_CAL_METHOD_MINMAX, shift, offset, entry);
                }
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
        state->moment[i] = 0;
    }
    for (i = 0u; i < 2u; i++) {
        state->reference[i] = 0;
        state->min[i] = 0;
        state->max[i] = 0;
    }
    state->count = 0u;
    state->rejected = 0u;
}

lc_cal_status_t lc_cal_ellipse_add(lc_cal_ellipse_t *state, const int16_t raw[3])
{
    lc_cal_status_t status = LC_CAL_OK;
    int32_t u;
    int32_t v;
    if (state->count == 0u) {
        state->reference[0] = raw[0];
        state->reference[1] = raw[1];
        state->min[0] = raw[0];
        state->min[1] = raw[1];
        state->max[0] = raw[0];
        state->max[1] = raw[1];
    }
    u = (int32_t)raw[0] - (int32_t)state->reference[0];
    v = (int32_t)raw[1] - (int32_t)state->reference[1];
    if ((u > LC_CAL_ELLIPSE_SPAN) || (u < -LC_CAL_ELLIPSE_SPAN) || (v > LC_CAL_ELLIPSE_SPAN)
        || (v < -LC_CAL_ELLIPSE_SPAN) || (state->count >= LC_CAL_ELLIPSE_MAX_SAMPLES)) {
        if (state->rejected < 0xFFFFFFFFu) {
            state->rejected++;
        }
        status = LC_CAL_ERR_RANGE;
    } else {
        /* |u|, |v| <= 4095: squares < 2^24, 4th-order terms < 2^48, sums < 2^62. */
        const int32_t uu = u * u;
        const int32_t uv = u * v;
        const int32_t vv = v * v;
        lc_cal_fit_accumulate(&state->moment[0], 1);
        lc_cal_fit_accumulate(&state->moment[1], (int64_t)u);
        lc_cal_fit_accumulate(&state->moment[2], (int64_t)v);
        lc_cal_fit_accumulate(&state->moment[3], (int64_t)uu);
        lc_cal_fit_accumulate(&state->moment[4], (int64_t)uv);
        lc_cal_fit_accumulate(&state->moment[5], (int64_t)vv);
        lc_cal_fit_accumulate(&state->moment[6], (int64_t)uu * (int64_t)u);
        lc_cal_fit_accumulate(&state->moment[7], (int64_t)uu * (int64_t)v);
        lc_cal_fit_accumulate(&state->moment[8], (int64_t)vv * (int64_t)u);
        lc_cal_fit_accumulate(&state->moment[9], (int64_t)vv * (int64_t)v);
        lc_cal_fit_accumulate(&state->moment[10], (int64_t)uu * (int64_t)uu);
        lc_cal_fit_accumulate(&state->moment[11], (int64_t)uu * (int64_t)uv);
        lc_cal_fit_accumulate(&state->moment[12], (int64_t)uu * (int64_t)vv);
        lc_cal_fit_accumulate(&state->moment[13], (int64_t)uv * (int64_t)vv);
        lc_cal_fit_accumulate(&state->moment[14], (int64_t)vv * (int64_t)vv);
        if (raw[0] < state->min[0]) {
            state->min[0] = raw[0];
        }
        if (raw[0] > state->max[0]) {
            state->max[0] = raw[0];
        }
        if (raw[1] < state->min[1]) {
            state->min[1] = raw[1];
        }
        if (raw[1] > state->max[1]) {
            state->max[1] = raw[1];
        }
        state->count++;
    }
    return status;
}

/* Moments about (cu, cv): T[5p + q] = sum (u - cu)^p (v - cv)^q, by the binomial theorem
   evaluated modulo 2^64. Every exact result fits int64 (|u - cu| <= span), so the
   wrap-around of the intermediate terms cancels. */
static void lc_cal_fit_recentre(const int64_t moment[15], int32_t cu, int32_t cv, int64_t centred[25])
{
    /* Binomial coefficients C(n, k), n, k <= 4. */
    static const LC_ROM uint64_t binomial[25] = {
        1U, 0U, 0U, 0U, 0U,
        1U, 1U, 0U, 0U, 0U,
        1U, 2U, 1U, 0U, 0U,
        1U, 3U, 3U, 1U, 0U,
        1U, 4U, 6U, 4U, 1U
    };
    /* Position of sum u^p v^q in lc_cal_ellipse_t.moment, indexed [5p + q] (p + q <= 4). */
    static const LC_ROM uint8_t moment_index[25] = {
        0u, 2u, 5u, 9u, 14u,
        1u, 4u, 8u, 13u, 0u,
        3u, 7u, 12u, 0u, 0u,
        6u, 11u, 0u, 0u, 0u,
        10u, 0u, 0u, 0u, 0u
    };
    uint64_t s[25];
    uint64_t shifted[25];
    uint64_t pu[5];
    uint64_t pv[5];
    uint32_t p;
    uint32_t q;
    uint32_t i;
    const uint64_t mu = 0U - (uint64_t)(int64_t)cu;
    const uint64_t mv = 0U - (uint64_t)(int64_t)cv;
    pu[0] = 1U;
    pv[0] = 1U;
    for (i = 1u; i < 5u; i++) {
        pu[i] = pu[i - 1u] * mu;
        pv[i] = pv[i - 1u] * mv;
    }
    for (i = 0u; i < 25u; i++) {
        s[i] = (uint64_t)moment[moment_index[i]];
        shifted[i] = 0U;
        centred[i] = 0;
    }
    for (p = 0u; p < 5u; p++) {
        for (q = 0u; (p + q) < 5u; q++) {
            uint64_t acc = 0U;
            for (i = 0u; i <= p; i++) {
                acc += binomial[(5u * p) + i] * pu[p - i] * s[(5u * i) + q];
            }
            shifted[(5u * p) + q] = acc;
        }
    }
    for (p = 0u; p < 5u; p++) {
        for (q = 0u; (p + q) < 5u; q++) {
            uint64_t acc = 0U;
            for (i = 0u; i <= q; i++) {
                acc += binomial[(5u * q) + i] * pv[q - i] * shifted[(5u * p) + i];
            }
            centred[(5u * p) + q] = lc_as_int64(acc);
        }
    }
}

/* Equilibrated Gram matrix of (uv, v^2, u, v, 1, u^2): gram[6a + b] = K_ab 2^-(e_a + e_b),
   diagonal in [2^28, 2^30], so |gram| <= 2^30 everywhere (Cauchy-Schwarz on the exact
   moments); an entry beyond it (impossible for moments of real samples) is refused. */
static lc_cal_status_t lc_cal_fit_gram(const int64_t centred[25], int64_t gram[36], int32_t expo[6])
{
    /* Exponents (p, q) of the basis uv, v^2, u, v, 1, u^2 (u^2 = the x^2 term, fixed to 1). */
    static const LC_ROM uint8_t basis_p[6] = { 1u, 0u, 1u, 0u, 0u, 2u };
    static const LC_ROM uint8_t basis_q[6] = { 1u, 2u, 0u, 1u, 0u, 0u };
    lc_cal_status_t status = LC_CAL_OK;
    uint32_t a;
    uint32_t b;
    for (a = 0u; a < 6u; a++) {
        const uint32_t p = 2u * (uint32_t)basis_p[a];
        const uint32_t q = 2u * (uint32_t)basis_q[a];
        const int64_t diagonal = centred[(5u * p) + q];
        if (diagonal <= 0) {
            status = LC_CAL_ERR_DEGENERATE;
            expo[a] = 0;
        } else {
            const int32_t bits = (int32_t)lc_bit_length64((uint64_t)diagonal);
            if (bits >= 29) {
                expo[a] = (bits - 29) / 2;
            } else {
                expo[a] = -((30 - bits) / 2);
            }
        }
    }
    for (a = 0u; a < 6u; a++) {
        for (b = 0u; b < 6u; b++) {
            const uint32_t p = (uint32_t)basis_p[a] + (uint32_t)basis_p[b];
            const uint32_t q = (uint32_t)basis_q[a] + (uint32_t)basis_q[b];
            int64_t g = 0;
            if ((lc_cal_fit_scale(centred[(5u * p) + q], -(expo[a] + expo[b]), &g) == 0u)
                || (g > LC_CAL_FIT_Q30) || (g < -LC_CAL_FIT_Q30)) {
                status = LC_CAL_ERR_DEGENERATE;
                g = 0;
            }
            gram[(6u * a) + b] = g;
        }
    }
    return status;
}

/* A Cholesky entry kept only when |value| <= 2^30 + 2^27: exact arithmetic gives <= 2^30
   (the squares of a row sum to its diagonal, <= 2^60), and the limit keeps every sum of
   the factorisation and the back substitution below 2^63. Beyond it: ERR_DEGENERATE. */
static int64_t lc_cal_fit_chol_entry(int64_t value, lc_cal_status_t *status)
{
    int64_t result = 0;
    if ((value <= LC_CAL_FIT_CHOL_LIMIT) && (value >= -LC_CAL_FIT_CHOL_LIMIT)) {
        result = value;
    } else {
        *status = LC_CAL_ERR_DEGENERATE;
    }
    return result;
}

/* Cholesky factor (Q30, lower, chol[6i + j]) of the equilibrated Gram matrix; the last
   pivot is the scaled residual. ERR_DEGENERATE when a pivot of the first five falls
   below 2^-10 (the normal equations are ill-conditioned). */
static lc_cal_status_t lc_cal_fit_cholesky(const int64_t gram[36], int64_t chol[36])
{
    lc_cal_status_t status = LC_CAL_OK;
    uint32_t i;
    uint32_t j;
    uint32_t k;
    for (i = 0u; i < 36u; i++) {
        chol[i] = 0;
    }
    for (j = 0u; j < 6u; j++) {
        if (status == LC_CAL_OK) {
            int64_t acc = gram[(6u * j) + j] * LC_CAL_FIT_Q30;
            for (k = 0u; k < j; k++) {
                acc -= chol[(6u * j) + k] * chol[(6u * j) + k];
            }
            if ((j < 5u) && (acc < 1099511627776LL)) {
                status = LC_CAL_ERR_DEGENERATE;
            } else {
                chol[(6u * j) + j] = lc_cal_fit_chol_entry(lc_cal_fit_sqrt(acc), &status);
                for (i = j + 1u; i < 6u; i++) {
                    int64_t num = gram[(6u * i) + j] * LC_CAL_FIT_Q30;
                    int64_t entry = 0;
                    for (k = 0u; k < j; k++) {
                        num -= chol[(6u * i) + k] * chol[(6u * j) + k];
                    }
                    if (lc_cal_fit_muldiv(num, 1, chol[(6u * j) + j], &entry) == 0u) {
                        status = LC_CAL_ERR_DEGENERATE;
                    }
                    chol[(6u * i) + j] = lc_cal_fit_chol_entry(entry, &status);
                }
            }
        }
    }
    return status;
}

/* Back substitution L5' y = -l6 (y in Q26, |y| < 16), then the conic in fixed point:
   conic[] = A, B (Q24), C, D (Q16 counts), E (Q8 counts^2). */
static lc_cal_status_t lc_cal_fit_conic(const int64_t chol[36], const int32_t expo[6], int64_t conic[5])
{
    static const LC_ROM int32_t to_format[5] = { -2, -2, -10, -10, -18 };
    lc_cal_status_t status = LC_CAL_OK;
    int64_t y[5] = { 0 };
    uint32_t n;
    for (n = 0u; n < 5u; n++) {
        const uint32_t i = 4u - n;
        int64_t num = chol[30u + i] * 67108864LL;
        uint32_t j;
        for (j = i + 1u; j < 5u; j++) {
            num += chol[(6u * j) + i] * y[j];
        }
        if (status == LC_CAL_OK) {
            if ((lc_cal_fit_muldiv(-num, 1, chol[(6u * i) + i], &y[i]) == 0u) || (y[i] >= LC_CAL_FIT_Q30)
                || (y[i] <= -LC_CAL_FIT_Q30)) {
                status = LC_CAL_ERR_DEGENERATE;
                y[i] = 0;
            }
        }
    }
    for (n = 0u; n < 5u; n++) {
        conic[n] = 0;
        if (status == LC_CAL_OK) {
            if (lc_cal_fit_scale(y[n], (expo[5] - expo[n]) + to_format[n], &conic[n]) == 0u) {
                status = LC_CAL_ERR_RANGE;
            }
        }
    }
    return status;
}

/* a + b when |a|, |b| < 2^62 (so the sum fits int64); otherwise 0 with the overflow flag
   cleared. The limit is far above every sum the fit forms; it makes the proof local. */
static int64_t lc_cal_fit_add(int64_t a, int64_t b, uint8_t *ok)
{
    int64_t result = 0;
    if ((a < LC_CAL_FIT_2_62) && (a > -LC_CAL_FIT_2_62) && (b < LC_CAL_FIT_2_62) && (b > -LC_CAL_FIT_2_62)) {
        result = a + b;
    } else {
        *ok = 0u;
    }
    return result;
}

/* Product helper for the ellipse geometry: a b / c with the overflow flag accumulated. */
static int64_t lc_cal_fit_md(int64_t a, int64_t b, int64_t c, uint8_t *ok)
{
    int64_t result;
    if (lc_cal_fit_muldiv(a, b, c, &result) == 0u) {
        *ok = 0u;
    }
    return result;
}

/* Centre, shape and coverage of the conic; params on success. box[] = ulo, uhi, vlo, vhi,
   cu, cv (relative to the reference); origin[] = the reference sample. */
static lc_cal_status_t lc_cal_fit_map(const int64_t conic[5], const int32_t box[6], const int16_t origin[2],
                                      uint16_t radius, lc_cal_params_t *params)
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
            if ((lc_cal_fit_muldiv(trace, trace, LC_CAL_FIT_Q24, &trace2) == 0u) || ((256 * trace2) > (4225 * det4))) {
                status = LC_CAL_ERR_RANGE;
            }
        }
    }
    if (status == LC_CAL_OK) {
        const int64_t u0 = lc_cal_fit_add(lc_cal_fit_md(a, d, det4, &ok), -lc_cal_fit_md(2 * b, c, det4, &ok), &ok);
        const int64_t v0 = lc_cal_fit_add(lc_cal_fit_md(a, c, det4, &ok),
                                          -lc_cal_fit_md(2 * LC_CAL_FIT_Q24, d, det4, &ok), &ok);
        int64_t k = 0;
        if ((ok == 0u) || (u0 >= LC_CAL_FIT_Q30) || (u0 <= -LC_CAL_FIT_Q30) || (v0 >= LC_CAL_FIT_Q30)
            || (v0 <= -LC_CAL_FIT_Q30)) {
            status = LC_CAL_ERR_RANGE;
        } else {
            k = lc_cal_fit_md(u0, u0, 65536, &ok);
            k = lc_cal_fit_add(k, lc_cal_fit_md(lc_cal_fit_md(a, u0, LC_CAL_FIT_Q24, &ok), v0, 65536, &ok), &ok);
            k = lc_cal_fit_add(k, lc_cal_fit_md(lc_cal_fit_md(b, v0, LC_CAL_FIT_Q24, &ok), v0, 65536, &ok), &ok);
            k = lc_cal_fit_add(k, -(e * 256), &ok);
            if (k <= 0) {
                status = LC_CAL_ERR_NOT_ELLIPSE;
            } else if ((ok == 0u) || (k >= 70368744177664LL)) {
                status = LC_CAL_ERR_RANGE;
            } else {
                /* nothing to reject */
            }
        }
        if (status == LC_CAL_OK) {
            const int64_t s = lc_cal_fit_sqrt(det4 * 4194304);
            const int64_t t = lc_cal_fit_sqrt(((LC_CAL_FIT_Q24 + b) + (2 * s)) * LC_CAL_FIT_Q24);
            const int64_t root_k = lc_cal_fit_sqrt(k * 65536);
            int64_t scale = 0;
            if (radius != 0u) {
                scale = lc_cal_fit_md((int64_t)radius * LC_CAL_FIT_Q24, 65536, root_k, &ok);
            } else {
                const int64_t diff = LC_CAL_FIT_Q24 - b;
                const int64_t spread = lc_cal_fit_sqrt((diff * diff) + (a * a));
                const int64_t lambda = ((LC_CAL_FIT_Q24 + b) - spread) / 2;
                if (lambda <= 0) {
                    status = LC_CAL_ERR_NOT_ELLIPSE;
                } else {
                    scale = lc_cal_fit_md(LC_CAL_FIT_Q24, LC_CAL_FIT_Q24, lc_cal_fit_sqrt(lambda * LC_CAL_FIT_Q24),
                                          &ok);
                }
            }
            if (status == LC_CAL_OK) {
                int64_t gain[4];
                int16_t entry[4] = { 0 };
                uint8_t shift = 0u;
                gain[0] = lc_cal_fit_md(scale, lc_cal_fit_md(LC_CAL_FIT_Q24 + s, LC_CAL_FIT_Q24, t, &ok),
                                        LC_CAL_FIT_Q24, &ok);
                gain[1] = lc_cal_fit_md(scale, lc_cal_fit_md(a, 8388608, t, &ok), LC_CAL_FIT_Q24, &ok);
                gain[2] = lc_cal_fit_md(scale, lc_cal_fit_md(b + s, LC_CAL_FIT_Q24, t, &ok), LC_CAL_FIT_Q24, &ok);
                gain[3] = lc_cal_fit_md(scale, lc_cal_fit_sqrt(s * LC_CAL_FIT_Q24), LC_CAL_FIT_Q24, &ok);
                const uint8_t fits = lc_cal_fit_quantise(gain, &shift, entry);
                /* Coverage: the samples reach 0.8 of the half-extent on all four sides. */
                const int64_t wx = lc_cal_fit_sqrt(lc_cal_fit_md(k, 4 * b, det4, &ok)) * 256;
                const int64_t wy = lc_cal_fit_sqrt(lc_cal_fit_md(k, 4 * LC_CAL_FIT_Q24, det4, &ok)) * 256;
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
                        const int64_t ox = ((((int64_t)origin[0] + (int64_t)box[4]) * 256)
                                            + lc_round_shift64(u0, 8u));
                        const int64_t oy = ((((int64_t)origin[1] + (int64_t)box[5]) * 256)
                                            + lc_round_shift64(v0, 8u));
                        /* |ox|, |oy| < 2^24 for a centre within the box (|u0| < 2^30); the test
                           states the int32 range the conversion needs */
                        if ((ox > INT32_MAX) || (ox < INT32_MIN) || (oy > INT32_MAX) || (oy < INT32_MIN)) {
                            status = LC_CAL_ERR_RANGE;
                        } else {
                            int32_t offset[3] = { 0 };
                            offset[0] = (int32_t)ox;
                            offset[1] = (int32_t)oy;
                            lc_cal_fit_store(params, LC_CAL_METHOD_ELLIPSE, shift, offset, entry);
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
    if (radius > LC_CAL_MAX_RADIUS) {
        status = LC_CAL_ERR_PARAMS;
    } else if (state->count < 6u) {
        status = LC_CAL_ERR_TOO_FEW;
    } else {
        int64_t centred[25];
        int64_t gram[36];
        int64_t chol[36];
        int64_t conic[5];
        int32_t expo[6];
        int32_t box[6];
        box[0] = (int32_t)state->min[0] - (int32_t)state->reference[0];
        box[1] = (int32_t)state->max[0] - (int32_t)state->reference[0];
        box[2] = (int32_t)state->min[1] - (int32_t)state->reference[1];
        box[3] = (int32_t)state->max[1] - (int32_t)state->reference[1];
        box[4] = box[0] + ((box[1] - box[0]) / 2);
        box[5] = box[2] + ((box[3] - box[2]) / 2);
        lc_cal_fit_recentre(state->moment, box[4], box[5], centred);
        status = lc_cal_fit_gram(centred, gram, expo);
        if (status == LC_CAL_OK) {
            status = lc_cal_fit_cholesky(gram, chol);
        }
        if (status == LC_CAL_OK) {
            status = lc_cal_fit_conic(chol, expo, conic);
        }
        if (status == LC_CAL_OK) {
            status = lc_cal_fit_map(conic, box, state->reference, radius, params);
        }
    }
    return status;
}
