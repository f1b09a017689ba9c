/*
 * draw_deflate.h - a zlib stream (RFC 1950, deflate RFC 1951) made for
 * PNG rows: the PNG writer's compressor (draw_png.c).
 *
 * zlib's deflate takes some 3 ns a byte over the long runs of zeros that
 * "up"-filtered frames are mostly made of (its match search compares byte
 * by byte): 6 ms for a 2D frame of vansco.map, twice what the whole frame
 * may cost.  This encoder knows what such rows hold: runs of one byte
 * (zeros where a row repeats the one above) and runs of one pixel (a
 * horizontal edge, a flat face in 3D: the same three or four bytes over
 * and over).  So it looks for exactly two matches, at distance 1 and at
 * distance `bpp` (a pixel back), extends them eight bytes at a time, and
 * writes everything else as literals, in one final block of deflate's
 * fixed Huffman codes.  It compresses frames about as well as zlib's
 * level 1 and scans zeros some thirty times faster.  Matches stay inside
 * one call's bytes (a row), so it keeps no window.
 */
#ifndef DRAW_DEFLATE_H
#define DRAW_DEFLATE_H

#include <stddef.h>
#include <stdint.h>

typedef struct DrawDeflate {
    uint8_t *out;      /* where the stream goes; the caller empties it */
    size_t n, cap;     /* bytes in out; its size */
    uint64_t bits;     /* bits not yet whole bytes, the first in the lowest */
    int nbits;
    uint32_t s1, s2;   /* the Adler-32 of the data so far */
} DrawDeflate;

/* The most bytes one call of draw_deflate_data may add to out for n bytes. */
#define DRAW_DEFLATE_WORST(n) ((n) + (n) / 8 + 16)

/* Start a stream into out (cap bytes, at least 16). */
void draw_deflate_begin(DrawDeflate *z, uint8_t *out, size_t cap);

/* Compress n bytes (a PNG row, its filter byte first), matching runs of
 * one byte and of one `bpp`-byte pixel.  out must have room for
 * DRAW_DEFLATE_WORST(n) more bytes. */
void draw_deflate_data(DrawDeflate *z, const uint8_t *b, size_t n, size_t bpp);

/* End the stream: the end-of-block code, the last bits, the Adler-32.
 * out must have room for 16 more bytes. */
void draw_deflate_end(DrawDeflate *z);

#endif
