/* libcompass example, step 1 of the calibration sequence: log collection.
 *
 * Streams the raw sensor triples as CSV over semihosting (on a board: the same lines over
 * a UART), one line per sample, while the user tumbles the device through every
 * orientation:
 *
 *   mx,my,mz,ax,ay,az
 *   <mag x>,<mag y>,<mag z>,<accel x>,<accel y>,<accel z>
 *
 * The host keeps the lines as a file and fits the calibration:
 *   compassgen calibrate log.csv --method ellipsoid --name device --library libcompass
 * which writes lc_cal_device_params.h, compiled into the firmware by use.c (step 3).
 * The sensor is simulated (sim_sensor.c); a real driver implements the same sensor_read. */
#include <stdint.h>
#include "lineout.h"
#include "sim_sensor.h"

int main(void)
{
    uint32_t i;
    uint32_t k;
    const uint32_t count = sim_sensor_start(SIM_TUMBLE);
    lo_text("mx,my,mz,ax,ay,az");
    lo_end();
    for (i = 0u; i < count; i++) {
        int16_t mag[3];
        int16_t accel[3];
        sensor_read(mag, accel);
        for (k = 0u; k < 3u; k++) {
            lo_int(mag[k]);
            lo_text(",");
        }
        for (k = 0u; k < 3u; k++) {
            lo_int(accel[k]);
            lo_text((k < 2u) ? "," : "");
        }
        lo_end();
    }
    return 0;
}
