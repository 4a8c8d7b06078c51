#include "lineout.h"
#include "semihost.h"

static char line[320];
static uint32_t line_len;

static void put_char(char c)
{
    if (line_len < (sizeof line - 1u)) {
        line[line_len] = c;
        line_len++;
    }
}

void lo_text(const char *s)
{
    while (*s != '\0') {
        put_char(*s);
        s++;
    }
}

void lo_uint(uint32_t value)
{
    char digits[10];
    uint32_t n = 0u;
    do {
        digits[n] = (char)('0' + (int)(value % 10u));
        n++;
        value /= 10u;
    } while (value != 0u);
    while (n > 0u) {
        n--;
        put_char(digits[n]);
    }
}

void lo_int(int32_t value)
{
    if (value < 0) {
        put_char('-');
        lo_uint((uint32_t)0u - (uint32_t)value);
    } else {
        lo_uint((uint32_t)value);
    }
}

void lo_end(void)
{
    put_char('\n');
    line[line_len] = '\0';
    sh_write0(line);
    line_len = 0u;
}
