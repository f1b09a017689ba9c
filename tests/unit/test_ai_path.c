/* Shortest routes (src/ai/ai_path.c) on generated graphs, against an
 * independent Floyd-Warshall in the test.  Random connected grid-like
 * graphs (a random spanning tree of a grid with uneven spacing, plus extra
 * links), their cells numbered in random order, some loaded with sparse
 * ids: for random pairs, ai_path_start then ai_path_step until done must find
 * the shortest cost (a link costs its axis length plus a hop cost), and a
 * route of real links from the start to the goal that costs exactly that;
 * goals cut off from the start, the start itself, and free ids give no
 * route; the search never takes more steps than its budget allows. */
#include "ai_test.h"

#define HOP 10 /* ai_path.c's cost per hop, cm */
#define INF UINT32_MAX

typedef struct Gen {
    int w, h, n;
    uint16_t id[AI_POOL];  /* cell -> node id */
    int16_t x[AI_POOL], y[AI_POOL];
    bool right[AI_POOL], up[AI_POOL]; /* cell links to the cell east / north of it */
} Gen;

static Gen g;
static uint32_t dist[AI_POOL][AI_POOL]; /* Floyd-Warshall, by cell */
static uint32_t seed;

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    seed = 12345;
    return 0;
}

static uint32_t rnd(uint32_t n) { return ai_test_rand(&seed) % n; }

static int find(int *parent, int a)
{
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
}

/* A w x h grid with uneven spacing: a random spanning tree of it (none
 * across the column `cut` when cut >= 0), then each other grid link with
 * probability extra/100. */
static void generate(int w, int h, int extra, int cut)
{
    memset(&g, 0, sizeof g);
    g.w = w;
    g.h = h;
    g.n = w * h;
    int16_t cx[32], cy[32];
    cx[0] = (int16_t)(rnd(200) - 100);
    cy[0] = (int16_t)(rnd(200) - 100);
    for (int i = 1; i < w; i++) cx[i] = (int16_t)(cx[i - 1] + 40 + rnd(400));
    for (int j = 1; j < h; j++) cy[j] = (int16_t)(cy[j - 1] + 40 + rnd(400));
    for (int c = 0; c < g.n; c++) {
        /* a few cm off the grid line: links run along axes, the cost is |dx| + |dy| */
        g.x[c] = (int16_t)(cx[c % w] + rnd(7));
        g.y[c] = (int16_t)(cy[c / w] + rnd(7));
    }
    /* Kruskal over the grid's links in random order */
    int edges[2 * AI_POOL], ne = 0, parent[AI_POOL];
    for (int c = 0; c < g.n; c++) {
        parent[c] = c;
        if (c % w + 1 < w && c % w != cut) edges[ne++] = 2 * c;
        if (c / w + 1 < h) edges[ne++] = 2 * c + 1;
    }
    for (int i = ne - 1; i > 0; i--) {
        int j = (int)rnd((uint32_t)i + 1), t = edges[i];
        edges[i] = edges[j];
        edges[j] = t;
    }
    for (int i = 0; i < ne; i++) {
        int c = edges[i] / 2, vertical = edges[i] % 2, o = vertical ? c + w : c + 1;
        int a = find(parent, c), b = find(parent, o);
        if (a == b && (int)rnd(100) >= extra) continue;
        parent[a] = b;
        if (vertical) g.up[c] = true;
        else g.right[c] = true;
    }
}

/* Into the pool: cells numbered in a random order (ai_graph_new hands out
 * ids in order), or loaded with sparse random ids (ai_graph_load). */
