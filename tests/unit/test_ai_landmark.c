/* Landmarks and the gap filter (src/ai/ai_wall.c over src/ai/ai_ir.c): a
 * step in the side distance ends following with MOVE_STEP, closer or
 * further by the step's size, only when it is at least P_LM_MIN; smaller
 * jumps and wild single readings are filtered; a gap shorter than P_LOSS_N
 * readings keeps contact, a longer one gives MOVE_LOST on the reading that
 * makes it P_LOSS_N; contact is gained after P_GAIN_N readings in a row;
 * the front sensors stop the robot after two close readings. */
#include "ai_test.h"

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

static uint8_t ir_of(uint8_t side) { return side == ROBOT_SIDE_RIGHT ? MOCK_IR_RIGHT : MOCK_IR_LEFT; }

static MoveResult follow_step(void)
{
    ai_odo_update();
    ai_ir_update();
    MoveResult r = ai_wall_step();
    mock_world_step(ROBOT_STEP_MS);
    return r;
}

/* Following `side` at `cm` for 40 steps: contact, the lane set. */
static void follow_at(uint8_t side, uint8_t cm)
{
    mock.ir[ir_of(side)] = cm;
    for (int i = 0; i < 6; i++) {
        ai_odo_update();
        ai_ir_update();
    }
    ai_wall_start(side);
    for (int i = 0; i < 40; i++) assert_int_equal(follow_step(), MOVE_RUNNING);
}

/* The side reading becomes `to`: the step at which following stopped (1
 * = the first new reading), or 0 if it ran 60 steps without stopping. */
static int step_to(uint8_t side, uint8_t to, MoveResult *why)
{
    mock.ir[ir_of(side)] = to;
    for (int k = 1; k <= 60; k++) {
        MoveResult r = follow_step();
        if (r != MOVE_RUNNING) {
            *why = r;
            return k;
        }
    }
    *why = MOVE_RUNNING;
    return 0;
}

static void test_step_further(void **state)
{
    (void)state;
    follow_at(ROBOT_SIDE_RIGHT, 35);
    MoveResult r;
    int k = step_to(ROBOT_SIDE_RIGHT, 55, &r);
    assert_int_equal(r, MOVE_STEP);
    /* the median of five needs three new readings, then four steady ones */
    assert_int_equal(k, 7);
    bool closer = true;
    int16_t size = 0;
    ai_wall_last_step(&closer, &size);
    assert_false(closer);
    assert_int_equal(size, 20);
}

static void test_step_closer(void **state)
{
    (void)state;
    follow_at(ROBOT_SIDE_LEFT, 35);
    MoveResult r;
    assert_int_not_equal(step_to(ROBOT_SIDE_LEFT, 20, &r), 0);
    assert_int_equal(r, MOVE_STEP);
    bool closer = false;
    int16_t size = 0;
    ai_wall_last_step(&closer, &size);
    assert_true(closer);
    assert_int_equal(size, 15);
}

/* Every step from 35 cm between -22 and +25: a landmark exactly when it
 * is P_LM_MIN or more, of the right kind and size. */
static void test_step_sizes(void **state)
{
    (void)state;
    for (int lm_min = 9; lm_min <= 15; lm_min += 6) {
        for (int delta = -22; delta <= 25; delta++) {
            setup(NULL);
            assert_true(ai_params_set(P_LM_MIN, (int16_t)lm_min));
            follow_at(ROBOT_SIDE_RIGHT, 35);
            MoveResult r;
            int k = step_to(ROBOT_SIDE_RIGHT, (uint8_t)(35 + delta), &r);
            int mag = abs(delta);
            if (mag >= lm_min) {
                if (r != MOVE_STEP) fail_msg("a step of %d cm (P_LM_MIN %d) made no landmark", delta, lm_min);
                bool closer;
                int16_t size;
                ai_wall_last_step(&closer, &size);
                assert_int_equal(closer, delta < 0);
                assert_int_equal(size, mag);
            } else if (k != 0) {
                fail_msg("a step of %d cm (P_LM_MIN %d) stopped following: %d", delta, lm_min, r);
            }
        }
    }
}

/* A reading of 70 among 35s (a black cabinet), or two: the median of
 * five ignores them, so the steering is exactly what it is without. */
