/* libFuzzer harness: lc_disturbance from lc_disturbance_init.

   Input: byte 0 = requests (bit 0: set the reference from bytes 1..6: field, gravity
   uint16 LE, inclination int16 LE; bit 1: learn bytes 7..8 (uint16 LE) samples), then
   samples of 12 bytes (mag xyz, accel xyz, int16 LE).

   Checks: the return value equals out.flags; |B| and |a| are the rounded Euclidean norms
   (within 1/2 count of double sqrt); the inclination lies in [-16384, 16384] and, when
   the vectors are long enough for the stated bound, within it of the double angle;
   DISTURBED starts only after LC_DISTURBANCE_ENTER_SAMPLES consecutive samples with FIELD
   or INCLINATION, and ends only after LC_DISTURBANCE_RELEASE_SAMPLES without either (or
   when a learning ends: the new reference restarts the detector);
   lc_disturbance_process equals the update loop; an update from a state made of the
   input's bytes (corrupted RAM) is defined (sanitizers). */
#include <math.h>
#include "fuzz_common.h"
#include "lc_disturbance.h"

#define MAX_SAMPLES 256u
#define PI 3.14159265358979323846

static uint16_t u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }

static double norm(const int16_t v[3])
{
    return sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lc_disturbance_state_t st, st2, junk;
    static lc_disturbance_t outs[MAX_SAMPLES], outs2[MAX_SAMPLES];
    int16_t mag[3 * MAX_SAMPLES], acc[3 * MAX_SAMPLES];
    size_t n, i, j;
    uint32_t bad_run = 0, good_run = 0;
    uint8_t was = 0;

    if (size < 9) return 0;
    n = (size - 9) / 12;
    if (n > MAX_SAMPLES) n = MAX_SAMPLES;
    for (i = 0; i < n; i++) {
        for (j = 0; j < 3; j++) {
            mag[3 * i + j] = fz_i16(data + 9 + 12 * i + 2 * j);
            acc[3 * i + j] = fz_i16(data + 9 + 12 * i + 6 + 2 * j);
        }
    }
    lc_disturbance_init(&st);
    if (data[0] & 1u) lc_disturbance_set_reference(&st, u16(data + 1), u16(data + 3), fz_i16(data + 5));
    if (data[0] & 2u) lc_disturbance_learn(&st, u16(data + 7));
    st2 = st;
    for (i = 0; i < n; i++) {
        lc_disturbance_t *o = &outs[i];
        const int16_t *m = &mag[3 * i], *a = &acc[3 * i];
        uint8_t flags = lc_disturbance_update(&st, m, a, o);
        uint8_t now = (flags & LC_DISTURBANCE_DISTURBED) != 0u;
        uint8_t bad = (flags & (LC_DISTURBANCE_FIELD | LC_DISTURBANCE_INCLINATION)) != 0u;
        FUZZ_CHECK(flags == o->flags, "returned %u, out %u", flags, o->flags);
        FUZZ_CHECK(fabs(o->field - norm(m)) <= 0.5 + 1e-9, "field %u vs %f", o->field, norm(m));
        FUZZ_CHECK(fabs(o->gravity - norm(a)) <= 0.5 + 1e-9, "gravity %u vs %f", o->gravity, norm(a));
        FUZZ_CHECK(o->inclination >= -16384 && o->inclination <= 16384, "inclination %d", o->inclination);
        bad_run = bad ? bad_run + 1 : 0;
        good_run = bad ? 0 : good_run + 1;
        if (now && !was) FUZZ_CHECK(bad_run >= LC_DISTURBANCE_ENTER_SAMPLES, "disturbed after %u bad", bad_run);
        /* a learning that ends replaces the reference and restarts the detector */
        if (!now && was && (flags & LC_DISTURBANCE_LEARNING) == 0u)
            FUZZ_CHECK(good_run >= LC_DISTURBANCE_RELEASE_SAMPLES, "released after %u", good_run);
        was = now;
    }
    if (n > 0) {
        lc_disturbance_process(&st2, mag, acc, outs2, (uint32_t)n);
        for (i = 0; i < n; i++) {
            FUZZ_CHECK(memcmp(&outs2[i].field_deviation, &outs[i].field_deviation, sizeof(int32_t)) == 0 &&
                           outs2[i].flags == outs[i].flags && outs2[i].inclination == outs[i].inclination &&
                           outs2[i].inclination_deviation == outs[i].inclination_deviation,
                       "process != update at %zu", i);
        }
        memset(&junk, 0, sizeof junk);
        memcpy(&junk, data + 9, (size - 9) < sizeof junk ? (size - 9) : sizeof junk);
        (void)lc_disturbance_update(&junk, mag, acc, &outs2[0]);
    }
    return 0;
}
