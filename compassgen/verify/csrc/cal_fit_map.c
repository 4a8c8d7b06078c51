/* Verification harness: the library under test's lc_cal_fit.c included whole, so that its static
 * lc_cal_fit_map (the conic -> params step of the ellipse fit) can be called with conics
 * no set of int16 samples is steered onto (compassgen/verify/cal_fit_map.py). */
#include "lc_cal_fit.c"

/* out: version, shift, method, offset[3], matrix[9], checksum (16 values). */
int lc_test_fit_map(const int64_t conic[5], const int32_t box[6], int64_t zrange, int64_t sum_z, uint32_t count,
                    int32_t z_offset, uint32_t radius, int64_t out[16])
{
    lc_cal_ellipse_t state = { 0 };
    lc_cal_params_t params = { 0 };
    lc_cal_status_t status;
    uint32_t i;
    state.sum_z = sum_z;
    state.count = count;
    state.z_offset = z_offset;
    status = lc_cal_fit_map(conic, box, zrange, &state, (uint16_t)radius, &params);
    out[0] = params.version;
    out[1] = params.shift;
    out[2] = params.method;
    for (i = 0u; i < 3u; i++) {
        out[3u + i] = params.offset[i];
    }
    for (i = 0u; i < 9u; i++) {
        out[6u + i] = params.matrix[i];
    }
    out[15] = params.checksum;
    return (int)status;
}
