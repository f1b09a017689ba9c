/* The graph pool (src/ai/ai_graph.c): ids from the free list, links made
 * both ways, the record sent to the monitor, loading a graph (refused
 * unless consistent; sent to the monitor once loaded), and sending the
 * nodes marked dirty a few at a time (ai_graph_send_some). */
#include "ai_test.h"

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

static void test_pool_ids(void **state)
{
    (void)state;
    assert_null(ai_graph_node(0));
    for (uint16_t i = 0; i < 10; i++) assert_int_equal(ai_graph_new(ROBOT_NODE_DECISION), i);
    assert_int_equal(ai_graph_used(), 10);
    assert_non_null(ai_graph_node(9));
    assert_null(ai_graph_node(10));
    assert_null(ai_graph_node(AI_POOL));
    assert_null(ai_graph_node(AI_NONE));
    const AiNode *n = ai_graph_node(3);
    assert_int_equal(n->type, ROBOT_NODE_DECISION);
    for (int d = 0; d < ROBOT_DIRS; d++) assert_int_equal(n->link[d], AI_NONE);
    assert_int_equal(n->parent, AI_NONE);
}

static void test_links_both_ways(void **state)
{
    (void)state;
    uint16_t a = ai_graph_new(ROBOT_NODE_LANDMARK), b = ai_graph_new(ROBOT_NODE_LANDMARK);
    ai_graph_link(a, ROBOT_DIR_N, b);
    assert_int_equal(ai_graph_node(a)->link[ROBOT_DIR_N], b);
    assert_int_equal(ai_graph_node(b)->link[ROBOT_DIR_S], a);
    ai_graph_link(a, ROBOT_DIR_E, a);   /* to itself: ignored */
    ai_graph_link(a, ROBOT_DIR_W, 300); /* to a free node: ignored */
    assert_int_equal(ai_graph_node(a)->link[ROBOT_DIR_E], AI_NONE);
    assert_int_equal(ai_graph_node(a)->link[ROBOT_DIR_W], AI_NONE);
}

/* Unlinking clears both ends and their clone marks; a link made over a
 * clone link is a way travelled, no longer a clone. */
static void test_unlink_and_clone_marks(void **state)
{
    (void)state;
    uint16_t a = ai_graph_new(ROBOT_NODE_DECISION), b = ai_graph_new(ROBOT_NODE_DECISION);
    uint16_t c = ai_graph_new(ROBOT_NODE_DECISION);
    ai_graph_link(a, ROBOT_DIR_N, b);
    ai_graph_node(a)->clone = 1u << ROBOT_DIR_N;
    ai_graph_node(b)->clone = 1u << ROBOT_DIR_S;
    ai_graph_unlink(a, ROBOT_DIR_N);
    assert_int_equal(ai_graph_node(a)->link[ROBOT_DIR_N], AI_NONE);
    assert_int_equal(ai_graph_node(b)->link[ROBOT_DIR_S], AI_NONE);
    assert_int_equal(ai_graph_node(a)->clone, 0);
    assert_int_equal(ai_graph_node(b)->clone, 0);
    assert_true(ai_graph_node(a)->dirty && ai_graph_node(b)->dirty);
    ai_graph_link(a, ROBOT_DIR_E, c);
    ai_graph_node(a)->clone = 1u << ROBOT_DIR_E;
    ai_graph_link(a, ROBOT_DIR_E, c); /* travelled after all */
    assert_int_equal(ai_graph_node(a)->clone, 0);
    ai_graph_unlink(a, ROBOT_DIR_W); /* nothing there: harmless */
    assert_int_equal(ai_graph_node(a)->link[ROBOT_DIR_E], c);
}

