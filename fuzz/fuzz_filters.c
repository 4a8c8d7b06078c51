/* libFuzzer harness: the eight filter kernels.

   Input: byte 0 picks the kernel (% 8, order of KERNELS below, the same as
   tests/fuzz/test_fuzz.py), bytes 1..84 are an arbitrary state image (zero-padded when the
   input is shorter; the first sizeof(state) bytes are used), the rest are int16
   little-endian samples (at most MAX_SAMPLES).

   1. Corrupted state: the state image copied into the struct (a state from corrupted
      RAM), then process and step: must be free of UB and out-of-bounds accesses.
   2. Clean state: init, then process; outputs must equal the step-by-step run, the
      in-place run and, for every kernel but the IIR, a direct C reference of the
      header's definition (the IIR is compared with its Python oracle in
      tests/fuzz/test_fuzz.py). */
#include "fuzz_common.h"
#include "fuzz_bounds.h"

#include "lc_fir.h"
#include "lc_iir.h"
#include "lc_limit.h"
#include "lc_mean.h"
#include "lc_median.h"
#include "lc_median_average.h"
#include "lc_moving_average.h"
#include "lc_median_average_block.h"

#define STATE_REGION 84u
#define MAX_SAMPLES 512u
#define NKERNELS 8u

typedef void (*init_fn)(void *);
typedef int16_t (*step_fn)(void *, int16_t);
typedef void (*process_fn)(void *, const int16_t *, int16_t *, uint32_t);

typedef struct {
    const char *name;
    size_t size;
    init_fn init;
    step_fn step;
    process_fn process;
} kernel_t;

#define K(n) {#n, sizeof(lc_##n##_state_t), (init_fn)lc_##n##_init, (step_fn)lc_##n##_step, (process_fn)lc_##n##_process}
static const kernel_t KERNELS[NKERNELS] = {
    K(fir), K(iir), K(limit), K(median), K(mean), K(median_average), K(moving_average),
    K(median_average_block),
};

/* ---- C references of the headers' definitions (from the initial state) ---- */
static int16_t sat16(int64_t v) { return (int16_t)(v > 32767 ? 32767 : (v < -32768 ? -32768 : v)); }
/* nearest integer to total / count, ties toward +inf */
static int16_t div_round(int64_t total, int64_t count)
{
    int64_t num = 2 * total + count, den = 2 * count;
    int64_t q = num / den;
    if ((num % den != 0) && (num < 0)) q -= 1; /* floor */
    return sat16(q);
}
static int cmp16(const void *a, const void *b) { return (int)*(const int16_t *)a - (int)*(const int16_t *)b; }

