/* Unit tests for the simulated tracks, encoders and mouse (src/sim/sim_drive.c)
 * through robot_api.h, at noise 0 against the kinematics of maps/robot.map
 * (track 22 cm, tick 1.2 cm, 5 cm/s a speed step, 10/9 deg/s a rotation
 * step, 60 cm/s^2 ramp, MVTurn at 15 cm/s a track, turnslip 30%, 20 s
 * timeout; mouse at (14, 0), 157 counts/cm, 25 cm/s; the 1% slip is part
 * of the noise model, so at noise 0 the body goes exactly as far as the
 * tracks): speeds after the
 * ramp, the ramp itself, blocking moves and their tick counts, turn angles,
 * steering rate, stopping, the timeout, the --slip knob, drift at noise 1,
 * and what the mouse counts for straight motion, rotation, arcs and speeds
 * beyond its reach. */
#include "sim_test.h"

#define TRACK 22.0
#define TICK 1.2
#define SPEED 5.0
#define ACCEL 60.0
#define TURN_V 15.0
#define SLIP 0.01
#define TURNSLIP 0.3
#define MOUSE_X 14.0
#define CPCM 157.0

static const char *open_world = "rect 100 100 6000 6000\n";

typedef struct Fix {
    TWorld *t;
    SimRobot *r;
} Fix;

static int setup(void **state)
{
    Fix *f = calloc(1, sizeof *f);
    f->t = tworld(open_world);
    f->r = trobot();
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    Fix *f = *state;
    tworld_free(f->t);
    sim_robot_free(f->r);
    free(f);
    return 0;
}

static const SimPose home = { 1000, 1000, 0 };

/* The model's figures, as the simulator read them. */
static void test_model_figures(void **state)
{
    Fix *f = *state;
    size_t n;
    const double *h = sim_robot_hull(f->r, &n);
    assert_int_equal(n, 4);
    for (size_t i = 0; i < n; i++) {
        assert_near(fabs(h[2 * i]), 18, 1e-12);
        assert_near(fabs(h[2 * i + 1]), 13, 1e-12);
    }
    assert_near(sim_robot_radius(f->r), hypot(18, 13), 1e-12);
}

/* After the ramp the centre moves at exactly speed x 5 cm/s, for
 * every speed forwards and backwards; the encoders count the tracks'
 * travel in 1.2 cm ticks; nothing turns. */
static void test_speed_after_ramp(void **state)
{
    Fix *f = *state;
    for (int speed = -9; speed <= 9; speed++) {
        Sim *s = tsim(f->t, f->r, home, 0);
        MVGoFoward((int8_t)speed);
        run_ms(s, 800); /* the longest ramp: 45 cm/s at 60 cm/s^2 is 750 ms */
        SimPose a = sim_pose(s);
        int16_t t1 = SEGetTick1(), t2 = SEGetTick2();
        run_ms(s, 2000);
        SimPose b = sim_pose(s);
        double v = speed * SPEED;
        assert_near(b.x - a.x, 2 * v, 1e-6);
        assert_near(b.y, home.y, 1e-9);
        assert_near(b.heading, 0, 1e-12);
        double want = 2 * v / TICK; /* ticks in 2 s */
        assert_true(fabs((SEGetTick1() - t1) - want) <= 1.0);
        assert_true(fabs((SEGetTick2() - t2) - want) <= 1.0);
        tsim_free(s);
    }
}

/* The ramp: 60 cm/s^2 from standstill, so 20 cm/s takes 1/3 s and covers
 * 3.33 cm of track. */
static void test_ramp(void **state)
{
    Fix *f = *state;
    Sim *s = tsim(f->t, f->r, home, 0);
    MVGoFoward(4);
    run_ms(s, 200);
    /* v = 0.06 k cm/s in tick k: sum over 200 ticks */
    double d = 0;
    for (int k = 1; k <= 200; k++) d += ACCEL * k / 1000.0 / 1000.0;
    assert_near(sim_pose(s).x - home.x, d, 1e-6);
    run_ms(s, 134); /* 334 ticks: at speed */
    SimPose a = sim_pose(s);
    run_ms(s, 100);
    assert_near(sim_pose(s).x - a.x, 0.1 * 20, 1e-6);
    tsim_free(s);
}

