/*
 * draw_deflate.c - the row compressor (draw_deflate.h).
 *
 * Fixed Huffman codes (RFC 1951, 3.2.6): literals 0-143 in 8 bits,
 * 144-255 in 9, lengths' symbols 256-279 in 7 and 280-287 in 8, written
 * most significant bit first (so stored bit-reversed, as deflate packs
 * bits from the lowest); distances as 5-bit codes, 1 to 4 needing no
 * extra bits.  The tables are made once, at the first call.
 *
 * At each position the run of the byte before (distance 1) and of the
 * pixel before (distance bpp) are measured, each up to the end of the
 * data (the pixel's only if the byte's is short: a long run of one byte
 * is taken as it is); the longer, if 3 bytes or more, becomes matches of at most 258
 * (a remainder of 1 or 2 taken off the last but one, so every match is
 * 3 or more); otherwise the byte is a literal.  The Adler-32 sums run
 * over the data as it comes, a run of zeros in one step.
 */
#include "sim/draw/draw_deflate.h"

#include <stdbool.h>
#include <string.h>

#define ADLER_MOD 65521u
#define ADLER_NMAX 5552 /* bytes the sums take before they must be reduced (zlib's NMAX) */
#define MATCH_MIN 3
#define MATCH_MAX 258
#define LONG_RUN 16 /* a run of one byte this long is taken without looking for a pixel's */

static uint16_t lit_code[288];
static uint8_t lit_bits[288];
static uint16_t len_sym[MATCH_MAX + 1], len_extra[MATCH_MAX + 1];
static uint8_t len_nextra[MATCH_MAX + 1];
static bool tables_made;

static uint32_t reverse(uint32_t v, int n)
{
    uint32_t r = 0;
    for (int i = 0; i < n; i++, v >>= 1) r = r << 1 | (v & 1);
    return r;
}

static void make_tables(void)
{
    static const uint16_t base[29] = { 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27,
                                       31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258 };
    static const uint8_t extra[29] = { 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0 };
    for (int i = 0; i < 288; i++) {
        int code = i < 144 ? 0x30 + i : i < 256 ? 0x190 + i - 144 : i < 280 ? i - 256 : 0xc0 + i - 280;
        lit_bits[i] = (uint8_t)(i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8);
        lit_code[i] = (uint16_t)reverse((uint32_t)code, lit_bits[i]);
    }
    for (int len = MATCH_MIN; len <= MATCH_MAX; len++) {
        int s = 28;
        while (base[s] > len) s--;
        len_sym[len] = (uint16_t)(257 + s);
        len_nextra[len] = extra[s];
        len_extra[len] = (uint16_t)(len - base[s]);
    }
    tables_made = true;
}

static void put(DrawDeflate *z, uint32_t v, int n)
{
    z->bits |= (uint64_t)v << z->nbits;
    z->nbits += n;
    while (z->nbits >= 8) {
        z->out[z->n++] = (uint8_t)z->bits;
        z->bits >>= 8;
        z->nbits -= 8;
    }
}

static void literal(DrawDeflate *z, uint8_t b) { put(z, lit_code[b], lit_bits[b]); }

/* One match of len (3..258) at distance d (1..4): the distance code is
 * d - 1, five bits, reversed. */
static void match(DrawDeflate *z, size_t len, size_t d)
{
    int s = len_sym[len];
    put(z, lit_code[s], lit_bits[s]);
    if (len_nextra[len]) put(z, len_extra[len], len_nextra[len]);
    put(z, reverse((uint32_t)(d - 1), 5), 5);
}

/* How many bytes from i on equal the bytes d before them (i >= d). */
static size_t run_length(const uint8_t *b, size_t i, size_t n, size_t d)
{
    size_t k = i;
    while (k + 8 <= n) {
        uint64_t x, y;
        memcpy(&x, b + k, 8);
        memcpy(&y, b + k - d, 8);
        if (x != y) break;
        k += 8;
    }
    while (k < n && b[k] == b[k - d]) k++;
    return k - i;
}

