/* Eva driver for lc_cal3d_online (lc_cal3d_online.c + lc_cal3d.c + lc_cal_num.c + lc_cal.c):
   init with any arguments, a run of arbitrary int16 samples (bounded: RUN samples;
   unbounded: any number), then a refit on a state whose every field holds any value of
   its type (a corrupted RAM image, and every state a run reaches).

   Compositional: the analysis runs with -eva-use-spec for lc_cal3d_finish, lc_cal3d_add
   and lc_cal_correct, which Eva then takes from the contracts below instead of analysing
   their bodies again. Sound because the analyses "cal" (lc_cal_main.c: correct with every
   struct content and every int16 input) and "cal3d" (lc_cal3d_main.c: add with every
   sample on any state, finish on any state with every model and radius) prove them free
   of alarms for every argument, and their bodies write nothing but what the contracts'
   assigns clauses name (their outputs; finish: *params only on OK, and *report). */
#include "__fc_builtin.h"
#include "any_params.h"
#include "lc_cal3d.h"

/*@ assigns *params, *report \from *state, model, radius;
    ensures \result <= LC_CAL_ERR_PLANE && \initialized(report); */
lc_cal_status_t lc_cal3d_finish(const lc_cal3d_t *state, uint8_t model, uint16_t radius,
                                lc_cal_params_t *params, lc_cal3d_report_t *report);

/*@ assigns *state \from *state, raw[0..2];
    ensures \result <= LC_CAL_ERR_PLANE; */
lc_cal_status_t lc_cal3d_add(lc_cal3d_t *state, const int16_t raw[3]);

/*@ assigns out[0..2] \from *params, raw[0..2];
    ensures \initialized(out + (0 .. 2)); */
void lc_cal_correct(const lc_cal_params_t *params, const int16_t raw[3], int16_t out[3]);

#define RUN 8u

static void any_sample(int16_t raw[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        raw[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
}

static void any_online(lc_cal3d_online_t *o)
{
    uint32_t i;
    any_params(&o->params);
    for (i = 0u; i < LC_CAL3D_BINS; i++) {
        any_sample(o->sample[i]);
    }
    for (i = 0u; i < 3u; i++) {
        o->filled[i] = Frama_C_unsigned_int_interval(0u, 4294967295u);
        o->fresh[i] = Frama_C_unsigned_int_interval(0u, 4294967295u);
        o->box_min[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
        o->box_max[i] = (int16_t)Frama_C_short_interval(-32768, 32767);
    }
    o->seen = Frama_C_unsigned_int_interval(0u, 4294967295u);
    o->radius = Frama_C_unsigned_short_interval(0u, 65535u);
    o->max_step = Frama_C_unsigned_short_interval(0u, 65535u);
    o->error = Frama_C_unsigned_short_interval(0u, 65535u);
    o->max_model = Frama_C_unsigned_char_interval(0u, 255u);
    o->calibrated = Frama_C_unsigned_char_interval(0u, 255u);
}

int main(void)
{
    static const uint8_t models[3] = { LC_CAL3D_SPHERE, LC_CAL3D_ELLIPSOID7, LC_CAL3D_ELLIPSOID10 };
    lc_cal3d_online_t o;
    lc_cal3d_online_t scratch;
    lc_cal3d_online_report_t report;
    int16_t raw[3];
    volatile uint32_t sink;
    /* init with any arguments (a refused one leaves the state alone), then a valid one */
    sink = lc_cal3d_online_init(&scratch, Frama_C_unsigned_short_interval(0u, 65535u),
                                Frama_C_unsigned_short_interval(0u, 65535u), Frama_C_unsigned_char_interval(0u, 255u));
    sink = lc_cal3d_online_init(&o, Frama_C_unsigned_short_interval(1u, LC_CAL_MAX_RADIUS),
                                Frama_C_unsigned_short_interval(0u, 65535u), models[Frama_C_interval(0, 2)]);
#if defined(LC_PROOF_UNBOUNDED)
    /* any number of samples: Eva widens the state (loop invariant) */
    while (Frama_C_interval(0, 1) != 0) {
        any_sample(raw);
        sink = lc_cal3d_online_add(&o, raw);
    }
#else
    {
        uint32_t k;
        for (k = 0u; k < RUN; k++) {
            any_sample(raw);
            sink = lc_cal3d_online_add(&o, raw);
        }
    }
#endif
    sink = lc_cal3d_online_due(&o);
    any_online(&o);
    any_sample(raw);
    sink = lc_cal3d_online_add(&o, raw);
    sink = lc_cal3d_online_refit(&o, &report);
    (void)sink;
    return 0;
}
