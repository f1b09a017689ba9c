/* Unit tests for the quad tree (src/sim/world/qt.c) and its file (qt_file.c):
 * property tests against brute force on random maps (rays and rectangle
 * queries must give identical answers), the thesis's descent, the file
 * round trip, and refusal of truncated, bit-flipped and lying files. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "sim/world/qt_internal.h"

/* A small deterministic generator, so a failure can be replayed. */
static uint64_t rng_state;
static uint64_t rnd(void)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return rng_state >> 11;
}
static double urand(double lo, double hi) { return lo + (hi - lo) * (double)(rnd() % 1000000007u) / 1000000007.0; }

/* Random segments of mixed kinds: short and long, axis-aligned on the
 * leaf grid lines, and tiny ones. */
static void random_world(MapWorld *w, size_t n, double extent)
{
    memset(w, 0, sizeof *w);
    w->surfaces = calloc(2, sizeof *w->surfaces);
    snprintf(w->surfaces[0].name, MAP_NAME_MAX, "default");
    snprintf(w->surfaces[1].name, MAP_NAME_MAX, "other");
    w->nsurf = 2;
    w->groups = calloc(1, sizeof *w->groups);
    w->ngroup = 1;
    w->segs = calloc(n, sizeof *w->segs);
    w->nseg = n;
    double leaf = extent / 128;
    for (size_t i = 0; i < n; i++) {
        MapSeg *s = &w->segs[i];
        double x = urand(0, extent - 1), y = urand(0, extent - 1);
        switch (rnd() % 5) {
        case 0: { /* long */
            s->x1 = x, s->y1 = y, s->x2 = urand(0, extent - 1), s->y2 = urand(0, extent - 1);
            break;
        }
        case 1: { /* on a grid line */
            double g = floor(x / leaf) * leaf;
            s->x1 = g, s->y1 = y, s->x2 = g, s->y2 = fmin(extent - 1, y + urand(1, 500));
            break;
        }
        case 2: { /* tiny */
            s->x1 = x, s->y1 = y, s->x2 = x + 0.01, s->y2 = y;
            break;
        }
        default: { /* short, any direction */
            double a = urand(0, 2 * M_PI), l = urand(1, 300);
            s->x1 = x, s->y1 = y;
            s->x2 = fmin(fmax(x + l * cos(a), 0), extent - 1);
            s->y2 = fmin(fmax(y + l * sin(a), 0), extent - 1);
        }
        }
        s->surface = (uint16_t)(rnd() % 2);
        s->height = 100;
    }
}

/* The tree and brute force must give the same answer, bit for bit. */
static void check_dir(const Qt *qt, double x, double y, double dx, double dy, double max)
{
    QtHit a1, a2;
    bool h1 = qt_ray(qt, x, y, dx, dy, max, &a1);
    bool h2 = qt_ray_brute(qt, x, y, dx, dy, max, &a2);
    if (h1 != h2) fail_msg("ray (%.17g %.17g dir %.17g %.17g max %g): tree %d brute %d", x, y, dx, dy, max, h1, h2);
    if (h1 && (a1.seg != a2.seg || memcmp(&a1.t, &a2.t, sizeof a1.t) != 0))
        fail_msg("ray (%.17g %.17g dir %.17g %.17g max %g): tree seg %u t %.17g, brute seg %u t %.17g", x, y, dx, dy, max,
                 a1.seg, a1.t, a2.seg, a2.t);
}

static void check_ray(const Qt *qt, double x, double y, double a, double max)
{
    double dx = cos(a), dy = sin(a);
    if (rnd() % 8 == 0) { /* axis-aligned rays exercise the corner cases */
        int k = (int)(rnd() % 4);
        dx = k == 0 ? 1 : k == 1 ? -1 : 0;
        dy = k == 2 ? 1 : k == 3 ? -1 : 0;
    }
    check_dir(qt, x, y, dx, dy, max);
}

