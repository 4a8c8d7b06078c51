/* Cortex-M (ARMv6-M and ARMv7/8-M) under qemu-system-arm: vector table, reset (copy
 * .data, zero .bss, main), output and exit over semihosting (-semihosting-config
 * enable=on). QEMU's M-profile cores count no cycles: no counter here (est. cycles come
 * from benchmarks/, instruction counts from the RISC-V and AVR targets). */
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include "probe_io.h"

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end, __stack_top;
extern int main(void);

void probe_reset(void) __attribute__((noreturn));
void probe_fault(void) __attribute__((noreturn));

static char line[128];
static uint32_t used;

static uint32_t semihost(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void probe_io_init(void)
{
}

/* SYS_WRITE0 a line at a time (one trap per line, not per character). */
void probe_putc(char c)
{
    line[used] = c;
    used++;
    if ((c == '\n') || (used == (sizeof line) - 1u)) {
        line[used] = '\0';
        (void)semihost(0x04u, line);
        used = 0u;
    }
}

uint32_t probe_counter(void)
{
    return 0u;
}

const char *probe_counter_unit(void)
{
    return 0;
}

/* SYS_EXIT: ADP_Stopped_ApplicationExit (qemu exits 0), else ADP_Stopped_RunTimeError. */
void probe_finish(int status)
{
    (void)semihost(0x18u, (const void *)(uintptr_t)((status == 0) ? 0x20026u : 0x20023u));
    for (;;) {
    }
}

/* .data from its load address, .bss zeroed: with mem.c's memcpy and memset. */
void probe_reset(void)
{
    const uintptr_t data = (uintptr_t)&__data_end - (uintptr_t)&__data_start;
    const uintptr_t bss = (uintptr_t)&__bss_end - (uintptr_t)&__bss_start;
    (void)memcpy(&__data_start, &__data_load, (size_t)data);
    (void)memset(&__bss_start, 0, (size_t)bss);
    probe_finish(main());
    for (;;) {
    }
}

void probe_fault(void)
{
    (void)semihost(0x04u, "probe fault: core exception\n");
    probe_finish(1);
    for (;;) {
    }
}

__attribute__((section(".vectors"), used))
static const uintptr_t probe_vectors[16] = {
    (uintptr_t)&__stack_top, (uintptr_t)&probe_reset,
    (uintptr_t)&probe_fault, (uintptr_t)&probe_fault, (uintptr_t)&probe_fault, (uintptr_t)&probe_fault,
    (uintptr_t)&probe_fault, (uintptr_t)&probe_fault, 0u, 0u, 0u,
    (uintptr_t)&probe_fault, (uintptr_t)&probe_fault, 0u, (uintptr_t)&probe_fault, (uintptr_t)&probe_fault,
};
