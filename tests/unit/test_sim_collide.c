/* Unit tests for the simulator's swept collision and bump switches
 * (src/sim/sim_collide.c), checked with a brute-force polygon/segment test
 * written here, independent of the simulator's own geometry:
 *   - a fast robot (robot.map with speed=100, 9 m/s flat out) driven at a
 *     1 cm thick wall and at a zero-thickness line, square-on and slanted,
 *     never ends a tick past or inside it; single sweeps longer than the
 *     body (sim_collide_move) and fast rotations against a thin post stop at
 *     the contact too;
 *   - long random drives (random MVGoFowardWA, MVTurn and MVGoFowardT
 *     commands) in a cluttered room, with the normal and the fast robot:
 *     after every tick the hull is clear of every wall;
 *   - sliding along a wall driven into at a slant;
 *   - the bump bits of table 2-2 for contacts ahead, behind, along a side
 *     and at each corner while turning, the collision event and counter,
 *     and the tracks spinning (encoders counting) against a wall. */
#include "sim_test.h"

#include "sim/sim_internal.h" /* sim_collide_move(), for sweeps longer than a tick's */

/* ---- brute-force geometry ------------------------------------------------- */

/* The body of maps/robot.map: 36 x 26 cm about the centre of rotation. */
static void body(SimPose p, double c[8])
{
    static const double rect[8] = { 18, 13, -18, 13, -18, -13, 18, -13 };
    double h = p.heading * M_PI / 180, cs = cos(h), sn = sin(h);
    for (int i = 0; i < 4; i++) {
        c[2 * i] = p.x + cs * rect[2 * i] - sn * rect[2 * i + 1];
        c[2 * i + 1] = p.y + sn * rect[2 * i] + cs * rect[2 * i + 1];
    }
}

static double orient(double ax, double ay, double bx, double by, double cx, double cy)
{
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

static double pt_seg(double px, double py, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return hypot(px - ax - t * dx, py - ay - t * dy);
}

/* Distance from the body polygon at `p` to segment g; negative if the
 * segment crosses an edge or has an end inside the body. */
static double body_clearance(SimPose p, const MapSeg *g)
{
    double c[8];
    body(p, c);
    bool inside[2] = { true, true };
    double best = INFINITY;
    for (int i = 0; i < 4; i++) {
        int j = (i + 1) % 4;
        double ax = c[2 * i], ay = c[2 * i + 1], bx = c[2 * j], by = c[2 * j + 1];
        double o1 = orient(ax, ay, bx, by, g->x1, g->y1), o2 = orient(ax, ay, bx, by, g->x2, g->y2);
        double o3 = orient(g->x1, g->y1, g->x2, g->y2, ax, ay), o4 = orient(g->x1, g->y1, g->x2, g->y2, bx, by);
        if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return -1;
        inside[0] = inside[0] && o1 > 0; /* counter-clockwise corners */
        inside[1] = inside[1] && o2 > 0;
        best = fmin(best, fmin(pt_seg(g->x1, g->y1, ax, ay, bx, by), pt_seg(g->x2, g->y2, ax, ay, bx, by)));
        best = fmin(best, fmin(pt_seg(ax, ay, g->x1, g->y1, g->x2, g->y2), pt_seg(bx, by, g->x1, g->y1, g->x2, g->y2)));
    }
    return inside[0] || inside[1] ? -1 : best;
}

/* The least clearance of the body at `p` over the whole world (index of
 * the nearest segment in *which). */
static double world_clearance(const MapWorld *w, SimPose p, size_t *which)
{
    double best = INFINITY;
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *g = &w->segs[i];
        /* segments beyond the bounding circle cannot be nearer than it */
        if (pt_seg(p.x, p.y, g->x1, g->y1, g->x2, g->y2) > 22.2 + best) continue;
        double d = body_clearance(p, g);
        if (d < best) {
            best = d;
            if (which) *which = i;
        }
    }
    return best;
}

