/*
 * fuzz_qt.c - libFuzzer target for the .qt loader (qt_file.c, and the
 * tree checks of qt.c it relies on).
 *
 * The input is a .qt image.  It is parsed twice: as it is, and with its
 * last four bytes replaced by the CRC-32 of the rest, so that mutations get
 * past the checksum and reach the checks behind it.  The loader must never
 * misbehave and must say why it refuses.  An image it accepts must be a
 * world and tree that work: the stored tree answers rays like the brute
 * force search, and writing the world out and reading it back gives the
 * same image again.  Built with libFuzzer by `make fuzz`, and replayed over
 * tests/corpus/qt/ by `make test`.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/world/map.h"
#include "sim/world/qt.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint32_t crc32(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    while (n--) {
        c ^= *p++;
        for (int k = 0; k < 8; k++) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return ~c;
}

/* Write world and tree to memory. */
static uint8_t *image(const MapWorld *w, const Qt *qt, size_t *len)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, len);
    char err[MAP_ERR_MAX];
    if (f == NULL || qt_file_write(f, w, qt, err, sizeof err) != 0) abort();
    fclose(f);
    return (uint8_t *)buf;
}

static void check(const uint8_t *buf, size_t len)
{
    MapWorld w;
    Qt *qt = NULL;
    char err[MAP_ERR_MAX] = "";
    if (qt_file_parse(buf, len, "fuzz.qt", &w, &qt, err, sizeof err) != 0) {
        if (strncmp(err, "fuzz.qt: ", 9) != 0 || err[9] == '\0') abort();
        if (qt != NULL || w.nseg != 0 || w.segs != NULL) abort(); /* nothing half-made is left */
        return;
    }
    if (qt == NULL) abort();
    /* rays from the middle of the world's bounds and from a corner */
    double x0 = 0, y0 = 0, x1 = qt_extent(qt), y1 = qt_extent(qt);
    map_bounds(&w, &x0, &y0, &x1, &y1);
    const double from[2][2] = { { (x0 + x1) / 2, (y0 + y1) / 2 }, { x0 - 1, y0 - 1 } };
    static const double dirs[3][2] = { { 1, 0 }, { 0.6, 0.8 }, { 0, -1 } };
    for (int i = 0; i < 2; i++) {
        for (int k = 0; k < 3; k++) {
            QtHit a, b;
            bool ha = qt_ray(qt, from[i][0], from[i][1], dirs[k][0], dirs[k][1], 5000, &a);
            bool hb = qt_ray_brute(qt, from[i][0], from[i][1], dirs[k][0], dirs[k][1], 5000, &b);
            if (ha != hb || (ha && (a.seg != b.seg || a.t != b.t))) abort();
        }
    }
    /* write, read back, write again: the same bytes */
    size_t n1, n2;
    uint8_t *one = image(&w, qt, &n1);
    MapWorld w2;
    Qt *qt2 = NULL;
    if (qt_file_parse(one, n1, "again.qt", &w2, &qt2, err, sizeof err) != 0) {
        fprintf(stderr, "re-written image refused: %s\n", err);
        abort();
    }
    uint8_t *two = image(&w2, qt2, &n2);
    if (n1 != n2 || memcmp(one, two, n1) != 0) abort();
    free(one);
    free(two);
    qt_free(qt2);
    map_world_free(&w2);
    qt_free(qt);
    map_world_free(&w);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    check(data, size);
    if (size >= 8) {
        uint8_t *fixed = malloc(size);
        if (fixed == NULL) return 0;
        memcpy(fixed, data, size);
        uint32_t c = crc32(fixed, size - 4);
        for (int k = 0; k < 4; k++) fixed[size - 4 + k] = (uint8_t)(c >> (8 * k));
        check(fixed, size);
        free(fixed);
    }
    return 0;
}
