/* libFuzzer harness: lc_setreset from init, or from an arbitrary state.

   Input: byte 0: bit 0 set -> bytes [1, 17) are an lc_setreset_state_t image (any
   content: a corrupted state), else the state comes from lc_setreset_init; then records
   of 13 bytes: a kind byte (even: a pulse pair, odd: a sample with polarity = kind >> 1)
   and six int16 LE (set xyz + reset xyz, or raw xyz + unused).

   Checks: split gives field + offset == set, |2 field - (set - reset)| <= 1 with field
   toward zero, offset between set and reset; update returns split's field and leaves
   every estimate within [-2^29, 2^29] and, from init, between the smallest and largest
   pair offset (Q14) seen; correct equals the double formula rounded half up (within 1
   count where it saturates it is exactly +-32767/-32768); offset is the rounded estimate. */
#include <math.h>

#include "fuzz_common.h"
#include "lc_setreset.h"

#define LIMIT 536870912L

static void check_split(const int16_t s[3], const int16_t r[3])
{
    int16_t field[3], offset[3];
    int j;
    lc_setreset_split(s, r, field, offset);
    for (j = 0; j < 3; j++) {
        const long d = (long)s[j] - (long)r[j];
        const long twice = 2L * field[j];
        FUZZ_CHECK((long)field[j] + (long)offset[j] == (long)s[j], "field + offset != set on axis %d", j);
        FUZZ_CHECK(labs(twice - d) <= 1 && labs(twice) <= labs(d), "field %d not trunc(d/2) for d %ld", field[j], d);
        FUZZ_CHECK((offset[j] >= s[j] && offset[j] <= r[j]) || (offset[j] <= s[j] && offset[j] >= r[j]),
                   "offset %d not between %d and %d", offset[j], s[j], r[j]);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lc_setreset_state_t st;
    long lo[3], hi[3];
    size_t i, start = 1;
    int from_init, j;
    if (size < 1) return 0;
    from_init = (data[0] & 1u) == 0u;
    lc_setreset_init(&st);
    if (!from_init) {
        uint8_t region[sizeof st];
        memset(region, 0, sizeof region);
        memcpy(region, data + 1, size - 1 < sizeof region ? size - 1 : sizeof region);
        memcpy(&st, region, sizeof st);
        start = 1 + sizeof st;
    }
    for (j = 0; j < 3; j++) {
        lo[j] = LIMIT;
        hi[j] = -LIMIT;
    }
    for (i = start; i + 13 <= size; i += 13) {
        int16_t a[3], b[3], out[3], field[3], offset[3];
        for (j = 0; j < 3; j++) {
            a[j] = fz_i16(data + i + 1 + 2 * j);
            b[j] = fz_i16(data + i + 7 + 2 * j);
        }
        if ((data[i] & 1u) == 0u) {
            check_split(a, b);
            lc_setreset_split(a, b, field, offset);
            lc_setreset_update(&st, a, b, out);
            FUZZ_CHECK(memcmp(out, field, sizeof out) == 0, "update's field differs from split");
            for (j = 0; j < 3; j++) {
                const long pair = ((long)a[j] + (long)b[j]) * 8192L;
                if (pair < lo[j]) lo[j] = pair;
                if (pair > hi[j]) hi[j] = pair;
                FUZZ_CHECK(st.offset[j] >= -LIMIT && st.offset[j] <= LIMIT, "estimate %ld out of range", (long)st.offset[j]);
                if (from_init) FUZZ_CHECK(st.offset[j] >= lo[j] && st.offset[j] <= hi[j], "estimate outside the pairs' hull");
            }
        } else {
            const uint8_t polarity = (uint8_t)(data[i] >> 1);
            int16_t est[3];
            lc_setreset_correct(&st, a, polarity, out);
            lc_setreset_offset(&st, est);
            for (j = 0; j < 3; j++) {
                long e = st.offset[j] > LIMIT ? LIMIT : (st.offset[j] < -LIMIT ? -LIMIT : st.offset[j]);
                double exact = ((double)a[j] * 16384.0 - (double)e) / 16384.0;
                double want;
                if ((polarity & 1u) != 0u) exact = -exact;     /* bit 0: LC_SETRESET_RESET */
                want = floor(exact + 0.5);
                if (want > 32767.0) want = 32767.0;
                if (want < -32768.0) want = -32768.0;
                FUZZ_CHECK((double)out[j] == want, "correct %d != %f", out[j], want);
                FUZZ_CHECK((double)est[j] == fmin(32767.0, floor((double)e / 16384.0 + 0.5)), "offset %d", est[j]);
            }
        }
    }
    return 0;
}
