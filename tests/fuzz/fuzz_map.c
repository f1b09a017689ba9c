/*
 * fuzz_map.c - libFuzzer target for the text map language (map_parse.c,
 * scene.c, depth.c, map_write.c).
 *
 * The input is a map file, NUL bytes and all.  Parsing must never
 * misbehave; a refusal must say why, as "NAME:LINE: message".  A map that
 * parses must survive the flatten round trip (map_write_flat, then parse
 * again: the same segments, surfaces, roofs and placement, bit for bit),
 * and if it lies inside the world its quad tree must build and answer a
 * ray like the brute-force search.  Inputs with an `include` are skipped:
 * the fuzzer must not open arbitrary files (/dev/zero, a FIFO).  Built with
 * libFuzzer by `make fuzz`, and replayed over tests/corpus/map/ by
 * `make test`.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/world/map.h"
#include "sim/world/qt.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static bool has_word(const uint8_t *data, size_t size, const char *w)
{
    size_t n = strlen(w);
    for (size_t i = 0; i + n <= size; i++)
        if (memcmp(data + i, w, n) == 0) return true;
    return false;
}

static void same_world(const MapWorld *a, const MapWorld *b)
{
    if (a->nseg != b->nseg || a->ntri != b->ntri || a->has_robot != b->has_robot) abort();
    for (size_t i = 0; i < a->nseg; i++) {
        const MapSeg *s = &a->segs[i], *t = &b->segs[i];
        if (memcmp(&s->x1, &t->x1, 4 * sizeof(double)) != 0 || s->height != t->height) abort();
        const MapSurface *p = &a->surfaces[s->surface], *q = &b->surfaces[t->surface];
        if (strcmp(p->name, q->name) != 0 || p->ir != q->ir || p->sonar != q->sonar || p->color != q->color)
            abort();
    }
    for (size_t i = 0; i < a->ntri; i++) {
        const MapTri *s = &a->tris[i], *t = &b->tris[i];
        if (memcmp(s->x, t->x, sizeof s->x) != 0 || memcmp(s->y, t->y, sizeof s->y) != 0 || s->height != t->height)
            abort();
    }
    if (a->has_robot &&
        (a->robot_x != b->robot_x || a->robot_y != b->robot_y || a->robot_heading != b->robot_heading))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0 || has_word(data, size, "include")) return 0;
    FILE *f = fmemopen((void *)data, size, "r");
    if (f == NULL) return 0;
    MapWorld w;
    char err[MAP_ERR_MAX] = "";
    int rc = map_parse_file(f, "fuzz.map", &w, err, sizeof err);
    fclose(f);
    if (rc != 0) {
        if (rc != -1 || strncmp(err, "fuzz.map:", 9) != 0) abort(); /* a refusal names the line */
        return 0;
    }

    /* the flatten round trip */
    char *text = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&text, &len);
    if (out == NULL) abort();
    if (map_write_flat(out, &w) != 0) abort();
    fclose(out);
    MapWorld back;
    if (map_parse_string(text, "flat.map", &back, err, sizeof err) != 0) {
        fprintf(stderr, "flattened map refused: %s\n%s", err, text);
        abort();
    }
    same_world(&w, &back);
    map_world_free(&back);
    free(text);

    /* the tree, where the world allows one */
    Qt *qt = qt_build(&w, MAP_WORLD_CM, QT_DEFAULT_DEPTH, err, sizeof err);
    if (qt != NULL) {
        double x0, y0, x1, y1;
        if (map_bounds(&w, &x0, &y0, &x1, &y1)) {
            double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
            static const double dirs[4][2] = { { 1, 0 }, { 0, 1 }, { 0.6, -0.8 }, { -0.8, -0.6 } };
            for (int k = 0; k < 4; k++) {
                QtHit a, b;
                bool ha = qt_ray(qt, cx, cy, dirs[k][0], dirs[k][1], 2000, &a);
                bool hb = qt_ray_brute(qt, cx, cy, dirs[k][0], dirs[k][1], 2000, &b);
                if (ha != hb || (ha && (a.seg != b.seg || a.t != b.t))) abort();
            }
        }
        qt_free(qt);
    }
    map_world_free(&w);
    return 0;
}
