/*
 * qt.c - the quad tree: build, rectangle queries, ray casts.
 *
 * Layout.  Nodes live in one array; a node's four children are allocated
 * together (child, child+1, child+2, child+3 are the SW, SE, NW, NE
 * quadrants) and always come after their parent, so a tree can be checked
 * in one pass.  Each node's segment links are a range of one index array.
 * Leaves additionally keep a private copy of their segments' geometry, so a
 * ray cast reads one contiguous run per leaf instead of chasing indices;
 * the copies are stored field by field in blocks of QT_LANES segments,
 * which the tree's ray kernel tests without branches in vector registers
 * (blocks of QT_WIDE_LANES, tested in 256-bit registers, where the CPU
 * has AVX: a tree picks its layout when it is built, and qt_ray the walk
 * compiled for it).
 *
 * The leaf copies serve the sonar's rectangles too (qt_leaf_segments: the
 * segments of the leaves under a rectangle, with the leaf index).
 *
 * Rays walk the leaf grid in the order the ray crosses it (Amanatides and
 * Woo).  Each cell's quadrant - where the descent from the root would stop
 * - comes from a leaf index in one load (deep trees descend); when that is
 * an empty quadrant above the leaves the ray jumps over the whole
 * quadrant, and from a leaf it steps one cell with no division.  A hit
 * found in a cell is final once it lies before the cell's exit, because
 * any nearer hit would lie in a cell already visited and every segment is
 * linked in every leaf it touches (rounding in the walk moves a cell edge
 * by far less than the links' widening, LINK_EPS).  The brute-force
 * functions keep the plain scalar kernel; the tree's kernel rules most
 * segments out by multiplying where it divides (with a margin that rules
 * out no hit), and performs the very same floating-point operations on
 * the rest, so both give identical answers, ties broken by the lower
 * segment index.
 */
#include "sim/world/qt.h"
#include "sim/world/qt_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

/* For the parts of the ray walk that both kernels' copies of it inline. */
#ifdef __GNUC__
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

#define LINK_EPS 1e-7 /* quadrants are widened this much when linking */
/* A ray whose direction (a unit vector) crosses a segment at under this
 * many radians runs along it and does not see it.  Rounding leaves a
 * collinear ray a cross product of 1e-14 or so rather than 0, which would
 * otherwise make a hit at distance 0 from a ray that starts on the
 * segment's line beyond its end. */
#define PARALLEL_EPS 1e-9

/* ---- geometry ------------------------------------------------------------ */

static void seg_geo(const MapSeg *s, QtSeg *g)
{
    g->x1 = s->x1;
    g->y1 = s->y1;
    g->dx = s->x2 - s->x1;
    g->dy = s->y2 - s->y1;
}

/* Does the segment touch the closed box?  Liang-Barsky clipping. */
static bool seg_box(double x1, double y1, double dx, double dy, double bx0, double by0, double bx1,
                    double by1)
{
    double t0 = 0, t1 = 1;
    const double p[4] = { -dx, dx, -dy, dy };
    const double q[4] = { x1 - bx0, bx1 - x1, y1 - by0, by1 - y1 };
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0) {
            if (q[i] < 0) return false;
        } else {
            double r = q[i] / p[i];
            if (p[i] < 0) {
                if (r > t1) return false;
                if (r > t0) t0 = r;
            } else {
                if (r < t0) return false;
                if (r < t1) t1 = r;
            }
        }
    }
    return true;
}

/* The reference ray kernel (brute force): ray P + t R against each
 * segment S + u D (0 <= u <= 1) of g[0..n), keeping the nearest hit within
 * max in *bt, *bid (ties go to the lower index).  The signs are tested
 * before the one division, which only an actual hit pays. */
static void ray_segs(double px, double py, double rx, double ry, double max, const QtLeafSeg *g, size_t n,
                     double *bt, uint32_t *bid)
{
    for (size_t k = 0; k < n; k++) {
        double d = rx * g[k].dy - ry * g[k].dx;
        if (!(fabs(d) > PARALLEL_EPS * (fabs(g[k].dx) + fabs(g[k].dy)))) continue; /* parallel */
        double wx = g[k].x1 - px, wy = g[k].y1 - py;
        double t = wx * g[k].dy - wy * g[k].dx;
        double u = wx * ry - wy * rx;
        if (d > 0) {
            if (t < 0 || u < 0 || u > d) continue;
        } else {
            if (t > 0 || u > 0 || u < d) continue;
        }
        t /= d;
        if (t <= max && (t < *bt || (t == *bt && g[k].id < *bid))) {
            *bt = t;
            *bid = g[k].id;
        }
    }
}

/* The tree's kernel decides with multiplications only and leaves the
 * division to the few candidates that may win.  The test of a lane is
 * ray_segs's, with the same products and differences, but without a
 * branch per segment (the tests' outcomes are unpredictable, and
 * mispredicted branches cost more than the tests) and QT_LANES segments
 * at a time: in SSE2 registers on x86-64 (written out in its intrinsics,
 * since compilers turn the masks of a portable vector loop into far more
 * instructions), else in a plain loop.  Taking d's sign off d, t and u is
 * exact and turns the two sign cases into one.  Instead of t / d <= lim
 * it asks t <= lim * d, with lim widened by WIDEN (a few rounding steps:
 * more than the product and the quotient can round) or t <= TINY (where
 * a product could lose its precision), so that it lets through every lane
 * whose quotient is within lim, and a few more: the lanes that may hit.
 * Its parallel test is only d > 0 (ray_segs's, a threshold on d, costs
 * four more instructions a block).  Only the lanes let through (about one
 * a ray) pay for the division, the parallel test and the exact
 * comparisons of ray_segs, which the tree's answers therefore share;
 * they are taken lowest lane first by their mask's bits, so that the
 * usual single candidate costs no branch for each lane it is not in. */
#define WIDEN (1 + 1e-15)
#define TINY 1e-300

/* The ray as the kernel takes it. */
typedef struct RayK {
#ifdef __SSE2__
    __m128d px, py, rx, ry;
#else
    double px, py, rx, ry;
#endif
} RayK;

static inline RayK ray_k(double px, double py, double rx, double ry)
{
#ifdef __SSE2__
    return (RayK){ _mm_set1_pd(px), _mm_set1_pd(py), _mm_set1_pd(rx), _mm_set1_pd(ry) };
#else
    return (RayK){ px, py, rx, ry };
#endif
}

