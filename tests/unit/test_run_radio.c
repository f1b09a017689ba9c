/* The radio channel (src/sim/run/radio.c) carrying the real endpoints: a
 * synthetic robot sends a few hundred node versions (and status, pose,
 * sensors, texts) through a lossy, corrupting link; the simulated
 * monitor's graph must equal the robot's exactly, no corrupted message may
 * be accepted, and the radio log read back through the trace must tell
 * the same story.  Also: repeatability from the seed, the C167 UART port,
 * and the committed log tests/vectors/radio/mapping.rlog (regenerate with
 * NAVBOT_REGEN=1 after a deliberate format change). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/host/graph_io.h"
#include "api/host/link_trace.h"
#include "api/host/radio_log.h"
#include "api/host/robot_platform.h"
#include "sim/run/radio.h"

#define IDS 80
#define HIST_MAX 2000

typedef struct World {
    uint64_t rng;
    /* the robot's side */
    RobotNode robot_graph[IDS];
    bool robot_has[IDS];
    RobotNode hist[HIST_MAX];
    int nhist;
    char texts[64][LINK_TEXT_MAX + 1];
    int ntexts;
    /* the monitor's side */
    RobotNode mon_graph[IDS];
    bool mon_has[IDS];
    int mon_nodes, mon_texts, mon_status, mon_bad;
    int cmds_done;
} World;

static uint32_t wrand(World *w)
{
    w->rng ^= w->rng << 13;
    w->rng ^= w->rng >> 7;
    w->rng ^= w->rng << 17;
    return (uint32_t)(w->rng >> 11);
}

static void random_node(World *w, RobotNode *n, uint16_t id)
{
    memset(n, 0, sizeof *n);
    n->id = id;
    n->type = (uint8_t)(1 + wrand(w) % 3);
    n->heading = (uint8_t)(wrand(w) % 4);
    n->x = (int16_t)(wrand(w) % 4000 - 2000);
    n->y = (int16_t)(wrand(w) % 4000 - 2000);
    for (int d = 0; d < ROBOT_DIRS; d++) {
        /* links only to nodes already sent, so a dump of the graph is one
         * that graph_io_read accepts */
        uint16_t to = (uint16_t)(wrand(w) % IDS);
        n->link[d] = (wrand(w) % 3 == 0 && w->robot_has[to]) ? to : ROBOT_NODE_NONE;
        n->path[d] = (uint8_t)(wrand(w) % 5);
    }
    n->loop = (uint16_t)(wrand(w) % 4);
    n->side = (uint8_t)(wrand(w) % 2);
    n->event = (uint8_t)(wrand(w) % 5);
    n->size = (int16_t)(wrand(w) % 200);
    n->parent = ROBOT_NODE_NONE;
}

static void monitor(void *user, int event, const LinkMsg *m, uint32_t now)
{
    (void)now;
    World *w = user;
    if (event == LINK_EV_CMD_DONE) {
        w->cmds_done++;
        return;
    }
    if (m->type == LINK_MSG_NODE) {
        const RobotNode *n = &m->u.node.node;
        bool known = false;
        for (int i = 0; i < w->nhist && !known; i++) known = memcmp(&w->hist[i], n, sizeof *n) == 0;
        if (!known || n->id >= IDS) {
            w->mon_bad++; /* a node nobody sent: a corrupted message got through */
            return;
        }
        w->mon_graph[n->id] = *n;
        w->mon_has[n->id] = true;
        w->mon_nodes++;
    } else if (m->type == LINK_MSG_TEXT) {
        bool known = false;
        for (int i = 0; i < w->ntexts && !known; i++) known = strcmp(w->texts[i], m->u.text.text) == 0;
        if (!known) w->mon_bad++;
        w->mon_texts++;
    } else if (m->type == LINK_MSG_STATUS) {
        if (m->u.status.temp != 30) w->mon_bad++;
        w->mon_status++;
    }
}

