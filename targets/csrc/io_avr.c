/* AVR (ATmega1284P) under simavr: USART0 for the output (simavr prints it), Timer1 at
 * the CPU clock with an overflow interrupt extending it to a 32-bit cycle counter (the
 * interrupt's own ~30 cycles per 65536 are counted too: < 0.05 %), and the end by
 * sleeping with interrupts off, which stops simavr. avr-libc's start-up code runs
 * before main. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdint.h>
#include "probe_io.h"

static volatile uint16_t probe_overflows;

ISR(TIMER1_OVF_vect)
{
    probe_overflows++;
}

void probe_io_init(void)
{
    UCSR0B = (uint8_t)(1u << TXEN0);
    TCCR1A = 0u;
    TCCR1B = (uint8_t)(1u << CS10);
    TIMSK1 = (uint8_t)(1u << TOIE1);
    sei();
}

void probe_putc(char c)
{
    while ((UCSR0A & (uint8_t)(1u << UDRE0)) == 0u) {
    }
    UDR0 = (uint8_t)c;
}

/* Both halves read with the timer's overflow settled: re-read when an overflow is
   pending or happened between the two reads. */
uint32_t probe_counter(void)
{
    uint16_t high;
    uint16_t low;
    uint8_t sreg = SREG;
    cli();
    high = probe_overflows;
    low = TCNT1;
    if (((TIFR1 & (uint8_t)(1u << TOV1)) != 0u) && (low < 0x8000u)) {
        high++;
    }
    SREG = sreg;
    return ((uint32_t)high << 16u) | (uint32_t)low;
}

const char *probe_counter_unit(void)
{
    return "cycles";
}

void probe_finish(int status)
{
    (void)status;
    cli();
    sleep_enable();
    sleep_cpu();
    for (;;) {
    }
}
