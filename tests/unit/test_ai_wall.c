/* The follow-wall module's corrections (src/ai/ai_wall.c).  Open loop,
 * with the side reading scripted: the sign of the steering for drift
 * towards and away from a wall on either side, and its size against the
 * gains (P_KRATE per cm/s of drift, P_KDIST per cm off the lane).  Closed
 * loop, through a small kinematic model (the mock turns the robot at the
 * commanded angle * 10/9 deg/s and the test computes the side reading from
 * the geometry): a heading error dies out, the robot returns to its lane,
 * and no oscillation grows, with and without IR noise, slipping tracks
 * and the mouse.  A wall regained keeps its bend, unless the way turned. */
#include "ai_test.h"

#define STEPS_S (1000 / ROBOT_STEP_MS) /* steps a second (28) */

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

/* One AI step of following: read, steer; then the world moves 35 ms. */
static MoveResult follow_step(void)
{
    ai_odo_update();
    ai_ir_update();
    MoveResult r = ai_wall_step();
    mock_world_step(ROBOT_STEP_MS);
    return r;
}

/* The wall is seen (the gap filter wants P_GAIN_N readings) and followed. */
static void start_on(uint8_t side, uint8_t cm)
{
    mock.ir[side == ROBOT_SIDE_RIGHT ? MOCK_IR_RIGHT : MOCK_IR_LEFT] = cm;
    for (int i = 0; i < 6; i++) {
        ai_odo_update();
        ai_ir_update();
    }
    assert_true(ai_ir_wall(side));
    ai_wall_start(side);
}

/* ---- open loop --------------------------------------------------------------- */

/* The side reading drifts by one cm every `every` steps (towards the wall
 * for negative `dir`); returns the mean steering over steps 40..140, and
 * checks every command in that stretch has the sign `sign`. */
static double scripted_drift(uint8_t side, int dir, int every, int sign)
{
    uint8_t s = side == ROBOT_SIDE_RIGHT ? MOCK_IR_RIGHT : MOCK_IR_LEFT;
    start_on(side, 35);
    double sum = 0;
    int n = 0;
    for (int k = 0; k < 140; k++) {
        mock.ir[s] = (uint8_t)(35 + dir * (k / every));
        assert_int_equal(follow_step(), MOVE_RUNNING);
        assert_int_equal(mock.speed, ai_param(P_SPEED));
        if (k >= 40) {
            if (sign > 0) assert_true(mock.angle > 0);
            else assert_true(mock.angle < 0);
            sum += mock.angle;
            n++;
        }
    }
    return sum / n;
}

static void test_drift_sign_right(void **state)
{
    (void)state;
    /* towards a wall on the right: turn away, counter-clockwise */
    scripted_drift(ROBOT_SIDE_RIGHT, -1, 10, +1);
    setup(NULL);
    scripted_drift(ROBOT_SIDE_RIGHT, +1, 10, -1);
}

static void test_drift_sign_left(void **state)
{
    (void)state;
    /* towards a wall on the left: turn away, clockwise */
    scripted_drift(ROBOT_SIDE_LEFT, -1, 10, -1);
    setup(NULL);
    scripted_drift(ROBOT_SIDE_LEFT, +1, 10, +1);
}

/* With the lane gain off, the steering is P_KRATE / 100 rotation steps per
 * cm/s of drift: 1 cm in 10 steps is 2.86 cm/s, 4.4 steps at 155. */
static void test_drift_size(void **state)
{
    (void)state;
    assert_true(ai_params_set(P_KDIST, 0));
    double m = scripted_drift(ROBOT_SIDE_RIGHT, -1, 10, +1);
    assert_true(m > 3.9 && m < 5.0);
    setup(NULL);
    assert_true(ai_params_set(P_KDIST, 0));
    assert_true(ai_params_set(P_KRATE, 75));
    m = scripted_drift(ROBOT_SIDE_RIGHT, -1, 10, +1);
    assert_true(m > 1.85 && m < 2.45); /* half the gain, half the steering */
}

