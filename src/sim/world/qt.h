/*
 * qt.h - the thesis's quad tree over a world's segments, and its file.
 *
 * The root covers extent x extent cm (12800 by default) and splits `depth`
 * levels (7: 100 cm leaves).  Every segment is linked in every quadrant it
 * overlaps at every level.  Queries: the thesis's rectangle descent
 * (candidates, and exact), the first hit of a ray, and brute-force
 * equivalents for tests and benchmarks.  A tree refers to the MapWorld it
 * was built from; keep the world alive and unchanged while the tree lives.
 * Queries use a scratch stamp inside the tree: one thread at a time.
 */
#ifndef QT_H
#define QT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "sim/world/map.h"

#define QT_MAGIC "NBQT"
#define QT_DEFAULT_DEPTH 7
#define QT_MAX_DEPTH 12

typedef struct Qt Qt;

typedef struct QtHit {
    double t;      /* distance from the ray origin, cm */
    uint32_t seg;  /* index into the world's segments */
    double x, y;   /* the hit point */
} QtHit;

/* A growable list of segment indices, filled by the rectangle queries. */
typedef struct QtList {
    uint32_t *ids;
    size_t n, cap;
} QtList;

typedef struct QtStats {
    uint32_t nodes;          /* allocated quadrants */
    uint32_t nodes_used;     /* quadrants holding at least one segment */
    uint32_t leaves_used;    /* leaves holding at least one segment */
    uint32_t links;          /* segment links over all levels */
    uint32_t leaf_links;     /* links at the leaf level */
    uint32_t max_leaf;       /* most segments in one leaf */
    uint32_t per_level[QT_MAX_DEPTH + 1]; /* used quadrants per level */
    uint64_t bytes;          /* heap memory of the tree and its ray data */
} QtStats;

/* Build the tree.  Fails (message "SOURCE:LINE: ...") if a segment lies
 * outside [0, extent) or the arguments are out of range. */
Qt *qt_build(const MapWorld *w, double extent, int depth, char *err, size_t errlen);
void qt_free(Qt *qt);

const MapWorld *qt_world(const Qt *qt);
double qt_extent(const Qt *qt);
int qt_depth(const Qt *qt);
void qt_stats(const Qt *qt, QtStats *st);

/* First segment hit by the ray from (x, y) along the unit vector (dx, dy)
 * within `max` cm.  Ties go to the lowest segment index.  False: no hit. */
bool qt_ray(const Qt *qt, double x, double y, double dx, double dy, double max, QtHit *hit);
bool qt_ray_brute(const Qt *qt, double x, double y, double dx, double dy, double max, QtHit *hit);

/* The thesis's rectangle query: append to `out` (without duplicates) every
 * segment linked in the quadrants the descent stops at.  A superset of the
 * segments touching the rectangle.  Returns 0, or -1 out of memory. */
int qt_candidates(Qt *qt, double x0, double y0, double x1, double y1, QtList *out);

/* Cheaper than qt_candidates where order and repeats do not matter: the
 * segments of every leaf that meets the closed rectangle, leaf by leaf (a
 * segment in several such leaves comes several times).  A superset of the
 * segments touching it.  Returns 0, or -1 out of memory. */
int qt_leaf_segments(Qt *qt, double x0, double y0, double x1, double y1, QtList *out);

/* The segments that touch the closed rectangle, in index order. */
int qt_query(Qt *qt, double x0, double y0, double x1, double y1, QtList *out);
int qt_query_brute(const Qt *qt, double x0, double y0, double x1, double y1, QtList *out);

/* Does segment i touch the closed rectangle? */
bool qt_seg_touches_rect(const Qt *qt, uint32_t i, double x0, double y0, double x1, double y1);

void qt_list_free(QtList *l);

/* ---- the .qt file (qt_file.c, docs/qt-format.md) ------------------------- */

/* Write world and tree.  Returns 0, or -1 with a message. */
int qt_file_write(FILE *f, const MapWorld *w, const Qt *qt, char *err, size_t errlen);

/* Parse a .qt image held in memory: fills *w, and *tree (if not NULL) with
 * the stored tree.  Every count, offset and index is checked; a truncated,
 * corrupt or hostile image is refused with "NAME: message". */
int qt_file_parse(const uint8_t *buf, size_t len, const char *name, MapWorld *w, Qt **tree,
                  char *err, size_t errlen);

/* Load a .map (building the tree with the default extent and depth) or a
 * .qt file (with its own tree), telling them apart by content.  `tree` may
 * be NULL.  The tree points at *out: do not move or copy *out while it is
 * in use. */
int map_load_tree(const char *path, MapWorld *out, Qt **tree, char *err, size_t errlen);

/* Save to a path atomically (temp file + rename): nothing is left behind
 * on failure. */
int qt_file_save(const char *path, const MapWorld *w, const Qt *qt, char *err, size_t errlen);

#endif
