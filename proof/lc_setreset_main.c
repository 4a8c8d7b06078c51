/* Eva driver for lc_setreset: split of every int16 set/reset pair; from init a run of
   pulse pairs (bounded: RUN; unbounded: any number) with arbitrary readings, each
   followed by corrections of arbitrary samples in either polarity (any uint8 value);
   then every call again on a state whose every byte is arbitrary (corrupted RAM). */
#include "__fc_builtin.h"
#include "any_params.h"
#include "lc_setreset.h"

#define RUN 8u

static void pair_and_samples(lc_setreset_state_t *st)
{
    int16_t set[3];
    int16_t reset[3];
    int16_t raw[3];
    int16_t out[3];
    any_triple(set);
    any_triple(reset);
    lc_setreset_update(st, set, reset, out);
    any_triple(raw);
    lc_setreset_correct(st, raw, Frama_C_unsigned_char_interval(0u, 255u), out);
    lc_setreset_correct(st, raw, LC_SETRESET_SET, raw);
    lc_setreset_offset(st, out);
}

int main(void)
{
    lc_setreset_state_t st;
    int16_t set[3];
    int16_t reset[3];
    int16_t field[3];
    int16_t offset[3];
#if !defined(LC_PROOF_UNBOUNDED)
    uint32_t k;
#endif
    any_triple(set);
    any_triple(reset);
    lc_setreset_split(set, reset, field, offset);
    lc_setreset_init(&st);
    lc_setreset_correct(&st, set, LC_SETRESET_RESET, field);   /* before the first pair */
#if defined(LC_PROOF_UNBOUNDED)
    /* any number of pairs: Eva widens the state (loop invariant) */
    while (Frama_C_interval(0, 1) != 0) {
#else
    for (k = 0u; k < RUN; k++) {
#endif
        pair_and_samples(&st);
    }
    /* a state no run from init reaches (every byte arbitrary: corrupted RAM) */
    Frama_C_make_unknown((char *)&st, sizeof st);
    lc_setreset_offset(&st, offset);
    pair_and_samples(&st);
    return 0;
}
