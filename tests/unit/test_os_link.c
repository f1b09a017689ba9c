/* The wireless link on the robot: ASC0 + UART framing + the link.h robot
 * endpoint, against a master on the other side of the simulated radio
 * module.  SendNode resends until acknowledged; every master packet gets
 * one answer; commands reach the application once; status, sensors, pose
 * and text arrive. */
#include "os_test.h"

#include "api/link/link.h"
#include "os/os_krnl.h"
#include "os/os_enc.h"
#include "os/os_link.h"
#include "os/os_monitor.h"
#include "sim/run/radio.h"

/* ---- a bare master: packets by hand, so acks can be withheld ---------- */

static uint8_t raw_seq;
static LinkUart raw_uart;
static LinkDecoder raw_dec;
static int raw_nodes;
static uint8_t raw_node_ver;
static uint32_t raw_node_at[8];
static int raw_blanks;

static void raw_take(const uint8_t *ans, size_t len)
{
    size_t i;
    LinkMsg m;
    if (len == 1) raw_blanks++;
    for (i = 1; i < len; i++) {
        if (link_dec_push(&raw_dec, ans[i]) != LINK_DEC_FRAME) continue;
        assert_int_equal(link_body_decode(raw_dec.body, link_dec_body_len(&raw_dec), &m), LINK_OK);
        if (m.type == LINK_MSG_NODE) {
            if (raw_nodes < 8) raw_node_at[raw_nodes] = board_ms();
            raw_nodes++;
            raw_node_ver = m.u.node.ver;
            assert_int_equal(m.u.node.node.id, 5);
        }
    }
}

/* Send one packet carrying `data`; wait for its answer.  Returns the
 * answer's length, 0 if none came within 200 ms. */
static size_t raw_exchange(const uint8_t *data, size_t n)
{
    uint8_t pkt[LINK_PACKET_MAX];
    uint8_t frame[LINK_UART_FRAME_MAX];
    uint8_t buf[64];
    uint8_t ans[LINK_PACKET_MAX];
    int t;
    pkt[0] = LINK_HDR(raw_seq);
    if (n) memcpy(pkt + 1, data, n);
    assert_int_equal(board_radio_send(frame, (uint16_t)link_uart_encode(pkt, n + 1, frame)),
                     link_uart_encode(pkt, n + 1, frame));
    for (t = 0; t < 200; t++) {
        uint16_t k;
        uint16_t got;
        size_t len;
        board_tick();
        got = board_radio_recv(buf, sizeof buf);
        for (k = 0; k < got; k++) link_uart_put(&raw_uart, buf[k]);
        len = link_uart_pop(&raw_uart, ans);
        if (len != 0) {
            assert_int_equal(link_hdr_seq(ans[0]), raw_seq);
            raw_seq = (uint8_t)((raw_seq + 1u) & 0x0Fu);
            raw_take(ans, len);
            return len;
        }
    }
    return 0;
}

static void raw_reset(void)
{
    raw_seq = 3;
    raw_nodes = 0;
    raw_blanks = 0;
    link_uart_init(&raw_uart);
    link_dec_init(&raw_dec);
}

static RobotNode a_node(void)
{
    RobotNode n;
    int d;
    memset(&n, 0, sizeof n);
    n.id = 5;
    n.type = ROBOT_NODE_DECISION;
    n.heading = ROBOT_DIR_N;
    n.x = 120;
    n.y = -40;
    for (d = 0; d < ROBOT_DIRS; d++) {
        n.link[d] = ROBOT_NODE_NONE;
        n.path[d] = ROBOT_PATH_HALLWAY;
    }
    n.loop = 1;
    n.parent = ROBOT_NODE_NONE;
    return n;
}

