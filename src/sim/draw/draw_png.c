/*
 * draw_png.c - the fast PNG writer (draw_png.h).
 *
 * Signature, IHDR, bKGD (white, as cairo writes it), IDAT chunks of at
 * most OUT_CHUNK bytes as the compressor (draw_deflate.h) fills them,
 * IEND; every chunk's CRC-32 by zlib.  Each row is made straight from the
 * pixels into `line` (its first byte the filter type) and compressed, so
 * the memory is one row and one chunk whatever the picture's size.
 *
 * The opaque rows (every 2D frame, every 3D frame) take the fast path: a
 * row equal to the one above is all zeros at once (memcmp, memset), and
 * any other is the byte-wise difference of each pixel's word and the word
 * above it, done four bytes at a time with the borrows kept from crossing
 * bytes (SWAR), of which the three colour bytes are kept.  Pictures with
 * transparent pixels (none that botsim makes) go the plain way: each pixel
 * unpremultiplied as cairo does, into RGBA, filtered "up" against the row
 * before.
 */
#include "sim/draw/draw_png.h"

#include "sim/draw/draw_deflate.h"

#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#define OUT_CHUNK 65536
#define FILTER_UP 2

typedef struct Png {
    FILE *f;
    DrawDeflate z;
    uint8_t out[OUT_CHUNK];
    bool bad;
} Png;

typedef struct Pixels {
    const uint8_t *top;
    ptrdiff_t stride;
    int width, height;
    DrawPngLayout layout;
    bool alpha;
} Pixels;

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8), p[3] = (uint8_t)v;
}

static void chunk(Png *p, const char *type, const uint8_t *data, uint32_t n)
{
    uint8_t head[8], tail[4];
    put32(head, n);
    memcpy(head + 4, type, 4);
    uLong crc = crc32(crc32(0L, Z_NULL, 0), head + 4, 4);
    if (n) crc = crc32(crc, data, n);
    put32(tail, (uint32_t)crc);
    if (fwrite(head, 1, 8, p->f) != 8 || (n && fwrite(data, 1, n, p->f) != n) || fwrite(tail, 1, 4, p->f) != 4) p->bad = true;
}

/* The compressed bytes so far out as one IDAT, unless there is room for
 * `need` more. */
static void make_room(Png *p, size_t need)
{
    if (p->z.n + need <= OUT_CHUNK) return;
    chunk(p, "IDAT", p->out, (uint32_t)p->z.n);
    p->z.n = 0;
}

static void feed(Png *p, const uint8_t *b, size_t n, size_t bpp)
{
    make_room(p, DRAW_DEFLATE_WORST(n));
    draw_deflate_data(&p->z, b, n, bpp);
}

/* ---- rows ----------------------------------------------------------------- */

static const uint32_t *row_of(const Pixels *px, int y)
{
    return (const uint32_t *)(const void *)(px->top + (ptrdiff_t)y * px->stride);
}

/* Byte-wise a - b of four bytes at once, no borrow crossing a byte. */
static uint32_t sub_bytes(uint32_t a, uint32_t b)
{
    return ((a | 0x80808080u) - (b & 0x7f7f7f7fu)) ^ ((a ^ ~b) & 0x80808080u);
}

/* A word whose first three bytes in memory are w's R, G, B: on a
 * little-endian machine cairo's 0xAARRGGBB byte-swapped and shifted,
 * GL's R, G, B, A bytes as they are. */
static uint32_t rgb_word(uint32_t w, DrawPngLayout layout)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    return layout == DRAW_PNG_CAIRO ? __builtin_bswap32(w) >> 8 : w;
#else
    uint8_t b[4] = { 0 };
    if (layout == DRAW_PNG_CAIRO) b[0] = (uint8_t)(w >> 16), b[1] = (uint8_t)(w >> 8), b[2] = (uint8_t)w;
    else memcpy(b, &w, 4);
    uint32_t r;
    memcpy(&r, b, 4);
    return r;
#endif
}

/* n differences of words (SSE2's byte-wise subtraction four pixels at a
 * time where there is SSE2), into d. */
static void sub_words(const uint32_t *cur, const uint32_t *prev, uint32_t *d, int n)
{
    int x = 0;
#ifdef __SSE2__
    for (; x + 4 <= n; x += 4) {
        __m128i a = _mm_loadu_si128((const __m128i *)(const void *)(cur + x));
        __m128i b = _mm_loadu_si128((const __m128i *)(const void *)(prev + x));
        _mm_storeu_si128((__m128i *)(void *)(d + x), _mm_sub_epi8(a, b));
    }
#endif
    for (; x < n; x++) d[x] = sub_bytes(cur[x], prev[x]);
}

/* An opaque row y "up"-filtered (the first against a row of zeros) into
 * line, which has a byte to spare at its end: each pixel is stored as a
 * whole word, its fourth byte overwritten by the next pixel's first.
 * `tmp` holds a row of words. */
