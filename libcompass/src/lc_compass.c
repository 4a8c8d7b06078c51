/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * ff2200823610ded99f53e4a25f822c5bcd7fd694cb3828e5ffe1435419fe2969). Do not edit:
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
    lc_cal_params_identity(&state->accel_cal);
    lc_cal_params_identity(&state->mag_alignment);
    lc_cal_params_identity(&state->accel_alignment);
    state->accel_cal_active = 0u;
    state->alignment_active = 0u;
}

uint8_t lc_compass_set_accel_cal(lc_compass_state_t *state, const lc_cal_params_t *accel_cal)
{
    const lc_cal_status_t status = lc_frame_check(accel_cal, LC_FRAME_ACCEL);
    if (status == LC_CAL_OK) {
        state->accel_cal = *accel_cal;
        if (lc_frame_is_identity(accel_cal) != 0u) {
            state->accel_cal_active = 0u;
        } else {
            state->accel_cal_active = 1u;
        }
    }
    return status;
}

uint8_t lc_compass_set_alignment(lc_compass_state_t *state, const lc_cal_params_t *alignment)
{
    const lc_cal_status_t status = lc_frame_check(alignment, LC_FRAME_ALIGNMENT);
    if (status == LC_CAL_OK) {
        lc_frame_alignment_sensor(alignment, LC_FRAME_MAG, &state->mag_alignment);
        lc_frame_alignment_sensor(alignment, LC_FRAME_ACCEL, &state->accel_alignment);
        if (lc_frame_is_identity(alignment) != 0u) {
            state->alignment_active = 0u;
        } else {
            state->alignment_active = 1u;
        }
    }
    return status;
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
        out->accel_corrected[axis] = v;
    }
    /* per-sensor calibration (sensor axes), then the mounting rotation in each sensor's
       axes; the heading applies the axis maps. Identity stages are skipped: the
       correction would return its input unchanged. */
    lc_cal_correct(cal, out->mag_filtered, out->mag_corrected);
    if (state->accel_cal_active != 0u) {
        lc_cal_correct(&state->accel_cal, out->accel_filtered, out->accel_corrected);
    }
    if (state->alignment_active != 0u) {
        lc_cal_correct(&state->mag_alignment, out->mag_corrected, out->mag_corrected);
        lc_cal_correct(&state->accel_alignment, out->accel_corrected, out->accel_corrected);
    }
    return lc_heading(out->mag_corrected, out->accel_corrected, &out->heading);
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
