/* The two endpoints of the link (link_robot.c, link_master.c) wired back
 * to back with no channel in between, and packet by packet where a test
 * needs to lose or repeat one: answers echo the sequence number, repeats
 * are answered from the cache, nodes are resent until their version is
 * acknowledged and replaced by newer versions, commands arrive exactly
 * once, the master times out and retransmits byte for byte. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "api/link/link.h"

typedef struct Seen {
    int messages, nodes, cmd_done, texts, status, pose;
    LinkMsg last_node, last_status, last_pose, last_done;
    char text[LINK_TEXT_MAX + 1];
} Seen;

static void on_msg(void *user, int event, const LinkMsg *m, uint32_t now)
{
    (void)now;
    Seen *s = user;
    if (event == LINK_EV_CMD_DONE) {
        s->cmd_done++;
        s->last_done = *m;
        return;
    }
    s->messages++;
    if (m->type == LINK_MSG_NODE) {
        s->nodes++;
        s->last_node = *m;
    } else if (m->type == LINK_MSG_TEXT) {
        s->texts++;
        memcpy(s->text, m->u.text.text, m->u.text.len + 1u);
    } else if (m->type == LINK_MSG_STATUS) {
        s->status++;
        s->last_status = *m;
    } else if (m->type == LINK_MSG_POSE) {
        s->pose++;
        s->last_pose = *m;
    }
}

static void setup_pair(LinkRobot *r, LinkMaster *m, Seen *seen)
{
    memset(seen, 0, sizeof *seen);
    link_robot_init(r, 500);
    LinkMasterConfig cfg = link_master_default();
    cfg.timeout_ms = 100;
    cfg.first_seq = 3;
    cfg.fn = on_msg;
    cfg.user = seen;
    link_master_init(m, &cfg);
}

/* One exchange on a perfect link. */
static size_t exchange(LinkRobot *r, LinkMaster *m, uint32_t now)
{
    uint8_t p[LINK_PACKET_MAX], a[LINK_PACKET_MAX];
    size_t n = link_master_poll(m, now, p);
    if (n == 0) return 0;
    size_t k = link_robot_packet(r, now, p, n, a);
    if (k) link_master_packet(m, now, a, k);
    return k;
}

static RobotNode make_node(uint16_t id, int16_t x)
{
    RobotNode n;
    memset(&n, 0, sizeof n);
    n.id = id;
    n.type = ROBOT_NODE_LANDMARK;
    n.x = x;
    n.event = ROBOT_LM_GAIN;
    for (int d = 0; d < ROBOT_DIRS; d++) n.link[d] = ROBOT_NODE_NONE;
    n.parent = ROBOT_NODE_NONE;
    return n;
}

static void test_blank_answers_echo_sequence(void **state)
{
    (void)state;
    LinkRobot r;
    LinkMaster m;
    Seen seen;
    setup_pair(&r, &m, &seen);
    uint8_t p[LINK_PACKET_MAX], a[LINK_PACKET_MAX];
    for (int i = 0; i < 20; i++) {
        size_t n = link_master_poll(&m, (uint32_t)i, p);
        assert_int_equal(n, 1); /* nothing to say: a lone header */
        assert_int_equal(link_hdr_seq(p[0]), (3 + i) % 16);
        size_t k = link_robot_packet(&r, (uint32_t)i, p, n, a);
        assert_int_equal(k, 1);
        assert_int_equal(a[0], p[0]);
        link_master_packet(&m, (uint32_t)i, a, k);
    }
    assert_int_equal(m.stats.answers, 20);
    assert_int_equal(r.stats.blanks, 20);
    assert_int_equal(m.stats.retransmissions, 0);
}

/* A robot answer carrying a well-formed node message (good CRC) whose id
 * is ROBOT_NODE_NONE, as botmon's live path gets it over a pty: the
 * master counts a bad message, hands nothing up and acknowledges nothing;
 * the robot end refuses to send such a node at all. */