static void rays_against_brute(size_t nseg, int depth, double extent, int nrays, uint64_t seed)
{
    rng_state = seed;
    MapWorld w;
    random_world(&w, nseg, extent);
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, extent, depth, err, sizeof err);
    assert_non_null(qt);
    double leaf = extent / (1 << depth);
    for (int i = 0; i < nrays; i++) {
        double x = urand(0, extent), y = urand(0, extent);
        if (rnd() % 4 == 0) x = floor(x / leaf) * leaf; /* start on a cell edge */
        if (rnd() % 4 == 0) y = floor(y / leaf) * leaf;
        double max = rnd() % 3 == 0 ? urand(0, 150) : urand(0, 2 * extent);
        check_ray(qt, x, y, urand(0, 2 * M_PI), max);
    }
    /* rays from outside the world, and along its border */
    for (int i = 0; i < nrays / 10; i++) {
        check_ray(qt, urand(-extent, 2 * extent), urand(-extent, 2 * extent), urand(0, 2 * M_PI), 3 * extent);
        check_ray(qt, 0, urand(0, extent), M_PI / 2, extent);
    }
    qt_free(qt);
    map_world_free(&w);
}

static void test_rays_random_maps(void **state)
{
    (void)state;
    rays_against_brute(300, 7, 12800, 20000, 1);
    rays_against_brute(2000, 7, 12800, 20000, 2);
    rays_against_brute(500, 4, 1000, 10000, 3);   /* small extent, shallow */
    rays_against_brute(400, 10, 12800, 5000, 4);  /* deep tree */
    rays_against_brute(50, 0, 12800, 2000, 5);    /* root only */
}

/* Segments on every leaf boundary, rays along them: ties and grazes. */
static void test_rays_grid_walls(void **state)
{
    (void)state;
    MapWorld w;
    char err[MAP_ERR_MAX];
    assert_int_equal(map_parse_string("line 1000 1000 1000 2000\nline 900 1500 1100 1500\nline 1000 1500 1100 1600\n"
                                      "line 2000 2000 2100 2100\nline 2000 2100 2100 2000\n",
                                      "grid.map", &w, err, sizeof err),
                     0);
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    assert_non_null(qt);
    QtHit h;
    /* along segment 1 (parallel: unseen) to the point segments 0 and 2
     * share: a tie, won by the lower index */
    assert_true(qt_ray(qt, 500, 1500, 1, 0, 2000, &h));
    assert_int_equal(h.seg, 0);
    assert_float_equal(h.t, 500, 1e-9);
    assert_true(qt_ray(qt, 1050, 1700, 0, -1, 2000, &h)); /* down onto 2, not through to 1 */
    assert_int_equal(h.seg, 2);
    assert_float_equal(h.t, 150, 1e-9);
    /* through the X crossing at (2050, 2050) */
    assert_true(qt_ray(qt, 2050, 1000, 0, 1, 2000, &h));
    assert_float_equal(h.t, 1050, 1e-9);
    assert_int_equal(h.seg, 3);
    /* max range short of the wall */
    assert_false(qt_ray(qt, 500, 1200, 1, 0, 499, &h));
    assert_true(qt_ray(qt, 500, 1200, 1, 0, 500, &h));
    for (int i = 0; i < 2000; i++) {
        rng_state = 99 + (uint64_t)i;
        check_ray(qt, urand(800, 2200), urand(800, 2200), urand(0, 2 * M_PI), urand(0, 2000));
    }
    qt_free(qt);
    map_world_free(&w);
}

/* The tree's kernel decides "within range" by multiplying, t <= max * d,
 * where brute force divides, t / d <= max: ranges right at a hit's
 * distance (the quotient itself, the doubles either side of it, and the
 * quotient's rounding scaled by a few steps) must still give brute
 * force's answer, on every ray of a random map that hits something. */
static void test_rays_at_their_range(void **state)
{
    (void)state;
    rng_state = 4242;
    MapWorld w;
    random_world(&w, 2000, 12800);
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    assert_non_null(qt);
    int hits = 0;
    for (int i = 0; i < 20000; i++) {
        double x = urand(0, 12800), y = urand(0, 12800), a = urand(0, 2 * M_PI), dx = cos(a), dy = sin(a);
        QtHit h;
        if (!qt_ray_brute(qt, x, y, dx, dy, 300, &h)) continue;
        hits++;
        const double ranges[] = { h.t, nextafter(h.t, 0), nextafter(h.t, INFINITY), nextafter(nextafter(h.t, 0), 0),
                                  h.t * (1 - 1e-16), h.t * (1 + 1e-16), h.t * (1 - 3e-16), h.t * (1 + 3e-16) };
        for (size_t k = 0; k < sizeof ranges / sizeof *ranges; k++) check_dir(qt, x, y, dx, dy, ranges[k]);
    }
    assert_true(hits > 5000); /* the map is dense enough for the test to test something */
    qt_free(qt);
    map_world_free(&w);
}

