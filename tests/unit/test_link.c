/* The link codec (src/api/link/link.c): checksums, headers, message round trips
 * for random field values, stuffing, frames split over packets and packed
 * together, CRC rejection of every single-bit error, resynchronisation
 * after random garbage, and the UART packet framing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "api/link/link.h"

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static uint32_t rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}

static void random_node(RobotNode *n)
{
    memset(n, 0, sizeof *n);
    n->id = (uint16_t)(rnd() % ROBOT_NODE_NONE); /* NONE is no node's id */
    n->type = (uint8_t)(1 + rnd() % 3);
    n->heading = (uint8_t)(rnd() % 4);
    n->x = (int16_t)rnd();
    n->y = (int16_t)rnd();
    for (int d = 0; d < ROBOT_DIRS; d++) {
        n->link[d] = (uint16_t)rnd();
        n->path[d] = (uint8_t)(rnd() % 5);
    }
    n->loop = (uint16_t)rnd();
    n->side = (uint8_t)(rnd() % 2);
    n->event = (uint8_t)(rnd() % 5);
    n->size = (int16_t)rnd();
    n->parent = (uint16_t)rnd();
}

/* A random valid message of any type. */
static void random_msg(LinkMsg *m)
{
    static const uint8_t types[] = {LINK_MSG_STATUS, LINK_MSG_POSE,   LINK_MSG_SENSORS,
                                    LINK_MSG_NODE,   LINK_MSG_TEXT,   LINK_MSG_CMDACK,
                                    LINK_MSG_ACK,    LINK_MSG_COMMAND};
    memset(m, 0, sizeof *m);
    m->type = types[rnd() % 8];
    switch (m->type) {
    case LINK_MSG_STATUS:
        m->u.status = (LinkStatus){(uint16_t)rnd(), (uint8_t)rnd(), (uint8_t)rnd(), (uint8_t)rnd(),
                                   (int8_t)rnd(),   (uint8_t)rnd(), (uint16_t)rnd(), rnd() * 65537u};
        break;
    case LINK_MSG_POSE:
        m->u.pose = (LinkPose){(int16_t)rnd(), (int16_t)rnd(), (int16_t)rnd(), (int16_t)rnd(), (int16_t)rnd()};
        break;
    case LINK_MSG_SENSORS:
        for (int i = 0; i < 5; i++) m->u.sensors.ir[i] = (uint8_t)rnd();
        m->u.sensors.sonar = (uint16_t)rnd();
        m->u.sensors.bumps = (uint8_t)rnd();
        m->u.sensors.kinds = (uint8_t)(rnd() & 0x3Fu);
        break;
    case LINK_MSG_NODE:
        m->u.node.ver = (uint8_t)rnd();
        random_node(&m->u.node.node);
        break;
    case LINK_MSG_TEXT:
        m->u.text.len = (uint8_t)(rnd() % (LINK_TEXT_MAX + 1));
        for (int i = 0; i < m->u.text.len; i++) m->u.text.text[i] = (char)(1 + rnd() % 255);
        break;
    case LINK_MSG_CMDACK: m->u.cmdack = (uint8_t)rnd(); break;
    case LINK_MSG_ACK: m->u.ack = (LinkAck){(uint16_t)(rnd() % ROBOT_NODE_NONE), (uint8_t)rnd()}; break;
    case LINK_MSG_COMMAND:
        m->u.command.seq = (uint8_t)rnd();
        m->u.command.cmd = (RobotCommand){(uint8_t)(1 + rnd() % 6), (uint8_t)(rnd() % 4), (uint8_t)(rnd() % 2),
                                          (uint8_t)rnd(), (uint16_t)rnd(), (int16_t)rnd()};
        break;
    }
}

static bool msg_equal(const LinkMsg *a, const LinkMsg *b)
{
    uint8_t ba[LINK_BODY_MAX], bb[LINK_BODY_MAX];
    int na = link_body_encode(a, ba, sizeof ba), nb = link_body_encode(b, bb, sizeof bb);
    return na > 0 && na == nb && memcmp(ba, bb, (size_t)na) == 0;
}

/* Decode a byte stream; returns the number of good messages put in out. */
static int decode_all(LinkDecoder *d, const uint8_t *data, size_t n, LinkMsg *out, int cap)
{
    int k = 0;
    for (size_t i = 0; i < n; i++) {
        if (link_dec_push(d, data[i]) != LINK_DEC_FRAME) continue;
        LinkMsg m;
        if (link_body_decode(d->body, link_dec_body_len(d), &m) == LINK_OK && k < cap) out[k++] = m;
    }
    return k;
}

