/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_setreset: see lc_setreset.h.
 */

#include "lc_setreset.h"
#include "lc_fixed.h"

/* The estimate of a state that passed through corrupted RAM is clamped to the range
   every pair offset lies in (|(set + reset) 2^13| <= 2^29), so everything stays int32. */
static int32_t lc_setreset_clamp(int32_t estimate)
{
    int32_t value = estimate;
    if (value > 536870912) {
        value = 536870912;
    } else if (value < -536870912) {
        value = -536870912;
    } else {
        /* in range */
    }
    return value;
}

void lc_setreset_split(const int16_t set[3], const int16_t reset[3], int16_t field[3], int16_t offset[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        const int32_t s = (int32_t)set[i];
        /* |s - r| <= 65535: the C99 division truncates toward zero, |half| <= 32767 */
        const int32_t half = (s - (int32_t)reset[i]) / 2;
        field[i] = (int16_t)half;
        /* s - half lies between set and reset: lc_sat16 never clamps, it states the range */
        offset[i] = lc_sat16(s - half);
    }
}

void lc_setreset_init(lc_setreset_state_t *state)
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        state->offset[i] = 0;
    }
    state->pairs = 0u;
}

void lc_setreset_update(lc_setreset_state_t *state, const int16_t set[3], const int16_t reset[3],
                        int16_t field[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        const int32_t s = (int32_t)set[i];
        const int32_t r = (int32_t)reset[i];
        /* the pair's offset (set + reset) / 2 in Q14, exact: |pair| <= 2^29 */
        const int32_t pair = (s + r) * 8192;
        const int32_t estimate = state->offset[i];
        if ((state->pairs == 0u) || (estimate > 536870912) || (estimate < -536870912)) {
            state->offset[i] = pair;       /* first pair, or a corrupted estimate: restart */
        } else {
            state->offset[i] = estimate + lc_round_shift(pair - estimate, LC_SETRESET_SHIFT);
        }
        field[i] = (int16_t)((s - r) / 2);     /* as lc_setreset_split */
    }
    if (state->pairs < 0xFFFFFFFFu) {
        state->pairs = state->pairs + 1u;
    }
}

void lc_setreset_offset(const lc_setreset_state_t *state, int16_t offset[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        offset[i] = lc_sat16(lc_round_shift(lc_setreset_clamp(state->offset[i]), LC_SETRESET_FRAC_BITS));
    }
}

void lc_setreset_correct(const lc_setreset_state_t *state, const int16_t raw[3], uint8_t polarity,
                         int16_t field[3])
{
    uint32_t i;
    for (i = 0u; i < 3u; i++) {
        const int32_t estimate = lc_setreset_clamp(state->offset[i]);
        const int32_t sample = (int32_t)raw[i] * 16384;   /* |sample| <= 2^29 */
        int32_t difference;                                 /* |difference| <= 2^30 */
        if ((polarity & LC_SETRESET_RESET) == LC_SETRESET_SET) {
            difference = sample - estimate;
        } else {
            difference = estimate - sample;
        }
        field[i] = lc_sat16(lc_round_shift(difference, LC_SETRESET_FRAC_BITS));
    }
}
