/* Points seen near (src/ai/ai_near.c): a reading (ai_ir_update's, this
 * step's: sense() below) becomes a point in
 * odometry's frame; before a turn on the spot, a point beside the body
 * inside the corners' circle asks for the straight move that takes it out
 * (back for one beside the front half, on for one beside the rear half,
 * nothing when both, or when the point lies inside the body, or after a
 * metre and a half of travel); and a big turn makes that move first.
 * A point a front sensor saw in the path stops a seek, and the way into
 * a room, short of it. */
#include "ai_test.h"

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

/* One step's sensing: the readings taken, then made points. */
static void sense(void)
{
    ai_ir_update();
    ai_near_update();
}

/* The right-front sensor reads 40 cm at the origin, facing east: a point
 * 47 cm ahead and 13.4 cm to the right of the centre. */
static void seen_right_front(void)
{
    ai_odo_set_pos(0, 0);
    mock.ir[MOCK_IR_RFRONT] = 40;
    sense();
    mock.ir[MOCK_IR_RFRONT] = IR_NONE;
}

static void test_point_beside_front_half(void **state)
{
    (void)state;
    seen_right_front();
    ai_odo_set_pos(300, 0); /* 30 cm on: the point beside the front half */
    int32_t mv = ai_near_turn_room();
    assert_true(mv < -30 && mv > -50); /* back by about 4 cm */
    ai_odo_set_pos(600, 0); /* past it: beside the rear half */
    mv = ai_near_turn_room();
    assert_true(mv > 60 && mv < 80); /* on by about 7 cm */
    ai_odo_set_pos(0, 0); /* still 47 cm ahead: clear of the corners */
    assert_int_equal(ai_near_turn_room(), 0);
    ai_odo_set_pos(400, -50); /* it would be inside the body: a stale point */
    assert_int_equal(ai_near_turn_room(), 0);
}

/* A wall alongside, seen all the way: points beside both halves, and no
 * straight move helps (the side sensors' own room is for that). */
static void test_wall_alongside(void **state)
{
    (void)state;
    mock.ir[MOCK_IR_RIGHT] = 14;
    for (int32_t x = -400; x <= 0; x += 50) {
        ai_odo_set_pos(x, 0);
        sense();
    }
    assert_int_equal(ai_near_turn_room(), 0);
}

/* Forgotten after 1.5 m of travel. */
static void test_forgotten(void **state)
{
    (void)state;
    seen_right_front();
    for (int i = 0; i < 130; i++) { /* 130 ticks of 1.2 cm, both tracks */
        mock.tick1 = (int16_t)(mock.tick1 + 1);
        mock.tick2 = (int16_t)(mock.tick2 + 1);
        ai_odo_update();
    }
    ai_odo_set_pos(300, 0);
    assert_int_equal(ai_near_turn_room(), 0);
}

/* A quarter turn with the point beside the front half: the robot backs
 * off first, then turns. */
static void test_turn_backs_off_first(void **state)
{
    (void)state;
    ai_odo_set_pos(0, 0);
    ai_odo_set_heading(0);
    mock.ir[MOCK_IR_RFRONT] = 40;
    sense();
    mock.ir[MOCK_IR_RFRONT] = IR_NONE;
    ai_odo_set_pos(300, 0);
    double x0 = mock.x_mm, least = x0;
    ai_motion_turn_mdeg(90000);
    int i;
    MoveResult r = MOVE_RUNNING;
    for (i = 0; i < 400 && r == MOVE_RUNNING; i++) {
        ai_odo_update();
        ai_ir_update();
        r = ai_motion_turn_step();
        mock_world_step(ROBOT_STEP_MS);
        if (mock.x_mm < least) least = mock.x_mm;
    }
    assert_int_equal(r, MOVE_DONE);
    assert_true(least < x0 - 20); /* backed off */
    assert_true(fabs(mock.heading_deg - 90) < 6);
}

