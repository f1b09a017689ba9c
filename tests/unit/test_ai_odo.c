/* Odometry (src/ai/ai_odo.c) against the mock's counters: encoder ticks
 * to mm along the measured heading (any heading, not only the axes) with
 * P_SCALE and no rounding loss, the 16-bit counters wrapping, the mouse's
 * heading when it tracks the floor and its count as the distance, the
 * fallback to the commanded rotation when it does not, the encoder scale
 * and the ticks of a quarter turn learnt from the mouse, turns on the spot
 * measured by the encoders or the mouse, a turn's yaw taken out and room
 * made for it beside a wall, and the building's grid. */
#include "ai_test.h"

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

/* Both counters move by `t1`, `t2`, then one odometry update. */
static void ticks(int16_t t1, int16_t t2)
{
    mock.tick1 = (int16_t)(uint16_t)((uint16_t)mock.tick1 + (uint16_t)t1);
    mock.tick2 = (int16_t)(uint16_t)((uint16_t)mock.tick2 + (uint16_t)t2);
    ai_odo_update();
}

static void test_ticks_to_mm(void **state)
{
    (void)state;
    ticks(100, 100); /* 100 ticks of 12 mm, less 1% slip (P_SCALE 990) */
    assert_int_equal(ai_odo_x(), 1188);
    assert_int_equal(ai_odo_y(), 0);
    assert_int_equal(ai_odo_meter(), 1188);
    assert_true(ai_params_set(P_SCALE, 1000));
    ticks(100, 100);
    assert_int_equal(ai_odo_x(), 1188 + 1200);
    assert_true(ai_params_set(P_SCALE, 800));
    ticks(50, 150); /* the mean of the tracks: 100 */
    assert_int_equal(ai_odo_x(), 1188 + 1200 + 960);
    assert_int_equal(ai_odo_meter(), 1188 + 1200 + 960);
    assert_int_equal(ai_odo_enc_scale(), 800); /* setting the parameter restarts what is learnt */
}

/* Travel goes along the measured heading, whatever it is. */
static void test_any_heading(void **state)
{
    (void)state;
    assert_true(ai_params_set(P_SCALE, 1000));
    ai_odo_set_heading(30000);
    ticks(100, 100); /* 1200 mm at 30 degrees */
    assert_int_equal(ai_odo_x(), 1039); /* 1200 cos 30 = 1039.2 */
    assert_int_equal(ai_odo_y(), 600);
    ai_odo_set_heading(-135000);
    ticks(100, 100);
    assert_int_equal(ai_odo_x(), 1039 - 849); /* 1200 / sqrt 2 = 848.5 */
    assert_int_equal(ai_odo_y(), 600 - 848); /* -248.5: whole mm, towards zero */
    assert_int_equal(ai_odo_meter(), 2400);
    /* the axis direction is the one nearest the reference heading */
    assert_int_equal(ai_odo_dir_of(44000), ROBOT_DIR_E);
    assert_int_equal(ai_odo_dir_of(46000), ROBOT_DIR_N);
    assert_int_equal(ai_odo_dir_of(-170000), ROBOT_DIR_W);
    assert_int_equal(ai_odo_dir_of(-100000), ROBOT_DIR_S);
    assert_int_equal(ai_odo_dir_of(179999 + 360000), ROBOT_DIR_W);
}

