/*
 * link.c - the codec of the radio link: checksums, message layouts, frame
 * stuffing, the streaming frame decoder and the UART packet framing.
 *
 * Everything here is a pure function of its inputs or of a small state
 * struct the caller owns, so the same code runs in the C167's main loop,
 * in botsim once a millisecond and in botmon over a file.  The decoder
 * takes one byte at a time and never needs to look back: a start byte
 * always begins a new frame (whatever was half read is dropped), bytes
 * outside a frame are skipped, and a frame is only believed when its
 * CRC-16 and then its type, length and field ranges all check.  The one
 * place that looks back is the UART decoder, which keeps the at most 35
 * bytes of a candidate frame so that a false sync byte cannot swallow a
 * real frame behind it.
 *
 * Written for a 16-bit int: every shift that could leave 16 bits is done on
 * a uint32_t, and byte arithmetic is cast back to uint8_t explicitly.
 */
#include "api/link/link.h"

#include <string.h>

/* ------------------------------------------------------------------------ */
/* Checksums                                                                 */

/* CRC-16/CCITT-FALSE one byte at a time without a table (a table would
 * cost 512 bytes of the C167's ROM for a link that moves ~1 kB/s): fold
 * the byte into the top of the register, then apply the polynomial's
 * three taps (x^12, x^5, 1) to the 8 bits that fall out in one go. */
uint16_t link_crc16_update(uint16_t crc, uint8_t byte)
{
    uint16_t x = (uint16_t)(((crc >> 8) ^ byte) & 0xFFu);
    x = (uint16_t)(x ^ (x >> 4));
    return (uint16_t)((crc << 8) ^ (x << 12) ^ (x << 5) ^ x);
}

uint16_t link_crc16(const uint8_t *data, size_t len)
{
    uint16_t crc = LINK_CRC_INIT;
    for (size_t i = 0; i < len; i++) crc = link_crc16_update(crc, data[i]);
    return crc;
}

uint8_t link_crc8(const uint8_t *data, size_t len)
{
    uint8_t crc = 0;
    for (size_t i = 0; i < len; i++) {
        crc = (uint8_t)(crc ^ data[i]);
        for (int b = 0; b < 8; b++)
            crc = (uint8_t)((crc & 0x80u) ? ((unsigned)crc << 1) ^ 0x07u : (unsigned)crc << 1);
    }
    return crc;
}

int link_hdr_seq(uint8_t hdr)
{
    unsigned seq = hdr & 0x0Fu;
    return LINK_HDR(seq) == hdr ? (int)seq : -1;
}

/* ------------------------------------------------------------------------ */
/* Names                                                                     */

uint8_t link_kinds_pack(const int16_t kinds[3])
{
    return (uint8_t)(((unsigned)kinds[0] & 3u) | (((unsigned)kinds[1] & 3u) << 2) | (((unsigned)kinds[2] & 3u) << 4));
}

uint8_t link_kinds_get(uint8_t packed, int which)
{
    return (uint8_t)(((unsigned)packed >> (2u * (unsigned)which)) & 3u);
}

const char *link_strerror(int code)
{
    switch (code) {
    case LINK_OK: return "ok";
    case LINK_ETYPE: return "unknown message type";
    case LINK_ELEN: return "wrong payload length";
    case LINK_ERANGE: return "field out of range";
    case LINK_ESPACE: return "no space";
    case LINK_DEC_CRC: return "CRC error";
    case LINK_DEC_ABORT: return "framing error";
    default: return "unknown error";
    }
}

const char *link_type_name(uint8_t type)
{
    switch (type) {
    case LINK_MSG_STATUS: return "status";
    case LINK_MSG_POSE: return "pose";
    case LINK_MSG_SENSORS: return "sensors";
    case LINK_MSG_NODE: return "node";
    case LINK_MSG_TEXT: return "text";
    case LINK_MSG_VALUE: return "value";
    case LINK_MSG_CMDACK: return "cmdack";
    case LINK_MSG_ACK: return "ack";
    case LINK_MSG_COMMAND: return "command";
    default: return "?";
    }
}

/* ------------------------------------------------------------------------ */
/* Little-endian field access                                                */

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }

static void put32(uint8_t *p, uint32_t v)
{
    put16(p, (uint16_t)(v & 0xFFFFu));
    put16(p + 2, (uint16_t)(v >> 16));
}

