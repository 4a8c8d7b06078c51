/* libFuzzer harness: lc_compass_step from a clean lc_compass_init.

   Input: byte 0 flags, each taking the next 40 bytes as an lc_cal_params_t image,
   sealed (any content): bit 0 the magnetometer calibration (else
   lc_cal_params_identity), bit 1 an accelerometer calibration and bit 2 a mounting
   alignment, both through their setters (installed or refused); then samples of 12
   bytes (mag xyz, accel xyz, int16 LE).

   Checks: each setter returns lc_frame_check's status for its kind; the returned status
   word equals out->status and uses only documented bits; each stage equals the kernels
   run separately (per-axis lc_median_average, or lc_median_average_block when the chains
   take it: FB_COMPASS_PERIOD > 1; lc_cal_correct of the filtered
   magnetometer when lc_cal_params_check accepts the struct, the filtered field unchanged
   and CAL_INVALID otherwise; when installed, lc_cal_correct of the filtered
   accelerometer and the alignment's lc_frame_alignment_sensor copies; lc_heading of the
   corrected vectors, NO_HEADING exactly when it is undefined; lc_disturbance_update of
   the same, DISTURBED exactly when it reports one; the heading fields replaced by the
   last trusted heading exactly when HELD); with the block chain the stages run only on
   the steps where the filters' outputs are new (lc_median_average_block_fresh) and every
   other step repeats the last output exactly; NOT_SETTLED exactly in the first
   LC_COMPASS_SETTLE_SAMPLES steps; lc_compass_process equals the step loop. */
#include "fuzz_common.h"
#include "fuzz_bounds.h"
#include "lc_compass.h"

/* The chains' filter (fuzz_bounds.h says which the compass uses). */
#if FB_COMPASS_PERIOD > 1
typedef lc_median_average_block_state_t chain_state_t;
#define CHAIN_INIT lc_median_average_block_init
#define CHAIN_STEP lc_median_average_block_step
#define CHAIN_FRESH(s) lc_median_average_block_fresh(s)
#else
typedef lc_median_average_state_t chain_state_t;
#define CHAIN_INIT lc_median_average_init
#define CHAIN_STEP lc_median_average_step
#define CHAIN_FRESH(s) ((void)(s), 1u)
#endif

/* Every field of two outputs equal (the structs may have padding). */
static int same_output(const lc_compass_output_t *a, const lc_compass_output_t *b)
{
    return memcmp(a->mag_filtered, b->mag_filtered, sizeof a->mag_filtered) == 0 &&
           memcmp(a->mag_corrected, b->mag_corrected, sizeof a->mag_corrected) == 0 &&
           memcmp(a->accel_filtered, b->accel_filtered, sizeof a->accel_filtered) == 0 &&
           memcmp(a->accel_corrected, b->accel_corrected, sizeof a->accel_corrected) == 0 &&
           a->heading.magnetic == b->heading.magnetic && a->heading.true_heading == b->heading.true_heading &&
           a->heading.pitch == b->heading.pitch && a->heading.roll == b->heading.roll &&
           a->heading.status == b->heading.status && a->disturbance.flags == b->disturbance.flags &&
           a->disturbance.field == b->disturbance.field && a->disturbance.inclination == b->disturbance.inclination &&
           a->status == b->status;
}

#define MAX_SAMPLES 128u

static size_t take_params(const uint8_t *data, size_t size, size_t start, lc_cal_params_t *p)
{
    uint8_t region[40];
    memset(region, 0, sizeof region);
    if (start < size) memcpy(region, data + start, size - start < sizeof region ? size - start : sizeof region);
    memcpy(p, region, sizeof *p);
    lc_cal_params_seal(p);
    return start + sizeof region;
}

