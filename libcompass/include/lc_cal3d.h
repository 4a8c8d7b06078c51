/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_cal3d: on-device 3-D magnetometer calibration, the integer counterpart of NXP's
 * 4-, 7- and 10-element solvers: sum every sample (lc_cal3d_add, any int16 values,
 * constant memory), then fit (lc_cal3d_finish) a hard-iron sphere (4 parameters: offset
 * and field strength), a hard-iron + axis-gain ellipsoid (7) or a hard- + soft-iron
 * ellipsoid (10). The result is the same checksummed lc_cal_params_t that
 * lc_cal_correct applies, method SPHERE or ELLIPSOID. Integer arithmetic only; every
 * intermediate range is proven or checked (manifest.json,
 * kernels.calibration3d.proofs).
 *
 * Estimator: algebraic least squares of the quadric (p - c)' Q (p - c) = k with trace Q
 * = 3 (Euclidean-invariant), on the moment sums x^p y^q z^r (p + q + r <= 4) held
 * exactly in 128-bit words and re-centred on the integer box centre; Cholesky of the
 * equilibrated normal equations in Q30 (lc_cal_num.c). Then the centre c and k,
 * sqrtm(Q) by a coupled Newton-Schulz iteration in Q30, and M = radius sqrtm(Q / k):
 * symmetric, so no rotation is added. It agrees with the float64 fit of the same
 * estimator to 1 LSB of every matrix entry and 1/256 count of the offsets (tested).
 *
 * Scale: radius (1..16384) is the corrected TOTAL field in output counts, so no axis
 * saturates at any orientation (8192: a quarter of full scale).
 *
 * Report (lc_cal3d_report_t, always written): coverage as 26 direction bins (the faces,
 * edges and corners of a cube; a bin is reached when a sample gets to 0.8 of the fitted
 * extent in that direction: for a sphere, within 36.9 degrees of it), the fit error
 * sqrt(SSR / N) / (2 k) (NXP's relative rms radial error, Q16) and the field strength
 * sqrt(k) in raw counts. A fit needs 20 (sphere), 24 (7) or all 26 (10) bins; an
 * ellipsoid refused for its shape while the samples are near a sphere with too few bins
 * is refused as ERR_COVERAGE, the cause.
 */
#ifndef LC_CAL3D_H
#define LC_CAL3D_H

#include <stdint.h>

#include "lc_cal.h"

/* Models of lc_cal3d_finish, named by their parameter count (NXP's convention). */
#define LC_CAL3D_SPHERE 4u          /* hard iron + field strength */
#define LC_CAL3D_ELLIPSOID7 7u      /* hard iron + axis gains (diagonal soft iron) */
#define LC_CAL3D_ELLIPSOID10 10u    /* hard iron + symmetric soft iron */

#define LC_CAL3D_DIRECTIONS 26u    /* coverage bins: 13 axes x 2 signs */
#define LC_CAL3D_BINS 96u          /* online buffer: a cube map of 6 x 4 x 4 direction bins */

/* Moment sums of the 3-D fits, of the raw samples. */
typedef struct {
    lc_cal_wide_t moment[35];  /* sum x^p y^q z^r (p + q + r <= 4): by degree, then p, q descending */
    int32_t min[13];              /* min and max of d.p for the 13 coverage axes d (x, y, z first) */
    int32_t max[13];
    uint32_t count;               /* samples summed */
    uint32_t rejected;            /* samples refused by lc_cal3d_add (saturating) */
} lc_cal3d_t;

/* What lc_cal3d_finish found (written also when it refuses the fit). */
typedef struct {
    uint32_t samples;      /* samples in the fit */
    uint32_t covered;      /* bit 2k: bin +axis k reached, bit 2k + 1: bin -axis k */
    uint16_t fit_error;    /* rms radial error of the fit, relative, Q16 (65535: 100 % or unknown) */
    uint16_t field;        /* field strength sqrt(k), raw counts (0: unknown) */
    uint8_t model;         /* LC_CAL3D_* */
    uint8_t directions;    /* bins reached, 0..26 */
} lc_cal3d_report_t;

void lc_cal3d_init(lc_cal3d_t *state);

/* The number of bits set in v (the coverage bins of a report). */
uint32_t lc_cal3d_popcount(uint32_t v);

/* Sum one sample (any int16 values). ERR_RANGE only when 2^32 - 1 samples are summed. */
lc_cal_status_t lc_cal3d_add(lc_cal3d_t *state, const int16_t raw[3]);

/* Fit model (LC_CAL3D_*) to the sums; on LC_CAL_OK *params holds the correction that maps
   the field onto a sphere of radius (1..16384) output counts, sealed. Refusals:
   ERR_PARAMS (model, radius), ERR_TOO_FEW, ERR_DEGENERATE (ill-conditioned), ERR_NOT_ELLIPSE
   (the quadric is no ellipsoid), ERR_RANGE (out of range, e.g. axis ratio beyond 10:1),
   ERR_COVERAGE (too few direction bins reached). *report is always written. */
lc_cal_status_t lc_cal3d_finish(const lc_cal3d_t *state, uint8_t model, uint16_t radius,
                                 lc_cal_params_t *params, lc_cal3d_report_t *report);

/* Online mode: a buffer of one sample per direction bin, refitted as the device turns. */
typedef struct {
    lc_cal_params_t params;     /* the adopted calibration (identity until the first fit) */
    int16_t sample[96][3];      /* the newest sample of each bin */
    uint32_t filled[3];           /* bit b: bin b holds a sample */
    uint32_t fresh[3];            /* bins written since the last refit */
    int16_t box_min[3];           /* running box of every sample (bins before the first fit) */
    int16_t box_max[3];
    uint32_t seen;                /* samples added (saturating) */
    uint16_t radius;              /* output radius of the fits */
    uint16_t max_step;            /* largest change of a corrected buffered sample per adoption (0: none) */
    uint16_t error;               /* the adopted calibration's buffer error when adopted, Q16 */
    uint8_t max_model;            /* the largest LC_CAL3D_* model tried */
    uint8_t calibrated;           /* 0 until a fit was adopted */
} lc_cal3d_online_t;

/* What lc_cal3d_online_refit did. */
typedef struct {
    lc_cal3d_report_t fit;      /* of the last model tried */
    uint32_t change;              /* largest change of a corrected buffered sample, counts */
    uint16_t error_before;        /* the adopted calibration's error on the buffer, Q16 (65535: none) */
    uint16_t error_after;         /* the candidate's error on the buffer, Q16 */
    uint8_t status;               /* of the last fit tried (ERR_TOO_FEW: too few bins for any) */
    uint8_t bins;                 /* filled bins */
    uint8_t adopted;              /* 0 kept the old calibration, 1 adopted the fit, 2 a step towards it */
    uint8_t step;                 /* j of the step 2^-j (0: the whole way) */
} lc_cal3d_online_report_t;

/* radius 1..16384, max_step in output counts (0: no limit), max_model LC_CAL3D_*;
   ERR_PARAMS (state untouched) otherwise. */
lc_cal_status_t lc_cal3d_online_init(lc_cal3d_online_t *state, uint16_t radius, uint16_t max_step,
                                       uint8_t max_model);

/* Store a sample in its direction bin; returns 1 when a refit is due (16 new bins). */
uint8_t lc_cal3d_online_add(lc_cal3d_online_t *state, const int16_t raw[3]);

/* 1 when a refit is due. */
uint8_t lc_cal3d_online_due(const lc_cal3d_online_t *state);

/* Fit the buffer (the largest model the filled bins allow, smaller ones when refused) and
   adopt the result into state->params only when its error on the buffer is lower than the
   adopted one's, moving at most max_step per adoption. Returns the status of the last fit
   tried; *report says what was adopted. Heavy: call it outside the sensor loop. */
lc_cal_status_t lc_cal3d_online_refit(lc_cal3d_online_t *state, lc_cal3d_online_report_t *report);

#endif /* LC_CAL3D_H */
