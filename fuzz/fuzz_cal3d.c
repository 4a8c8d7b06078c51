/* libFuzzer harness: lc_cal3d (the incremental 3-D fits) and lc_cal3d_online.

   Input layout: [0] the model argument (4, 7, 10 by value % 3, or the byte itself when
   >= 0x80: out-of-range arguments must be refused cleanly), [1, 3) the radius (uint16 LE),
   [3, 5) max_step (uint16 LE), then xyz samples (6 bytes each). Short inputs are
   zero-padded.

   Checks: add accepts every sample (OK); finish returns a documented status, writes
   *params only on OK, and what it writes passes lc_cal_params_check, with a report whose
   bins match its count; the online mode, refitted whenever add says a refit is due, always
   holds parameters that pass the check, adopts only lower errors and moves by at most
   max_step when it has one; the same calls on states whose bytes are the input's last ones
   (corrupted RAM) are free of undefined behaviour (ASan, UBSan) and return documented
   statuses. */
#include "fuzz_common.h"
#include "lc_cal3d.h"
#include "fuzz_cal_check.h"

#define HEAD 5u
#define MAX_SAMPLES 4096u

static void check_finish(lc_cal_status_t st, const lc_cal_params_t *p, const lc_cal3d_report_t *r, const char *what)
{
    uint32_t bits = 0u, v = r->covered;
    FUZZ_CHECK(st <= LC_CAL_ERR_PLANE && st != LC_CAL_ERR_VERSION && st != LC_CAL_ERR_CHECKSUM && st != LC_CAL_ERR_PLANE,
               "%s: status %u", what, st);
    while (v != 0u) {
        bits += v & 1u;
        v >>= 1u;
    }
    FUZZ_CHECK(bits == r->directions && r->directions <= LC_CAL3D_DIRECTIONS, "%s: report bins", what);
    check_params_written(st, p, what);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const uint8_t models[3] = { LC_CAL3D_SPHERE, LC_CAL3D_ELLIPSOID7, LC_CAL3D_ELLIPSOID10 };
    uint8_t head[HEAD];
    int16_t samples[3 * MAX_SAMPLES];
    lc_cal3d_t sums;
    lc_cal3d_report_t report;
    lc_cal3d_online_t online;
    lc_cal3d_online_report_t online_report;
    lc_cal_params_t out;
    size_t n = 0, i;
    uint16_t radius, max_step;
    uint8_t model;
    lc_cal_status_t st;

    memset(head, 0, sizeof head);
    memcpy(head, data, size < HEAD ? size : HEAD);
    model = (head[0] >= 0x80u) ? head[0] : models[head[0] % 3u];
    radius = (uint16_t)(head[1] | (head[2] << 8));
    max_step = (uint16_t)(head[3] | (head[4] << 8));
    if (size > HEAD) {
        n = (size - HEAD) / 6;
        if (n > MAX_SAMPLES) n = MAX_SAMPLES;
        for (i = 0; i < 3 * n; i++) samples[i] = fz_i16(data + HEAD + 2 * i);
    }

    /* the incremental fit */
    lc_cal3d_init(&sums);
    for (i = 0; i < n; i++) {
        st = lc_cal3d_add(&sums, &samples[3 * i]);
        FUZZ_CHECK(st == LC_CAL_OK, "add status %u", st);
    }
    memset(&out, 0, sizeof out);
    check_finish(lc_cal3d_finish(&sums, model, radius, &out, &report), &out, &report, "finish");

    /* the online mode */
    st = lc_cal3d_online_init(&online, radius, max_step, model);
    if (st == LC_CAL_OK) {
        for (i = 0; i < n; i++) {
            if (lc_cal3d_online_add(&online, &samples[3 * i]) != 0u) {
                const int was_calibrated = online.calibrated != 0u;
                st = lc_cal3d_online_refit(&online, &online_report);
                FUZZ_CHECK(st == online_report.status, "refit status %u vs report %u", st, online_report.status);
                FUZZ_CHECK(lc_cal_params_check(&online.params) == LC_CAL_OK, "online params fail the check");
                if (online_report.adopted != 0u && was_calibrated) {
                    FUZZ_CHECK(online_report.error_after < online_report.error_before, "adopted a higher error");
                    FUZZ_CHECK(max_step == 0u || online_report.change <= max_step, "moved %u > max_step %u",
                               online_report.change, max_step);
                }
            }
        }
    } else {
        FUZZ_CHECK(st == LC_CAL_ERR_PARAMS, "online_init status %u", st);
    }

    /* corrupted states: the input's last bytes as the state images (zero-padded) */
    {
        uint8_t image[sizeof(lc_cal3d_t) + sizeof(lc_cal3d_online_t)];
        const size_t take = size < sizeof image ? size : sizeof image;
        lc_cal3d_t *bad_sums;
        lc_cal3d_online_t *bad_online;
        int16_t raw[3] = { 0, 0, 0 };
        memset(image, 0, sizeof image);
        memcpy(image, data + (size - take), take);
        if (n > 0) memcpy(raw, samples, sizeof raw);
        bad_sums = (lc_cal3d_t *)fz_dup(image, sizeof(lc_cal3d_t));
        bad_online = (lc_cal3d_online_t *)fz_dup(image + sizeof(lc_cal3d_t), sizeof(lc_cal3d_online_t));
        (void)lc_cal3d_add(bad_sums, raw);
        memset(&out, 0, sizeof out);
        check_finish(lc_cal3d_finish(bad_sums, model, radius, &out, &report), &out, &report, "corrupted finish");
        (void)lc_cal3d_online_add(bad_online, raw);
        (void)lc_cal3d_online_due(bad_online);
        st = lc_cal3d_online_refit(bad_online, &online_report);
        FUZZ_CHECK(st <= LC_CAL_ERR_COVERAGE, "corrupted refit status %u", st);
        free(bad_sums);
        free(bad_online);
    }
    return 0;
}
