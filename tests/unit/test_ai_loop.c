/* Loop closing (src/ai/ai_loop.c): a loop of nodes with odometer readings
 * is closed with a known gap between where odometry says the robot is and
 * the anchor it is at.  Each node of the loop must move by the gap times
 * the fraction of the loop's length travelled when it was made (the first
 * not at all, the last by nearly the whole gap, in order in between); the
 * anchor, nodes of other loops and nodes made before the loop began stay
 * put; the moved nodes, and only they, are sent again; the largest
 * correction is returned; long loops do not overflow. */
#include "ai_test.h"

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

static uint16_t node(uint16_t loop, int16_t x, int16_t y, int32_t meter)
{
    uint16_t id = ai_graph_new(ROBOT_NODE_LANDMARK);
    assert_int_not_equal(id, AI_NONE);
    AiNode *n = ai_graph_node(id);
    n->loop = loop;
    n->x = x;
    n->y = y;
    n->meter = meter;
    return id;
}

typedef struct Loop {
    uint16_t anchor, first, last;
    uint16_t ids[64];
    int16_t x[64], y[64];
    int32_t meter[64];
    int n;
} Loop;

/* A rectangle `w` x `h` cm walked from (x0, y0), a node every `every` cm,
 * starting at odometer `start` mm; the anchor is its first node. */
static void rectangle(Loop *l, uint16_t loop, int16_t x0, int16_t y0, int16_t w, int16_t h, int16_t every,
                      int32_t start)
{
    l->n = 0;
    int16_t x = x0, y = y0;
    int32_t m = start;
    static const int dx[4] = { 1, 0, -1, 0 }, dy[4] = { 0, 1, 0, -1 };
    for (int side = 0; side < 4; side++) {
        int16_t len = side % 2 ? h : w;
        for (int16_t along = 0; along < len; along += every) {
            l->ids[l->n] = node(loop, x, y, m);
            l->x[l->n] = x;
            l->y[l->n] = y;
            l->meter[l->n] = m;
            l->n++;
            x = (int16_t)(x + dx[side] * every);
            y = (int16_t)(y + dy[side] * every);
            m += every * 10;
        }
    }
    l->anchor = l->ids[0];
    l->first = l->ids[1];
    l->last = l->ids[l->n - 1];
}

/* Every node moved by gap * (meter - start) / span, to 1 cm. */
static void check_moved(const Loop *l, int32_t ex, int32_t ey, int32_t start, int32_t span)
{
    for (int i = 1; i < l->n; i++) {
        const AiNode *n = ai_graph_node(l->ids[i]);
        int32_t f = l->meter[i] - start;
        if (f < 0) f = 0;
        if (f > span) f = span;
        double wx = l->x[i] + (double)ex * f / span, wy = l->y[i] + (double)ey * f / span;
        if (fabs(n->x - wx) > 1.0 || fabs(n->y - wy) > 1.0)
            fail_msg("node %d (%.0f%% round) at %d,%d, wanted %.1f,%.1f", i, 100.0 * f / span, n->x, n->y, wx, wy);
    }
}

static void test_error_spread(void **state)
{
    (void)state;
    Loop l, other;
    int32_t start = 5000;
    rectangle(&l, 1, 0, 0, 600, 400, 50, start);
    rectangle(&other, 2, -300, -300, 200, 200, 50, start); /* another loop's nodes, odometer alike */
    uint16_t before = node(1, 999, 999, start - 700);        /* made before the loop began */
    uint16_t at_start = node(1, 5, 5, start);                /* made as it began */
    /* round the loop and back at the anchor, odometry says (37, -52) */
    int32_t end = start + 2000 * 10;
    ai_test_flush();
    uint32_t sent = mock.n_nodes;
    int16_t largest = ai_loop_close(1, l.anchor, 37, -52, 0, 0, start, end);
    int32_t ex = -37, ey = 52;
    check_moved(&l, ex, ey, start, end - start);
    /* the anchor and a node made as the loop began not at all */
    assert_int_equal(ai_graph_node(l.anchor)->x, 0);
    assert_int_equal(ai_graph_node(l.anchor)->y, 0);
    assert_int_equal(ai_graph_node(at_start)->x, 5);
    assert_int_equal(ai_graph_node(at_start)->y, 5);
    const AiNode *last = ai_graph_node(l.last);
    assert_int_equal(l.meter[l.n - 1], end - 500);
    assert_true(abs(last->x - l.x[l.n - 1] - ex) <= 2 && abs(last->y - l.y[l.n - 1] - ey) <= 2); /* nearly the gap */
    /* in order: the further round, the larger the move */
    int32_t prev = -1;
    for (int i = 1; i < l.n; i++) {
        const AiNode *n = ai_graph_node(l.ids[i]);
        int32_t mv = abs(n->x - l.x[i]) + abs(n->y - l.y[i]);
        assert_true(mv >= prev);
        prev = mv;
    }
    assert_int_equal(largest, prev);
    for (int i = 0; i < other.n; i++) {
        const AiNode *n = ai_graph_node(other.ids[i]);
        assert_int_equal(n->x, other.x[i]);
        assert_int_equal(n->y, other.y[i]);
    }
    assert_int_equal(ai_graph_node(before)->x, 999);
    assert_int_equal(ai_graph_node(before)->y, 999);
    /* sent again: the nodes that moved (not the anchor nor the others) */
    ai_test_flush();
    bool resent[AI_POOL] = { false };
    for (uint32_t i = sent; i < mock.n_nodes; i++) resent[mock.nodes[i].id] = true;
    for (int i = 1; i < l.n; i++) {
        const AiNode *n = ai_graph_node(l.ids[i]);
        bool moved = n->x != l.x[i] || n->y != l.y[i];
        if (moved) {
            assert_true(resent[l.ids[i]]);
            assert_int_equal(mock_node(l.ids[i])->x, n->x);
            assert_int_equal(mock_node(l.ids[i])->y, n->y);
        }
    }
    assert_false(resent[l.anchor]);
    assert_false(resent[before]);
    assert_false(resent[at_start]);
    for (int i = 0; i < other.n; i++) assert_false(resent[other.ids[i]]);
}