/* The brute force agrees with itself on known cases. */
static void test_brute_force(void **state)
{
    (void)state;
    MapSeg g = { 100, -50, 100, 50, 0, 0, 0, 0 };
    assert_near(body_clearance((SimPose){ 80, 0, 0 }, &g), 2, 1e-12);
    assert_true(body_clearance((SimPose){ 83, 0, 0 }, &g) < 0);
    assert_near(body_clearance((SimPose){ 80, 0, 90 }, &g), 7, 1e-12);
    MapSeg inner = { -1, -1, 1, 1, 0, 0, 0, 0 }; /* wholly inside */
    assert_true(body_clearance((SimPose){ 0, 0, 33 }, &inner) < 0);
}

static SimRobot *fast_robot(void)
{
    const char *edit[] = { "drive ", "drive track=22 tick=1.2 speed=100 rate=60 accel=10000 turn=200 slip=0.01 turnslip=0.3 timeout=20" };
    return trobot_edit(edit, 1);
}

/* ---- thin walls, fast ---------------------------------------------------- */

/* After every tick: nothing intersects, and no corner is beyond x = wall. */
static void drive_at_wall(const char *text, SimRobot *r, SimPose start, double wall_x, int ms)
{
    TWorld *t = tworld(text);
    Sim *s = tsim(t, r, start, 0);
    MVGoFoward(9);
    bool touched = false;
    for (int i = 0; i < ms; i++) {
        sim_step(s);
        SimPose p = sim_pose(s);
        double c[8];
        body(p, c);
        for (int k = 0; k < 4; k++) {
            if (c[2 * k] > wall_x) fail_msg("tick %d: corner %d at x %.6f beyond the wall at %.1f", i, k, c[2 * k], wall_x);
        }
        double clear = world_clearance(&t->w, p, NULL);
        if (clear < 0) fail_msg("tick %d: the body overlaps a wall at (%.4f %.4f %.3f)", i, p.x, p.y, p.heading);
        touched = touched || sim_touching(s);
    }
    assert_true(touched);
    assert_true(sim_stats(s)->collisions >= 1);
    tsim_free(s);
    tworld_free(t);
}

static void test_fast_into_thin_wall(void **state)
{
    (void)state;
    SimRobot *r = fast_robot();
    const double headings[] = { 0, 20, -35, 60, 80 };
    for (size_t i = 0; i < sizeof headings / sizeof *headings; i++) {
        SimPose st = { 1000, 1000, headings[i] };
        /* a wall 1 cm thick, 60 cm ahead, long enough to slide along */
        drive_at_wall("rect 1060 100 1 12600\n", r, st, 1060, 1500);
        /* a line with no thickness at all */
        drive_at_wall("line 1060 100 1060 12700\n", r, st, 1060, 1500);
    }
    sim_robot_free(r);
}

/* One sweep longer than the whole body (which a test of the end pose
 * alone would jump clean through) stops at the contact. */
static void test_long_sweep(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    TWorld *t = tworld("rect 1040 500 1 1000\nline 500 1100 1500 1100\n");
    const double dirs[] = { 0, 15, -40 };
    for (int i = 0; i < 3; i++) {
        Sim *s = tsim(t, r, (SimPose){ 1000, 1000, dirs[i] }, 0);
        double a = dirs[i] * M_PI / 180;
        sim_collide_move(s, 45 * cos(a), 45 * sin(a), 0); /* a single 45 cm move, 1 cm wall 22 cm ahead */
        SimPose p = sim_pose(s);
        double c[8];
        body(p, c);
        for (int k = 0; k < 4; k++) assert_true(c[2 * k] <= 1040);
        double clear = world_clearance(&t->w, p, NULL);
        assert_true(clear >= 0 && clear < 0.01);
        assert_true(sim_touching(s));
        assert_true(p.x > 1000); /* it moved up to the wall */
        tsim_free(s);
    }
    /* a 30 degree swing in one move does not pass a 0.5 cm post that a
     * corner would sweep through */
    double px = 1000 + 22.2 * cos(40 * M_PI / 180), py = 1000 + 22.2 * sin(40 * M_PI / 180);
    char text[128];
    snprintf(text, sizeof text, "rect %.4f %.4f 0.5 0.5\n", px - 0.25, py - 0.25);
    TWorld *post = tworld(text);
    Sim *s = tsim(post, r, (SimPose){ 1000, 1000, 0 }, 0);
    sim_collide_move(s, 0, 0, 30);
    SimPose p = sim_pose(s);
    assert_true(p.heading > 0 && p.heading < 30);
    assert_true(world_clearance(&post->w, p, NULL) >= 0);
    assert_true(sim_touching(s));
    tsim_free(s);
    tworld_free(post);
    tworld_free(t);
    sim_robot_free(r);
}

