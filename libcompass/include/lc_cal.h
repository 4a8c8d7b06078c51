/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal: magnetometer calibration (thesis section 5.2). Correction of raw samples with
 * a parameter struct, and the on-device calibration of the thesis's firmware: min/max
 * tracking and an incremental least-squares ellipse fit. Integer arithmetic only (no
 * float, no division in the correction).
 *
 * Correction (lc_cal_correct), for raw int16 samples x, y, z in sensor axes (the per-
 * sensor calibration of the frames: sensor axes -> per-sensor calibration -> axis map
 * and mounting rotation -> body frame -> heading, docs/frames.md):
 *
 *   out = sat16(round(M (raw - offset)))        M = matrix / 2^(15 - shift), offset = offset_q8 / 256
 *
 * computed as d_j = 256 raw_j - offset_j (int64), acc_i = sum_j matrix[3i+j] d_j
 * (int64), out_i = sat16(round_shift(acc_i, 23 - shift)), rounding half up.
 *
 * Scaling and overflow behaviour: for every int16 input and every struct content (shift
 * is used modulo 16) |d| < 2^32 and |acc| < 2^49, so nothing overflows; the output
 * saturates to int16 when |M (raw - offset)| > 32767. With parameters that passed
 * lc_cal_params_check the result is exact to 0.5 LSB for the stored (quantised) M and
 * offset; against the unquantised calibration add 2^(shift-16) |raw - offset|_1 + 2^-9
 * |M_i|_1 (see manifest.json and docs/calibration.md).
 *
 * Parameters (lc_cal_params_t) can be compiled in or loaded from flash:
 * lc_cal_params_check verifies the version, the CRC-32 (IEEE 802.3, as zlib.crc32) of
 * the fields serialised little-endian in order (version, shift, method, offset[3],
 * matrix[9], reserved: 36 bytes, independent of struct padding) and the ranges (shift
 * <= 15, |offset| <= 2^23, reserved == 0, known method). lc_cal_params_identity gives
 * the thesis's default when never calibrated: zero offset, unit matrix. Method codes: 0
 * identity, 1 min/max, 2 ellipse (on-device or design-time), 3 ellipsoid and 4 sphere
 * (design-time, or on the device: lc_cal3d.h); the same struct holds the accelerometer
 * calibration (5 six-position, 6 tumble) and the mounting alignment (7, a rotation),
 * for which lc_frame_check (lc_frame.h) checks the kind and the limits.
 *
 * On-device calibration, level turn (x = raw[0], y = raw[1]; z gets the geometric-mean
 * gain sqrt(det M_xy) and the offset in the state's z_offset field, 0 unless found:
 * half the sum of the mean z (lc_cal_ellipse_z_mean) of an upright and an upside-down
 * turn, or the middle of the z range of a tumble):
 *
 * - lc_cal_minmax_*: running min/max of each axis; finish gives offset = box centre
 *   (exact) and gains radius / half-range (axes 2: x, y as the thesis; axes 3: x, y,
 *   z).
 * - lc_cal_ellipse_*: sums of x^p y^q (p + q <= 4) of the raw samples in 128-bit
 *   words, the sum of z and the box of x, y, z; add accepts every int16 sample (up to
 *   2^32 - 1 of them: ERR_RANGE beyond), and every sum stays exact. finish solves the
 *   thesis's (5-4) conic x^2 + A xy + B y^2 + C x + D y + E = 0 by least squares
 *   (Cholesky of the equilibrated normal equations in Q30, the moments first re-
 *   centred exactly on the integer box centre) and maps the ellipse onto a circle with
 *   the symmetric M = F sqrtm(Q / k). Supported: axis ratios up to 8:1 (ERR_RANGE
 *   beyond). It agrees with the float64 fit of the same estimator to 1 LSB of every
 *   matrix entry and 1/256 count of the offsets (tested), and refuses (ERR_DEGENERATE)
 *   normal equations whose Cholesky pivots fall below 2^-10 of their scaled diagonal.
 * - Level check (axes 2 and the ellipse): a z range over the turn above the horizontal
 *   radius (in z counts) is ERR_PLANE: the samples do not lie in the sensor's x-y
 *   plane (the turn is not level, or the sensor's z axis is not vertical).
 *
 * radius argument of the finish functions: 1..16384 maps the TOTAL field onto a sphere
 * of that radius in output counts (2-D fits: the horizontal circle gets radius H / F
 * with F^2 = H^2 + V^2, V the turn's z level minus z_offset, so the corrected z cannot
 * saturate at any inclination up to 90 degrees; 8192 is a good choice: a quarter of
 * full scale); 0 keeps the thesis's scale (largest semi-axis / half-range, every gain
 * >= 1). finish writes *params (sealed with its checksum) only when it returns
 * LC_CAL_OK.
 *
 * Cost (Cortex-M3, no FPU): lc_cal_correct 9 MACs into 64 bits (32 x 32 -> 64-bit
 * products when every |offset| <= 2^23, as for any struct that passes
 * lc_cal_params_check; 64-bit products otherwise, same results); lc_cal_ellipse_add 14
 * 128-bit accumulations; lc_cal_ellipse_finish runs once (a few thousand integer
 * operations, no hardware divide needed: a shift-subtract long division; stack in
 * docs/calibration.md). State: lc_cal_minmax_t 20 bytes, lc_cal_ellipse_t 272 bytes.
 */
#ifndef LC_CAL_H
#define LC_CAL_H

#include <stdint.h>

#define LC_CAL_PARAMS_VERSION 1u