/* MVGoFowardT blocks until both tracks have counted the ticks, then stops
 * dead; at noise 0 the travel is the ticks' worth of track exactly (within
 * the last millisecond's motion): forward 5 100 is 120 cm. */
static void test_go_ticks(void **state)
{
    Fix *f = *state;
    Sim *s = tsim(f->t, f->r, home, 0);
    MVGoFowardT(5, 100);
    assert_true(MVIsBlocking());
    uint32_t ms = run_while_moving(s, 30000);
    assert_false(MVIsBlocking());
    assert_int_equal(SEGetTick1(), 100);
    assert_int_equal(SEGetTick2(), 100);
    double d = sim_pose(s).x - home.x;
    assert_true(d >= 100 * TICK - 1e-9);
    assert_true(d < 100 * TICK + 25 * 0.001);
    /* ramp to 25 cm/s (5.21 cm in 0.417 s), then the rest at 25 cm/s */
    double ramp_s = 25 / ACCEL, want = ramp_s + (100 * TICK - 0.5 * 25 * ramp_s) / 25;
    assert_true(fabs(ms / 1000.0 - want) < 0.005);
    SimPose p = sim_pose(s);
    run_ms(s, 500);
    assert_near(sim_pose(s).x, p.x, 0);
    /* backwards: the counters count down */
    SEResetTick1();
    SEResetTick2();
    MVGoFowardT(-5, 50);
    run_while_moving(s, 30000);
    assert_int_equal(SEGetTick1(), -50);
    assert_int_equal(SEGetTick2(), -50);
    assert_true(fabs(sim_pose(s).x - (p.x - 50 * TICK)) < 0.03);
    /* zero ticks or zero speed: nothing to wait for */
    MVGoFowardT(5, 0);
    assert_false(MVIsBlocking());
    MVGoFowardT(0, 10);
    assert_false(MVIsBlocking());
    tsim_free(s);
}

/* MVTurn(ticks): the tracks run at +-15 cm/s until each has counted the
 * ticks; the body turns by the tracks' difference over the scrubbing
 * track, 2 ticks x 1.2 / (22 x 1.3) radians, counter-clockwise for
 * positive ticks, about its centre. */
static void test_turn_angle(void **state)
{
    Fix *f = *state;
    const int cases[] = { 30, -30, 19, 75 };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        int n = cases[i];
        Sim *s = tsim(f->t, f->r, home, 0);
        MVTurn((int16_t)n);
        assert_true(MVIsBlocking());
        uint32_t ms = run_while_moving(s, 30000);
        SimPose p = sim_pose(s);
        double want = 2 * n * TICK / (TRACK * (1 + TURNSLIP)) * 180 / M_PI;
        assert_true(fabs(p.heading - want) < 0.1);
        assert_near(p.x, home.x, 1e-9);
        assert_near(p.y, home.y, 1e-9);
        assert_int_equal(SEGetTick1(), -n);
        assert_int_equal(SEGetTick2(), n);
        /* each track travels n ticks at 15 cm/s (reached within 10 ms) */
        assert_true(fabs(ms / 1000.0 - abs(n) * TICK / TURN_V) < 0.012);
        tsim_free(s);
    }
    /* without scrub (--slip 0) the same ticks turn 1.3 times as far */
    SimOptions o = sim_options_default();
    o.noise = 0;
    o.slip = 0;
    Sim *s = tsim_opt(f->t, f->r, home, &o);
    MVTurn(30);
    run_while_moving(s, 30000);
    assert_true(fabs(sim_pose(s).heading - 2 * 30 * TICK / TRACK * 180 / M_PI) < 0.1);
    tsim_free(s);
}

/* MVGoFowardWA(speed, angle): angle x 10/9 deg/s of rotation (the tracks
 * are set to give it through the scrub) while the centre moves at the
 * speed, so it drives an arc. */
