/* The firmware's end of the link against the shared vectors in
 * tests/vectors/link/ (written by gen_vectors.py, a second encoder), the
 * files test_link_vectors checks the PC's end with.  Everything goes
 * through the firmware on the simulated C167: UART frames into ASC0, its
 * link layer (os_link.c), its API (SendNode, SendText), answers back out of
 * ASC0.  So:
 *   uart.txt      every header and UART frame the robot sends is the
 *                 vector's byte for byte (a blank answer, a cmdack answer),
 *                 and every vector frame sent to it is deframed and answered;
 *   messages.txt  every PC-to-robot vector (command, ack) is decoded and
 *                 acted on exactly as its text says; every robot-to-PC
 *                 vector the firmware can be made to send (node, text,
 *                 cmdack) comes out as exactly the vector's frame;
 *   streams.txt   fed through ASC0 in packets, each damaged stream leaves
 *                 the firmware's decoder with the vector's counters.
 * Status, pose and sensors vectors are not here: the firmware fills those
 * from its own hardware (ticks, A/D, encoders), which cannot be set to a
 * vector's arbitrary values; test_os_link checks what it puts in them. */
#include "os_test.h"

#include <stdio.h>
#include <stdlib.h>

#include "api/host/link_text.h"
#include "api/link/link.h"
#include "link_vectors.h"
#include "os/os_link.h"

static int commands_seen;
static RobotCommand last_command;
static void app_command(const RobotCommand *c)
{
    commands_seen++;
    last_command = *c;
}
static const RobotAi hooks = { .command = app_command };

static uint8_t next_seq;

static void boot(void)
{
    os_test_boot(&hooks);
    robot_platform_set(board_platform());
    commands_seen = 0;
    next_seq = 0;
}

/* Send the UART bytes `frame` to the firmware and collect the raw bytes of
 * its one answer frame (within 100 ms).  Returns their count, 0 for none. */
static size_t send_raw(const uint8_t *frame, size_t n, uint8_t *out, size_t cap)
{
    LinkUart u;
    uint8_t pkt[LINK_PACKET_MAX], buf[64];
    size_t got = 0;
    link_uart_init(&u);
    assert_int_equal(board_radio_send(frame, (uint16_t)n), n);
    for (int t = 0; t < 100; t++) {
        board_tick();
        uint16_t k = board_radio_recv(buf, sizeof buf);
        for (uint16_t i = 0; i < k; i++) {
            assert_true(got < cap);
            out[got++] = buf[i];
            link_uart_put(&u, buf[i]);
            if (link_uart_pop(&u, pkt) > 0) {
                assert_int_equal(i + 1, k); /* nothing after the one answer */
                return got;
            }
        }
    }
    return 0;
}

/* One master packet carrying `data` under sequence `seq`: the answer
 * packet into `ans`, its length returned (the firmware must answer). */
static size_t exchange(uint8_t seq, const uint8_t *data, size_t n, uint8_t *ans)
{
    uint8_t pkt[LINK_PACKET_MAX], frame[LINK_UART_FRAME_MAX], raw[64];
    LinkUart u;
    assert_true(n <= LINK_PACKET_DATA);
    pkt[0] = LINK_HDR(seq);
    if (n) memcpy(pkt + 1, data, n);
    size_t fn = link_uart_encode(pkt, n + 1, frame);
    size_t rn = send_raw(frame, fn, raw, sizeof raw);
    assert_true(rn > 0);
    link_uart_init(&u);
    for (size_t i = 0; i < rn; i++) link_uart_put(&u, raw[i]);
    size_t len = link_uart_pop(&u, ans);
    assert_true(len > 0);
    assert_int_equal(link_hdr_seq(ans[0]), seq);
    return len;
}

/* Send a stream to the firmware in packets of fresh sequence numbers;
 * the robot's answers are appended to `got` (stream bytes only). */
static size_t stream_to_robot(const uint8_t *data, size_t n, uint8_t *got, size_t cap)
{
    size_t k = 0;
    do {
        uint8_t ans[LINK_PACKET_MAX];
        size_t m = n > LINK_PACKET_DATA ? LINK_PACKET_DATA : n;
        size_t len = exchange(next_seq, data, m, ans);
        next_seq = (uint8_t)((next_seq + 1u) & 0x0Fu);
        for (size_t i = 1; i < len && k < cap; i++) got[k++] = ans[i];
        data += m;
        n -= m;
    } while (n > 0);
    return k;
}

