/* The mapper's decisions (src/ai/ai_map.c) on each 3-point sonar pattern.
 * The robot follows a wall (right or left), the wall ends, the mapper
 * drives on and scans; the scan's kinds are scripted.  For each pattern of
 * hallway / wall / room / nothing on the right, ahead and on the left:
 * which turn it commands (MVTurn's sign and size, or none, through
 * expect_value), whether it makes a decision node, and the pathway kinds
 * that node carries to the monitor (SendNode).  Then the nodes made after
 * a decision (the wall gained, a step) and their links, and the look into
 * a room. */
#include "ai_test.h"

#define H SNR_HALLWAY
#define W SNR_WALL
#define U SNR_UNKNOWN
#define N SNR_NONE

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

static uint8_t ir_of(uint8_t side) { return side == ROBOT_SIDE_RIGHT ? MOCK_IR_RIGHT : MOCK_IR_LEFT; }

/* One AI step as ai_step runs the mapper, then 35 ms of the world. */
static void map_tick(void)
{
    ai_odo_update();
    ai_ir_update();
    ai_graph_send_some(4);
    (void)ai_map_step();
    mock_world_step(ROBOT_STEP_MS);
}

/* Mapping starts beside a wall on `side`; the wall ends; the mapper
 * drives on past its end and starts the scan. */
static void to_scan(uint8_t side)
{
    uint8_t s = ir_of(side);
    mock.ir[s] = 35;
    for (int i = 0; i < 6; i++) {
        ai_odo_update();
        ai_ir_update();
    }
    ai_map_start(side);
    for (int i = 0; i < 40; i++) map_tick();
    assert_true(mock.speed > 0);
    mock.ir[s] = IR_NONE;
    double x0 = mock.x_mm;
    for (int i = 0; i < 300 && mock.n_scan == 0; i++) map_tick();
    assert_int_equal(mock.n_scan, 1);
    assert_int_equal(mock.speed, 0);
    /* it drove on about as far as it stood from the wall (35 cm + P_APPROACH),
     * after the P_LOSS_N readings that lost it */
    assert_in_range((long)(mock.x_mm - x0), 350, 450);
    assert_int_equal(ai_test_sent(ROBOT_NODE_LANDMARK, 0), -1); /* a first loop records nothing before it */
}

typedef struct Case {
    uint8_t side;
    int16_t k[3]; /* right, forward, left */
    int16_t peek; /* P_PEEK */
    int16_t turn; /* MVTurn's ticks, 0 for none */
    bool node;    /* a decision node is made */
} Case;

static const Case cases[] = {
    /* following a wall on the right: a hallway there first (the smallest loop) */
    { ROBOT_SIDE_RIGHT, { H, W, W }, 90, -19, true },
    { ROBOT_SIDE_RIGHT, { H, H, H }, 90, -19, true },
    { ROBOT_SIDE_RIGHT, { H, H, W }, 90, -19, true },
    { ROBOT_SIDE_RIGHT, { H, W, U }, 90, -19, true },
    /* blocked ahead: the other way, else round */
    { ROBOT_SIDE_RIGHT, { W, W, H }, 90, 19, true },
    { ROBOT_SIDE_RIGHT, { W, W, U }, 90, 19, true },
    { ROBOT_SIDE_RIGHT, { W, W, W }, 90, 38, true },
    /* the wall is still there and the way ahead is open: a gap, no junction */
    { ROBOT_SIDE_RIGHT, { W, H, W }, 90, 0, false },
    { ROBOT_SIDE_RIGHT, { W, H, H }, 90, 0, false },
    { ROBOT_SIDE_RIGHT, { W, U, W }, 90, 0, false },
    /* a room on the followed side: look in (a quarter turn towards it) */
    { ROBOT_SIDE_RIGHT, { U, W, W }, 90, -19, true },
    { ROBOT_SIDE_RIGHT, { U, H, H }, 90, -19, true },
    /* ... unless looking in is off: then as if it were blocked */
    { ROBOT_SIDE_RIGHT, { U, H, W }, 0, 0, true },
    { ROBOT_SIDE_RIGHT, { U, W, H }, 0, 19, true },
    { ROBOT_SIDE_RIGHT, { U, W, W }, 0, 38, true },
    /* no scan result at all: a junction of unknown ways, straight on */
    { ROBOT_SIDE_RIGHT, { N, N, N }, 90, 0, true },
    /* following a wall on the left: the mirror image */
    { ROBOT_SIDE_LEFT, { W, W, H }, 90, 19, true },
    { ROBOT_SIDE_LEFT, { H, H, H }, 90, 19, true },
    { ROBOT_SIDE_LEFT, { H, W, W }, 90, -19, true },
    { ROBOT_SIDE_LEFT, { W, W, W }, 90, 38, true },
    { ROBOT_SIDE_LEFT, { W, H, W }, 90, 0, false },
    { ROBOT_SIDE_LEFT, { W, W, U }, 90, 19, true },
    { ROBOT_SIDE_LEFT, { W, H, U }, 90, 19, true },
    { ROBOT_SIDE_LEFT, { W, H, U }, 0, 0, true },
};

