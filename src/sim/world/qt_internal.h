/*
 * qt_internal.h - the quad tree's representation, shared by qt.c and the
 * file reader/writer qt_file.c only.
 */
#ifndef QT_INTERNAL_H
#define QT_INTERNAL_H

#include "sim/world/qt.h"

#define QT_NONE UINT32_MAX
#define DIR_MAX_DEPTH 9          /* leaf index: 4^9 cells, 2 MB */
#define DIR_LEVEL_BITS 4         /* QtCell.cnt_level: cnt << 4 | level */
#define DIR_CNT_MAX (UINT32_MAX >> DIR_LEVEL_BITS)

typedef struct QtNode {
    uint32_t child; /* first of the four children, or QT_NONE */
    uint32_t off;   /* this node's links: index[off .. off+cnt) */
    uint32_t cnt;
    uint32_t goff;  /* leaves: their geometry, blocks lgeo[goff ..) */
} QtNode;

typedef struct QtSeg {
    double x1, y1, dx, dy;
} QtSeg;

/* A segment as the reference kernel (brute force) reads it. */
typedef struct QtLeafSeg {
    double x1, y1, dx, dy;
    uint32_t id, pad;
} QtLeafSeg;

/* A leaf's segments as the tree's ray kernel reads them: QT_LANES at a
 * time, each field a small array aligned for a vector register (two
 * doubles fill an SSE2 register; blocks of four were slower, the padding
 * costing more than the wider loop saved).  The last block of a leaf is
 * padded with segments of length 0 (id QT_NONE), which no ray hits. */
#define QT_LANES 2
typedef struct QtBlock {
    _Alignas(16) double x1[QT_LANES];
    double y1[QT_LANES], dx[QT_LANES], dy[QT_LANES];
    uint32_t id[QT_LANES];
} QtBlock;

/* The same, QT_WIDE_LANES at a time, for CPUs with 256-bit vectors (AVX):
 * a tree chooses one layout when it is built (qt_wide_lanes), so that
 * neither kind of CPU pays for the other's padding. */
#define QT_WIDE_LANES 4
typedef struct QtBlockW {
    _Alignas(32) double x1[QT_WIDE_LANES];
    double y1[QT_WIDE_LANES], dx[QT_WIDE_LANES], dy[QT_WIDE_LANES];
    uint32_t id[QT_WIDE_LANES];
} QtBlockW;

/* A cell of the leaf grid as the ray walk reads it: the level of the
 * deepest quadrant holding it and, for a leaf, its segment blocks
 * lgeo[off .. off + cnt) (cnt is 0 for an empty quadrant of any level). */
typedef struct QtCell {
    uint32_t off;
    uint32_t cnt_level;
} QtCell;

struct Qt {
    const MapWorld *w;
    double extent, leaf, inv_leaf;
    int depth;
    uint32_t cells;  /* leaves along one side: 2^depth */
    uint32_t lanes;  /* QT_LANES, or QT_WIDE_LANES for wide blocks */
    QtNode *nodes;
    uint8_t *level;  /* depth of each node */
    uint32_t nnode;
    uint32_t *index;
    uint32_t nindex;
    QtSeg *geo;      /* every segment, by index */
    uint32_t nseg;
    QtLeafSeg *all;  /* every segment, by index (brute force) */
    QtBlock *lgeo;   /* leaf copies, in blocks: a leaf's start at goff */
    QtBlockW *lgeow; /* or in wide blocks (lgeo is then NULL) */
    QtCell *dir;     /* leaf index (NULL for deep trees) */
    uint32_t *stamp; /* de-duplication of rectangle queries */
    uint32_t epoch;
};

/* Whether trees built from now on use wide blocks: -1 (the default) if
 * the CPU has AVX, 0 never, 1 always where the build has the wide kernel
 * (for the tests, which check both kernels on one machine).  Returns
 * whether they will. */
bool qt_wide_lanes(int mode);

Qt *qt_new_empty(const MapWorld *w, double extent, int depth);
int qt_adopt_builder_arrays(Qt *qt, const void *bnodes, uint32_t n);
/* Take ownership of stored arrays after checking them (qt_file.c). */
int qt_from_arrays(Qt *qt, QtNode *nodes, uint32_t nnode, uint32_t *index, uint32_t nindex,
                   char *err, size_t errlen);
void qt_arrays(const Qt *qt, const QtNode **nodes, uint32_t *nnode, const uint32_t **index,
               uint32_t *nindex);

#endif