#ifdef __SSE2__
/* lim * WIDEN in every lane, and a block's t and d (signs removed). */
typedef __m128d Lim;
typedef struct Lanes {
    __m128d t, d;
} Lanes;

static inline Lim lim_k(double lim) { return _mm_set1_pd(lim * WIDEN); }

/* The lanes of block b that may hit within lim, as bits, and their t and
 * d in *l.  A superset of the lanes ray_segs accepts: d > 0 stands for
 * its parallel test (which lanes_take makes for the few let through), and
 * t >= 0 and u >= 0 are decided as one minimum. */
static inline int block_lanes(const RayK *r, Lim limw, const QtBlock *b, Lanes *l)
{
    const __m128d sign_bit = _mm_set1_pd(-0.0), zero = _mm_setzero_pd();
    __m128d x1 = _mm_load_pd(b->x1), y1 = _mm_load_pd(b->y1), dx = _mm_load_pd(b->dx), dy = _mm_load_pd(b->dy);
    __m128d d = _mm_sub_pd(_mm_mul_pd(r->rx, dy), _mm_mul_pd(r->ry, dx));
    __m128d wx = _mm_sub_pd(x1, r->px), wy = _mm_sub_pd(y1, r->py);
    __m128d t = _mm_sub_pd(_mm_mul_pd(wx, dy), _mm_mul_pd(wy, dx));
    __m128d u = _mm_sub_pd(_mm_mul_pd(wx, r->ry), _mm_mul_pd(wy, r->rx));
    __m128d sign = _mm_and_pd(d, sign_bit);
    __m128d sd = _mm_xor_pd(d, sign), st = _mm_xor_pd(t, sign), su = _mm_xor_pd(u, sign);
    __m128d ok = _mm_and_pd(_mm_cmpgt_pd(sd, zero), _mm_cmpge_pd(_mm_min_pd(st, su), zero));
    __m128d within = _mm_cmple_pd(st, _mm_max_pd(_mm_mul_pd(limw, sd), _mm_set1_pd(TINY)));
    l->t = st;
    l->d = sd;
    return _mm_movemask_pd(_mm_and_pd(_mm_and_pd(ok, _mm_cmple_pd(su, sd)), within));
}

static inline void lanes_get(const Lanes *l, double at[QT_LANES], double ad[QT_LANES])
{
    _mm_storeu_pd(at, l->t);
    _mm_storeu_pd(ad, l->d);
}
#else
typedef double Lim;
typedef struct Lanes {
    double t[QT_LANES], d[QT_LANES];
} Lanes;

static inline Lim lim_k(double lim) { return lim * WIDEN; }

static inline int block_lanes(const RayK *r, Lim limw, const QtBlock *b, Lanes *l)
{
    int mask = 0;
    for (int j = 0; j < QT_LANES; j++) {
        double d = r->rx * b->dy[j] - r->ry * b->dx[j];
        double wx = b->x1[j] - r->px, wy = b->y1[j] - r->py;
        double t = wx * b->dy[j] - wy * b->dx[j];
        double u = wx * r->ry - wy * r->rx;
        double s = copysign(1.0, d), sd = d * s, st = t * s, su = u * s;
        int ok = (sd > 0) & (st >= 0) & (su >= 0) & (su <= sd) & ((st <= limw * sd) | (st <= TINY));
        l->t[j] = st;
        l->d[j] = sd;
        mask |= ok << j;
    }
    return mask;
}

static inline void lanes_get(const Lanes *l, double at[QT_LANES], double ad[QT_LANES])
{
    memcpy(at, l->t, sizeof l->t);
    memcpy(ad, l->d, sizeof l->d);
}
#endif

/* The lanes `ok` of block b, let through by block_lanes, with ray_segs's
 * parallel test, quotient and comparisons against lim = min(max, best).
 * True if the best moved. */
static inline bool lane_take(double t, double d, double dx, double dy, uint32_t id, double lim, double *bt,
                             uint32_t *bid)
{
    if (!(d > PARALLEL_EPS * (fabs(dx) + fabs(dy)))) return false;
    double q = t / d;
    if (q <= lim && (q < *bt || (q == *bt && id < *bid))) {
        *bt = q;
        *bid = id;
        return true;
    }
    return false;
}

/* The lowest lane set in a non-zero mask. */
static inline int lowest_lane(int ok)
{
#ifdef __GNUC__
    return __builtin_ctz((unsigned)ok);
#else
    int j = 0;
    while (!(ok >> j & 1)) j++;
    return j;
#endif
}

static bool lanes_take(const QtBlock *b, int ok, const Lanes *l, double lim, double *bt, uint32_t *bid)
{
    double at[QT_LANES], ad[QT_LANES];
    bool moved = false;
    lanes_get(l, at, ad);
    for (; ok; ok &= ok - 1) { /* the lanes let through, usually one: no branch per lane */
        int j = lowest_lane(ok);
        moved |= lane_take(at[j], ad[j], b->dx[j], b->dy[j], b->id[j], lim, bt, bid);
    }
    return moved;
}

/* Blocks b[0..n) against the ray, as ray_segs (lim is NaN if max is, as
 * then ray_segs accepts nothing). */
static inline void ray_blocks(const RayK *r, double max, const QtBlock *b, size_t n, double *bt, uint32_t *bid)
{
    double lim = max >= *bt ? *bt : max;
    Lim limw = lim_k(lim);
    for (size_t k = 0; k < n; k++) {
        Lanes l;
        int ok = block_lanes(r, limw, &b[k], &l);
        if (ok && lanes_take(&b[k], ok, &l, lim, bt, bid)) {
            lim = max >= *bt ? *bt : max; /* for the next block */
            limw = lim_k(lim);
        }
    }
}

/* The wide kernel: block_lanes's very operations, QT_WIDE_LANES lanes at
 * a time in AVX registers, compiled for AVX alone (the rest of the
 * program stays baseline x86-64) and chosen at run time, when a tree is
 * built, by whether the CPU has it.  Each lane's arithmetic is the same
 * IEEE operations as in block_lanes (AVX without FMA: no product is
 * fused), so both kernels let through supersets of ray_segs's hits and
 * give the same answers.  Compilers without GCC's target attribute, and
 * CPUs other than x86, keep the narrow kernel only. */