static void build(bool sparse)
{
    int order[AI_POOL];
    for (int c = 0; c < g.n; c++) order[c] = c;
    for (int i = g.n - 1; i > 0; i--) {
        int j = (int)rnd((uint32_t)i + 1), t = order[i];
        order[i] = order[j];
        order[j] = t;
    }
    if (!sparse) {
        ai_graph_init();
        for (int i = 0; i < g.n; i++) g.id[order[i]] = ai_graph_new(ROBOT_NODE_DECISION);
        for (int c = 0; c < g.n; c++) {
            AiNode *n = ai_graph_node(g.id[c]);
            n->x = g.x[c];
            n->y = g.y[c];
        }
        for (int c = 0; c < g.n; c++) {
            if (g.right[c]) ai_graph_link(g.id[c], ROBOT_DIR_E, g.id[c + 1]);
            if (g.up[c]) ai_graph_link(g.id[c], ROBOT_DIR_N, g.id[c + g.w]);
        }
    } else {
        /* ids: a random subset of the pool */
        bool used[AI_POOL] = { false };
        for (int c = 0; c < g.n; c++) {
            uint16_t id;
            do id = (uint16_t)rnd(AI_POOL);
            while (used[id]);
            used[id] = true;
            g.id[c] = id;
        }
        static RobotNode nodes[AI_POOL];
        for (int i = 0; i < g.n; i++) {
            int c = order[i];
            RobotNode *r = &nodes[i];
            memset(r, 0, sizeof *r);
            r->id = g.id[c];
            r->type = (uint8_t)(1 + rnd(3));
            r->x = g.x[c];
            r->y = g.y[c];
            r->parent = ROBOT_NODE_NONE;
            r->link[ROBOT_DIR_E] = g.right[c] ? g.id[c + 1] : ROBOT_NODE_NONE;
            r->link[ROBOT_DIR_W] = c % g.w > 0 && g.right[c - 1] ? g.id[c - 1] : ROBOT_NODE_NONE;
            r->link[ROBOT_DIR_N] = g.up[c] ? g.id[c + g.w] : ROBOT_NODE_NONE;
            r->link[ROBOT_DIR_S] = c >= g.w && g.up[c - g.w] ? g.id[c - g.w] : ROBOT_NODE_NONE;
        }
        assert_true(ai_graph_load(nodes, (uint16_t)g.n));
    }
    assert_int_equal(ai_graph_used(), g.n);
}

static uint32_t cost(int a, int b)
{
    return (uint32_t)(abs(g.x[a] - g.x[b]) + abs(g.y[a] - g.y[b]) + HOP);
}

static void floyd_warshall(void)
{
    for (int a = 0; a < g.n; a++) {
        for (int b = 0; b < g.n; b++) dist[a][b] = a == b ? 0 : INF;
    }
    for (int c = 0; c < g.n; c++) {
        if (g.right[c]) dist[c][c + 1] = dist[c + 1][c] = cost(c, c + 1);
        if (g.up[c]) dist[c][c + g.w] = dist[c + g.w][c] = cost(c, c + g.w);
    }
    for (int k = 0; k < g.n; k++) {
        for (int a = 0; a < g.n; a++) {
            uint32_t ak = dist[a][k];
            if (ak == INF) continue;
            for (int b = 0; b < g.n; b++) {
                uint32_t kb = dist[k][b];
                if (kb != INF && ak + kb < dist[a][b]) dist[a][b] = ak + kb;
            }
        }
    }
}

static int cell_of(uint16_t id)
{
    for (int c = 0; c < g.n; c++) {
        if (g.id[c] == id) return c;
    }
    return -1;
}

/* Run a search to its end, counting the steps it takes. */
static int search(uint16_t from, uint16_t to)
{
    ai_path_start(from, to);
    int steps = 1;
    while (!ai_path_step()) {
        steps++;
        if (steps > 4 * AI_POOL) fail_msg("the search from %u to %u does not end", from, to);
    }
    /* settling at most 24 nodes a step, each popped once per link it was
     * reached by: no more steps than that */
    assert_true(steps <= (4 * g.n + 1) / 24 + 2);
    return steps;
}