/* ---- random drives in clutter -------------------------------------------------- */

static uint64_t lcg;
static double urand(double lo, double hi) { return lo + (hi - lo) * tunit(&lcg); }

/* A 8 x 8 m room with boxes, slanted boxes, posts, thin walls and loose
 * lines, keeping 60 cm round the middle clear for the start. */
static char *clutter(uint64_t seed, double cx, double cy)
{
    size_t cap = 32768, n = 0;
    char *text = malloc(cap);
    lcg = seed;
    n += (size_t)snprintf(text + n, cap - n, "rect 1000 1000 800 800\n");
    for (int k = 0; k < 40; k++) {
        double x = urand(1020, 1780), y = urand(1020, 1780);
        if (hypot(x - cx, y - cy) < 110) continue;
        int kind = k % 5;
        if (kind == 0) {
            n += (size_t)snprintf(text + n, cap - n, "rect %.3f %.3f %.3f %.3f\n", x, y, urand(5, 50), urand(5, 50));
        } else if (kind == 1) { /* a slanted box */
            double w = urand(10, 60), h = urand(10, 40), a = urand(0, M_PI), c = cos(a), sn = sin(a);
            n += (size_t)snprintf(text + n, cap - n, "poly %.3f %.3f %.3f %.3f %.3f %.3f %.3f %.3f closed\n", x, y, x + w * c,
                                  y + w * sn, x + w * c - h * sn, y + w * sn + h * c, x - h * sn, y + h * c);
        } else if (kind == 2) { /* a post */
            n += (size_t)snprintf(text + n, cap - n, "rect %.3f %.3f 0.6 0.6\n", x, y);
        } else if (kind == 3) { /* a 1 cm partition */
            n += (size_t)snprintf(text + n, cap - n, urand(0, 1) < 0.5 ? "rect %.3f %.3f 1 %.3f\n" : "rect %.3f %.3f %.3f 1\n", x,
                                  y, urand(40, 150));
        } else { /* a loose line */
            double l = urand(20, 120), a = urand(0, 2 * M_PI);
            n += (size_t)snprintf(text + n, cap - n, "line %.3f %.3f %.3f %.3f\n", x, y, x + l * cos(a), y + l * sin(a));
        }
    }
    return text;
}

static void random_drive(SimRobot *r, uint64_t seed, int seconds, int *collisions, double *least)
{
    char *text = clutter(seed, 1400, 1400);
    TWorld *t = tworld(text);
    free(text);
    SimOptions o = sim_options_default();
    o.seed = seed;
    Sim *s = tsim_opt(t, r, (SimPose){ 1400, 1400, urand(0, 360) }, &o);
    uint32_t next = 0;
    *least = INFINITY;
    for (int i = 0; i < seconds * 1000; i++) {
        if ((uint32_t)i >= next) {
            double u = urand(0, 1);
            if (u < 0.7) MVGoFowardWA((int8_t)floor(urand(-9, 10)), (int8_t)floor(urand(-9, 10)));
            else if (u < 0.85) MVTurn((int16_t)floor(urand(-60, 61)));
            else MVGoFowardT((int8_t)floor(urand(-9, 10)), (int16_t)floor(urand(1, 80)));
            next = (uint32_t)i + (uint32_t)urand(200, 2500);
        }
        sim_step(s);
        SimPose p = sim_pose(s);
        size_t which = 0;
        double clear = world_clearance(&t->w, p, &which);
        if (clear < 0) {
            const MapSeg *g = &t->w.segs[which];
            fail_msg("seed %llu, tick %d: the body (%.4f %.4f %.3f) overlaps the wall %g %g %g %g",
                     (unsigned long long)seed, i, p.x, p.y, p.heading, g->x1, g->y1, g->x2, g->y2);
        }
        if (clear < *least) *least = clear;
    }
    *collisions = (int)sim_stats(s)->collisions;
    assert_true(sim_stats(s)->distance_cm > 500);
    tsim_free(s);
    tworld_free(t);
}