#if defined(__SSE2__) && defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define QT_WIDE 1
#include <immintrin.h>
#define WIDE_TARGET __attribute__((target("avx")))

typedef struct RayW {
    __m256d px, py, rx, ry;
} RayW;

typedef struct LanesW {
    __m256d t, d;
} LanesW;

WIDE_TARGET static inline int blockw_lanes(const RayW *r, __m256d limw, const QtBlockW *b, LanesW *l)
{
    const __m256d sign_bit = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
    __m256d x1 = _mm256_load_pd(b->x1), y1 = _mm256_load_pd(b->y1), dx = _mm256_load_pd(b->dx),
            dy = _mm256_load_pd(b->dy);
    __m256d d = _mm256_sub_pd(_mm256_mul_pd(r->rx, dy), _mm256_mul_pd(r->ry, dx));
    __m256d wx = _mm256_sub_pd(x1, r->px), wy = _mm256_sub_pd(y1, r->py);
    __m256d t = _mm256_sub_pd(_mm256_mul_pd(wx, dy), _mm256_mul_pd(wy, dx));
    __m256d u = _mm256_sub_pd(_mm256_mul_pd(wx, r->ry), _mm256_mul_pd(wy, r->rx));
    __m256d sign = _mm256_and_pd(d, sign_bit);
    __m256d sd = _mm256_xor_pd(d, sign), st = _mm256_xor_pd(t, sign), su = _mm256_xor_pd(u, sign);
    /* the predicates of SSE2's cmpgt, cmpge and cmple: ordered, so NaN fails */
    __m256d ok = _mm256_and_pd(_mm256_cmp_pd(sd, zero, _CMP_GT_OS),
                               _mm256_cmp_pd(_mm256_min_pd(st, su), zero, _CMP_GE_OS));
    __m256d lim = _mm256_max_pd(_mm256_mul_pd(limw, sd), _mm256_set1_pd(TINY));
    __m256d within = _mm256_cmp_pd(st, lim, _CMP_LE_OS);
    l->t = st;
    l->d = sd;
    return _mm256_movemask_pd(_mm256_and_pd(_mm256_and_pd(ok, _mm256_cmp_pd(su, sd, _CMP_LE_OS)), within));
}

WIDE_TARGET static bool lanesw_take(const QtBlockW *b, int ok, const LanesW *l, double lim, double *bt,
                                    uint32_t *bid)
{
    double at[QT_WIDE_LANES], ad[QT_WIDE_LANES];
    bool moved = false;
    _mm256_storeu_pd(at, l->t);
    _mm256_storeu_pd(ad, l->d);
    for (; ok; ok &= ok - 1) { /* the lanes let through, usually one: no branch per lane */
        int j = lowest_lane(ok);
        moved |= lane_take(at[j], ad[j], b->dx[j], b->dy[j], b->id[j], lim, bt, bid);
    }
    return moved;
}

/* ray_blocks over wide blocks. */
WIDE_TARGET static inline void rayw_blocks(const RayW *r, double max, const QtBlockW *b, size_t n, double *bt,
                                           uint32_t *bid)
{
    double lim = max >= *bt ? *bt : max;
    __m256d limw = _mm256_set1_pd(lim * WIDEN);
    for (size_t k = 0; k < n; k++) {
        LanesW l;
        int ok = blockw_lanes(r, limw, &b[k], &l);
        if (ok && lanesw_take(&b[k], ok, &l, lim, bt, bid)) {
            lim = max >= *bt ? *bt : max;
            limw = _mm256_set1_pd(lim * WIDEN);
        }
    }
}

static bool cpu_wide(void) { return __builtin_cpu_supports("avx"); }
#else
#define QT_WIDE 0
static bool cpu_wide(void) { return false; }
#endif

static int wide_mode = -1;

static bool use_wide(void) { return QT_WIDE && (wide_mode > 0 || (wide_mode < 0 && cpu_wide())); }

bool qt_wide_lanes(int mode)
{
    wide_mode = mode;
    return use_wide();
}

static void leafseg_set(QtLeafSeg *l, const QtSeg *g, uint32_t id)
{
    *l = (QtLeafSeg){ g->x1, g->y1, g->dx, g->dy, id, 0 };
}

/* ---- building -------------------------------------------------------------- */

typedef struct BNode {
    uint32_t child;
    uint32_t *ids;
    uint32_t n, cap;
} BNode;

typedef struct Builder {
    BNode *nodes;
    uint32_t n, cap;
    const QtSeg *geo;
    int depth;
    double extent;
    bool oom;
} Builder;

static uint32_t bnode_new4(Builder *b)
{
    if (b->n + 4 > b->cap) {
        uint32_t ncap = b->cap ? b->cap * 2 : 64;
        while (ncap < b->n + 4) ncap *= 2;
        BNode *nn = realloc(b->nodes, (size_t)ncap * sizeof *nn);
        if (nn == NULL) {
            b->oom = true;
            return QT_NONE;
        }
        b->nodes = nn;
        b->cap = ncap;
    }
    uint32_t first = b->n;
    for (int i = 0; i < 4; i++) b->nodes[b->n++] = (BNode){ QT_NONE, NULL, 0, 0 };
    return first;
}

static void bnode_link(Builder *b, uint32_t node, uint32_t id)
{
    BNode *nd = &b->nodes[node];
    if (nd->n == nd->cap) {
        uint32_t ncap = nd->cap ? nd->cap * 2 : 4;
        uint32_t *ni = realloc(nd->ids, (size_t)ncap * sizeof *ni);
        if (ni == NULL) {
            b->oom = true;
            return;
        }
        nd->ids = ni;
        nd->cap = ncap;
    }
    nd->ids[nd->n++] = id;
}

static void insert(Builder *b, uint32_t node, int level, double bx, double by, double size, uint32_t id)
{
    bnode_link(b, node, id);
    if (level == b->depth || b->oom) return;
    double h = size / 2;
    const QtSeg *g = &b->geo[id];
    for (int q = 0; q < 4; q++) {
        double qx = bx + (q & 1) * h, qy = by + (q >> 1) * h;
        if (!seg_box(g->x1, g->y1, g->dx, g->dy, qx - LINK_EPS, qy - LINK_EPS, qx + h + LINK_EPS, qy + h + LINK_EPS))
            continue;
        if (b->nodes[node].child == QT_NONE) {
            uint32_t c = bnode_new4(b);
            if (c == QT_NONE) return;
            b->nodes[node].child = c;
        }
        insert(b, b->nodes[node].child + (uint32_t)q, level + 1, qx, qy, h, id);
    }
}

