/* Eva driver for lc_compass: init, the accelerometer calibration and the alignment set
   from arbitrary structs (accepted or refused), a run of steps (bounded: RUN; unbounded:
   any number) with arbitrary int16 sensor triples and arbitrary calibration parameters,
   one lc_compass_process call, then one step from a state whose every byte is arbitrary. */
#include "__fc_builtin.h"
#include "any_params.h"
#include "lc_compass.h"

#define RUN 20u

static void any_samples(int16_t mag[6], int16_t acc[6])
{
    uint32_t i;
    for (i = 0u; i < 6u; i++) {
        mag[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
        acc[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
}

int main(void)
{
    lc_compass_state_t st;
    lc_cal_params_t cal;
    lc_cal_params_t front;
    lc_compass_output_t out[2];
    int16_t mag[6];
    int16_t acc[6];
#if !defined(LC_PROOF_UNBOUNDED)
    uint32_t k;
#endif
    uint32_t n;
    any_params(&cal);
    lc_compass_init(&st);
    any_params(&front);
    (void)lc_compass_set_accel_cal(&st, &front);
    any_params(&front);
    (void)lc_compass_set_alignment(&st, &front);
#if defined(LC_PROOF_UNBOUNDED)
    /* any number of steps: Eva widens the state (loop invariant) */
    while (Frama_C_interval(0, 1) != 0) {
#else
    for (k = 0u; k < RUN; k++) {
#endif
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