/* Rays that meet the walk's and the kernel's edge cases: along cell
 * edges and walls lying on them, through cell corners, through segment
 * endpoints (shared and free), parallel to segments and offset from them
 * by a hair, with components too small to step (or NaN, or zero), and
 * with odd ranges.  Each must agree with brute force. */
/* A ray on a segment's own line, beyond its end, pointing away or back at
 * it: rounding leaves the cross product a hair off zero, and the ray must
 * still see nothing (it once saw a hit at distance 0). */
static void test_rays_collinear(void **state)
{
    (void)state;
    const double deg[] = { 45, 30, 60, 10, 135, 200, 333.3 };
    for (size_t i = 0; i < sizeof deg / sizeof *deg; i++) {
        double a = deg[i] * M_PI / 180, c = cos(a), s = sin(a);
        char text[128];
        snprintf(text, sizeof text, "line 1000 1000 %.17g %.17g\n", 1000 + 400 * c, 1000 + 400 * s);
        MapWorld w;
        char err[MAP_ERR_MAX];
        assert_int_equal(map_parse_string(text, "collinear.map", &w, err, sizeof err), 0);
        Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
        assert_non_null(qt);
        for (double off = 50; off <= 400; off += 50) {
            double px = 1000 + (400 + off) * c, py = 1000 + (400 + off) * s;
            for (int back = 0; back < 2; back++) {
                double dx = back ? -c : c, dy = back ? -s : s;
                QtHit h;
                if (qt_ray(qt, px, py, dx, dy, 2000, &h) || qt_ray_brute(qt, px, py, dx, dy, 2000, &h))
                    fail_msg("%g degrees, %g cm past the end, %s: a hit at %g", deg[i], off, back ? "back" : "away",
                             h.t);
            }
            double qx = 1000 - off * c, qy = 1000 - off * s; /* before the start too */
            QtHit h;
            if (qt_ray(qt, qx, qy, c, s, 2000, &h) || qt_ray_brute(qt, qx, qy, c, s, 2000, &h))
                fail_msg("%g degrees, %g cm before the start: a hit at %g", deg[i], off, h.t);
        }
        qt_free(qt);
        map_world_free(&w);
    }
}

/* Segments crossing a ray at angles either side of the parallel test's
 * threshold (PARALLEL_EPS, 1e-9 radians): the tree's block filter only
 * asks d > 0 and leaves the threshold to the few lanes it lets through,
 * which must still refuse the ones brute force refuses, and only those. */
static void test_rays_near_parallel(void **state)
{
    (void)state;
    const double alpha[] = { 0.2e-9, 0.5e-9, 0.8e-9, 0.95e-9, 1.0e-9, 1.05e-9, 1.2e-9, 1.5e-9, 2e-9, 5e-9, 1e-8 };
    const double theta[] = { 0, 0.3, 1.1, 2.5, 3.9, 5.6 };
    int seen = 0, refused = 0;
    for (size_t i = 0; i < sizeof theta / sizeof *theta; i++) {
        for (size_t j = 0; j < sizeof alpha / sizeof *alpha; j++) {
            double c = cos(theta[i]), s = sin(theta[i]), px = 3000 + 700 * (double)j, py = 3000 + 900 * (double)i;
            double mx = px + 100 * c, my = py + 100 * s, sc = cos(theta[i] + alpha[j]), ss = sin(theta[i] + alpha[j]);
            char text[160];
            snprintf(text, sizeof text, "line %.17g %.17g %.17g %.17g\n", mx - 150 * sc, my - 150 * ss, mx + 150 * sc,
                     my + 150 * ss);
            MapWorld w;
            char err[MAP_ERR_MAX];
            assert_int_equal(map_parse_string(text, "near.map", &w, err, sizeof err), 0);
            Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
            assert_non_null(qt);
            QtHit h;
            check_dir(qt, px, py, c, s, 300);
            check_dir(qt, mx - 50 * c, my - 50 * s, c, s, 300);
            if (qt_ray_brute(qt, px, py, c, s, 300, &h)) seen++;
            else refused++;
            qt_free(qt);
            map_world_free(&w);
        }
    }
    assert_true(seen > 0 && refused > 0); /* both sides of the threshold were met */
}

