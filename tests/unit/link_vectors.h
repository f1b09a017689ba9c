/* Reading tests/vectors/link/ for the suites that put the shared vectors
 * through either end of the link (test_link_vectors for the PC's end,
 * test_os_link_vectors for the firmware's): opening a vector file, its hex
 * byte lines, and the decoder's counters in the vectors' own words.  A
 * header of static helpers, included after cmocka.h by exactly those two. */
#ifndef NAVBOT_TEST_LINK_VECTORS_H
#define NAVBOT_TEST_LINK_VECTORS_H

#include <stdio.h>
#include <stdlib.h>

#include "api/link/link.h"

static FILE *open_vector(const char *name)
{
    char path[512];
    const char *root = getenv("NAVBOT_ROOT");
    snprintf(path, sizeof path, "%s/tests/vectors/link/%s", root ? root : ".", name);
    FILE *f = fopen(path, "r");
    if (f == NULL) fail_msg("cannot open %s", path);
    return f;
}

/* Bytes written as hex pairs separated by blanks, up to cap of them. */
static size_t parse_hex(const char *s, uint8_t *out, size_t cap)
{
    size_t n = 0;
    for (;;) {
        while (*s == ' ') s++;
        if (*s == '\0' || *s == '\n') return n;
        unsigned v;
        int used;
        if (sscanf(s, "%2x%n", &v, &used) != 1 || n == cap) fail_msg("bad hex near '%s'", s);
        out[n++] = (uint8_t)v;
        s += used;
    }
}

/* The decoder's counters against a vector's "frames=... resyncs=..." line. */
static void check_stats(const LinkDecStats *s, const char *want)
{
    char got[200];
    snprintf(got, sizeof got, "frames=%u crc_errors=%u aborted=%u garbage=%u resyncs=%u",
             (unsigned)s->frames, (unsigned)s->crc_errors, (unsigned)s->aborted,
             (unsigned)s->garbage, (unsigned)s->resyncs);
    assert_string_equal(got, want);
}

#endif
