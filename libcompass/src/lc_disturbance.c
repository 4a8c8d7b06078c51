/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * lc_disturbance: see lc_disturbance.h.
 */

#include "lc_disturbance.h"
#include "lc_atan2.h"
#include "lc_fixed.h"

/* v / 2^shift rounded (the average's value), or v itself without smoothing. */
static int32_t lc_disturbance_value(int32_t v)
{
    return lc_round_shift(v, LC_DISTURBANCE_SHIFT);
}

/* s <- s + x - round(s / 2^shift), s clamped to +-2^16 2^shift first (a corrupted state
   included): |s| stays <= 2^16 2^shift + 2^16 + 1 < 2^31. */
static int32_t lc_disturbance_smooth(int32_t avg, int32_t deviation, uint8_t started)
{
    int32_t s = avg;
    int32_t result;
    if (s > 131072) {
        s = 131072;
    } else if (s < -131072) {
        s = -131072;
    } else {
        /* in range */
    }
    if (started == 0u) {
        result = deviation * 2;
    } else {
        result = (s + deviation) - lc_disturbance_value(s);
    }
    return result;
}

static uint32_t lc_disturbance_abs(int32_t v)
{
    return lc_magnitude32(v);
}

/* round(sqrt(x^2 + y^2 + z^2)) of an int16 vector: squares <= 2^30, sum < 2^32. */
static uint32_t lc_disturbance_norm(const int16_t v[3])
{
    const uint32_t x = lc_magnitude32((int32_t)v[0]);
    const uint32_t y = lc_magnitude32((int32_t)v[1]);
    const uint32_t z = lc_magnitude32((int32_t)v[2]);
    return lc_sqrt_round32(((x * x) + (y * y)) + (z * z));
}

/* v / 2^shift toward zero, from its magnitude (< 2^32) and sign. */
static int32_t lc_disturbance_reduce(uint32_t magnitude, int64_t v, uint32_t shift)
{
    /* magnitude >> shift < 2^15 after the common reduction: the mask changes nothing */
    const uint32_t low = (magnitude >> shift) & 0x7FFFu;
    const int32_t reduced = (int32_t)low;
    int32_t result = reduced;
    if (v < 0) {
        result = -reduced;
    }
    return result;
}

/* Inclination of the field below the horizontal plane: atan2(m . d, |m x d|), d = down. */
static int16_t lc_disturbance_inclination(const int16_t mag[3], const int16_t acc[3])
{
    int32_t m[3];
    int32_t d[3];
    int64_t v[4];
    uint32_t a[4];
    uint32_t big = 0u;
    uint32_t bits;
    uint32_t shift = 0u;
    int32_t r[4];
    uint32_t i;
    uint32_t h2 = 0u;
    int32_t value;
    m[0] = (int32_t)mag[0];
    m[1] = (int32_t)mag[1];
    m[2] = (int32_t)mag[2];
    d[0] = -(int32_t)acc[0];
    d[1] = -(int32_t)acc[1];
    d[2] = -(int32_t)acc[2];
    /* products of int16 values <= 2^30 (int32), sums of three in int64: exact */
    v[0] = ((int64_t)(m[0] * d[0]) + (int64_t)(m[1] * d[1])) + (int64_t)(m[2] * d[2]);
    v[1] = (int64_t)(m[1] * d[2]) - (int64_t)(m[2] * d[1]);
    v[2] = (int64_t)(m[2] * d[0]) - (int64_t)(m[0] * d[2]);
    v[3] = (int64_t)(m[0] * d[1]) - (int64_t)(m[1] * d[0]);
    /* |v_i| <= 3 * 2^30 < 2^32: the magnitudes and the reduction are 32-bit */
    for (i = 0u; i < 4u; i++) {
        a[i] = (uint32_t)lc_magnitude64(v[i]);
        if (a[i] > big) {
            big = a[i];
        }
    }
    bits = lc_bit_length32(big);
    if (bits > 15u) {
        shift = bits - 15u;
    }
    for (i = 0u; i < 4u; i++) {
        r[i] = lc_disturbance_reduce(a[i], v[i], shift);
    }
    /* |r| < 2^15: three squares < 3 * 2^30 < 2^32 */
    for (i = 1u; i < 4u; i++) {
        const uint32_t q = lc_magnitude32(r[i]);
        h2 = h2 + (q * q);
    }
    value = (int32_t)lc_atan2_32(r[0], (int32_t)lc_sqrt_round32(h2));
    if (value > 32767) {
        value = value - 65536;      /* x >= 0: the angle is within +-90 deg */
    }
    return (int16_t)value;
}

