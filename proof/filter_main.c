/* Eva driver for a filter kernel (proof/run.py passes -DLC_PROOF_KERNEL=<kernel>, the run
   length -DLC_PROOF_RUN=<steps> and -include <kernel>.h):
   1. init, then a run of steps with arbitrary int16 inputs (bounded: LC_PROOF_RUN steps,
      every state reachable from init within it; -DLC_PROOF_UNBOUNDED: any number of steps,
      Eva closing the loop by widening), then one process call of 0..4 samples;
   2. a state no run from init reaches (every byte arbitrary: corrupted RAM), then one step
      and one process call: the kernels document defined behaviour for it. */
#include "__fc_builtin.h"

#define LC_PROOF_CAT2(a, b) a##b
#define LC_PROOF_CAT(a, b) LC_PROOF_CAT2(a, b)
#define LC_PROOF_FN(suffix) LC_PROOF_CAT(LC_PROOF_KERNEL, suffix)

static int16_t any_sample(void)
{
    return (int16_t)Frama_C_short_interval(-32768, 32767);
}

static void any_block(int16_t buf[4], uint32_t *n)
{
    uint32_t k;
    for (k = 0u; k < 4u; k++) {
        buf[k] = any_sample();
    }
    *n = Frama_C_unsigned_int_interval(0u, 4u);
}

int main(void)
{
    LC_PROOF_FN(_state_t) st;
    int16_t buf[4];
    uint32_t n;
    volatile int16_t y;
    LC_PROOF_FN(_init)(&st);
#if defined(LC_PROOF_UNBOUNDED)
    while (Frama_C_interval(0, 1) != 0) {
        y = LC_PROOF_FN(_step)(&st, any_sample());
    }
#else
    {
        uint32_t k;
        for (k = 0u; k < (uint32_t)(LC_PROOF_RUN); k++) {
            y = LC_PROOF_FN(_step)(&st, any_sample());
        }
    }
#endif
    any_block(buf, &n);
    LC_PROOF_FN(_process)(&st, buf, buf, n);

    Frama_C_make_unknown((char *)&st, sizeof st);
    y = LC_PROOF_FN(_step)(&st, any_sample());
    Frama_C_make_unknown((char *)&st, sizeof st);
    any_block(buf, &n);
    LC_PROOF_FN(_process)(&st, buf, buf, n);
    (void)y;
    return 0;
}
