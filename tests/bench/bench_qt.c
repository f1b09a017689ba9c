/*
 * bench_qt - ray casts through the quad tree against brute force and
 * against Box2D.
 *
 * For each map: IR-length (120 cm) and 0.8 m rays from random points in
 * random directions, cast through the tree, by testing every segment, and
 * (at the default depth) through Box2D 2.4.1's world ray cast over the same
 * segments (bench_qt_box2d.cc, the peer built on this machine), in turns
 * (7 rounds, medians) so that the ratios do not depend on the machine's
 * load; and the tree's build time.  Everything is timed by the process's
 * CPU time: on a shared machine the wall clock also counts the time spent
 * waiting for a core.  The answers are checked: brute force must give the
 * tree's answer bit for bit on every ray it casts, and Box2D (which works
 * in float) the same distance within BOX2D_TOL or the same miss; the
 * counts are printed.  Maps: vansco.map, generated offices (5 m rooms
 * with 1 m doors and four pieces of furniture each, the kind of map
 * Box2D's cast benchmark uses) of about 2,000 and 8,000 segments, and a
 * generated floor of over 100,000 segments filling the 128 x 128 m world.
 *
 *   bench_qt [--write-office FILE]   (also writes the 2,000-segment office)
 *
 * It prints figures only; nothing here passes or fails on time.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_qt_box2d.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "bench_stat.h"

/* cm: Box2D's float distances against the tree's doubles (a float's step
 * at 128 m is 0.0015 cm, and its intersection arithmetic rounds more) */
#define BOX2D_TOL 0.01

static uint64_t rs = 12345;
static double urand(double lo, double hi)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return lo + (hi - lo) * (double)(rs >> 11) / 9007199254740992.0;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

typedef struct Seg {
    double x1, y1, x2, y2;
} Seg;

typedef struct Gen {
    Seg *s;
    size_t n, cap;
} Gen;

static void add(Gen *g, double x1, double y1, double x2, double y2)
{
    if (g->n == g->cap) {
        g->cap = g->cap ? g->cap * 2 : 1024;
        g->s = realloc(g->s, g->cap * sizeof *g->s);
    }
    g->s[g->n++] = (Seg){ x1, y1, x2, y2 };
}

static void box(Gen *g, double x, double y, double w, double h)
{
    add(g, x, y, x + w, y);
    add(g, x + w, y, x + w, y + h);
    add(g, x + w, y + h, x, y + h);
    add(g, x, y + h, x, y);
}

/* rooms x rooms offices of `size` cm with a `door` gap in the middle of the
 * south and west walls and `furniture` boxes inside each. */
static void office(Gen *g, int rooms, double size, double door, int furniture, double x0, double y0)
{
    for (int i = 0; i < rooms; i++) {
        for (int j = 0; j < rooms; j++) {
            double x = x0 + i * size, y = y0 + j * size, m = size / 2;
            add(g, x, y, x + m - door / 2, y); /* south wall with a door */
            add(g, x + m + door / 2, y, x + size, y);
            add(g, x, y, x, y + m - door / 2); /* west wall with a door */
            add(g, x, y + m + door / 2, x, y + size);
            for (int k = 0; k < furniture; k++) {
                double w = urand(size * 0.06, size * 0.2), h = urand(size * 0.06, size * 0.2);
                box(g, x + urand(size * 0.1, size * 0.9 - w), y + urand(size * 0.1, size * 0.9 - h), w, h);
            }
        }
    }
    double e = rooms * size;
    add(g, x0, y0 + e, x0 + e, y0 + e); /* close north and east */
    add(g, x0 + e, y0, x0 + e, y0 + e);
}

static void to_world(const Gen *g, MapWorld *w)
{
    memset(w, 0, sizeof *w);
    w->surfaces = calloc(1, sizeof *w->surfaces);
    snprintf(w->surfaces[0].name, MAP_NAME_MAX, "default");
    w->surfaces[0] = (MapSurface){ "default", 1, 1, 100, 0x404040 };
    w->nsurf = 1;
    w->groups = calloc(1, sizeof *w->groups);
    w->ngroup = 1;
    w->segs = calloc(g->n, sizeof *w->segs);
    w->nseg = g->n;
    for (size_t i = 0; i < g->n; i++) {
        w->segs[i] = (MapSeg){ g->s[i].x1, g->s[i].y1, g->s[i].x2, g->s[i].y2, 100, 0, 0, 0 };
    }
    snprintf(w->source, sizeof w->source, "generated");
}

typedef struct Ray {
    double x, y, dx, dy;
} Ray;

/* `n` rays from random points of the box in random directions, made
 * before any timing so that only the casts are timed. */
static Ray *make_rays(size_t n, const double *box4)
{
    Ray *r = malloc(n * sizeof *r);
    rs = 777;
    for (size_t i = 0; i < n; i++) {
        double a = urand(0, 2 * M_PI);
        r[i] = (Ray){ urand(box4[0], box4[2]), urand(box4[1], box4[3]), cos(a), sin(a) };
    }
    return r;
}

