/*
 * draw_png.c - the fast PNG writer (draw_png.h), on libpng.
 *
 * libpng does the format (chunks, CRCs, filtering, zlib); this file only
 * chooses what makes frames cheap and hands it the rows as they lie in
 * memory.  Each row is filtered by the row above ("up") and nothing else:
 * cairo's writer lets libpng try all five filters on every row, most of a
 * frame's time, while a frame's rows are mostly the rows above them and
 * become zeros under "up".  zlib runs at level 1: a filtered frame is
 * mostly runs of zeros, which its fastest match search finds as well as
 * any (its run-length strategy is both slower and larger here).
 *
 * The opaque pictures (every 2D and 3D frame) go to libpng as they are,
 * 32-bit pixels with the fourth byte dropped by libpng's filler transform
 * (and B, G, R swapped for cairo's words on a little-endian machine).
 * Pictures with transparent pixels (none that botsim makes) are
 * unpremultiplied as cairo does, a row at a time, into RGBA.  Either way
 * the pixels a reader decodes are exactly those cairo's writer gives.
 *
 * libpng reports errors by longjmp: the one setjmp is in write_rows, and
 * everything it frees is allocated before it.
 */
#include "sim/draw/draw_png.h"

#include <png.h>
#include <setjmp.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

typedef struct Pixels {
    const uint8_t *top;
    ptrdiff_t stride;
    int width, height;
    DrawPngLayout layout;
    bool alpha;
} Pixels;

typedef struct Failure {
    char msg[160];
} Failure;

static void on_error(png_structp png, png_const_charp msg)
{
    Failure *f = png_get_error_ptr(png);
    snprintf(f->msg, sizeof f->msg, "%s", msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    (void)png, (void)msg; /* nothing botsim writes provokes one worth a line */
}

static const uint8_t *row_of(const Pixels *px, int y)
{
    return px->top + (ptrdiff_t)y * px->stride;
}

/* cairo's unpremultiplying (cairo-png.c), to the same bytes. */
static void unpremultiply(const uint8_t *src, int width, uint8_t *o)
{
    for (int x = 0; x < width; x++, o += 4) {
        uint32_t p;
        memcpy(&p, src + (size_t)x * 4, 4);
        uint32_t al = p >> 24;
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

/* Every alpha byte 0xff: the words ANDed four at a time, in four
 * independent chains. */
static bool is_opaque(const Pixels *px)
{
    if (px->layout == DRAW_PNG_GL) return true;
    for (int y = 0; y < px->height; y++) {
        const uint32_t *r = (const uint32_t *)(const void *)row_of(px, y);
        uint32_t a[4] = { ~0u, ~0u, ~0u, ~0u };
        int x = 0;
        for (; x + 4 <= px->width; x += 4) a[0] &= r[x], a[1] &= r[x + 1], a[2] &= r[x + 2], a[3] &= r[x + 3];
        for (; x < px->width; x++) a[0] &= r[x];
        if (((a[0] & a[1] & a[2] & a[3]) >> 24) != 0xff) return false;
    }
    return true;
}

/* What libpng is told of the picture and of the rows it will be given. */
static void describe(png_structp png, png_infop info, const Pixels *px)
{
    png_set_IHDR(png, info, (png_uint_32)px->width, (png_uint_32)px->height, 8,
                 px->alpha ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_color_16 white = { .red = 0xff, .green = 0xff, .blue = 0xff, .gray = 0xff };
    png_set_bKGD(png, info, &white); /* as cairo's writer says */
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_compression_level(png, 1);
    png_write_info(png, info);
    if (px->alpha) return; /* rows made RGBA by unpremultiply */
    bool little = true;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    little = false;
#endif
    if (px->layout == DRAW_PNG_GL || little) {
        /* R,G,B,A bytes (GL) or B,G,R,A (cairo's words, little-endian) */
        png_set_filler(png, 0, PNG_FILLER_AFTER);
        if (px->layout == DRAW_PNG_CAIRO) png_set_bgr(png);
    } else {
        png_set_filler(png, 0, PNG_FILLER_BEFORE); /* A,R,G,B bytes */
    }
}

static int write_rows(FILE *f, const Pixels *px, uint8_t *line, Failure *fail)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, fail, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (info == NULL) {
        png_destroy_write_struct(&png, NULL);
        snprintf(fail->msg, sizeof fail->msg, "out of memory");
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_init_io(png, f);
    describe(png, info, px);
    for (int y = 0; y < px->height; y++) {
        const uint8_t *r = row_of(px, y);
        if (px->alpha) unpremultiply(r, px->width, line), r = line;
        png_write_row(png, r);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return 0;
}

int draw_png_write(FILE *f, const char *name, const uint8_t *top, int width, int height, ptrdiff_t stride,
                   DrawPngLayout layout, char *err, size_t errlen)
{
    Pixels px = { top, stride, width, height, layout, false };
    px.alpha = !is_opaque(&px);
    uint8_t *line = px.alpha ? malloc((size_t)width * 4) : NULL;
    Failure fail = { "" };
    if (px.alpha && line == NULL) {
        snprintf(err, errlen, "%s: out of memory", name);
        return -1;
    }
    int rc = write_rows(f, &px, line, &fail);
    free(line);
    if (rc == 0 && ferror(f)) rc = -1;
    if (rc != 0) snprintf(err, errlen, "%s: %s", name, ferror(f) || !fail.msg[0] ? "cannot write" : fail.msg);
    return rc;
}
