/* Unit tests for the sonar ping's search (src/sim/sim_sonar.c): the band
 * search, which gathers each band's candidates from the rows of leaves the
 * beam crosses, must find the very echo (the same double) that a pass over
 * every segment of the world finds.  A leaf the cover missed, a row left
 * out or a column short would show as a different, farther echo (or none)
 * from some pose; so the poses are many and chosen where rounding is most
 * likely to matter: on the leaf grid's lines, along them, at 45 degrees,
 * and anywhere at random; on the thesis's floor, on an angled floor, in a
 * world of walls lying on the leaves' sides, and in trees of big leaves,
 * of small leaves with a leaf index and of smaller ones without one
 * (where the ping falls back to boxes or the quadrant descent). */
#include "sim_test.h"

#include "sim/sim_internal.h"

typedef struct Probe {
    const MapWorld *w;
    Qt *qt;
    Sim *s;
    int pings, echoes;
} Probe;

/* One ping from (x, y) towards dir: the search and the reference agree. */
static void probe_one(Probe *p, double x, double y, double dir)
{
    double a = sim_sonar_nearest(p->s, x, y, dir, false), b = sim_sonar_nearest(p->s, x, y, dir, true);
    if (!(a == b)) fail_msg("ping from (%.17g, %.17g) towards %.17g: the search finds %.17g, every segment %.17g", x, y, dir, a, b);
    p->pings++;
    p->echoes += a < INFINITY;
}

/* Poses in the box [x0, x1] x [y0, y1]: random ones, and ones on the
 * leaf grid's lines (leaf `leaf`) facing along them, across them and
 * diagonally. */
static void probe_world(Probe *p, double x0, double y0, double x1, double y1, double leaf, int n, uint64_t seed)
{
    for (int i = 0; i < n; i++) {
        double x = x0 + (x1 - x0) * tunit(&seed), y = y0 + (y1 - y0) * tunit(&seed);
        probe_one(p, x, y, 360 * tunit(&seed));
        /* onto the grid: a line, a corner, a line's point a hair off */
        double gx = round(x / leaf) * leaf, gy = round(y / leaf) * leaf;
        double dir = 45 * (double)(i % 8);
        probe_one(p, gx, y, dir);
        probe_one(p, x, gy, dir);
        probe_one(p, gx, gy, dir);
        probe_one(p, nextafter(gx, 0), nextafter(gy, INFINITY), dir + 1e-9);
        /* a beam edge along a grid line: the beam's half angle off the axes */
        probe_one(p, gx, gy + 2, 7.5 * (i % 2 ? 1 : -1) + 90 * (double)(i % 4));
    }
}

static void run_tree(TRobotFix *f, const MapWorld *w, int depth, int n, uint64_t seed, int *echoes)
{
    char err[MAP_ERR_MAX] = "";
    Qt *qt = qt_build(w, MAP_WORLD_CM, depth, err, sizeof err);
    if (qt == NULL) fail_msg("tree: %s", err);
    SimPose start = { 1, 1, 0 };
    Sim *s = sim_create(w, qt, f->r, &start, NULL, err, sizeof err);
    if (s == NULL) fail_msg("sim: %s", err);
    Probe p = { w, qt, s, 0, 0 };
    double b[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *g = &w->segs[i];
        b[0] = fmin(b[0], fmin(g->x1, g->x2)), b[1] = fmin(b[1], fmin(g->y1, g->y2));
        b[2] = fmax(b[2], fmax(g->x1, g->x2)), b[3] = fmax(b[3], fmax(g->y1, g->y2));
    }
    probe_world(&p, b[0] - 50, b[1] - 50, b[2] + 50, b[3] + 50, MAP_WORLD_CM / (1 << depth), n, seed);
    *echoes += p.echoes;
    sim_free(s);
    qt_free(qt);
}

/* Depth 7 (100 cm leaves, the default), 5 (400 cm), 9 (25 cm: the beam
 * spans more rows than the cover keeps when it runs diagonally) and 10
 * (12.5 cm, no leaf index). */
static void run_depths(TRobotFix *f, const MapWorld *w, int n, uint64_t seed)
{
    const int depths[] = { 7, 5, 9, 10 };
    int echoes = 0;
    for (size_t i = 0; i < sizeof depths / sizeof *depths; i++) run_tree(f, w, depths[i], n, seed + i, &echoes);
    assert_true(echoes > 4 * n); /* most pings hear something: the test sees echoes, not silence */
}

static void run_file(TRobotFix *f, const char *path, int n, uint64_t seed)
{
    MapWorld w;
    char err[MAP_ERR_MAX] = "";
    if (map_load(path, &w, err, sizeof err) != 0) fail_msg("%s: %s", path, err);
    run_depths(f, &w, n, seed);
    map_world_free(&w);
}

static void test_search_vansco(void **state) { run_file(*state, NAVBOT_MAPS "/vansco.map", 400, 1); }

static void test_search_angled(void **state) { run_file(*state, NAVBOT_MAPS "/floors/angled.map", 300, 2); }

/* Walls on the leaves' sides and across them, short posts at the grid's
 * corners: segments a rounding away from belonging to the next row or
 * column. */
static void test_search_grid_walls(void **state)
{
    char text[16384] = "";
    size_t n = 0;
    for (int i = 0; i <= 10; i++) {
        double c = 2000 + 100 * i;
        n += (size_t)snprintf(text + n, sizeof text - n, "line %g 2000 %g 3000\nline 2000 %g 3000 %g\n", c, c, c, c);
        for (int j = 0; j <= 10; j += 3) {
            double d = 2000 + 100 * j;
            n += (size_t)snprintf(text + n, sizeof text - n, "line %g %g %g %g\n", c - 0.5, d, c + 0.5, d);
        }
    }
    assert_true(n < sizeof text - 1);
    MapWorld w;
    char err[MAP_ERR_MAX] = "";
    if (map_parse_string(text, "grid.map", &w, err, sizeof err) != 0) fail_msg("world: %s", err);
    run_depths(*state, &w, 300, 3);
    map_world_free(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_search_vansco),
        cmocka_unit_test(test_search_angled),
        cmocka_unit_test(test_search_grid_walls),
    };
    return cmocka_run_group_tests(tests, trobot_setup, trobot_teardown);
}
