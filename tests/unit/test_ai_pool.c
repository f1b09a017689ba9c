/* The graph pool running out (src/ai/ai_graph.c, ai_map.c, ai.c): with
 * the AI_POOL nodes used up before mapping, or during it, at a landmark,
 * at a junction or inside a room, mapping stops cleanly - the motors
 * stopped, SendStatus(ROBOT_STATUS_POOL_FULL, AI_POOL) once, then idle -
 * the nodes made before are intact and sent, and the AI goes on obeying
 * commands (a route over the full graph still works).  A graph too big
 * for the pool is refused on loading. */
#include "ai_test.h"

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

/* Use up all but `spare` nodes of the pool. */
static void fill(uint16_t spare)
{
    for (uint16_t i = 0; i < AI_POOL - spare; i++) assert_int_equal(ai_graph_new(ROBOT_NODE_LANDMARK), i);
    assert_int_equal(ai_graph_used(), AI_POOL - spare);
}

static void command(uint8_t op, uint16_t node, uint8_t dir, uint8_t side)
{
    RobotCommand c = { .op = op, .node = node, .dir = dir, .side = side };
    ai_command(&c);
}

/* "map right" beside a wall; the wall ends; ticks until the scan starts. */
static void map_to_scan(void)
{
    mock.ir[MOCK_IR_RIGHT] = 35;
    for (int i = 0; i < 6; i++) ai_test_tick();
    command(ROBOT_CMD_MAP, 0, 0, ROBOT_SIDE_RIGHT);
    for (int i = 0; i < 40; i++) ai_test_tick();
    mock.ir[MOCK_IR_RIGHT] = IR_NONE;
    for (int i = 0; i < 300 && mock.n_scan == 0; i++) ai_test_tick();
    assert_int_equal(mock.n_scan, 1);
}

static void scan_says(int16_t right, int16_t forward, int16_t left)
{
    mock.kinds[SNR_RIGHT] = right;
    mock.kinds[SNR_FORWARD] = forward;
    mock.kinds[SNR_LEFT] = left;
}

/* After mapping stopped: nothing moves for `steps` steps, no status. */
static void stays_idle(int steps)
{
    uint32_t go = mock.n_go, turns = mock.n_turn, status = mock.n_status;
    for (int i = 0; i < steps; i++) ai_test_tick();
    assert_int_equal(mock.speed, 0);
    assert_int_equal(mock.angle, 0);
    assert_int_equal(mock.n_go, go);
    assert_int_equal(mock.n_turn, turns);
    assert_int_equal(mock.n_status, status);
}

static void test_full_before_mapping(void **state)
{
    (void)state;
    fill(0);
    assert_int_equal(ai_graph_new(ROBOT_NODE_DECISION), AI_NONE);
    assert_int_equal(ai_graph_used(), AI_POOL);
    map_to_scan();
    scan_says(SNR_HALLWAY, SNR_WALL, SNR_WALL);
    /* the decision node does not fit: mapping stops, once, then idle */
    mock.check |= MOCK_CHECK_STATUS;
    expect_value(SendStatus, status, ROBOT_STATUS_POOL_FULL);
    expect_value(SendStatus, arg, AI_POOL);
    expect_value(SendStatus, status, ROBOT_STATUS_IDLE);
    expect_value(SendStatus, arg, ROBOT_NODE_NONE); /* stopped off the graph */
    uint32_t stops = mock.n_stop;
    for (int i = 0; i < mock.scan_steps + 3; i++) ai_test_tick();
    mock.check &= ~MOCK_CHECK_STATUS;
    assert_true(mock.n_stop > stops);
    assert_int_equal(mock.n_turn, 0);
    stays_idle(200);
    assert_int_equal(mock_status_count(ROBOT_STATUS_POOL_FULL), 1);
    assert_int_equal(ai_graph_used(), AI_POOL);
    /* every node was sent, none of them changed */
    for (uint16_t i = 0; i < AI_POOL; i++) {
        const RobotNode *n = mock_node(i);
        assert_non_null(n);
        assert_int_equal(n->type, ROBOT_NODE_LANDMARK);
    }
    /* a new "map" runs into the full pool again, just as cleanly */
    command(ROBOT_CMD_MAP, 0, 0, ROBOT_SIDE_RIGHT);
    mock.ir[MOCK_IR_RIGHT] = 35;
    uint32_t scans = mock.n_scan;
    for (int i = 0; i < 60; i++) ai_test_tick();
    mock.ir[MOCK_IR_RIGHT] = IR_NONE;
    for (int i = 0; i < 300 && mock.n_scan == scans; i++) ai_test_tick();
    for (int i = 0; i < 10; i++) ai_test_tick();
    assert_int_equal(mock_status_count(ROBOT_STATUS_POOL_FULL), 2);
    stays_idle(50);
}

/* Two nodes to spare: the junction and the wall gained after the turn
 * fit; the step in that wall does not. */
