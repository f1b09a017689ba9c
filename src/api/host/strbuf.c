/*
 * strbuf.c - the bounded string appender (strbuf.h).
 *
 * Past the end vsnprintf is still called with a size of 0, only to count,
 * so *at is the length the whole text would have.
 */
#include "api/host/strbuf.h"

#include <stdarg.h>
#include <stdio.h>

void strbuf_add(char *buf, size_t len, size_t *at, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(*at < len ? buf + *at : NULL, *at < len ? len - *at : 0, fmt, ap);
    va_end(ap);
    if (n > 0) *at += (size_t)n;
}
