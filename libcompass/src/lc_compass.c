/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * ac481e03394677fecac3bf81c116e8a6ee2e146f3f67a81d450dc941e0802a25). Do not edit:
 * change the spec and regenerate.
 *
 * lc_compass: see lc_compass.h.
 */

#include "lc_compass.h"

void lc_compass_init(lc_compass_state_t *state)
{
    uint32_t axis;
    for (axis = 0u; axis < 3u; axis++) {
        lc_median_average_init(&state->mag_median_average[axis]);
        lc_median_average_init(&state->accel_median_average[axis]);
    }
}

static uint8_t compass_sample(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t mag[3], const int16_t accel[3], lc_compass_output_t *out)
{
    uint32_t axis;
    for (axis = 0u; axis < 3u; axis++) {
        int16_t v = mag[axis];
        v = lc_median_average_step(&state->mag_median_average[axis], v);
        out->mag_filtered[axis] = v;
    }
    for (axis = 0u; axis < 3u; axis++) {
        int16_t v = accel[axis];
        v = lc_median_average_step(&state->accel_median_average[axis], v);
        out->accel_filtered[axis] = v;
    }
    lc_cal_correct(cal, out->mag_filtered, out->mag_corrected);
    return lc_heading(out->mag_corrected, out->accel_filtered, &out->heading);
}

uint8_t lc_compass_step(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t mag[3], const int16_t accel[3], lc_compass_output_t *out)
{
    return compass_sample(state, cal, mag, accel, out);
}

void lc_compass_process(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t *mag, const int16_t *accel, lc_compass_output_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        (void)compass_sample(state, cal, &mag[3u * i], &accel[3u * i], &out[i]);
    }
}