/* A loop closed by its own odometer reading of where it started, not the
 * pool's: the same loop started at another odometer reading moves alike. */
static void test_start_offset(void **state)
{
    (void)state;
    Loop l;
    rectangle(&l, 3, 100, 200, 300, 300, 30, 123456);
    ai_loop_close(3, l.anchor, 150, 180, 100, 200, 123456, 123456 + 12000);
    check_moved(&l, -50, 20, 123456, 12000);
}

/* 300 m round, a 2.5 m gap: no overflow in 32 bits. */
static void test_long_loop(void **state)
{
    (void)state;
    Loop l;
    rectangle(&l, 1, 0, 0, 9000, 6000, 600, 0);
    assert_true(l.n <= 64);
    int32_t span = 30000 * 10;
    int16_t largest = ai_loop_close(1, l.anchor, -180, 170, 0, 0, 0, span);
    check_moved(&l, 180, -170, 0, span);
    assert_in_range(largest, 330, 350);
}

static void test_nothing_to_do(void **state)
{
    (void)state;
    Loop l;
    rectangle(&l, 1, 0, 0, 200, 200, 50, 1000);
    assert_int_equal(ai_loop_close(1, l.anchor, 30, 30, 0, 0, 1000, 1000), 0); /* no length */
    assert_int_equal(ai_loop_close(1, l.anchor, 30, 30, 0, 0, 1000, 900), 0);
    assert_int_equal(ai_loop_close(1, 399, 30, 30, 0, 0, 1000, 9000), 0); /* no such anchor */
    assert_int_equal(ai_loop_close(1, l.anchor, 0, 0, 0, 0, 1000, 9000), 0); /* no gap */
    for (int i = 0; i < l.n; i++) {
        assert_int_equal(ai_graph_node(l.ids[i])->x, l.x[i]);
        assert_int_equal(ai_graph_node(l.ids[i])->y, l.y[i]);
    }
}


/* ---- closing on the anchor's sonar signature (src/ai/ai_map.c) ---- */

static void ticks(int n)
{
    for (int i = 0; i < n; i++) ai_test_tick();
}

/* Follow the right wall for `steps` steps, then it ends; the scan at the
 * junction says hallway on the right (so the robot turns into it),
 * `forward` and `left`.  Runs until the turn is over or mapping stops. */
static void turn_at_end(int16_t forward, int16_t left);

static void leg(int steps, int16_t forward, int16_t left)
{
    mock.ir[MOCK_IR_RIGHT] = 35;
    ticks(steps);
    turn_at_end(forward, left);
}

/* ... the wall ends here: on to the junction, its scan, the turn. */
static void turn_at_end(int16_t forward, int16_t left)
{
    mock.ir[MOCK_IR_RIGHT] = IR_NONE;
    mock.kinds[SNR_RIGHT] = SNR_HALLWAY;
    mock.kinds[SNR_FORWARD] = forward;
    mock.kinds[SNR_LEFT] = left;
    uint32_t scans = mock.n_scan;
    for (int i = 0; i < 400 && mock.n_scan == scans; i++) ai_test_tick();
    assert_int_equal(mock.n_scan, scans + 1);
    ticks(mock.scan_steps + 2 + MOCK_TICKS90 + 3);
}

