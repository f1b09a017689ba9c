/* The fault knobs that change the world or the start (docs/faults.md):
 * map_cut_gaps (botsim --gaps) cuts gaps of the asked width where the
 * asked rate says, never near a segment's ends or in short segments, the
 * same for the same seed, and rays (the IR's geometry) pass through them;
 * the start jitter (botsim --start-jitter) stays within its bounds, is
 * repeatable, differs between seeds, and never starts in a wall. */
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
#include "sim/sim.h"

#ifndef NAVBOT_MAPS
#define NAVBOT_MAPS "maps" /* tests run from the repository root */
#endif

static MapWorld parse(const char *text)
{
    MapWorld w;
    char err[MAP_ERR_MAX] = "";
    if (map_parse_string(text, "t.map", &w, err, sizeof err) != 0) fail_msg("parse: %s", err);
    return w;
}

/* cmocka's assert_float_equal compares floats; these are doubles. */
#define assert_near(a, b, eps) assert_true(fabs((double)(a) - (double)(b)) <= (eps))

static double seg_len(const MapSeg *s) { return hypot(s->x2 - s->x1, s->y2 - s->y1); }

/* One 10 m wall along y = 100, from x = 100 to 1100. */
static const char wall10[] = "surface w ir=0.4 sonar=0.6 height=70\nline 100 100 1100 100 surface=w\n";

static void test_gaps_cut_the_wall(void **state)
{
    (void)state;
    MapWorld w = parse(wall10);
    long n = map_cut_gaps(&w, 1.0, 3.0, 7); /* a gap every metre, less overlaps */
    assert_true(n >= 5 && n <= 10);
    assert_int_equal(w.nseg, (size_t)n + 1);
    /* the pieces run in order from the wall's first end to its last */
    assert_near(w.segs[0].x1, 100, 0);
    assert_near(w.segs[w.nseg - 1].x2, 1100, 0);
    double total = 0;
    for (size_t i = 0; i < w.nseg; i++) {
        const MapSeg *s = &w.segs[i];
        assert_near(s->y1, 100, 1e-9);
        assert_near(s->y2, 100, 1e-9);
        assert_true(s->x2 > s->x1);
        assert_int_equal(s->surface, 1);
        assert_near(s->height, 70, 0);
        total += seg_len(s);
        if (i > 0) assert_near(s->x1 - w.segs[i - 1].x2, 3.0, 1e-9); /* the gap */
    }
    assert_near(total, 1000 - 3.0 * (double)n, 1e-6);
    /* the ends stay closed */
    assert_true(w.segs[0].x2 - 100 >= 10 - 1e-9);
    assert_true(1100 - w.segs[w.nseg - 1].x1 >= 10 - 1e-9);
    map_world_free(&w);
}

static void test_gaps_rate_and_width(void **state)
{
    (void)state;
    /* 500 walls of 2 m at P = 0.25 a metre: 250 gaps expected (sd ~14) */
    size_t cap = 500 * 48 + 64;
    char *text = malloc(cap);
    size_t at = 0;
    for (int i = 0; i < 500; i++)
        at += (size_t)snprintf(text + at, cap - at, "line 100 %d 300 %d\n", 100 + 10 * i, 100 + 10 * i);
    MapWorld w = parse(text);
    long n = map_cut_gaps(&w, 0.25, 5.0, 1);
    assert_true(n > 200 && n < 300);
    double total = 0;
    for (size_t i = 0; i < w.nseg; i++) total += seg_len(&w.segs[i]);
    assert_near(total, 500 * 200.0 - 5.0 * (double)n, 1e-6);
    map_world_free(&w);
    free(text);
}

static void test_gaps_leave_alone(void **state)
{
    (void)state;
    /* short segments (under 40 cm) are never cut, nor anything at P = 0 */
    MapWorld w = parse("rect 100 100 39 39\nline 500 500 500 539.9\n");
    assert_int_equal(map_cut_gaps(&w, 1.0, 3.0, 1), 0);
    assert_int_equal(w.nseg, 5);
    map_world_free(&w);
    w = parse(wall10);
    assert_int_equal(map_cut_gaps(&w, 0, 3.0, 1), 0);
    assert_int_equal(w.nseg, 1);
    map_world_free(&w);
}

static void test_gaps_repeatable(void **state)
{
    (void)state;
    MapWorld a = parse(wall10), b = parse(wall10), c = parse(wall10);
    assert_true(map_cut_gaps(&a, 0.5, 3.0, 42) > 0);
    assert_true(map_cut_gaps(&b, 0.5, 3.0, 42) > 0);
    map_cut_gaps(&c, 0.5, 3.0, 43);
    assert_int_equal(a.nseg, b.nseg);
    assert_memory_equal(a.segs, b.segs, a.nseg * sizeof *a.segs);
    bool differs = a.nseg != c.nseg;
    for (size_t i = 0; !differs && i < a.nseg; i++) differs = a.segs[i].x1 != c.segs[i].x1;
    assert_true(differs);
    map_world_free(&a);
    map_world_free(&b);
    map_world_free(&c);
}