static void test_node_none_is_refused_live(void **state)
{
    (void)state;
    LinkRobot r;
    LinkMaster m;
    Seen seen;
    setup_pair(&r, &m, &seen);
    RobotNode bad = make_node(ROBOT_NODE_NONE, 5);
    assert_int_equal(link_robot_send_node(&r, &bad), LINK_ERANGE);
    LinkMsg msg;
    memset(&msg, 0, sizeof msg);
    msg.type = LINK_MSG_NODE;
    msg.u.node.ver = 1;
    msg.u.node.node = make_node(9, 5);
    uint8_t body[LINK_BODY_MAX], p[LINK_PACKET_MAX], a[LINK_PACKET_MAX];
    int blen = link_body_encode(&msg, body, sizeof body);
    assert_true(blen > 3);
    body[2] = 0xFF, body[3] = 0xFF; /* the id */
    size_t n = link_master_poll(&m, 0, p);
    assert_int_equal(n, 1);
    a[0] = p[0]; /* the answer echoes the sequence */
    size_t fl = link_frame(body, (size_t)blen, a + 1, sizeof a - 1);
    assert_true(fl > 0 && fl + 1 <= LINK_PACKET_MAX);
    link_master_packet(&m, 0, a, fl + 1);
    assert_int_equal(m.stats.bad_messages, 1);
    assert_int_equal(seen.messages, 0);
    assert_int_equal(m.stats.acks_sent, 0);
}

static void test_corrupt_header_is_not_answered(void **state)
{
    (void)state;
    LinkRobot r;
    link_robot_init(&r, 0);
    uint8_t p[2] = {0x00, 0x55}, a[LINK_PACKET_MAX];
    assert_int_equal(link_robot_packet(&r, 0, p, 2, a), 0);
    assert_int_equal(link_robot_packet(&r, 0, p, 0, a), 0);
    assert_int_equal(r.stats.bad_headers, 2);
}

static void test_master_timeout_and_retransmission(void **state)
{
    (void)state;
    LinkRobot r;
    LinkMaster m;
    Seen seen;
    setup_pair(&r, &m, &seen);
    RobotCommand c = {ROBOT_CMD_GOTO, 0, 0, 0, 12, 0};
    assert_int_equal(link_master_command(&m, &c), LINK_OK);
    uint8_t p1[LINK_PACKET_MAX], p2[LINK_PACKET_MAX], a[LINK_PACKET_MAX];
    size_t n1 = link_master_poll(&m, 1000, p1);
    assert_true(n1 > 1);
    /* lost: nothing until the timeout, then the same bytes again */
    assert_int_equal(link_master_poll(&m, 1099, p2), 0);
    size_t n2 = link_master_poll(&m, 1100, p2);
    assert_int_equal(n2, n1);
    assert_memory_equal(p1, p2, n1);
    assert_int_equal(m.stats.retransmissions, 1);
    /* answer lost too: the robot sees the repeat and answers from cache */
    size_t k1 = link_robot_packet(&r, 1100, p2, n2, a);
    uint8_t a1[LINK_PACKET_MAX];
    memcpy(a1, a, k1);
    size_t n3 = link_master_poll(&m, 1200, p2);
    assert_int_equal(n3, n1);
    size_t k2 = link_robot_packet(&r, 1200, p2, n3, a);
    assert_int_equal(k2, k1);
    assert_memory_equal(a, a1, k1);
    assert_int_equal(r.stats.repeats, 1);
    assert_int_equal(r.stats.commands, 1); /* not queued twice */
    link_master_packet(&m, 1200, a, k2);
    assert_int_equal(seen.cmd_done, 1);
    assert_int_equal(seen.last_done.u.command.cmd.node, 12);
    /* a late copy of the same answer is stale now */
    link_master_packet(&m, 1201, a1, k1);
    assert_int_equal(m.stats.stale, 1);
    RobotCommand got;
    assert_true(link_robot_command(&r, &got));
    assert_int_equal(got.op, ROBOT_CMD_GOTO);
    assert_int_equal(got.node, 12);
    assert_false(link_robot_command(&r, &got));
    assert_int_equal(link_master_commands_pending(&m), 0);
}

