#include "sim_sensor.h"
#include "sim_data.h"

static const int16_t (*sim_mag)[3];
static const int16_t (*sim_acc)[3];
static uint32_t sim_count;
static uint32_t sim_next;

uint32_t sim_sensor_start(uint32_t which)
{
    if (which == SIM_TUMBLE) {
        sim_mag = sim_tumble_mag;
        sim_acc = sim_tumble_acc;
        sim_count = SIM_TUMBLE_COUNT;
    } else {
        sim_mag = sim_use_mag;
        sim_acc = sim_use_acc;
        sim_count = SIM_USE_COUNT;
    }
    sim_next = 0u;
    return sim_count;
}

void sensor_read(int16_t mag[3], int16_t accel[3])
{
    uint32_t k;
    const uint32_t i = (sim_next < sim_count) ? sim_next : (sim_count - 1u);
    for (k = 0u; k < 3u; k++) {
        mag[k] = sim_mag[i][k];
        accel[k] = sim_acc[i][k];
    }
    if (sim_next < sim_count) {
        sim_next++;
    }
}