static void test_checksums(void **state)
{
    (void)state;
    const uint8_t check[] = "123456789";
    assert_int_equal(link_crc16(check, 9), 0x29B1);
    assert_int_equal(link_crc8(check, 9), 0xF4);
    /* Appending the CRC high byte first leaves a zero remainder. */
    uint8_t buf[11];
    memcpy(buf, check, 9);
    buf[9] = 0x29;
    buf[10] = 0xB1;
    assert_int_equal(link_crc16(buf, 11), 0);
}

static void test_headers(void **state)
{
    (void)state;
    int valid = 0;
    for (int b = 0; b < 256; b++) {
        int s = link_hdr_seq((uint8_t)b);
        if (s >= 0) {
            valid++;
            assert_int_equal(LINK_HDR(s), b);
        }
    }
    assert_int_equal(valid, 16); /* 240 of 256 corrupt headers are caught */
    /* Every single-bit error of a header is caught. */
    for (int s = 0; s < 16; s++)
        for (int bit = 0; bit < 8; bit++) assert_int_equal(link_hdr_seq((uint8_t)(LINK_HDR(s) ^ (1u << bit))), -1);
}

static void test_round_trip(void **state)
{
    (void)state;
    for (int i = 0; i < 20000; i++) {
        LinkMsg m, back;
        random_msg(&m);
        uint8_t frame[LINK_FRAME_MAX];
        int n = link_encode(&m, frame, sizeof frame);
        assert_true(n > 4);
        /* Stuffing: the edges are the only start and end bytes. */
        assert_int_equal(frame[0], LINK_START);
        assert_int_equal(frame[n - 1], LINK_END);
        for (int j = 1; j < n - 1; j++) assert_true(frame[j] != LINK_START && frame[j] != LINK_END);
        LinkDecoder d;
        link_dec_init(&d);
        assert_int_equal(decode_all(&d, frame, (size_t)n, &back, 1), 1);
        assert_true(msg_equal(&m, &back));
        assert_int_equal(back.type, m.type);
        if (m.type == LINK_MSG_NODE) assert_memory_equal(&back.u.node.node, &m.u.node.node, sizeof(RobotNode));
        if (m.type == LINK_MSG_TEXT) assert_memory_equal(back.u.text.text, m.u.text.text, m.u.text.len);
    }
}

static void test_worst_case_stuffing(void **state)
{
    (void)state;
    LinkMsg m;
    m.type = LINK_MSG_TEXT;
    m.u.text.len = LINK_TEXT_MAX;
    memset(m.u.text.text, (char)LINK_ESC, LINK_TEXT_MAX);
    uint8_t frame[LINK_FRAME_MAX];
    int n = link_encode(&m, frame, sizeof frame);
    assert_true(n >= 2 + 1 + 2 * LINK_TEXT_MAX + 2);
    assert_true(n <= LINK_FRAME_MAX);
    /* Too small a buffer is refused, never overrun. */
    assert_int_equal(link_encode(&m, frame, 40), LINK_ESPACE);
    /* Refused: invalid fields, unknown type. */
    m.u.text.len = LINK_TEXT_MAX + 1;
    assert_int_equal(link_encode(&m, frame, sizeof frame), LINK_ERANGE);
    m.type = 0x42;
    assert_int_equal(link_encode(&m, frame, sizeof frame), LINK_ETYPE);
    LinkMsg nm;
    memset(&nm, 0, sizeof nm);
    nm.type = LINK_MSG_NODE;
    nm.u.node.node.type = 4;
    assert_int_equal(link_encode(&nm, frame, sizeof frame), LINK_ERANGE);
}

/* ROBOT_NODE_NONE ("no node") is never a node: a well-formed node or ack
 * message carrying it, with a good CRC, is refused by the decoder on either
 * end, and never encoded (botmon's trace tables have NONE entries). */
