/* A simulated sensor driver: plays back make_sim.py's samples through the call a real
 * driver implements (read both sensors, int16 body-frame counts). */
#ifndef SIM_SENSOR_H
#define SIM_SENSOR_H

#include <stdint.h>

#define SIM_TUMBLE 0u   /* the calibration tumble */
#define SIM_USE 1u      /* the use run */

/* Start playing recording SIM_TUMBLE or SIM_USE; returns its number of samples. */
uint32_t sim_sensor_start(uint32_t which);

/* The next sample (the last one again after the end). */
void sensor_read(int16_t mag[3], int16_t accel[3]);

#endif /* SIM_SENSOR_H */
