/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * ff2200823610ded99f53e4a25f822c5bcd7fd694cb3828e5ffe1435419fe2969). Do not edit:
 * change the spec and regenerate.
 *
 * lc_compass: one step of the compass firmware loop (thesis, "Firmware flow"): per-axis
 * filters, per-sensor calibration, mounting rotation, tilt compensation, heading,
 * declination.
 *
 * Frames (docs/frames.md): sensor axes -> per-sensor calibration -> axis map and
 * mounting rotation -> body frame -> heading. mag[] and accel[] are raw int16 samples
 * in sensor axes, at the scale the filters and calibrations were designed for; the
 * filters and both calibrations work in sensor axes; lc_heading applies the spec's axis
 * maps (sensor axes to body axes, x forward, y right, z down); the mounting rotation R
 * (body = R (axis map) sensor) is applied in each sensor's axes before that, as P^T R
 * P, which is the same.
 *
 * Filter chains (applied to each of the three axes, in order):
 *
 *   mag: median_average
 *   accel: median_average
 *
 * cal: the magnetometer calibration (lc_cal_params_t), e.g. loaded from flash and
 * checked with lc_frame_check(cal, LC_FRAME_MAG) (or lc_cal_params_check), or
 * lc_cal_params_identity() when never calibrated (thesis: defaults when never
 * calibrated). The accelerometer calibration and the mounting alignment are installed
 * once with lc_compass_set_accel_cal and lc_compass_set_alignment (after
 * lc_compass_init, which resets both to the identity): each is checked (lc_frame_check)
 * and copied into the state; a struct that fails the check is refused (its status
 * returned, the installed one kept).
 *
 * Output (lc_compass_output_t): mag_filtered and accel_filtered (sensor axes, after the
 * filters); mag_corrected and accel_corrected (sensor axes, after each sensor's
 * calibration and the mounting rotation: what lc_heading receives); lc_heading_t
 * (magnetic and true heading as binary angles, 65536 = 360 degrees; pitch and roll).
 * Returns the heading status (LC_HEADING_OK when defined).
 *
 * Error: the chain composes kernels whose bounds are stated in their headers and
 * manifest.json (filters in LSB of each axis, each correction 0.5 LSB against its
 * stored parameters, heading in degrees for the vectors it receives). Cost: the
 * accelerometer calibration and the alignment are one lc_cal_correct each per sensor,
 * skipped while they are the identity.
 *
 * State: lc_compass_state_t, one filter state per axis and filter, the installed
 * accelerometer calibration and the alignment in both sensors' axes. Call
 * lc_compass_init() first. Any state content (corrupted RAM) gives defined behaviour.
 */
#ifndef LC_COMPASS_H
#define LC_COMPASS_H

#include <stdint.h>
#include "lc_median_average.h"
#include "lc_cal.h"
#include "lc_frame.h"
#include "lc_heading.h"

typedef struct {
    lc_median_average_state_t mag_median_average[3];
    lc_median_average_state_t accel_median_average[3];
    lc_cal_params_t accel_cal;          /* accelerometer calibration (identity after init) */
    lc_cal_params_t mag_alignment;      /* the mounting rotation in magnetometer axes */
    lc_cal_params_t accel_alignment;    /* ... and in accelerometer axes */
    uint8_t accel_cal_active;           /* 1: accel_cal is not the identity (0: skipped) */
    uint8_t alignment_active;           /* 1: the alignment is not the identity (0: skipped) */
} lc_compass_state_t;

typedef struct {
    int16_t mag_filtered[3];
    int16_t mag_corrected[3];
    int16_t accel_filtered[3];
    int16_t accel_corrected[3];
    lc_heading_t heading;
} lc_compass_output_t;

/* Reset every filter state; accelerometer calibration and alignment become the identity. */
void lc_compass_init(lc_compass_state_t *state);

/* Install the accelerometer calibration (a copy) after lc_frame_check(accel_cal,
   LC_FRAME_ACCEL) passed; otherwise return its status and keep the installed one. */
uint8_t lc_compass_set_accel_cal(lc_compass_state_t *state, const lc_cal_params_t *accel_cal);

/* Install the mounting alignment (body = R (axis map) sensor) after
   lc_frame_check(alignment, LC_FRAME_ALIGNMENT) passed; otherwise return its
   status and keep the installed one. */
uint8_t lc_compass_set_alignment(lc_compass_state_t *state, const lc_cal_params_t *alignment);

/* Run the chain on one sample set; returns out->heading.status. */
uint8_t lc_compass_step(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t mag[3], const int16_t accel[3], lc_compass_output_t *out);

/* count sample sets: mag and accel hold xyz triples, out one result per set. */
void lc_compass_process(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t *mag, const int16_t *accel, lc_compass_output_t *out, uint32_t count);

#endif /* LC_COMPASS_H */