static void opaque_line(const Pixels *px, int y, uint8_t *line, uint32_t *tmp)
{
    const uint32_t *cur = row_of(px, y), *prev = y ? row_of(px, y - 1) : NULL;
    size_t n = (size_t)px->width * 3;
    line[0] = FILTER_UP;
    if (prev && memcmp(cur, prev, (size_t)px->width * 4) == 0) {
        memset(line + 1, 0, n);
        return;
    }
    const uint32_t *d = cur;
    if (prev) sub_words(cur, prev, tmp, px->width), d = tmp;
    uint8_t *o = line + 1;
    for (int x = 0; x < px->width; x++, o += 3) {
        uint32_t w = rgb_word(d[x], px->layout);
        memcpy(o, &w, 4);
    }
}

/* cairo's unpremultiplying (cairo-png.c), to the same bytes. */
static void unpremultiply(const uint32_t *row, int width, uint8_t *o)
{
    for (int x = 0; x < width; x++, o += 4) {
        uint32_t p = row[x], al = p >> 24;
        if (al == 0) {
            o[0] = o[1] = o[2] = o[3] = 0;
            continue;
        }
        o[0] = (uint8_t)((((p >> 16) & 0xff) * 255 + al / 2) / al);
        o[1] = (uint8_t)((((p >> 8) & 0xff) * 255 + al / 2) / al);
        o[2] = (uint8_t)(((p & 0xff) * 255 + al / 2) / al);
        o[3] = (uint8_t)al;
    }
}

/* A row with alpha: RGBA, "up"-filtered against `prev` (the row above,
 * unpremultiplied; zeros for the first), which becomes this row. */
static void alpha_line(const Pixels *px, int y, uint8_t *line, uint8_t *prev)
{
    size_t n = (size_t)px->width * 4;
    line[0] = FILTER_UP;
    unpremultiply(row_of(px, y), px->width, line + 1);
    for (size_t k = 0; k < n; k++) {
        uint8_t v = line[1 + k];
        line[1 + k] = (uint8_t)(v - prev[k]);
        prev[k] = v;
    }
}

/* Every alpha byte 0xff: the words ANDed four at a time, in four
 * independent chains. */
static bool is_opaque(const Pixels *px)
{
    if (px->layout == DRAW_PNG_GL) return true;
    for (int y = 0; y < px->height; y++) {
        const uint32_t *r = row_of(px, y);
        uint32_t a[4] = { ~0u, ~0u, ~0u, ~0u };
        int x = 0;
        for (; x + 4 <= px->width; x += 4) a[0] &= r[x], a[1] &= r[x + 1], a[2] &= r[x + 2], a[3] &= r[x + 3];
        for (; x < px->width; x++) a[0] &= r[x];
        if (((a[0] & a[1] & a[2] & a[3]) >> 24) != 0xff) return false;
    }
    return true;
}

static int rows(Png *p, const Pixels *px)
{
    size_t bpp = px->alpha ? 4 : 3, n = (size_t)px->width * bpp;
    uint8_t *line = malloc(n + 2), *prev = px->alpha ? calloc(n, 1) : NULL;
    uint32_t *tmp = malloc((size_t)px->width * 4);
    int rc = line && tmp && (prev || !px->alpha) ? 0 : -1;
    for (int y = 0; y < px->height && rc == 0; y++) {
        if (px->alpha) alpha_line(px, y, line, prev);
        else opaque_line(px, y, line, tmp);
        feed(p, line, n + 1, bpp);
    }
    free(line);
    free(prev);
    free(tmp);
    return rc;
}

static void head(Png *p, const Pixels *px)
{
    static const uint8_t sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
    static const uint8_t white[6] = { 0, 0xff, 0, 0xff, 0, 0xff };
    uint8_t ihdr[13] = { 0 };
    put32(ihdr, (uint32_t)px->width);
    put32(ihdr + 4, (uint32_t)px->height);
    ihdr[8] = 8;                 /* bits a sample */
    ihdr[9] = px->alpha ? 6 : 2; /* RGBA or RGB */
    if (fwrite(sig, 1, 8, p->f) != 8) p->bad = true;
    chunk(p, "IHDR", ihdr, 13);
    chunk(p, "bKGD", white, 6);
}

int draw_png_write(FILE *f, const char *name, const uint8_t *top, int width, int height, ptrdiff_t stride,
                   DrawPngLayout layout, char *err, size_t errlen)
{
    Pixels px = { top, stride, width, height, layout, false };
    px.alpha = !is_opaque(&px);
    Png *p = calloc(1, sizeof *p);
    if (p == NULL) {
        snprintf(err, errlen, "%s: out of memory", name);
        return -1;
    }
    p->f = f;
    head(p, &px);
    draw_deflate_begin(&p->z, p->out, OUT_CHUNK);
    int rc = rows(p, &px);
    if (rc == 0) {
        make_room(p, 16);
        draw_deflate_end(&p->z);
        chunk(p, "IDAT", p->out, (uint32_t)p->z.n);
        chunk(p, "IEND", NULL, 0);
    }
    bool bad = p->bad || ferror(f);
    free(p);
    if (rc != 0) snprintf(err, errlen, "%s: out of memory", name);
    else if (bad) snprintf(err, errlen, "%s: cannot write", name);
    return rc != 0 || bad ? -1 : 0;
}