static void test_rays_edge_cases(void **state)
{
    (void)state;
    MapWorld w;
    char err[MAP_ERR_MAX];
    assert_int_equal(map_parse_string("line 200 150 200 450\nline 100 300 400 300\nline 300 300 350 380\n"
                                      "line 350 380 500 380\nline 600 600 700 700\nline 700 600 600 700\n"
                                      "line 800 200 800 200.5\nline 1000 100 1000 900\nline 1000 900 1500 900\n",
                                      "edges.map", &w, err, sizeof err),
                     0);
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    assert_non_null(qt);
    const double tiny[] = { 0, 6.123233995736766e-17, -6.123233995736766e-17, 1e-300, 1e-310, 5e-324, -5e-324 };
    for (size_t i = 0; i < sizeof tiny / sizeof *tiny; i++) {
        for (double x = 0; x <= 1100; x += 100) { /* along every column edge, both ways, and a hair beside */
            check_dir(qt, x, 0, tiny[i], 1, 2000);
            check_dir(qt, x, 1000, tiny[i], -1, 2000);
            check_dir(qt, nextafter(x, 0), 0, tiny[i], 1, 2000);
            check_dir(qt, nextafter(x, 2000), 1000, -tiny[i], -1, 2000);
            check_dir(qt, 0, x, 1, tiny[i], 2000); /* and every row edge */
            check_dir(qt, 1600, x, -1, tiny[i], 2000);
        }
    }
    /* from cell corners through cell corners, at 45 degrees */
    for (double x = 0; x <= 800; x += 100) {
        for (int q = 0; q < 4; q++) {
            double h = sqrt(0.5), dx = q & 1 ? -h : h, dy = q & 2 ? -h : h;
            check_dir(qt, x, 200, dx, dy, 3000);
            check_dir(qt, 600 + (q & 1) * 100, 600, dx, dy, 3000);
        }
    }
    /* at every endpoint, from a ring of origins, and from the endpoint */
    for (size_t i = 0; i < w.nseg; i++) {
        const MapSeg *s = &w.segs[i];
        const double ex[2] = { s->x1, s->x2 }, ey[2] = { s->y1, s->y2 };
        for (int e = 0; e < 2; e++) {
            for (int k = 0; k < 16; k++) {
                double a = k * M_PI / 8, ox = ex[e] + 90 * cos(a), oy = ey[e] + 90 * sin(a);
                double l = hypot(ex[e] - ox, ey[e] - oy);
                check_dir(qt, ox, oy, (ex[e] - ox) / l, (ey[e] - oy) / l, 200);
                check_dir(qt, ox, oy, (ex[e] - ox) / l, (ey[e] - oy) / l, l);
                check_dir(qt, ex[e], ey[e], cos(a), sin(a), 200);
            }
        }
        /* along the segment (parallel), from before it and from on it */
        double l = hypot(s->x2 - s->x1, s->y2 - s->y1), ux = (s->x2 - s->x1) / l, uy = (s->y2 - s->y1) / l;
        check_dir(qt, s->x1 - 50 * ux, s->y1 - 50 * uy, ux, uy, 1000);
        check_dir(qt, s->x1 - 50 * ux - 1e-9 * uy, s->y1 - 50 * uy + 1e-9 * ux, ux, uy, 1000);
        check_dir(qt, (s->x1 + s->x2) / 2, (s->y1 + s->y2) / 2, -ux, -uy, 1000);
    }
    /* degenerate directions and ranges: no hit, or the same hit, and no hang */
    const double odd[][3] = { { 0, 0, 500 }, { NAN, 1, 500 }, { 1, NAN, 500 }, { NAN, NAN, 500 }, { 0, 1, 0 },
                              { 0, 1, INFINITY }, { 0, 1, NAN }, { 0, 1, -1 }, { 1, 0, 1e300 } };
    for (size_t i = 0; i < sizeof odd / sizeof *odd; i++) {
        check_dir(qt, 200, 100, odd[i][0], odd[i][1], odd[i][2]);
        check_dir(qt, 150, 300, odd[i][0], odd[i][1], odd[i][2]);
    }
    check_dir(qt, NAN, 100, 0, 1, 500);
    check_dir(qt, 150, 300, 1, 0, 0); /* starting on segment 1 (parallel) */
    check_dir(qt, 200, 300, 1, 0, 0); /* at the crossing of 0 and 1, range 0 */
    check_dir(qt, 200, 300, 0, 1, 0);
    qt_free(qt);
    map_world_free(&w);
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static void test_rect_queries_random(void **state)
{
    (void)state;
    rng_state = 7;
    MapWorld w;
    random_world(&w, 3000, 12800);
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    assert_non_null(qt);
    for (int i = 0; i < 3000; i++) {
        double x0 = urand(-100, 12800), y0 = urand(-100, 12800);
        double wd = rnd() % 2 ? urand(0, 300) : urand(0, 6000), ht = rnd() % 2 ? urand(0, 300) : urand(0, 6000);
        if (rnd() % 5 == 0) x0 = floor(x0 / 100) * 100, wd = 100 * (double)(rnd() % 5); /* quadrant aligned */
        QtList a = { 0 }, b = { 0 }, c = { 0 };
        assert_int_equal(qt_query(qt, x0, y0, x0 + wd, y0 + ht, &a), 0);
        assert_int_equal(qt_query_brute(qt, x0, y0, x0 + wd, y0 + ht, &b), 0);
        assert_int_equal(a.n, b.n);
        if (a.n) assert_memory_equal(a.ids, b.ids, a.n * sizeof *a.ids);
        /* the thesis's descent returns a superset, without duplicates */
        assert_int_equal(qt_candidates(qt, x0, y0, x0 + wd, y0 + ht, &c), 0);
        if (c.n) qsort(c.ids, c.n, sizeof *c.ids, cmp_u32); /* ids is NULL when empty */
        for (size_t k = 1; k < c.n; k++) assert_true(c.ids[k] > c.ids[k - 1]);
        size_t j = 0;
        for (size_t k = 0; k < c.n && j < b.n; k++) j += c.ids[k] == b.ids[j];
        assert_int_equal(j, b.n);
        qt_list_free(&a);
        qt_list_free(&b);
        qt_list_free(&c);
    }
    qt_free(qt);
    map_world_free(&w);
}

/* qt_leaf_segments: every segment touching the rectangle, in any order
 * and with repeats, at the leaf index's depth and at one too deep for it
 * (where it falls back on the descent); rectangles on cell edges, thin
 * and empty ones. */
static void leaf_segments_superset(int depth)
{
    rng_state = 11 + (uint64_t)depth;
    MapWorld w;
    random_world(&w, 2000, 12800);
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, 12800, depth, err, sizeof err);
    assert_non_null(qt);
    double leaf = 12800.0 / (1 << depth);
    uint8_t *seen = calloc(w.nseg, 1);
    for (int i = 0; i < 2000; i++) {
        double x0 = urand(-100, 12800), y0 = urand(-100, 12800);
        double wd = rnd() % 2 ? urand(0, 300) : urand(0, 3000), ht = rnd() % 2 ? urand(0, 300) : urand(0, 3000);
        if (rnd() % 4 == 0) x0 = floor(x0 / leaf) * leaf, wd = leaf * (double)(rnd() % 4); /* on cell edges */
        if (rnd() % 8 == 0) ht = 0;                                                    /* a line */
        QtList a = { 0 }, b = { 0 };
        assert_int_equal(qt_leaf_segments(qt, x0, y0, x0 + wd, y0 + ht, &a), 0);
        assert_int_equal(qt_query_brute(qt, x0, y0, x0 + wd, y0 + ht, &b), 0);
        memset(seen, 0, w.nseg);
        for (size_t k = 0; k < a.n; k++) seen[a.ids[k]] = 1;
        for (size_t k = 0; k < b.n; k++) {
            if (!seen[b.ids[k]]) fail_msg("depth %d, rectangle (%g %g)-(%g %g): segment %u missing", depth, x0, y0, x0 + wd, y0 + ht, b.ids[k]);
        }
        qt_list_free(&a);
        qt_list_free(&b);
    }
    QtList e = { 0 };
    assert_int_equal(qt_leaf_segments(qt, 500, 500, 400, 400, &e), 0); /* inverted: nothing */
    assert_int_equal(e.n, 0);
    free(seen);
    qt_free(qt);
    map_world_free(&w);
}

