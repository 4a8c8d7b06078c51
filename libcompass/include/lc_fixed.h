/*
 * Generated from compass.toml by compassgen 0.1.0 (spec SHA-256
 * f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa). Do not edit:
 * change the spec and regenerate.
 *
 * Fixed-point primitives shared by every libcompass kernel.
 *
 * No right shift of a negative value (implementation-defined in C99) is ever performed:
 * signed values are offset into unsigned arithmetic, shifted there and offset back.
 * Unsigned arithmetic wraps (defined) for arguments outside the documented ranges, so
 * every function is defined for every argument; the kernels only pass arguments whose
 * ranges the design has proven (see manifest.json).
 *
 * Portable to 16-bit int (AVR, MSP430): no expression relies on int having 32 bits. A
 * constant that is shifted or grows past 16 bits carries its type, (uint32_t)1u << n
 * and not 1u << n (unsigned int is 16 bits there, and 1u << 16 is undefined), and every
 * product of int16 values is formed in int32_t.
 */
#ifndef LC_FIXED_H
#define LC_FIXED_H

#include <stdint.h>

/* The generator and the spec this library was generated from (manifest.json says the
 * same): firmware can log or check them, e.g. against the spec in its repository. */
#define LC_GENERATOR_VERSION "0.1.0"
/* SHA-256 of the canonical spec (manifest.json "spec", JSON with sorted keys, no spaces). */
#define LC_SPEC_SHA256 "f0e56615c3cea763271ed7ade892cd1771c0ed13aedc077a4d3131e3bb7b42fa"

/* The same as strings, e.g. for a firmware's version report. */
static inline const char *lc_generator_version(void)
{
    return LC_GENERATOR_VERSION;
}

static inline const char *lc_spec_sha256(void)
{
    return LC_SPEC_SHA256;
}

/* Constant tables are declared `static const LC_ROM`: in program memory where that is a
   separate address space (AVR, avr-gcc in GNU C mode: the __flash named address space,
   read with LPM; in strict C99 (__STRICT_ANSI__) __flash is no keyword, and the tables
   are copied to SRAM at start-up like any const data). Empty everywhere else. */
#if defined(__AVR__) && defined(__FLASH) && !defined(__STRICT_ANSI__)
#define LC_ROM __flash
#else
#define LC_ROM
#endif
/* Clamp to the int16_t range [-32768, 32767]. Arm cores with SSAT (__ARM_FEATURE_SAT:
   ARMv7-M and later), GCC and Clang: one SSAT in inline assembly (MISRA C:2012 Rule 1.2,
   a language extension); every other core and compiler: two comparisons, the same values. */
static inline int16_t lc_sat16(int32_t value)
{
#if defined(__GNUC__) && defined(__ARM_FEATURE_SAT)
    int32_t saturated = value;
    __asm__("ssat %0, #16, %0" : "+r"(saturated));
    return (int16_t)saturated;
#else
    int16_t result;
    if (value > (int32_t)INT16_MAX) {
        result = INT16_MAX;
    } else if (value < (int32_t)INT16_MIN) {
        result = (int16_t)INT16_MIN;  /* cast: an int expression where int has 16 bits (MISRA 10.3) */
    } else {
        result = (int16_t)value;
    }
    return result;
#endif
}

/*
 * floor((acc + 2^(shift-1)) / 2^shift): round to nearest, ties toward +infinity.
 * shift: 1..30. Exact when |acc + 2^(shift-1)| < 2^31; wraps (defined) otherwise.
 */
static inline int32_t lc_round_shift(int32_t acc, uint32_t shift)
{
    const uint32_t biased = ((uint32_t)acc + 0x80000000u) + ((uint32_t)1u << (shift - 1u));
    const uint32_t shifted = biased >> shift;
    const uint32_t offset = (uint32_t)1u << (31u - shift);
    return (int32_t)shifted - (int32_t)offset;
}

/*
 * The same in 64 bits: floor((value + 2^(shift-1)) / 2^shift), shift 1..62, in unsigned
 * arithmetic (no shift of a negative value). Exact when |value + 2^(shift-1)| < 2^63.
 */
static inline int64_t lc_round_shift64(int64_t value, uint32_t shift)
{
    const uint32_t half_bit = shift - 1U;      /* named: MISRA 10.7 (no 32-bit composite as a */
    const uint32_t offset_bit = 63U - shift;   /* 64-bit shift count) */
    const uint64_t biased = ((uint64_t)value + 0x8000000000000000U) + (1ULL << half_bit);
    const uint64_t shifted = biased >> shift;
    const uint64_t offset = 1ULL << offset_bit;
    return (int64_t)shifted - (int64_t)offset;
}

/*
 * acc / 2^shift truncated toward zero (magnitude truncation). shift: 1..30.
 * Exact for every acc, INT32_MIN included.
 */
static inline int32_t lc_shift_toward_zero(int32_t acc, uint32_t shift)
{
    int32_t result;
    if (acc < 0) {
        const uint32_t magnitude = (0u - (uint32_t)acc) >> shift;
        result = -(int32_t)magnitude;
    } else {
        const uint32_t magnitude = (uint32_t)acc >> shift;
        result = (int32_t)magnitude;
    }
    return result;
}