static void test_to_robot(void **state)
{
    (void)state;
    uint16_t a = ai_graph_new(ROBOT_NODE_LANDMARK), b = ai_graph_new(ROBOT_NODE_DECISION);
    AiNode *n = ai_graph_node(a);
    n->heading = ROBOT_DIR_W;
    n->side = ROBOT_SIDE_LEFT;
    n->event = ROBOT_LM_CLOSER;
    n->size = 17;
    n->x = -1234;
    n->y = 567;
    n->loop = 3;
    n->path[ROBOT_DIR_S] = ROBOT_PATH_HALLWAY;
    ai_graph_link(a, ROBOT_DIR_S, b);
    RobotNode r;
    ai_graph_to_robot(a, &r);
    assert_int_equal(r.id, a);
    assert_int_equal(r.type, ROBOT_NODE_LANDMARK);
    assert_int_equal(r.heading, ROBOT_DIR_W);
    assert_int_equal(r.side, ROBOT_SIDE_LEFT);
    assert_int_equal(r.event, ROBOT_LM_CLOSER);
    assert_int_equal(r.size, 17);
    assert_int_equal(r.x, -1234);
    assert_int_equal(r.y, 567);
    assert_int_equal(r.loop, 3);
    assert_int_equal(r.link[ROBOT_DIR_S], b);
    assert_int_equal(r.link[ROBOT_DIR_N], ROBOT_NODE_NONE);
    assert_int_equal(r.path[ROBOT_DIR_S], ROBOT_PATH_HALLWAY);
    assert_int_equal(r.parent, ROBOT_NODE_NONE);
}

/* Whatever the batches, every dirty node is sent, once per change, and
 * a clean graph sends nothing. */
static void test_all_sent_eventually(void **state)
{
    (void)state;
    for (int i = 0; i < 50; i++) ai_graph_new(ROBOT_NODE_LANDMARK);
    int calls = 0;
    while (ai_graph_dirty() && calls < 100) {
        ai_graph_send_some(4);
        calls++;
    }
    assert_false(ai_graph_dirty());
    assert_int_equal(mock.n_nodes, 50);
    bool seen[50] = { false };
    for (uint32_t i = 0; i < mock.n_nodes; i++) {
        assert_false(seen[mock.nodes[i].id]);
        seen[mock.nodes[i].id] = true;
    }
    ai_graph_send_some(4);
    assert_int_equal(mock.n_nodes, 50);
    ai_graph_touch(17);
    ai_graph_send_some(4);
    assert_int_equal(mock.n_nodes, 51);
    assert_int_equal(mock.nodes[50].id, 17);
}

/* ai_graph_send_some(max) sends up to max waiting nodes in pool order and
 * resumes where it stopped: ten waiting nodes go out 4, 4, 2, in order.
 * (It once moved its scan start inside the loop and skipped nodes.) */
static void test_send_some_sends_max_in_order(void **state)
{
    (void)state;
    for (int i = 0; i < 10; i++) ai_graph_new(ROBOT_NODE_LANDMARK);
    ai_graph_send_some(4);
    assert_int_equal(mock.n_nodes, 4);
    for (uint32_t i = 0; i < 4; i++) assert_int_equal(mock.nodes[i].id, i);
    ai_graph_send_some(4);
    ai_graph_send_some(4);
    assert_int_equal(mock.n_nodes, 10);
    for (uint32_t i = 0; i < 10; i++) assert_int_equal(mock.nodes[i].id, i);
    assert_false(ai_graph_dirty());
}

/* A node of `type` at the origin, as test_load's graphs want it (no loop). */
static RobotNode rnode(uint16_t id, uint8_t type)
{
    RobotNode r = mock_new_node(id, type, 0, 0);
    r.loop = 0;
    return r;
}

static void test_load(void **state)
{
    (void)state;
    RobotNode nodes[3] = { rnode(5, ROBOT_NODE_DECISION), rnode(40, ROBOT_NODE_LANDMARK), rnode(2, ROBOT_NODE_UNKNOWN) };
    nodes[0].link[ROBOT_DIR_E] = 40;
    nodes[1].link[ROBOT_DIR_W] = 5;
    nodes[0].link[ROBOT_DIR_S] = 2;
    nodes[2].link[ROBOT_DIR_N] = 5;
    nodes[2].parent = 5;
    nodes[1].x = 300;
    assert_true(ai_load(nodes, 3));
    assert_int_equal(ai_graph_used(), 3);
    assert_int_equal(ai_graph_node(5)->link[ROBOT_DIR_E], 40);
    assert_int_equal(ai_graph_node(40)->x, 300);
    assert_int_equal(ai_graph_node(2)->parent, 5);
    /* new nodes take the free ids around the loaded ones */
    assert_int_equal(ai_graph_new(ROBOT_NODE_LANDMARK), 0);
    assert_int_equal(ai_graph_new(ROBOT_NODE_LANDMARK), 1);
    assert_int_equal(ai_graph_new(ROBOT_NODE_LANDMARK), 3);
    /* a link to a node not loaded, a bad type, a bad heading: refused, empty */
    nodes[1].link[ROBOT_DIR_N] = 41;
    assert_false(ai_load(nodes, 3));
    assert_int_equal(ai_graph_used(), 0);
    nodes[1].link[ROBOT_DIR_N] = ROBOT_NODE_NONE;
    nodes[2].type = 4;
    assert_false(ai_load(nodes, 3));
    nodes[2].type = ROBOT_NODE_UNKNOWN;
    nodes[0].heading = 4;
    assert_false(ai_load(nodes, 3));
    nodes[0].heading = 0;
    assert_true(ai_load(nodes, 3));
}


