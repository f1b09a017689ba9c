/* The graph dump (src/api/host/graph_io.c): write and read back exactly,
 * with and without truth; every error the strict reader knows, each with
 * its "NAME:LINE: message". */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "api/host/graph_io.h"

static RobotNode base(uint16_t id, uint8_t type)
{
    RobotNode n;
    memset(&n, 0, sizeof n);
    n.id = id;
    n.type = type;
    for (int d = 0; d < ROBOT_DIRS; d++) n.link[d] = ROBOT_NODE_NONE;
    n.parent = ROBOT_NODE_NONE;
    return n;
}

static int read_text(const char *text, RobotNode *nodes, size_t cap, size_t *count, GraphTruth *truth,
                     char *err, size_t errlen)
{
    FILE *f = fmemopen((void *)text, strlen(text), "r");
    assert_non_null(f);
    int rc = graph_io_read(f, "g.txt", nodes, cap, count, truth, NULL, err, errlen);
    fclose(f);
    return rc;
}

static void test_round_trip(void **state)
{
    (void)state;
    RobotNode nodes[5];
    nodes[0] = base(0, ROBOT_NODE_DECISION);
    nodes[0].link[ROBOT_DIR_E] = 1;
    nodes[0].link[ROBOT_DIR_N] = 7;
    nodes[0].path[0] = ROBOT_PATH_EXPLORED;
    nodes[0].path[1] = ROBOT_PATH_UNKNOWN;
    nodes[0].path[2] = ROBOT_PATH_WALL;
    nodes[1] = base(1, ROBOT_NODE_LANDMARK);
    nodes[1].heading = ROBOT_DIR_S;
    nodes[1].x = -32768;
    nodes[1].y = 32767;
    nodes[1].side = ROBOT_SIDE_LEFT;
    nodes[1].event = ROBOT_LM_FURTHER;
    nodes[1].size = -45;
    nodes[1].link[ROBOT_DIR_W] = 0;
    nodes[1].loop = ROBOT_NODE_NONE;
    nodes[2] = base(7, ROBOT_NODE_UNKNOWN);
    nodes[2].parent = 0;
    nodes[2].loop = 3;
    /* odd but legal: fields outside the type's own set still round-trip */
    nodes[3] = base(9, ROBOT_NODE_LANDMARK);
    nodes[3].path[3] = ROBOT_PATH_HALLWAY;
    nodes[3].parent = 7;
    nodes[4] = base(65534, ROBOT_NODE_DECISION);
    GraphTruth truth[5] = {{true, 1.5, 2.25, 90}, {false, 0, 0, 0}, {true, 1234.567, 0, 359.5},
                           {false, 0, 0, 0}, {true, 0.001, 0.001, 0}};
    char buf[8192];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    assert_int_equal(graph_io_write(f, nodes, 5, truth, NULL), 0);
    fclose(f);
    assert_non_null(strstr(buf, "navbot-graph 1 nodes=5\n"));
    assert_non_null(strstr(buf, "node id=0 type=decision heading=east x=0 y=0 links=1,7,-,- loop=0 side=right path=explored,unknown,wall,none truth=1.500,2.250,90.000\n"));
    RobotNode back[8];
    GraphTruth tb[8];
    size_t n;
    char err[256];
    if (read_text(buf, back, 8, &n, tb, err, sizeof err) != 0) fail_msg("%s", err);
    assert_int_equal(n, 5);
    for (size_t i = 0; i < n; i++) {
        assert_memory_equal(&back[i], &nodes[i], sizeof(RobotNode));
        assert_int_equal(tb[i].valid, truth[i].valid);
        if (truth[i].valid) {
            assert_true(tb[i].x - truth[i].x < 1e-3 && truth[i].x - tb[i].x < 1e-3);
            assert_true(tb[i].heading - truth[i].heading < 1e-3 && truth[i].heading - tb[i].heading < 1e-3);
        }
    }
    /* without truth the same graph, no truth fields written */
    f = fmemopen(buf, sizeof buf, "w");
    assert_int_equal(graph_io_write(f, nodes, 5, NULL, NULL), 0);
    fclose(f);
    assert_null(strstr(buf, "truth="));
    assert_int_equal(read_text(buf, back, 8, &n, NULL, err, sizeof err), 0);
    assert_int_equal(n, 5);
    /* an empty graph */
    assert_int_equal(read_text("# nothing yet\nnavbot-graph 1 nodes=0\n", back, 8, &n, NULL, err, sizeof err), 0);
    assert_int_equal(n, 0);
}

static void test_comments_and_blank_lines(void **state)
{
    (void)state;
    const char *text = "# a dump\n\nnavbot-graph 1 nodes=1\n  # indented comment\n"
                       "node id=3 type=landmark heading=north x=1 y=2 links=-,-,-,- loop=0 side=left event=gain size=5\r\n";
    RobotNode g[2];
    size_t n;
    char err[256];
    assert_int_equal(read_text(text, g, 2, &n, NULL, err, sizeof err), 0);
    assert_int_equal(n, 1);
    assert_int_equal(g[0].event, ROBOT_LM_GAIN);
    assert_int_equal(g[0].parent, ROBOT_NODE_NONE);
}