static void test_axis_directions(void **state)
{
    (void)state;
    static const int sx[4] = { 1, 0, -1, 0 }, sy[4] = { 0, 1, 0, -1 };
    int32_t x = 0, y = 0, meter = 0;
    for (uint8_t d = 0; d < 4; d++) {
        ai_odo_set_dir(d);
        assert_int_equal(ai_odo_dir(), d);
        int32_t along = ai_odo_along(d);
        ticks(50, 50); /* 594 mm ahead */
        x += sx[d] * 594;
        y += sy[d] * 594;
        meter += 594;
        assert_int_equal(ai_odo_x(), x);
        assert_int_equal(ai_odo_y(), y);
        assert_int_equal(ai_odo_along(d), along + 594);
        assert_int_equal(ai_odo_along(ai_odo_dir_add(d, 2)), -(along + 594));
        ticks(-25, -25); /* backing: the odometer still counts up */
        x -= sx[d] * 297;
        y -= sy[d] * 297;
        meter += 297;
        assert_int_equal(ai_odo_x(), x);
        assert_int_equal(ai_odo_y(), y);
        assert_int_equal(ai_odo_meter(), meter);
    }
    ai_odo_set_along(ROBOT_DIR_W, 500);
    assert_int_equal(ai_odo_x(), -500);
    ai_odo_set_along(ROBOT_DIR_S, 70);
    assert_int_equal(ai_odo_y(), -70);
}

/* One track a tick per update is 5.94 mm a time: the fractions add up. */
static void test_no_rounding_loss(void **state)
{
    (void)state;
    for (int i = 0; i < 7; i++) ticks(1, 0);
    assert_int_equal(ai_odo_x(), 41); /* 41.58 */
    for (int i = 7; i < 1000; i++) ticks(1, 0);
    assert_int_equal(ai_odo_x(), 5940);
    for (int i = 0; i < 1000; i++) ticks(0, -1);
    assert_int_equal(ai_odo_x(), 0);
    assert_int_equal(ai_odo_meter(), 11880);
    /* at an angle the same: 1000 steps of 5.94 mm at 60 degrees */
    ai_odo_set_heading(60000);
    for (int i = 0; i < 1000; i++) ticks(1, 0);
    assert_int_equal(ai_odo_x(), 2970);
    assert_int_equal(ai_odo_y(), 5144); /* 5940 sin 60 = 5144.2 */
}

static void test_counter_wrap(void **state)
{
    (void)state;
    assert_true(ai_params_set(P_SCALE, 1000));
    mock.tick1 = 32700;
    mock.tick2 = 32760;
    ai_odo_init(); /* the counters are where they are: no jump */
    ai_odo_update();
    assert_int_equal(ai_odo_x(), 0);
    for (int i = 0; i < 10; i++) ticks(10, 10); /* both wrap past 32767 */
    assert_true(mock.tick1 < 0 && mock.tick2 < 0);
    assert_int_equal(ai_odo_x(), 1200);
    /* backwards across -32768 the other way */
    mock.tick1 = -32760;
    mock.tick2 = -32700;
    ai_odo_init();
    for (int i = 0; i < 10; i++) ticks(-10, -10);
    assert_true(mock.tick1 > 0 && mock.tick2 > 0);
    assert_int_equal(ai_odo_x(), -1200);
    assert_int_equal(ai_odo_meter(), 1200);
    /* one big update across the wrap */
    mock.tick1 = mock.tick2 = 30000;
    ai_odo_init();
    ticks(5000, 5000);
    assert_int_equal(ai_odo_x(), 60000);
}

/* Drive 108 mm straight with the mouse counting `permille` of it. */
static void drive_mouse(int permille)
{
    mock.mouse_x = (int16_t)(mock.mouse_x + (108 * MOCK_MOUSE_CPCM / 10) * permille / 1000);
    ticks(9, 9);
}

static void test_mouse_yaw(void **state)
{
    (void)state;
    assert_false(ai_odo_mouse_ok());
    drive_mouse(1000);
    assert_true(ai_odo_mouse_ok());
    ai_odo_command(9); /* ignored while the mouse keeps the heading */
    mock.mouse_y = (int16_t)(mock.mouse_y + 1000);
    ai_odo_update();
    assert_int_equal(ai_odo_yaw(), 26068); /* 1000 counts of 26068 udeg */
    mock.mouse_y = (int16_t)(mock.mouse_y - 3);
    ai_odo_update();
    ai_odo_update();
    assert_int_equal(ai_odo_yaw(), 26068 - 78); /* 3 counts: 78.2 mdeg, the rest kept */
    mock.mouse_y = (int16_t)(mock.mouse_y - 2);
    ai_odo_update();
    assert_int_equal(ai_odo_yaw(), 26068 - 130); /* 5 counts: 130.34 */
    /* the mouse's Y counter wraps like the encoders' */
    ai_odo_yaw_set(0);
    mock.mouse_y = 32760;
    ai_odo_init();
    drive_mouse(1000);
    assert_true(ai_odo_mouse_ok());
    mock.mouse_y = (int16_t)(uint16_t)(32760u + 20u);
    ai_odo_update();
    assert_int_equal(ai_odo_yaw(), 521); /* 20 counts */
}

