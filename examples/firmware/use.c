/* libcompass example, step 3 of the calibration sequence: the firmware using the
 * calibration `compassgen calibrate` fitted to the collected log (collect.c).
 *
 * The parameters are compiled in from the generated header (lc_cal_device_params.h, on the
 * include path: make use CAL_DIR=<where calibrate wrote it>). In a product they would sit
 * in a flash page instead; either way the step checks the struct on its first use and
 * refuses one that fails (status word bit LC_COMPASS_CAL_INVALID).
 *
 * After init the disturbance check learns its reference (|B|, |a|, inclination) over the
 * first SIM_LEARN_SAMPLES samples: lc_compass_learn_reference counts evaluations (every
 * step of the first block, then one every LC_COMPASS_PERIOD steps), LEARN_EVALUATIONS of
 * them in those samples. Then every sample is printed:
 *   cal <check status> <method>
 *   use <i> <magnetic> <true_heading> <pitch> <roll> <heading status> <step status word>
 *   end <count> */
#include <stdint.h>
#include "lc_cal.h"
#include "lc_cal_device_params.h"
#include "lc_compass.h"
#include "lineout.h"
#include "sim_data.h"
#include "sim_sensor.h"

/* Evaluations among the first SIM_LEARN_SAMPLES steps (at least one block of them). */
#define LEARN_EVALUATIONS (LC_COMPASS_PERIOD - 1u + SIM_LEARN_SAMPLES / LC_COMPASS_PERIOD)

static const lc_cal_params_t cal = LC_CAL_DEVICE_PARAMS;
static lc_compass_state_t compass;
static lc_compass_output_t out;

static void put(uint32_t value)
{
    lo_text(" ");
    lo_uint(value);
}

static void put_signed(int32_t value)
{
    lo_text(" ");
    lo_int(value);
}

int main(void)
{
    uint32_t i;
    const uint32_t count = sim_sensor_start(SIM_USE);
    lo_text("cal");
    put(lc_cal_params_check(&cal));
    put(cal.method);
    lo_end();
    lc_compass_init(&compass);
    lc_compass_learn_reference(&compass, (uint16_t)LEARN_EVALUATIONS);
    for (i = 0u; i < count; i++) {
        int16_t mag[3];
        int16_t accel[3];
        uint16_t status;
        sensor_read(mag, accel);
        status = lc_compass_step(&compass, &cal, mag, accel, &out);
        lo_text("use");
        put(i);
        put(out.heading.magnetic);
        put(out.heading.true_heading);
        put_signed(out.heading.pitch);
        put_signed(out.heading.roll);
        put(out.heading.status);
        put(status);
        lo_end();
    }
    lo_text("end");
    put(count);
    lo_end();
    return 0;
}
