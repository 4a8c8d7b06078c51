/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal_num: the shared integer steps of the on-device fits; see lc_cal_num.h.
 */

#include "lc_cal_num.h"
#include "lc_fixed.h"

#define LC_CAL_NUM_2_61 2305843009213693952LL
#define LC_CAL_NUM_CHOL_LIMIT 1207959552LL
#define LC_CAL_NUM_PIVOT_MIN 1099511627776LL
#define LC_CAL_NUM_Y_LIMIT 1073741824LL
#define LC_CAL_NUM_TRIANGLE 55u

/* ---- 128-bit words ------------------------------------------------------------------ */

/* 128-bit product of two uint64. */
static void lc_cal_num_mul128(uint64_t a, uint64_t b, uint64_t *hi, uint64_t *lo)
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

/* -w modulo 2^128. */
static void lc_cal_num_negate(lc_cal_wide_t *w)
{
    uint64_t hi = ~w->hi;
    if (w->lo == 0U) {
        hi = hi + 1U;
    }
    w->lo = 0U - w->lo;
    w->hi = hi;
}

void lc_cal_num_wide_add(lc_cal_wide_t *sum, const lc_cal_wide_t *term)
{
    const uint64_t lo = sum->lo + term->lo;
    uint64_t hi = sum->hi + term->hi;
    if (lo < sum->lo) {
        hi = hi + 1U;
    }
    sum->lo = lo;
    sum->hi = hi;
}

void lc_cal_num_accumulate(lc_cal_wide_t *sum, int64_t term)
{
    lc_cal_wide_t w;
    w.lo = (uint64_t)term;
    w.hi = 0U;
    if (term < 0) {
        w.hi = 0xFFFFFFFFFFFFFFFFU;
    }
    lc_cal_num_wide_add(sum, &w);
}

void lc_cal_num_product(int64_t a, int64_t b, lc_cal_wide_t *product)
{
    lc_cal_num_mul128(lc_magnitude64(a), lc_magnitude64(b), &product->hi, &product->lo);
    if ((a < 0) != (b < 0)) {
        lc_cal_num_negate(product);
    }
}

/* *w times a small signed factor, modulo 2^128 (the re-centring's binomial terms). */
static void lc_cal_num_wide_times(lc_cal_wide_t *w, int64_t factor)
{
    const uint64_t m = lc_magnitude64(factor);
    uint64_t hi;
    uint64_t lo;
    lc_cal_num_mul128(w->lo, m, &hi, &lo);
    w->hi = hi + (w->hi * m);
    w->lo = lo;
    if (factor < 0) {
        lc_cal_num_negate(w);
    }
}

/* The bit length of a 128-bit word read as unsigned. */
static uint32_t lc_cal_num_wide_bits(const lc_cal_wide_t *w)
{
    uint32_t bits = lc_bit_length64(w->lo);
    if (w->hi != 0U) {
        bits = 64U + lc_bit_length64(w->hi);
    }
    return bits;
}

/* Arithmetic right shift of a 64-bit two's-complement word by s (0..63), unsigned. */
static uint64_t lc_cal_num_sar(uint64_t v, uint32_t s)
{
    uint64_t r = v >> s;
    if ((v >> 63U) != 0U) {
        r = ~((~v) >> s);
    }
    return r;
}

uint8_t lc_cal_num_wide_scale(const lc_cal_wide_t *value, int32_t e, int64_t limit, int64_t *result)
{
    uint8_t ok = 0u;
    uint64_t low = 0U;
    uint64_t high = 0U;
    *result = 0;
    if ((e > 0) && (e < 128)) {
        /* floor((value + 2^(e-1)) / 2^e), the half added modulo 2^128 */
        const uint32_t s = (uint32_t)e;
        lc_cal_wide_t v = *value;
        lc_cal_wide_t half;
        half.lo = 0U;
        half.hi = 0U;
        if (s <= 64U) {
            const uint32_t bit = s - 1U;
            half.lo = 1ULL << bit;
        } else {
            const uint32_t bit = s - 65U;
            half.hi = 1ULL << bit;
        }
        lc_cal_num_wide_add(&v, &half);
        if (s < 64U) {
            low = (v.lo >> s) | (v.hi << (64U - s));
            high = lc_cal_num_sar(v.hi, s);
        } else {
            low = lc_cal_num_sar(v.hi, s - 64U);
            high = lc_cal_num_sar(v.hi, 63U);
        }
        ok = 1u;
    } else if (e <= 0) {
        /* an exact left shift, meaningful only for |value| <= 2^31 and e > -32 */
        const uint64_t sign = lc_cal_num_sar(value->lo, 63U);
        const int64_t v = lc_as_int64(value->lo);
        if ((value->hi == sign) && (v <= 2147483648LL) && (v >= -2147483648LL) && (e > -32)) {
            const int32_t negated = -e;
            const uint32_t s = (uint32_t)negated;
            const uint64_t factor = 1ULL << s;
            const int64_t scaled = v * (int64_t)factor;
            low = (uint64_t)scaled;
            high = lc_cal_num_sar(low, 63U);
            ok = 1u;
        } else if ((value->hi == 0U) && (value->lo == 0U)) {
            ok = 1u;
        } else {
            /* too large: refused below */
        }
    } else {
        /* e >= 128: no 128-bit value survives it but zero, refused as out of range */
    }
    if (ok != 0u) {
        const int64_t r = lc_as_int64(low);
        if ((high != lc_cal_num_sar(low, 63U)) || (r > limit) || (r < -limit)) {
            ok = 0u;
        } else {
            *result = r;
        }
    }
    return ok;
}

