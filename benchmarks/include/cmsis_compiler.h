/*
 * cmsis_compiler.h -- a minimal stand-in for the CMSIS-Core header of the same name,
 * written for libcompass-gen's benchmark (our own code, not ARM's).
 *
 * CMSIS-DSP (the `cmsisdsp` sdist on PyPI) includes "cmsis_compiler.h" from
 * arm_math_types.h when it is cross-compiled, but ships no CMSIS-Core. Its DSP path
 * needs only a handful of macros and intrinsics, provided here for arm-none-eabi-gcc:
 *
 *   - attribute macros: __STATIC_FORCEINLINE, __STATIC_INLINE, __INLINE, __ALIGNED, __WEAK,
 *     __PACKED, __ASM
 *   - every core: __SSAT, __USAT, __CLZ (single instructions on ARMv7-M, Cortex-M3/M4;
 *     on ARMv6-M, Cortex-M0+, which has none of them, the C of CMSIS-Core's cmsis_gcc.h
 *     for that architecture: compare-and-clamp saturation, __builtin_clz)
 *   - DSP extension only (ARMv7E-M, __ARM_FEATURE_DSP, i.e. Cortex-M4): __PKHBT, __PKHTB,
 *     __QADD16, __QSUB16, __QADD, __QSUB, __SMLAD, __SMLADX, __SMLALD, __SMLALDX,
 *     __SMUAD, __SMUADX, __SMUSD, __SMUSDX, __SMLSDX, __SXTB16, __SMMLA.
 *     Without __ARM_FEATURE_DSP CMSIS-DSP's Include/dsp/none.h supplies C versions.
 *
 * Each one is the single instruction of the same name (ACLE intrinsics of arm_acle.h
 * where ACLE has one, inline assembly otherwise), so the compiled CMSIS-DSP code is what
 * a CMSIS-Core build would produce.
 */
#ifndef LCB_CMSIS_COMPILER_H
#define LCB_CMSIS_COMPILER_H

#include <stdint.h>

#if !defined(__GNUC__)
#error "benchmarks/include/cmsis_compiler.h supports arm-none-eabi-gcc only"
#endif

#define __ASM                   __asm volatile
#define __INLINE                inline
#define __STATIC_INLINE         static inline
#define __STATIC_FORCEINLINE    __attribute__((always_inline)) static inline
#define __ALIGNED(x)            __attribute__((aligned(x)))
#define __WEAK                  __attribute__((weak))
#define __PACKED                __attribute__((packed, aligned(1)))
#define __NO_RETURN             __attribute__((__noreturn__))
#define __USED                  __attribute__((used))

#if defined(__ARM_ARCH_6M__)
/* ARMv6-M: no SSAT/USAT/CLZ instructions; CMSIS-Core's C versions for this architecture. */
__STATIC_FORCEINLINE int32_t __SSAT(int32_t val, uint32_t sat)
{
  if ((sat >= 1U) && (sat <= 32U)) {
    const int32_t max = (int32_t)((1U << (sat - 1U)) - 1U);
    const int32_t min = -1 - max;
    if (val > max) { return max; }
    if (val < min) { return min; }
  }
  return val;
}

__STATIC_FORCEINLINE uint32_t __USAT(int32_t val, uint32_t sat)
{
  if (sat <= 31U) {
    const uint32_t max = ((1U << sat) - 1U);
    if (val > (int32_t)max) { return max; }
    if (val < 0) { return 0U; }
  }
  return (uint32_t)val;
}

__STATIC_FORCEINLINE uint8_t __CLZ(uint32_t value)
{
  return (value == 0U) ? 32U : (uint8_t)__builtin_clz(value);
}
#else
/* Saturate a signed value to sat bits (1..32); sat must be a constant. */
#define __SSAT(ARG1, ARG2) \
  __extension__ ({ int32_t lcb_res_, lcb_in_ = (int32_t)(ARG1); \
     __asm ("ssat %0, %1, %2" : "=r" (lcb_res_) : "I" (ARG2), "r" (lcb_in_) : "cc"); \
     lcb_res_; })

/* Saturate a signed value to an unsigned sat-bit range (0..31); sat must be a constant. */
#define __USAT(ARG1, ARG2) \
  __extension__ ({ uint32_t lcb_res_; int32_t lcb_in_ = (int32_t)(ARG1); \
     __asm ("usat %0, %1, %2" : "=r" (lcb_res_) : "I" (ARG2), "r" (lcb_in_) : "cc"); \
     lcb_res_; })

/* Count leading zeros (32 for 0, as the CLZ instruction). */
__STATIC_FORCEINLINE uint8_t __CLZ(uint32_t value)
{
  uint32_t result;
  __asm ("clz %0, %1" : "=r" (result) : "r" (value));
  return (uint8_t)result;
}
#endif /* __ARM_ARCH_6M__ */

