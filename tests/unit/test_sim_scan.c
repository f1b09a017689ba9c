/* Unit tests for the simulated 3-point sonar scan end to end: the robot
 * stands in a small world built here, SNRSet3PointScan() runs the stepper
 * and the 33 pings through the simulator until SNRIsBlocking() is false,
 * and SNRGet3PointDistance() must give the kinds the shared classifier
 * (src/api/pathway.c) should see there: a T junction (hallways both sides,
 * a wall ahead), a dead end (walls all round), a room opening off a
 * hallway (unknown to the left, wall to the right, hallway ahead), and a
 * corner.  At noise 0 and at noise 1 for a few seeds; also the scan's
 * timing, its raw readings, the event it sends, and that the kinds start
 * as SNR_NONE and SNRReset() clears them. */
#include "sim_test.h"

#include "api/pathway.h"

/* All worlds: 130 cm hallways (vansco's), the robot at (1000, 1000)
 * heading east unless said otherwise. */

/* A hallway from the west meets a north-south hallway: the robot stands
 * in the middle of the crossing bar. */
static const char *t_junction = "line 500 935 1065 935\n"
                                "line 500 1065 1065 1065\n"
                                "line 1065 935 1065 300\n"
                                "line 1065 1065 1065 1700\n"
                                "line 1195 300 1195 1700\n"
                                "line 1065 300 1195 300\n"
                                "line 1065 1700 1195 1700\n"
                                "line 500 935 500 1065\n";
static const SimPose t_pose = { 1130, 1000, 0 };

/* The end of a hallway, 60 cm ahead of the robot's centre. */
static const char *dead_end = "line 300 935 1060 935\n"
                              "line 300 1065 1060 1065\n"
                              "line 1060 935 1060 1065\n"
                              "line 300 935 300 1065\n";
static const SimPose dead_pose = { 1000, 1000, 0 };

/* A hallway running east 8 m with a 2.5 x 3 m room opening off its north
 * side through a 1.2 m door; the robot stands in front of the door. */
static const char *room = "line 300 935 1800 935\n"
                          "line 300 1065 940 1065\n"
                          "line 1060 1065 1800 1065\n"
                          "line 850 1065 850 1315\n"
                          "line 850 1315 1150 1315\n"
                          "line 1150 1315 1150 1065\n"
                          "line 300 935 300 1065\n"
                          "line 1800 935 1800 1065\n";
static const SimPose room_pose = { 1000, 1000, 0 };

/* A hallway turning left: wall ahead and right, the way on to the left. */
static const char *corner = "line 300 935 1065 935\n"
                            "line 300 1065 935 1065\n"
                            "line 1065 935 1065 1800\n"
                            "line 935 1065 935 1800\n"
                            "line 935 1800 1065 1800\n"
                            "line 300 935 300 1065\n";
static const SimPose corner_pose = { 1000, 1000, 0 };

typedef struct Scans {
    int n;
    int32_t kinds;
    uint32_t at;
} Scans;

static void on_event(void *ctx, const SimEvent *ev)
{
    Scans *sc = ctx;
    if (ev->kind != SIM_EV_SCAN) return;
    sc->n++;
    sc->kinds = ev->arg;
    sc->at = ev->time_ms;
}

static const char *kind_name(int k)
{
    static const char *names[] = { "none", "hallway", "wall", "unknown" };
    return k >= 0 && k < 4 ? names[k] : "?";
}