static void expect_error(const char *text, const char *want)
{
    RobotNode g[4];
    size_t n = 99;
    char err[256] = "";
    assert_int_equal(read_text(text, g, 4, &n, NULL, err, sizeof err), -1);
    if (strstr(err, want) == NULL) fail_msg("for:\n%s\nwanted '%s', got '%s'", text, want, err);
    assert_int_equal(n, 0);
}

#define H "navbot-graph 1 nodes=1\n"
#define N "node id=1 type=landmark heading=east x=0 y=0 links=-,-,-,- loop=0 side=right"

static void test_errors(void **state)
{
    (void)state;
    expect_error("", "g.txt:0: empty file");
    expect_error("navbot-graph 2 nodes=0\n", "g.txt:1: unsupported version 2");
    expect_error("navbot-map 1 nodes=0\n", "g.txt:1: expected header");
    expect_error("navbot-graph 1\n", "g.txt:1: expected header");
    expect_error("navbot-graph 1 nodes=-1\n", "g.txt:1: bad node count");
    expect_error("navbot-graph 1 nodes=5\n", "g.txt:1: 5 nodes declared, room for 4");
    expect_error(H, "g.txt:1: file ends after 0 of 1 nodes");
    expect_error("navbot-graph 1 nodes=2\n" N "\n", "file ends after 1 of 2 nodes (truncated?)");
    expect_error(H N "\n" N "\n", "g.txt:3: more nodes than the header declares");
    expect_error(H "edge 1 2\n", "g.txt:2: expected 'node ...'");
    expect_error(H N " colour=red\n", "g.txt:2: unknown key 'colour'");
    expect_error(H N " x=4\n", "g.txt:2: key 'x' given twice");
    expect_error(H "node id=1 type=landmark heading=east x=0 y=0 links=-,-,-,- side=right\n", "missing key 'loop'");
    expect_error(H N " size\n", "expected key=value");
    expect_error(H "node id=65535 type=landmark heading=east x=0 y=0 links=-,-,-,- loop=0 side=right\n", "bad id");
    expect_error(H "node id=1 type=corridor heading=east x=0 y=0 links=-,-,-,- loop=0 side=right\n", "bad type 'corridor'");
    expect_error(H "node id=1 type=landmark heading=up x=0 y=0 links=-,-,-,- loop=0 side=right\n", "bad heading 'up'");
    expect_error(H "node id=1 type=landmark heading=east x=40000 y=0 links=-,-,-,- loop=0 side=right\n", "bad x '40000'");
    expect_error(H "node id=1 type=landmark heading=east x=1.5 y=0 links=-,-,-,- loop=0 side=right\n", "bad x '1.5'");
    expect_error(H "node id=1 type=landmark heading=east x=0 y=0 links=-,-,- loop=0 side=right\n", "bad links");
    expect_error(H "node id=1 type=landmark heading=east x=0 y=0 links=-,-,-,-,- loop=0 side=right\n", "bad links");
    expect_error(H "node id=1 type=landmark heading=east x=0 y=0 links=a,-,-,- loop=0 side=right\n", "bad link 'a'");
    expect_error(H "node id=1 type=landmark heading=east x=0 y=0 links=-,-,-,- loop=0 side=middle\n", "bad side");
    expect_error(H N " event=jump\n", "bad event 'jump'");
    expect_error(H N " path=none,none,door,none\n", "bad path 'door'");
    expect_error(H N " truth=1,2\n", "bad truth");
    expect_error(H N " truth=1,2,nan\n", "bad truth '1,2,nan'");
    /* a truth is a world pose: inside the world [0, 12800) */
    expect_error(H N " truth=-1,2,0\n", "bad truth '-1,2,0'");
    expect_error(H N " truth=1e308,2,0\n", "bad truth '1e308,2,0'");
    expect_error(H "node id=1 type=landmark heading=east x=0 y=0 links=2,-,-,- loop=0 side=right\n",
                 "g.txt:2: link 2 is not a node in the file");
    expect_error(H N " parent=5\n", "g.txt:2: parent 5 is not a node in the file");
    expect_error("navbot-graph 1 nodes=2\n" N "\n" N "\n", "g.txt:3: node id 1 repeated (first on line 2)");
    char longline[2000];
    memset(longline, 'x', sizeof longline);
    memcpy(longline, H, strlen(H));
    longline[sizeof longline - 1] = '\0';
    expect_error(longline, "line longer than");
}

static void test_node_format_parse(void **state)
{
    (void)state;
    RobotNode n = base(12, ROBOT_NODE_UNKNOWN), back;
    n.parent = 3;
    char buf[512], err[128];
    graph_io_node_format(&n, NULL, buf, sizeof buf);
    assert_string_equal(buf, "id=12 type=unknown heading=east x=0 y=0 links=-,-,-,- loop=0 side=right parent=3");
    assert_int_equal(graph_io_node_parse(buf, &back, NULL, err, sizeof err), 0);
    assert_memory_equal(&back, &n, sizeof n);
    /* a short buffer is never overrun, and the length says what it needed */
    char small[10];
    int len = graph_io_node_format(&n, NULL, small, sizeof small);
    assert_int_equal(len, (int)strlen(buf));
    assert_int_equal(strlen(small), sizeof small - 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_comments_and_blank_lines),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_node_format_parse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