static void test_wild_readings(void **state)
{
    (void)state;
    int8_t clean[80];
    for (int wild = 0; wild <= 2; wild++) {
        setup(NULL);
        follow_at(ROBOT_SIDE_RIGHT, 35);
        for (int k = 0; k < 80; k++) {
            mock.ir[MOCK_IR_RIGHT] = (k >= 20 && k < 20 + wild) ? 70 : 35;
            assert_int_equal(follow_step(), MOVE_RUNNING);
            if (wild == 0) clean[k] = mock.angle;
            else assert_int_equal(mock.angle, clean[k]);
        }
    }
}

/* The gap filter, with the right sensor's readings queued (will_return):
 * a gap of P_LOSS_N - 1 readings of nothing keeps contact, also when the
 * "nothing" is a reading beyond P_CONTACT_MAX. */
static void gap(uint8_t nothing, int len, int loss_n)
{
    mock.script |= MOCK_SCRIPT_IR(MOCK_IR_RIGHT);
    will_return_count(IRGetRightD, 35, 46); /* follow_at's 6 + 40 */
    follow_at(ROBOT_SIDE_RIGHT, 35);
    will_return_count(IRGetRightD, nothing, len);
    will_return_count(IRGetRightD, 35, 20);
    for (int k = 1; k <= len + 20; k++) {
        MoveResult r = follow_step();
        if (len < loss_n) {
            assert_int_equal(r, MOVE_RUNNING);
            assert_true(ai_ir_wall(ROBOT_SIDE_RIGHT));
        } else if (k < loss_n) {
            assert_int_equal(r, MOVE_RUNNING);
        } else {
            assert_int_equal(r, MOVE_LOST); /* on the P_LOSS_N-th reading of nothing, and after */
            assert_false(ai_ir_wall(ROBOT_SIDE_RIGHT));
            for (int rest = len + 20 - k; rest > 0; rest--) (void)IRGetRightD(); /* drain the queue */
            return;
        }
    }
    assert_true(len < loss_n);
}

static void test_short_gap_keeps_contact(void **state)
{
    (void)state;
    gap(IR_NONE, ai_param(P_LOSS_N) - 1, ai_param(P_LOSS_N));
    setup(NULL);
    gap(100, ai_param(P_LOSS_N) - 1, ai_param(P_LOSS_N));
    setup(NULL);
    assert_true(ai_params_set(P_LOSS_N, 12));
    gap(IR_NONE, 11, 12);
}

static void test_long_gap_loses_contact(void **state)
{
    (void)state;
    gap(IR_NONE, ai_param(P_LOSS_N), ai_param(P_LOSS_N));
    setup(NULL);
    gap(IR_NONE, 30, ai_param(P_LOSS_N));
    setup(NULL);
    gap(90, ai_param(P_LOSS_N), ai_param(P_LOSS_N)); /* beyond P_CONTACT_MAX (80) */
    setup(NULL);
    assert_true(ai_params_set(P_LOSS_N, 12));
    gap(IR_NONE, 12, 12);
}

/* Seeking a wall: contact after P_GAIN_N readings in a row, not before. */
static void test_gain_filter(void **state)
{
    (void)state;
    ai_motion_seek_start(ROBOT_SIDE_RIGHT, 300);
    assert_true(mock.speed > 0);
    static const uint8_t seen[] = { IR_NONE, 40, 40, 40, IR_NONE, 40, 40, 40, 40 };
    for (size_t k = 0; k < sizeof seen; k++) {
        mock.ir[MOCK_IR_RIGHT] = seen[k];
        ai_odo_update();
        ai_ir_update();
        MoveResult r = ai_motion_seek_step();
        mock_world_step(ROBOT_STEP_MS);
        assert_int_equal(r, k == sizeof seen - 1 ? MOVE_DONE : MOVE_RUNNING);
    }
    assert_int_equal(ai_ir_dist(ROBOT_SIDE_RIGHT), 40);
}

