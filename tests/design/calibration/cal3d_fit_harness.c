/* lc_cal3d.c of the library under test with its least-squares solve replaced by
   coefficients the test sets (per basis size), so that the steps after the solve (range
   guards, adjugate, centre, k, Newton-Schulz, gains, offsets, coverage, fit error) can be
   driven exactly onto their limits. tests/design/calibration/test_cal3d_limits.py. */
#define lc_cal_num_solve harness_solve
#include "lc_cal3d.c"

static lc_cal_status_t harness_status[11];
static int64_t harness_coef[11][9];
static int64_t harness_pivot[11];
static int32_t harness_expo[11];

void harness_set(uint32_t size, lc_cal_status_t status, const int64_t coef[9], int64_t pivot, int32_t expo)
{
    uint32_t i;
    harness_status[size] = status;
    for (i = 0u; i < 9u; i++) {
        harness_coef[size][i] = coef[i];
    }
    harness_pivot[size] = pivot;
    harness_expo[size] = expo;
}

lc_cal_status_t harness_solve(const lc_cal_wide_t *moment, uint32_t nvar, const int64_t centre[3],
                              const lc_cal_basis_t *basis, uint32_t size, int64_t *coef, int64_t *pivot,
                              int32_t *expo_last)
{
    uint32_t i;
    (void)moment;
    (void)nvar;
    (void)centre;
    (void)basis;
    for (i = 0u; i + 1u < size; i++) {
        coef[i] = harness_coef[size][i];
    }
    *pivot = harness_pivot[size];
    *expo_last = harness_expo[size];
    return harness_status[size];
}
