/* Eva driver for lc_wmm_table: every int32 latitude and longitude, the block function and
   the validity check on every date. */
#include "__fc_builtin.h"
#include "lc_wmm_table.h"

int main(void)
{
    int32_t lat[2];
    int32_t lon[2];
    lc_wmm_table_t out[2];
    uint32_t k;
    uint32_t n;
    volatile uint8_t sink;
    for (k = 0u; k < 2u; k++) {
        lat[k] = Frama_C_int_interval(-2147483647 - 1, 2147483647);
        lon[k] = Frama_C_int_interval(-2147483647 - 1, 2147483647);
    }
    sink = lc_wmm_table_lookup(lat[0], lon[0], &out[0]);
    n = Frama_C_unsigned_int_interval(0u, 2u);
    lc_wmm_table_process(lat, lon, out, n);
    sink = lc_wmm_table_valid_on(Frama_C_unsigned_int_interval(0u, 4294967295u));
    (void)sink;
    return 0;
}
