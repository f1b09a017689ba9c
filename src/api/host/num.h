/*
 * num.h - the one number parser: every option of every tool and every
 * number in every file goes through it, so a number means the same thing
 * everywhere.
 *
 * The rule: decimal only (an optional sign, digits, an optional fraction,
 * an optional exponent: "12", "-0.5", "1e3", ".5", "5."), no hex, no
 * inf or nan, no leading or trailing space; the value must be finite and
 * within the caller's closed range [lo, hi]; a whole number (a seed, a
 * count) must have no fraction.  Subnormals and values that round to zero
 * are numbers ("1e-320" parses), then refused as out of range if they are.
 * A value too large for a double is out of range, whatever the range.
 *
 * The message is one phrase without a prefix, so that the caller puts the
 * option or FILE:LINE in front:  --until: '0x10' is not a decimal number,
 * FILE:LINE: x '1e308' out of range [0, 12800).
 */
#ifndef NUM_H
#define NUM_H

#include <stdbool.h>
#include <stddef.h>

/* The range of a number: [lo, hi], or [lo, hi) when hi_open; `whole`
 * refuses a fraction. */
typedef struct NumRange {
    double lo, hi;
    bool hi_open;
    bool whole;
} NumRange;

#define NUM_ANY ((NumRange){ -1.7976931348623157e308, 1.7976931348623157e308, false, false })

/* True if s is a decimal number by the rule above (syntax only). */
bool num_is_decimal(const char *s);

/* Parse s into *out.  Returns 0, or -1 with "'S' is not a decimal
 * number", "'S' out of range [lo, hi]" or "'S' is not a whole number" in
 * msg (S cut short if long). */
int num_parse(const char *s, NumRange r, double *out, char *msg, size_t msglen);

/* As num_parse, for the text of s up to `len` bytes (a token inside a
 * line, not NUL-terminated). */
int num_parse_n(const char *s, size_t len, NumRange r, double *out, char *msg, size_t msglen);

/* Exactly n comma-separated numbers ("X,Y,DEG"), number k within r[k].
 * Returns 0, or -1 with "expected N comma-separated numbers" or the
 * refused number's message. */
int num_list(const char *s, size_t n, const NumRange *r, double *out, char *msg, size_t msglen);

#endif