/* The ways of casting, each timed on the same rays. */
typedef enum { M_TREE, M_BRUTE, M_BOX2D, M_N } Method;

typedef struct Caster {
    const Qt *qt;
    BenchQtBox2d *box; /* NULL: no peer at this depth */
} Caster;

static bool cast(const Caster *c, Method m, const Ray *r, double len, double *t, uint32_t *seg)
{
    QtHit h;
    bool got;
    switch (m) {
    case M_BOX2D: return bench_qt_box2d_ray(c->box, r->x, r->y, r->dx, r->dy, len, t, seg);
    case M_BRUTE: got = qt_ray_brute(c->qt, r->x, r->y, r->dx, r->dy, len, &h); break;
    default: got = qt_ray(c->qt, r->x, r->y, r->dx, r->dy, len, &h); break;
    }
    *t = h.t;
    *seg = h.seg;
    return got;
}

/* Casts per CPU second of one pass over rays[0..n); *check gets a digest
 * of the answers (segment and distance, bit for bit) so that two methods
 * can be compared. */
static double rate(const Caster *c, Method m, const Ray *rays, size_t n, double len, uint64_t *check)
{
    uint64_t sum = 0;
    double t0 = now();
    for (size_t i = 0; i < n; i++) {
        double t;
        uint32_t seg;
        bool got = cast(c, m, &rays[i], len, &t, &seg);
        uint64_t tb = 0;
        if (got) memcpy(&tb, &t, sizeof tb);
        sum = sum * 31 + (got ? seg + 1 + tb : 0);
    }
    *check = sum;
    return n / (now() - t0);
}

#define GRAZE 0.0872 /* sin 5 deg */
#define END_TOL 0.05 /* cm */

/* The sine of the angle between the ray and segment i. */
static double sin_to(const Qt *qt, const Ray *r, uint32_t i)
{
    const MapSeg *g = &qt_world(qt)->segs[i];
    double sx = g->x2 - g->x1, sy = g->y2 - g->y1;
    return fabs(r->dx * sy - r->dy * sx) / hypot(sx, sy);
}

/* Does the ray pass within END_TOL of an end of segment i? */
static bool near_seg_end(const Qt *qt, const Ray *r, uint32_t i)
{
    const MapSeg *g = &qt_world(qt)->segs[i];
    double ex[2] = { g->x1, g->x2 }, ey[2] = { g->y1, g->y2 };
    for (int e = 0; e < 2; e++) {
        if (fabs((ex[e] - r->x) * r->dy - (ey[e] - r->y) * r->dx) < END_TOL) return true;
    }
    return false;
}

/* How Box2D's answers compare with the tree's on rays[0..n): the same
 * distance within BOX2D_TOL (or the same miss), else why not, both float
 * rounding: where the ray grazes a segment (within GRAZE of parallel, so
 * that a small error across the ray is a large one along it), or where
 * the ray starts or ends on a segment or passes the end of one, within
 * END_TOL; anything else is counted apart (none expected). */
typedef struct Agree {
    size_t same, grazing, at_end, other;
} Agree;

static bool near_end(const Caster *c, const Ray *r, double len, bool got, double t, uint32_t seg)
{
    return got && (t < END_TOL || t > len - END_TOL || near_seg_end(c->qt, r, seg));
}

static Agree box2d_agree(const Caster *c, const Ray *rays, size_t n, double len)
{
    Agree a = { 0 };
    for (size_t i = 0; i < n; i++) {
        const Ray *r = &rays[i];
        double tt, tb;
        uint32_t st, sb;
        bool gt = cast(c, M_TREE, r, len, &tt, &st), gb = cast(c, M_BOX2D, r, len, &tb, &sb);
        if (gt == gb && (!gt || fabs(tt - tb) <= BOX2D_TOL)) a.same++;
        else if ((gt && sin_to(c->qt, r, st) < GRAZE) || (gb && sin_to(c->qt, r, sb) < GRAZE)) a.grazing++;
        else if (near_end(c, r, len, gt, tt, st) || near_end(c, r, len, gb, tb, sb)) a.at_end++;
        else a.other++;
    }
    return a;
}

#define ROUNDS 7
#define NRAYS 100000

/* The methods take turns, ROUNDS times, so that all see the same machine
 * load; a ratio is the median of the rounds' ratios. */