static void test_patterns(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const Case *t = &cases[c];
        setup(NULL);
        assert_true(ai_params_set(P_PEEK, t->peek));
        to_scan(t->side);
        memcpy(mock.kinds, t->k, sizeof mock.kinds);
        uint32_t sent = mock.n_nodes;
        mock.check |= MOCK_CHECK_TURN; /* with nothing queued, any MVTurn fails the test */
        if (t->turn) expect_value(MVTurn, ticks, t->turn);
        for (int i = 0; i < mock.scan_steps + 6; i++) map_tick();
        mock.check &= ~MOCK_CHECK_TURN;
        if (t->turn == 0) assert_true(mock.speed > 0); /* straight on, seeking the wall */
        int d = ai_test_sent(ROBOT_NODE_DECISION, sent);
        if (!t->node) {
            if (d >= 0) fail_msg("case %zu: a decision node where the wall goes on", c);
            continue;
        }
        if (d < 0) fail_msg("case %zu: no decision node sent", c);
        const RobotNode *n = &mock.nodes[d];
        assert_int_equal(n->heading, ROBOT_DIR_E);
        assert_int_equal(n->side, t->side);
        assert_int_equal(n->loop, 1);
        assert_int_equal(n->path[ROBOT_DIR_S], t->k[SNR_RIGHT]); /* SNR_* and ROBOT_PATH_* agree */
        assert_int_equal(n->path[ROBOT_DIR_E], t->k[SNR_FORWARD]);
        assert_int_equal(n->path[ROBOT_DIR_N], t->k[SNR_LEFT]);
        assert_int_equal(n->path[ROBOT_DIR_W], ROBOT_PATH_EXPLORED); /* the way it came */
        assert_in_range(n->x, 60, 80); /* 6 steps, the loss, and the approach past the wall */
        assert_int_equal(n->y, 0);
    }
}

/* After a right turn at a junction: the wall gained is a landmark linked
 * south of the decision node, whose south way is then explored; a step
 * further along is a landmark of its size, linked on. */
static void test_nodes_after_turn(void **state)
{
    (void)state;
    to_scan(ROBOT_SIDE_RIGHT);
    mock.kinds[SNR_RIGHT] = H;
    mock.kinds[SNR_FORWARD] = W;
    mock.kinds[SNR_LEFT] = W;
    for (int i = 0; i < 40 && !(mock.n_turn == 1 && !mock.mv_blocking); i++) map_tick();
    assert_int_equal(mock.last_turn, -19);
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_S);
    assert_true(fabs(mock.heading_deg + 90) < 0.01);
    /* seeking: a wall appears on the right after a while */
    for (int i = 0; i < 30; i++) map_tick();
    assert_true(mock.speed > 0);
    mock.ir[MOCK_IR_RIGHT] = 40;
    for (int i = 0; i < 60; i++) map_tick();
    mock.ir[MOCK_IR_RIGHT] = 58; /* further by 18 */
    for (int i = 0; i < 40; i++) map_tick();
    ai_test_flush();
    const RobotNode *dec = mock_node(0), *gain = mock_node(1), *step = mock_node(2);
    assert_non_null(dec);
    assert_non_null(gain);
    assert_non_null(step);
    assert_int_equal(dec->type, ROBOT_NODE_DECISION);
    assert_int_equal(gain->type, ROBOT_NODE_LANDMARK);
    assert_int_equal(gain->event, ROBOT_LM_GAIN);
    assert_int_equal(gain->heading, ROBOT_DIR_S);
    assert_int_equal(step->type, ROBOT_NODE_LANDMARK);
    assert_int_equal(step->event, ROBOT_LM_FURTHER);
    assert_int_equal(step->size, 18);
    assert_int_equal(dec->link[ROBOT_DIR_S], 1);
    assert_int_equal(gain->link[ROBOT_DIR_N], 0);
    assert_int_equal(gain->link[ROBOT_DIR_S], 2);
    assert_int_equal(step->link[ROBOT_DIR_N], 1);
    assert_int_equal(dec->path[ROBOT_DIR_S], ROBOT_PATH_EXPLORED);
    assert_int_equal(dec->path[ROBOT_DIR_E], ROBOT_PATH_WALL);
    /* south of the junction, further south each */
    assert_true(gain->y < dec->y && step->y < gain->y);
    assert_true(abs(gain->x - dec->x) <= 2 && abs(step->x - dec->x) <= 2);
    assert_int_equal(mock_status_count(ROBOT_STATUS_MAPPING), 1);
}