#if defined(__ARM_FEATURE_DSP) && (__ARM_FEATURE_DSP == 1)
#include <arm_acle.h>

/* Pack halfwords: bottom of ARG1, top of (ARG2 << ARG3); ARG3 must be a constant. */
#define __PKHBT(ARG1, ARG2, ARG3) \
  __extension__ ({ uint32_t lcb_res_, lcb_a_ = (uint32_t)(ARG1), lcb_b_ = (uint32_t)(ARG2); \
     __asm ("pkhbt %0, %1, %2, lsl %3" : "=r" (lcb_res_) : "r" (lcb_a_), "r" (lcb_b_), "I" (ARG3)); \
     lcb_res_; })

/* Pack halfwords: top of ARG1, bottom of (ARG2 >> ARG3) (arithmetic); ARG3 constant. */
#define __PKHTB(ARG1, ARG2, ARG3) \
  __extension__ ({ uint32_t lcb_res_, lcb_a_ = (uint32_t)(ARG1), lcb_b_ = (uint32_t)(ARG2); \
     if ((ARG3) == 0) { \
       __asm ("pkhtb %0, %1, %2" : "=r" (lcb_res_) : "r" (lcb_a_), "r" (lcb_b_)); \
     } else { \
       __asm ("pkhtb %0, %1, %2, asr %3" : "=r" (lcb_res_) : "r" (lcb_a_), "r" (lcb_b_), "I" (ARG3)); \
     } \
     lcb_res_; })

__STATIC_FORCEINLINE uint32_t __QADD16(uint32_t a, uint32_t b) { return (uint32_t)__qadd16((int16x2_t)a, (int16x2_t)b); }
__STATIC_FORCEINLINE uint32_t __QSUB16(uint32_t a, uint32_t b) { return (uint32_t)__qsub16((int16x2_t)a, (int16x2_t)b); }
__STATIC_FORCEINLINE int32_t  __QADD(int32_t a, int32_t b)     { return __qadd(a, b); }
__STATIC_FORCEINLINE int32_t  __QSUB(int32_t a, int32_t b)     { return __qsub(a, b); }
__STATIC_FORCEINLINE uint32_t __SMUAD(uint32_t a, uint32_t b)  { return (uint32_t)__smuad((int16x2_t)a, (int16x2_t)b); }
__STATIC_FORCEINLINE uint32_t __SMUADX(uint32_t a, uint32_t b) { return (uint32_t)__smuadx((int16x2_t)a, (int16x2_t)b); }
__STATIC_FORCEINLINE uint32_t __SMUSD(uint32_t a, uint32_t b)  { return (uint32_t)__smusd((int16x2_t)a, (int16x2_t)b); }
__STATIC_FORCEINLINE uint32_t __SMUSDX(uint32_t a, uint32_t b) { return (uint32_t)__smusdx((int16x2_t)a, (int16x2_t)b); }
__STATIC_FORCEINLINE uint32_t __SMLAD(uint32_t a, uint32_t b, uint32_t c)
{ return (uint32_t)__smlad((int16x2_t)a, (int16x2_t)b, (int32_t)c); }
__STATIC_FORCEINLINE uint32_t __SMLADX(uint32_t a, uint32_t b, uint32_t c)
{ return (uint32_t)__smladx((int16x2_t)a, (int16x2_t)b, (int32_t)c); }
__STATIC_FORCEINLINE uint32_t __SMLSDX(uint32_t a, uint32_t b, uint32_t c)
{ return (uint32_t)__smlsdx((int16x2_t)a, (int16x2_t)b, (int32_t)c); }
__STATIC_FORCEINLINE uint64_t __SMLALD(uint32_t a, uint32_t b, uint64_t c)
{ return (uint64_t)__smlald((int16x2_t)a, (int16x2_t)b, (int64_t)c); }
__STATIC_FORCEINLINE uint64_t __SMLALDX(uint32_t a, uint32_t b, uint64_t c)
{ return (uint64_t)__smlaldx((int16x2_t)a, (int16x2_t)b, (int64_t)c); }
__STATIC_FORCEINLINE uint32_t __SXTB16(uint32_t a)             { return (uint32_t)__sxtb16((int8x4_t)a); }
__STATIC_FORCEINLINE int32_t  __SMMLA(int32_t a, int32_t b, int32_t c)
{
  int32_t result;
  __asm ("smmla %0, %1, %2, %3" : "=r" (result) : "r" (a), "r" (b), "r" (c));
  return result;
}
#endif /* __ARM_FEATURE_DSP */

#endif /* LCB_CMSIS_COMPILER_H */