/* No wall within reach: MOVE_LIMIT after max_cm of travel (0.7 cm a step). */
static void test_seek_limit(void **state)
{
    (void)state;
    ai_motion_seek_start(ROBOT_SIDE_LEFT, 50);
    int k = 0;
    MoveResult r = MOVE_RUNNING;
    while (r == MOVE_RUNNING && k < 500) {
        ai_odo_update();
        ai_ir_update();
        r = ai_motion_seek_step();
        mock_world_step(ROBOT_STEP_MS);
        k++;
    }
    assert_int_equal(r, MOVE_LIMIT);
    assert_in_range(k, 70, 76);
    assert_int_equal(mock.speed, 0);
}

/* Something ahead: one close reading is not enough, two in a row stop. */
static void test_front_stop(void **state)
{
    (void)state;
    follow_at(ROBOT_SIDE_RIGHT, 35);
    mock.ir[MOCK_IR_RFRONT] = 25;
    assert_int_equal(follow_step(), MOVE_RUNNING);
    mock.ir[MOCK_IR_RFRONT] = IR_NONE;
    assert_int_equal(follow_step(), MOVE_RUNNING);
    mock.ir[MOCK_IR_LFRONT] = 29; /* under P_FRONT_STOP, 30 */
    assert_int_equal(follow_step(), MOVE_RUNNING);
    mock.ir[MOCK_IR_FRONT] = 28;
    uint32_t stops = mock.n_stop;
    assert_int_equal(follow_step(), MOVE_FRONT);
    assert_int_equal(mock.n_stop, stops + 1);
    assert_int_equal(mock.speed, 0);
    setup(NULL);
    follow_at(ROBOT_SIDE_RIGHT, 35);
    mock.ir[MOCK_IR_FRONT] = 30;
    for (int k = 0; k < 10; k++) assert_int_equal(follow_step(), MOVE_RUNNING);
}

static void test_bump(void **state)
{
    (void)state;
    follow_at(ROBOT_SIDE_RIGHT, 35);
    mock.bumps = BMP_RIGHTFRONT;
    mock.mv_blocking = true;
    assert_int_equal(follow_step(), MOVE_BUMP);
    assert_int_equal(mock.n_reset, 1);
    assert_false(mock.mv_blocking);
    assert_int_equal(mock.speed, 0);
}


/* Backing off from a bump while the switch that fired is still pressed
 * (as it is, against the wall): the back-off runs and the robot goes
 * back; only a switch behind stops a move backwards; going forward any
 * switch stops it. */
static void test_back_off_while_pressed(void **state)
{
    (void)state;
    mock.bumps = BMP_RIGHTFRONT | BMP_FRONTRIGHT;
    ai_motion_move_start(-10);
    int k = 0;
    MoveResult r = MOVE_RUNNING;
    for (; k < 100 && r == MOVE_RUNNING; k++) {
        ai_odo_update();
        ai_ir_update();
        r = ai_motion_move_step();
        if (r == MOVE_RUNNING) assert_true(mock.speed < 0);
        mock_world_step(ROBOT_STEP_MS);
    }
    assert_int_equal(r, MOVE_DONE);
    assert_true(mock.x_mm < -80 && mock.x_mm > -120); /* 10 cm back */
    mock.bumps = BMP_REARLEFT;
    ai_motion_move_start(-10);
    assert_int_equal(ai_motion_move_step(), MOVE_BUMP);
    mock.bumps = BMP_RIGHTBACK;
    ai_motion_move_start(-10);
    assert_int_equal(ai_motion_move_step(), MOVE_BUMP);
    mock.bumps = BMP_LEFTFRONT;
    ai_motion_move_start(10);
    assert_int_equal(ai_motion_move_step(), MOVE_BUMP);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_step_further, setup),
        cmocka_unit_test_setup(test_step_closer, setup),
        cmocka_unit_test_setup(test_step_sizes, setup),
        cmocka_unit_test_setup(test_wild_readings, setup),
        cmocka_unit_test_setup(test_short_gap_keeps_contact, setup),
        cmocka_unit_test_setup(test_long_gap_loses_contact, setup),
        cmocka_unit_test_setup(test_gain_filter, setup),
        cmocka_unit_test_setup(test_seek_limit, setup),
        cmocka_unit_test_setup(test_front_stop, setup),
        cmocka_unit_test_setup(test_bump, setup),
        cmocka_unit_test_setup(test_back_off_while_pressed, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