/* A dead end: the robot turns round at its decision node, whose way back
 * is its way in, already linked.  The turn round gets a node of its own
 * in the same place, joined to the dead end's across the way (towards
 * the wall now followed), and the first node back is linked from it: the
 * graph stays in one piece. */
static void test_dead_end_twin(void **state)
{
    (void)state;
    to_scan(ROBOT_SIDE_RIGHT);
    mock.kinds[SNR_RIGHT] = H; /* a right turn into the stub */
    mock.kinds[SNR_FORWARD] = W;
    mock.kinds[SNR_LEFT] = W;
    for (int i = 0; i < 40 && !(mock.n_turn == 1 && !mock.mv_blocking); i++) map_tick();
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_S);
    for (int i = 0; i < 30; i++) map_tick();
    mock.ir[MOCK_IR_RIGHT] = 40; /* the stub's wall */
    for (int i = 0; i < 200; i++) map_tick();
    mock.ir[MOCK_IR_RIGHT] = IR_NONE; /* its end: walls all round */
    mock.kinds[SNR_RIGHT] = W;
    mock.kinds[SNR_FORWARD] = W;
    mock.kinds[SNR_LEFT] = W;
    for (int i = 0; i < 400 && !(mock.n_turn == 2 && !mock.mv_blocking); i++) map_tick();
    assert_int_equal(mock.n_scan, 2);
    assert_int_equal(mock.last_turn, 38);
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_N);
    for (int i = 0; i < 30; i++) map_tick();
    mock.ir[MOCK_IR_RIGHT] = 40; /* the stub's other wall, going back */
    for (int i = 0; i < 60; i++) map_tick();
    ai_test_flush();
    const RobotNode *loss = mock_node(2), *end = mock_node(3), *twin = mock_node(4), *back = mock_node(5);
    assert_non_null(loss);
    assert_int_equal(loss->event, ROBOT_LM_LOSS);
    assert_non_null(end);
    assert_non_null(twin);
    assert_non_null(back);
    assert_int_equal(end->type, ROBOT_NODE_DECISION);
    assert_int_equal(end->link[ROBOT_DIR_N], 2); /* the way in */
    assert_int_equal(twin->type, ROBOT_NODE_DECISION);
    assert_int_equal(twin->heading, ROBOT_DIR_N);
    assert_int_equal(twin->x, end->x);
    assert_int_equal(twin->y, end->y);
    assert_int_equal(end->link[ROBOT_DIR_E], 4); /* across, towards the wall followed back */
    assert_int_equal(twin->link[ROBOT_DIR_W], 3);
    assert_int_equal(back->type, ROBOT_NODE_LANDMARK);
    assert_int_equal(back->event, ROBOT_LM_GAIN);
    assert_int_equal(twin->link[ROBOT_DIR_N], 5);
    assert_int_equal(back->link[ROBOT_DIR_S], 4);
    assert_int_equal(twin->path[ROBOT_DIR_N], ROBOT_PATH_EXPLORED);
    assert_int_equal(twin->path[ROBOT_DIR_S], ROBOT_PATH_WALL);
}

/* The wall's side and the way on both walls and a hallway to the scan
 * (a gap: straight on), but a corner the right diagonal sensor saw in
 * the path, 32 cm ahead and 9.5 cm right, that no sensor sees now (its
 * beam gone by the side of it, a black cabinet's face): something in the
 * way on the wall's side, passed - the robot turns away from the wall
 * (a first step of 15 degrees, to the left) instead of seeking straight
 * into it, and makes no node. */