/* ---- 64-bit helpers --------------------------------------------------------------------- */

/* One 32-bit quotient digit of (un 2^32 + next) / vn (vn normalised: top bit set, un < vn):
   Knuth's estimate from the top digits, too large by at most 2 (Knuth, TAOCP 4.3.1,
   Theorem B), so two guarded corrections; *rest = the new remainder. */
static uint64_t lc_cal_num_digit(uint64_t un, uint64_t next, uint64_t vn, uint64_t *rest)
{
    const uint64_t vn1 = vn >> 32U;
    const uint64_t vn0 = vn & 0xFFFFFFFFU;
    uint64_t q = 0U;
    uint64_t rhat = 0U;
    uint32_t k;
    if (vn1 != 0U) {                 /* always: vn is normalised; stated for analysers */
        q = un / vn1;
        rhat = un - (q * vn1);
    }
    for (k = 0u; k < 2u; k++) {
        if ((rhat <= 0xFFFFFFFFU) && ((q > 0xFFFFFFFFU) || ((q * vn0) > ((rhat << 32U) | next)))) {
            q = q - 1U;
            rhat = rhat + vn1;
        }
    }
    *rest = ((un << 32U) | next) - (q * vn);
    return q;
}

/* floor((u1 2^64 + u0) / v) for v > 0 and u1 < v (the quotient fits 64 bits): Knuth's
   algorithm D on 32-bit digits (Hacker's Delight, divlu), two digits. The 64 / 64-bit
   divisions of the estimates are the compiler's helper on targets without a 64-bit divide
   (__aeabi_uldivmod on Arm; every estimate divisor is >= 2^31). */
static uint64_t lc_cal_num_divide(uint64_t u1, uint64_t u0, uint64_t v)
{
    const uint32_t bits = lc_bit_length64(v);
    uint64_t q = 0U;
    if (bits != 0U) {
        const uint32_t s = 64U - bits;              /* 0..63: v << s has its top bit set */
        const uint64_t vn = v << s;
        const uint64_t un10 = u0 << s;
        uint64_t un32 = u1 << s;
        uint64_t rest = 0U;
        uint64_t q1;
        uint64_t q0;
        if (s != 0U) {
            const uint32_t down = 64U - s;
            un32 = un32 | (u0 >> down);
        }
        q1 = lc_cal_num_digit(un32, un10 >> 32U, vn, &rest);
        q0 = lc_cal_num_digit(rest, un10 & 0xFFFFFFFFU, vn, &rest);
        q = ((q1 & 0xFFFFFFFFU) << 32U) | (q0 & 0xFFFFFFFFU);
    }
    return q;
}