void lc_disturbance_set_reference(lc_disturbance_state_t *state, uint16_t field, uint16_t gravity, int16_t inclination)
{
    const uint32_t k = 2u;
    state->field_ref = field;
    state->gravity_ref = gravity;
    state->inclination_ref = inclination;
    /* references <= 65535, tolerances <= 2^16 (Q16): products < 2^32 */
    state->field_enter = ((((uint32_t)field * 2294u) + 32768u) >> 16u) * k;
    state->field_release = ((((uint32_t)field * 1376u) + 32768u) >> 16u) * k;
    state->gravity_tolerance = (((uint32_t)gravity * 6554u) + 32768u) >> 16u;
    state->field_avg = 0;
    state->incl_avg = 0;
    state->enter_count = 0u;
    state->release_count = 0u;
    state->started = 0u;
    state->incl_started = 0u;
    state->disturbed = 0u;
}

void lc_disturbance_init(lc_disturbance_state_t *state)
{
    lc_disturbance_set_reference(state, 8192u, 8192u, (int16_t)LC_DISTURBANCE_INCLINATION_UNKNOWN);
    lc_disturbance_learn(state, 0u);
}

void lc_disturbance_learn(lc_disturbance_state_t *state, uint16_t samples)
{
    state->learn_left = (uint32_t)samples;
    state->learn_count = 0u;
    state->learn_field = 0u;
    state->learn_gravity = 0u;
    state->learn_incl = 0;
}

/* Add one sample to a learning in progress; at its end the means become the reference.
   Sums of at most 65535 samples: |B|, |a| <= 56756 (uint32), |I| <= 16384 (int32). A
   state out of these ranges (corrupted) ends the learning. */
static uint8_t lc_disturbance_learn_sample(lc_disturbance_state_t *state, uint32_t field, uint32_t gravity, int16_t inclination)
{
    uint8_t flags = LC_DISTURBANCE_LEARNING;
    if ((state->learn_left > 65535u) || (state->learn_count >= 65535u) ||
        (state->learn_field > 3719504460u) || (state->learn_gravity > 3719504460u) ||
        (state->learn_incl > 1073725440) || (state->learn_incl < -1073725440)) {
        lc_disturbance_learn(state, 0u);
    } else {
        state->learn_field = state->learn_field + field;
        state->learn_gravity = state->learn_gravity + gravity;
        state->learn_incl = state->learn_incl + (int32_t)inclination;
        state->learn_count = state->learn_count + 1u;
        state->learn_left = state->learn_left - 1u;
        if (state->learn_left == 0u) {
            const uint32_t n = state->learn_count;
            uint32_t mean_field = (state->learn_field + (n / 2u)) / n;
            uint32_t mean_gravity = (state->learn_gravity + (n / 2u)) / n;
            /* offset by 16384 n (< 2^31): a state a run reaches gives 0..32768 n */
            const uint32_t scaled = 16384u * n;
            const int32_t offset = (int32_t)scaled;
            const int32_t sum = state->learn_incl + offset;
            const uint32_t shifted = (uint32_t)sum;
            uint32_t quotient = (shifted + (n / 2u)) / n;
            int32_t mean_incl;
            if (quotient > 32768u) {
                quotient = 32768u;        /* only a corrupted state (|learn_incl| > 16384 n) gets here */
            }
            mean_incl = (int32_t)quotient - 16384;
            if (mean_field > 65535u) {
                mean_field = 65535u;
            }
            if (mean_gravity > 65535u) {
                mean_gravity = 65535u;
            }
            lc_disturbance_set_reference(state, (uint16_t)mean_field, (uint16_t)mean_gravity, (int16_t)mean_incl);
        }
    }
    return flags;
}