static void test_kept_corner_passed(void **state)
{
    (void)state;
    to_scan(ROBOT_SIDE_RIGHT);
    mock.ir[MOCK_IR_RFRONT] = 25;
    ai_ir_update();
    ai_near_update();
    mock.ir[MOCK_IR_RFRONT] = IR_NONE;
    for (int i = 0; i < 3; i++) ai_ir_update();
    mock.kinds[SNR_RIGHT] = W;
    mock.kinds[SNR_FORWARD] = H;
    mock.kinds[SNR_LEFT] = W;
    uint32_t sent = mock.n_nodes;
    for (int i = 0; i < mock.scan_steps + 6 && mock.n_turn == 0; i++) map_tick();
    assert_int_equal(mock.n_turn, 1);
    assert_true(mock.last_turn > 0 && mock.last_turn < 19); /* left, less than a quarter */
    assert_int_equal(ai_test_sent(ROBOT_NODE_DECISION, sent), -1);
}

/* A room on the followed side: turn to it, go in (slowly, P_PEEK at most),
 * make an unknown node there with the decision node as its parent, back
 * out the same way, turn back and go on. */
static void test_peek_room(void **state)
{
    (void)state;
    to_scan(ROBOT_SIDE_RIGHT);
    mock.kinds[SNR_RIGHT] = U;
    mock.kinds[SNR_FORWARD] = H;
    mock.kinds[SNR_LEFT] = W;
    double y_in = 0;
    int8_t in_speed = 0;
    int i;
    for (i = 0; i < 1000 && mock.n_turn < 2; i++) {
        map_tick();
        if (mock.y_mm < y_in) y_in = mock.y_mm;
        if (mock.n_turn == 1 && !mock.mv_blocking && mock.speed > 0) in_speed = mock.speed;
    }
    assert_int_equal(mock.n_turn, 2);
    assert_int_equal(mock.last_turn, 19); /* back to the way on */
    assert_int_equal(in_speed, 2);         /* in slowly */
    assert_in_range((long)-y_in, 870, 930); /* P_PEEK, 90 cm, into the room */
    assert_true(fabs(mock.y_mm) < 30);     /* and out again */
    for (int k = 0; k < 25; k++) map_tick();
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_E);
    assert_true(mock.speed > 0); /* straight on */
    ai_test_flush();
    const RobotNode *dec = mock_node(0), *room = mock_node(1);
    assert_non_null(dec);
    assert_non_null(room);
    assert_int_equal(room->type, ROBOT_NODE_UNKNOWN);
    assert_int_equal(room->parent, 0);
    assert_int_equal(dec->link[ROBOT_DIR_S], 1);
    assert_int_equal(room->link[ROBOT_DIR_N], 0);
    assert_in_range(dec->y - room->y, 85, 92);
    assert_int_equal(dec->path[ROBOT_DIR_S], ROBOT_PATH_UNKNOWN);
}

/* A room that is shallow: the robot stops short of what is ahead in it. */
static void test_peek_stops_short(void **state)
{
    (void)state;
    to_scan(ROBOT_SIDE_RIGHT);
    mock.kinds[SNR_RIGHT] = U;
    mock.kinds[SNR_FORWARD] = W;
    mock.kinds[SNR_LEFT] = W;
    double y_in = 0;
    for (int i = 0; i < 1000 && mock.n_turn < 2; i++) {
        /* a desk 60 cm into the room, seen by the front sensor once facing it */
        double ahead = 600 + mock.y_mm;
        mock.ir[MOCK_IR_FRONT] = mock.n_turn == 1 && !mock.mv_blocking ? (uint8_t)(ahead / 10) : IR_NONE;
        map_tick();
        if (mock.y_mm < y_in) y_in = mock.y_mm;
    }
    mock.ir[MOCK_IR_FRONT] = IR_NONE;
    assert_int_equal(mock.n_turn, 2);
    assert_in_range((long)-y_in, 200, 300); /* 35 cm short of the desk's 60 */
    ai_test_flush();
    const RobotNode *room = mock_node(1);
    assert_non_null(room);
    assert_int_equal(room->type, ROBOT_NODE_UNKNOWN);
}

/* The way on round a block's corner into a wide hallway, whose end the
 * scan at the corner heard as a room's back: looked into, the wall
 * followed goes on beside the robot into a corner ahead, and the other
 * side is open, seen by neither the scan nor the side sensor.  That is
 * the hallway turning: a junction where the robot stands, and round to
 * the other side as from any.  With something beside it on the other
 * side (a door's leaf inside a room), or a jamb beside it on the way in
 * (a doorway), it is a room as before; so it is where the building's
 * grid is not known, or the robot stands at a slant to it. */
