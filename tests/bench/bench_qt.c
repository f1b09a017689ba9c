/*
 * bench_qt - ray casts through the quad tree against brute force.
 *
 * For each map: IR-length (120 cm) and 0.8 m rays from random points in
 * random directions, cast through the tree and by testing every segment,
 * in turns (7 rounds, medians) so the ratio does not depend on the
 * machine's load; and the tree's build time.  Maps: vansco.map, generated offices
 * (5 m rooms with 1 m doors and four pieces of furniture each, the kind of
 * map Box2D's cast benchmark uses) of about 2,000 and 8,000 segments, and a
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

#include "sim/world/map.h"
#include "sim/world/qt.h"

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
    clock_gettime(CLOCK_MONOTONIC, &t);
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

/* Casts per second of one pass over rays[0..n); *check gets a digest of
 * the answers (segment and distance, bit for bit) so that two methods can
 * be compared. */
static double rate(const Qt *qt, bool brute, const Ray *rays, size_t n, double len, uint64_t *check)
{
    uint64_t sum = 0;
    double t0 = now();
    for (size_t i = 0; i < n; i++) {
        QtHit h;
        bool got = brute ? qt_ray_brute(qt, rays[i].x, rays[i].y, rays[i].dx, rays[i].dy, len, &h)
                         : qt_ray(qt, rays[i].x, rays[i].y, rays[i].dx, rays[i].dy, len, &h);
        uint64_t tb = 0;
        if (got) memcpy(&tb, &h.t, sizeof tb);
        sum = sum * 31 + (got ? h.seg + 1 + tb : 0);
    }
    *check = sum;
    return n / (now() - t0);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

#define ROUNDS 7

/* Tree and brute force take turns, ROUNDS times, so that both see the same
 * machine load; the ratio is the median of the rounds' ratios. */
static void bench_len(const Qt *qt, const Ray *rays, size_t nbrute, double len)
{
    double rt[ROUNDS], rb[ROUNDS], ratio[ROUNDS];
    uint64_t ct, cb, cs;
    rate(qt, false, rays, 100000, len, &ct); /* warm up */
    for (int r = 0; r < ROUNDS; r++) {
        rt[r] = rate(qt, false, rays, 100000, len, &ct);
        rb[r] = rate(qt, true, rays, nbrute, len, &cb);
        ratio[r] = rt[r] / rb[r];
    }
    rate(qt, false, rays, nbrute, len, &cs); /* the brute-force rays, through the tree */
    printf("qt:   %3.0f cm rays: tree %6.2f M/s  brute %8.4f M/s  ratio %6.0fx  (same answers: %s)\n", len,
           median(rt, ROUNDS) / 1e6, median(rb, ROUNDS) / 1e6, median(ratio, ROUNDS), cs == cb ? "yes" : "NO");
}

static void bench_depth(const char *name, MapWorld *w, size_t nbrute, int depth)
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
    Ray *rays = make_rays(100000, b);
    bench_len(qt, rays, nbrute, 120);
    bench_len(qt, rays, nbrute, 80);
    free(rays);
    qt_free(qt);
}

/* The thesis's depth (7: 100 cm leaves) and one finer. */
static void bench_map(const char *name, MapWorld *w, size_t nbrute)
{
    for (int d = QT_DEFAULT_DEPTH; d <= QT_DEFAULT_DEPTH + 1; d++) bench_depth(name, w, nbrute, d);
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
    printf("qt: reference: Box2D v3's dynamic tree casts ~2.1 M/s 0.8 m rays on a 2,000-segment office and\n"
           "qt:            ~1.3 M/s on 8,000 segments on these machines (shared/notes/simulator-anchors.md)\n");
    return 0;
}