/* The lane: set from the wall's first steady readings (35 cm); a reading
 * steady at 30 afterwards is 5 cm too near, which is P_KDIST / 100 steps a
 * cm (1.15 at 23, dithered), away from the wall; 40 is too far. */
static double steady_off(uint8_t side, uint8_t to)
{
    uint8_t s = side == ROBOT_SIDE_RIGHT ? MOCK_IR_RIGHT : MOCK_IR_LEFT;
    start_on(side, 35);
    for (int k = 0; k < 30; k++) assert_int_equal(follow_step(), MOVE_RUNNING);
    assert_int_equal(ai_wall_lane_distance(), 35);
    mock.ir[s] = to;
    double sum = 0;
    for (int k = 0; k < 140; k++) {
        assert_int_equal(follow_step(), MOVE_RUNNING);
        if (k >= 40) sum += mock.angle;
    }
    return sum / 100;
}

static void test_lane_size(void **state)
{
    (void)state;
    double m = steady_off(ROBOT_SIDE_RIGHT, 30);
    assert_true(m > 0.85 && m < 1.25);
    setup(NULL);
    m = steady_off(ROBOT_SIDE_RIGHT, 40);
    assert_true(m < -0.85 && m > -1.25);
    setup(NULL);
    m = steady_off(ROBOT_SIDE_LEFT, 30);
    assert_true(m < -0.85 && m > -1.25);
    setup(NULL);
    assert_true(ai_params_set(P_KDIST, 46));
    m = steady_off(ROBOT_SIDE_RIGHT, 30);
    assert_true(m > 1.7 && m < 2.5);
    setup(NULL);
    assert_true(ai_params_set(P_KDIST, 0));
    m = steady_off(ROBOT_SIDE_RIGHT, 30);
    assert_true(m > -0.01 && m < 0.01);
}

/* ---- closed loop --------------------------------------------------------------- */

typedef struct Run {
    double wall_mm;        /* the wall is the line y = -wall_mm (right) or +wall_mm (left) */
    uint8_t side;
    int noise;             /* +-cm of reading noise, and a wild reading now and then */
    uint32_t seed;
    double peak[13];       /* the largest |heading error| in each 5 s of the run, deg */
    double rms_late;       /* the heading error's RMS over the last 20 s, deg */
    double final_cm;       /* the mean side distance over the last 5 s */
    int max_angle_late;    /* the largest |steering| over the last 10 s */
} Run;

/* The side sensor's reading: along the ray square to the robot, from its
 * centre, to the wall, in whole cm like the real sensor's. */
static uint8_t side_reading(Run *r)
{
    double h = mock.heading_deg * 3.14159265358979 / 180;
    double gap = r->side == ROBOT_SIDE_RIGHT ? mock.y_mm + r->wall_mm : r->wall_mm - mock.y_mm;
    double t = gap / cos(h) / 10;
    if (r->noise) {
        t += (int)(ai_test_rand(&r->seed) % (2 * r->noise + 1)) - r->noise;
        if (ai_test_rand(&r->seed) % 100 == 0) t = 70; /* a black cabinet's wild reading */
    }
    if (t < IR_MIN_CM) t = IR_MIN_CM;
    if (t > IR_MAX_CM) return IR_NONE;
    return (uint8_t)lround(t);
}

/* 65 s of following from a heading error of `deg` (positive: away from
 * the wall), pushed `off_cm` towards the wall after 2 s. */