static void peek_corner(uint8_t other_ir, bool grid, bool jamb)
{
    to_scan(ROBOT_SIDE_RIGHT);
    /* the building's grid, as 3 m of straight wall along it would give */
    int32_t axis;
    for (int i = 0; grid && i < 300; i++) (void)ai_odo_grid_wall(0, 10, &axis);
    mock.kinds[SNR_RIGHT] = U;
    mock.kinds[SNR_FORWARD] = H;
    mock.kinds[SNR_LEFT] = W;
    mock.scan_steps = 12; /* a look long enough for the side sensor's filter to see */
    int in = 0;
    for (int i = 0; i < 1200 && mock.n_turn < 2; i++) {
        if (mock.n_turn == 1 && !mock.mv_blocking) {
            mock.ir[MOCK_IR_RIGHT] = 40;       /* the block's next face */
            /* a doorway's jamb beside the robot as it goes in; other_ir
             * only once the look from inside has begun */
            mock.ir[MOCK_IR_LEFT] = jamb && in++ < 8 ? 30 : mock.n_scan >= 2 ? other_ir : IR_NONE;
            mock.kinds[SNR_RIGHT] = W;
            mock.kinds[SNR_FORWARD] = W;      /* the hallway's end, metres off */
            mock.kinds[SNR_LEFT] = H;
        }
        map_tick();
    }
    for (int i = 0; i < 40 && mock.mv_blocking; i++) map_tick();
    ai_test_flush();
}

static void test_peek_corner(void **state)
{
    (void)state;
    peek_corner(IR_NONE, true, false);
    assert_int_equal(mock.n_scan, 2);            /* the look from inside */
    assert_int_equal(mock.n_turn, 2);
    assert_int_equal(mock.last_turn, 19);        /* round to the other side, not back out */
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_E);
    assert_int_equal(ai_test_sent(ROBOT_NODE_UNKNOWN, 0), -1);
    const RobotNode *dec = mock_node(0), *turn = mock_node(1);
    assert_non_null(dec);
    assert_non_null(turn);
    assert_int_equal(dec->type, ROBOT_NODE_DECISION);
    assert_int_equal(turn->type, ROBOT_NODE_DECISION);
    assert_int_equal(dec->link[ROBOT_DIR_S], 1);
    assert_int_equal(turn->link[ROBOT_DIR_N], 0);
    assert_in_range(dec->y - turn->y, 80, 92);   /* where the look was taken */
    assert_int_equal(turn->path[ROBOT_DIR_E], ROBOT_PATH_HALLWAY);
    assert_int_equal(turn->path[ROBOT_DIR_W], ROBOT_PATH_WALL);
}

static void test_peek_corner_room(void **state)
{
    (void)state;
    peek_corner(50, true, false);
    assert_int_equal(mock.last_turn, 19); /* out again and back to the way on */
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_E);
    assert_true(ai_test_sent(ROBOT_NODE_UNKNOWN, 0) >= 0);
}

static void test_peek_corner_doorway(void **state)
{
    (void)state;
    peek_corner(IR_NONE, true, true);
    assert_true(ai_test_sent(ROBOT_NODE_UNKNOWN, 0) >= 0);
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_E);
}

static void test_peek_corner_off_grid(void **state)
{
    (void)state;
    peek_corner(IR_NONE, false, false);
    assert_true(ai_test_sent(ROBOT_NODE_UNKNOWN, 0) >= 0);
    assert_int_equal(ai_odo_dir(), ROBOT_DIR_E);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_patterns, setup),
        cmocka_unit_test_setup(test_nodes_after_turn, setup),
        cmocka_unit_test_setup(test_dead_end_twin, setup),
        cmocka_unit_test_setup(test_kept_corner_passed, setup),
        cmocka_unit_test_setup(test_peek_room, setup),
        cmocka_unit_test_setup(test_peek_stops_short, setup),
        cmocka_unit_test_setup(test_peek_corner, setup),
        cmocka_unit_test_setup(test_peek_corner_room, setup),
        cmocka_unit_test_setup(test_peek_corner_doorway, setup),
        cmocka_unit_test_setup(test_peek_corner_off_grid, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