/* A square loop of four right turns, 2.5 m a side, whose first junction
 * (the anchor) scanned hallway right, wall ahead, wall left; back there,
 * the last scan says right hallway and `forward`, `left`.  Returns
 * whether the loop closed. */
static bool square(int16_t forward, int16_t left)
{
    ai_test_reset();
    mock.ir[MOCK_IR_RIGHT] = 35;
    ticks(6);
    RobotCommand c = { .op = ROBOT_CMD_MAP, .side = ROBOT_SIDE_RIGHT };
    ai_command(&c);
    leg(40, SNR_WALL, SNR_WALL); /* the anchor */
    for (int k = 0; k < 3; k++) leg(300, SNR_WALL, SNR_WALL);
    leg(300, forward, left);
    return mock_status_count(ROBOT_STATUS_LOOP_CLOSED) == 1;
}

/* The square loop of square(), its last leg begun `across` mm off the
 * anchor's line (odometry moved to the left of the way, as a robot coming
 * back along the hallway's other side would be): whether it closed. */
static bool square_across(int32_t across)
{
    ai_test_reset();
    mock.ir[MOCK_IR_RIGHT] = 35;
    ticks(6);
    RobotCommand c = { .op = ROBOT_CMD_MAP, .side = ROBOT_SIDE_RIGHT };
    ai_command(&c);
    leg(40, SNR_WALL, SNR_WALL);
    for (int k = 0; k < 3; k++) leg(300, SNR_WALL, SNR_WALL);
    ai_odo_set_pos(ai_odo_x(), ai_odo_y() + across); /* heading east: left is +y */
    leg(300, SNR_WALL, SNR_WALL);
    return mock_status_count(ROBOT_STATUS_LOOP_CLOSED) == 1;
}

/* A junction like the anchor but a hallway's width across the way from it
 * is the other side of the hallway (or another junction), not the anchor:
 * across the way the robot drifts far less than along it. */
static void test_close_not_across(void **state)
{
    (void)state;
    assert_true(square_across(0));
    assert_true(square_across(400));
    assert_true(square_across(-400));
    assert_false(square_across(900)); /* within P_CLOSE_DIST, but across */
    assert_false(square_across(-900));
}

/* The loop closes at a junction with the anchor's whole 3-point
 * signature: the followed side exactly, the other two alike or one of
 * them unknown (a room, or a wall far off: the classifier's middle
 * class); a hallway where the anchor had a wall is another junction. */
static void test_close_on_signature(void **state)
{
    (void)state;
    assert_true(square(SNR_WALL, SNR_WALL));
    assert_int_equal(mock_last_status().status, ROBOT_STATUS_IDLE);
    assert_int_equal(mock_last_status().arg, 0); /* at the anchor */
    assert_true(square(SNR_UNKNOWN, SNR_WALL));
    assert_true(square(SNR_WALL, SNR_UNKNOWN));
    assert_false(square(SNR_HALLWAY, SNR_WALL)); /* the way ahead open: not the anchor */
    assert_false(square(SNR_WALL, SNR_HALLWAY));
    assert_int_equal(mock_status_count(ROBOT_STATUS_MAPPING), 1); /* still mapping */
}

/* The place level with a node made 35 cm off its wall, for a robot 75 cm
 * off it: 40 cm further from the wall, whichever side it was on and
 * whatever the node's heading; no move when either lane is unknown, or
 * when they differ by less than AI_LANE_SAME (a lane's scatter). */
static void test_place_on_another_lane(void **state)
{
    (void)state;
    AiNode a = { .type = ROBOT_NODE_LANDMARK, .x = 100, .y = -50, .th = 0, .side = ROBOT_SIDE_RIGHT, .lane = 35 };
    int32_t x, y;
    assert_true(ai_loop_place(&a, 75, &x, &y));
    assert_int_equal(x, 1000);
    assert_int_equal(y, -500 + 400); /* the right wall going east is south: away is north */
    a.side = ROBOT_SIDE_LEFT;
    assert_true(ai_loop_place(&a, 75, &x, &y));
    assert_int_equal(y, -500 - 400);
    assert_true(ai_loop_place(&a, 10, &x, &y)); /* nearer in: towards the wall */
    assert_int_equal(y, -500 + 250);
    assert_false(ai_loop_place(&a, 35 + AI_LANE_SAME - 1, &x, &y)); /* within a lane's scatter: the node's place */
    assert_int_equal(y, -500);
    assert_false(ai_loop_place(&a, 35 - AI_LANE_SAME + 1, &x, &y));
    assert_int_equal(y, -500);
    a.th = 9000; /* north, the left wall west: away is east */
    assert_true(ai_loop_place(&a, 75, &x, &y));
    assert_int_equal(x, 1000 + 400);
    assert_int_equal(y, -500);
    assert_false(ai_loop_place(&a, 0, &x, &y));
    assert_int_equal(x, 1000);
    assert_int_equal(y, -500);
    a.lane = 0;
    assert_false(ai_loop_place(&a, 75, &x, &y));
    assert_int_equal(x, 1000);
}