static void test_random_drive(void **state)
{
    (void)state;
    SimRobot *r = trobot(), *fast = fast_robot();
    int hits = 0, n;
    double least = INFINITY, l;
    for (uint64_t seed = 1; seed <= 3; seed++) {
        random_drive(r, seed, 60, &n, &l);
        hits += n, least = fmin(least, l);
    }
    for (uint64_t seed = 11; seed <= 12; seed++) {
        random_drive(fast, seed, 30, &n, &l);
        hits += n, least = fmin(least, l);
    }
    /* the drives did run into things, and stayed out of them (by the
     * simulator's 0.001 cm skin, less rounding) */
    print_message("random drives: %d contacts, least clearance %.3g cm\n", hits, least);
    assert_true(hits >= 10);
    if (least < 0.0005) fail_msg("least clearance %.3g cm", least);
    sim_robot_free(r);
    sim_robot_free(fast);
}

/* Driven into a wall at a slant, the body slides along it instead of
 * stopping dead, and stays out of it. */
static void test_slide(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    TWorld *t = tworld("line 500 1030 2000 1030\n");
    Sim *s = tsim(t, r, (SimPose){ 1000, 1000, 20 }, 0);
    MVGoFoward(6);
    run_ms(s, 4000);
    SimPose p = sim_pose(s);
    assert_true(sim_touching(s));
    assert_true(p.x - 1000 > 60); /* 30 cm/s for ~4 s, partly along the wall */
    assert_true(world_clearance(&t->w, p, NULL) >= 0);
    tsim_free(s);
    tworld_free(t);
    sim_robot_free(r);
}

/* ---- bump switches ----------------------------------------------------------------- */

typedef struct Bumps {
    int n;
    int32_t bits;
} Bumps;

static void on_collision(void *ctx, const SimEvent *ev)
{
    Bumps *b = ctx;
    if (ev->kind != SIM_EV_COLLISION) return;
    b->n++;
    b->bits = ev->arg;
}

/* Drive (or turn) until the first switch closes; return the bits then and
 * after pushing on for a second. */
static uint8_t bump_bits(const char *text, SimPose start, int speed, int angle, int turn, uint8_t *later, Bumps *ev)
{
    TWorld *t = tworld(text);
    SimRobot *r = trobot();
    Sim *s = tsim(t, r, start, 0);
    sim_set_listener(s, on_collision, ev);
    assert_int_equal(BMPGetByte(), 0);
    if (turn) MVTurn((int16_t)turn);
    else MVGoFowardWA((int8_t)speed, (int8_t)angle);
    int i = 0;
    while (BMPGetByte() == 0 && i++ < 20000) sim_step(s);
    uint8_t first = BMPGetByte();
    assert_true(sim_touching(s));
    run_ms(s, 1000);
    *later = BMPGetByte();
    assert_true(world_clearance(&t->w, sim_pose(s), NULL) >= 0);
    tsim_free(s);
    sim_robot_free(r);
    tworld_free(t);
    return first;
}

