/* What a target provides to the probe program (targets/csrc/io_*.c): a byte out, an
 * optional counter (cycles or retired instructions; 0 where there is none) and the end. */
#ifndef PROBE_IO_H
#define PROBE_IO_H

#include <stdint.h>

void probe_io_init(void);
void probe_putc(char c);
/* A free-running counter; probe_counter_unit() says what it counts ("cycles",
   "instructions") or returns 0 when the target has no counter. */
uint32_t probe_counter(void);
const char *probe_counter_unit(void);
void probe_finish(int status);

#endif /* PROBE_IO_H */