static void test_leaf_segments(void **state)
{
    (void)state;
    leaf_segments_superset(7);
    leaf_segments_superset(10);
}

/* The tree's two ray kernels and block layouts (narrow SSE2 blocks of
 * two, wide AVX blocks of four, chosen when a tree is built) must each
 * give brute force's answers: the ray and leaf tests again with each
 * forced (the suite's other tests use the CPU's choice).  Where the build
 * has no wide kernel, forcing it gives the narrow one. */
static void test_rays_each_kernel(void **state)
{
    for (int mode = 0; mode <= 1; mode++) {
        bool wide = qt_wide_lanes(mode);
        assert_true(mode == 0 ? !wide : true);
        test_rays_random_maps(state);
        test_rays_grid_walls(state);
        test_rays_edge_cases(state);
        test_rays_collinear(state);
        test_rays_near_parallel(state);
        test_rays_at_their_range(state);
        test_leaf_segments(state);
    }
    qt_wide_lanes(-1);
}

static void test_descent_stops_at_inside_quadrant(void **state)
{
    (void)state;
    MapWorld w;
    char err[MAP_ERR_MAX];
    /* one segment inside the quadrant [0,6400)^2 and one far away */
    assert_int_equal(map_parse_string("line 10 10 20 20\nline 9010 9010 9090 9090\n", "q.map", &w, err, sizeof err), 0);
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    QtList c = { 0 };
    /* a rectangle holding the whole SW quadrant returns its list whole */
    assert_int_equal(qt_candidates(qt, 0, 0, 6400, 6400, &c), 0);
    assert_int_equal(c.n, 1);
    assert_int_equal(c.ids[0], 0);
    qt_list_free(&c);
    QtStats st;
    qt_stats(qt, &st);
    assert_int_equal(st.per_level[0], 1);
    assert_int_equal(st.leaves_used, 2);
    assert_int_equal(st.links, 16); /* each segment once per level, 8 levels */
    qt_free(qt);
    map_world_free(&w);
}