static void test_node_none_refused(void **state)
{
    (void)state;
    LinkMsg m;
    memset(&m, 0, sizeof m);
    m.type = LINK_MSG_NODE;
    m.u.node.node = (RobotNode){ .id = 7, .type = ROBOT_NODE_DECISION, .parent = ROBOT_NODE_NONE };
    for (int d = 0; d < ROBOT_DIRS; d++) m.u.node.node.link[d] = ROBOT_NODE_NONE;
    uint8_t body[LINK_BODY_MAX];
    int n = link_body_encode(&m, body, sizeof body);
    assert_int_equal(n, 1 + LINK_LEN_NODE);
    LinkMsg out;
    assert_int_equal(link_body_decode(body, (size_t)n, &out), LINK_OK);
    body[2] = 0xFF, body[3] = 0xFF; /* the id, little-endian after TYPE and ver */
    assert_int_equal(link_body_decode(body, (size_t)n, &out), LINK_ERANGE);
    /* the same through a whole frame with its CRC made good */
    uint8_t frame[LINK_FRAME_MAX];
    size_t fl = link_frame(body, (size_t)n, frame, sizeof frame);
    assert_true(fl > 0);
    LinkDecoder dec;
    link_dec_init(&dec);
    int last = 0;
    for (size_t i = 0; i < fl; i++) last = link_dec_push(&dec, frame[i]);
    assert_int_equal(last, LINK_DEC_FRAME);
    assert_int_equal(link_body_decode(dec.body, link_dec_body_len(&dec), &out), LINK_ERANGE);
    m.u.node.node.id = ROBOT_NODE_NONE;
    assert_false(link_node_valid(&m.u.node.node));
    assert_int_equal(link_encode(&m, frame, sizeof frame), LINK_ERANGE);
    /* an ack of node NONE */
    memset(&m, 0, sizeof m);
    m.type = LINK_MSG_ACK;
    m.u.ack.id = ROBOT_NODE_NONE;
    assert_int_equal(link_encode(&m, frame, sizeof frame), LINK_ERANGE);
    uint8_t ack[1 + LINK_LEN_ACK] = { LINK_MSG_ACK, 0xFF, 0xFF, 1 };
    assert_int_equal(link_body_decode(ack, sizeof ack, &out), LINK_ERANGE);
    ack[1] = 0xFE;
    assert_int_equal(link_body_decode(ack, sizeof ack, &out), LINK_OK);
}

/* Many messages in one stream, cut into packets of random size: every
 * message comes out once, in order, whether a packet holds several or a
 * message spans several. */
/* SendValue's keys: 1..8 printable characters round trip; an empty key,
 * a blank, a control or non-ASCII byte, or bytes after the padding are
 * refused both ways; the robot's endpoint cuts a long key to 8. */
static void test_value_keys(void **state)
{
    (void)state;
    static const char *const good[] = { "x", "speed", "a.b:c[7]", "~!\"\\#$%&" };
    static const char *const bad[] = { "", "a b", "tab\there", "\x7f", "caf\xc3\xa9" };
    LinkMsg m, back;
    uint8_t body[LINK_BODY_MAX];
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        memset(&m, 0, sizeof m);
        m.type = LINK_MSG_VALUE;
        strcpy(m.u.value.key, good[i]);
        m.u.value.value = -123456 * (int32_t)i;
        int n = link_body_encode(&m, body, sizeof body);
        assert_int_equal(n, 1 + LINK_LEN_VALUE);
        assert_int_equal(link_body_decode(body, (size_t)n, &back), LINK_OK);
        assert_string_equal(back.u.value.key, good[i]);
        assert_int_equal(back.u.value.value, m.u.value.value);
    }
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        memset(&m, 0, sizeof m);
        m.type = LINK_MSG_VALUE;
        strcpy(m.u.value.key, bad[i]);
        assert_int_equal(link_body_encode(&m, body, sizeof body), LINK_ERANGE);
    }
    /* on the wire: a character after the padding, or a key of padding only */
    uint8_t wire[1 + LINK_LEN_VALUE] = { LINK_MSG_VALUE, 'a', 0, 'b', 0, 0, 0, 0, 0, 1, 0, 0, 0 };
    assert_int_equal(link_body_decode(wire, sizeof wire, &back), LINK_ERANGE);
    wire[1] = 0;
    wire[3] = 0;
    assert_int_equal(link_body_decode(wire, sizeof wire, &back), LINK_ERANGE);
    LinkRobot r;
    link_robot_init(&r, 0);
    assert_int_equal(link_robot_send_value(&r, "longer_than_eight", 5), LINK_OK);
    assert_int_equal(link_robot_send_value(&r, "no good", 5), LINK_ERANGE);
}

static void test_split_and_packed(void **state)
{
    (void)state;
    enum { N = 500 };
    static LinkMsg sent[N], got[N];
    static uint8_t stream[N * LINK_FRAME_MAX];
    size_t len = 0;
    for (int i = 0; i < N; i++) {
        random_msg(&sent[i]);
        len += (size_t)link_encode(&sent[i], stream + len, sizeof stream - len);
    }
    LinkDecoder d;
    link_dec_init(&d);
    int k = 0, packed = 0, spanning = 0;
    for (size_t at = 0; at < len;) {
        size_t p = 1 + rnd() % LINK_PACKET_DATA;
        if (p > len - at) p = len - at;
        int before = k;
        for (size_t i = at; i < at + p; i++) {
            if (link_dec_push(&d, stream[i]) == LINK_DEC_FRAME)
                assert_int_equal(link_body_decode(d.body, link_dec_body_len(&d), &got[k++]), LINK_OK);
        }
        if (k - before >= 2) packed++;
        if (d.state != 0) spanning++; /* a frame is still open at the packet's end */
        at += p;
    }
    assert_int_equal(k, N);
    for (int i = 0; i < N; i++) assert_true(msg_equal(&sent[i], &got[i]));
    assert_true(packed > 10);
    assert_true(spanning > 100);
    assert_int_equal(d.stats.crc_errors + d.stats.aborted + d.stats.garbage, 0);
}

