/* The host build of the probe (the reference output): stdio, no counter. */
#include <stdio.h>
#include <stdlib.h>
#include "probe_io.h"

void probe_io_init(void)
{
}

void probe_putc(char c)
{
    (void)putchar(c);
}

uint32_t probe_counter(void)
{
    return 0u;
}

const char *probe_counter_unit(void)
{
    return 0;
}

void probe_finish(int status)
{
    (void)fflush(stdout);
    exit(status);
}