static void test_outside_world_refused(void **state)
{
    (void)state;
    MapWorld w;
    char err[MAP_ERR_MAX];
    assert_int_equal(map_parse_string("line 10 10 20 20\nline -5 10 20 20\n", "o.map", &w, err, sizeof err), 0);
    assert_null(qt_build(&w, 12800, 7, err, sizeof err));
    assert_non_null(strstr(err, "o.map:2: segment"));
    assert_null(qt_build(&w, 12800, 13, err, sizeof err));
    map_world_free(&w);
    assert_int_equal(map_parse_string("line 10 10 12800 20\n", "o.map", &w, err, sizeof err), 0);
    assert_null(qt_build(&w, 12800, 7, err, sizeof err)); /* the world is [0, 12800) */
    map_world_free(&w);
}

/* ---- the file ------------------------------------------------------------- */

static uint8_t *image(const MapWorld *w, const Qt *qt, size_t *len)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, len);
    char err[MAP_ERR_MAX];
    assert_int_equal(qt_file_write(f, w, qt, err, sizeof err), 0);
    fclose(f);
    return (uint8_t *)buf;
}

/* An independent CRC-32 for re-sealing edited images. */
static uint32_t crc32(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1)));
    }
    return ~c;
}

static void reseal(uint8_t *b, size_t len)
{
    uint32_t c = crc32(b, len - 4);
    for (int k = 0; k < 4; k++) b[len - 4 + k] = (uint8_t)(c >> (8 * k));
}

static void put32(uint8_t *p, uint32_t v)
{
    for (int k = 0; k < 4; k++) p[k] = (uint8_t)(v >> (8 * k));
}

static MapWorld small_world(void)
{
    MapWorld w;
    char err[MAP_ERR_MAX];
    int rc = map_parse_string("surface s ir=0.5 color=#102030\n"
                              "group g at 1000 1000 { rect 0 0 300 200 surface=s }\n"
                              "group d { rect 3000 3000 100 100 }\ndepth d 5\n"
                              "line 50 60 7000 800\nrobot 500 600 30\n",
                              "small.map", &w, err, sizeof err);
    assert_int_equal(rc, 0);
    return w;
}