static void closed_loop(Run *r, double deg, double off_cm)
{
    uint8_t s = r->side == ROBOT_SIDE_RIGHT ? MOCK_IR_RIGHT : MOCK_IR_LEFT;
    double away = r->side == ROBOT_SIDE_RIGHT ? 1 : -1; /* the sign of a heading away from the wall */
    mock.heading_deg = away * deg;
    start_on(r->side, side_reading(r));
    double sum = 0, sq = 0;
    int n = 0, nsq = 0;
    memset(r->peak, 0, sizeof r->peak);
    r->max_angle_late = 0;
    for (int k = 0; k < 65 * STEPS_S; k++) {
        if (k == 2 * STEPS_S) mock.y_mm -= away * off_cm * 10;
        mock.ir[s] = side_reading(r);
        assert_int_equal(follow_step(), MOVE_RUNNING);
        double e = fabs(mock.heading_deg);
        int w = k / (5 * STEPS_S);
        if (e > r->peak[w]) r->peak[w] = e;
        if (k >= 45 * STEPS_S) {
            sq += e * e;
            nsq++;
        }
        if (k >= 55 * STEPS_S && abs(mock.angle) > r->max_angle_late) r->max_angle_late = abs(mock.angle);
        if (k >= 60 * STEPS_S) {
            sum += (r->side == ROBOT_SIDE_RIGHT ? mock.y_mm + r->wall_mm : r->wall_mm - mock.y_mm) / 10;
            n++;
        }
    }
    r->rms_late = sqrt(sq / nsq);
    r->final_cm = sum / n;
    if (getenv("AI_TEST_VERBOSE")) {
        for (int w = 0; w < 13; w++) printf("%.2f ", r->peak[w]);
        printf("| rms %.2f final %.2f cm angle %d\n", r->rms_late, r->final_cm, r->max_angle_late);
    }
}

/* Damped: an initial error of `deg` is under half of it after 10 s; no
 * 5 s window swings more than 15% wider than the one before (beyond
 * `floor` degrees: the whole-cm readings keep the robot in a small limit
 * cycle, a reading flipping between two values now and then); the RMS
 * error over the last 20 s is under `rms`. */
static void assert_damped(const Run *r, double deg, double floor, double rms)
{
    if (deg >= 4 && r->peak[2] > deg / 2) fail_msg("an error of %.1f deg still %.2f after 10 s", deg, r->peak[2]);
    for (int w = 2; w < 13; w++) {
        double limit = r->peak[w - 1] * 1.15 > floor ? r->peak[w - 1] * 1.15 : floor;
        if (r->peak[w] > limit)
            fail_msg("heading swing grows: window %d %.2f deg after %.2f", w, r->peak[w], r->peak[w - 1]);
    }
    if (r->rms_late > rms) fail_msg("heading error over the last 20 s: RMS %.2f deg", r->rms_late);
}

static void test_heading_error_dies_out(void **state)
{
    (void)state;
    for (uint8_t side = 0; side < 2; side++) {
        setup(NULL);
        Run r = { .wall_mm = 350, .side = side };
        closed_loop(&r, 8, 0);
        assert_true(r.peak[0] > 7.5); /* it did start off 8 degrees out */
        assert_damped(&r, 8, 1.2, 0.6);
        assert_true(fabs(r.final_cm - 35) < 2.0);
        assert_true(r.max_angle_late <= 2);
    }
}

static void test_heading_error_towards(void **state)
{
    (void)state;
    Run r = { .wall_mm = 350, .side = ROBOT_SIDE_RIGHT };
    closed_loop(&r, -6, 0);
    assert_damped(&r, 6, 1.2, 0.6);
    assert_true(fabs(r.final_cm - 35) < 2.0);
}

static void test_lane_return(void **state)
{
    (void)state;
    for (uint8_t side = 0; side < 2; side++) {
        setup(NULL);
        Run r = { .wall_mm = 350, .side = side };
        closed_loop(&r, 0, 4); /* 4 cm nearer the wall at 2 s (under P_JUMP: no landmark) */
        assert_damped(&r, 0, 1.2, 0.6);
        assert_true(fabs(r.final_cm - 35) < 1.5);
    }
}

