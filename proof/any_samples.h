/* Shared by the Eva drivers that step on sensor triples: two magnetometer and two
   accelerometer triples, every component any int16 value. */
#ifndef LC_PROOF_ANY_SAMPLES_H
#define LC_PROOF_ANY_SAMPLES_H

#include <stdint.h>
#include "__fc_builtin.h"

static inline void any_samples(int16_t mag[6], int16_t acc[6])
{
    uint32_t i;
    for (i = 0u; i < 6u; i++) {
        mag[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
        acc[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
}

/* The loop of a run from init: RUN steps (bounded), or any number (-DLC_PROOF_UNBOUNDED:
   Eva closes the loop by widening, the statement for a device that runs for years). */
#if defined(LC_PROOF_UNBOUNDED)
#define PROOF_MORE_STEPS(k) (((void)(k), Frama_C_interval(0, 1)) != 0)
#else
#define PROOF_MORE_STEPS(k) ((k)++ < RUN)
#endif

#endif