static void test_file_round_trip(void **state)
{
    (void)state;
    MapWorld w = small_world();
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    size_t len;
    uint8_t *img = image(&w, qt, &len);
    assert_memory_equal(img, "NBQT", 4);
    assert_int_equal(crc32((const uint8_t *)"123456789", 9), 0xCBF43926u);
    MapWorld r;
    Qt *rt;
    assert_int_equal(qt_file_parse(img, len, "small.qt", &r, &rt, err, sizeof err), 0);
    assert_int_equal(r.nseg, w.nseg);
    assert_int_equal(r.ntri, w.ntri);
    assert_int_equal(r.ngroup, w.ngroup);
    assert_int_equal(r.nsurf, w.nsurf);
    for (size_t i = 0; i < w.nseg; i++) {
        assert_memory_equal(&r.segs[i].x1, &w.segs[i].x1, 5 * sizeof(double));
        assert_int_equal(r.segs[i].surface, w.segs[i].surface);
        assert_int_equal(r.segs[i].group, w.segs[i].group);
        assert_int_equal(r.segs[i].line, w.segs[i].line);
    }
    assert_string_equal(r.surfaces[1].name, "s");
    assert_int_equal(r.surfaces[1].color, 0x102030);
    assert_true(r.has_robot);
    assert_float_equal(r.robot_heading, 30, 0);
    assert_string_equal(r.groups[1], "g");
    /* the loaded tree answers like the built one */
    rng_state = 11;
    for (int i = 0; i < 2000; i++) {
        double x = urand(0, 8000), y = urand(0, 8000), a = urand(0, 2 * M_PI);
        QtHit h1, h2;
        bool b1 = qt_ray(qt, x, y, cos(a), sin(a), 5000, &h1);
        bool b2 = qt_ray(rt, x, y, cos(a), sin(a), 5000, &h2);
        assert_int_equal(b1, b2);
        if (b1) assert_int_equal(h1.seg, h2.seg);
    }
    /* and writes back byte for byte */
    size_t len2;
    uint8_t *img2 = image(&r, rt, &len2);
    assert_int_equal(len, len2);
    assert_memory_equal(img, img2, len);
    free(img2);
    qt_free(rt);
    map_world_free(&r);
    free(img);
    qt_free(qt);
    map_world_free(&w);
}

static void expect_refused(const uint8_t *b, size_t len, const char *want)
{
    MapWorld r;
    Qt *t = (Qt *)1;
    char err[MAP_ERR_MAX] = "";
    int rc = qt_file_parse(b, len, "bad.qt", &r, &t, err, sizeof err);
    if (rc == 0) fail_msg("accepted a bad image (%zu bytes), expected '%s'", len, want ? want : "any error");
    assert_null(t);
    assert_null(r.segs);
    assert_true(strncmp(err, "bad.qt: ", 8) == 0);
    if (want && strstr(err, want) == NULL) fail_msg("error '%s' does not mention '%s'", err, want);
}

static void test_file_truncations_and_flips(void **state)
{
    (void)state;
    MapWorld w = small_world();
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    size_t len;
    uint8_t *img = image(&w, qt, &len);
    for (size_t n = 0; n < len; n++) expect_refused(img, n, NULL);
    uint8_t *b = malloc(len);
    for (size_t i = 0; i < len; i++) {
        for (int bit = 0; bit < 8; bit += 3) {
            memcpy(b, img, len);
            b[i] ^= (uint8_t)(1u << bit);
            expect_refused(b, len, NULL);
        }
    }
    /* one byte more is refused too */
    uint8_t *longer = malloc(len + 1);
    memcpy(longer, img, len);
    longer[len] = 0;
    expect_refused(longer, len + 1, "does not match");
    free(longer);
    free(b);
    free(img);
    qt_free(qt);
    map_world_free(&w);
}

/* Offsets of the header's counts (see docs/qt-format.md). */
enum { OFF_NSEG = 24, OFF_NNODE = 36, OFF_NINDEX = 40, HEADER = 72 };