/* Status codes (lc_cal_status_t). */
#define LC_CAL_OK 0u
#define LC_CAL_ERR_VERSION 1u        /* params: unknown version */
#define LC_CAL_ERR_CHECKSUM 2u       /* params: checksum mismatch */
#define LC_CAL_ERR_PARAMS 3u         /* params field or argument out of range */
#define LC_CAL_ERR_RANGE 5u          /* sample rejected, or a result out of range */

/* Method codes (informative field of the struct). */
#define LC_CAL_METHOD_IDENTITY 0u
#define LC_CAL_METHOD_MINMAX 1u
#define LC_CAL_METHOD_ELLIPSE 2u
#define LC_CAL_METHOD_ELLIPSOID 3u
#define LC_CAL_METHOD_SPHERE 4u
/* The same struct holds the accelerometer calibration and the mounting alignment
   (lc_frame.h: lc_frame_check tells the kinds apart). */
#define LC_CAL_METHOD_ACCEL_SIX_POSITION 5u
#define LC_CAL_METHOD_ACCEL_TUMBLE 6u
#define LC_CAL_METHOD_ALIGNMENT 7u
#define LC_CAL_METHOD_COUNT 8u

typedef uint8_t lc_cal_status_t;

/* Calibration parameters: corrected = M (raw - offset). 40 bytes, no padding. */
typedef struct {
    uint16_t version;      /* LC_CAL_PARAMS_VERSION */
    uint8_t shift;         /* matrix entries are Q(15 - shift), 0..15 */
    uint8_t method;        /* LC_CAL_METHOD_* (0..7) */
    int32_t offset[3];     /* hard-iron offset, raw counts in Q8, |offset| <= 2^23 */
    int16_t matrix[9];     /* M row-major, Q(15 - shift) */
    uint16_t reserved;     /* 0 */
    uint32_t checksum;     /* CRC-32 of the fields above (see lc_cal_params_checksum) */
} lc_cal_params_t;

/* CRC-32 of the parameter fields (not of the struct's memory). */
uint32_t lc_cal_params_checksum(const lc_cal_params_t *params);

/* Store lc_cal_params_checksum(params) in params->checksum. */
void lc_cal_params_seal(lc_cal_params_t *params);

/* The default when never calibrated: zero offset, unit matrix, sealed. */
void lc_cal_params_identity(lc_cal_params_t *params);

/* LC_CAL_OK, or why the parameters must not be used (version, checksum, ranges). */
lc_cal_status_t lc_cal_params_check(const lc_cal_params_t *params);

/* out = sat16(round(M (raw - offset))); raw and out may be the same array. */
void lc_cal_correct(const lc_cal_params_t *params, const int16_t raw[3], int16_t out[3]);

/* The on-device fits (lc_cal_fit.c, lc_cal3d.c; spec target.on_device_fit): the status
   codes only they return, their limits, states and functions. */
#define LC_CAL_ERR_TOO_FEW 4u        /* fit: too few samples */
#define LC_CAL_ERR_DEGENERATE 6u     /* fit: no spread, or ill-conditioned */
#define LC_CAL_ERR_NOT_ELLIPSE 7u    /* fit: the conic is no real ellipse */
#define LC_CAL_ERR_COVERAGE 8u       /* fit: samples do not go round the ellipse (ellipsoid) */
#define LC_CAL_ERR_PLANE 9u          /* 2-D fit: the samples are not in the sensor's x-y plane */

/* Limits of the on-device fits. */
#define LC_CAL_MAX_RADIUS 16384u
#define LC_CAL_ELLIPSE_MAX_SAMPLES 4294967295u

/* A 128-bit two's-complement sum (lo + 2^64 hi), added modulo 2^128. */
typedef struct {
    uint64_t lo;
    uint64_t hi;
} lc_cal_wide_t;

/* Running min/max of each axis. */
typedef struct {
    int16_t min[3];
    int16_t max[3];
    int32_t z_offset;      /* Q8 counts; axes 2: the z offset to store and to measure the vertical field */
    uint32_t count;
} lc_cal_minmax_t;

/* Moment sums of the incremental ellipse fit, of the raw samples. */
typedef struct {
    lc_cal_wide_t moment[15];  /* sum x^p y^q, order 1, x, y, x^2, xy, y^2, x^3, x^2 y, ... y^4 */
    int64_t sum_z;                /* sum of z (the vertical field of the turn) */
    int32_t z_offset;             /* Q8 counts, 0 unless found (see docs/calibration.md) */
    int16_t min[3];               /* box of x, y, z */
    int16_t max[3];
    uint32_t count;               /* accepted samples */
    uint32_t rejected;            /* samples refused by lc_cal_ellipse_add (saturating) */
} lc_cal_ellipse_t;

/* Min/max calibration: init, add every sample of the turn, finish once. */
void lc_cal_minmax_init(lc_cal_minmax_t *state);
void lc_cal_minmax_add(lc_cal_minmax_t *state, const int16_t raw[3]);
lc_cal_status_t lc_cal_minmax_finish(const lc_cal_minmax_t *state, uint8_t axes, uint16_t radius,
                                     lc_cal_params_t *params);

/* Ellipse calibration (level turn, x and y): init, add every sample, finish once. */
void lc_cal_ellipse_init(lc_cal_ellipse_t *state);
lc_cal_status_t lc_cal_ellipse_add(lc_cal_ellipse_t *state, const int16_t raw[3]);
lc_cal_status_t lc_cal_ellipse_finish(const lc_cal_ellipse_t *state, uint16_t radius, lc_cal_params_t *params);

/* The mean z of the samples added, Q8 counts (0 without samples): half the sum of an
   upright and an upside-down turn's means is the z offset. */
int32_t lc_cal_ellipse_z_mean(const lc_cal_ellipse_t *state);

#endif /* LC_CAL_H */
