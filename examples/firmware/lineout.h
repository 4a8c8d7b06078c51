/* A line buffer with integer formatting (no printf), written over semihosting: shared by
 * the example images. Lines longer than the buffer are cut. */
#ifndef LINEOUT_H
#define LINEOUT_H

#include <stdint.h>

void lo_text(const char *s);      /* append text */
void lo_uint(uint32_t value);     /* append a decimal number */
void lo_int(int32_t value);       /* append a signed decimal number */
void lo_end(void);                /* append a newline and write the line */

#endif /* LINEOUT_H */