/* Each switch covers a stretch of the outline from a corner (robot.map)
 * and closes when the wall pushes on it, within 60 degrees of its normal:
 * so a flat contact closes the face's own two switches only (ahead,
 * frontleft | frontright: the side switches that start at the touching
 * corners are pushed across, not in), a corner met obliquely (45 degrees)
 * closes the switches of both faces there, one met nearly square (20
 * degrees) only the face's, and a corner swinging or steering into a wall
 * alongside closes the side's.  Nothing at the far end or on a side that
 * does not touch ever closes. */
static void test_bumps_by_side(void **state)
{
    (void)state;
    uint8_t later;
    Bumps ev = { 0 };
    uint8_t b = bump_bits("line 1100 500 1100 1500\n", (SimPose){ 1000, 1000, 0 }, 4, 0, 0, &later, &ev);
    assert_int_equal(b, BMP_FRONTLEFT | BMP_FRONTRIGHT);
    assert_int_equal(later, b);
    assert_int_equal(ev.n, 1);
    assert_int_equal(ev.bits, b);
    /* backwards into a wall behind */
    memset(&ev, 0, sizeof ev);
    b = bump_bits("line 900 500 900 1500\n", (SimPose){ 1000, 1000, 0 }, -4, 0, 0, &later, &ev);
    assert_int_equal(b, BMP_REARLEFT | BMP_REARRIGHT);
    assert_int_equal(ev.n, 1);
    /* the same with the robot turned: the bits are the robot's sides */
    b = bump_bits("line 500 1100 1500 1100\n", (SimPose){ 1000, 1000, 90 }, 4, 0, 0, &later, &ev);
    assert_int_equal(b, BMP_FRONTLEFT | BMP_FRONTRIGHT);
    /* a wall at 45 degrees ahead and to the left: the front-left corner
     * strikes it obliquely, front and side switch */
    b = bump_bits("line 1100 945 945 1100\n", (SimPose){ 1000, 1000, 0 }, 4, 0, 0, &later, &ev);
    assert_int_equal(b, BMP_FRONTLEFT | BMP_LEFTFRONT);
    /* the mirror image on the right, and at the back */
    b = bump_bits("line 1100 1055 945 900\n", (SimPose){ 1000, 1000, 0 }, 4, 0, 0, &later, &ev);
    assert_int_equal(b, BMP_FRONTRIGHT | BMP_RIGHTFRONT);
    b = bump_bits("line 900 945 1055 1100\n", (SimPose){ 1000, 1000, 0 }, -4, 0, 0, &later, &ev);
    assert_int_equal(b, BMP_REARLEFT | BMP_LEFTBACK);
    /* 20 degrees off square: the front-left corner touches first, but the
     * wall pushes it mostly backwards - the front switch only */
    b = bump_bits("line 1271 530 929 1470\n", (SimPose){ 1000, 1000, 0 }, 4, 0, 0, &later, &ev);
    assert_int_equal(b, BMP_FRONTLEFT);
    /* turning counter-clockwise beside a wall on the left: the front-left
     * corner swings into it, pushed sideways: the left side's front switch */
    b = bump_bits("line 500 1015 1500 1015\n", (SimPose){ 1000, 1000, 0 }, 0, 0, 20, &later, &ev);
    assert_int_equal(b, BMP_LEFTFRONT);
    /* clockwise: the rear-left corner */
    b = bump_bits("line 500 1015 1500 1015\n", (SimPose){ 1000, 1000, 0 }, 0, 0, -20, &later, &ev);
    assert_int_equal(b, BMP_LEFTBACK);
    /* and on the right: clockwise the front-right corner, counter-clockwise
     * the rear-right */
    b = bump_bits("line 500 985 1500 985\n", (SimPose){ 1000, 1000, 0 }, 0, 0, -20, &later, &ev);
    assert_int_equal(b, BMP_RIGHTFRONT);
    b = bump_bits("line 500 985 1500 985\n", (SimPose){ 1000, 1000, 0 }, 0, 0, 20, &later, &ev);
    assert_int_equal(b, BMP_RIGHTBACK);
    /* steering gently into a side wall: the front corner on that side
     * first, pushed sideways */
    b = bump_bits("line 500 1030 2000 1030\n", (SimPose){ 1000, 1000, 0 }, 3, 6, 0, &later, &ev);
    assert_int_equal(b, BMP_LEFTFRONT);
    b = bump_bits("line 500 970 2000 970\n", (SimPose){ 1000, 1000, 0 }, 3, -6, 0, &later, &ev);
    assert_int_equal(b, BMP_RIGHTFRONT);
}