static void test_command_repeat_after_lost_cmdack(void **state)
{
    (void)state;
    LinkRobot r;
    LinkMaster m;
    Seen seen;
    setup_pair(&r, &m, &seen);
    RobotCommand c = {ROBOT_CMD_EXPLORE, ROBOT_DIR_N, ROBOT_SIDE_LEFT, 0, 3, 0};
    link_master_command(&m, &c);
    uint8_t p[LINK_PACKET_MAX], a[LINK_PACKET_MAX];
    size_t n = link_master_poll(&m, 0, p);
    size_t k = link_robot_packet(&r, 0, p, n, a);
    /* The answer (with the CMDACK) arrives corrupted: the master hears a
     * packet, but no CMDACK, and resends the command later. */
    a[k - 2] ^= 0x10;
    link_master_packet(&m, 0, a, k);
    assert_int_equal(seen.cmd_done, 0);
    for (uint32_t t = 1; t < 2000; t += 10) exchange(&r, &m, t);
    assert_int_equal(seen.cmd_done, 1);
    assert_int_equal(r.stats.commands, 1);
    assert_true(r.stats.command_repeats >= 1);
    assert_true(m.stats.commands_sent >= 2);
}

static void test_node_reliable_and_replaced(void **state)
{
    (void)state;
    LinkRobot r;
    LinkMaster m;
    Seen seen;
    setup_pair(&r, &m, &seen);
    RobotNode n = make_node(5, 100);
    assert_int_equal(link_robot_send_node(&r, &n), LINK_OK);
    assert_int_equal(link_robot_nodes_pending(&r), 1);
    uint8_t p[LINK_PACKET_MAX], a[LINK_PACKET_MAX];
    size_t pn = link_master_poll(&m, 0, p);
    size_t k = link_robot_packet(&r, 0, p, pn, a);
    assert_true(k > 20);
    /* The answer is lost for good (say the master gave up on it): */
    m.waiting = false;
    /* A newer version replaces the pending one before any ack. */
    n.x = 250;
    assert_int_equal(link_robot_send_node(&r, &n), LINK_OK);
    assert_int_equal(link_robot_nodes_pending(&r), 1);
    assert_int_equal(r.stats.nodes_replaced, 1);
    /* An ack for the old version does not free the new one. */
    LinkAck old = {5, 0};
    for (int i = 0; i < LINK_NODE_SLOTS; i++)
        if (r.nodes[i].state && r.nodes[i].node.id == 5) old.ver = (uint8_t)(r.nodes[i].ver - 1);
    LinkMsg ackm;
    ackm.type = LINK_MSG_ACK;
    ackm.u.ack = old;
    uint8_t pk[LINK_PACKET_MAX];
    pk[0] = LINK_HDR(9);
    int fl = link_encode(&ackm, pk + 1, LINK_PACKET_DATA);
    assert_true(fl > 0);
    link_robot_packet(&r, 10, pk, (size_t)fl + 1, a);
    assert_int_equal(link_robot_nodes_pending(&r), 1);
    /* The answer to that packet (holding the new version) was dropped
     * here too; normal exchanges resend it after resend_ms, and the ack
     * frees it. */
    for (uint32_t t = 20; t < 400; t += 10) exchange(&r, &m, t);
    assert_int_equal(link_robot_nodes_pending(&r), 1);
    for (uint32_t t = 400; t < 1000; t += 10) exchange(&r, &m, t);
    assert_int_equal(link_robot_nodes_pending(&r), 0);
    assert_int_equal(r.stats.node_resends, 1);
    assert_int_equal(seen.last_node.u.node.node.x, 250);
    assert_true(r.stats.nodes_acked >= 1);
}

