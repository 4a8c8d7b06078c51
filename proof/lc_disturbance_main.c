/* Eva driver for lc_disturbance: init, a learning of any length, a run of updates
   (bounded: RUN; unbounded: any number) with arbitrary int16 triples and, at any step,
   an arbitrary new reference or learning request; one lc_disturbance_process call; then
   one update from a state whose every byte is arbitrary (corrupted RAM). */
#include "__fc_builtin.h"
#include "any_samples.h"
#include "lc_disturbance.h"

#define RUN 20u

static void any_request(lc_disturbance_state_t *st)
{
    if (Frama_C_interval(0, 1) != 0) {
        lc_disturbance_set_reference(st, (uint16_t)Frama_C_unsigned_int_interval(0u, 65535u),
                                     (uint16_t)Frama_C_unsigned_int_interval(0u, 65535u),
                                     (int16_t)Frama_C_short_interval(-32768, 32767));
    }
    if (Frama_C_interval(0, 1) != 0) {
        lc_disturbance_learn(st, (uint16_t)Frama_C_unsigned_int_interval(0u, 65535u));
    }
}

int main(void)
{
    lc_disturbance_state_t st;
    lc_disturbance_t out[2];
    int16_t mag[6];
    int16_t acc[6];
    uint32_t k = 0u;
    uint32_t n;
    lc_disturbance_init(&st);
    while (PROOF_MORE_STEPS(k)) {
        any_request(&st);
        any_samples(mag, acc);
        (void)lc_disturbance_update(&st, mag, acc, &out[0]);
    }
    any_samples(mag, acc);
    n = Frama_C_unsigned_int_interval(0u, 2u);
    lc_disturbance_process(&st, mag, acc, out, n);
    /* a state no run from init reaches (every byte arbitrary: corrupted RAM) */
    Frama_C_make_unknown((char *)&st, sizeof st);
    any_samples(mag, acc);
    (void)lc_disturbance_update(&st, mag, acc, &out[0]);
    return 0;
}