/* A corner in the path, seen by the right diagonal sensor 40 cm off (a
 * point 46.6 cm ahead and 13.4 cm right: inside the 15 cm either side of
 * the centre line the body needs): ai_near_path gives it as mm beyond
 * the nose (18 cm), on the right, until the robot is level with it, or
 * has turned more than 30 degrees; one 20 cm to the right is out of the
 * path, and a side sensor's point is none of its business. */
static void test_path_point(void **state)
{
    (void)state;
    seen_right_front();
    uint8_t side = 9;
    int32_t d = ai_near_path(&side);
    assert_true(d > 276 && d < 296);
    assert_int_equal(side, ROBOT_SIDE_RIGHT);
    ai_odo_set_pos(200, 0);
    d = ai_near_path(NULL);
    assert_true(d > 76 && d < 96);
    ai_odo_set_pos(300, 0); /* beside the body's front half: not ahead */
    assert_int_equal(ai_near_path(NULL), INT32_MAX);
    ai_odo_set_pos(200, 0);
    ai_odo_set_heading(-35000); /* turned 35 degrees since: no guide */
    assert_int_equal(ai_near_path(NULL), INT32_MAX);
    ai_test_reset();
    ai_odo_set_pos(0, 0);
    mock.ir[MOCK_IR_RFRONT] = 65; /* 19.8 cm right */
    sense();
    assert_int_equal(ai_near_path(NULL), INT32_MAX);
    ai_test_reset();
    ai_odo_set_pos(0, 0);
    mock.ir[MOCK_IR_RIGHT] = 30; /* a side sensor's point: the wall beside, no guide ahead */
    sense();
    ai_odo_set_pos(-400, -300);
    assert_int_equal(ai_near_path(NULL), INT32_MAX);
}

#define CORNER_MM 466.0 /* where seen_right_front's point lies ahead */

/* A move's steps, sensing and keeping points as the AI step does, until
 * it is no longer running (or `max` steps): its end, and the nose's
 * distance to the corner then, mm. */
static MoveResult drive(MoveResult (*step)(void), int max, double *gap)
{
    MoveResult r = MOVE_RUNNING;
    for (int i = 0; i < max && r == MOVE_RUNNING; i++) {
        ai_odo_update();
        sense();
        r = step();
        mock_world_step(ROBOT_STEP_MS);
    }
    *gap = CORNER_MM - 180 - mock.x_mm;
    return r;
}

/* Seeking straight on, with the corner seen once in the path and then
 * never again (the beam runs by its side): the seek stops short of it,
 * the nose about P_FRONT_STOP - 10 cm from it. */
static void test_seek_stops_for_kept_point(void **state)
{
    (void)state;
    seen_right_front();
    ai_motion_seek_start(ROBOT_SIDE_RIGHT, 200);
    double gap;
    assert_int_equal(drive(ai_motion_seek_step, 400, &gap), MOVE_FRONT);
    assert_true(gap > 100 && gap < ai_ir_stop_cm() * 10 + 5);
}

/* Going into a room slowly, the same: it stops short of a kept corner
 * that no sensor sees now, as for one the front sensors see (35 cm from
 * them, 25 cm beyond the nose), not at the end of the way in. */
static void test_room_entry_stops_for_kept_point(void **state)
{
    (void)state;
    seen_right_front();
    ai_room_enter_start(100);
    double gap;
    assert_int_equal(drive(ai_room_enter_step, 600, &gap), MOVE_DONE);
    assert_true(gap > 200 && gap < 255);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_point_beside_front_half, setup),
        cmocka_unit_test_setup(test_wall_alongside, setup),
        cmocka_unit_test_setup(test_forgotten, setup),
        cmocka_unit_test_setup(test_turn_backs_off_first, setup),
        cmocka_unit_test_setup(test_path_point, setup),
        cmocka_unit_test_setup(test_seek_stops_for_kept_point, setup),
        cmocka_unit_test_setup(test_room_entry_stops_for_kept_point, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