/* What the IR sees: a ray through the middle of a gap passes the wall, a
 * ray 10 cm beside it stops there. */
static void test_ray_through_gap(void **state)
{
    (void)state;
    MapWorld w = parse("line 100 100 1100 100\nline 100 200 1100 200\n");
    assert_true(map_cut_gaps(&w, 0.3, 3.0, 5) > 0);
    char err[MAP_ERR_MAX];
    Qt *qt = qt_build(&w, MAP_WORLD_CM, QT_DEFAULT_DEPTH, err, sizeof err);
    assert_non_null(qt);
    int through = 0;
    for (size_t i = 1; i < w.nseg; i++) {
        if (w.segs[i].y1 != 100 || w.segs[i - 1].y1 != 100) continue; /* pieces of the first wall */
        double gx = (w.segs[i - 1].x2 + w.segs[i].x1) / 2;
        QtHit h;
        assert_true(qt_ray(qt, gx, 50, 0, 1, 500, &h));
        assert_true(h.y > 150); /* passed the first wall: it reads the second */
        assert_true(qt_ray(qt, gx + 10 < w.segs[i].x2 ? gx + 10 : gx - 10, 50, 0, 1, 500, &h));
        assert_near(h.y, 100, 1e-9);
        through++;
    }
    assert_true(through > 0);
    qt_free(qt);
    map_world_free(&w);
}

/* ---- start jitter ---------------------------------------------------------- */

typedef struct Fixture {
    MapWorld w;
    Qt *qt;
    SimRobot *robot;
} Fixture;

static int setup(void **state)
{
    Fixture *f = calloc(1, sizeof *f);
    char err[MAP_ERR_MAX];
    if (map_load_tree(NAVBOT_MAPS "/test/corridor.map", &f->w, &f->qt, err, sizeof err) != 0) fail_msg("%s", err);
    f->robot = sim_robot_load(NAVBOT_MAPS "/robot.map", err, sizeof err);
    if (f->robot == NULL) fail_msg("%s", err);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    Fixture *f = *state;
    sim_robot_free(f->robot);
    qt_free(f->qt);
    map_world_free(&f->w);
    free(f);
    return 0;
}

static SimPose jittered(Fixture *f, uint64_t seed, double cm, double deg)
{
    SimOptions o = sim_options_default();
    o.seed = seed;
    o.jitter_cm = cm;
    o.jitter_deg = deg;
    char err[MAP_ERR_MAX];
    Sim *s = sim_create(&f->w, f->qt, f->robot, NULL, &o, err, sizeof err);
    if (s == NULL) fail_msg("sim_create: %s", err);
    SimPose p = sim_start(s);
    assert_false(sim_body_intersects(s, p));
    SimPose now = sim_pose(s);
    assert_memory_equal(&p, &now, sizeof p); /* it starts where it says */
    sim_free(s);
    return p;
}

static void test_jitter_bounds(void **state)
{
    Fixture *f = *state;
    SimPose home = { f->w.robot_x, f->w.robot_y, f->w.robot_heading };
    SimPose p = jittered(f, 1, 0, 0);
    assert_memory_equal(&p, &home, sizeof p); /* no jitter: the placement */
    double far = 0, turned = 0;
    for (uint64_t seed = 1; seed <= 60; seed++) {
        p = jittered(f, seed, 15, 8);
        double d = hypot(p.x - home.x, p.y - home.y), h = fabs(p.heading - home.heading);
        assert_true(d <= 15 + 1e-9);
        assert_true(h <= 8 + 1e-9);
        if (d > far) far = d;
        if (h > turned) turned = h;
        SimPose again = jittered(f, seed, 15, 8);
        assert_memory_equal(&p, &again, sizeof p); /* repeatable */
    }
    assert_true(far > 10);  /* and it does move: uniform over the disc */
    assert_true(turned > 5);
}

static void test_jitter_avoids_walls(void **state)
{
    Fixture *f = *state;
    /* the robot starts 48 cm from the south wall, 82 from the north one,
     * its body 13 cm to a side: a 60 cm jitter often lands in a wall and
     * is drawn again */
    for (uint64_t seed = 1; seed <= 40; seed++) {
        SimPose p = jittered(f, seed, 60, 0);
        assert_true(p.y > 1000 + 13 && p.y < 1130 - 13);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gaps_cut_the_wall),
        cmocka_unit_test(test_gaps_rate_and_width),
        cmocka_unit_test(test_gaps_leave_alone),
        cmocka_unit_test(test_gaps_repeatable),
        cmocka_unit_test(test_ray_through_gap),
        cmocka_unit_test_setup_teardown(test_jitter_bounds, setup, teardown),
        cmocka_unit_test_setup_teardown(test_jitter_avoids_walls, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
