/* Eva driver for lc_cal (lc_cal.c): every struct content (the header states the
   correction is overflow-free for any content) and every int16 raw triple. */
#include "__fc_builtin.h"
#include "any_params.h"
#include "lc_cal.h"

int main(void)
{
    lc_cal_params_t p;
    lc_cal_params_t id;
    int16_t raw[3];
    uint32_t i;
    volatile uint32_t sink;
    any_params(&p);
    for (i = 0u; i < 3u; i++) {
        raw[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
    sink = lc_cal_params_checksum(&p);
    sink = lc_cal_params_check(&p);
    lc_cal_correct(&p, raw, raw);
    lc_cal_params_seal(&p);
    lc_cal_params_identity(&id);
    lc_cal_correct(&id, raw, raw);
    (void)sink;
    return 0;
}
