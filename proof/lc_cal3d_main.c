/* Eva driver for lc_cal3d (lc_cal3d.c + lc_cal_num.c + lc_cal.c): the incremental 3-D fit
   fed a run of arbitrary int16 samples from init (bounded: RUN samples; unbounded: any
   number), then finish with every model and radius argument on a state whose every field
   holds any value of its type (a corrupted RAM image, and every state a run reaches). */
#include "__fc_builtin.h"
#include "lc_cal3d.h"

#define RUN 8u

static void any_sample(int16_t raw[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        raw[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
}

static void any_sums(lc_cal3d_t *s)
{
    uint32_t i;
    for (i = 0u; i < 35u; i++) {
        s->moment[i].lo = Frama_C_unsigned_long_long_interval(0ULL, 18446744073709551615ULL);
        s->moment[i].hi = Frama_C_unsigned_long_long_interval(0ULL, 18446744073709551615ULL);
    }
    for (i = 0u; i < 13u; i++) {
        s->min[i] = Frama_C_int_interval(-2147483647 - 1, 2147483647);
        s->max[i] = Frama_C_int_interval(-2147483647 - 1, 2147483647);
    }
    s->count = Frama_C_unsigned_int_interval(0u, 4294967295u);
    s->rejected = Frama_C_unsigned_int_interval(0u, 4294967295u);
}

static void finish_any(const lc_cal3d_t *s)
{
    lc_cal_params_t p;
    lc_cal3d_report_t report;
    volatile uint32_t sink;
    sink = lc_cal3d_finish(s, Frama_C_unsigned_char_interval(0u, 255u), Frama_C_unsigned_short_interval(0u, 65535u),
                           &p, &report);
    (void)sink;
}

int main(void)
{
    lc_cal3d_t s;
    int16_t raw[3];
    volatile uint32_t sink;
    lc_cal3d_init(&s);
#if defined(LC_PROOF_UNBOUNDED)
    /* any number of samples: Eva widens the state (loop invariant) */
    while (Frama_C_interval(0, 1) != 0) {
        any_sample(raw);
        sink = lc_cal3d_add(&s, raw);
    }
#else
    {
        uint32_t k;
        for (k = 0u; k < RUN; k++) {
            any_sample(raw);
            sink = lc_cal3d_add(&s, raw);
        }
    }
#endif
    /* finish on a state whose every field holds any value: this contains every state a
       run reaches (the one above included), so one analysis covers both */
    any_sums(&s);
    any_sample(raw);
    sink = lc_cal3d_add(&s, raw);
    finish_any(&s);
    (void)sink;
    return 0;
}