/* ---- closing at a gain, confirmed where the wall after it ends (src/ai/ai_map.c) ---- */

/* A loop explored east from a lone junction (node 1): the wall on the
 * right, once the robot is clear of the junction, is gained (the loop's
 * anchor) and lost 150 steps on, and the loop goes round a rectangle of
 * right turns.  Back on the first stretch the robot seeks at once, and
 * the wall comes into the side sensor `late` mm further on than the first
 * time (as a seek at a slant, or from another lane, sees it), but ends
 * where it ended.  Returns how far odometry is from the truth once the
 * loop has closed (mm), and the node it closed at in *at. */
static double closing_at_gain(int late, uint16_t *at)
{
    ai_test_reset();
    RobotNode o = mock_new_node(1, ROBOT_NODE_DECISION, 0, 0);
    o.heading = ROBOT_DIR_E;
    for (int d = 0; d < ROBOT_DIRS; d++) o.path[d] = ROBOT_PATH_WALL;
    o.path[ROBOT_DIR_E] = ROBOT_PATH_HALLWAY;
    assert_true(ai_load(&o, 1));
    RobotCommand c = { .op = ROBOT_CMD_AT, .node = 1, .dir = ROBOT_DIR_E };
    ai_command(&c);
    ticks(2);
    c = (RobotCommand){ .op = ROBOT_CMD_EXPLORE, .node = 1, .dir = ROBOT_DIR_E, .side = ROBOT_SIDE_RIGHT };
    ai_command(&c);
    ticks(30);
    uint32_t from = mock.n_nodes;
    double on = mock.x_mm;
    mock.ir[MOCK_IR_RIGHT] = 35;
    ticks(150);
    double off = mock.x_mm;
    turn_at_end(SNR_WALL, SNR_WALL);
    int gain = ai_test_sent(ROBOT_NODE_LANDMARK, from);
    assert_true(gain >= 0);
    assert_int_equal(mock.nodes[gain].event, ROBOT_LM_GAIN); /* the anchor */
    leg(600, SNR_WALL, SNR_WALL);
    leg(150, SNR_WALL, SNR_WALL);
    leg(600, SNR_WALL, SNR_WALL);
    /* east again along the first stretch: the wall seen `late` mm later */
    for (int i = 0; i < 1000 && mock.x_mm < on + late; i++) ai_test_tick();
    mock.ir[MOCK_IR_RIGHT] = 35;
    for (int i = 0; i < 1000 && mock.x_mm < off; i++) ai_test_tick();
    mock.ir[MOCK_IR_RIGHT] = IR_NONE;
    for (int i = 0; i < 100 && mock_status_count(ROBOT_STATUS_LOOP_CLOSED) == 0; i++) ai_test_tick();
    assert_int_equal(mock_status_count(ROBOT_STATUS_LOOP_CLOSED), 1);
    *at = mock_last_status().arg;
    return hypot(ai_odo_x() - mock.x_mm, ai_odo_y() - mock.y_mm);
}

/* A gain is a poor place to take the robot to be at: where a wall begins
 * is seen where the robot's path came into the sensor's reach.  Here the
 * first pass gained it only once clear of the junction, 38 cm later than
 * a robot seeking all along does; closing there would put the robot that
 * far off.  The closing is made good at the loss after it, where the
 * first stretch's wall ends, whether the wall was seen early or late. */
static void test_close_at_gain_confirmed(void **state)
{
    (void)state;
    uint16_t at;
    assert_true(closing_at_gain(0, &at) < 30.0);
    uint16_t loss = at;
    assert_true(closing_at_gain(300, &at) < 30.0); /* 30 cm later than that */
    assert_int_equal(at, loss);
    assert_int_equal(ai_graph_node(at)->event, ROBOT_LM_LOSS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_error_spread, setup),
        cmocka_unit_test_setup(test_start_offset, setup),
        cmocka_unit_test_setup(test_long_loop, setup),
        cmocka_unit_test_setup(test_nothing_to_do, setup),
        cmocka_unit_test_setup(test_close_on_signature, setup),
        cmocka_unit_test_setup(test_close_not_across, setup),
        cmocka_unit_test_setup(test_place_on_another_lane, setup),
        cmocka_unit_test_setup(test_close_at_gain_confirmed, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