static void reference(unsigned k, const int16_t *x, int16_t *y, size_t n)
{
    size_t i;
    if (k == 0u) {
        static const int32_t h[FB_FIR_TAPS] = FB_FIR_COEFFS;
        for (i = 0; i < n; i++) {
            int64_t acc = 0;
            size_t j;
            for (j = 0; j < FB_FIR_TAPS && j <= i; j++) acc += (int64_t)h[j] * x[i - j];
            acc += (int64_t)1 << (FB_FIR_SHIFT - 1);
            y[i] = sat16(acc >> FB_FIR_SHIFT); /* arithmetic shift = floor */
        }
    } else if (k == 2u) {
        int16_t last = 0;
        int rejects = 0, started = 0;
        for (i = 0; i < n; i++) {
            int d = x[i] - last;
            if (!started || (d < 0 ? -d : d) <= FB_LIMIT_THRESHOLD || rejects >= FB_LIMIT_MAX_REJECTS) {
                last = x[i]; rejects = 0; started = 1;
            } else {
                rejects++;
            }
            y[i] = last;
        }
    } else if (k == 4u) {
        int64_t total = 0;
        int count = 0, first_done = 0;
        int16_t held = 0;
        for (i = 0; i < n; i++) {
            total += x[i];
            count++;
            if (count == FB_MEAN_N) {
                held = div_round(total, FB_MEAN_N); total = 0; count = 0; first_done = 1;
            } else if (!first_done) {
                held = div_round(total, count);
            }
            y[i] = held;
        }
    } else if (k == 7u) {
        /* block median-average: at each block's end (and through the first block) the
           median-average of the block so far; held in between */
        int16_t win[64];
        int16_t held = 0;
        for (i = 0; i < n; i++) {
            size_t start = i - i % FB_MEDIAN_AVERAGE_BLOCK_N, m = i + 1 - start, j;
            int64_t s = 0;
            if (i < FB_MEDIAN_AVERAGE_BLOCK_N || m == FB_MEDIAN_AVERAGE_BLOCK_N) {
                memcpy(win, &x[start], m * sizeof(int16_t));
                qsort(win, m, sizeof(int16_t), cmp16);
                for (j = 0; j < m; j++) s += win[j];
                held = (m < 3) ? div_round(s, (int64_t)m) : div_round(s - win[0] - win[m - 1], (int64_t)m - 2);
            }
            y[i] = held;
        }
    } else {
        size_t w = (k == 3u) ? FB_MEDIAN_N : (k == 5u) ? FB_MEDIAN_AVERAGE_N : FB_MOVING_AVERAGE_N;
        int16_t win[64];
        for (i = 0; i < n; i++) {
            size_t m = (i + 1 < w) ? i + 1 : w, j;
            int64_t s = 0;
            memcpy(win, &x[i + 1 - m], m * sizeof(int16_t));
            qsort(win, m, sizeof(int16_t), cmp16);
            for (j = 0; j < m; j++) s += win[j];
            if (k == 6u) {
                y[i] = div_round(s, (int64_t)m);
            } else if (k == 3u) {
                y[i] = (m & 1u) ? win[m / 2] : div_round((int64_t)win[m / 2 - 1] + win[m / 2], 2);
            } else {
                y[i] = (m < 3) ? div_round(s, (int64_t)m) : div_round(s - win[0] - win[m - 1], (int64_t)m - 2);
            }
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t region[STATE_REGION];
    int16_t in[MAX_SAMPLES], out[MAX_SAMPLES], out2[MAX_SAMPLES], ref[MAX_SAMPLES];
    size_t n = 0, i;
    unsigned k;
    const kernel_t *kern;
    void *state;

    if (size < 1) return 0;
    k = data[0] % NKERNELS;
    kern = &KERNELS[k];
    memset(region, 0, sizeof region);
    memcpy(region, data + 1, (size - 1 < STATE_REGION) ? size - 1 : STATE_REGION);
    if (size > 1 + STATE_REGION) {
        n = (size - 1 - STATE_REGION) / 2;
        if (n > MAX_SAMPLES) n = MAX_SAMPLES;
        for (i = 0; i < n; i++) in[i] = fz_i16(data + 1 + STATE_REGION + 2 * i);
    }

    /* 1. corrupted state: defined behaviour only. FUZZ_SKIP_CORRUPTED_STATE is a
          diagnostic switch (never used by run.py or the tests) to fuzz part 2 alone. */
#ifndef FUZZ_SKIP_CORRUPTED_STATE
    state = fz_dup(region, kern->size);
    kern->process(state, in, out, (uint32_t)n);
    (void)kern->step(state, (int16_t)(n ? in[0] : 0));
    kern->process(state, in, in + 0, 0u);
    free(state);
#else
    (void)region;
#endif

    /* 2. clean state */
    state = malloc(kern->size);
    if (state == NULL) abort();
    kern->init(state);
    kern->process(state, in, out, (uint32_t)n);
    kern->init(state);
    for (i = 0; i < n; i++) {
        out2[i] = kern->step(state, in[i]);
        FUZZ_CHECK(out2[i] == out[i], "%s: step %d != process %d at %zu", kern->name, out2[i], out[i], i);
    }
    kern->init(state);
    memcpy(out2, in, n * sizeof(int16_t));
    kern->process(state, out2, out2, (uint32_t)n);
    FUZZ_CHECK(memcmp(out2, out, n * sizeof(int16_t)) == 0, "%s: in-place process differs", kern->name);
    free(state);

    if (k != 1u) {
        reference(k, in, ref, n);
        for (i = 0; i < n; i++) {
            FUZZ_CHECK(ref[i] == out[i], "%s: C %d != reference %d at sample %zu", kern->name, out[i], ref[i], i);
        }
    }
    return 0;
}