/* Poll with blank packets for `polls` rounds, collecting the robot's stream. */
static size_t collect(int polls, uint8_t *got, size_t cap)
{
    size_t k = 0;
    for (int i = 0; i < polls; i++) k += stream_to_robot(NULL, 0, got + k, cap - k);
    return k;
}

static bool contains(const uint8_t *hay, size_t n, const uint8_t *needle, size_t m)
{
    for (size_t i = 0; i + m <= n; i++)
        if (memcmp(hay + i, needle, m) == 0) return true;
    return false;
}

static void test_uart_and_headers(void **state)
{
    (void)state;
    FILE *f = open_vector("uart.txt");
    char line[1024];
    uint8_t pkt[64], want[64], got[64];
    size_t pn = 0;
    int headers = 0, frames = 0;
    while (fgets(line, sizeof line, f)) {
        unsigned seq, byte;
        if (sscanf(line, "header %u %x", &seq, &byte) == 2) {
            /* the firmware's answer to sequence seq carries this header */
            uint8_t ans[LINK_PACKET_MAX];
            boot();
            exchange((uint8_t)seq, NULL, 0, ans);
            assert_int_equal(ans[0], byte);
            headers++;
        } else if (strncmp(line, "packet ", 7) == 0) {
            pn = parse_hex(line + 7, pkt, sizeof pkt);
        } else if (strncmp(line, "uart ", 5) == 0) {
            size_t wn = parse_hex(line + 5, want, sizeof want);
            /* the frame as the master sends it: deframed and answered */
            boot();
            size_t rn = send_raw(want, wn, got, sizeof got);
            assert_true(rn > 0);
            assert_int_equal(os_link_uart_stats()->packets, 1);
            assert_int_equal(os_link_uart_stats()->errors, 0);
            assert_int_equal(os_link_robot()->stats.packets, 1);
            /* ... and the firmware sends this very frame when its answer is
             * that packet: a blank, or a cmdack (for a command of that seq) */
            if (pn == 1 || (pn == 7 && pkt[1] == 0xC0 && pkt[2] == LINK_MSG_CMDACK)) {
                uint8_t data[LINK_FRAME_MAX], frame[LINK_UART_FRAME_MAX];
                size_t dn = 0;
                boot();
                if (pn == 7) {
                    LinkMsg c;
                    memset(&c, 0, sizeof c);
                    c.type = LINK_MSG_COMMAND;
                    c.u.command.seq = pkt[3];
                    c.u.command.cmd.op = ROBOT_CMD_STOP;
                    dn = (size_t)link_encode(&c, data, sizeof data);
                }
                uint8_t p[LINK_PACKET_MAX];
                p[0] = LINK_HDR(link_hdr_seq(pkt[0]));
                memcpy(p + 1, data, dn);
                rn = send_raw(frame, link_uart_encode(p, dn + 1, frame), got, sizeof got);
                assert_int_equal(rn, wn);
                assert_memory_equal(got, want, wn);
            }
            frames++;
        }
    }
    fclose(f);
    assert_int_equal(headers, 16);
    assert_true(frames >= 3);
    robot_platform_set(NULL);
}

