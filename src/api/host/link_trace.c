/*
 * link_trace.c - replay the endpoints' view of a radio conversation from
 * its packets (link_trace.h says why and what for).
 *
 * Per direction the trace keeps the receiver's packet rule state and two
 * decoders: one fed the bytes as received (what the endpoint saw), one fed
 * the bytes as sent (the truth, when the log has it).  The truth decoder
 * is fed first for each packet, so a message it yields is in the set of
 * sent messages before the received decoder can yield the same message
 * from the same packet.  The set holds 64-bit FNV-1a hashes of message
 * bodies in an open-addressing table; a false "was sent" needs a 64-bit
 * collision, so a nonzero corrupt_accepted is never a table artefact.
 *
 * Nodes are kept in a table indexed by id, each with the version last
 * received.  The codec refuses id ROBOT_NODE_NONE, so ROBOT_NODE_NONE
 * entries would do; the tables have one more (every uint16_t), so that no
 * id can ever index past them whatever the codec lets through.
 */
#include "api/host/link_trace.h"

#include <stdlib.h>
#include <string.h>

#define TRACE_IDS 65536u /* every uint16_t id */

typedef struct HashSet {
    uint64_t *slot;
    size_t cap, count;
} HashSet;

typedef struct Side {
    LinkDecoder dec, truth_dec;
    HashSet sent;
} Side;

struct LinkTrace {
    bool truth;
    LinkTraceFn fn;
    void *user;
    Side side[2];
    /* the robot's and the master's packet rules */
    int robot_last;   /* sequence the robot last read, -1 none */
    int pc_last;      /* sequence of the PC's previous packet, -1 none */
    bool waiting;     /* the master awaits an answer to pc_last */
    RobotNode *nodes; /* by id */
    uint8_t *ver;
    bool *have;
    LinkTraceStats stats;
};

static uint64_t fnv(const uint8_t *p, size_t n)
{
    uint64_t h = 0xCBF29CE484222325ull;
    for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * 0x100000001B3ull;
    return h ? h : 1; /* 0 marks an empty slot */
}

static bool set_has(const HashSet *s, uint64_t h)
{
    if (s->cap == 0) return false;
    for (size_t i = h & (s->cap - 1);; i = (i + 1) & (s->cap - 1)) {
        if (s->slot[i] == h) return true;
        if (s->slot[i] == 0) return false;
    }
}

static void set_add(HashSet *s, uint64_t h)
{
    if (set_has(s, h)) return;
    if (2 * (s->count + 1) > s->cap) {
        size_t ncap = s->cap ? 2 * s->cap : 1024;
        uint64_t *ns = calloc(ncap, sizeof *ns);
        if (ns == NULL) return; /* then at worst a message counts as corrupt */
        for (size_t i = 0; i < s->cap; i++) {
            if (s->slot[i] == 0) continue;
            size_t j = s->slot[i] & (ncap - 1);
            while (ns[j]) j = (j + 1) & (ncap - 1);
            ns[j] = s->slot[i];
        }
        free(s->slot);
        s->slot = ns;
        s->cap = ncap;
    }
    size_t j = h & (s->cap - 1);
    while (s->slot[j]) j = (j + 1) & (s->cap - 1);
    s->slot[j] = h;
    s->count++;
}

LinkTrace *link_trace_new(bool truth, LinkTraceFn fn, void *user)
{
    LinkTrace *t = calloc(1, sizeof *t);
    if (t == NULL) return NULL;
    t->nodes = calloc(TRACE_IDS, sizeof *t->nodes);
    t->ver = calloc(TRACE_IDS, 1);
    t->have = calloc(TRACE_IDS, sizeof *t->have);
    if (!t->nodes || !t->ver || !t->have) {
        link_trace_free(t);
        return NULL;
    }
    t->truth = truth;
    t->stats.truth = truth;
    t->fn = fn;
    t->user = user;
    t->robot_last = t->pc_last = -1;
    for (int d = 0; d < 2; d++) {
        link_dec_init(&t->side[d].dec);
        link_dec_init(&t->side[d].truth_dec);
    }
    return t;
}

void link_trace_free(LinkTrace *t)
{
    if (t == NULL) return;
    for (int d = 0; d < 2; d++) free(t->side[d].sent.slot);
    free(t->nodes);
    free(t->ver);
    free(t->have);
    free(t);
}