/* While the mouse tracks, its count is the distance: the tracks may slip. */
static void test_mouse_distance(void **state)
{
    (void)state;
    drive_mouse(1000);
    assert_true(ai_odo_mouse_ok());
    int32_t x = ai_odo_x();
    /* the encoders count 108 mm, the floor moved 100 */
    mock.mouse_x = (int16_t)(mock.mouse_x + 100 * MOCK_MOUSE_CPCM / 10);
    ticks(9, 9);
    assert_int_equal(ai_odo_x(), x + 100);
    /* over 2 m of that the encoders' scale is learnt: 100/108 of what they count, a quarter at a time */
    for (int i = 0; i < 21; i++) {
        mock.mouse_x = (int16_t)(mock.mouse_x + 100 * MOCK_MOUSE_CPCM / 10);
        ticks(9, 9);
    }
    int16_t s = ai_odo_enc_scale();
    assert_true(s < 990 && s > 926 + (990 - 926) * 3 / 4 - 3);
    for (int k = 0; k < 30; k++) {
        for (int i = 0; i < 20; i++) {
            mock.mouse_x = (int16_t)(mock.mouse_x + 100 * MOCK_MOUSE_CPCM / 10);
            ticks(9, 9);
        }
    }
    assert_true(ai_odo_enc_scale() >= 922 && ai_odo_enc_scale() <= 930);
    /* now the mouse stops tracking: the encoders at the learnt scale */
    drive_mouse(0);
    assert_false(ai_odo_mouse_ok());
    x = ai_odo_x();
    ticks(90, 90);
    assert_true(labs((long)(ai_odo_x() - x - 1080 * ai_odo_enc_scale() / 1000)) <= 1);
}

static void test_mouse_fallback(void **state)
{
    (void)state;
    drive_mouse(500); /* half the travel: not tracking */
    assert_false(ai_odo_mouse_ok());
    ai_odo_command(9); /* 10 deg/s for a 35 ms step: 350 mdeg */
    for (int i = 0; i < 10; i++) {
        mock.mouse_y = (int16_t)(mock.mouse_y + 500); /* not believed */
        ai_odo_update();
    }
    assert_int_equal(ai_odo_yaw(), 3500);
    ai_odo_command(-9);
    for (int i = 0; i < 4; i++) ai_odo_update();
    assert_int_equal(ai_odo_yaw(), 3500 - 1400);
    ai_odo_command(0);
    ai_odo_update();
    assert_int_equal(ai_odo_yaw(), 2100);
}

static void test_mouse_trust_threshold(void **state)
{
    (void)state;
    drive_mouse(700);
    assert_true(ai_odo_mouse_ok());
    drive_mouse(550); /* under the 60% it must see */
    assert_false(ai_odo_mouse_ok());
    drive_mouse(650);
    assert_true(ai_odo_mouse_ok());
    drive_mouse(0); /* unplugged */
    assert_false(ai_odo_mouse_ok());
    /* P_MOUSE_UDEG 0: the mouse is ignored however well it tracks */
    assert_true(ai_params_set(P_MOUSE_UDEG, 0));
    drive_mouse(1000);
    assert_false(ai_odo_mouse_ok());
}

