/*
 * map_world.c - the flat world: loading by file type, lookups, teardown.
 *
 * map_load() is what every program calls with a user's MAP argument: it
 * reads the file whole through the bounded reader (src/api/host/infile.h:
 * a limit, stdin once, the input recorded so no output may replace it),
 * sniffs the first bytes, so a .qt file (binary, see qt_file.c) and a text
 * map are accepted wherever a map is, whatever their names.
 */
#include "sim/world/map.h"
#include "sim/world/qt.h"

#include "api/host/infile.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

void map_world_free(MapWorld *w)
{
    free(w->surfaces);
    free(w->segs);
    free(w->tris);
    free(w->groups);
    memset(w, 0, sizeof *w);
}

int map_surface_find(const MapWorld *w, const char *name)
{
    for (size_t i = 0; i < w->nsurf; i++) {
        if (strcmp(w->surfaces[i].name, name) == 0) return (int)i;
    }
    return -1;
}

bool map_bounds(const MapWorld *w, double *x0, double *y0, double *x1, double *y1)
{
    if (w->nseg == 0) return false;
    double a = w->segs[0].x1, b = w->segs[0].y1, c = a, d = b;
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        double xs[2] = { s->x1, s->x2 }, ys[2] = { s->y1, s->y2 };
        for (int k = 0; k < 2; k++) {
            if (xs[k] < a) a = xs[k];
            if (xs[k] > c) c = xs[k];
            if (ys[k] < b) b = ys[k];
            if (ys[k] > d) d = ys[k];
        }
    }
    *x0 = a, *y0 = b, *x1 = c, *y1 = d;
    return true;
}

/* Read a whole file (or stdin), bounded (src/api/host/infile.h). */
static int slurp(const char *path, uint8_t **buf, size_t *len, char *err, size_t errlen)
{
    char *data;
    if (infile_read(path, "a map", INFILE_MAP, 0, &data, len, err, errlen) != 0) return -1;
    *buf = (uint8_t *)data;
    return 0;
}

/* A .qt image, or what is left of one: its magic, a truncated magic, or a
 * name ending in .qt (so an emptied .qt file is refused, not read as an
 * empty text map). */
static bool looks_like_qt(const char *path, const uint8_t *buf, size_t len)
{
    size_t pl = strlen(path);
    if (pl > 3 && strcmp(path + pl - 3, ".qt") == 0) return true;
    if (len >= 4) return memcmp(buf, QT_MAGIC, 4) == 0;
    return len > 0 && memcmp(buf, QT_MAGIC, len) == 0;
}

/* A slurped text as a stream; an empty one reads as one blank line
 * (fmemopen refuses a size of 0; slurp's buffer always has room). */
static FILE *text_stream(uint8_t *buf, size_t len)
{
    if (len == 0) buf[0] = '\n';
    return fmemopen(buf, len ? len : 1, "r");
}

int map_load_tree(const char *path, MapWorld *out, Qt **tree, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (tree) *tree = NULL;
    uint8_t *buf;
    size_t len;
    if (slurp(path, &buf, &len, err, errlen) != 0) return -1;
    const char *name = strcmp(path, "-") == 0 ? "-" : path;
    int rc;
    if (looks_like_qt(path, buf, len)) {
        rc = qt_file_parse(buf, len, name, out, tree, err, errlen);
    } else {
        FILE *f = text_stream(buf, len);
        rc = f ? map_parse_file(f, name, out, err, errlen) : -1;
        if (f) fclose(f);
        if (rc == 0 && tree) {
            *tree = qt_build(out, MAP_WORLD_CM, QT_DEFAULT_DEPTH, err, errlen);
            if (*tree == NULL) {
                map_world_free(out);
                rc = -1;
            }
        }
    }
    free(buf);
    return rc;
}

int map_load(const char *path, MapWorld *out, char *err, size_t errlen)
{
    return map_load_tree(path, out, NULL, err, errlen);
}

int map_load_many(const char *const *paths, size_t n, MapWorld *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (n == 1) return map_load(paths[0], out, err, errlen);
    if (n == 0 || n > 64) {
        snprintf(err, errlen, "map: %s", n ? "more than 64 inputs" : "no input");
        return -1;
    }
    uint8_t *bufs[64] = { 0 };
    FILE *fs[64] = { 0 };
    int rc = 0;
    for (size_t i = 0; i < n && rc == 0; i++) {
        size_t len;
        if (slurp(paths[i], &bufs[i], &len, err, errlen) != 0) {
            rc = -1;
        } else if (looks_like_qt(paths[i], bufs[i], len)) {
            snprintf(err, errlen, "%s: a .qt file cannot be combined with other inputs", paths[i]);
            rc = -1;
        } else {
            fs[i] = text_stream(bufs[i], len);
            if (fs[i] == NULL) {
                snprintf(err, errlen, "%s: cannot read", paths[i]);
                rc = -1;
            }
        }
    }
    if (rc == 0) rc = map_parse_files(fs, paths, n, out, err, errlen);
    for (size_t i = 0; i < n; i++) {
        if (fs[i]) fclose(fs[i]);
        free(bufs[i]);
    }
    return rc;
}