/* Scan once in `text` at `pose`; check the kinds (right, forward, left). */
static void scan_expect(const char *text, SimPose pose, uint64_t seed, double noise, int right, int forward, int left)
{
    TWorld *t = tworld(text);
    SimRobot *r = trobot();
    SimOptions o = sim_options_default();
    o.seed = seed;
    o.noise = noise;
    Sim *s = tsim_opt(t, r, pose, &o);
    Scans sc = { 0 };
    sim_set_listener(s, on_event, &sc);
    run_ms(s, 200);
    int16_t k[3];
    SNRGet3PointDistance(k);
    assert_int_equal(k[0], SNR_NONE);
    SNRSet3PointScan();
    assert_true(SNRIsBlocking());
    uint32_t ms = run_while_scanning(s, 10000);
    assert_false(SNRIsBlocking());
    /* 33 pings with their steps and echo times, then home */
    assert_true(ms > 800 && ms < 4000);
    SNRGet3PointDistance(k);
    int16_t rd[3][PATHWAY_STEPS];
    assert_true(sim_sonar_scan(s, rd));
    if (k[SNR_RIGHT] != right || k[SNR_FORWARD] != forward || k[SNR_LEFT] != left) {
        for (int d = 0; d < 3; d++) {
            print_message("  %s:", d == 0 ? "right" : d == 1 ? "forward" : "left");
            for (int i = 0; i < PATHWAY_STEPS; i++) print_message(" %d", rd[d][i]);
            print_message("\n");
        }
        fail_msg("seed %llu noise %g: right %s forward %s left %s, want %s %s %s", (unsigned long long)seed, noise,
                 kind_name(k[0]), kind_name(k[1]), kind_name(k[2]), kind_name(right), kind_name(forward), kind_name(left));
    }
    /* the classifier applied to the raw readings agrees, and the event
     * carried the same kinds */
    int16_t again[3];
    pathway_classify((const int16_t(*)[PATHWAY_STEPS])rd, again);
    assert_memory_equal(again, k, sizeof k);
    assert_int_equal(sc.n, 1);
    assert_int_equal(sc.kinds, k[0] | k[1] << 4 | k[2] << 8);
    /* the robot did not move, and forward scanning resumed */
    assert_near(sim_pose(s).x, pose.x, 1e-9);
    run_ms(s, 300);
    int16_t d;
    assert_true(SNRGetFowardDistance(&d) || forward == SNR_HALLWAY);
    SNRReset();
    SNRGet3PointDistance(k);
    assert_int_equal(k[SNR_FORWARD], SNR_NONE);
    tsim_free(s);
    sim_robot_free(r);
    tworld_free(t);
}

static void scan_all_seeds(const char *text, SimPose pose, int right, int forward, int left)
{
    scan_expect(text, pose, 1, 0, right, forward, left);
    for (uint64_t seed = 1; seed <= 3; seed++) scan_expect(text, pose, seed, 1, right, forward, left);
}

static void test_t_junction(void **state)
{
    (void)state;
    scan_all_seeds(t_junction, t_pose, SNR_HALLWAY, SNR_WALL, SNR_HALLWAY);
}

static void test_dead_end(void **state)
{
    (void)state;
    scan_all_seeds(dead_end, dead_pose, SNR_WALL, SNR_WALL, SNR_WALL);
}

static void test_room(void **state)
{
    (void)state;
    scan_all_seeds(room, room_pose, SNR_WALL, SNR_HALLWAY, SNR_UNKNOWN);
}

static void test_corner(void **state)
{
    (void)state;
    scan_all_seeds(corner, corner_pose, SNR_WALL, SNR_WALL, SNR_HALLWAY);
}

/* The same junction seen turned: the kinds follow the robot's frame. */
static void test_t_junction_turned(void **state)
{
    (void)state;
    SimPose p = t_pose;
    p.heading = 90; /* facing up the bar: wall behind-left, the bar on */
    scan_expect(t_junction, p, 1, 0, SNR_WALL, SNR_HALLWAY, SNR_HALLWAY);
    p.heading = 180; /* facing back down the stem */
    scan_expect(t_junction, p, 1, 0, SNR_HALLWAY, SNR_HALLWAY, SNR_HALLWAY);
}

/* Raw readings of the dead end: square-on walls at 50 cm ahead (the
 * transducer is 10 cm in front of the centre) and 65 cm either side of
 * the centre line, seen from the transducer. */
static void test_readings(void **state)
{
    (void)state;
    TWorld *t = tworld(dead_end);
    SimRobot *r = trobot();
    Sim *s = tsim(t, r, dead_pose, 0);
    SNRSet3PointScan();
    run_while_scanning(s, 10000);
    int16_t rd[3][PATHWAY_STEPS];
    assert_true(sim_sonar_scan(s, rd));
    for (int d = 0; d < 3; d++) {
        int16_t want = d == PATHWAY_FORWARD ? 50 : 65;
        int16_t c = rd[d][PATHWAY_HALF_SPAN];
        if (abs(c - want) > 1) fail_msg("direction %d centre reading %d, want %d", d, c, want);
    }
    tsim_free(s);
    sim_robot_free(r);
    tworld_free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_t_junction), cmocka_unit_test(test_dead_end), cmocka_unit_test(test_room),
        cmocka_unit_test(test_corner),     cmocka_unit_test(test_t_junction_turned), cmocka_unit_test(test_readings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