const LinkTraceStats *link_trace_stats(const LinkTrace *t) { return &t->stats; }

static void on_message(LinkTrace *t, uint32_t time, int dir, const LinkMsg *m, size_t body_len)
{
    LinkTraceDirStats *ds = dir == RADIO_LOG_TO_ROBOT ? &t->stats.to_robot : &t->stats.to_pc;
    ds->messages++;
    ds->by_type[m->type & 7u]++;
    bool repeat = false;
    if (m->type == LINK_MSG_NODE && dir == RADIO_LOG_TO_PC) {
        const RobotNode *n = &m->u.node.node;
        repeat = t->have[n->id] && t->ver[n->id] == m->u.node.ver &&
                 memcmp(&t->nodes[n->id], n, sizeof *n) == 0;
        if (repeat) t->stats.node_repeats++;
        t->nodes[n->id] = *n;
        t->ver[n->id] = m->u.node.ver;
        t->have[n->id] = true;
    }
    if (dir == RADIO_LOG_TO_PC && !repeat) t->stats.goodput_bytes += body_len;
    if (t->fn) t->fn(t->user, time, dir, m);
}

static void feed(LinkTrace *t, const RadioLogRecord *rec)
{
    Side *s = &t->side[rec->dir];
    LinkTraceDirStats *ds = rec->dir == RADIO_LOG_TO_ROBOT ? &t->stats.to_robot : &t->stats.to_pc;
    if (t->truth) {
        for (int i = 1; i < rec->len; i++) {
            if (link_dec_push(&s->truth_dec, rec->sent[i]) == LINK_DEC_FRAME)
                set_add(&s->sent, fnv(s->truth_dec.body, link_dec_body_len(&s->truth_dec)));
        }
    }
    for (int i = 1; i < rec->len; i++) {
        if (link_dec_push(&s->dec, rec->data[i]) != LINK_DEC_FRAME) continue;
        size_t n = link_dec_body_len(&s->dec);
        LinkMsg m;
        if (link_body_decode(s->dec.body, n, &m) != LINK_OK) {
            ds->bad_messages++;
            continue;
        }
        if (t->truth && !set_has(&s->sent, fnv(s->dec.body, n))) t->stats.corrupt_accepted++;
        on_message(t, rec->t_ms, rec->dir, &m, n);
    }
    ds->dec = s->dec.stats;
}

void link_trace_record(LinkTrace *t, const RadioLogRecord *rec)
{
    LinkTraceStats *st = &t->stats;
    LinkTraceDirStats *ds = rec->dir == RADIO_LOG_TO_ROBOT ? &st->to_robot : &st->to_pc;
    if (st->records++ == 0) st->first_t = rec->t_ms;
    st->last_t = rec->t_ms;
    ds->packets++;
    if (rec->flags & RADIO_LOG_CORRUPTED) ds->corrupted++;
    int seq = link_hdr_seq(rec->data[0]);
    if (rec->dir == RADIO_LOG_TO_ROBOT) {
        /* The master's own record of what it sent: retransmission or new. */
        int sent_seq = link_hdr_seq(rec->sent[0]);
        if (sent_seq >= 0 && sent_seq == t->pc_last) st->retransmissions++;
        t->pc_last = sent_seq;
        t->waiting = true;
    }
    if (rec->flags & RADIO_LOG_LOST) {
        ds->lost++;
        return;
    }
    ds->bytes += rec->len;
    if (seq < 0) {
        ds->bad_headers++;
        return;
    }
    bool read;
    if (rec->dir == RADIO_LOG_TO_ROBOT) {
        read = seq != t->robot_last;
        t->robot_last = seq;
    } else {
        read = t->waiting && seq == t->pc_last;
        if (read) t->waiting = false;
    }
    if (!read) {
        ds->ignored++;
        return;
    }
    ds->read++;
    feed(t, rec);
}

size_t link_trace_graph(const LinkTrace *t, RobotNode *out, size_t cap)
{
    size_t n = 0;
    for (uint32_t id = 0; id < ROBOT_NODE_NONE; id++) {
        if (!t->have[id]) continue;
        if (n < cap) out[n] = t->nodes[id];
        n++;
    }
    return n;
}