/* A side flat against a wall (placed 0.05 cm from it) closes both of that
 * side's switches and nothing else (the ends' switches that share its
 * corners are pushed across, not in); backing away opens them all. */
static void test_bumps_flat_side(void **state)
{
    (void)state;
    TWorld *t = tworld("line 500 1013.05 1500 1013.05\n");
    SimRobot *r = trobot();
    Sim *s = tsim(t, r, (SimPose){ 1000, 1000, 0 }, 0);
    uint8_t b = BMPGetByte();
    assert_int_equal(b & (BMP_LEFTFRONT | BMP_LEFTBACK), BMP_LEFTFRONT | BMP_LEFTBACK);
    assert_int_equal(b & (BMP_RIGHTFRONT | BMP_RIGHTBACK | BMP_FRONTRIGHT | BMP_REARRIGHT), 0);
    assert_int_equal(b, BMP_LEFTFRONT | BMP_LEFTBACK);
    MVTurn(-5); /* clockwise swings the rear-left corner into the wall: blocked */
    run_while_moving(s, 2000);
    assert_true(world_clearance(&t->w, sim_pose(s), NULL) >= 0);
    MVTurn(10); /* counter-clockwise: front-left into it */
    run_while_moving(s, 2000);
    assert_true(world_clearance(&t->w, sim_pose(s), NULL) >= 0);
    tsim_free(s);
    /* away from the wall nothing is pressed */
    s = tsim(t, r, (SimPose){ 1000, 995, 0 }, 0);
    assert_int_equal(BMPGetByte(), 0);
    assert_false(sim_touching(s));
    tsim_free(s);
    sim_robot_free(r);
    tworld_free(t);
}

/* Held by a wall the tracks spin: the encoders count on, so MVGoFowardT
 * still ends by its ticks though the body has stopped; backing off opens
 * the switches; each new contact counts once. */
static void test_spinning_tracks(void **state)
{
    (void)state;
    TWorld *t = tworld("line 1050 500 1050 1500\n");
    SimRobot *r = trobot();
    Sim *s = tsim(t, r, (SimPose){ 1000, 1000, 0 }, 0);
    Bumps ev = { 0 };
    sim_set_listener(s, on_collision, &ev);
    MVGoFowardT(4, 100); /* 120 cm of track, 32 cm of room */
    run_while_moving(s, 30000);
    assert_false(MVIsBlocking());
    assert_int_equal(SEGetTick1(), 100);
    assert_near(sim_pose(s).x, 1050 - 18, 0.01);
    assert_true(sim_stats(s)->contact_ms > 3000);
    assert_int_equal(ev.n, 1);
    MVGoFowardT(-4, 10);
    run_while_moving(s, 30000);
    assert_int_equal(BMPGetByte(), 0);
    assert_false(sim_touching(s));
    MVGoFowardT(4, 20);
    run_while_moving(s, 30000);
    assert_int_equal(ev.n, 2);
    assert_int_equal(sim_stats(s)->collisions, 2);
    tsim_free(s);
    sim_robot_free(r);
    tworld_free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_brute_force),   cmocka_unit_test(test_fast_into_thin_wall),
        cmocka_unit_test(test_long_sweep),    cmocka_unit_test(test_random_drive),
        cmocka_unit_test(test_slide),         cmocka_unit_test(test_bumps_by_side),
        cmocka_unit_test(test_bumps_flat_side), cmocka_unit_test(test_spinning_tracks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