static void test_node_resent_until_acknowledged(void **state)
{
    RobotNode n = a_node();
    int packets = 0;
    int answers = 0;
    int i;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    raw_reset();
    SendNode(&n);
    /* poll for 3.5 s and never acknowledge */
    while (board_ms() < 3500) {
        packets++;
        if (raw_exchange(NULL, 0) != 0) answers++;
        board_run_ms(20);
    }
    assert_int_equal(answers, packets); /* every packet answered */
    assert_true(raw_blanks > 0);        /* blank when nothing is due */
    assert_in_range(raw_nodes, 3, 4);   /* first send + a resend a second */
    for (i = 1; i < raw_nodes && i < 8; i++) {
        assert_in_range(raw_node_at[i] - raw_node_at[i - 1], LINK_RESEND_MS, LINK_RESEND_MS + 150);
    }
    assert_int_equal(link_robot_nodes_pending(os_link_robot()), 1);
    /* acknowledge that version: no more sends */
    {
        LinkMsg ack;
        uint8_t frame[LINK_FRAME_MAX];
        int len;
        ack.type = LINK_MSG_ACK;
        ack.u.ack.id = 5;
        ack.u.ack.ver = raw_node_ver;
        len = link_encode(&ack, frame, sizeof frame);
        assert_true(len > 0);
        assert_true(raw_exchange(frame, (size_t)len) != 0);
    }
    raw_nodes = 0;
    while (board_ms() < 6500) {
        raw_exchange(NULL, 0);
        board_run_ms(20);
    }
    assert_int_equal(raw_nodes, 0);
    assert_int_equal(link_robot_nodes_pending(os_link_robot()), 0);
    assert_int_equal(os_link_robot()->stats.nodes_acked, 1);
    robot_platform_set(NULL);
}

static void test_corrupt_header_is_not_answered(void **state)
{
    uint8_t pkt[2] = {0x00, 0x00}; /* not a valid header */
    uint8_t frame[LINK_UART_FRAME_MAX];
    uint8_t buf[64];
    (void)state;
    os_test_boot(NULL);
    board_radio_send(frame, (uint16_t)link_uart_encode(pkt, 2, frame));
    board_run_ms(100);
    assert_int_equal(board_radio_recv(buf, sizeof buf), 0);
    assert_int_equal(os_link_robot()->stats.bad_headers, 1);
}

/* ---- the real master: commands, telemetry ---------------------------- */

static struct {
    int status, sensors, pose, text, nodes, cmd_done;
    LinkStatus first_status, last_status;
    LinkSensors last_sensors;
    LinkPose last_pose;
    char text_got[LINK_TEXT_MAX + 1];
    int16_t node_x[64]; /* the latest x received for each node id */
} seen;

static void on_master(void *user, int event, const LinkMsg *m, uint32_t now_ms)
{
    (void)user;
    (void)now_ms;
    if (event == LINK_EV_CMD_DONE) {
        seen.cmd_done++;
        return;
    }
    switch (m->type) {
    case LINK_MSG_STATUS:
        if (seen.status++ == 0) seen.first_status = m->u.status;
        seen.last_status = m->u.status;
        break;
    case LINK_MSG_SENSORS: seen.sensors++; seen.last_sensors = m->u.sensors; break;
    case LINK_MSG_POSE: seen.pose++; seen.last_pose = m->u.pose; break;
    case LINK_MSG_TEXT:
        seen.text++;
        memcpy(seen.text_got, m->u.text.text, sizeof seen.text_got);
        break;
    case LINK_MSG_NODE:
        seen.nodes++;
        if (m->u.node.node.id < 64) seen.node_x[m->u.node.node.id] = m->u.node.node.x;
        break;
    default: break;
    }
}

static LinkMaster master;
static LinkUart master_uart;
static int commands_seen;
static RobotCommand last_command;

static void app_command(const RobotCommand *c)
{
    commands_seen++;
    last_command = *c;
}

static const RobotAi cmd_hooks = { .command = app_command };

