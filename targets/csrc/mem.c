/* memset and memcpy for the -nostdlib builds: GCC turns initialisation loops and
 * aggregate initialisers into calls of these two (docs/portability.md lists them per
 * target), so a firmware without a C library supplies them. Built with
 * -fno-tree-loop-distribute-patterns: else GCC turns these very loops into calls of
 * themselves. */
#include <stddef.h>

void *memset(void *dst, int value, size_t n);
void *memcpy(void *dst, const void *src, size_t n);

void *memset(void *dst, int value, size_t n)
{
    unsigned char *d = (unsigned char *)dst;
    size_t i;
    for (i = 0u; i < n; i++) {
        d[i] = (unsigned char)value;
    }
    return dst;
}

void *memcpy(void *dst, const void *src, size_t n)
{
    unsigned char *d = (unsigned char *)dst;
    const unsigned char *s = (const unsigned char *)src;
    size_t i;
    for (i = 0u; i < n; i++) {
        d[i] = s[i];
    }
    return dst;
}
