/*
 * num.c - the one number parser (num.h has the rule and why).
 *
 * The syntax is checked by hand first, because strtod alone accepts far
 * more than a decimal number (hex, inf, nan, leading space) and its
 * accepting differs by C library; strtod then only converts what is
 * already known to be decimal.  Overflow shows as an infinite result;
 * underflow (ERANGE with a tiny or zero result) is a value like any other.
 */
#include "api/host/num.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static size_t digits(const char *s)
{
    size_t n = 0;
    while (isdigit((unsigned char)s[n])) n++;
    return n;
}

bool num_is_decimal(const char *s)
{
    if (*s == '+' || *s == '-') s++;
    size_t whole = digits(s);
    s += whole;
    size_t frac = 0;
    if (*s == '.') {
        frac = digits(s + 1);
        s += 1 + frac;
    }
    if (whole + frac == 0) return false;
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-') s++;
        size_t e = digits(s);
        if (e == 0) return false;
        s += e;
    }
    return *s == '\0';
}

static void range_text(NumRange r, char *buf, size_t n)
{
    snprintf(buf, n, "[%.15g, %.15g%c", r.lo, r.hi, r.hi_open ? ')' : ']');
}

int num_parse(const char *s, NumRange r, double *out, char *msg, size_t msglen)
{
    if (!num_is_decimal(s)) {
        snprintf(msg, msglen, "'%.40s%s' is not a decimal number", s, strlen(s) > 40 ? "..." : "");
        return -1;
    }
    double v = strtod(s, NULL);
    bool in = isfinite(v) && v >= r.lo && (r.hi_open ? v < r.hi : v <= r.hi);
    if (!in) {
        char rt[80];
        range_text(r, rt, sizeof rt);
        snprintf(msg, msglen, "'%.40s%s' out of range %s", s, strlen(s) > 40 ? "..." : "", rt);
        return -1;
    }
    if (r.whole && v != floor(v)) {
        snprintf(msg, msglen, "'%.40s' is not a whole number", s);
        return -1;
    }
    *out = v;
    return 0;
}

int num_parse_n(const char *s, size_t len, NumRange r, double *out, char *msg, size_t msglen)
{
    char buf[128];
    if (len >= sizeof buf) {
        snprintf(msg, msglen, "'%.40s...' is not a decimal number", s);
        return -1;
    }
    memcpy(buf, s, len);
    buf[len] = '\0';
    return num_parse(buf, r, out, msg, msglen);
}

int num_list(const char *s, size_t n, const NumRange *r, double *out, char *msg, size_t msglen)
{
    const char *p = s;
    for (size_t k = 0; k < n; k++) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        if ((k + 1 < n) != (comma != NULL)) {
            snprintf(msg, msglen, "'%.60s' is not %zu comma-separated numbers", s, n);
            return -1;
        }
        if (num_parse_n(p, len, r[k], &out[k], msg, msglen) != 0) return -1;
        p += len + 1;
    }
    return 0;
}