typedef struct RunResult {
    uint32_t end_ms;
    RadioStats radio;
    LinkMasterStats master;
    LinkRobotStats robot;
    LinkDecStats master_dec;
} RunResult;

/* Run the synthetic robot until `versions` node versions are sent and the
 * link is idle; returns false if that takes more than `limit_ms`. */
static bool run(World *w, const RadioConfig *rc, int versions, const char *log, uint32_t limit_ms,
                RunResult *res)
{
    char err[256];
    memset(w, 0, sizeof *w);
    w->rng = 0x1234567u + rc->seed;
    Radio *radio = radio_new(rc, err, sizeof err);
    assert_non_null(radio);
    radio_set_monitor(radio, monitor, w);
    if (log) assert_int_equal(radio_record_open(radio, log, err, sizeof err), 0);
    LinkRobot *robot = radio_robot(radio);
    RobotCommand goto5 = {ROBOT_CMD_GOTO, 0, 0, 0, 5, 0};
    link_master_command(radio_master(radio), &goto5);
    int sent = 0;
    uint32_t t;
    for (t = 0; t < limit_ms; t++) {
        if (t % 60 == 0 && sent < versions) {
            uint16_t id = (uint16_t)(wrand(w) % IDS);
            RobotNode n;
            random_node(w, &n, id);
            if (link_robot_send_node(robot, &n) == LINK_OK) {
                w->robot_graph[id] = n;
                w->robot_has[id] = true;
                w->hist[w->nhist++] = n;
                sent++;
            }
        }
        if (t % 100 == 0) {
            LinkPose p = {(int16_t)t, (int16_t)-t, 900, 1, 2};
            link_robot_send_pose(robot, &p);
        }
        if (t % 1000 == 0) {
            LinkStatus st = {0, 0, 0, 0, 30, ROBOT_STATUS_MAPPING, 0, t};
            link_robot_send_status(robot, &st);
        }
        if (t % 2500 == 0 && w->ntexts < 64) {
            snprintf(w->texts[w->ntexts], sizeof w->texts[0], "note %u at %lu", (unsigned)w->ntexts,
                     (unsigned long)t);
            if (link_robot_send_text(robot, w->texts[w->ntexts]) == LINK_OK) w->ntexts++;
        }
        assert_int_equal(radio_step(radio, t, err, sizeof err), 0);
        if (sent == versions && radio_idle(radio)) break;
    }
    RobotCommand c;
    while (link_robot_command(robot, &c)) assert_int_equal(c.node, 5);
    res->end_ms = t;
    res->radio = *radio_stats(radio);
    res->master = radio_master(radio)->stats;
    res->robot = robot->stats;
    res->master_dec = radio_master(radio)->dec.stats;
    assert_int_equal(radio_close(radio, err, sizeof err), 0);
    return t < limit_ms;
}

static void assert_graphs_equal(const World *w)
{
    int nodes = 0;
    for (int id = 0; id < IDS; id++) {
        assert_int_equal(w->robot_has[id], w->mon_has[id]);
        if (!w->robot_has[id]) continue;
        assert_memory_equal(&w->robot_graph[id], &w->mon_graph[id], sizeof(RobotNode));
        nodes++;
    }
    assert_true(nodes >= 10);
}

static char *tmp_path(const char *name)
{
    static char path[512];
    const char *dir = getenv("NAVBOT_TMP");
    if (dir == NULL) dir = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/navbot-%ld-%s", dir ? dir : "/tmp", (long)getpid(), name);
    return path;
}