static uint32_t get32(const uint8_t *p) { return (uint32_t)get16(p) | ((uint32_t)get16(p + 2) << 16); }

/* ------------------------------------------------------------------------ */
/* Message bodies                                                            */

/* Every field a receiver may use to index a table is checked here, once,
 * for both ends: the id (ROBOT_NODE_NONE is "no node", never a node's own
 * id, so tables of ROBOT_NODE_NONE entries are enough) and the small
 * enumerations. */
bool link_node_valid(const RobotNode *n)
{
    if (n->id == ROBOT_NODE_NONE) return false;
    if (n->type < ROBOT_NODE_LANDMARK || n->type > ROBOT_NODE_UNKNOWN) return false;
    if (n->heading >= ROBOT_DIRS || n->side > ROBOT_SIDE_LEFT || n->event > ROBOT_LM_LOSS) return false;
    for (int d = 0; d < ROBOT_DIRS; d++)
        if (n->path[d] > ROBOT_PATH_EXPLORED) return false;
    return true;
}

static void node_put(uint8_t *p, const RobotNode *n)
{
    put16(p, n->id);
    p[2] = (uint8_t)(n->type | (n->heading << 2) | (n->side << 4) | (n->event << 5));
    put16(p + 3, (uint16_t)n->x);
    put16(p + 5, (uint16_t)n->y);
    for (int d = 0; d < ROBOT_DIRS; d++) put16(p + 7 + 2 * d, n->link[d]);
    put16(p + 15, n->loop);
    put16(p + 17, (uint16_t)n->size);
    put16(p + 19, (uint16_t)(n->path[0] | ((unsigned)n->path[1] << 4) | ((uint16_t)n->path[2] << 8) |
                             ((uint16_t)n->path[3] << 12)));
    put16(p + 21, n->parent);
}

static void node_get(const uint8_t *p, RobotNode *n)
{
    memset(n, 0, sizeof *n);
    n->id = get16(p);
    n->type = (uint8_t)(p[2] & 0x03u);
    n->heading = (uint8_t)((p[2] >> 2) & 0x03u);
    n->side = (uint8_t)((p[2] >> 4) & 0x01u);
    n->event = (uint8_t)(p[2] >> 5);
    n->x = (int16_t)get16(p + 3);
    n->y = (int16_t)get16(p + 5);
    for (int d = 0; d < ROBOT_DIRS; d++) n->link[d] = get16(p + 7 + 2 * d);
    n->loop = get16(p + 15);
    n->size = (int16_t)get16(p + 17);
    uint16_t path = get16(p + 19);
    for (int d = 0; d < ROBOT_DIRS; d++) n->path[d] = (uint8_t)(((unsigned)path >> (4u * (unsigned)d)) & 0x0Fu);
    n->parent = get16(p + 21);
}

static bool command_valid(const RobotCommand *c)
{
    return c->op >= ROBOT_CMD_MAP && c->op <= ROBOT_CMD_SET && c->dir < ROBOT_DIRS &&
           c->side <= ROBOT_SIDE_LEFT;
}

static size_t payload_len(uint8_t type)
{
    switch (type) {
    case LINK_MSG_STATUS: return LINK_LEN_STATUS;
    case LINK_MSG_POSE: return LINK_LEN_POSE;
    case LINK_MSG_SENSORS: return LINK_LEN_SENSORS;
    case LINK_MSG_NODE: return LINK_LEN_NODE;
    case LINK_MSG_CMDACK: return LINK_LEN_CMDACK;
    case LINK_MSG_ACK: return LINK_LEN_ACK;
    case LINK_MSG_COMMAND: return LINK_LEN_COMMAND;
    case LINK_MSG_VALUE: return LINK_LEN_VALUE;
    default: return 0;
    }
}

bool link_value_key_valid(const char *key)
{
    size_t n = 0;
    while (key[n] != '\0') {
        if (n == ROBOT_VALUE_KEY_MAX || (uint8_t)key[n] <= 0x20u || (uint8_t)key[n] >= 0x7Fu) return false;
        n++;
    }
    return n > 0;
}

static int text_encode(const LinkText *t, uint8_t *body, size_t cap)
{
    size_t n = t->len;
    if (n > LINK_TEXT_MAX) return LINK_ERANGE;
    if (cap < 1 + n) return LINK_ESPACE;
    for (size_t i = 0; i < n; i++) {
        if (t->text[i] == '\0') return LINK_ERANGE;
        body[1 + i] = (uint8_t)t->text[i];
    }
    return (int)(1 + n);
}