/* A setter on both states: its status is lc_frame_check's for the kind; 1 when installed. */
static int install(uint8_t (*set)(lc_compass_state_t *, const lc_cal_params_t *), uint8_t kind,
                   const lc_cal_params_t *p, lc_compass_state_t *a, lc_compass_state_t *b)
{
    const uint8_t st = set(a, p);
    FUZZ_CHECK(st == lc_frame_check(p, kind), "setter status %u for kind %u", st, kind);
    FUZZ_CHECK(set(b, p) == st, "setter not deterministic");
    return st == LC_CAL_OK;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lc_cal_params_t cal, accel_cal, alignment, mag_al, acc_al;
    lc_compass_state_t state, state2;
    chain_state_t mf[3], af[3];
    lc_disturbance_state_t dist;
    uint16_t trusted = 0u;
    int have_trusted = 0;
    const uint16_t known = LC_COMPASS_NOT_SETTLED | LC_COMPASS_CAL_INVALID | LC_COMPASS_DISTURBED | LC_COMPASS_TILT |
                           LC_COMPASS_NO_HEADING | LC_COMPASS_HELD;
    int cal_ok;
    static lc_compass_output_t outs[MAX_SAMPLES];
    int16_t mag[3 * MAX_SAMPLES], acc[3 * MAX_SAMPLES];
    size_t n, i, j, start = 1;
    int accel_installed = 0, alignment_installed = 0;

    if (size < 1) return 0;
    lc_compass_init(&state);
    lc_compass_init(&state2);
    if ((data[0] & 1u) == 0u) {
        lc_cal_params_identity(&cal);
    } else {
        start = take_params(data, size, start, &cal);
    }
    if ((data[0] & 2u) != 0u) {
        start = take_params(data, size, start, &accel_cal);
        accel_installed = install(lc_compass_set_accel_cal, LC_FRAME_ACCEL, &accel_cal, &state, &state2);
    }
    if ((data[0] & 4u) != 0u) {
        start = take_params(data, size, start, &alignment);
        alignment_installed = install(lc_compass_set_alignment, LC_FRAME_ALIGNMENT, &alignment, &state, &state2);
        if (alignment_installed) {
            lc_frame_alignment_sensor(&alignment, LC_FRAME_MAG, &mag_al);
            lc_frame_alignment_sensor(&alignment, LC_FRAME_ACCEL, &acc_al);
        }
    }
    n = size > start ? (size - start) / 12 : 0;
    if (n > MAX_SAMPLES) n = MAX_SAMPLES;
    for (i = 0; i < n; i++) {
        for (j = 0; j < 3; j++) {
            mag[3 * i + j] = fz_i16(data + start + 12 * i + 2 * j);
            acc[3 * i + j] = fz_i16(data + start + 12 * i + 6 + 2 * j);
        }
    }

    cal_ok = lc_cal_params_check(&cal) == LC_CAL_OK;
    lc_disturbance_init(&dist);
    for (j = 0; j < 3; j++) {
        CHAIN_INIT(&mf[j]);
        CHAIN_INIT(&af[j]);
    }
    for (i = 0; i < n; i++) {
        lc_compass_output_t o;
        int16_t mfilt[3], afilt[3], corr[3], acorr[3];
        lc_heading_t h;
        lc_disturbance_t d;
        uint16_t st = lc_compass_step(&state, &cal, &mag[3 * i], &acc[3 * i], &o);
        uint8_t hst, dflags;
        FUZZ_CHECK((st & ~known) == 0u, "status %u has undocumented bits", st);
        FUZZ_CHECK(st == o.status, "returned %u, out %u", st, o.status);
        FUZZ_CHECK(((st & LC_COMPASS_NOT_SETTLED) != 0u) == (i < LC_COMPASS_SETTLE_SAMPLES), "settling at %zu", i);
        FUZZ_CHECK(((st & LC_COMPASS_CAL_INVALID) != 0u) == !cal_ok, "CAL_INVALID at %zu", i);
        for (j = 0; j < 3; j++) {
            mfilt[j] = CHAIN_STEP(&mf[j], mag[3 * i + j]);
            afilt[j] = CHAIN_STEP(&af[j], acc[3 * i + j]);
        }
        if (!CHAIN_FRESH(&mf[0])) {   /* no new filter output: the last output, repeated */
            FUZZ_CHECK(i > 0 && same_output(&o, &outs[i - 1]), "step %zu does not repeat the last output", i);
            outs[i] = o;
            continue;
        }
        FUZZ_CHECK(memcmp(mfilt, o.mag_filtered, sizeof mfilt) == 0, "mag filter stage differs at %zu", i);
        FUZZ_CHECK(memcmp(afilt, o.accel_filtered, sizeof afilt) == 0, "accel filter stage differs at %zu", i);
        if (cal_ok) {
            lc_cal_correct(&cal, mfilt, corr);
        } else {
            memcpy(corr, mfilt, sizeof corr);
        }
        memcpy(acorr, afilt, sizeof acorr);
        if (accel_installed) lc_cal_correct(&accel_cal, afilt, acorr);
        if (alignment_installed) {
            lc_cal_correct(&mag_al, corr, corr);
            lc_cal_correct(&acc_al, acorr, acorr);
        }
        FUZZ_CHECK(memcmp(corr, o.mag_corrected, sizeof corr) == 0, "magnetometer stage differs at %zu", i);
        FUZZ_CHECK(memcmp(acorr, o.accel_corrected, sizeof acorr) == 0, "accelerometer stage differs at %zu", i);
        hst = lc_heading(corr, acorr, &h);
        FUZZ_CHECK(((st & LC_COMPASS_NO_HEADING) != 0u) == (hst != LC_HEADING_OK), "NO_HEADING at %zu", i);
        FUZZ_CHECK(hst == o.heading.status && h.pitch == o.heading.pitch && h.roll == o.heading.roll,
                   "heading stage differs at %zu", i);
        dflags = lc_disturbance_update(&dist, corr, acorr, &d);
        FUZZ_CHECK(dflags == o.disturbance.flags && d.field == o.disturbance.field &&
                       d.inclination == o.disturbance.inclination, "disturbance stage differs at %zu", i);
        FUZZ_CHECK(((st & LC_COMPASS_DISTURBED) != 0u) == ((dflags & LC_DISTURBANCE_DISTURBED) != 0u),
                   "DISTURBED at %zu", i);
        if ((st & LC_COMPASS_HELD) != 0u) {
            FUZZ_CHECK(have_trusted && (st & LC_COMPASS_DISTURBED) != 0u && o.heading.magnetic == trusted,
                       "held %u, last trusted %u at %zu", o.heading.magnetic, trusted, i);
        } else {
            FUZZ_CHECK(h.magnetic == o.heading.magnetic && h.true_heading == o.heading.true_heading,
                       "heading fields differ at %zu", i);
        }
        if (st == LC_COMPASS_OK &&
            (dflags & (LC_DISTURBANCE_FIELD | LC_DISTURBANCE_INCLINATION)) == 0u) {
            trusted = o.heading.magnetic;
            have_trusted = 1;
        }
        outs[i] = o;
    }
    if (n > 0) {
        static lc_compass_output_t outs2[MAX_SAMPLES];
        lc_compass_process(&state2, &cal, mag, acc, outs2, (uint32_t)n);
        for (i = 0; i < n; i++) {
            FUZZ_CHECK(memcmp(outs2[i].mag_filtered, outs[i].mag_filtered, sizeof outs[i].mag_filtered) == 0 &&
                           memcmp(outs2[i].mag_corrected, outs[i].mag_corrected, sizeof outs[i].mag_corrected) == 0 &&
                           memcmp(outs2[i].accel_filtered, outs[i].accel_filtered, sizeof outs[i].accel_filtered) == 0 &&
                           memcmp(outs2[i].accel_corrected, outs[i].accel_corrected, sizeof outs[i].accel_corrected) == 0 &&
                           outs2[i].heading.magnetic == outs[i].heading.magnetic &&
                           outs2[i].heading.status == outs[i].heading.status && outs2[i].status == outs[i].status,
                       "process != step at %zu", i);
        }
    }
    return 0;
}