/*
 * Nearest integer to sum / count, ties toward +infinity, for sum of count int16 values
 * (|sum| <= 32768 * count) and count 1..32767. Computed on sum + 32768 * count >= 0 in
 * unsigned arithmetic; the result is a mean of int16 values, so it fits int16.
 */
static inline int16_t lc_mean_round(int32_t sum, uint32_t count)
{
    const uint32_t offset_sum = (uint32_t)sum + (32768u * count);
    const uint32_t twice = (2u * offset_sum) + count;
    const uint32_t quotient = twice / (2u * count);
    return lc_sat16((int32_t)quotient - 32768);
}

/* |v| as uint32_t, for every v: INT32_MIN gives 2^31 (unsigned negation, no overflow). */
static inline uint32_t lc_magnitude32(int32_t v)
{
    uint32_t m;
    if (v < 0) {
        m = 0u - (uint32_t)v;
    } else {
        m = (uint32_t)v;
    }
    return m;
}

/* |v| as uint64_t, for every v: INT64_MIN gives 2^63 (unsigned negation, no overflow). */
static inline uint64_t lc_magnitude64(int64_t v)
{
    uint64_t m;
    if (v < 0) {
        m = 0ULL - (uint64_t)v;
    } else {
        m = (uint64_t)v;
    }
    return m;
}

/* The int64_t whose two's-complement bits are v, for every v: no out-of-range conversion
   (implementation-defined, C99 6.3.1.3); compilers emit no instruction for it. */
static inline int64_t lc_as_int64(uint64_t v)
{
    int64_t r;
    if (v > 0x7FFFFFFFFFFFFFFFULL) {
        const uint64_t complement = ~v;
        r = -(int64_t)complement - 1;
    } else {
        r = (int64_t)v;
    }
    return r;
}

/* Significant bits of v: 0 for v = 0, else floor(log2(v)) + 1 (1..32). Arm cores with
   CLZ (__ARM_FEATURE_CLZ: ARMv7-M and later), GCC and Clang: 32 - CLZ(v), one instruction
   in inline assembly (MISRA C:2012 Rule 1.2, a language extension; CLZ(0) = 32); every
   other core and compiler: a binary search, the same values. */
static inline uint32_t lc_bit_length32(uint32_t v)
{
#if defined(__GNUC__) && defined(__ARM_FEATURE_CLZ)
    uint32_t zeros = v;
    __asm__("clz %0, %0" : "+r"(zeros));
    return 32u - zeros;
#else
    uint32_t n = 0u;
    uint32_t rest = v;
    if (rest > 0xFFFFu) {
        n = n + 16u;
        rest = rest >> 16u;
    }
    if (rest > 0xFFu) {
        n = n + 8u;
        rest = rest >> 8u;
    }
    if (rest > 0xFu) {
        n = n + 4u;
        rest = rest >> 4u;
    }
    if (rest > 0x3u) {
        n = n + 2u;
        rest = rest >> 2u;
    }
    if (rest > 0x1u) {
        n = n + 1u;
        rest = rest >> 1u;
    }
    return n + rest;
#endif
}

/* Significant bits of v: 0 for v = 0, else floor(log2(v)) + 1 (1..64). */
static inline uint32_t lc_bit_length64(uint64_t v)
{
    const uint32_t high = (uint32_t)(v >> 32u);
    uint32_t n;
    if (high != 0u) {
        n = 32u + lc_bit_length32(high);
    } else {
        n = lc_bit_length32((uint32_t)v);
    }
    return n;
}

/*
 * round(sqrt(v)) for every uint32_t v (result 0..65536), |result - sqrt(v)| <= 1/2.
 * Newton's iteration from a linear seed: v = u 4^e (1 <= u < 4), x0 = 2^e (2901 + 1450 u)
 * / 4096 + 1, the line closest to sqrt(u) on [1, 4] that stays above it (within 6.3 %),
 * so two steps (rounding up: x never reaches 0, no division by zero) leave x within one of
 * floor(sqrt(v)); then one correction to floor(sqrt(v)) and the rounding. Equal to
 * round(sqrt(v)) for all 2^32 inputs (compassgen sweep sqrt; a slice in the test suite).
 * This version is for cores with a hardware divide (spec target.hardware_divide): there
 * two UDIVs cost less than the 16-step bit-by-bit loop the generator emits for cores
 * without one.
 */
static inline uint32_t lc_sqrt_round32(uint32_t v)
{
    uint32_t root = 0u;
    if (v != 0u) {
        const uint32_t e = (lc_bit_length32(v) - 1u) >> 1u;
        /* (2901 << e) < 2^27 and 1450 (v >> e) < 2^28: the sum fits */
        uint32_t x = ((((uint32_t)2901u << e) + (1450u * (v >> e))) >> 12u) + 1u;
        uint32_t i;
        for (i = 0u; i < 2u; i++) {
            x = ((x + (v / x)) + 1u) >> 1u;
        }
        if (x > 65535u) {
            x = 65535u;
        }
        if ((x * x) > v) {
            x = x - 1u;
        }
        /* x = floor(sqrt(v)); sqrt(v) >= x + 1/2 iff v - x^2 > x */
        if ((v - (x * x)) > x) {
            x = x + 1u;
        }
        root = x;
    }
    return root;
}

#endif /* LC_FIXED_H */