/* A run of len bytes (>= 3) at distance d, as matches of 3..258. */
static void matches(DrawDeflate *z, size_t len, size_t d)
{
    while (len > 0) {
        size_t m = len > MATCH_MAX ? MATCH_MAX : len;
        if (len - m > 0 && len - m < MATCH_MIN) m = len - MATCH_MIN; /* leave a whole match */
        match(z, m, d);
        len -= m;
    }
}

/* ---- Adler-32 --------------------------------------------------------- */

static void adler_bytes(DrawDeflate *z, const uint8_t *b, size_t n)
{
    while (n > 0) {
        size_t k = n < ADLER_NMAX ? n : ADLER_NMAX;
        n -= k;
        while (k--) {
            z->s1 += *b++;
            z->s2 += z->s1;
        }
        z->s1 %= ADLER_MOD;
        z->s2 %= ADLER_MOD;
    }
}

/* n zeros: the first sum stays, the second grows by it n times. */
static void adler_zeros(DrawDeflate *z, size_t n)
{
    z->s2 = (uint32_t)((z->s2 + (uint64_t)(n % ADLER_MOD) * z->s1) % ADLER_MOD);
}

static bool zero8(const uint8_t *b)
{
    uint64_t w;
    memcpy(&w, b, 8);
    return w == 0;
}

/* The data's sums, its runs of zero bytes (eight at a time) in one step. */
static void adler(DrawDeflate *z, const uint8_t *b, size_t n)
{
    size_t i = 0;
    while (i < n) {
        size_t j = i;
        while (j + 8 <= n && zero8(b + j)) j += 8;
        if (j > i) adler_zeros(z, j - i);
        size_t e = j + 8 < n ? j + 8 : n; /* the word with a non-zero byte, byte by byte */
        adler_bytes(z, b + j, e - j);
        i = e;
    }
}

/* ---- the stream --------------------------------------------------------- */

void draw_deflate_begin(DrawDeflate *z, uint8_t *out, size_t cap)
{
    if (!tables_made) make_tables();
    *z = (DrawDeflate){ .out = out, .cap = cap, .s1 = 1, .s2 = 0 };
    z->out[z->n++] = 0x78; /* deflate, a 32 KiB window */
    z->out[z->n++] = 0x01; /* fastest; (0x78 << 8 | 0x01) % 31 == 0 */
    put(z, 1, 1);          /* the final block */
    put(z, 1, 2);          /* fixed Huffman codes */
}

void draw_deflate_data(DrawDeflate *z, const uint8_t *b, size_t n, size_t bpp)
{
    adler(z, b, n);
    size_t i = 0;
    while (i < n) {
        /* the common literal: equal neither to the byte nor to the pixel before */
        if (i + 1 < n && (i < 1 || b[i] != b[i - 1]) && (i < bpp || b[i] != b[i - bpp])) {
            literal(z, b[i++]);
            continue;
        }
        size_t r1 = i >= 1 ? run_length(b, i, n, 1) : 0;
        size_t rp = bpp > 1 && i >= bpp && r1 < LONG_RUN ? run_length(b, i, n, bpp) : 0;
        size_t len = r1 >= rp ? r1 : rp, d = r1 >= rp ? 1 : bpp;
        if (len >= MATCH_MIN) {
            matches(z, len, d);
            i += len;
        } else {
            literal(z, b[i++]);
        }
    }
}

void draw_deflate_end(DrawDeflate *z)
{
    put(z, lit_code[256], lit_bits[256]); /* end of block */
    if (z->nbits) put(z, 0, 8 - z->nbits);
    uint32_t a = z->s2 << 16 | z->s1;
    for (int k = 3; k >= 0; k--) z->out[z->n++] = (uint8_t)(a >> (8 * k));
}