static void master_ms(long ms)
{
    long t;
    for (t = 0; t < ms; t++) {
        uint8_t pkt[LINK_PACKET_MAX];
        uint8_t frame[LINK_UART_FRAME_MAX];
        uint8_t buf[64];
        uint16_t got;
        uint16_t k;
        size_t n = link_master_poll(&master, board_ms(), pkt);
        if (n) board_radio_send(frame, (uint16_t)link_uart_encode(pkt, n, frame));
        board_tick();
        got = board_radio_recv(buf, sizeof buf);
        for (k = 0; k < got; k++) {
            size_t len;
            link_uart_put(&master_uart, buf[k]);
            while ((len = link_uart_pop(&master_uart, pkt)) != 0)
                link_master_packet(&master, board_ms(), pkt, len);
        }
    }
}

static void master_start(void)
{
    LinkMasterConfig cfg = link_master_default();
    cfg.fn = on_master;
    link_master_init(&master, &cfg);
    link_uart_init(&master_uart);
    memset(&seen, 0, sizeof seen);
    commands_seen = 0;
}

static void test_traffic_with_a_master(void **state)
{
    RobotNode n = a_node();
    RobotCommand c;
    uint8_t s;
    (void)state;
    os_test_boot(&cmd_hooks);
    robot_platform_set(board_platform());
    master_start();
    for (s = 0; s < 5; s++) board_in()->ir_mv[s] = 975; /* 30 cm */
    board_in()->temp_mv = 450;                          /* 45 C: fan on */
    board_in()->hb_fault[0] = true;
    SendStatus(ROBOT_STATUS_NAVIGATING, 12);
    SendText("hello robot");
    SendNode(&n);
    memset(&c, 0, sizeof c);
    c.op = ROBOT_CMD_GOTO;
    c.node = 12;
    assert_int_equal(link_master_command(&master, &c), LINK_OK);
    master_ms(3000);

    assert_int_equal(commands_seen, 1); /* once, though acks and repeats flow */
    assert_int_equal(last_command.op, ROBOT_CMD_GOTO);
    assert_int_equal(last_command.node, 12);
    assert_int_equal(seen.cmd_done, 1);

    assert_int_equal(seen.nodes, 1); /* acked by the master at once */
    assert_int_equal(link_robot_nodes_pending(os_link_robot()), 0);

    assert_int_equal(seen.text, 1);
    assert_string_equal(seen.text_got, "hello robot");

    assert_in_range(seen.status, 2, 3); /* one a second */
    assert_true(seen.first_status.flags & LINK_SF_RESET);
    assert_true(seen.last_status.flags & LINK_SF_TEMP_HIGH);
    assert_true(seen.last_status.flags & LINK_SF_HBRIDGE);
    assert_int_equal(seen.last_status.hbridge, LINK_HB_LEFT);
    assert_in_range(seen.last_status.temp, 44, 45); /* one A/D count is 0.5 C */
    assert_int_equal(seen.last_status.ai_status, ROBOT_STATUS_NAVIGATING);
    assert_int_equal(seen.last_status.ai_arg, 12);

    assert_true(seen.sensors >= 5);
    for (s = 0; s < 5; s++) assert_int_equal(seen.last_sensors.ir[s], 30);
    assert_true(seen.pose >= 5);
    assert_true(master.stats.answers > 20);
    assert_int_equal(os_link_robot()->stats.bad_messages, 0);
    robot_platform_set(NULL);
}

static void test_pose_follows_the_encoders(void **state)
{
    int t;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    master_start();
    MVGoFoward(5);
    for (t = 0; t < 1000; t++) {
        board_in()->enc_edges[0] = (t % 10) == 0; /* 100 ticks = 120 cm */
        board_in()->enc_edges[1] = (t % 10) == 0;
        master_ms(1);
    }
    board_in()->enc_edges[0] = board_in()->enc_edges[1] = 0;
    master_ms(600);
    assert_int_equal(seen.last_pose.enc1, 100);
    assert_int_equal(seen.last_pose.enc2, 100);
    assert_in_range(seen.last_pose.x, 119, 120);
    assert_int_equal(seen.last_pose.y, 0);
    assert_int_equal(seen.last_pose.heading, 0);
    /* a turn on the spot: 14 ticks each way is 2 * 168 mm of track
     * difference over a 220 mm track width, 87.5 degrees */
    MVTurn(14);
    for (t = 0; t < 14; t++) {
        board_in()->enc_edges[0] = board_in()->enc_edges[1] = 1;
        master_ms(1);
    }
    board_in()->enc_edges[0] = board_in()->enc_edges[1] = 0;
    master_ms(600);
    assert_in_range(seen.last_pose.heading, 875 - 3, 875 + 3);
    robot_platform_set(NULL);
}

