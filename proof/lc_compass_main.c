/* Eva driver for lc_compass: init, the accelerometer calibration and the alignment set
   from arbitrary structs (accepted or refused), a run of steps (bounded: RUN; unbounded:
   any number) with arbitrary int16 sensor triples and arbitrary calibration parameters
   (replaced at any step), any declination and disturbance reference or learning request
   at any step,
   one lc_compass_process call, then one step from a state whose every byte is arbitrary. */
#include "__fc_builtin.h"
#include "any_params.h"
#include "any_samples.h"
#include "lc_compass.h"

#define RUN 20u

int main(void)
{
    lc_compass_state_t st;
    lc_cal_params_t cal;
    lc_cal_params_t front;
    lc_compass_output_t out[2];
    int16_t mag[6];
    int16_t acc[6];
    uint32_t k = 0u;
    uint32_t n;
    any_params(&cal);
    lc_compass_init(&st);
    any_params(&front);
    (void)lc_compass_set_accel_cal(&st, &front);
    any_params(&front);
    (void)lc_compass_set_alignment(&st, &front);
    while (PROOF_MORE_STEPS(k)) {
        if (Frama_C_interval(0, 1) != 0) {
            lc_heading_set_declination((int16_t)Frama_C_short_interval(-32768, 32767));
        }
        if (Frama_C_interval(0, 1) != 0) {
            lc_compass_set_reference(&st, (uint16_t)Frama_C_unsigned_int_interval(0u, 65535u),
                                     (uint16_t)Frama_C_unsigned_int_interval(0u, 65535u),
                                     (int16_t)Frama_C_short_interval(-32768, 32767));
        }
        if (Frama_C_interval(0, 1) != 0) {
            lc_compass_learn_reference(&st, (uint16_t)Frama_C_unsigned_int_interval(0u, 65535u));
        }
        if (Frama_C_interval(0, 1) != 0) {
            any_params(&cal);      /* the calibration may change (and fail its check) at any step */
        }
        any_samples(mag, acc);
        (void)lc_compass_step(&st, &cal, mag, acc, &out[0]);
    }
    any_samples(mag, acc);
    n = Frama_C_unsigned_int_interval(0u, 2u);
    lc_compass_process(&st, &cal, mag, acc, out, n);
    /* a state no run from init reaches (every byte arbitrary: corrupted RAM) */
    Frama_C_make_unknown((char *)&st, sizeof st);
    any_samples(mag, acc);
    (void)lc_compass_step(&st, &cal, mag, acc, &out[0]);
    return 0;
}