static void test_damped_with_noise(void **state)
{
    (void)state;
    Run r = { .wall_mm = 350, .side = ROBOT_SIDE_RIGHT, .noise = 1, .seed = 7 };
    closed_loop(&r, 8, 0);
    assert_damped(&r, 8, 2.5, 1.2);
    assert_true(fabs(r.final_cm - 35) < 3.0);
}

/* Tracks that slip, turning 60% of what is asked: odometry's heading
 * from the commands is wrong, the mouse's is not; damped either way. */
static void test_damped_with_slip(void **state)
{
    (void)state;
    for (int mouse = 0; mouse < 2; mouse++) {
        setup(NULL);
        mock.rot_permille = 600;
        mock.mouse_permille = mouse ? 1000 : 0;
        Run r = { .wall_mm = 350, .side = ROBOT_SIDE_LEFT };
        closed_loop(&r, 8, 0);
        assert_int_equal(ai_odo_mouse_ok(), mouse);
        assert_damped(&r, 8, 1.2, 0.6);
        assert_true(fabs(r.final_cm - 35) < 2.0);
    }
}

/* The same wall regained after a gap keeps the bend it had (a doorway in
 * a rounded corner); regained with the way turned by more than a quarter
 * since the straight the bend counts from (a turn at a junction, a seek
 * on at a slant), it is a new straight: no bend of half a turn at once. */
static void test_regain_keeps_bend_unless_turned(void **state)
{
    (void)state;
    start_on(ROBOT_SIDE_RIGHT, 35);
    int32_t base = ai_wall_bend_line();
    ai_odo_set_ref(ai_norm(base + 30000));
    ai_wall_regain(ROBOT_SIDE_RIGHT);
    assert_int_equal(ai_wall_bend_line(), base);
    ai_odo_set_ref(ai_norm(base + 120000));
    ai_wall_regain(ROBOT_SIDE_RIGHT);
    assert_int_equal(ai_wall_bend_line(), ai_norm(base + 120000));
    assert_int_equal(ai_wall_bend(), 0);
}

/* Something standing out of the right wall, seen once by the right
 * diagonal sensor 20 cm off (27 cm ahead, 8 cm right of the centre) and
 * then no more (a black cabinet's corner): the robot turns away until
 * driving out clears that corner by the body's half width and the margin
 * before the nose gets there - about 54 degrees - not just until the way
 * ahead looks clear (the first 15-degree step). */
static void test_pass_angle(void **state)
{
    (void)state;
    start_on(ROBOT_SIDE_RIGHT, 35);
    for (int i = 0; i < 30; i++) follow_step();
    double h0 = mock.heading_deg;
    mock.ir[MOCK_IR_RFRONT] = 20;
    int i;
    for (i = 0; i < 10 && mock.n_turn == 0; i++) follow_step();
    assert_true(mock.n_turn > 0);
    mock.ir[MOCK_IR_RFRONT] = IR_NONE;
    for (i = 0; i < 400 && !(mock.speed > 0 && !mock.mv_blocking); i++) follow_step();
    assert_true(i < 400);
    assert_true(mock.heading_deg - h0 > 45); /* turned left, away from the wall, far enough */
    assert_true(mock.heading_deg - h0 < 65);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_drift_sign_right, setup),
        cmocka_unit_test_setup(test_drift_sign_left, setup),
        cmocka_unit_test_setup(test_drift_size, setup),
        cmocka_unit_test_setup(test_lane_size, setup),
        cmocka_unit_test_setup(test_heading_error_dies_out, setup),
        cmocka_unit_test_setup(test_heading_error_towards, setup),
        cmocka_unit_test_setup(test_lane_return, setup),
        cmocka_unit_test_setup(test_damped_with_noise, setup),
        cmocka_unit_test_setup(test_damped_with_slip, setup),
        cmocka_unit_test_setup(test_regain_keeps_bend_unless_turned, setup),
        cmocka_unit_test_setup(test_pass_angle, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