static void test_node_resent_without_ack(void **state)
{
    (void)state;
    LinkRobot r;
    link_robot_init(&r, 500);
    RobotNode n = make_node(7, 1);
    link_robot_send_node(&r, &n);
    uint8_t p[1], a[LINK_PACKET_MAX];
    int with_node = 0;
    /* A master that never acks: the node goes out at 0, 500, 1000... */
    for (uint32_t t = 0; t <= 1600; t += 100) {
        p[0] = LINK_HDR(t / 100);
        size_t k = link_robot_packet(&r, t, p, 1, a);
        if (k > 10) with_node++;
    }
    assert_int_equal(with_node, 4);
    assert_int_equal(r.stats.nodes_sent, 1);
    assert_int_equal(r.stats.node_resends, 3);
}

static void test_node_table_full(void **state)
{
    (void)state;
    LinkRobot r;
    link_robot_init(&r, 0);
    for (int i = 0; i < LINK_NODE_SLOTS; i++) {
        RobotNode n = make_node((uint16_t)i, 0);
        assert_int_equal(link_robot_send_node(&r, &n), LINK_OK);
    }
    RobotNode extra = make_node(999, 0);
    assert_int_equal(link_robot_send_node(&r, &extra), LINK_ESPACE);
    /* replacing a pending id still works when full */
    RobotNode again = make_node(3, 9);
    assert_int_equal(link_robot_send_node(&r, &again), LINK_OK);
    RobotNode bad = make_node(1000, 0);
    bad.type = 9;
    assert_int_equal(link_robot_send_node(&r, &bad), LINK_ERANGE);
    /* The next status says so, with the endpoint's own flags. */
    LinkMaster m;
    Seen seen;
    LinkMasterConfig cfg = link_master_default();
    cfg.fn = on_msg;
    cfg.user = &seen;
    memset(&seen, 0, sizeof seen);
    link_master_init(&m, &cfg);
    LinkStatus st = {LINK_SF_TEMP_HIGH, 0, 7, LINK_HB_LEFT, 55, ROBOT_STATUS_MAPPING, 0, 1234};
    link_robot_send_status(&r, &st);
    for (uint32_t t = 0; t < 3000 && seen.status == 0; t += 10) exchange(&r, &m, t);
    assert_int_equal(seen.status, 1);
    uint16_t f = seen.last_status.u.status.flags;
    assert_true(f & LINK_SF_NODES_FULL);
    assert_true(f & LINK_SF_RESET);
    assert_true(f & LINK_SF_TEMP_HIGH);
    assert_int_equal(seen.last_status.u.status.rxq, 7);
    assert_int_equal(seen.last_status.u.status.temp, 55);
}

static void test_packing_and_spanning(void **state)
{
    (void)state;
    LinkRobot r;
    LinkMaster m;
    Seen seen;
    setup_pair(&r, &m, &seen);
    /* Two latest-value updates before a packet: only the second goes. */
    LinkPose p1 = {1, 2, 3, 4, 5}, p2 = {10, 20, 30, 40, 50};
    link_robot_send_pose(&r, &p1);
    link_robot_send_pose(&r, &p2);
    assert_int_equal(link_robot_send_text(&r, "a"), LINK_OK);
    assert_int_equal(link_robot_send_text(&r, "b"), LINK_OK);
    size_t k = exchange(&r, &m, 0);
    /* pose (14 bytes) and both texts (6 each) share one packet */
    assert_true(k <= LINK_PACKET_MAX);
    assert_int_equal(seen.texts, 2);
    assert_int_equal(seen.pose, 1);
    assert_int_equal(seen.last_pose.u.pose.x, 10);
    /* A 60-byte text spans three packets and arrives whole. */
    char longtext[LINK_TEXT_MAX + 10];
    memset(longtext, 'z', sizeof longtext - 1);
    longtext[sizeof longtext - 1] = '\0';
    link_robot_send_text(&r, longtext);
    int packets = 0;
    while (seen.texts < 3 && packets < 10) {
        exchange(&r, &m, (uint32_t)(10 + packets));
        packets++;
    }
    assert_int_equal(seen.texts, 3);
    assert_true(packets >= 2);
    assert_int_equal(strlen(seen.text), LINK_TEXT_MAX); /* cut to what is carried */
}