/* The blocks (of the tree's lanes) that hold cnt segments. */
static uint32_t blocks_of(const Qt *qt, uint32_t cnt) { return cnt / qt->lanes + (cnt % qt->lanes != 0); }

/* The leaf index: for each cell of the leaf grid, the deepest quadrant
 * that holds it - its level and, for a leaf, where its segment copies lie
 * - so that a ray finds its cell's segments in one load instead of a
 * descent from the root.  It is exactly the descent memoised, and is kept
 * only for trees up to DIR_MAX_DEPTH (2 MB); deeper trees descend. */
static void dir_fill(Qt *qt, uint32_t node, int level, uint32_t cx, uint32_t cy)
{
    uint32_t w = 1u << (qt->depth - level);
    const QtNode *nd = &qt->nodes[node];
    if (level == qt->depth || nd->child == QT_NONE) {
        uint32_t cnt = level == qt->depth ? blocks_of(qt, nd->cnt) : 0;
        QtCell e = { .off = nd->goff, .cnt_level = cnt << DIR_LEVEL_BITS | (uint32_t)level };
        for (uint32_t y = cy; y < cy + w; y++) {
            for (uint32_t x = cx; x < cx + w; x++) qt->dir[y << qt->depth | x] = e;
        }
        return;
    }
    for (uint32_t q = 0; q < 4; q++) {
        dir_fill(qt, nd->child + q, level + 1, cx + (q & 1) * (w / 2), cy + (q >> 1) * (w / 2));
    }
}

static int build_dir(Qt *qt)
{
    free(qt->dir);
    qt->dir = NULL;
    if (qt->depth > DIR_MAX_DEPTH) return 0;
    for (uint32_t i = 0; i < qt->nnode; i++) {
        if (qt->nodes[i].cnt > DIR_CNT_MAX) return 0; /* cannot be packed: descend */
    }
    qt->dir = malloc(sizeof *qt->dir << (2 * qt->depth));
    if (qt->dir == NULL) return -1;
    dir_fill(qt, 0, 0, 0, 0);
    return 0;
}

/* Lane j of a leaf's copy: the segment's geometry and id, or past the
 * leaf's end a segment of length 0 (which no ray hits) and QT_NONE. */
static uint32_t leaf_lane(const Qt *qt, const QtNode *nd, uint32_t j, QtSeg *g)
{
    if (j >= nd->cnt) {
        *g = (QtSeg){ 0, 0, 0, 0 };
        return QT_NONE;
    }
    uint32_t id = qt->index[nd->off + j];
    *g = qt->geo[id];
    return id;
}

/* Copy a leaf's segments into its blocks, padding the last one. */
static void leaf_blocks(const Qt *qt, const QtNode *nd, QtBlock *b)
{
    for (uint32_t j = 0; j < blocks_of(qt, nd->cnt) * QT_LANES; j++) {
        QtBlock *k = &b[j / QT_LANES];
        uint32_t l = j % QT_LANES;
        QtSeg g;
        k->id[l] = leaf_lane(qt, nd, j, &g);
        k->x1[l] = g.x1, k->y1[l] = g.y1, k->dx[l] = g.dx, k->dy[l] = g.dy;
    }
}

/* The same into wide blocks. */
static void leaf_blocks_wide(const Qt *qt, const QtNode *nd, QtBlockW *b)
{
    for (uint32_t j = 0; j < blocks_of(qt, nd->cnt) * QT_WIDE_LANES; j++) {
        QtBlockW *k = &b[j / QT_WIDE_LANES];
        uint32_t l = j % QT_WIDE_LANES;
        QtSeg g;
        k->id[l] = leaf_lane(qt, nd, j, &g);
        k->x1[l] = g.x1, k->y1[l] = g.y1, k->dx[l] = g.dx, k->dy[l] = g.dy;
    }
}

/* Derived data (leaf geometry, leaf index, stamps) from the node and
 * index arrays. */
static int finish_tree(Qt *qt)
{
    uint64_t nblocks = 0;
    for (uint32_t i = 0; i < qt->nnode; i++) {
        if (qt->level[i] == qt->depth) nblocks += blocks_of(qt, qt->nodes[i].cnt);
    }
    if (nblocks >= QT_NONE) return -1;
    free(qt->lgeo);
    free(qt->lgeow);
    free(qt->all);
    free(qt->stamp);
    qt->lgeo = NULL;
    qt->lgeow = NULL;
    if (qt->lanes == QT_WIDE_LANES) /* aligned for their vectors */
        qt->lgeow = aligned_alloc(_Alignof(QtBlockW), ((size_t)nblocks + 1) * sizeof *qt->lgeow);
    else
        qt->lgeo = aligned_alloc(_Alignof(QtBlock), ((size_t)nblocks + 1) * sizeof *qt->lgeo);
    qt->all = malloc(((size_t)qt->nseg + 1) * sizeof *qt->all);
    qt->stamp = calloc((size_t)qt->nseg + 1, sizeof *qt->stamp);
    if ((qt->lgeo == NULL && qt->lgeow == NULL) || qt->all == NULL || qt->stamp == NULL) return -1;
    for (uint32_t i = 0; i < qt->nseg; i++) leafseg_set(&qt->all[i], &qt->geo[i], i);
    uint32_t k = 0;
    for (uint32_t i = 0; i < qt->nnode; i++) {
        QtNode *nd = &qt->nodes[i];
        nd->goff = k;
        if (qt->level[i] != qt->depth) continue;
        if (qt->lgeow) leaf_blocks_wide(qt, nd, qt->lgeow + k);
        else leaf_blocks(qt, nd, qt->lgeo + k);
        k += blocks_of(qt, nd->cnt);
    }

    return build_dir(qt);
}

