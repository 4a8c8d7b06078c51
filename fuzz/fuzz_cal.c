/* libFuzzer harness: lc_cal.

   Input layout: [0, 40) an lc_cal_params_t image, [40, 46) a raw xyz sample, [46, 48)
   the radius argument (uint16 LE), [48] the axes argument of minmax_finish (2 or 3 by
   its low bit, or the byte itself when >= 0x80: out-of-range arguments must be refused
   cleanly), then xyz samples (6 bytes each) for minmax and ellipse. Short inputs are
   zero-padded.

   Checks: lc_cal_params_check of any image returns OK or a params error; lc_cal_correct
   with any (even unchecked) image is free of UB and equals a 64-bit C reference of the
   header's formula (shift modulo 16); after lc_cal_params_seal the check is OK exactly
   when the documented ranges hold; minmax/ellipse finish return a documented status,
   write *params only on OK, and what they write passes lc_cal_params_check; the same
   for fit states whose bytes are the input's last ones (corrupted RAM). */
#include "fuzz_common.h"
#include "lc_cal.h"
#include "fuzz_cal_check.h"

#define HEAD 49u
#define MAX_SAMPLES 2048u

static int16_t sat16(int64_t v) { return (int16_t)(v > 32767 ? 32767 : (v < -32768 ? -32768 : v)); }

static void correct_reference(const lc_cal_params_t *p, const int16_t raw[3], int16_t out[3])
{
    const unsigned s = 23u - (p->shift % 16u);
    int i, j;
    for (i = 0; i < 3; i++) {
        int64_t acc = 0;
        for (j = 0; j < 3; j++) acc += (int64_t)p->matrix[3 * i + j] * (256 * (int64_t)raw[j] - (int64_t)p->offset[j]);
        out[i] = sat16((acc + ((int64_t)1 << (s - 1))) >> s);
    }
}

static int params_valid(const lc_cal_params_t *p)
{
    int j;
    if (p->version != LC_CAL_PARAMS_VERSION || p->shift > 15u || p->method >= LC_CAL_METHOD_COUNT || p->reserved != 0u)
        return 0;
    for (j = 0; j < 3; j++)
        if (p->offset[j] > (1 << 23) || p->offset[j] < -(1 << 23)) return 0;
    return 1;
}

static void check_finish(lc_cal_status_t st, const lc_cal_params_t *p, const char *what)
{
    FUZZ_CHECK(st <= LC_CAL_ERR_PLANE, "%s: status %u", what, st);
    check_params_written(st, p, what);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t head[HEAD];
    lc_cal_params_t *img, sealed, out_params;
    lc_cal_minmax_t mm;
    lc_cal_ellipse_t el;
    int16_t raw[3], out[3], ref[3], samples[3 * MAX_SAMPLES];
    size_t n = 0, i;
    uint16_t radius;
    uint8_t axes;
    lc_cal_status_t st;

    memset(head, 0, sizeof head);
    memcpy(head, data, size < HEAD ? size : HEAD);
    img = (lc_cal_params_t *)fz_dup(head, sizeof(lc_cal_params_t));
    for (i = 0; i < 3; i++) raw[i] = fz_i16(head + 40 + 2 * i);
    radius = (uint16_t)(head[46] | (head[47] << 8));
    axes = (head[48] >= 0x80u) ? head[48] : (uint8_t)(2u + (head[48] & 1u));
    if (size > HEAD) {
        n = (size - HEAD) / 6;
        if (n > MAX_SAMPLES) n = MAX_SAMPLES;
        for (i = 0; i < 3 * n; i++) samples[i] = fz_i16(data + HEAD + 2 * i);
    }

    /* params check and correction of an arbitrary image */
    st = lc_cal_params_check(img);
    FUZZ_CHECK(st == LC_CAL_OK || st == LC_CAL_ERR_VERSION || st == LC_CAL_ERR_CHECKSUM || st == LC_CAL_ERR_PARAMS,
               "params_check status %u", st);
    lc_cal_correct(img, raw, out);
    correct_reference(img, raw, ref);
    FUZZ_CHECK(memcmp(out, ref, sizeof out) == 0, "correct (%d %d %d) != reference (%d %d %d)", out[0], out[1], out[2],
               ref[0], ref[1], ref[2]);
    memcpy(out, raw, sizeof out);
    lc_cal_correct(img, out, out);
    FUZZ_CHECK(memcmp(out, ref, sizeof out) == 0, "in-place correct differs");

    sealed = *img;
    lc_cal_params_seal(&sealed);
    FUZZ_CHECK(lc_cal_params_checksum(&sealed) == sealed.checksum, "seal/checksum disagree");
    st = lc_cal_params_check(&sealed);
    if (params_valid(&sealed)) {
        FUZZ_CHECK(st == LC_CAL_OK, "valid sealed params refused (%u)", st);
    } else {
        FUZZ_CHECK(st == LC_CAL_ERR_VERSION || st == LC_CAL_ERR_PARAMS, "invalid sealed params gave %u", st);
    }
    if (st == LC_CAL_OK && img->checksum != sealed.checksum) {
        FUZZ_CHECK(lc_cal_params_check(img) == LC_CAL_ERR_CHECKSUM, "wrong checksum not refused");
    }
    free(img);

    /* min/max calibration */
    lc_cal_minmax_init(&mm);
    for (i = 0; i < n; i++) lc_cal_minmax_add(&mm, &samples[3 * i]);
    memset(&out_params, 0, sizeof out_params);
    check_finish(lc_cal_minmax_finish(&mm, axes, radius, &out_params), &out_params, "minmax_finish");

    /* ellipse calibration */
    lc_cal_ellipse_init(&el);
    for (i = 0; i < n; i++) {
        st = lc_cal_ellipse_add(&el, &samples[3 * i]);
        FUZZ_CHECK(st == LC_CAL_OK || st == LC_CAL_ERR_RANGE, "ellipse_add status %u", st);
    }
    memset(&out_params, 0, sizeof out_params);
    check_finish(lc_cal_ellipse_finish(&el, radius, &out_params), &out_params, "ellipse_finish");

    /* corrupted fit states: the input's last bytes as the state images (zero-padded),
       then one add and finish: defined behaviour, a documented status */
    {
        uint8_t image[sizeof(lc_cal_ellipse_t)];
        const size_t take = size < sizeof image ? size : sizeof image;
        lc_cal_ellipse_t *bad_el;
        lc_cal_minmax_t *bad_mm;
        memset(image, 0, sizeof image);
        memcpy(image, data + (size - take), take);
        bad_el = (lc_cal_ellipse_t *)fz_dup(image, sizeof(lc_cal_ellipse_t));
        bad_mm = (lc_cal_minmax_t *)fz_dup(image, sizeof(lc_cal_minmax_t));
        st = lc_cal_ellipse_add(bad_el, raw);
        FUZZ_CHECK(st == LC_CAL_OK || st == LC_CAL_ERR_RANGE, "corrupted ellipse_add status %u", st);
        memset(&out_params, 0, sizeof out_params);
        check_finish(lc_cal_ellipse_finish(bad_el, radius, &out_params), &out_params, "corrupted ellipse_finish");
        lc_cal_minmax_add(bad_mm, raw);
        memset(&out_params, 0, sizeof out_params);
        check_finish(lc_cal_minmax_finish(bad_mm, axes, radius, &out_params), &out_params, "corrupted minmax_finish");
        free(bad_el);
        free(bad_mm);
    }
    return 0;
}