/* A turn on the spot: `t1`, `t2` ticks counted, `mouse` counts of Y. */
static void turn_quarter(int16_t t1, int16_t t2, int16_t mouse)
{
    uint8_t dir = ai_odo_dir();
    ai_motion_turn_start(1);
    assert_int_equal(mock.last_turn, MOCK_TICKS90);
    assert_int_equal(ai_odo_dir(), ai_odo_dir_add(dir, 1));
    /* half way: still turning */
    mock.tick1 = (int16_t)(mock.tick1 + t1 / 2);
    mock.tick2 = (int16_t)(mock.tick2 + t2 / 2);
    mock.mouse_y = (int16_t)(mock.mouse_y + mouse / 2);
    ai_odo_update();
    mock.tick1 = (int16_t)(mock.tick1 + (t1 - t1 / 2));
    mock.tick2 = (int16_t)(mock.tick2 + (t2 - t2 / 2));
    mock.mouse_y = (int16_t)(mock.mouse_y + (mouse - mouse / 2));
    mock.mv_blocking = false;
    ai_odo_update();
}

static void test_turn_by_encoders(void **state)
{
    (void)state;
    int32_t x = ai_odo_x(), y = ai_odo_y(), meter = ai_odo_meter();
    turn_quarter(-19, 23, 0); /* uneven tracks: a mean of 2 ticks forward, which is no travel */
    assert_int_equal(ai_odo_x(), x);
    assert_int_equal(ai_odo_y(), y);
    assert_int_equal(ai_odo_meter(), meter);
    assert_int_equal(ai_odo_yaw(), 21 * 90000 / 19 - 90000); /* 21 ticks counted for 19 */
    ai_odo_yaw_set(0);
    turn_quarter(-19, 19, 0);
    assert_int_equal(ai_odo_yaw(), 0);
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_W);
    /* the heading is 190 degrees (the first turn went 100): 118.8 mm that way */
    assert_int_equal(ai_odo_heading(), 21 * 90000 / 19 + 90000 - 360000);
    ticks(10, 10);
    assert_int_equal(ai_odo_x(), x - 117); /* 118.8 cos 189.5 = -117.2 */
    assert_int_equal(ai_odo_y(), y - 19);  /* 118.8 sin 189.5 = -19.6 */
    /* without a mouse nothing is learnt about the turns */
    assert_int_equal(ai_odo_t90(), 1900);
}

/* A robot whose first move is a turn (put down at a node, sent on): no
 * travel has tried the mouse yet, but a turn it saw and that agrees with
 * the encoders is taken from it, not from the untaught ticks; after a
 * stretch on which the mouse saw nothing, its turns no longer count. */
static void test_first_turn_by_mouse(void **state)
{
    (void)state;
    assert_false(ai_odo_mouse_ok());
    turn_quarter(-21, 21, 3453); /* 21 ticks counted for the default 19, the mouse saw 90 degrees */
    assert_true(labs((long)ai_odo_yaw()) <= 30);
    ai_odo_yaw_set(0);
    for (int i = 0; i < 40; i++) ticks(1, 1); /* 24 cm, the mouse still */
    assert_false(ai_odo_mouse_ok());
    turn_quarter(-21, 21, 3453);
    assert_int_equal(ai_odo_yaw(), 21 * 9000000 / ai_odo_t90() - 90000);
}

static void test_turn_by_mouse(void **state)
{
    (void)state;
    drive_mouse(1000);
    assert_true(ai_odo_mouse_ok());
    /* the tracks slipped (21 ticks counted), the mouse saw 90 degrees */
    turn_quarter(-21, 21, 3453);
    assert_true(labs((long)ai_odo_yaw()) <= 30);
    /* and it teaches the ticks a quarter turn takes, a quarter of the way
     * from 19 to the 21 seen */
    assert_int_equal(ai_odo_t90(), 1900 + (21 * 9000000 / 90012 - 1900) / 4);
    int32_t t90 = ai_odo_t90();
    /* a mouse that lost the floor mid-turn (30 degrees seen): the encoders' figure,
     * at the ticks learnt */
    ai_odo_yaw_set(0);
    turn_quarter(-21, 21, 1151);
    assert_int_equal(ai_odo_yaw(), 21 * 9000000 / t90 - 90000);
    assert_int_equal(ai_odo_t90(), t90); /* ... and nothing learnt from it */
    /* a turn asked for takes the ticks learnt */
    ai_odo_yaw_set(0);
    ai_motion_turn_start(1);
    assert_int_equal(mock.last_turn, (9000 * t90 + 450000) / 900000);
}