int link_body_encode(const LinkMsg *m, uint8_t *body, size_t cap)
{
    if (cap < 1) return LINK_ESPACE;
    body[0] = m->type;
    if (m->type == LINK_MSG_TEXT) return text_encode(&m->u.text, body, cap);
    size_t n = payload_len(m->type);
    if (n == 0) return LINK_ETYPE;
    if (cap < 1 + n) return LINK_ESPACE;
    uint8_t *p = body + 1;
    switch (m->type) {
    case LINK_MSG_STATUS: {
        const LinkStatus *s = &m->u.status;
        put16(p, s->flags);
        p[2] = s->txq;
        p[3] = s->rxq;
        p[4] = s->hbridge;
        p[5] = (uint8_t)s->temp;
        p[6] = s->ai_status;
        put16(p + 7, s->ai_arg);
        put32(p + 9, s->ticks);
        break;
    }
    case LINK_MSG_POSE: {
        const LinkPose *s = &m->u.pose;
        put16(p, (uint16_t)s->x);
        put16(p + 2, (uint16_t)s->y);
        put16(p + 4, (uint16_t)s->heading);
        put16(p + 6, (uint16_t)s->enc1);
        put16(p + 8, (uint16_t)s->enc2);
        break;
    }
    case LINK_MSG_SENSORS: {
        const LinkSensors *s = &m->u.sensors;
        if (s->kinds & 0xC0u) return LINK_ERANGE;
        memcpy(p, s->ir, 5);
        put16(p + 5, s->sonar);
        p[7] = s->bumps;
        p[8] = s->kinds;
        break;
    }
    case LINK_MSG_NODE:
        if (!link_node_valid(&m->u.node.node)) return LINK_ERANGE;
        p[0] = m->u.node.ver;
        node_put(p + 1, &m->u.node.node);
        break;
    case LINK_MSG_CMDACK: p[0] = m->u.cmdack; break;
    case LINK_MSG_ACK:
        if (m->u.ack.id == ROBOT_NODE_NONE) return LINK_ERANGE; /* acknowledges a node */
        put16(p, m->u.ack.id);
        p[2] = m->u.ack.ver;
        break;
    case LINK_MSG_VALUE: {
        const LinkValue *v = &m->u.value;
        if (!link_value_key_valid(v->key)) return LINK_ERANGE;
        memset(p, 0, ROBOT_VALUE_KEY_MAX);
        memcpy(p, v->key, strlen(v->key));
        put32(p + ROBOT_VALUE_KEY_MAX, (uint32_t)v->value);
        break;
    }
    case LINK_MSG_COMMAND: {
        const RobotCommand *c = &m->u.command.cmd;
        if (!command_valid(c)) return LINK_ERANGE;
        p[0] = m->u.command.seq;
        p[1] = c->op;
        p[2] = c->dir;
        p[3] = c->side;
        p[4] = c->param;
        put16(p + 5, c->node);
        put16(p + 7, (uint16_t)c->value);
        break;
    }
    }
    return (int)(1 + n);
}

static int text_decode(const uint8_t *p, size_t n, LinkMsg *m)
{
    if (n > LINK_TEXT_MAX) return LINK_ELEN;
    for (size_t i = 0; i < n; i++) {
        if (p[i] == 0) return LINK_ERANGE;
        m->u.text.text[i] = (char)p[i];
    }
    m->u.text.text[n] = '\0';
    m->u.text.len = (uint8_t)n;
    return LINK_OK;
}