static Qt *qt_alloc(const MapWorld *w, double extent, int depth)
{
    Qt *qt = calloc(1, sizeof *qt);
    if (qt == NULL) return NULL;
    qt->w = w;
    qt->extent = extent;
    qt->depth = depth;
    qt->cells = 1u << depth;
    qt->lanes = use_wide() ? QT_WIDE_LANES : QT_LANES;
    qt->leaf = extent / qt->cells;
    qt->inv_leaf = qt->cells / extent;
    qt->nseg = (uint32_t)w->nseg;
    qt->geo = malloc(((size_t)w->nseg + 1) * sizeof *qt->geo);
    if (qt->geo == NULL) {
        free(qt);
        return NULL;
    }
    for (size_t i = 0; i < w->nseg; i++) seg_geo(&w->segs[i], &qt->geo[i]);
    return qt;
}

static int check_args(const MapWorld *w, double extent, int depth, char *err, size_t errlen)
{
    if (!(extent > 0) || !isfinite(extent) || depth < 0 || depth > QT_MAX_DEPTH) {
        snprintf(err, errlen, "quad tree: extent must be positive and depth 0..%d", QT_MAX_DEPTH);
        return -1;
    }
    if (w->nseg >= QT_NONE) {
        snprintf(err, errlen, "quad tree: too many segments");
        return -1;
    }
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        double v[4] = { s->x1, s->y1, s->x2, s->y2 };
        for (int k = 0; k < 4; k++) {
            if (!(v[k] >= 0 && v[k] < extent)) {
                snprintf(err, errlen, "%s:%u: segment (%g %g)-(%g %g) lies outside the world [0, %g)",
                         w->source[0] ? w->source : "map", s->line, s->x1, s->y1, s->x2, s->y2, extent);
                return -1;
            }
        }
    }
    return 0;
}

Qt *qt_build(const MapWorld *w, double extent, int depth, char *err, size_t errlen)
{
    if (check_args(w, extent, depth, err, errlen) != 0) return NULL;
    Qt *qt = qt_alloc(w, extent, depth);
    Builder b = { .depth = depth, .extent = extent };
    if (qt == NULL) goto oom;
    b.geo = qt->geo;
    /* the root is node 0; its block of four starts it off (1..3 unused
     * siblings would waste space, so the root is allocated alone) */
    b.nodes = malloc(64 * sizeof *b.nodes);
    if (b.nodes == NULL) goto oom;
    b.cap = 64;
    b.nodes[0] = (BNode){ QT_NONE, NULL, 0, 0 };
    b.n = 1;
    for (uint32_t i = 0; i < qt->nseg && !b.oom; i++) insert(&b, 0, 0, 0, 0, extent, i);
    if (b.oom) goto oom;
    if (qt_adopt_builder_arrays(qt, b.nodes, b.n) != 0) goto oom;
    for (uint32_t i = 0; i < b.n; i++) free(b.nodes[i].ids);
    free(b.nodes);
    return qt;
oom:
    if (b.nodes) {
        for (uint32_t i = 0; i < b.n; i++) free(b.nodes[i].ids);
        free(b.nodes);
    }
    qt_free(qt);
    snprintf(err, errlen, "quad tree: out of memory");
    return NULL;
}

/* Flatten builder nodes into the tree's arrays and derive the rest. */
int qt_adopt_builder_arrays(Qt *qt, const void *bnodes, uint32_t n)
{
    const BNode *bn = bnodes;
    uint64_t total = 0;
    for (uint32_t i = 0; i < n; i++) total += bn[i].n;
    if (total >= QT_NONE) return -1;
    qt->nnode = n;
    qt->nindex = (uint32_t)total;
    qt->nodes = malloc((size_t)n * sizeof *qt->nodes);
    qt->level = malloc((size_t)n);
    qt->index = malloc(((size_t)total + 1) * sizeof *qt->index);
    if (qt->nodes == NULL || qt->level == NULL || qt->index == NULL) return -1;
    uint32_t off = 0;
    qt->level[0] = 0;
    for (uint32_t i = 0; i < n; i++) {
        qt->nodes[i] = (QtNode){ bn[i].child, off, bn[i].n, 0 };
        if (bn[i].n) memcpy(qt->index + off, bn[i].ids, (size_t)bn[i].n * sizeof *qt->index); /* ids is NULL when empty */
        off += bn[i].n;
        if (bn[i].child != QT_NONE) {
            for (uint32_t q = 0; q < 4; q++) qt->level[bn[i].child + q] = (uint8_t)(qt->level[i] + 1);
        }
    }
    return finish_tree(qt);
}

