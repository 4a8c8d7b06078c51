/* Frama-C/Eva models of the ACLE intrinsics the Cortex-M4 (DSP extension) path of lc_fir.c
   uses, for the analysis only (proof/run.py, kernel lc_fir_dsp): each computes what the
   instruction does (Arm ARM v7-M, A7.7): SMLAD, SMLADX, SMLABB and SMLABT add their
   16 x 16-bit products to the accumulator modulo 2^32 (the Q flag they set is not
   modelled: the kernel never reads it); USAT clamps to 0 .. 2^n - 1. Written in unsigned
   arithmetic, so the models themselves are free of undefined behaviour. */
#ifndef LC_PROOF_ARM_ACLE_H
#define LC_PROOF_ARM_ACLE_H

#include <stdint.h>

/* A uint32 bit pattern as the int32 register value (two's complement). */
static inline int32_t lc_proof_as_int32(uint32_t v)
{
    int32_t r;
    if (v > 0x7FFFFFFFu) {
        r = -(int32_t)(~v) - 1;
    } else {
        r = (int32_t)v;
    }
    return r;
}

/* Signed bottom and top halfwords of a register. */
static inline int32_t lc_proof_bottom(int32_t w)
{
    const uint32_t u = (uint32_t)w & 0xFFFFu;
    return (u > 32767u) ? ((int32_t)u - 65536) : (int32_t)u;
}

static inline int32_t lc_proof_top(int32_t w)
{
    const uint32_t u = ((uint32_t)w >> 16u) & 0xFFFFu;
    return (u > 32767u) ? ((int32_t)u - 65536) : (int32_t)u;
}

/* acc + p + q modulo 2^32; each product of two int16 fits int32 (at most 2^30). */
static inline int32_t lc_proof_add2(int32_t acc, int32_t p, int32_t q)
{
    return lc_proof_as_int32(((uint32_t)acc + (uint32_t)p) + (uint32_t)q);
}

static inline int32_t __smlad(int32_t x, int32_t y, int32_t acc)
{
    return lc_proof_add2(acc, lc_proof_bottom(x) * lc_proof_bottom(y), lc_proof_top(x) * lc_proof_top(y));
}

static inline int32_t __smladx(int32_t x, int32_t y, int32_t acc)
{
    return lc_proof_add2(acc, lc_proof_bottom(x) * lc_proof_top(y), lc_proof_top(x) * lc_proof_bottom(y));
}

static inline int32_t __smlabb(int32_t x, int32_t y, int32_t acc)
{
    return lc_proof_add2(acc, lc_proof_bottom(x) * lc_proof_bottom(y), 0);
}

static inline int32_t __smlabt(int32_t x, int32_t y, int32_t acc)
{
    return lc_proof_add2(acc, lc_proof_bottom(x) * lc_proof_top(y), 0);
}

static inline uint32_t __usat(int32_t x, uint32_t n)
{
    const int32_t top = (int32_t)((1u << n) - 1u);
    uint32_t r;
    if (x < 0) {
        r = 0u;
    } else if (x > top) {
        r = (uint32_t)top;
    } else {
        r = (uint32_t)x;
    }
    return r;
}

#endif
