/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_compass: see lc_compass.h.
 */

#include "lc_compass.h"
#include "lc_fixed.h"

void lc_compass_init(lc_compass_state_t *state)
{
    static const lc_compass_output_t zero_output = {0};
    uint32_t axis;
    for (axis = 0u; axis < 3u; axis++) {
        lc_median_average_block_init(&state->mag_median_average_block[axis]);
        lc_median_average_block_init(&state->accel_median_average_block[axis]);
    }
    state->samples = 0u;
    state->cal_checksum = 0u;
    state->cal_checked = 0u;
    state->last = zero_output;
    lc_disturbance_init(&state->disturbance);
    state->hold_count = 0u;
    state->held_magnetic = 0u;
    state->held_valid = 0u;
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

/* Tilt beyond 30 deg: cos(tilt) = d_z / |d| (d = down, body axes) below
   cos(30 deg), compared squared: d_z^2 2^16 against 49152 |d|^2
   (49152 = round(cos^2 2^16)), both < 2^48 in uint64_t. No gravity counts as tilted. */
static uint8_t compass_tilted(const int16_t accel[3])
{
    const int32_t dz = -(int32_t)accel[2];
    const uint32_t ax = lc_magnitude32((int32_t)accel[0]);
    const uint32_t ay = lc_magnitude32((int32_t)accel[1]);
    const uint32_t az = lc_magnitude32((int32_t)accel[2]);
    const uint32_t d2 = ((ax * ax) + (ay * ay)) + (az * az);
    const uint32_t mz = lc_magnitude32(dz);
    const uint64_t lhs = ((uint64_t)mz * (uint64_t)mz) * 65536u;
    const uint64_t rhs = (uint64_t)49152u * (uint64_t)d2;
    uint8_t tilted;
    if (d2 == 0u) {
        tilted = 1u;
    } else {
        tilted = ((dz < 0) || (lhs < rhs)) ? 1u : 0u;
    }
    return tilted;
}

/* The stages after the filters, on out's filtered samples: calibrations, alignment,
   heading, tilt and disturbance checks; status so far in, the step's status out. */
static uint16_t compass_stages(lc_compass_state_t *state, const lc_cal_params_t *cal, lc_compass_output_t *out, uint16_t status_in)
{
    uint32_t axis;
    uint16_t status = status_in;
    for (axis = 0u; axis < 3u; axis++) {
        out->accel_corrected[axis] = out->accel_filtered[axis];
    }
    /* the magnetometer calibration struct: checked once, and again when its checksum
       field changes */
    if ((state->cal_checked == 0u) || (state->cal_checksum != cal->checksum)) {
        state->cal_checksum = cal->checksum;
        state->cal_checked = (lc_cal_params_check(cal) == LC_CAL_OK) ? 1u : 2u;
    }
    if (state->cal_checked == 1u) {
        lc_cal_correct(cal, out->mag_filtered, out->mag_corrected);
    } else {
        for (axis = 0u; axis < 3u; axis++) {
            out->mag_corrected[axis] = out->mag_filtered[axis];   /* refused: not applied */
        }
        status |= LC_COMPASS_CAL_INVALID;
    }
    /* the accelerometer calibration (sensor axes), then the mounting rotation in each
       sensor's axes; the heading applies the axis maps. Identity stages are skipped: the
       correction would return its input unchanged. */
    if (state->accel_cal_active != 0u) {
        lc_cal_correct(&state->accel_cal, out->accel_filtered, out->accel_corrected);
    }
    if (state->alignment_active != 0u) {
        lc_cal_correct(&state->mag_alignment, out->mag_corrected, out->mag_corrected);
        lc_cal_correct(&state->accel_alignment, out->accel_corrected, out->accel_corrected);
    }
    if (lc_heading(out->mag_corrected, out->accel_corrected, &out->heading) != LC_HEADING_OK) {
        status |= LC_COMPASS_NO_HEADING;
    }
    if (compass_tilted(out->accel_corrected) != 0u) {
        status |= LC_COMPASS_TILT;
    }
    {
        const uint8_t flags = lc_disturbance_update(&state->disturbance, out->mag_corrected, out->accel_corrected,
                                                      &out->disturbance);
        if ((flags & LC_DISTURBANCE_DISTURBED) != 0u) {
            status |= LC_COMPASS_DISTURBED;
            if ((state->held_valid != 0u) && (state->hold_count < LC_DISTURBANCE_HOLD_SAMPLES)) {
                /* the last trusted magnetic heading, with the declination now in use */
                const int32_t offset = (int32_t)lc_heading_declination() + 65536;   /* > 0 */
                const uint32_t declination = (uint32_t)offset & 0xFFFFu;
                state->hold_count = state->hold_count + 1u;
                out->heading.magnetic = state->held_magnetic;
                out->heading.true_heading = (uint16_t)(((uint32_t)state->held_magnetic + declination) & 0xFFFFu);
                status |= LC_COMPASS_HELD;
            }
        } else {
            state->hold_count = 0u;
            /* trusted: nothing flagged, and neither deviation beyond its tolerance (no pending disturbance) */
            if ((status == LC_COMPASS_OK) && ((flags & (LC_DISTURBANCE_FIELD | LC_DISTURBANCE_INCLINATION)) == 0u)) {
                state->held_magnetic = out->heading.magnetic;
                state->held_valid = 1u;
            }
        }
    }
    out->status = status;
    return status;
}

static uint16_t compass_sample(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t mag[3], const int16_t accel[3], lc_compass_output_t *out)
{
    uint32_t axis;
    uint16_t status = LC_COMPASS_OK;
    uint8_t fresh = 0u;   /* any chain's output new this step */
    for (axis = 0u; axis < 3u; axis++) {
        int16_t v = mag[axis];
        v = lc_median_average_block_step(&state->mag_median_average_block[axis], v);
        fresh |= lc_median_average_block_fresh(&state->mag_median_average_block[axis]);
        out->mag_filtered[axis] = v;
    }
    for (axis = 0u; axis < 3u; axis++) {
        int16_t v = accel[axis];
        v = lc_median_average_block_step(&state->accel_median_average_block[axis], v);
        fresh |= lc_median_average_block_fresh(&state->accel_median_average_block[axis]);
        out->accel_filtered[axis] = v;
    }
    if (state->samples < LC_COMPASS_SETTLE_SAMPLES) {
        state->samples = state->samples + 1u;
        status |= LC_COMPASS_NOT_SETTLED;
    }
    if (fresh != 0u) {
        status = compass_stages(state, cal, out, status);
        state->last = *out;
    } else {
        /* between block outputs: the filters' outputs are the last evaluated step's, and so
           is every later stage's output (the same inputs): repeat it */
        *out = state->last;
        status = out->status;
    }
    return status;
}

uint16_t lc_compass_step(lc_compass_state_t *state, const lc_cal_params_t *cal, const int16_t mag[3], const int16_t accel[3], lc_compass_output_t *out)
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

void lc_compass_set_reference(lc_compass_state_t *state, uint16_t field, uint16_t gravity, int16_t inclination)
{
    lc_disturbance_set_reference(&state->disturbance, field, gravity, inclination);
}

void lc_compass_learn_reference(lc_compass_state_t *state, uint16_t samples)
{
    lc_disturbance_learn(&state->disturbance, samples);
}
