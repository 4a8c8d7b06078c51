/* libcompass example firmware (Cortex-M3, qemu-system-arm -M mps2-an385).
 *
 * 1. Calibration mode: a level turn (log_data.h: turn_*) runs through lc_compass_step
 *    with the identity calibration; every filtered magnetometer sample feeds the
 *    on-device min/max fit (thesis method, used below) and, at a quarter of the gain,
 *    the incremental ellipse fit (printed for the bit-exact check only; its inputs must
 *    stay within +-4095 counts of the first sample).
 * 2. The fitted parameters are checked (lc_cal_params_check); on any error the firmware
 *    falls back to the identity, as after a failed calibration.
 * 3. The recorded log (log_*) runs through the whole chain: filters, calibration
 *    correction, tilt compensation, heading, declination.
 *
 * Every result is printed over semihosting, one line each, integers only:
 *   turn|log <i> <mag_filtered x y z> <mag_corrected x y z> <accel_filtered x y z>
 *            <magnetic> <true_heading> <pitch> <roll> <heading status> <step status word>
 *   cal minmax|ellipse <fit status> <check status> <version> <shift> <method>
 *            <offset x y z> <matrix 0..8> <reserved> <checksum>
 *   end <turn count> <log count>
 * tests/firmware/test_firmware.py compares every line with the host cffi build of the same
 * libcompass/ sources. */
#include <stdint.h>
#include "lc_cal.h"
#include "lc_compass.h"
#include "lineout.h"
#include "log_data.h"

/* All state is static: no heap, no large stack frames. */
static lc_compass_state_t compass;
static lc_compass_output_t out;
static lc_cal_params_t identity;
static lc_cal_params_t cal;            /* in a product: a struct in flash (see docs/firmware.md) */
static lc_cal_params_t ellipse_params;
static lc_cal_minmax_t minmax;
static lc_cal_ellipse_t ellipse;

/* " <value>" */
static void put_u32(uint32_t value)
{
    lo_text(" ");
    lo_uint(value);
}

static void put_i32(int32_t value)
{
    lo_text(" ");
    lo_int(value);
}

/* ---- the printed records ---- */
static void print_output(const char *tag, uint32_t index, const lc_compass_output_t *o)
{
    uint32_t k;
    lo_text(tag);
    put_u32(index);
    for (k = 0u; k < 3u; k++) {
        put_i32(o->mag_filtered[k]);
    }
    for (k = 0u; k < 3u; k++) {
        put_i32(o->mag_corrected[k]);
    }
    for (k = 0u; k < 3u; k++) {
        put_i32(o->accel_filtered[k]);
    }
    put_u32(o->heading.magnetic);
    put_u32(o->heading.true_heading);
    put_i32(o->heading.pitch);
    put_i32(o->heading.roll);
    put_u32(o->heading.status);
    put_u32(o->status);
    lo_end();
}

static void print_params(const char *name, lc_cal_status_t fit, const lc_cal_params_t *p)
{
    uint32_t k;
    lo_text("cal ");
    lo_text(name);
    put_u32(fit);
    put_u32(lc_cal_params_check(p));
    put_u32(p->version);
    put_u32(p->shift);
    put_u32(p->method);
    for (k = 0u; k < 3u; k++) {
        put_i32(p->offset[k]);
    }
    for (k = 0u; k < 9u; k++) {
        put_i32(p->matrix[k]);
    }
    put_u32(p->reserved);
    put_u32(p->checksum);
    lo_end();
}

int main(void)
{
    uint32_t i;
    lc_cal_status_t fit;

    /* 1. calibration turn, identity correction, both on-device fits */
    lc_cal_params_identity(&identity);
    lc_compass_init(&compass);
    lc_cal_minmax_init(&minmax);
    lc_cal_ellipse_init(&ellipse);
    for (i = 0u; i < TURN_COUNT; i++) {
        int16_t quarter[3];
        uint32_t k;
        (void)lc_compass_step(&compass, &identity, turn_mag[i], turn_acc[i], &out);
        lc_cal_minmax_add(&minmax, out.mag_filtered);
        for (k = 0u; k < 3u; k++) {
            quarter[k] = (int16_t)(out.mag_filtered[k] / 4); /* C division: toward zero */
        }
        (void)lc_cal_ellipse_add(&ellipse, quarter);
        print_output("turn", i, &out);
    }

    /* 2. fit, check, fall back to the identity on any error */
    fit = lc_cal_minmax_finish(&minmax, 2u, 0u, &cal);
    if ((fit != LC_CAL_OK) || (lc_cal_params_check(&cal) != LC_CAL_OK)) {
        cal = identity;
    }
    print_params("minmax", fit, &cal);
    fit = lc_cal_ellipse_finish(&ellipse, 0u, &ellipse_params);
    print_params("ellipse", fit, &ellipse_params);

    /* 3. the recorded log through the whole chain with the fitted calibration */
    lc_compass_init(&compass);
    for (i = 0u; i < LOG_COUNT; i++) {
        (void)lc_compass_step(&compass, &cal, log_mag[i], log_acc[i], &out);
        print_output("log", i, &out);
    }

    lo_text("end");
    put_u32(TURN_COUNT);
    put_u32(LOG_COUNT);
    lo_end();
    return 0;
}
