/* The check every calibration harness makes of a finish: *params written only on OK, and
   what it writes passes lc_cal_params_check. (Include after fuzz_common.h and lc_cal.h.) */
#ifndef FUZZ_CAL_CHECK_H
#define FUZZ_CAL_CHECK_H

static void check_params_written(lc_cal_status_t st, const lc_cal_params_t *p, const char *what)
{
    static const uint8_t sentinel[sizeof(lc_cal_params_t)] = {0};
    if (st == LC_CAL_OK) {
        FUZZ_CHECK(lc_cal_params_check(p) == LC_CAL_OK, "%s: OK but params fail the check (%u)", what,
                   lc_cal_params_check(p));
    } else {
        FUZZ_CHECK(memcmp(p, sentinel, sizeof *p) == 0, "%s: status %u but params written", what, st);
    }
}

#endif