static void test_steering_rate(void **state)
{
    Fix *f = *state;
    for (int angle = -9; angle <= 9; angle += 3) {
        Sim *s = tsim(f->t, f->r, home, 0);
        MVGoFowardWA(4, (int8_t)angle);
        run_ms(s, 1000);
        SimPose a = sim_pose(s);
        run_ms(s, 2000);
        SimPose b = sim_pose(s);
        double rate = angle * 10.0 / 9.0;
        assert_near(b.heading - a.heading, 2 * rate, 1e-6);
        /* the chord of an arc at 20 cm/s */
        double v = 20, chord = rate == 0 ? 2 * v : 2 * v / (rate * M_PI / 180) * sin(rate * M_PI / 180);
        assert_near(hypot(b.x - a.x, b.y - a.y), fabs(chord), 1e-6);
        tsim_free(s);
    }
    /* speed 0 turns on the spot */
    Sim *s = tsim(f->t, f->r, home, 0);
    MVGoFowardWA(0, 9);
    run_ms(s, 3000);
    assert_true(fabs(sim_pose(s).heading - 30) < 0.5); /* the short ramp costs a little */
    assert_near(sim_pose(s).x, home.x, 1e-9);
    tsim_free(s);
}

/* MVAllStop stops dead and clears nothing else (a blocking move stays
 * blocking, as on the robot); MVReset ends it; SEReset puts each counter
 * back to 0 on its own. */
static void test_stop_and_counters(void **state)
{
    Fix *f = *state;
    Sim *s = tsim(f->t, f->r, home, 0);
    MVGoFoward(6);
    run_ms(s, 1000);
    MVAllStop();
    SimPose p = sim_pose(s);
    int16_t t1 = SEGetTick1();
    run_ms(s, 300);
    assert_near(sim_pose(s).x, p.x, 0);
    assert_int_equal(SEGetTick1(), t1);
    assert_true(t1 > 0);
    SEResetTick1();
    assert_int_equal(SEGetTick1(), 0);
    assert_int_equal(SEGetTick2(), t1);
    MVTurn(100);
    run_ms(s, 200);
    assert_true(MVIsBlocking());
    MVAllStop();
    double stopped = sim_pose(s).heading;
    run_ms(s, 300);
    assert_true(MVIsBlocking());
    assert_near(sim_pose(s).heading, stopped, 0);
    MVReset();
    assert_false(MVIsBlocking());
    double h = sim_pose(s).heading;
    run_ms(s, 200);
    assert_near(sim_pose(s).heading, h, 0);
    tsim_free(s);
}

typedef struct Events {
    int timeouts;
    int32_t goal, done;
    uint32_t at;
} Events;

static void on_event(void *ctx, const SimEvent *ev)
{
    Events *e = ctx;
    if (ev->kind != SIM_EV_TIMEOUT) return;
    e->timeouts++;
    e->goal = ev->arg;
    e->done = ev->arg2;
    e->at = ev->time_ms;
}

/* A blocking move that cannot finish gives up after the model's 20 s and
 * says so. */
static void test_timeout(void **state)
{
    Fix *f = *state;
    Sim *s = tsim(f->t, f->r, home, 0);
    Events e = { 0 };
    sim_set_listener(s, on_event, &e);
    MVGoFowardT(1, 32767); /* 5 cm/s: 2 hours' worth */
    run_ms(s, 19990);
    assert_true(MVIsBlocking());
    run_ms(s, 20);
    assert_false(MVIsBlocking());
    assert_int_equal(e.timeouts, 1);
    assert_int_equal(e.at, 20000);
    assert_int_equal(e.goal, 32767);
    assert_true(abs(e.done - (int)(5 * 20 / TICK)) <= 1);
    tsim_free(s);
}

/* --slip K is the fault knob: at noise 0 it scales the turning scrub
 * (geometry, so it is there at noise 0) while the straight travel stays
 * exact; at noise 1 it scales the straight slip: 0 makes the tracks exact
 * (no slip, no wander, no track difference), 3 slips about three times as
 * much as 1. */
