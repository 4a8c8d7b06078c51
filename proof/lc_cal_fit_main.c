/* Eva driver for lc_cal_fit (lc_cal_fit.c + lc_cal.c): the min/max and ellipse fits fed
   a run of arbitrary int16 samples from init (bounded: RUN samples; unbounded: any number),
   then both finish functions with every axes/radius argument, once on the states of the
   run and once on states whose every field holds any value of its type (a corrupted
   RAM image: finish must stay defined for it too). */
#include "__fc_builtin.h"
#include "any_params.h"
#include "lc_cal.h"

#define RUN 8u

static void any_minmax(lc_cal_minmax_t *mm)
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        mm->min[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
        mm->max[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
    mm->count = Frama_C_unsigned_int_interval(0u, 4294967295u);
}

static void any_ellipse(lc_cal_ellipse_t *el)
{
    uint32_t i;
    for (i = 0u; i < 15u; i++) {
        el->moment[i] = Frama_C_long_long_interval(-9223372036854775807LL - 1LL, 9223372036854775807LL);
    }
    for (i = 0u; i < 2u; i++) {
        el->reference[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
        el->min[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
        el->max[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
    el->count = Frama_C_unsigned_short_interval(0u, 65535u);
    el->rejected = Frama_C_unsigned_int_interval(0u, 4294967295u);
}

static void finish_both(const lc_cal_minmax_t *mm, const lc_cal_ellipse_t *el)
{
    lc_cal_params_t p;
    volatile uint32_t sink;
    sink = lc_cal_minmax_finish(mm, Frama_C_unsigned_char_interval(0u, 255u),
                                Frama_C_unsigned_short_interval(0u, 65535u), &p);
    sink = lc_cal_ellipse_finish(el, Frama_C_unsigned_short_interval(0u, 65535u), &p);
    (void)sink;
}

int main(void)
{
    lc_cal_minmax_t mm;
    lc_cal_ellipse_t el;
    int16_t raw[3];
    volatile uint32_t sink;
    lc_cal_minmax_init(&mm);
    lc_cal_ellipse_init(&el);
#if defined(LC_PROOF_UNBOUNDED)
    /* any number of samples: Eva widens the states (loop invariant) */
    while (Frama_C_interval(0, 1) != 0) {
        any_triple(raw);
        lc_cal_minmax_add(&mm, raw);
        sink = lc_cal_ellipse_add(&el, raw);
    }
#else
    {
        uint32_t k;
        for (k = 0u; k < RUN; k++) {
            any_triple(raw);
            lc_cal_minmax_add(&mm, raw);
            sink = lc_cal_ellipse_add(&el, raw);
        }
    }
#endif
    finish_both(&mm, &el);
    /* arbitrary state contents: one more add, then finish */
    any_minmax(&mm);
    any_ellipse(&el);
    any_triple(raw);
    lc_cal_minmax_add(&mm, raw);
    sink = lc_cal_ellipse_add(&el, raw);
    finish_both(&mm, &el);
    (void)sink;
    return 0;
}
