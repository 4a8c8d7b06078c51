/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * ac481e03394677fecac3bf81c116e8a6ee2e146f3f67a81d450dc941e0802a25). Do not edit:
 * change the spec and regenerate.
 *
 * lc_compass: one step of the compass firmware loop (thesis, "Firmware flow"): per-axis
 * filters, magnetometer calibration correction, tilt compensation, heading,
 * declination.
 *
 * Filter chains (applied to each of the three axes, in order):
 *
 *   mag: median_average
 *   accel: median_average
 *
 * Inputs: raw int16 sensor samples in sensor axes (x, y, z), the scale the filters and
 * calibration were designed for. cal: calibration parameters (lc_cal_params_t), e.g.
 * loaded from flash and checked with lc_cal_params_check(), or lc_cal_params_identity()
 * when never calibrated (thesis: defaults when never calibrated).
 *
 * Output: the filtered and corrected vectors and lc_heading_t (magnetic and true
 * heading as binary angles, 65536 = 360 degrees; pitch and roll). Returns the heading
 * status (LC_HEADING_OK when defined).
 *
 * Error: the chain composes kernels whose bounds are stated in their headers and
 * manifest.json (filters in LSB of each axis, calibration in LSB, heading in degrees
 * for the vectors it receives).
 *
 * State: lc_compass_state_t, one filter state per axis and filter. Call
 * lc_compass_init() first.
 */
#ifndef LC_COMPASS_H
#define LC_COMPASS_H

#include <stdint.h>
#include "lc_median_average.h"
#include "lc_cal.h"
#include "lc_heading.h"

typedef struct {
    lc_median_average_state_t mag_median_average[3];
    lc_median_average_state_t accel_median_average[3];
} lc_compass_state_t;

typedef struct {
    int16_t mag_filtered[3];
    int16_t mag_corrected[3];
    int16_t accel_filtered[3];
    lc_heading_t heading;
} lc_compass_output_t;

/* Reset every filter state. */
void lc_compass_init(lc_compass_state_t *state);

/* Run the chain on one sample set; returns out->heading.status. */
uint8_t lc_compass_step(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t mag[3], const int16_t accel[3], lc_compass_output_t *out);

/* count sample sets: mag and accel hold xyz triples, out one result per set. */
void lc_compass_process(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t *mag, const int16_t *accel, lc_compass_output_t *out, uint32_t count);

#endif /* LC_COMPASS_H */