uint8_t lc_disturbance_update(lc_disturbance_state_t *state, const int16_t mag[3], const int16_t accel[3], lc_disturbance_t *out)
{
    const uint32_t field = lc_disturbance_norm(mag);
    const uint32_t gravity = lc_disturbance_norm(accel);
    const int16_t inclination = lc_disturbance_inclination(mag, accel);
    const uint8_t valid = (((mag[0] != 0) || (mag[1] != 0) || (mag[2] != 0)) &&
                           ((accel[0] != 0) || (accel[1] != 0) || (accel[2] != 0))) ? 1u : 0u;
    uint8_t known;
    uint8_t flags = 0u;
    uint8_t bad;
    uint8_t good;
    uint8_t incl_bad = 0u;
    uint8_t incl_good = 1u;   /* no reference: only |B| decides (set below otherwise) */
    uint8_t steady;
    uint8_t field_bad;
    uint8_t field_good;
    uint32_t gravity_off;
    if ((state->learn_left > 0u) && (valid != 0u)) {
        flags = lc_disturbance_learn_sample(state, field, gravity, inclination);
    } else if (state->learn_left > 0u) {
        flags = LC_DISTURBANCE_LEARNING;
    } else {
        /* not learning */
    }
    /* after the learning: a learning that ends has just set the reference */
    known = ((state->inclination_ref >= -16384) && (state->inclination_ref <= 16384)) ? 1u : 0u;
    state->field_avg = lc_disturbance_smooth(state->field_avg, (int32_t)field - (int32_t)state->field_ref, state->started);
    state->started = 1u;
    field_bad = (lc_disturbance_abs(state->field_avg) > state->field_enter) ? 1u : 0u;
    field_good = (lc_disturbance_abs(state->field_avg) <= state->field_release) ? 1u : 0u;
    gravity_off = lc_disturbance_abs((int32_t)gravity - (int32_t)state->gravity_ref);
    steady = ((valid != 0u) && (gravity_off <= state->gravity_tolerance)) ? 1u : 0u;
    if (known == 0u) {
        flags |= LC_DISTURBANCE_NO_INCLINATION;
    } else if (steady == 0u) {
        flags |= LC_DISTURBANCE_UNSTEADY;
        incl_good = 0u;           /* not judged: not good either */
    } else {
        state->incl_avg = lc_disturbance_smooth(state->incl_avg, (int32_t)inclination - (int32_t)state->inclination_ref,
                                          state->incl_started);
        state->incl_started = 1u;
        incl_bad = (lc_disturbance_abs(state->incl_avg) > 728u) ? 1u : 0u;
        incl_good = (lc_disturbance_abs(state->incl_avg) <= 436u) ? 1u : 0u;
    }
    if (field_bad != 0u) {
        flags |= LC_DISTURBANCE_FIELD;
    }
    if (incl_bad != 0u) {
        flags |= LC_DISTURBANCE_INCLINATION;
    }
    bad = ((field_bad != 0u) || (incl_bad != 0u)) ? 1u : 0u;
    good = ((field_good != 0u) && (incl_good != 0u)) ? 1u : 0u;
    if (state->disturbed == 0u) {
        if (bad != 0u) {
            if (state->enter_count < LC_DISTURBANCE_ENTER_SAMPLES) {
                state->enter_count = state->enter_count + 1u;
            }
        } else {
            state->enter_count = 0u;
        }
        if (state->enter_count >= LC_DISTURBANCE_ENTER_SAMPLES) {
            state->disturbed = 1u;
            state->release_count = 0u;
        }
    } else {
        if (good != 0u) {
            if (state->release_count < LC_DISTURBANCE_RELEASE_SAMPLES) {
                state->release_count = state->release_count + 1u;
            }
        } else {
            state->release_count = 0u;
        }
        if (state->release_count >= LC_DISTURBANCE_RELEASE_SAMPLES) {
            state->disturbed = 0u;
            state->enter_count = 0u;
        }
    }
    if (state->disturbed != 0u) {
        flags |= LC_DISTURBANCE_DISTURBED;
    }
    out->field = (uint16_t)field;
    out->gravity = (uint16_t)gravity;
    out->inclination = (valid != 0u) ? inclination : 0;
    out->field_deviation = lc_disturbance_value(state->field_avg);
    out->inclination_deviation = (state->incl_started != 0u) ? lc_disturbance_value(state->incl_avg) : 0;
    out->flags = flags;
    return flags;
}

void lc_disturbance_process(lc_disturbance_state_t *state, const int16_t *mag, const int16_t *accel, lc_disturbance_t *out, uint32_t count)
{
    uint32_t i;
    for (i = 0u; i < count; i++) {
        (void)lc_disturbance_update(state, &mag[3u * i], &accel[3u * i], &out[i]);
    }
}
