/*
 * strbuf.h - the bounded string appender: printf into a fixed buffer at a
 * running offset, never past its end, always NUL-terminated.
 *
 * The offset keeps counting what would have been written, so a caller
 * learns after many appends, once, whether the text fitted (at < len)
 * instead of checking each step; that is how the graph and link text
 * formatters report their would-be length.
 */
#ifndef STRBUF_H
#define STRBUF_H

#include <stddef.h>

/* snprintf into buf at *at (never past len), then *at += what the text
 * needed. */
void strbuf_add(char *buf, size_t len, size_t *at, const char *fmt, ...) __attribute__((format(printf, 4, 5)));

#endif