static void test_txq_overflow_and_flush(void **state)
{
    (void)state;
    LinkRobot r;
    link_robot_init(&r, 0);
    int queued = 0;
    while (link_robot_send_text(&r, "0123456789012345678901234567890123456789") == LINK_OK) queued++;
    assert_true(queued >= 4);
    assert_true(link_robot_txq_level(&r) > 80);
    assert_true(r.flags & LINK_SF_TXQ_OVERFLOW);
    link_robot_flush(&r);
    assert_int_equal(link_robot_txq_level(&r), 0);
    assert_true(r.flags & LINK_SF_TXQ_FLUSHED);
}

static void test_master_refuses_bad_commands(void **state)
{
    (void)state;
    LinkMaster m;
    LinkMasterConfig cfg = link_master_default();
    link_master_init(&m, &cfg);
    RobotCommand bad = {42, 0, 0, 0, 0, 0};
    assert_int_equal(link_master_command(&m, &bad), LINK_ERANGE);
    RobotCommand ok = {ROBOT_CMD_STOP, 0, 0, 0, 0, 0};
    for (int i = 0; i < LINK_MASTER_CMDQ; i++) assert_int_equal(link_master_command(&m, &ok), LINK_OK);
    assert_int_equal(link_master_command(&m, &ok), LINK_ESPACE);
    assert_int_equal(link_master_commands_pending(&m), LINK_MASTER_CMDQ);
}

/* link_master_poll_due against link_master_poll itself: a copy of the
 * master polled at every ms from now up to the due time sends nothing
 * before it and a packet at it; in every state the run passes through
 * (never sent, waiting for an answer, answered with poll_ms to wait,
 * timed out), for several poll_ms and timeouts, answers sometimes lost. */
static void check_due(const LinkMaster *m, uint32_t now)
{
    uint32_t due = link_master_poll_due(m, now);
    assert_true((int32_t)(due - now) >= 0);
    for (uint32_t t = now; t != due + 1; t++) {
        LinkMaster copy = *m;
        uint8_t p[LINK_PACKET_MAX];
        size_t n = link_master_poll(&copy, t, p);
        if (t == due) assert_true(n > 0);
        else assert_int_equal(n, 0);
        if (t != due) assert_memory_equal(&copy, m, sizeof copy); /* a poll that sends nothing changes nothing */
    }
}

static void test_master_poll_due(void **state)
{
    (void)state;
    const uint32_t polls[] = { 0, 1, 7, 40 }, timeouts[] = { 1, 5, 100 };
    for (size_t i = 0; i < 4; i++) {
        for (size_t j = 0; j < 3; j++) {
            LinkRobot r;
            LinkMaster m;
            Seen seen;
            setup_pair(&r, &m, &seen);
            m.cfg.poll_ms = polls[i];
            m.cfg.timeout_ms = timeouts[j];
            uint32_t now = 4294967000u; /* the clock wraps on the way */
            for (int k = 0; k < 200; k++, now += (uint32_t)(k % 5)) {
                check_due(&m, now);
                uint8_t p[LINK_PACKET_MAX], a[LINK_PACKET_MAX];
                size_t n = link_master_poll(&m, now, p);
                if (n == 0 || k % 3 == 0) continue; /* every third answer lost */
                size_t got = link_robot_packet(&r, now, p, n, a);
                if (got) link_master_packet(&m, now + 1, a, got);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_blank_answers_echo_sequence),
        cmocka_unit_test(test_corrupt_header_is_not_answered),
        cmocka_unit_test(test_node_none_is_refused_live),
        cmocka_unit_test(test_master_timeout_and_retransmission),
        cmocka_unit_test(test_command_repeat_after_lost_cmdack),
        cmocka_unit_test(test_node_reliable_and_replaced),
        cmocka_unit_test(test_node_resent_without_ack),
        cmocka_unit_test(test_node_table_full),
        cmocka_unit_test(test_packing_and_spanning),
        cmocka_unit_test(test_txq_overflow_and_flush),
        cmocka_unit_test(test_master_refuses_bad_commands),
        cmocka_unit_test(test_master_poll_due),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