int qt_from_arrays(Qt *qt, QtNode *nodes, uint32_t nnode, uint32_t *index, uint32_t nindex,
                   char *err, size_t errlen)
{
    /* Structure first: every check here guards a later array access. */
    qt->nodes = nodes;
    qt->nnode = nnode;
    qt->index = index;
    qt->nindex = nindex;
    qt->level = malloc((size_t)nnode + 1);
    uint8_t *has_parent = calloc((size_t)nnode + 1, 1);
    if (qt->level == NULL || has_parent == NULL) {
        free(has_parent);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    int rc = -1;
    if (nnode == 0) {
        snprintf(err, errlen, "the tree has no root");
        goto out;
    }
    qt->level[0] = 0;
    for (uint32_t i = 0; i < nnode; i++) {
        const QtNode *nd = &nodes[i];
        if (i > 0 && !has_parent[i]) {
            snprintf(err, errlen, "node %u is not part of the tree", i);
            goto out;
        }
        if ((uint64_t)nd->off + nd->cnt > nindex) {
            snprintf(err, errlen, "node %u lists segments beyond the index (%u+%u > %u)", i, nd->off, nd->cnt, nindex);
            goto out;
        }
        if (nd->child == QT_NONE) continue;
        if (qt->level[i] >= qt->depth) {
            snprintf(err, errlen, "node %u has children below the leaf level", i);
            goto out;
        }
        if (nd->child <= i || (uint64_t)nd->child + 3 >= nnode) {
            snprintf(err, errlen, "node %u has children out of range (%u)", i, nd->child);
            goto out;
        }
        for (uint32_t q = 0; q < 4; q++) {
            if (has_parent[nd->child + q]) {
                snprintf(err, errlen, "node %u has two parents", nd->child + q);
                goto out;
            }
            has_parent[nd->child + q] = 1;
            qt->level[nd->child + q] = (uint8_t)(qt->level[i] + 1);
        }
    }
    for (uint32_t k = 0; k < nindex; k++) {
        if (index[k] >= qt->nseg) {
            snprintf(err, errlen, "index entry %u names segment %u of %u", k, index[k], qt->nseg);
            goto out;
        }
    }
    if (finish_tree(qt) != 0) {
        snprintf(err, errlen, "out of memory");
        goto out;
    }
    rc = 0;
out:
    free(has_parent);
    return rc;
}

void qt_free(Qt *qt)
{
    if (qt == NULL) return;
    free(qt->nodes);
    free(qt->level);
    free(qt->index);
    free(qt->geo);
    free(qt->lgeo);
    free(qt->lgeow);
    free(qt->all);
    free(qt->stamp);
    free(qt->dir);
    free(qt);
}

const MapWorld *qt_world(const Qt *qt) { return qt->w; }
double qt_extent(const Qt *qt) { return qt->extent; }
int qt_depth(const Qt *qt) { return qt->depth; }

void qt_stats(const Qt *qt, QtStats *st)
{
    memset(st, 0, sizeof *st);
    st->nodes = qt->nnode;
    for (uint32_t i = 0; i < qt->nnode; i++) {
        const QtNode *nd = &qt->nodes[i];
        st->links += nd->cnt;
        if (nd->cnt == 0) continue;
        st->nodes_used++;
        st->per_level[qt->level[i]]++;
        if (qt->level[i] == qt->depth) {
            st->leaves_used++;
            st->leaf_links += nd->cnt;
            if (nd->cnt > st->max_leaf) st->max_leaf = nd->cnt;
        }
    }
    uint64_t blocks = 0;
    for (uint32_t i = 0; i < qt->nnode; i++) {
        if (qt->level[i] == qt->depth) blocks += blocks_of(qt, qt->nodes[i].cnt);
    }
    size_t block_size = qt->lgeow ? sizeof *qt->lgeow : sizeof *qt->lgeo;
    st->bytes = (uint64_t)qt->nnode * (sizeof *qt->nodes + 1) + (uint64_t)qt->nindex * sizeof *qt->index +
                (uint64_t)qt->nseg * (sizeof *qt->geo + sizeof *qt->all + sizeof *qt->stamp) +
                (blocks + 1) * block_size + (qt->dir ? sizeof *qt->dir << (2 * qt->depth) : 0);
}

/* ---- rays ------------------------------------------------------------------- */

static bool make_hit(double x, double y, double dx, double dy, double bt, uint32_t bid, QtHit *hit)
{
    if (bid == QT_NONE) return false;
    if (hit) {
        hit->t = bt;
        hit->seg = bid;
        hit->x = x + dx * bt;
        hit->y = y + dy * bt;
    }
    return true;
}

bool qt_ray_brute(const Qt *qt, double x, double y, double dx, double dy, double max, QtHit *hit)
{
    double bt = INFINITY;
    uint32_t bid = QT_NONE;
    ray_segs(x, y, dx, dy, max, qt->all, qt->nseg, &bt, &bid);
    return make_hit(x, y, dx, dy, bt, bid, hit);
}

/* Parameter range [t0, t1] of the ray inside the box [0, e)^2, clipped to
 * [0, max]; false if it misses.  From inside the box, the usual case, t1
 * is just max: the walk stops at the box's edge anyway, when it leaves the
 * grid, and the four divisions, which every ray waited for before reaching
 * its first cell, are saved. */
static ALWAYS_INLINE bool clip_world(double e, double x, double y, double dx, double dy, double max, double *t0, double *t1)
{
    if (x >= 0 && y >= 0 && x < e && y < e) {
        *t0 = 0;
        *t1 = max;
        return max >= 0;
    }
    double lo = 0, hi = max;
    const double o[2] = { x, y }, d[2] = { dx, dy };
    for (int k = 0; k < 2; k++) {
        if (d[k] == 0) {
            if (o[k] < 0 || o[k] > e) return false;
            continue;
        }
        double a = (0 - o[k]) / d[k], b = (e - o[k]) / d[k];
        if (a > b) {
            double s = a;
            a = b;
            b = s;
        }
        if (a > lo) lo = a;
        if (b < hi) hi = b;
    }
    *t0 = lo;
    *t1 = hi;
    return lo <= hi;
}

/* The cell column (or row) holding coordinate v, clamped to the grid;
 * NaN goes to 0.  Multiplying by the inverse may be off by one at a cell
 * edge, which the links' widening (LINK_EPS) absorbs. */
static inline int32_t cell_of(const Qt *qt, double v)
{
    double c = v * qt->inv_leaf;
    if (!(c >= 0)) return 0; /* and the cast below truncates, i.e. floors */
    if (c >= qt->cells) return (int32_t)qt->cells - 1;
    return (int32_t)c;
}

/* The cell (ix, iy)'s quadrant: its level and its leaf segments. */
typedef struct CellView {
    uint32_t off, cnt;
    int level;
} CellView;

static inline CellView cell_view(const Qt *qt, int32_t ix, int32_t iy)
{
    if (qt->dir) {
        QtCell e = qt->dir[(uint32_t)iy << qt->depth | (uint32_t)ix];
        return (CellView){ e.off, e.cnt_level >> DIR_LEVEL_BITS, (int)(e.cnt_level & ((1u << DIR_LEVEL_BITS) - 1)) };
    }
    uint32_t node = 0;
    int level = 0;
    while (level < qt->depth && qt->nodes[node].child != QT_NONE) {
        int bit = qt->depth - 1 - level;
        node = qt->nodes[node].child + (uint32_t)(((ix >> bit) & 1) | (((iy >> bit) & 1) << 1));
        level++;
    }
    const QtNode *nd = &qt->nodes[node];
    return (CellView){ nd->goff, level == qt->depth ? blocks_of(qt, nd->cnt) : 0, level };
}

/* A ray's walk over the grid: the current cell, the steps, and the
 * crossing of cell column edge i at t = i * kx + cx (kx = leaf / dx,
 * cx = -x / dx, with i one past the cell moving right), so that a step
 * costs no division; along an axis (dx = 0) kx = 0 and cx = inf.  tx and
 * ty are where the ray leaves the current cell's column and row: a leaf
 * step moves one of them on, recomputing only that one. */
typedef struct Walk {
    int32_t ix, iy, sx, sy, ox, oy;
    double kx, cx, ky, cy;
    double tx, ty;
} Walk;

/* One reciprocal for both of an axis's constants (they need only be close:
 * see cell_of).  A component too small for leaf / d to be finite (or NaN)
 * moves the ray less than 1e-300 cm across the world: it is taken as 0. */
static void walk_axis(double o, double d, double leaf, int32_t *s, int32_t *off, double *k, double *c)
{
    double inv = 1 / d;
    *s = d > 0 ? 1 : -1;
    *off = d > 0;
    *k = leaf * inv;
    *c = -o * inv;
    if (!isfinite(*k) || !isfinite(*c)) {
        *k = 0;
        *c = INFINITY;
    }
}

/* Where the ray crosses column edge i (row edge, with ky and cy). */
static inline double edge_t(int32_t i, double k, double c) { return i * k + c; }

/* From a leaf into the neighbouring cell the ray enters at min(tx, ty);
 * across a corner (tx == ty) it moves diagonally. */
static inline void leaf_step(Walk *k)
{
    bool row = !(k->tx <= k->ty), col = !row, both = k->tx == k->ty;
    if (col) {
        k->ix += k->sx;
        k->tx = edge_t(k->ix + k->ox, k->kx, k->cx);
    }
    if (row || both) {
        k->iy += k->sy;
        k->ty = edge_t(k->iy + k->oy, k->ky, k->cy);
    }
}

/* Leave the empty quadrant of w x w cells (w > 1) holding the current cell
 * at t = min(tx, ty) of its edges, into the cell the ray enters. */
static ALWAYS_INLINE void quad_step(const Qt *qt, Walk *k, int32_t w, double x, double y, double dx, double dy, double tx, double ty)
{
    int32_t bx = k->ix & ~(w - 1), by = k->iy & ~(w - 1);
    if (tx <= ty) {
        k->ix = k->sx > 0 ? bx + w : bx - 1;
        int32_t ny = cell_of(qt, y + dy * tx);
        k->iy = ny < by ? by : ny >= by + w ? by + w - 1 : ny;
        if (tx == ty && dy != 0) k->iy = dy > 0 ? by + w : by - 1;
    } else {
        k->iy = k->sy > 0 ? by + w : by - 1;
        int32_t nx = cell_of(qt, x + dx * ty);
        k->ix = nx < bx ? bx : nx >= bx + w ? bx + w - 1 : nx;
    }
    k->tx = edge_t(k->ix + k->ox, k->kx, k->cx);
    k->ty = edge_t(k->iy + k->oy, k->ky, k->cy);
}

/* Is the walk's cell off the grid?  cells is a power of two, so one test
 * of the bits above it catches both sides of both axes. */
static inline bool off_grid(const Qt *qt, const Walk *k)
{
    return ((uint32_t)k->ix | (uint32_t)k->iy) >> qt->depth != 0;
}

/* A cell's blocks lgeo[off .. off + cnt) (or lgeow's) against the ray as
 * its kernel takes it (RayK, or RayW), as ray_blocks. */
typedef void CellTest(const void *ray, const Qt *qt, double max, uint32_t off, uint32_t cnt, double *bt,
                      uint32_t *bid);

static inline void cell_narrow(const void *ray, const Qt *qt, double max, uint32_t off, uint32_t cnt, double *bt,
                               uint32_t *bid)
{
    ray_blocks(ray, max, qt->lgeo + off, cnt, bt, bid);
}

/* The walk, testing each cell with `test`: inlined into one function for
 * each kernel, so that the wide one is compiled, walk and all, for the
 * instructions its kernel needs. */
static ALWAYS_INLINE bool ray_walk(const Qt *qt, double x, double y, double dx, double dy, double max, QtHit *hit,
                                   const void *ray, CellTest *test)
{
    double t, tend;
    if (!clip_world(qt->extent, x, y, dx, dy, max, &t, &tend)) return false;
    double bt = INFINITY;
    uint32_t bid = QT_NONE;
    const int depth = qt->depth;
    Walk k = { .ix = cell_of(qt, x + dx * t), .iy = cell_of(qt, y + dy * t) };
    walk_axis(x, dx, qt->leaf, &k.sx, &k.ox, &k.kx, &k.cx);
    walk_axis(y, dy, qt->leaf, &k.sy, &k.oy, &k.ky, &k.cy);
    k.tx = edge_t(k.ix + k.ox, k.kx, k.cx);
    k.ty = edge_t(k.iy + k.oy, k.ky, k.cy);
    for (;;) {
        CellView c = cell_view(qt, k.ix, k.iy);
        if (c.cnt) test(ray, qt, max, c.off, c.cnt, &bt, &bid);
        if (c.level == depth) { /* a leaf */
            double texit = k.tx < k.ty ? k.tx : k.ty;
            if (bt < texit || texit >= tend) break;
            leaf_step(&k);
        } else { /* where the ray leaves the empty quadrant (w x w cells) */
            int32_t w = (int32_t)1 << (depth - c.level);
            int32_t ex = (k.ix & ~(w - 1)) + k.ox * w, ey = (k.iy & ~(w - 1)) + k.oy * w;
            double tx = edge_t(ex, k.kx, k.cx), ty = edge_t(ey, k.ky, k.cy);
            double texit = tx < ty ? tx : ty;
            if (bt < texit || texit >= tend) break;
            quad_step(qt, &k, w, x, y, dx, dy, tx, ty);
        }
        if (off_grid(qt, &k)) break;
    }
    return make_hit(x, y, dx, dy, bt, bid, hit);
}

static bool ray_narrow(const Qt *qt, double x, double y, double dx, double dy, double max, QtHit *hit)
{
    const RayK rk = ray_k(x, y, dx, dy);
    return ray_walk(qt, x, y, dx, dy, max, hit, &rk, cell_narrow);
}

#if QT_WIDE
WIDE_TARGET static inline void cell_wide(const void *ray, const Qt *qt, double max, uint32_t off, uint32_t cnt,
                                         double *bt, uint32_t *bid)
{
    rayw_blocks(ray, max, qt->lgeow + off, cnt, bt, bid);
}

WIDE_TARGET static bool ray_wide(const Qt *qt, double x, double y, double dx, double dy, double max, QtHit *hit)
{
    const RayW rw = { _mm256_set1_pd(x), _mm256_set1_pd(y), _mm256_set1_pd(dx), _mm256_set1_pd(dy) };
    return ray_walk(qt, x, y, dx, dy, max, hit, &rw, cell_wide);
}
#endif

bool qt_ray(const Qt *qt, double x, double y, double dx, double dy, double max, QtHit *hit)
{
#if QT_WIDE
    if (qt->lgeow) return ray_wide(qt, x, y, dx, dy, max, hit);
#endif
    return ray_narrow(qt, x, y, dx, dy, max, hit);
}

/* ---- rectangles ------------------------------------------------------------- */

/* Room in l for n more ids.  Returns 0, or -1 out of memory. */
static int list_room(QtList *l, size_t n)
{
    if (l->n + n <= l->cap) return 0;
    size_t ncap = l->cap ? l->cap * 2 : 64;
    while (ncap < l->n + n) ncap *= 2;
    uint32_t *ni = realloc(l->ids, ncap * sizeof *ni);
    if (ni == NULL) return -1;
    l->ids = ni;
    l->cap = ncap;
    return 0;
}

static int list_push(QtList *l, uint32_t id)
{
    if (list_room(l, 1) != 0) return -1;
    l->ids[l->n++] = id;
    return 0;
}

void qt_list_free(QtList *l)
{
    free(l->ids);
    memset(l, 0, sizeof *l);
}

static int take_node(Qt *qt, uint32_t node, QtList *out)
{
    const QtNode *nd = &qt->nodes[node];
    for (uint32_t k = 0; k < nd->cnt; k++) {
        uint32_t id = qt->index[nd->off + k];
        if (qt->stamp[id] == qt->epoch) continue;
        qt->stamp[id] = qt->epoch;
        if (list_push(out, id) != 0) return -1;
    }
    return 0;
}

static int descend(Qt *qt, uint32_t node, int level, double bx, double by, double size, double x0,
                   double y0, double x1, double y1, QtList *out)
{
    const QtNode *nd = &qt->nodes[node];
    if (nd->cnt == 0) return 0;
    if (bx + size < x0 || by + size < y0 || bx > x1 || by > y1) return 0;
    bool inside = bx >= x0 && by >= y0 && bx + size <= x1 && by + size <= y1;
    if (inside || level == qt->depth || nd->child == QT_NONE) return take_node(qt, node, out);
    double h = size / 2;
    for (uint32_t q = 0; q < 4; q++) {
        if (descend(qt, nd->child + q, level + 1, bx + (q & 1) * h, by + (q >> 1) * h, h, x0, y0, x1, y1, out) != 0)
            return -1;
    }
    return 0;
}

static void next_epoch(Qt *qt)
{
    if (++qt->epoch == 0) {
        memset(qt->stamp, 0, ((size_t)qt->nseg + 1) * sizeof *qt->stamp);
        qt->epoch = 1;
    }
}

int qt_candidates(Qt *qt, double x0, double y0, double x1, double y1, QtList *out)
{
    next_epoch(qt);
    return descend(qt, 0, 0, 0, 0, qt->extent, x0, y0, x1, y1, out);
}

/* The ids of a block's lanes, less the padding (QT_NONE): each written,
 * and counted only if it is not padding, without a branch. */
static inline int push_ids(const uint32_t *id, int lanes, QtList *out)
{
    if (list_room(out, (size_t)lanes) != 0) return -1;
    for (int j = 0; j < lanes; j++) {
        out->ids[out->n] = id[j];
        out->n += id[j] != QT_NONE;
    }
    return 0;
}

/* The segments of one cell's leaf (none for an empty quadrant). */
static int push_leaf(const Qt *qt, int32_t cx, int32_t cy, QtList *out)
{
    CellView c = cell_view(qt, cx, cy);
    for (uint32_t k = 0; k < c.cnt; k++) {
        int rc = qt->lgeow ? push_ids(qt->lgeow[c.off + k].id, QT_WIDE_LANES, out)
                           : push_ids(qt->lgeo[c.off + k].id, QT_LANES, out);
        if (rc != 0) return -1;
    }
    return 0;
}

/* From the leaf index: the cells the rectangle covers (cell_of may put an
 * edge a cell off, which the links' widening absorbs, as for rays). */
int qt_leaf_segments(Qt *qt, double x0, double y0, double x1, double y1, QtList *out)
{
    if (qt->dir == NULL) return qt_candidates(qt, x0, y0, x1, y1, out);
    if (!(x0 <= x1 && y0 <= y1)) return 0;
    int32_t cx0 = cell_of(qt, x0), cx1 = cell_of(qt, x1), cy0 = cell_of(qt, y0), cy1 = cell_of(qt, y1);
    for (int32_t cy = cy0; cy <= cy1; cy++) {
        for (int32_t cx = cx0; cx <= cx1; cx++) {
            if (push_leaf(qt, cx, cy, out) != 0) return -1;
        }
    }
    return 0;
}

bool qt_seg_touches_rect(const Qt *qt, uint32_t i, double x0, double y0, double x1, double y1)
{
    const QtSeg *g = &qt->geo[i];
    return seg_box(g->x1, g->y1, g->dx, g->dy, x0, y0, x1, y1);
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

int qt_query(Qt *qt, double x0, double y0, double x1, double y1, QtList *out)
{
    size_t start = out->n;
    if (qt_candidates(qt, x0, y0, x1, y1, out) != 0) return -1;
    size_t w = start;
    for (size_t k = start; k < out->n; k++) {
        if (qt_seg_touches_rect(qt, out->ids[k], x0, y0, x1, y1)) out->ids[w++] = out->ids[k];
    }
    out->n = w;
    if (out->n > start) qsort(out->ids + start, out->n - start, sizeof *out->ids, cmp_u32); /* ids may be NULL */
    return 0;
}

int qt_query_brute(const Qt *qt, double x0, double y0, double x1, double y1, QtList *out)
{
    for (uint32_t i = 0; i < qt->nseg; i++) {
        if (qt_seg_touches_rect(qt, i, x0, y0, x1, y1) && list_push(out, i) != 0) return -1;
    }
    return 0;
}

/* ---- for qt_file.c ------------------------------------------------------------ */

Qt *qt_new_empty(const MapWorld *w, double extent, int depth)
{
    return qt_alloc(w, extent, depth);
}

void qt_arrays(const Qt *qt, const QtNode **nodes, uint32_t *nnode, const uint32_t **index, uint32_t *nindex)
{
    *nodes = qt->nodes;
    *nnode = qt->nnode;
    *index = qt->index;
    *nindex = qt->nindex;
}