int link_body_decode(const uint8_t *body, size_t len, LinkMsg *m)
{
    if (len < 1) return LINK_ELEN;
    memset(m, 0, sizeof *m);
    m->type = body[0];
    const uint8_t *p = body + 1;
    size_t n = len - 1;
    if (m->type == LINK_MSG_TEXT) return text_decode(p, n, m);
    size_t want = payload_len(m->type);
    if (want == 0) return LINK_ETYPE;
    if (n != want) return LINK_ELEN;
    switch (m->type) {
    case LINK_MSG_STATUS: {
        LinkStatus *s = &m->u.status;
        s->flags = get16(p);
        s->txq = p[2];
        s->rxq = p[3];
        s->hbridge = p[4];
        s->temp = (int8_t)p[5];
        s->ai_status = p[6];
        s->ai_arg = get16(p + 7);
        s->ticks = get32(p + 9);
        break;
    }
    case LINK_MSG_POSE: {
        LinkPose *s = &m->u.pose;
        s->x = (int16_t)get16(p);
        s->y = (int16_t)get16(p + 2);
        s->heading = (int16_t)get16(p + 4);
        s->enc1 = (int16_t)get16(p + 6);
        s->enc2 = (int16_t)get16(p + 8);
        break;
    }
    case LINK_MSG_SENSORS: {
        LinkSensors *s = &m->u.sensors;
        memcpy(s->ir, p, 5);
        s->sonar = get16(p + 5);
        s->bumps = p[7];
        s->kinds = p[8];
        if (s->kinds & 0xC0u) return LINK_ERANGE;
        break;
    }
    case LINK_MSG_NODE:
        m->u.node.ver = p[0];
        node_get(p + 1, &m->u.node.node);
        if (!link_node_valid(&m->u.node.node)) return LINK_ERANGE;
        break;
    case LINK_MSG_CMDACK: m->u.cmdack = p[0]; break;
    case LINK_MSG_ACK:
        m->u.ack.id = get16(p);
        m->u.ack.ver = p[2];
        if (m->u.ack.id == ROBOT_NODE_NONE) return LINK_ERANGE;
        break;
    case LINK_MSG_VALUE: {
        /* the key: printable characters, then only padding */
        size_t k, klen = 0;
        while (klen < ROBOT_VALUE_KEY_MAX && p[klen] != 0u) klen++;
        for (k = klen; k < ROBOT_VALUE_KEY_MAX; k++)
            if (p[k] != 0u) return LINK_ERANGE;
        memcpy(m->u.value.key, p, klen);
        m->u.value.key[klen] = '\0';
        m->u.value.value = (int32_t)get32(p + ROBOT_VALUE_KEY_MAX);
        if (!link_value_key_valid(m->u.value.key)) return LINK_ERANGE;
        break;
    }
    case LINK_MSG_COMMAND: {
        RobotCommand *c = &m->u.command.cmd;
        m->u.command.seq = p[0];
        c->op = p[1];
        c->dir = p[2];
        c->side = p[3];
        c->param = p[4];
        c->node = get16(p + 5);
        c->value = (int16_t)get16(p + 7);
        if (!command_valid(c)) return LINK_ERANGE;
        break;
    }
    }
    return LINK_OK;
}

/* ------------------------------------------------------------------------ */
/* Framing                                                                   */

static bool is_special(uint8_t b) { return b == LINK_START || b == LINK_END || b == LINK_ESC; }

/* Append b stuffed; false if it does not fit. */
static bool stuff(uint8_t b, uint8_t *out, size_t cap, size_t *at)
{
    size_t need = is_special(b) ? 2u : 1u;
    if (cap - *at < need) return false;
    if (need == 2) {
        out[(*at)++] = LINK_ESC;
        out[(*at)++] = (uint8_t)(b ^ LINK_ESC_XOR);
    } else {
        out[(*at)++] = b;
    }
    return true;
}

size_t link_frame(const uint8_t *body, size_t len, uint8_t *out, size_t cap)
{
    size_t at = 0;
    if (cap < 2 || len + 2 > LINK_BODY_MAX) return 0;
    out[at++] = LINK_START;
    uint16_t crc = LINK_CRC_INIT;
    for (size_t i = 0; i < len; i++) {
        crc = link_crc16_update(crc, body[i]);
        if (!stuff(body[i], out, cap, &at)) return 0;
    }
    if (!stuff((uint8_t)(crc >> 8), out, cap, &at) || !stuff((uint8_t)(crc & 0xFFu), out, cap, &at))
        return 0;
    if (at >= cap) return 0;
    out[at++] = LINK_END;
    return at;
}

int link_encode(const LinkMsg *msg, uint8_t *out, size_t cap)
{
    uint8_t body[LINK_BODY_MAX];
    int n = link_body_encode(msg, body, sizeof body);
    if (n < 0) return n;
    size_t f = link_frame(body, (size_t)n, out, cap);
    return f ? (int)f : LINK_ESPACE;
}

/* ------------------------------------------------------------------------ */
/* Stream decoder                                                            */

enum { DEC_HUNT, DEC_IN, DEC_ESC };

void link_dec_init(LinkDecoder *d) { memset(d, 0, sizeof *d); }