uint8_t lc_cal_num_muldiv(int64_t a, int64_t b, int64_t c, int64_t *result)
{
    const uint64_t d = (uint64_t)c;
    uint64_t hi;
    uint64_t lo;
    uint8_t ok = 0u;
    lc_cal_num_mul128(lc_magnitude64(a), lc_magnitude64(b), &hi, &lo);
    {
        const uint64_t sum = lo + (d >> 1U);
        if (sum < lo) {
            hi = hi + 1U;
        }
        lo = sum;
    }
    *result = 0;
    if ((c > 0) && (hi < d)) {
        const uint64_t quo = lc_cal_num_divide(hi, lo, d);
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

int64_t lc_cal_num_md(int64_t a, int64_t b, int64_t c, uint8_t *ok)
{
    int64_t result;
    if (lc_cal_num_muldiv(a, b, c, &result) == 0u) {
        *ok = 0u;
    }
    return result;
}

int64_t lc_cal_num_add(int64_t a, int64_t b, uint8_t *ok)
{
    int64_t result = 0;
    if ((a < LC_CAL_NUM_2_62) && (a > -LC_CAL_NUM_2_62) && (b < LC_CAL_NUM_2_62) && (b > -LC_CAL_NUM_2_62)) {
        result = a + b;
    } else {
        *ok = 0u;
    }
    return result;
}

uint8_t lc_cal_num_scale(int64_t value, int32_t e, int64_t *result)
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
            if ((scaled >= LC_CAL_NUM_2_62) || (scaled <= -LC_CAL_NUM_2_62)) {
                ok = 0u;
            }
            for (i = 0u; i < s; i++) {
                if ((scaled < LC_CAL_NUM_2_61) && (scaled > -LC_CAL_NUM_2_61)) {
                    scaled = scaled * 2;
                } else {
                    ok = 0u;
                }
            }
            *result = 0;
            if (ok != 0u) {
                *result = scaled;
            }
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

uint64_t lc_cal_num_isqrt(uint64_t value)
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

/* Below 2^32, which the mask (no-op) states for analysers. */
int64_t lc_cal_num_sqrt(int64_t value)
{
    int64_t result = 0;
    if (value > 0) {
        const uint64_t root = lc_cal_num_isqrt((uint64_t)value) & 0xFFFFFFFFU;
        result = (int64_t)root;
    }
    return result;
}

uint8_t lc_cal_num_quantise(const int64_t *gain, uint32_t count, uint8_t *shift, int16_t *entry)
{
    uint8_t found = 0u;
    uint32_t s;
    *shift = 0u;
    for (s = 0u; s <= 15u; s++) {
        if ((found == 0u) && (count <= 6u)) {
            int16_t candidate[6] = { 0 };
            uint8_t fits = 1u;
            uint32_t i;
            for (i = 0u; i < count; i++) {
                const int64_t q = lc_round_shift64(gain[i], 9u + s);
                if ((q > 32767) || (q < -32768)) {
                    fits = 0u;
                } else {
                    candidate[i] = (int16_t)q;
                }
            }
            if (fits != 0u) {
                for (i = 0u; i < count; i++) {
                    entry[i] = candidate[i];
                }
                *shift = (uint8_t)s;
                found = 1u;
            }
        }
    }
    return found;
}

void lc_cal_num_store(lc_cal_params_t *params, uint8_t method, uint8_t shift, const int32_t offset[3],
                       const int16_t upper[6])
{
    /* row-major position of each upper-triangle entry, and of its mirror */
    static const LC_ROM uint8_t at[6] = { 0u, 1u, 2u, 4u, 5u, 8u };
    static const LC_ROM uint8_t mirror[6] = { 0u, 3u, 6u, 4u, 7u, 8u };
    uint32_t i;
    params->version = LC_CAL_PARAMS_VERSION;
    params->shift = shift;
    params->method = method;
    for (i = 0u; i < 3u; i++) {
        params->offset[i] = offset[i];
    }
    for (i = 0u; i < 6u; i++) {
        params->matrix[at[i]] = upper[i];
        params->matrix[mirror[i]] = upper[i];
    }
    params->reserved = 0u;
    lc_cal_params_seal(params);
}

/* ---- least squares on moment sums ------------------------------------------------------ */

/* Position of the sum of x^p y^q z^r (p + q + r <= 4) in a moment array: by degree, then
   p descending, then q descending (nvar 2: r = 0). */
static uint32_t lc_cal_num_index(uint32_t nvar, uint32_t p, uint32_t q, uint32_t r)
{
    const uint32_t d = p + q + r;
    const uint32_t rest = d - p;
    uint32_t index = ((d * (d + 1u)) / 2u) + q;
    if (nvar == 3u) {
        index = (((d * (d + 1u)) * (d + 2u)) / 6u) + (((rest * (rest + 1u)) / 2u) + r);
    }
    return index;
}

/* Sums about the centre, in place: axis by axis the binomial shift sum_i C(e, i) (-c)^(e-i)
   S[.., i, ..], evaluated modulo 2^128 (exact: every result fits), exponents descending so
   that each sum is read before it is replaced. */
static void lc_cal_num_recentre(lc_cal_wide_t *s, uint32_t nvar, const int64_t centre[3])
{
    /* Exponents (p, q, r) of the moment sums in their order (3 variables; the 2-variable
       order is the same with r = 0). */
    static const LC_ROM uint8_t exponent3[35][3] = {
        { 0u, 0u, 0u },
        { 1u, 0u, 0u },
        { 0u, 1u, 0u },
        { 0u, 0u, 1u },
        { 2u, 0u, 0u },
        { 1u, 1u, 0u },
        { 1u, 0u, 1u },
        { 0u, 2u, 0u },
        { 0u, 1u, 1u },
        { 0u, 0u, 2u },
        { 3u, 0u, 0u },
        { 2u, 1u, 0u },
        { 2u, 0u, 1u },
        { 1u, 2u, 0u },
        { 1u, 1u, 1u },
        { 1u, 0u, 2u },
        { 0u, 3u, 0u },
        { 0u, 2u, 1u },
        { 0u, 1u, 2u },
        { 0u, 0u, 3u },
        { 4u, 0u, 0u },
        { 3u, 1u, 0u },
        { 3u, 0u, 1u },
        { 2u, 2u, 0u },
        { 2u, 1u, 1u },
        { 2u, 0u, 2u },
        { 1u, 3u, 0u },
        { 1u, 2u, 1u },
        { 1u, 1u, 2u },
        { 1u, 0u, 3u },
        { 0u, 4u, 0u },
        { 0u, 3u, 1u },
        { 0u, 2u, 2u },
        { 0u, 1u, 3u },
        { 0u, 0u, 4u }
    };
    static const LC_ROM uint8_t exponent2[15][3] = {
        { 0u, 0u, 0u },
        { 1u, 0u, 0u },
        { 0u, 1u, 0u },
        { 2u, 0u, 0u },
        { 1u, 1u, 0u },
        { 0u, 2u, 0u },
        { 3u, 0u, 0u },
        { 2u, 1u, 0u },
        { 1u, 2u, 0u },
        { 0u, 3u, 0u },
        { 4u, 0u, 0u },
        { 3u, 1u, 0u },
        { 2u, 2u, 0u },
        { 1u, 3u, 0u },
        { 0u, 4u, 0u }
    };
    static const LC_ROM uint8_t binomial[5][5] = {
        { 1u, 0u, 0u, 0u, 0u }, { 1u, 1u, 0u, 0u, 0u }, { 1u, 2u, 1u, 0u, 0u },
        { 1u, 3u, 3u, 1u, 0u }, { 1u, 4u, 6u, 4u, 1u }
    };
    const uint32_t sums = 15u + (20u * (nvar - 2u));
    uint32_t axis;
    for (axis = 0u; axis < nvar; axis++) {
        int64_t power[5];
        int64_t c = centre[axis];
        uint32_t e;
        if (c > 32768) {            /* the caller checked it; stated for analysers */
            c = 32768;
        } else if (c < -32768) {
            c = -32768;
        } else {
            /* in range */
        }
        power[0] = 1;
        power[1] = -c;
        power[2] = power[1] * power[1];
        power[3] = power[2] * power[1];
        power[4] = power[2] * power[2];
        for (e = 4u; e >= 1u; e--) {
            uint32_t m;
            for (m = 0u; m < sums; m++) {
                uint32_t exponent[3];
                uint32_t k;
                for (k = 0u; k < 3u; k++) {
                    exponent[k] = (uint32_t)exponent3[m][k];
                    if (nvar == 2u) {
                        exponent[k] = (uint32_t)exponent2[m % 15u][k];
                    }
                }
                if (exponent[axis] == e) {
                    uint32_t i;
                    for (i = 0u; i < e; i++) {
                        lc_cal_wide_t term;
                        exponent[axis] = i;
                        term = s[lc_cal_num_index(nvar, exponent[0], exponent[1], exponent[2])];
                        lc_cal_num_wide_times(&term, (int64_t)binomial[e][i] * power[e - i]);
                        lc_cal_num_wide_add(&s[m], &term);
                    }
                }
            }
        }
    }
}

/* K_ab = sum of sign sign T[exponents added] over the terms of basis a and b, mod 2^128. */
static void lc_cal_num_gram_entry(const lc_cal_wide_t *centred, uint32_t nvar, const lc_cal_basis_t *a,
                                   const lc_cal_basis_t *b, lc_cal_wide_t *sum)
{
    uint32_t s;
    sum->lo = 0U;
    sum->hi = 0U;
    for (s = 0u; s < (uint32_t)a->terms; s++) {
        uint32_t t;
        for (t = 0u; t < (uint32_t)b->terms; t++) {
            const uint32_t p = (uint32_t)a->exponent[s][0] + (uint32_t)b->exponent[t][0];
            const uint32_t q = (uint32_t)a->exponent[s][1] + (uint32_t)b->exponent[t][1];
            const uint32_t r = (uint32_t)a->exponent[s][2] + (uint32_t)b->exponent[t][2];
            lc_cal_wide_t term = centred[lc_cal_num_index(nvar, p, q, r)];
            if (((int32_t)a->sign[s] * (int32_t)b->sign[t]) < 0) {
                lc_cal_num_negate(&term);
            }
            lc_cal_num_wide_add(sum, &term);
        }
    }
}

/* Packed lower triangle: entry (i, j), i >= j. */
static uint32_t lc_cal_num_tri(uint32_t i, uint32_t j)
{
    return ((i * (i + 1u)) / 2u) + j;
}

/* Equilibrated Gram matrix: gram[tri(a, b)] = K_ab 2^-(e_a + e_b), diagonal in [2^28, 2^30].
   A diagonal entry <= 0 or any entry beyond 2^30 (impossible for real samples) is refused. */
static lc_cal_status_t lc_cal_num_gram(const lc_cal_wide_t *centred, uint32_t nvar,
                                         const lc_cal_basis_t *basis, uint32_t size, int64_t *gram,
                                         int32_t *expo)
{
    lc_cal_status_t status = LC_CAL_OK;
    uint32_t a;
    for (a = 0u; a < size; a++) {
        lc_cal_wide_t diagonal;
        lc_cal_num_gram_entry(centred, nvar, &basis[a], &basis[a], &diagonal);
        expo[a] = 0;
        if (((diagonal.hi >> 63U) != 0U) || ((diagonal.hi == 0U) && (diagonal.lo == 0U))) {
            status = LC_CAL_ERR_DEGENERATE;
        } else {
            const int32_t bits = (int32_t)lc_cal_num_wide_bits(&diagonal);
            if (bits >= 29) {
                expo[a] = (bits - 29) / 2;
            } else {
                expo[a] = -((30 - bits) / 2);
            }
        }
    }
    for (a = 0u; a < size; a++) {
        uint32_t b;
        for (b = 0u; b <= a; b++) {
            int64_t g = 0;
            if (status == LC_CAL_OK) {
                lc_cal_wide_t entry;
                lc_cal_num_gram_entry(centred, nvar, &basis[a], &basis[b], &entry);
                if (lc_cal_num_wide_scale(&entry, expo[a] + expo[b], LC_CAL_NUM_Q30, &g) == 0u) {
                    status = LC_CAL_ERR_DEGENERATE;
                }
            }
            gram[lc_cal_num_tri(a, b)] = g;
        }
    }
    return status;
}

/* A Cholesky entry kept only when |value| <= 2^30 + 2^27 (exact arithmetic gives <= 2^30:
   the squares of a row sum to its diagonal, <= 2^60); beyond it ERR_DEGENERATE. */
static int64_t lc_cal_num_chol_entry(int64_t value, uint8_t *ok)
{
    int64_t result = 0;
    if ((value <= LC_CAL_NUM_CHOL_LIMIT) && (value >= -LC_CAL_NUM_CHOL_LIMIT)) {
        result = value;
    } else {
        *ok = 0u;
    }
    return result;
}

/* In-place Cholesky (Q30) of the packed equilibrated Gram matrix; every running sum
   checked. ERR_DEGENERATE when a pivot of the unknowns falls below 2^-10. */
static lc_cal_status_t lc_cal_num_cholesky(int64_t *l, uint32_t size)
{
    lc_cal_status_t status = LC_CAL_OK;
    uint8_t ok = 1u;
    uint32_t j;
    for (j = 0u; j < size; j++) {
        if (ok != 0u) {
            int64_t acc = l[lc_cal_num_tri(j, j)] * LC_CAL_NUM_Q30;
            uint32_t k;
            for (k = 0u; k < j; k++) {
                const int64_t v = l[lc_cal_num_tri(j, k)];
                acc = lc_cal_num_add(acc, -(v * v), &ok);
            }
            if ((j < (size - 1u)) && (acc < LC_CAL_NUM_PIVOT_MIN)) {
                ok = 0u;
            }
            l[lc_cal_num_tri(j, j)] = lc_cal_num_chol_entry(lc_cal_num_sqrt(acc), &ok);
            if (ok != 0u) {
                uint32_t i;
                for (i = j + 1u; i < size; i++) {
                    int64_t num = l[lc_cal_num_tri(i, j)] * LC_CAL_NUM_Q30;
                    int64_t entry = 0;
                    for (k = 0u; k < j; k++) {
                        num = lc_cal_num_add(num, -(l[lc_cal_num_tri(i, k)] * l[lc_cal_num_tri(j, k)]), &ok);
                    }
                    if (lc_cal_num_muldiv(num, 1, l[lc_cal_num_tri(j, j)], &entry) == 0u) {
                        ok = 0u;
                    }
                    l[lc_cal_num_tri(i, j)] = lc_cal_num_chol_entry(entry, &ok);
                }
            }
        }
    }
    if (ok == 0u) {
        status = LC_CAL_ERR_DEGENERATE;
    }
    return status;
}

/* Back substitution L' y = -l (l the last row), y in Q26 with |y| < 16. */
static lc_cal_status_t lc_cal_num_back(const int64_t *l, uint32_t size, int64_t *y)
{
    const uint32_t last = size - 1u;
    lc_cal_status_t status = LC_CAL_OK;
    uint8_t ok = 1u;
    uint32_t n;
    for (n = 0u; n < last; n++) {
        const uint32_t i = last - 1u - n;
        int64_t num = l[lc_cal_num_tri(last, i)] * 67108864LL;
        uint32_t j;
        y[i] = 0;
        for (j = i + 1u; j < last; j++) {
            num = lc_cal_num_add(num, l[lc_cal_num_tri(j, i)] * y[j], &ok);
        }
        if (ok != 0u) {
            if ((lc_cal_num_muldiv(-num, 1, l[lc_cal_num_tri(i, i)], &y[i]) == 0u)
                || (y[i] >= LC_CAL_NUM_Y_LIMIT) || (y[i] <= -LC_CAL_NUM_Y_LIMIT)) {
                ok = 0u;
                y[i] = 0;
            }
        }
    }
    if (ok == 0u) {
        status = LC_CAL_ERR_DEGENERATE;
    }
    return status;
}

lc_cal_status_t lc_cal_num_solve(const lc_cal_wide_t *moment, uint32_t nvar, const int64_t centre[3],
                                   const lc_cal_basis_t *basis, uint32_t size, int64_t *coef, int64_t *pivot,
                                   int32_t *expo_last)
{
    lc_cal_wide_t centred[35];
    int64_t l[LC_CAL_NUM_TRIANGLE];
    int64_t y[LC_CAL_NUM_MAX_BASIS - 1u];
    int32_t expo[LC_CAL_NUM_MAX_BASIS];
    const uint32_t sums = 15u + (20u * (nvar - 2u));
    const uint32_t last = size - 1u;
    lc_cal_status_t status = LC_CAL_OK;
    uint32_t i;
    *pivot = 0;
    *expo_last = 0;
    for (i = 0u; i < LC_CAL_NUM_MAX_BASIS; i++) {
        expo[i] = 0;
        if (i < (LC_CAL_NUM_MAX_BASIS - 1u)) {
            y[i] = 0;
        }
    }
    for (i = 0u; i < 35u; i++) {
        centred[i].lo = 0U;
        centred[i].hi = 0U;
        if (i < sums) {
            centred[i] = moment[i];
        }
    }
    for (i = 0u; i < nvar; i++) {
        if ((centre[i] > 32768) || (centre[i] < -32768)) {
            status = LC_CAL_ERR_RANGE;
        }
    }
    if (status == LC_CAL_OK) {
        lc_cal_num_recentre(centred, nvar, centre);
        status = lc_cal_num_gram(centred, nvar, basis, size, l, expo);
    }
    if (status == LC_CAL_OK) {
        status = lc_cal_num_cholesky(l, size);
    }
    if (status == LC_CAL_OK) {
        *pivot = l[lc_cal_num_tri(last, last)];
        *expo_last = expo[last];
        status = lc_cal_num_back(l, size, y);
    }
    for (i = 0u; i < last; i++) {
        coef[i] = 0;
        if (status == LC_CAL_OK) {
            const int32_t e = ((expo[last] - expo[i]) + (int32_t)basis[i].format) - 26;
            if (lc_cal_num_scale(y[i], e, &coef[i]) == 0u) {
                status = LC_CAL_ERR_RANGE;
            }
        }
    }
    return status;
}