static void test_slip_knob(void **state)
{
    Fix *f = *state;
    const double k[] = { 0, 1, 3 };
    for (int i = 0; i < 3; i++) {
        SimOptions o = sim_options_default();
        o.noise = 0;
        o.slip = k[i];
        Sim *s = tsim_opt(f->t, f->r, home, &o);
        MVGoFoward(4);
        run_ms(s, 1000);
        double x = sim_pose(s).x;
        run_ms(s, 1000);
        assert_near(sim_pose(s).x - x, 20, 1e-6);
        tsim_free(s);
        s = tsim_opt(f->t, f->r, home, &o);
        MVTurn(30);
        run_while_moving(s, 30000);
        double want = 2 * 30 * TICK / (TRACK * (1 + TURNSLIP * k[i])) * 180 / M_PI;
        assert_true(fabs(sim_pose(s).heading - want) < 0.1);
        tsim_free(s);
    }
    double over[3];
    for (int i = 0; i < 3; i++) {
        SimOptions o = sim_options_default();
        o.slip = k[i];
        o.seed = 7;
        Sim *s = tsim_opt(f->t, f->r, home, &o);
        MVGoFoward(4);
        run_ms(s, 30000);
        double enc = (SEGetTick1() + SEGetTick2()) / 2.0 * TICK, truth = sim_stats(s)->distance_cm;
        over[i] = (enc - truth) / truth;
        if (k[i] == 0) {
            assert_true(fabs(enc - truth) <= TICK);
            assert_near(sim_pose(s).heading, 0, 1e-9);
        }
        tsim_free(s);
    }
    assert_true(fabs(over[1] - SLIP) < 0.008);
    assert_true(over[2] > 2 * over[1] && over[2] < 0.08);
}

/* At noise 1 dead reckoning drifts a little: the encoders over-count the
 * travel by about the 1% slip, and "straight" bends by a few degrees - but
 * every seed differs and none is wild. */
static void test_noise_drift(void **state)
{
    Fix *f = *state;
    double heading[4];
    for (int seed = 1; seed <= 4; seed++) {
        SimOptions o = sim_options_default();
        o.seed = (uint64_t)seed;
        Sim *s = tsim_opt(f->t, f->r, home, &o);
        MVGoFoward(4);
        run_ms(s, 20000);
        SimPose p = sim_pose(s);
        double enc = (SEGetTick1() + SEGetTick2()) / 2.0 * TICK, truth = sim_stats(s)->distance_cm;
        double err = (enc - truth) / truth;
        assert_true(err > 0 && err < 0.05);
        assert_true(fabs(p.heading) < 15);
        heading[seed - 1] = p.heading;
        tsim_free(s);
    }
    assert_true(heading[0] != heading[1] && heading[1] != heading[2] && heading[2] != heading[3]);
}

/* ---- the mouse ------------------------------------------------------------ */

/* Straight motion moves the floor along the mouse's X only: counts =
 * distance x 157, in any heading. */
static void test_mouse_straight(void **state)
{
    Fix *f = *state;
    const double headings[] = { 0, 37, -120 };
    for (int i = 0; i < 3; i++) {
        SimPose st = home;
        st.heading = headings[i];
        Sim *s = tsim(f->t, f->r, st, 0);
        MVGoFoward(4);
        run_ms(s, 3000);
        SimPose p = sim_pose(s);
        double d = hypot(p.x - st.x, p.y - st.y);
        assert_true(fabs(MSGetX() - d * CPCM) <= 2);
        assert_int_equal(MSGetY(), 0);
        MVAllStop();
        tsim_free(s);
    }
    /* backwards counts down */
    Sim *s = tsim(f->t, f->r, home, 0);
    MVGoFoward(-3);
    run_ms(s, 2000);
    assert_true(fabs(MSGetX() - (sim_pose(s).x - home.x) * CPCM) <= 2);
    assert_true(MSGetX() < 0);
    assert_int_equal(MSGetY(), 0);
    tsim_free(s);
}

/* A rotation on the spot sweeps the floor sideways under the mouse, 14 cm
 * ahead of the centre: Y = 14 x angle (rad) x 157, X nothing. */
static void test_mouse_rotation(void **state)
{
    Fix *f = *state;
    const int cases[] = { 30, -45 };
    for (int i = 0; i < 2; i++) {
        Sim *s = tsim(f->t, f->r, home, 0);
        MVTurn((int16_t)cases[i]);
        run_while_moving(s, 30000);
        double a = sim_pose(s).heading * M_PI / 180;
        assert_true(fabs(MSGetY() - MOUSE_X * a * CPCM) <= 2);
        assert_true(abs(MSGetX()) <= 1);
        assert_int_equal(sim_stats(s)->mouse_lost_ms, 0);
        tsim_free(s);
    }
}