static void bench_len(const Caster *c, const Ray *rays, size_t nbrute, double len)
{
    double rt[ROUNDS], rb[ROUNDS], rx[ROUNDS], ratio_b[ROUNDS], ratio_x[ROUNDS];
    uint64_t ct, cb, cs;
    rate(c, M_TREE, rays, NRAYS, len, &ct); /* warm up */
    for (int r = 0; r < ROUNDS; r++) {
        rt[r] = rate(c, M_TREE, rays, NRAYS, len, &ct);
        rb[r] = rate(c, M_BRUTE, rays, nbrute, len, &cb);
        rx[r] = c->box ? rate(c, M_BOX2D, rays, NRAYS, len, &cs) : 0;
        ratio_b[r] = rt[r] / rb[r];
        ratio_x[r] = c->box ? rt[r] / rx[r] : 0;
    }
    rate(c, M_TREE, rays, nbrute, len, &cs); /* the brute-force rays, through the tree */
    printf("qt:   %3.0f cm rays: tree %6.2f M/s  brute %8.4f M/s (%5.0fx)", len, bench_median(rt, ROUNDS) / 1e6,
           bench_median(rb, ROUNDS) / 1e6, bench_median(ratio_b, ROUNDS));
    if (c->box) printf("  Box2D %5.2f M/s (%4.1fx)", bench_median(rx, ROUNDS) / 1e6, bench_median(ratio_x, ROUNDS));
    printf("\n");
    printf("qt:                same answers: brute force %s on %zu rays", cs == cb ? "yes" : "NO", nbrute);
    if (c->box) {
        Agree a = box2d_agree(c, rays, NRAYS, len);
        printf(", Box2D on %zu of %d (within %.2f cm); the other %zu: %zu grazing, %zu at an end, %zu else",
               a.same, NRAYS, BOX2D_TOL, a.grazing + a.at_end + a.other, a.grazing, a.at_end, a.other);
    }
    printf("\n");
}

/* Box2D's world of w's segments; *secs: the CPU time it took. */
static BenchQtBox2d *box2d_of(const MapWorld *w, double *secs)
{
    double *xy = malloc(4 * w->nseg * sizeof *xy);
    if (xy == NULL) return NULL;
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *g = &w->segs[i];
        xy[4 * i] = g->x1, xy[4 * i + 1] = g->y1, xy[4 * i + 2] = g->x2, xy[4 * i + 3] = g->y2;
    }
    double t0 = now();
    BenchQtBox2d *b = bench_qt_box2d_build(xy, w->nseg);
    *secs = now() - t0;
    free(xy);
    return b;
}

static void bench_depth(const char *name, MapWorld *w, size_t nbrute, int depth, BenchQtBox2d *box)
{
    char err[MAP_ERR_MAX];
    double t0 = now();
    Qt *qt = qt_build(w, MAP_WORLD_CM, depth, err, sizeof err);
    double build = now() - t0;
    if (qt == NULL) {
        fprintf(stderr, "bench_qt: %s\n", err);
        exit(1);
    }
    double b[4];
    map_bounds(w, &b[0], &b[1], &b[2], &b[3]);
    QtStats st;
    qt_stats(qt, &st);
    printf("qt: %-26s %7zu segments, depth %d (%3.0f cm leaves), built in %.3f s, %.1f MB\n", name, w->nseg,
           depth, MAP_WORLD_CM / (1 << depth), build, (double)st.bytes / 1e6);
    Ray *rays = make_rays(NRAYS, b);
    Caster c = { qt, box };
    bench_len(&c, rays, nbrute, 120);
    bench_len(&c, rays, nbrute, 80);
    free(rays);
    qt_free(qt);
}

/* The thesis's depth (7: 100 cm leaves) with Box2D beside it, and one
 * finer (Box2D's own tree does not depend on it). */
static void bench_map(const char *name, MapWorld *w, size_t nbrute)
{
    double secs;
    BenchQtBox2d *box = box2d_of(w, &secs);
    if (box == NULL) {
        fprintf(stderr, "bench_qt: out of memory for Box2D's world\n");
        exit(1);
    }
    printf("qt: %-26s Box2D 2.4.1 world (one static body, an edge fixture a segment) built in %.3f s\n", name, secs);
    bench_depth(name, w, nbrute, QT_DEFAULT_DEPTH, box);
    bench_qt_box2d_free(box);
    bench_depth(name, w, nbrute, QT_DEFAULT_DEPTH + 1, NULL);
}

int main(int argc, char **argv)
{
    const char *office_out = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--write-office") == 0 && i + 1 < argc) office_out = argv[++i];
    }
    MapWorld w;
    char err[MAP_ERR_MAX];
    if (map_load("maps/vansco.map", &w, err, sizeof err) != 0) {
        fprintf(stderr, "bench_qt: %s (run from the repository root)\n", err);
        return 1;
    }
    bench_map("vansco.map", &w, 20000);
    map_world_free(&w);

    Gen g = { 0 };
    rs = 1;
    office(&g, 9, 500, 100, 4, 100, 100);
    to_world(&g, &w);
    bench_map("office 9x9 rooms", &w, 20000);
    if (office_out) {
        FILE *f = fopen(office_out, "w");
        if (f == NULL || map_write_flat(f, &w) != 0 || fclose(f) != 0) {
            fprintf(stderr, "bench_qt: cannot write %s\n", office_out);
            return 1;
        }
    }
    map_world_free(&w);

    g.n = 0;
    rs = 2;
    office(&g, 18, 500, 100, 4, 100, 100);
    to_world(&g, &w);
    bench_map("office 18x18 rooms", &w, 5000);
    map_world_free(&w);

    g.n = 0;
    rs = 3;
    office(&g, 52, 245, 80, 9, 10, 10);
    to_world(&g, &w);
    bench_map("floor of 52x52 rooms, 128 m", &w, 500);
    map_world_free(&w);
    free(g.s);
    return 0;
}
