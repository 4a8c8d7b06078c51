/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal_num: the integer steps the on-device fits share (128-bit moment sums, the
 * exact re-centring, the equilibrated Gram matrix, Cholesky and back substitution in
 * Q30, muldiv, integer square root, quantisation). Internal to lc_cal_fit.c and
 * lc_cal3d.c, not an API; the range proofs are in manifest.json
 * (kernels.calibration.on_device.proofs).
 */
#ifndef LC_CAL_NUM_H
#define LC_CAL_NUM_H

#include <stdint.h>

#include "lc_cal.h"

#define LC_CAL_NUM_Q30 1073741824LL
#define LC_CAL_NUM_2_62 4611686018427387904LL
#define LC_CAL_NUM_MAX_BASIS 10u

/* One function of a least-squares basis: up to three monomials of degree <= 2 with
   signs +-1, and the fixed-point format of its solved coefficient (the last function of a
   basis is the target, its coefficient fixed to 1). */
typedef struct {
    uint8_t terms;
    uint8_t exponent[3][3];   /* (p, q, r) of x^p y^q z^r, for each term */
    int8_t sign[3];
    uint8_t format;           /* the coefficient is Q(format) */
} lc_cal_basis_t;

/* *sum += term, modulo 2^128. */
void lc_cal_num_accumulate(lc_cal_wide_t *sum, int64_t term);

/* The exact product a b. */
void lc_cal_num_product(int64_t a, int64_t b, lc_cal_wide_t *product);

/* *sum += *term, modulo 2^128. */
void lc_cal_num_wide_add(lc_cal_wide_t *sum, const lc_cal_wide_t *term);

/* round(value 2^-e) (half up) into *result when its magnitude is <= limit; 0 otherwise. */
uint8_t lc_cal_num_wide_scale(const lc_cal_wide_t *value, int32_t e, int64_t limit, int64_t *result);

/* round(a b / c), halves away from zero, c > 0; 0 (and *result = 0) when |result| >= 2^63. */
uint8_t lc_cal_num_muldiv(int64_t a, int64_t b, int64_t c, int64_t *result);

/* muldiv with an overflow flag accumulated in *ok (result 0 on overflow). */
int64_t lc_cal_num_md(int64_t a, int64_t b, int64_t c, uint8_t *ok);

/* a + b when |a|, |b| < 2^62; otherwise 0 with *ok cleared. */
int64_t lc_cal_num_add(int64_t a, int64_t b, uint8_t *ok);

/* value 2^e: a left shift (fails when |value| 2^e >= 2^62) or a rounding right shift. */
uint8_t lc_cal_num_scale(int64_t value, int32_t e, int64_t *result);

/* floor(sqrt(value)). */
uint64_t lc_cal_num_isqrt(uint64_t value);

/* floor(sqrt(value)) of a non-negative int64 (0 for value <= 0). */
int64_t lc_cal_num_sqrt(int64_t value);

/* The smallest shift with every round_shift(gain, 9 + shift) in int16, and the entries. */
uint8_t lc_cal_num_quantise(const int64_t *gain, uint32_t count, uint8_t *shift, int16_t *entry);

/* Fill params (offset Q8, the symmetric matrix from its upper triangle m00 m01 m02 m11
   m12 m22) and seal it. */
void lc_cal_num_store(lc_cal_params_t *params, uint8_t method, uint8_t shift, const int32_t offset[3],
                       const int16_t upper[6]);

/* Least squares on moment sums (see lc_cal_num.c): re-centre the nvar-variable sums
   (nvar 2: 15 sums, 3: 35) on centre, build and equilibrate the Gram matrix of the size
   basis functions (the target last), Cholesky, back substitution. coef[size - 1] receives
   the coefficients in their formats, *pivot the last Cholesky pivot (Q30) and *expo_last
   the target's scaling exponent. */
lc_cal_status_t lc_cal_num_solve(const lc_cal_wide_t *moment, uint32_t nvar, const int64_t centre[3],
                                   const lc_cal_basis_t *basis, uint32_t size, int64_t *coef, int64_t *pivot,
                                   int32_t *expo_last);

#endif /* LC_CAL_NUM_H */