static void test_file_lies(void **state)
{
    (void)state;
    MapWorld w = small_world();
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    size_t len;
    uint8_t *img = image(&w, qt, &len);
    uint8_t *b = malloc(len);
    uint32_t nsurf = img[20] | img[21] << 8, nseg = img[24] | img[25] << 8, ntri = img[28] | img[29] << 8;
    uint32_t ngroup = img[32] | img[33] << 8, nnode = img[36] | img[37] << 8;
    size_t segs = HEADER + 96 * (size_t)nsurf, nodes = segs + 48 * (size_t)nseg + 64 * (size_t)ntri + 64 * (size_t)ngroup;
    size_t index = nodes + 12 * (size_t)nnode;

    /* counts that lie, with a valid CRC */
    memcpy(b, img, len);
    put32(b + OFF_NSEG, 0xFFFFFFF0u);
    reseal(b, len);
    expect_refused(b, len, "does not match the header");
    memcpy(b, img, len);
    put32(b + OFF_NINDEX, 0x40000000u);
    reseal(b, len);
    expect_refused(b, len, "does not match the header");

    /* a segment with a surface that does not exist */
    memcpy(b, img, len);
    b[segs + 40] = 200;
    reseal(b, len);
    expect_refused(b, len, "bad surface");

    /* a NaN coordinate */
    memcpy(b, img, len);
    memset(b + segs, 0xFF, 8);
    reseal(b, len);
    expect_refused(b, len, NULL);

    /* a node whose children point back at the root (a cycle) */
    memcpy(b, img, len);
    put32(b + nodes, 0);
    reseal(b, len);
    expect_refused(b, len, "children out of range");

    /* a node listing segments beyond the index */
    memcpy(b, img, len);
    put32(b + nodes + 8, 0x7FFFFFFF);
    reseal(b, len);
    expect_refused(b, len, "beyond the index");

    /* an index entry naming a segment that does not exist */
    memcpy(b, img, len);
    put32(b + index, 0x00FFFFFF);
    reseal(b, len);
    expect_refused(b, len, "names segment");

    /* an index entry naming another, existing segment: the links lie */
    memcpy(b, img, len);
    uint32_t first = b[index] | b[index + 1] << 8;
    put32(b + index, first == 0 ? 1 : 0);
    reseal(b, len);
    expect_refused(b, len, "do not match its segments");

    /* a version from the future */
    memcpy(b, img, len);
    b[4] = 9;
    reseal(b, len);
    expect_refused(b, len, "unsupported .qt version");
    free(b);
    free(img);
    qt_free(qt);
    map_world_free(&w);
}

/* A .qt file whose robot stands outside the world is refused as the same
 * robot statement in a map is (x = -1, 1e308). */
static void test_file_robot_outside_world(void **state)
{
    (void)state;
    static const double xs[] = { -1, 1e308, 12800 };
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        MapWorld w = small_world();
        char err[MAP_ERR_MAX];
        Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
        w.robot_x = xs[i];
        size_t len;
        uint8_t *img = image(&w, qt, &len);
        MapWorld r;
        Qt *rt;
        assert_int_equal(qt_file_parse(img, len, "far.qt", &r, &rt, err, sizeof err), -1);
        assert_non_null(strstr(err, "lies outside the world [0, 12800)"));
        free(img);
        qt_free(qt);
        map_world_free(&w);
    }
}

static void test_file_save_atomic(void **state)
{
    (void)state;
    MapWorld w = small_world();
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, 12800, 7, err, sizeof err);
    char dir[] = "/tmp/navbot-qtXXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[300];
    snprintf(path, sizeof path, "%s/out.qt", dir);
    assert_int_equal(qt_file_save(path, &w, qt, err, sizeof err), 0);
    MapWorld r;
    Qt *t;
    assert_int_equal(map_load_tree(path, &r, &t, err, sizeof err), 0);
    assert_int_equal(r.nseg, w.nseg);
    qt_free(t);
    map_world_free(&r);
    remove(path);
    /* a directory that does not exist: an error, and nothing created */
    snprintf(path, sizeof path, "%s/no/such/out.qt", dir);
    assert_int_equal(qt_file_save(path, &w, qt, err, sizeof err), -1);
    assert_non_null(strstr(err, "cannot create"));
    assert_int_equal(remove(dir), 0); /* empty: no temp file was left */
    qt_free(qt);
    map_world_free(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rays_random_maps),
        cmocka_unit_test(test_rays_grid_walls),
        cmocka_unit_test(test_rays_edge_cases),
        cmocka_unit_test(test_rays_collinear),
        cmocka_unit_test(test_rays_near_parallel),
        cmocka_unit_test(test_rays_at_their_range),
        cmocka_unit_test(test_rect_queries_random),
        cmocka_unit_test(test_leaf_segments),
        cmocka_unit_test(test_rays_each_kernel),
        cmocka_unit_test(test_descent_stops_at_inside_quadrant),
        cmocka_unit_test(test_outside_world_refused),
        cmocka_unit_test(test_file_round_trip),
        cmocka_unit_test(test_file_robot_outside_world),
        cmocka_unit_test(test_file_truncations_and_flips),
        cmocka_unit_test(test_file_lies),
        cmocka_unit_test(test_file_save_atomic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
