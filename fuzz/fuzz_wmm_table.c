/* libFuzzer harness: lc_wmm_table_lookup on arbitrary int32 positions.

   Input: pairs (latitude, longitude) of int32 LE, degrees * 1e7.

   Checks: the status is OK exactly for latitudes in [-90, 90] deg whose millidegree lies
   within the table's edges and longitudes in [-180, 180] deg; OUTSIDE leaves every output
   0; inclination in [-16384, 16384], intensity <= 2 * 65535 nT, error <= 255 * 5 cdeg;
   +180 deg and -180 deg give the same result; lc_wmm_table_process equals the lookups;
   lc_wmm_table_valid_on agrees with its macros. */
#include "fuzz_common.h"
#include "lc_wmm_table.h"

#define MAX_POINTS 64u

static int same(const lc_wmm_table_t *a, const lc_wmm_table_t *b)
{
    return a->declination == b->declination && a->inclination == b->inclination && a->field_nt == b->field_nt &&
           a->error_cdeg == b->error_cdeg && a->status == b->status;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int32_t lat[MAX_POINTS], lon[MAX_POINTS];
    static lc_wmm_table_t outs[MAX_POINTS], outs2[MAX_POINTS];
    size_t n = size / 8, i;
    if (n > MAX_POINTS) n = MAX_POINTS;
    for (i = 0; i < n; i++) {
        lc_wmm_table_t o, east, west;
        int inside;
        uint8_t st;
        lat[i] = fz_i32(data + 8 * i);
        lon[i] = fz_i32(data + 8 * i + 4);
        st = lc_wmm_table_lookup(lat[i], lon[i], &o);
        inside = lat[i] >= -900000000 && lat[i] <= 900000000 && lon[i] >= -1800000000 && lon[i] <= 1800000000;
        if (inside) {
            int64_t mdeg = ((int64_t)lat[i] + 900000000) / 10000 - 90000;
            inside = mdeg >= LC_WMM_TABLE_SOUTH_MDEG && mdeg <= LC_WMM_TABLE_NORTH_MDEG;
        }
        FUZZ_CHECK(st == o.status, "returned %u, out %u", st, o.status);
        FUZZ_CHECK((st == LC_WMM_TABLE_OK) == inside, "status %u at (%d, %d)", st, lat[i], lon[i]);
        if (st != LC_WMM_TABLE_OK) {
            FUZZ_CHECK(o.declination == 0 && o.inclination == 0 && o.field_nt == 0 && o.error_cdeg == 0,
                       "outputs not 0 outside");
        }
        FUZZ_CHECK(o.inclination >= -16384 && o.inclination <= 16384, "inclination %d", o.inclination);
        FUZZ_CHECK(o.field_nt <= 131070u && o.error_cdeg <= 1275u, "field %u error %u", o.field_nt, o.error_cdeg);
        (void)lc_wmm_table_lookup(lat[i], 1800000000, &east);
        (void)lc_wmm_table_lookup(lat[i], -1800000000, &west);
        FUZZ_CHECK(same(&east, &west), "180 E != 180 W at latitude %d", lat[i]);
        outs[i] = o;
    }
    if (n > 0) {
        lc_wmm_table_process(lat, lon, outs2, (uint32_t)n);
        for (i = 0; i < n; i++) FUZZ_CHECK(same(&outs[i], &outs2[i]), "process != lookup at %zu", i);
        FUZZ_CHECK(lc_wmm_table_valid_on((uint32_t)lat[0]) ==
                       ((uint32_t)lat[0] >= LC_WMM_TABLE_VALID_FROM_MILLIYEARS &&
                        (uint32_t)lat[0] <= LC_WMM_TABLE_VALID_UNTIL_MILLIYEARS),
                   "valid_on(%u)", (uint32_t)lat[0]);
    }
    return 0;
}