/* The firmware and botsim's direct robot (radio_telemetry.c) dead-reckon
 * with one odometry: fed the firmware's own encoder counts, millisecond by
 * millisecond, the simulator's telemetry arrives at the pose the firmware
 * reports, to the last bit, after a drive on a curve with the two tracks'
 * ticks coming at different rates.  (Folded in at another phase of the
 * 50 ms period, the same ticks give another pose: the period is part of
 * the agreement.) */
static void test_pose_matches_the_simulators_telemetry(void **state)
{
    RadioTelemetry tel;
    LinkRobot robot;
    RobotPlatform none = { .ctx = NULL };
    int t;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    master_start();
    radio_telemetry_init(&tel);
    link_robot_init(&robot, 0);
    MVGoFoward(5);
    for (t = 0; t < 4000; t++) {
        board_in()->enc_edges[0] = t < 3000 && (t % 7) == 0;
        board_in()->enc_edges[1] = t < 3000 && (t % 5) == 0;
        master_ms(1);
        radio_telemetry_step(&tel, &robot, &none, os_enc_odo(0), os_enc_odo(1), os_krnl_ticks());
    }
    assert_true(seen.last_pose.heading > 300); /* it did turn: 600 ticks against 429 */
    assert_true(seen.last_pose.x != 0 && seen.last_pose.y != 0);
    assert_int_equal(seen.last_pose.x, odo_x_cm(&tel.odo));
    assert_int_equal(seen.last_pose.y, odo_y_cm(&tel.odo));
    assert_int_equal(seen.last_pose.heading, odo_heading10(&tel.odo));
    robot_platform_set(NULL);
}

/* More nodes than the endpoint's table holds, sent at once (a loop
 * closing): the rest wait in the firmware's backlog, a newer version of a
 * waiting node replaces it there, and all arrive, none refused. */
static void test_backlog_beyond_the_node_table(void **state)
{
    enum { N = LINK_NODE_SLOTS + 20 };
    RobotNode n = a_node();
    uint16_t id;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    master_start();
    for (id = 0; id < N; id++) {
        n.id = id;
        n.x = (int16_t)id;
        SendNode(&n);
    }
    assert_int_equal(link_robot_nodes_pending(os_link_robot()), LINK_NODE_SLOTS);
    assert_int_equal(os_link_backlog(), N - LINK_NODE_SLOTS);
    n.id = N - 1; /* waiting: replaced where it waits */
    n.x = 999;
    SendNode(&n);
    n.id = 0; /* in the table: replaced there */
    n.x = 500;
    SendNode(&n);
    assert_int_equal(os_link_backlog(), N - LINK_NODE_SLOTS);
    master_ms(15000);
    assert_int_equal(os_link_backlog(), 0);
    assert_int_equal(link_robot_nodes_pending(os_link_robot()), 0);
    assert_int_equal(os_link_robot()->stats.nodes_refused, 0);
    assert_true(seen.nodes >= N);
    for (id = 1; id < N - 1; id++) assert_int_equal(seen.node_x[id], id);
    assert_int_equal(seen.node_x[0], 500);
    assert_int_equal(seen.node_x[N - 1], 999);
    assert_false(seen.last_status.flags & LINK_SF_NODES_FULL);
    robot_platform_set(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_backlog_beyond_the_node_table),
        cmocka_unit_test(test_node_resent_until_acknowledged),
        cmocka_unit_test(test_corrupt_header_is_not_answered),
        cmocka_unit_test(test_traffic_with_a_master),
        cmocka_unit_test(test_pose_follows_the_encoders),
        cmocka_unit_test(test_pose_matches_the_simulators_telemetry),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