/* A turn takes out the yaw the robot had (a wall followed at a slant):
 * it ends facing the reference turned, not the reference's error kept;
 * only so much of it, though; a turn to a heading is from the heading. */
static void test_turn_takes_out_yaw(void **state)
{
    (void)state;
    int32_t t90 = ai_odo_t90();
    ai_odo_set_ref(0);
    ai_odo_yaw_set(10000); /* the robot points 10 degrees left of the reference */
    ai_motion_turn_start(1);
    assert_int_equal(mock.last_turn, (8000 * t90 + 450000) / 900000);
    assert_int_equal(ai_odo_ref(), ai_norm(ai_odo_heading() - 10000 + 90000));
    ai_odo_yaw_set(-70000); /* more than a turn takes out: 45 degrees of it */
    ai_motion_turn_mdeg(-90000);
    assert_int_equal(mock.last_turn, -((4500 * t90 + 450000) / 900000));
    ai_odo_yaw_set(20000);
    int32_t th = ai_odo_heading();
    ai_motion_turn_to(ai_norm(th + 30000));
    assert_int_equal(mock.last_turn, (3000 * t90 + 450000) / 900000);
    assert_int_equal(ai_odo_ref(), ai_norm(th + 30000));
}

/* One step of a turn under way: readings, the turn's poll, 35 ms of the
 * world; the turns and the furthest back the robot went are counted. */
static MoveResult turn_tick(double *least_x)
{
    ai_odo_update();
    ai_ir_update();
    MoveResult r = ai_motion_turn_step();
    mock_world_step(ROBOT_STEP_MS);
    if (mock.x_mm < *least_x) *least_x = mock.x_mm;
    return r;
}

/* A quarter turn left with walls `left_cm` and `right_cm` off the side
 * sensors (IR_NONE: none): a wall 17 cm off the left one, where the front
 * corner would swing into it, and the robot first turns 15 degrees
 * towards it, backs off at that slant (away from it) and makes the rest
 * of the turn; it ends facing the reference turned by the quarter.  With
 * the wall 30 cm off, one plain turn.  Returns the least x the robot's
 * centre reached (mm; backing off is negative). */
static double turn_left_between(uint8_t left_cm, uint8_t right_cm, uint32_t *turns)
{
    setup(NULL);
    mock.ir[MOCK_IR_LEFT] = left_cm;
    mock.ir[MOCK_IR_RIGHT] = right_cm;
    for (int i = 0; i < 10; i++) {
        ai_odo_update();
        ai_ir_update();
    }
    int32_t ref = ai_odo_ref();
    ai_motion_turn_start(1);
    double least_x = 0;
    int i;
    for (i = 0; i < 400 && turn_tick(&least_x) == MOVE_RUNNING; i++) {
    }
    assert_true(i < 400);
    assert_int_equal(ai_odo_ref(), ai_norm(ref + 90000));
    assert_true(fabs(mock.heading_deg - 90) < 6);
    *turns = mock.n_turn;
    return least_x;
}

static double turn_left_beside(uint8_t left_cm, uint32_t *turns) { return turn_left_between(left_cm, IR_NONE, turns); }

static void test_turn_makes_room(void **state)
{
    (void)state;
    uint32_t turns;
    double x = turn_left_beside(17, &turns);
    assert_int_equal(turns, 2);
    assert_true(x < -150 && x > -250); /* 5 cm of room at 15 degrees: 19 cm back */
    x = turn_left_beside(30, &turns);
    assert_int_equal(turns, 1);
    assert_true(x > -5);
    /* the rear corner on the right swings as far out as the front one on
     * the left: a desk 18 cm off the right sensor wants room too (turned
     * 15 degrees towards it first, backed off) */
    x = turn_left_between(IR_NONE, 18, &turns);
    assert_int_equal(turns, 2);
    assert_true(x < -50);
    x = turn_left_between(IR_NONE, 30, &turns);
    assert_int_equal(turns, 1);
}