/* Read a log through the trace: its graph must be the robot's. */
static void check_log(const char *path, const World *w, LinkTraceStats *out)
{
    char err[256];
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    RadioLogReader rd;
    assert_int_equal(radio_log_open(&rd, f, path, err, sizeof err), 0);
    LinkTrace *t = link_trace_new(true, NULL, NULL);
    RadioLogRecord rec;
    int rc;
    while ((rc = radio_log_read(&rd, &rec, err, sizeof err)) == 1) link_trace_record(t, &rec);
    if (rc != 0) fail_msg("%s", err);
    fclose(f);
    RobotNode g[IDS];
    size_t n = link_trace_graph(t, g, IDS);
    size_t want = 0;
    for (int id = 0; id < IDS; id++) want += w->robot_has[id];
    assert_int_equal(n, want);
    for (size_t i = 0; i < n; i++) assert_memory_equal(&g[i], &w->robot_graph[g[i].id], sizeof(RobotNode));
    *out = *link_trace_stats(t);
    link_trace_free(t);
}

static void lossy_case(double loss, double corrupt, int versions)
{
    static World w;
    RadioConfig rc = radio_config_default();
    rc.loss = loss;
    rc.corrupt = corrupt;
    rc.seed = 42;
    RunResult res;
    char *log = tmp_path("lossy.rlog");
    assert_true(run(&w, &rc, versions, log, 3600u * 1000u, &res));
    assert_int_equal(w.nhist, versions);
    assert_graphs_equal(&w);
    assert_int_equal(w.mon_bad, 0);
    assert_int_equal(w.cmds_done, 1);
    assert_true(w.mon_texts >= w.ntexts / 2); /* texts are not resent: some may die */
    /* the channel really was bad, and the protocol really worked for it */
    assert_true(res.radio.to_pc.lost > 0 && res.radio.to_robot.lost > 0);
    assert_true(res.radio.to_pc.corrupted > 0);
    assert_true(res.master.retransmissions > 0);
    assert_true(res.master_dec.crc_errors > 0); /* corrupted messages caught */
    assert_true(res.robot.repeats > 0);
    LinkTraceStats ts;
    check_log(log, &w, &ts);
    assert_int_equal(ts.corrupt_accepted, 0);
    assert_int_equal(ts.to_pc.dec.crc_errors, res.master_dec.crc_errors);
    assert_int_equal(ts.retransmissions, res.master.retransmissions);
    assert_int_equal(ts.to_pc.read, res.master.answers);
    assert_int_equal(ts.to_pc.ignored, res.master.stale);
    print_message("loss %.2f corrupt %.3f: %d versions in %.1f s, %u retransmissions, %u CRC errors caught, "
                  "%u node resends, goodput %.0f B/s\n",
                  loss, corrupt, versions, res.end_ms / 1000.0, (unsigned)res.master.retransmissions,
                  (unsigned)res.master_dec.crc_errors, (unsigned)res.robot.node_resends,
                  ts.goodput_bytes * 1000.0 / (ts.last_t - ts.first_t + 1));
    remove(log);
}

static void test_lossy_link_delivers_the_graph(void **state)
{
    (void)state;
    lossy_case(0.2, 0.001, 400);
}

static void test_heavy_corruption(void **state)
{
    (void)state;
    lossy_case(0.3, 0.01, 300);
}

static void test_clean_link_no_retransmission(void **state)
{
    (void)state;
    static World w;
    RadioConfig rc = radio_config_default();
    RunResult res;
    assert_true(run(&w, &rc, 100, NULL, 600u * 1000u, &res));
    assert_graphs_equal(&w);
    assert_int_equal(res.master.retransmissions, 0);
    assert_int_equal(res.robot.node_resends, 0);
    assert_int_equal(res.master_dec.crc_errors + res.master_dec.resyncs, 0);
}

static void test_repeatable_from_seed(void **state)
{
    (void)state;
    static World w;
    RadioConfig rc = radio_config_default();
    rc.loss = 0.2;
    rc.corrupt = 0.005;
    rc.seed = 9;
    RunResult a, b, c;
    run(&w, &rc, 50, NULL, 600u * 1000u, &a);
    run(&w, &rc, 50, NULL, 600u * 1000u, &b);
    assert_int_equal(a.end_ms, b.end_ms);
    assert_memory_equal(&a.radio, &b.radio, sizeof a.radio);
    rc.seed = 10;
    run(&w, &rc, 50, NULL, 600u * 1000u, &c);
    assert_true(memcmp(&a.radio, &c.radio, sizeof a.radio) != 0);
}

