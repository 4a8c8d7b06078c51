/* Shared by the Eva drivers: every field of lc_cal_params_t any value of its type
   (sealed or not, any version, method, shift), and every int16 sensor triple. */
#ifndef LC_PROOF_ANY_PARAMS_H
#define LC_PROOF_ANY_PARAMS_H

#include "__fc_builtin.h"
#include "lc_cal.h"

static inline void any_params(lc_cal_params_t *p)
{
    uint32_t i;
    p->version = Frama_C_unsigned_short_interval(0u, 65535u);
    p->shift = Frama_C_unsigned_char_interval(0u, 255u);
    p->method = Frama_C_unsigned_char_interval(0u, 255u);
    for (i = 0u; i < 3u; i++) {
        p->offset[i] = Frama_C_int_interval(-2147483647 - 1, 2147483647);
    }
    for (i = 0u; i < 9u; i++) {
        p->matrix[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
    p->reserved = Frama_C_unsigned_short_interval(0u, 65535u);
    p->checksum = Frama_C_unsigned_int_interval(0u, 4294967295u);
}

/* Every int16 value on each axis of a sensor triple. */
static inline void any_triple(int16_t v[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        v[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
}

#endif