/* An arc gives both: X from the travel, Y from the turn. */
static void test_mouse_arc(void **state)
{
    Fix *f = *state;
    Sim *s = tsim(f->t, f->r, home, 0);
    MVGoFowardWA(4, 9);
    run_ms(s, 4000);
    double a = sim_pose(s).heading * M_PI / 180, path = sim_stats(s)->distance_cm;
    /* the mouse point's motion, in the robot frame: forward at v, sideways
     * at w x 14 */
    assert_true(fabs(MSGetX() - path * CPCM) <= 3);
    assert_true(fabs(MSGetY() - MOUSE_X * a * CPCM) <= 3);
    tsim_free(s);
}

/* Beyond its 25 cm/s the mouse reports nothing (and the ticks it lost are
 * counted); the thesis's slower mouse (maxspeed=12) loses MVTurn too. */
static void test_mouse_too_fast(void **state)
{
    Fix *f = *state;
    Sim *s = tsim(f->t, f->r, home, 0);
    MVGoFoward(9); /* 44.55 cm/s */
    run_ms(s, 1000);
    int16_t x = MSGetX();
    uint32_t lost = sim_stats(s)->mouse_lost_ms;
    /* it tracked until the ramp passed 25 cm/s (0.42 s, 5.2 cm) */
    assert_true(x > 0 && fabs(x - 25 * 25 / (2 * ACCEL) * CPCM) < 0.5 * CPCM);
    run_ms(s, 1000);
    assert_int_equal(MSGetX(), x);
    assert_int_equal(MSGetY(), 0);
    assert_int_equal(sim_stats(s)->mouse_lost_ms, lost + 1000);
    tsim_free(s);

    const char *slow[] = { "mouse ", "mouse 14 0 maxspeed=12 cpcm=157" };
    SimRobot *r = trobot_edit(slow, 1);
    s = tsim(f->t, r, home, 0);
    MVTurn(30); /* the mouse point moves at 14.7 cm/s */
    run_while_moving(s, 30000);
    assert_true(abs(MSGetY()) < 20); /* only the first few ms of the kick */
    assert_true(sim_stats(s)->mouse_lost_ms > 2300);
    tsim_free(s);
    sim_robot_free(r);
}

/* At noise 1 the counts are noisy: a straight run counts within about a
 * per cent of distance x 157 but not exactly, differently for each seed,
 * still nothing sideways; standing still counts nothing; and the noise
 * scales with --noise (noise 3 errs more on average than noise 1). */
static void test_mouse_noise(void **state)
{
    Fix *f = *state;
    double err_sum[2] = { 0, 0 };
    const double level[2] = { 1, 3 };
    for (int l = 0; l < 2; l++) {
        int16_t first = 0;
        bool differ = false;
        for (int seed = 1; seed <= 8; seed++) {
            SimOptions o = sim_options_default();
            o.seed = (uint64_t)seed;
            o.noise = level[l];
            o.slip = 0; /* a straight, exact path: only the mouse errs */
            Sim *s = tsim_opt(f->t, f->r, home, &o);
            run_ms(s, 500);
            assert_int_equal(MSGetX(), 0);
            assert_int_equal(MSGetY(), 0);
            MVGoFoward(4);
            run_ms(s, 3000);
            double want = (sim_pose(s).x - home.x) * CPCM;
            double err = fabs(MSGetX() - want) / want;
            assert_true(err < 0.015 * level[l] + 0.002);
            assert_int_equal(MSGetY(), 0);
            err_sum[l] += err;
            if (seed == 1) first = MSGetX();
            else differ |= MSGetX() != first;
            tsim_free(s);
        }
        assert_true(differ);
    }
    assert_true(err_sum[0] > 8 * 0.0003);
    assert_true(err_sum[1] > 1.5 * err_sum[0]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_figures),  cmocka_unit_test(test_speed_after_ramp),
        cmocka_unit_test(test_ramp),           cmocka_unit_test(test_go_ticks),
        cmocka_unit_test(test_turn_angle),     cmocka_unit_test(test_steering_rate),
        cmocka_unit_test(test_stop_and_counters), cmocka_unit_test(test_timeout),
        cmocka_unit_test(test_slip_knob),      cmocka_unit_test(test_noise_drift),
        cmocka_unit_test(test_mouse_straight), cmocka_unit_test(test_mouse_rotation),
        cmocka_unit_test(test_mouse_arc),      cmocka_unit_test(test_mouse_too_fast),
        cmocka_unit_test(test_mouse_noise),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