static void test_config_options(void **state)
{
    (void)state;
    RadioConfig rc;
    char err[128];
    rc = radio_config_default();
    assert_int_equal(radio_config_set(&rc, "loss", "0.25", err, sizeof err), 0);
    assert_true(rc.loss == 0.25);
    assert_int_equal(radio_config_set(&rc, "bandwidth", "2400", err, sizeof err), 0);
    assert_int_equal(rc.bandwidth, 2400);
    assert_int_equal(radio_config_set(&rc, "seed", "16", err, sizeof err), 0);
    assert_int_equal(rc.seed, 16);
    assert_int_equal(radio_config_set(&rc, "seed", "0x10", err, sizeof err), -1); /* decimal only */
    assert_string_equal(err, "--seed: '0x10' is not a decimal number");
    assert_int_equal(radio_config_set(&rc, "loss", "1.5", err, sizeof err), -1);
    assert_non_null(strstr(err, "loss"));
    assert_int_equal(radio_config_set(&rc, "corrupt", "x", err, sizeof err), -1);
    assert_int_equal(radio_config_set(&rc, "bandwidth", "0", err, sizeof err), -1);
    assert_int_equal(radio_config_set(&rc, "latency", "-3", err, sizeof err), -1);
    assert_int_equal(radio_config_set(&rc, "colour", "1", err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown"));
    /* the derived timeout covers a full exchange of two full packets */
    rc = radio_config_default();
    assert_true(radio_timeout_ms(&rc) > 2 * (36 * 1000 / 1200) + 10);
    char note[256];
    radio_config_format(&rc, note, sizeof note);
    assert_non_null(strstr(note, "bandwidth=1200"));
}

/* The robot side as a C167 would drive it: bytes in the module's UART
 * framing, decoded and answered by a LinkRobot of our own. */
static void test_uart_robot_port(void **state)
{
    (void)state;
    char err[256];
    static World w;
    memset(&w, 0, sizeof w);
    w.rng = 77;
    RadioConfig rc = radio_config_default();
    rc.loss = 0.1;
    Radio *radio = radio_new(&rc, err, sizeof err);
    radio_robot_use_uart(radio);
    radio_set_monitor(radio, monitor, &w);
    static LinkRobot c167;
    link_robot_init(&c167, 0);
    LinkUart asc0;
    link_uart_init(&asc0);
    for (int i = 0; i < 30; i++) {
        RobotNode n;
        random_node(&w, &n, (uint16_t)i);
        link_robot_send_node(&c167, &n);
        w.robot_graph[i] = n;
        w.robot_has[i] = true;
        w.hist[w.nhist++] = n;
    }
    for (uint32_t t = 0; t < 120000 && link_robot_nodes_pending(&c167) > 0; t++) {
        uint8_t b, pkt[LINK_PACKET_MAX], reply[LINK_PACKET_MAX], ans[LINK_UART_FRAME_MAX];
        size_t n;
        while (radio_uart_to_robot(radio, &b)) {
            link_uart_put(&asc0, b);
            while ((n = link_uart_pop(&asc0, pkt)) > 0) {
                size_t k = link_robot_packet(&c167, t, pkt, n, reply);
                size_t f = link_uart_encode(reply, k, ans);
                for (size_t i = 0; i < f; i++) radio_uart_from_robot(radio, ans[i]);
            }
        }
        assert_int_equal(radio_step(radio, t, err, sizeof err), 0);
    }
    assert_int_equal(link_robot_nodes_pending(&c167), 0);
    assert_int_equal(w.mon_bad, 0);
    assert_graphs_equal(&w);
    radio_close(radio, err, sizeof err);
}

/* The small log the botmon scenario test reads, with the graph it must
 * rebuild.  Regenerated only on request; otherwise it must come out
 * byte for byte the same (the channel model and codec are repeatable). */
static void test_committed_log(void **state)
{
    (void)state;
    static World w;
    RadioConfig rc = radio_config_default();
    rc.loss = 0.2;
    rc.corrupt = 0.002;
    rc.seed = 7;
    RunResult res;
    char *log = tmp_path("mapping.rlog");
    char logpath[512];
    snprintf(logpath, sizeof logpath, "%s", log);
    assert_true(run(&w, &rc, 40, logpath, 600u * 1000u, &res));
    assert_graphs_equal(&w);
    const char *root = getenv("NAVBOT_ROOT");
    char want[512], graph[512];
    snprintf(want, sizeof want, "%s/tests/vectors/radio/mapping.rlog", root ? root : ".");
    snprintf(graph, sizeof graph, "%s/tests/vectors/radio/mapping.graph", root ? root : ".");
    if (getenv("NAVBOT_REGEN")) {
        char cmd[1200];
        snprintf(cmd, sizeof cmd, "cp '%s' '%s'", logpath, want);
        assert_int_equal(system(cmd), 0);
        FILE *g = fopen(graph, "w");
        RobotNode nodes[IDS];
        size_t n = 0;
        for (int id = 0; id < IDS; id++)
            if (w.robot_has[id]) nodes[n++] = w.robot_graph[id];
        assert_int_equal(graph_io_write(g, nodes, n, NULL, NULL), 0);
        fclose(g);
    }
    FILE *a = fopen(logpath, "rb"), *b = fopen(want, "rb");
    assert_non_null(a);
    if (b == NULL) fail_msg("%s missing: run with NAVBOT_REGEN=1", want);
    int ca, cb;
    long at = 0;
    do {
        ca = getc(a);
        cb = getc(b);
        if (ca != cb) fail_msg("%s differs from a fresh run at byte %ld", want, at);
        at++;
    } while (ca != EOF);
    fclose(a);
    fclose(b);
    remove(logpath);
}

/* radio_telemetry_due against radio_telemetry_step: over a minute of
 * ms, with statuses sent in between (which move the status timer), a
 * step at a ms not due changes neither the telemetry nor what the robot
 * has queued, and a due one moves a timer on; the timers come due every
 * ODO_PERIOD_MS, OS_MON_STATUS_MS and OS_LINK_TELEMETRY_MS as before. */
static void test_telemetry_due(void **state)
{
    (void)state;
    RadioTelemetry t;
    LinkRobot r;
    RobotPlatform p;
    memset(&p, 0, sizeof p);
    radio_telemetry_init(&t);
    link_robot_init(&r, 0);
    int steps = 0;
    for (uint32_t now = 1; now <= 60000; now++) {
        if (now % 1777 == 0) radio_telemetry_status(&t, &r, 3, (uint16_t)now, now);
        bool due = radio_telemetry_due(&t, now);
        RadioTelemetry before = t;
        uint16_t txq = r.txq_count;
        radio_telemetry_step(&t, &r, &p, (int32_t)now, (int32_t)(2 * now), now);
        bool moved = t.next_odo != before.next_odo || t.next_status != before.next_status || t.next_pose != before.next_pose;
        assert_int_equal(moved, due);
        if (!due) assert_int_equal(r.txq_count, txq);
        if (!due) assert_memory_equal(&t, &before, sizeof t);
        steps += due;
    }
    /* odometry every 50 ms (1200), poses every 250 (240), statuses about every s */
    assert_in_range(steps, 1200, 1200 + 60 + 10);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_config_options),
        cmocka_unit_test(test_clean_link_no_retransmission),
        cmocka_unit_test(test_lossy_link_delivers_the_graph),
        cmocka_unit_test(test_heavy_corruption),
        cmocka_unit_test(test_repeatable_from_seed),
        cmocka_unit_test(test_uart_robot_port),
        cmocka_unit_test(test_committed_log),
        cmocka_unit_test(test_telemetry_due),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
