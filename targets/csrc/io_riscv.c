/* RV32 under qemu-system-riscv32 -M virt: the NS16550 UART at 0x10000000, the
 * retired-instruction counter minstret (exact with -icount shift=0) and the SiFive test
 * device at 0x100000 to stop QEMU with an exit code. start_riscv.S calls main. */
#include <stdint.h>
#include "probe_io.h"

#define PROBE_UART_THR ((volatile uint8_t *)0x10000000u)
#define PROBE_UART_LSR ((volatile uint8_t *)0x10000005u)
#define PROBE_TEST ((volatile uint32_t *)0x00100000u)

void probe_io_init(void)
{
}

void probe_putc(char c)
{
    while ((*PROBE_UART_LSR & 0x20u) == 0u) {
    }
    *PROBE_UART_THR = (uint8_t)c;
}

uint32_t probe_counter(void)
{
    uint32_t v;
    __asm__ volatile("csrr %0, minstret" : "=r"(v));
    return v;
}

const char *probe_counter_unit(void)
{
    return "instructions";
}

void probe_finish(int status)
{
    *PROBE_TEST = (status == 0) ? 0x5555u : ((((uint32_t)status) << 16u) | 0x3333u);
    for (;;) {
    }
}