static void test_full_at_landmark(void **state)
{
    (void)state;
    fill(2);
    map_to_scan();
    scan_says(SNR_HALLWAY, SNR_WALL, SNR_WALL);
    for (int i = 0; i < 80; i++) ai_test_tick(); /* decide, turn right, seek */
    assert_int_equal(mock.last_turn, -19);
    mock.ir[MOCK_IR_RIGHT] = 40;
    for (int i = 0; i < 60; i++) ai_test_tick();
    assert_int_equal(ai_graph_used(), AI_POOL);
    assert_int_equal(mock_status_count(ROBOT_STATUS_POOL_FULL), 0);
    assert_true(mock.speed > 0); /* following the new wall */
    mock.check |= MOCK_CHECK_STATUS;
    expect_value(SendStatus, status, ROBOT_STATUS_POOL_FULL);
    expect_value(SendStatus, arg, AI_POOL);
    expect_value(SendStatus, status, ROBOT_STATUS_IDLE);
    expect_value(SendStatus, arg, ROBOT_NODE_NONE); /* past the last node made: off the graph */
    mock.ir[MOCK_IR_RIGHT] = 60; /* a landmark: further by 20 */
    for (int i = 0; i < 20; i++) ai_test_tick();
    mock.check &= ~MOCK_CHECK_STATUS;
    stays_idle(100);
    ai_test_flush();
    const RobotNode *dec = mock_node(AI_POOL - 2), *gain = mock_node(AI_POOL - 1);
    assert_non_null(dec);
    assert_non_null(gain);
    assert_int_equal(dec->type, ROBOT_NODE_DECISION);
    assert_int_equal(gain->type, ROBOT_NODE_LANDMARK);
    assert_int_equal(gain->event, ROBOT_LM_GAIN);
    assert_int_equal(dec->link[ROBOT_DIR_S], AI_POOL - 1);
    assert_int_equal(gain->link[ROBOT_DIR_N], AI_POOL - 2);
    /* off the graph, a goto first goes back onto it at the junction
     * nearest where odometry puts the robot - the last one made, the goal
     * here - and the full graph still routes */
    int i;
    command(ROBOT_CMD_GOTO, AI_POOL - 2, 0, 0);
    for (i = 0; i < 600 && mock_status_count(ROBOT_STATUS_GOAL_REACHED) == 0; i++) ai_test_tick();
    assert_int_equal(mock_status_count(ROBOT_STATUS_BAD_COMMAND), 0);
    assert_int_equal(mock_status_count(ROBOT_STATUS_GOAL_REACHED), 1);
    assert_int_equal(mock_last_status().arg, AI_POOL - 2);
    /* told where it is, the same: from the gain back to the junction */
    command(ROBOT_CMD_AT, AI_POOL - 1, ROBOT_DIR_S, 0);
    command(ROBOT_CMD_GOTO, AI_POOL - 2, 0, 0);
    for (i = 0; i < 600 && mock_status_count(ROBOT_STATUS_GOAL_REACHED) == 1; i++) ai_test_tick();
    assert_int_equal(mock_status_count(ROBOT_STATUS_GOAL_REACHED), 2);
    assert_int_equal(mock_last_status().arg, AI_POOL - 2);
    assert_int_equal(mock_status_count(ROBOT_STATUS_BAD_COMMAND), 0);
}

/* One node to spare: the junction takes it; the room's node does not fit.
 * Mapping stops where the robot is, in the room's doorway. */
static void test_full_in_room(void **state)
{
    (void)state;
    fill(1);
    map_to_scan();
    scan_says(SNR_UNKNOWN, SNR_HALLWAY, SNR_WALL);
    int i;
    for (i = 0; i < 800 && mock_status_count(ROBOT_STATUS_POOL_FULL) == 0; i++) ai_test_tick();
    assert_int_equal(mock_status_count(ROBOT_STATUS_POOL_FULL), 1);
    assert_int_equal(mock.status[mock.n_status - 1].status, ROBOT_STATUS_IDLE);
    assert_int_equal(mock.status[mock.n_status - 2].status, ROBOT_STATUS_POOL_FULL);
    assert_int_equal(mock.status[mock.n_status - 2].arg, AI_POOL);
    assert_true(mock.y_mm < -500); /* it had gone in */
    stays_idle(100);
    ai_test_flush();
    const RobotNode *dec = mock_node(AI_POOL - 1);
    assert_non_null(dec);
    assert_int_equal(dec->type, ROBOT_NODE_DECISION);
    for (uint8_t d = 0; d < ROBOT_DIRS; d++) {
        if (d != ROBOT_DIR_W) assert_int_equal(dec->link[d], ROBOT_NODE_NONE); /* no link to a node never made */
    }
}

static void test_load_too_big(void **state)
{
    (void)state;
    static RobotNode nodes[AI_POOL + 1];
    for (uint16_t i = 0; i <= AI_POOL; i++) {
        RobotNode n = { .id = i, .type = ROBOT_NODE_LANDMARK, .parent = ROBOT_NODE_NONE };
        for (int d = 0; d < ROBOT_DIRS; d++) n.link[d] = ROBOT_NODE_NONE;
        nodes[i] = n;
    }
    assert_true(ai_load(nodes, AI_POOL));
    assert_int_equal(ai_graph_used(), AI_POOL);
    assert_int_equal(ai_graph_new(ROBOT_NODE_LANDMARK), AI_NONE);
    assert_false(ai_load(nodes, AI_POOL + 1)); /* id AI_POOL does not fit */
    assert_int_equal(ai_graph_used(), 0);
    nodes[AI_POOL].id = 7; /* a duplicate */
    assert_false(ai_load(nodes, AI_POOL + 1));
    assert_int_equal(ai_graph_used(), 0);
    assert_int_equal(ai_graph_new(ROBOT_NODE_LANDMARK), 0); /* and the pool is whole again */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_full_before_mapping, setup),
        cmocka_unit_test_setup(test_full_at_landmark, setup),
        cmocka_unit_test_setup(test_full_in_room, setup),
        cmocka_unit_test_setup(test_load_too_big, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
