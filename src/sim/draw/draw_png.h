/*
 * draw_png.h - PNG files written fast, for every picture the drawing code
 * makes (draw.c's pictures and frames, render3d.c's 3D frames).
 *
 * cairo's own writer (libpng trying all five filters on every row, zlib at
 * its default level) was four fifths of a 2D frame's time.  This one asks
 * libpng for what suits frames: every row filtered by the row above ("up":
 * a frame's rows are mostly the rows above them, which then become zeros)
 * and zlib's fastest level, the pixels handed
 * over as they lie in memory (cairo's 32-bit words or GL's bottom-up RGBA
 * rows).  The pixels a reader decodes are exactly those cairo's writer
 * gave (the same colour type: RGB for an opaque picture, RGBA with
 * cairo's unpremultiplying otherwise; the same bKGD chunk).
 */
#ifndef DRAW_PNG_H
#define DRAW_PNG_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef enum {
    DRAW_PNG_CAIRO, /* cairo's ARGB32: native 32-bit words, premultiplied alpha */
    DRAW_PNG_GL     /* OpenGL's RGBA bytes; the alpha is ignored (the picture is opaque) */
} DrawPngLayout;

/* Write a width x height picture of 32-bit pixels as PNG to f: its top
 * row at `top`, each next row `stride` bytes further (negative for GL's
 * bottom-up rows).  Returns 0, or -1 with a message naming `name`. */
int draw_png_write(FILE *f, const char *name, const uint8_t *top, int width, int height, ptrdiff_t stride,
                   DrawPngLayout layout, char *err, size_t errlen);

#endif
