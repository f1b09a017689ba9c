/*
 * fuzz_link.c - libFuzzer target for everything that reads link bytes.
 *
 * The input drives, in turn: the stream decoder and message decoder (any
 * message that decodes must re-encode and decode to the same bytes), the
 * UART packet decoder, and both endpoints, which are fed the input as a
 * sequence of packets (each prefixed by a length byte) with time advancing,
 * so their state machines meet every kind of nonsense.  Raw bytes almost
 * never carry a good CRC-16, so the input is also read structured: cut
 * into message bodies (each after a length byte), every body framed with
 * its correct CRC and stuffing (link_frame), and the frames sent in
 * packets with valid headers to both endpoints: the decoders' checks of
 * the contents (every id and field that indexes a table) meet hostile
 * values behind a valid frame.  Built with libFuzzer by `make fuzz`, and
 * replayed over tests/corpus/link/ by `make test`.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/link/link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_message(const uint8_t *body, size_t len)
{
    LinkMsg m, back;
    if (link_body_decode(body, len, &m) != LINK_OK) return;
    uint8_t frame[LINK_FRAME_MAX];
    int n = link_encode(&m, frame, sizeof frame);
    if (n <= 0) abort(); /* what decodes must encode */
    LinkDecoder d;
    link_dec_init(&d);
    int frames = 0;
    for (int i = 0; i < n; i++) {
        if (link_dec_push(&d, frame[i]) != LINK_DEC_FRAME) continue;
        frames++;
        if (link_dec_body_len(&d) != len || memcmp(d.body, body, len) != 0) abort();
        if (link_body_decode(d.body, len, &back) != LINK_OK || back.type != m.type) abort();
    }
    if (frames != 1) abort();
}

static void on_master(void *user, int event, const LinkMsg *m, uint32_t now)
{
    (void)event;
    (void)now;
    (*(uint32_t *)user) += m->type;
}

/* Both endpoints fresh, the master's messages summed into *sink. */
static void endpoints(LinkRobot *r, LinkMaster *m, uint32_t *sink)
{
    link_robot_init(r, 50);
    LinkMasterConfig cfg = link_master_default();
    cfg.fn = on_master;
    cfg.user = sink;
    link_master_init(m, &cfg);
}

/* The input as bodies with good CRCs, in packets with good headers, to
 * the stream decoder and both endpoints. */
static void framed(const uint8_t *data, size_t size)
{
    static LinkRobot r;
    static LinkMaster m;
    static LinkDecoder d;
    uint32_t sink = 0;
    endpoints(&r, &m, &sink);
    link_dec_init(&d);
    uint8_t stream[LINK_FRAME_MAX], pkt[LINK_PACKET_MAX], out[LINK_PACKET_MAX];
    uint32_t now = 0;
    unsigned seq = 0;
    for (size_t i = 0; i < size;) {
        size_t n = data[i++] % (LINK_BODY_MAX - 1) + 1;
        if (n > size - i) n = size - i;
        size_t fl = link_frame(data + i, n, stream, sizeof stream);
        i += n;
        for (size_t k = 0; k < fl; k++) {
            if (link_dec_push(&d, stream[k]) == LINK_DEC_FRAME) check_message(d.body, link_dec_body_len(&d));
        }
        for (size_t at = 0; at < fl; at += LINK_PACKET_DATA) {
            size_t part = fl - at < LINK_PACKET_DATA ? fl - at : LINK_PACKET_DATA;
            pkt[0] = LINK_HDR(seq);
            seq++;
            memcpy(pkt + 1, stream + at, part);
            now += 7;
            if (link_robot_packet(&r, now, pkt, part + 1, out) > LINK_PACKET_MAX) abort();
            RobotCommand c;
            while (link_robot_command(&r, &c)) {
                if (c.dir >= ROBOT_DIRS || c.side > ROBOT_SIDE_LEFT) abort();
            }
            if (link_master_poll(&m, now, out) > LINK_PACKET_MAX) abort();
            pkt[0] = out[0]; /* the answer to the master's packet */
            link_master_packet(&m, now, pkt, part + 1);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    framed(data, size);
    static LinkDecoder d;
    link_dec_init(&d);
    for (size_t i = 0; i < size; i++)
        if (link_dec_push(&d, data[i]) == LINK_DEC_FRAME) check_message(d.body, link_dec_body_len(&d));

    static LinkUart u;
    link_uart_init(&u);
    uint8_t pkt[LINK_PACKET_MAX], out[LINK_PACKET_MAX];
    for (size_t i = 0; i < size; i++) {
        link_uart_put(&u, data[i]);
        while (link_uart_pop(&u, pkt) > 0) {
        }
    }
    while (link_uart_idle(&u, pkt) > 0) {
    }

    static LinkRobot r;
    static LinkMaster m;
    uint32_t sink = 0;
    endpoints(&r, &m, &sink);
    RobotNode node;
    memset(&node, 0, sizeof node);
    node.type = ROBOT_NODE_LANDMARK;
    uint32_t now = 0;
    for (size_t i = 0; i < size;) {
        size_t n = data[i++] % (LINK_PACKET_MAX + 2); /* 0..33: lengths out of range too */
        if (n > size - i) n = size - i;
        const uint8_t *p = data + i;
        i += n;
        now += 7;
        node.id = (uint16_t)(now % 5);
        link_robot_send_node(&r, &node);
        link_robot_send_text(&r, "fuzz");
        size_t k = link_robot_packet(&r, now, p, n, out);
        if (k > LINK_PACKET_MAX) abort();
        RobotCommand c;
        while (link_robot_command(&r, &c)) {
        }
        link_master_packet(&m, now, p, n);
        if (link_master_poll(&m, now, out) > LINK_PACKET_MAX) abort();
    }
    return 0;
}