size_t link_dec_body_len(const LinkDecoder *d) { return d->len >= 2 ? (size_t)d->len - 2 : 0; }

/* A frame in progress is given up: count it and hunt for the next start. */
static int dec_abort(LinkDecoder *d)
{
    d->stats.aborted++;
    d->lost = true;
    d->state = DEC_HUNT;
    d->len = 0;
    return LINK_DEC_ABORT;
}

static int dec_start(LinkDecoder *d)
{
    int rc = LINK_DEC_NONE;
    if (d->state != DEC_HUNT) rc = dec_abort(d);
    if (d->lost) d->stats.resyncs++;
    d->lost = false;
    d->state = DEC_IN;
    d->len = 0;
    return rc;
}

static int dec_end(LinkDecoder *d)
{
    if (d->state == DEC_ESC || d->len < 3) return dec_abort(d);
    d->state = DEC_HUNT;
    if (link_crc16(d->body, d->len) != 0) {
        d->stats.crc_errors++;
        d->len = 0;
        return LINK_DEC_CRC;
    }
    d->stats.frames++;
    return LINK_DEC_FRAME;
}

int link_dec_push(LinkDecoder *d, uint8_t b)
{
    d->stats.bytes++;
    if (b == LINK_START) return dec_start(d);
    if (d->state == DEC_HUNT) {
        /* After a good frame d->len still describes it; it is dropped only
         * now, when the caller has had its chance to read it. */
        d->len = 0;
        d->stats.garbage++;
        d->lost = true;
        return LINK_DEC_NONE;
    }
    if (b == LINK_END) return dec_end(d);
    if (d->state == DEC_ESC) {
        b = (uint8_t)(b ^ LINK_ESC_XOR);
        if (!is_special(b)) return dec_abort(d);
        d->state = DEC_IN;
    } else if (b == LINK_ESC) {
        d->state = DEC_ESC;
        return LINK_DEC_NONE;
    }
    if (d->len >= LINK_BODY_MAX) return dec_abort(d);
    d->body[d->len++] = b;
    return LINK_DEC_NONE;
}

/* ------------------------------------------------------------------------ */
/* UART framing                                                              */

size_t link_uart_encode(const uint8_t *pkt, size_t len, uint8_t *out)
{
    if (len < 1 || len > LINK_PACKET_MAX) return 0;
    out[0] = LINK_UART_SYNC;
    out[1] = (uint8_t)len;
    memcpy(out + 2, pkt, len);
    out[2 + len] = link_crc8(out + 1, len + 1);
    return len + 3;
}

void link_uart_init(LinkUart *u) { memset(u, 0, sizeof *u); }

static void uart_drop(LinkUart *u, size_t n)
{
    memmove(u->buf, u->buf + n, u->len - n);
    u->len = (uint8_t)(u->len - n);
}

void link_uart_put(LinkUart *u, uint8_t byte)
{
    /* A caller that forgot to pop can only lose the oldest byte. */
    if (u->len >= LINK_UART_FRAME_MAX) {
        uart_drop(u, 1);
        u->stats.garbage++;
    }
    u->buf[u->len++] = byte;
}

size_t link_uart_pop(LinkUart *u, uint8_t *pkt)
{
    for (;;) {
        size_t skip = 0;
        while (skip < u->len && u->buf[skip] != LINK_UART_SYNC) skip++;
        if (skip) {
            u->stats.garbage += (uint32_t)skip;
            uart_drop(u, skip);
        }
        if (u->len < 2) return 0;
        size_t n = u->buf[1];
        if (n < 1 || n > LINK_PACKET_MAX) {
            u->stats.errors++;
            uart_drop(u, 1);
            continue;
        }
        if (u->len < n + 3) return 0;
        if (link_crc8(u->buf + 1, n + 1) != u->buf[n + 2]) {
            /* Rescan from the byte after this false sync. */
            u->stats.errors++;
            uart_drop(u, 1);
            continue;
        }
        memcpy(pkt, u->buf + 2, n);
        uart_drop(u, n + 3);
        u->stats.packets++;
        return n;
    }
}

size_t link_uart_idle(LinkUart *u, uint8_t *pkt)
{
    while (u->len > 0) {
        size_t n = link_uart_pop(u, pkt);
        if (n > 0) return n;
        if (u->len == 0) break;
        /* The candidate at the front waits for bytes that are not coming. */
        uart_drop(u, 1);
        u->stats.errors++;
    }
    return 0;
}