/* Every single-bit error anywhere in a frame is rejected: no message, or
 * at least never a different one. */
static void test_crc_rejects_bit_errors(void **state)
{
    (void)state;
    int interior = 0, caught = 0;
    for (int v = 0; v < 200; v++) {
        LinkMsg m;
        random_msg(&m);
        uint8_t frame[LINK_FRAME_MAX], bad[LINK_FRAME_MAX];
        int n = link_encode(&m, frame, sizeof frame);
        for (int bit = 0; bit < n * 8; bit++) {
            memcpy(bad, frame, (size_t)n);
            bad[bit / 8] ^= (uint8_t)(1u << (bit % 8));
            LinkDecoder d;
            link_dec_init(&d);
            LinkMsg out[4];
            assert_int_equal(decode_all(&d, bad, (size_t)n, out, 4), 0);
            /* A flipped start or end byte leaves no frame at all; any other
             * flip must be seen as a CRC or framing error. */
            if (bit >= 8 && bit < (n - 1) * 8) {
                interior++;
                if (d.stats.crc_errors + d.stats.aborted > 0) caught++;
            }
        }
    }
    assert_int_equal(caught, interior);
    assert_true(interior > 10000);
}

/* Random garbage between frames: every real frame after garbage is read,
 * and nothing the garbage contains is taken for a message. */
static void test_resync_after_garbage(void **state)
{
    (void)state;
    enum { N = 2000 };
    static uint8_t stream[N * (LINK_FRAME_MAX + 64)];
    static LinkMsg sent[N], got[N + 16];
    size_t len = 0;
    for (int i = 0; i < N; i++) {
        size_t g = rnd() % 64;
        for (size_t j = 0; j < g; j++) stream[len++] = (uint8_t)rnd();
        random_msg(&sent[i]);
        len += (size_t)link_encode(&sent[i], stream + len, LINK_FRAME_MAX);
    }
    LinkDecoder d;
    link_dec_init(&d);
    int k = decode_all(&d, stream, len, got, N + 16);
    assert_int_equal(k, N);
    for (int i = 0; i < N; i++) assert_true(msg_equal(&sent[i], &got[i]));
    assert_true(d.stats.resyncs > N / 2);
    assert_true(d.stats.garbage > 0);
}

static void test_uart(void **state)
{
    (void)state;
    uint8_t pkt[LINK_PACKET_MAX] = {0}, out[LINK_PACKET_MAX], frame[LINK_UART_FRAME_MAX];
    assert_int_equal(link_uart_encode(pkt, 0, frame), 0);
    assert_int_equal(link_uart_encode(pkt, 33, frame), 0);
    LinkUart u;
    link_uart_init(&u);
    int good = 0, got = 0;
    for (int i = 0; i < 3000; i++) {
        size_t n = 1 + rnd() % LINK_PACKET_MAX;
        for (size_t j = 0; j < n; j++) pkt[j] = (uint8_t)rnd();
        /* garbage with many false sync bytes in front of every frame */
        size_t g = rnd() % 40;
        for (size_t j = 0; j < g; j++) {
            link_uart_put(&u, (rnd() % 8 == 0) ? LINK_UART_SYNC : (uint8_t)rnd());
            while (link_uart_pop(&u, out) > 0) got++;
        }
        size_t fl = link_uart_encode(pkt, n, frame);
        int before = got;
        bool match = false;
        for (size_t j = 0; j < fl; j++) {
            link_uart_put(&u, frame[j]);
            size_t k;
            while ((k = link_uart_pop(&u, out)) > 0) {
                got++;
                if (k == n && memcmp(out, pkt, n) == 0) match = true;
            }
        }
        /* The line goes quiet after each frame. */
        size_t k;
        while ((k = link_uart_idle(&u, out)) > 0) {
            got++;
            if (k == n && memcmp(out, pkt, n) == 0) match = true;
        }
        /* A false frame that passes the CRC-8 by chance can eat the start
         * of the real one; that must stay rare. */
        if (match) good++;
        assert_true(got - before <= 2);
    }
    assert_true(good > 3000 * 99 / 100);
    assert_true(got - good < 3000 / 100);
    assert_true(u.stats.errors > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_checksums),        cmocka_unit_test(test_headers),
        cmocka_unit_test(test_round_trip),       cmocka_unit_test(test_worst_case_stuffing),
        cmocka_unit_test(test_split_and_packed), cmocka_unit_test(test_crc_rejects_bit_errors),
        cmocka_unit_test(test_resync_after_garbage), cmocka_unit_test(test_uart), cmocka_unit_test(test_node_none_refused),
        cmocka_unit_test(test_value_keys),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