static void test_messages(void **state)
{
    (void)state;
    FILE *f = open_vector("messages.txt");
    char line[1024], text[1024] = "";
    int decoded = 0, encoded = 0;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (strncmp(line, "msg ", 4) == 0) {
            snprintf(text, sizeof text, "%s", line + 4);
            continue;
        }
        if (strncmp(line, "frame ", 6) != 0) continue;
        uint8_t want[LINK_FRAME_MAX], got[512];
        size_t wn = parse_hex(line + 6, want, sizeof want), gn;
        LinkMsg m;
        char err[200];
        if (link_text_parse(text, &m, err, sizeof err) != 0) fail_msg("'%s': %s", text, err);
        boot();
        switch (m.type) {
        case LINK_MSG_COMMAND:
            /* decoded by the firmware and handed to the AI once, as written */
            gn = stream_to_robot(want, wn, got, sizeof got);
            board_run_ms(5);
            assert_int_equal(commands_seen, 1);
            assert_int_equal(last_command.op, m.u.command.cmd.op);
            assert_int_equal(last_command.dir, m.u.command.cmd.dir);
            assert_int_equal(last_command.side, m.u.command.cmd.side);
            assert_int_equal(last_command.param, m.u.command.cmd.param);
            assert_int_equal(last_command.node, m.u.command.cmd.node);
            assert_int_equal(last_command.value, m.u.command.cmd.value);
            decoded++;
            break;
        case LINK_MSG_ACK: {
            /* a node of that id and version waits; the ack frees it */
            RobotNode n;
            memset(&n, 0, sizeof n);
            n.id = m.u.ack.id;
            n.type = ROBOT_NODE_DECISION;
            for (int d = 0; d < ROBOT_DIRS; d++) n.link[d] = ROBOT_NODE_NONE;
            n.parent = ROBOT_NODE_NONE;
            for (int v = 0; v < m.u.ack.ver; v++) SendNode(&n); /* versions 1..ver */
            assert_int_equal(link_robot_nodes_pending(os_link_robot()), 1);
            stream_to_robot(want, wn, got, sizeof got);
            assert_int_equal(link_robot_nodes_pending(os_link_robot()), 0);
            assert_int_equal(os_link_robot()->stats.nodes_acked, 1);
            decoded++;
            break;
        }
        case LINK_MSG_NODE:
            /* SendNode, as often as it takes the robot's counter to ver */
            for (int v = 0; v < m.u.node.ver; v++) SendNode(&m.u.node.node);
            gn = collect(3, got, sizeof got);
            assert_true(contains(got, gn, want, wn));
            encoded++;
            break;
        case LINK_MSG_TEXT:
            SendText(m.u.text.text);
            gn = collect(4, got, sizeof got);
            assert_true(contains(got, gn, want, wn));
            encoded++;
            break;
        case LINK_MSG_CMDACK: {
            /* the answer to a command of that sequence number */
            LinkMsg c;
            uint8_t cf[LINK_FRAME_MAX];
            memset(&c, 0, sizeof c);
            c.type = LINK_MSG_COMMAND;
            c.u.command.seq = m.u.cmdack;
            c.u.command.cmd.op = ROBOT_CMD_STOP;
            int cn = link_encode(&c, cf, sizeof cf);
            assert_true(cn > 0);
            gn = stream_to_robot(cf, (size_t)cn, got, sizeof got);
            assert_true(contains(got, gn, want, wn));
            encoded++;
            break;
        }
        default: /* status, pose, sensors: see the top of the file */
            break;
        }
        assert_int_equal(os_link_robot()->stats.bad_messages, 0);
    }
    fclose(f);
    assert_int_equal(decoded, 8); /* 6 commands, 2 acks */
    assert_int_equal(encoded, 8); /* 3 nodes, 3 texts, 2 cmdacks */
    robot_platform_set(NULL);
}

static void test_streams(void **state)
{
    (void)state;
    FILE *f = open_vector("streams.txt");
    char line[1024];
    uint8_t data[1024], got[1024];
    int streams = 0, ours = 0;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (strncmp(line, "stream ", 7) == 0) {
            size_t n = parse_hex(line + 7, data, sizeof data);
            boot();
            stream_to_robot(data, n, got, sizeof got);
            ours = 0;
        } else if (strncmp(line, "expect ", 7) == 0) {
            /* the robot reads acks and commands; the rest are not its own */
            if (strncmp(line + 7, "ack ", 4) == 0 || strncmp(line + 7, "command ", 8) == 0) ours++;
        } else if (strncmp(line, "stats ", 6) == 0) {
            const LinkRobot *r = os_link_robot();
            check_stats(&r->dec.stats, line + 6);
            assert_int_equal(r->stats.messages, ours);
            assert_int_equal(r->stats.messages + r->stats.bad_messages, r->dec.stats.frames);
            streams++;
        }
    }
    fclose(f);
    assert_true(streams >= 10);
    robot_platform_set(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uart_and_headers),
        cmocka_unit_test(test_messages),
        cmocka_unit_test(test_streams),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