/* Straight walls along the building's grid correct the heading. */
static void test_grid(void **state)
{
    (void)state;
    int32_t g, axis = 0;
    assert_false(ai_odo_grid(&g));
    /* 3 m of wall at 1 degree before any turn: the grid */
    for (int i = 0; i < 299; i++) assert_false(ai_odo_grid_wall(1000, 10, &axis));
    ai_odo_grid_wall(1000, 10, &axis);
    assert_true(ai_odo_grid(&g));
    assert_int_equal(g, 1000);
    /* a wall 2 degrees off a grid direction pulls the heading towards it
     * (1/64 of the difference a step), the yaw kept, and says which */
    ai_odo_set_heading(93000);
    ai_odo_yaw_set(500);
    for (int i = 0; i < 50; i++) assert_true(ai_odo_grid_wall(ai_odo_heading(), 7, &axis));
    assert_true(ai_odo_heading() < 92000 && ai_odo_heading() > 91000);
    assert_int_equal(ai_odo_yaw(), 500);
    assert_true(axis > 90800 && axis < 91200);
    /* one 20 degrees off (a slanted wall) corrects nothing */
    ai_odo_set_heading(111000);
    for (int i = 0; i < 50; i++) assert_false(ai_odo_grid_wall(111000, 7, &axis));
    assert_int_equal(ai_odo_heading(), 111000);
    /* learnt again after a reset */
    ai_odo_grid_reset();
    assert_false(ai_odo_grid(&g));
}

/* A first wall that read 10 degrees out (a line through staggered faces)
 * sets the grid, but the walls along the true grid, more of them by
 * length, outvote it, whatever else comes between them; until then they
 * correct nothing. */
static void test_grid_outvoted(void **state)
{
    (void)state;
    int32_t g, axis = 0;
    for (int i = 0; i < 300; i++) ai_odo_grid_wall(80000, 10, &axis);
    assert_true(ai_odo_grid(&g));
    assert_int_equal(g, 80000);
    ai_odo_set_heading(500);
    bool swapped = false;
    for (int i = 0; i < 40 && !swapped; i++) {
        assert_false(ai_odo_grid_wall(45000, 50, &axis)); /* a slanted wing */
        swapped = ai_odo_grid_wall(500, 300, &axis);
        if (!swapped) assert_int_equal(ai_odo_heading(), 500);
    }
    assert_true(swapped);
    assert_true(ai_odo_grid(&g));
    assert_true(g >= 0 && g < 1000);
    /* and the true grid stays: one more short wrong reading does not undo it */
    assert_false(ai_odo_grid_wall(80000, 300, &axis));
    assert_true(ai_odo_grid(&g));
    assert_true(g >= 0 && g < 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_ticks_to_mm, setup),
        cmocka_unit_test_setup(test_axis_directions, setup),
        cmocka_unit_test_setup(test_any_heading, setup),
        cmocka_unit_test_setup(test_no_rounding_loss, setup),
        cmocka_unit_test_setup(test_counter_wrap, setup),
        cmocka_unit_test_setup(test_mouse_yaw, setup),
        cmocka_unit_test_setup(test_mouse_distance, setup),
        cmocka_unit_test_setup(test_mouse_fallback, setup),
        cmocka_unit_test_setup(test_mouse_trust_threshold, setup),
        cmocka_unit_test_setup(test_turn_by_encoders, setup),
        cmocka_unit_test_setup(test_first_turn_by_mouse, setup),
        cmocka_unit_test_setup(test_turn_by_mouse, setup),
        cmocka_unit_test_setup(test_turn_takes_out_yaw, setup),
        cmocka_unit_test_setup(test_turn_makes_room, setup),
        cmocka_unit_test_setup(test_grid, setup),
        cmocka_unit_test_setup(test_grid_outvoted, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