/* The route found from cell a to cell b against Floyd-Warshall. */
static void check_pair(int a, int b)
{
    uint16_t from = g.id[a], to = g.id[b];
    search(from, to);
    if (dist[a][b] == INF) {
        assert_false(ai_path_found());
        assert_int_equal(ai_path_cost(), UINT32_MAX);
        uint16_t r[4];
        assert_int_equal(ai_path_route(r, 4), 0);
        return;
    }
    if (!ai_path_found()) fail_msg("no route from %u to %u; the shortest costs %u", from, to, dist[a][b]);
    if (ai_path_cost() != dist[a][b])
        fail_msg("route %u -> %u costs %u, the shortest %u", from, to, ai_path_cost(), dist[a][b]);
    static uint16_t route[AI_POOL];
    uint16_t len = ai_path_route(route, AI_POOL);
    if (a == b) {
        assert_int_equal(len, 0);
        return;
    }
    assert_true(len > 0);
    assert_int_equal(route[len - 1], to);
    uint32_t sum = 0;
    int at = a;
    for (uint16_t i = 0; i < len; i++) {
        int next = cell_of(route[i]);
        assert_true(next >= 0);
        const AiNode *n = ai_graph_node(g.id[at]);
        bool linked = false;
        for (int d = 0; d < ROBOT_DIRS; d++) linked |= n->link[d] == route[i];
        if (!linked) fail_msg("route %u -> %u: hop %u -> %u is not a link", from, to, g.id[at], route[i]);
        sum += cost(at, next);
        at = next;
    }
    assert_int_equal(sum, dist[a][b]);
    if (len > 1) assert_int_equal(ai_path_route(route, (uint16_t)(len - 1)), 0); /* does not fit: none */
}

static void random_pairs(int pairs)
{
    for (int p = 0; p < pairs; p++) check_pair((int)rnd((uint32_t)g.n), (int)rnd((uint32_t)g.n));
    check_pair(0, g.n - 1);
}

static void test_random_grids(void **state)
{
    (void)state;
    for (int t = 0; t < 150; t++) {
        int w = 1 + (int)rnd(12), h = 1 + (int)rnd(12);
        if (w * h < 2) w = 2;
        generate(w, h, (int)rnd(70), -1);
        build(t % 3 == 2);
        floyd_warshall();
        random_pairs(8);
    }
}

static void test_full_pool(void **state)
{
    (void)state;
    for (int t = 0; t < 2; t++) {
        generate(20, 20, t == 0 ? 0 : 40, -1); /* a tree (one route each) and a meshed grid */
        build(false);
        assert_int_equal(ai_graph_new(ROBOT_NODE_LANDMARK), AI_NONE);
        floyd_warshall();
        random_pairs(20);
    }
}

/* A graph in two parts: no route across, and a search that says so. */
static void test_unreachable(void **state)
{
    (void)state;
    for (int t = 0; t < 30; t++) {
        int w = 2 + (int)rnd(10), h = 1 + (int)rnd(10);
        generate(w, h, (int)rnd(50), (int)rnd((uint32_t)w - 1));
        build(t % 2 == 1);
        floyd_warshall();
        random_pairs(10);
        check_pair(0, g.w - 1); /* across the cut on the first row */
        assert_false(ai_path_found());
    }
}

static void test_degenerate(void **state)
{
    (void)state;
    generate(5, 4, 30, -1);
    build(false);
    floyd_warshall();
    check_pair(7, 7); /* the start is the goal: found, no hops */
    assert_true(ai_path_found());
    assert_int_equal(ai_path_cost(), 0);
    /* free and bad ids: over at once, nothing found */
    uint16_t bad[] = { (uint16_t)g.n, AI_POOL - 1, AI_POOL, ROBOT_NODE_NONE };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ai_path_start(g.id[0], bad[i]);
        assert_true(ai_path_step());
        assert_false(ai_path_found());
        ai_path_start(bad[i], g.id[0]);
        assert_true(ai_path_step());
        assert_false(ai_path_found());
    }
    /* a search started again is a new search */
    check_pair(0, g.n - 1);
    check_pair(g.n - 1, 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_random_grids, setup),
        cmocka_unit_test_setup(test_full_pool, setup),
        cmocka_unit_test_setup(test_unreachable, setup),
        cmocka_unit_test_setup(test_degenerate, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