/* The consistency check: each fault on its own refuses the graph and
 * leaves the pool empty; fixed, the same graph loads. */
static void test_load_consistency(void **state)
{
    (void)state;
    RobotNode ok[3] = { rnode(5, ROBOT_NODE_DECISION), rnode(40, ROBOT_NODE_LANDMARK), rnode(2, ROBOT_NODE_UNKNOWN) };
    ok[0].link[ROBOT_DIR_E] = 40;
    ok[1].link[ROBOT_DIR_W] = 5;
    ok[0].link[ROBOT_DIR_S] = 2;
    ok[2].link[ROBOT_DIR_N] = 5;
    ok[2].parent = 5;
    ok[0].loop = ok[1].loop = ok[2].loop = 2;
    ok[1].event = ROBOT_LM_LOSS;
    ok[0].path[ROBOT_DIR_N] = ROBOT_PATH_EXPLORED;
    RobotNode n[3];
    for (int fault = 0; fault < 10; fault++) {
        memcpy(n, ok, sizeof n);
        switch (fault) {
        case 0: n[1].link[ROBOT_DIR_W] = ROBOT_NODE_NONE; break; /* one way only */
        case 1: n[1].link[ROBOT_DIR_W] = 2; break;              /* back to another node */
        case 2: n[1].link[ROBOT_DIR_N] = 40; break;             /* to itself */
        case 3: n[0].path[ROBOT_DIR_W] = ROBOT_PATH_EXPLORED + 1; break;
        case 4: n[1].event = ROBOT_LM_LOSS + 1; break;
        case 5: n[2].parent = 40; break;                        /* a landmark for a parent */
        case 6: n[2].parent = 41; break;                        /* a node not loaded */
        case 7: n[1].parent = 5; break;                         /* a parent on a landmark */
        case 8: n[2].loop = AI_POOL + 1; break;
        case 9: n[0].side = 2; break;
        }
        assert_false(ai_load(n, 3));
        assert_int_equal(ai_graph_used(), 0);
        assert_null(ai_graph_node(5));
    }
    assert_true(ai_load(ok, 3));
    assert_int_equal(ai_graph_used(), 3);
    assert_int_equal(ai_graph_max_loop(), 2);
}

/* A loaded graph goes to the monitor: every node is sent, as loaded. */
static void test_load_sends(void **state)
{
    (void)state;
    RobotNode n[2] = { rnode(5, ROBOT_NODE_DECISION), rnode(40, ROBOT_NODE_LANDMARK) };
    n[0].link[ROBOT_DIR_E] = 40;
    n[1].link[ROBOT_DIR_W] = 5;
    n[1].x = -250;
    n[1].loop = 3;
    assert_true(ai_load(n, 2));
    assert_true(ai_graph_dirty());
    ai_test_flush();
    assert_int_equal(mock.n_nodes, 2);
    const RobotNode *a = mock_node(5), *b = mock_node(40);
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(a->link[ROBOT_DIR_E], 40);
    assert_int_equal(b->x, -250);
    assert_int_equal(b->loop, 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_pool_ids, setup),
        cmocka_unit_test_setup(test_links_both_ways, setup),
        cmocka_unit_test_setup(test_unlink_and_clone_marks, setup),
        cmocka_unit_test_setup(test_to_robot, setup),
        cmocka_unit_test_setup(test_all_sent_eventually, setup),
        cmocka_unit_test_setup(test_send_some_sends_max_in_order, setup),
        cmocka_unit_test_setup(test_load, setup),
        cmocka_unit_test_setup(test_load_consistency, setup),
        cmocka_unit_test_setup(test_load_sends, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
