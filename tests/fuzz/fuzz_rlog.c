/*
 * fuzz_rlog.c - libFuzzer target for botmon's own input: the radio log
 * container (radio_log.c's reader) and the trace that follows the
 * conversation in it (link_trace.c).
 *
 * The input is read as a radio log.  Every record the reader hands out
 * must be one the writer could have written (length, direction, flags,
 * time order), an error must be one message naming the offset, and each
 * record goes into a trace (a "sim " note makes it a truth trace), whose
 * messages must be valid and whose graph must hold valid nodes.  A log
 * the reader accepts to its end must be exactly what the writer makes of
 * its note and records, byte for byte: the format has one spelling, so a
 * reader that accepts anything else is lenient somewhere.
 *
 * Every CRC guards the fields behind it, so a mutation almost never gets
 * past one; each input is therefore read twice, as it is and with every
 * CRC it has recomputed (walking the layout as far as it goes), so that
 * the checks behind the CRCs and the trace see mutated contents too.  The
 * record CRCs are not enough: the packets inside carry frames with their
 * own CRC-16, so the input is read a third way, as a recipe for a log
 * built from scratch: message bodies (hostile contents) framed with good
 * CRCs (link_frame), cut into packets with valid headers, in records with
 * good CRCs, written by the writer; that log is then read like any other,
 * so the trace and the codec's checks behind every CRC see hostile
 * values (a node with id 0xFFFF overflowed botmon's tables this way).
 * Built with libFuzzer by `make fuzz`, replayed over tests/corpus/rlog/ by
 * `make test`.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/link_trace.h"
#include "api/host/radio_log.h"
#include "api/link/link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void on_msg(void *user, uint32_t t, int dir, const LinkMsg *m)
{
    (void)t;
    if (dir != RADIO_LOG_TO_ROBOT && dir != RADIO_LOG_TO_PC) abort();
    uint8_t frame[LINK_FRAME_MAX];
    if (link_encode(m, frame, sizeof frame) <= 0) abort(); /* what was accepted must be valid */
    (*(unsigned *)user)++;
}

static void put_crc(uint8_t *p, size_t n)
{
    uint16_t c = link_crc16(p, n);
    p[n] = (uint8_t)(c >> 8);
    p[n + 1] = (uint8_t)c;
}

/* Recompute the CRC of the header and of each record, as far as the
 * layout can be followed. */
static void repair(uint8_t *d, size_t size)
{
    if (size < 12) return;
    size_t note = (size_t)(d[10] | (d[11] << 8)), at = 12 + note;
    if (at + 2 > size) return;
    put_crc(d, at);
    at += 2;
    while (at < size) {
        size_t n;
        if (d[at] == 'P' && at + 8 <= size)
            n = 8u + (size_t)d[at + 7] * ((d[at + 6] & RADIO_LOG_CORRUPTED) ? 2u : 1u);
        else if (d[at] == 'E')
            n = 5;
        else
            return;
        if (at + n + 2 > size) return;
        put_crc(d + at, n);
        at += n + 2;
    }
}

static void read_log(const uint8_t *data, size_t size)
{
    static const uint8_t none[1];
    FILE *in = fmemopen((void *)(size ? data : none), size ? size : 1, "rb");
    if (in == NULL) abort();
    if (size == 0) fgetc(in); /* an empty stream: fmemopen needs a byte */
    char err[512];
    RadioLogReader rd;
    if (radio_log_open(&rd, in, "fuzz", err, sizeof err) != 0) {
        if (strncmp(err, "fuzz: offset ", 13) != 0) abort();
        fclose(in);
        return;
    }
    unsigned msgs = 0;
    LinkTrace *tr = link_trace_new(strncmp(rd.note, "sim ", 4) == 0, on_msg, &msgs);
    if (tr == NULL) abort();
    /* the records, kept for writing them again */
    static RadioLogRecord recs[4096];
    size_t n = 0;
    RadioLogRecord rec;
    int rc;
    uint32_t last = 0;
    while ((rc = radio_log_read(&rd, &rec, err, sizeof err)) == 1) {
        if (rec.len < 1 || rec.len > LINK_PACKET_MAX || rec.dir > RADIO_LOG_TO_PC) abort();
        if ((rec.flags & ~(RADIO_LOG_LOST | RADIO_LOG_CORRUPTED)) || rec.flags == (RADIO_LOG_LOST | RADIO_LOG_CORRUPTED)) abort();
        if (n > 0 && rec.t_ms < last) abort();
        if (!(rec.flags & RADIO_LOG_CORRUPTED) && memcmp(rec.data, rec.sent, rec.len) != 0) abort();
        last = rec.t_ms;
        link_trace_record(tr, &rec);
        if (n < sizeof recs / sizeof recs[0]) recs[n] = rec;
        n++;
    }
    if (rc < 0 && strncmp(err, "fuzz: offset ", 13) != 0) abort();
    if (rc == 0 && radio_log_read(&rd, &rec, err, sizeof err) != 0) abort(); /* ended stays ended */

    const LinkTraceStats *s = link_trace_stats(tr);
    if (s->records != n) abort();
    if (s->to_pc.messages + s->to_robot.messages < msgs) abort();
    size_t g = link_trace_graph(tr, NULL, 0);
    RobotNode *nodes = malloc((g ? g : 1) * sizeof *nodes);
    if (nodes == NULL) abort();
    if (link_trace_graph(tr, nodes, g) != g) abort();
    for (size_t i = 0; i < g; i++) {
        if (!link_node_valid(&nodes[i])) abort();
        if (i > 0 && nodes[i].id <= nodes[i - 1].id) abort(); /* sorted, one per id */
    }
    free(nodes);
    link_trace_free(tr);

    if (rc == 0 && n <= sizeof recs / sizeof recs[0]) {
        char *buf = NULL;
        size_t len = 0;
        FILE *out = open_memstream(&buf, &len);
        if (out == NULL) abort();
        RadioLogWriter w;
        if (radio_log_start(&w, out, rd.note) != 0) abort();
        for (size_t i = 0; i < n; i++)
            if (radio_log_write(&w, &recs[i]) != 0) abort();
        if (radio_log_finish(&w) != 0) abort();
        fclose(out);
        if (len != size || memcmp(buf, data, size) != 0) abort();
        free(buf);
    }
    fclose(in);
}

/* A log built from the input: each chunk is a direction byte, a length
 * byte and a message body, framed and packetised correctly. */
static void built_log(const uint8_t *data, size_t size)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&buf, &len);
    if (out == NULL) abort();
    RadioLogWriter w;
    if (radio_log_start(&w, out, "sim fuzz") != 0) abort();
    RadioLogRecord rec;
    memset(&rec, 0, sizeof rec);
    uint8_t stream[LINK_FRAME_MAX];
    unsigned seq = 0;
    for (size_t i = 0; i + 2 <= size;) {
        uint8_t dir = data[i] & 1u;
        size_t n = data[i + 1] % (LINK_BODY_MAX - 1) + 1;
        i += 2;
        if (n > size - i) n = size - i;
        if (n == 0) break;
        size_t fl = link_frame(data + i, n, stream, sizeof stream);
        i += n;
        for (size_t at = 0; at < fl; at += LINK_PACKET_DATA) {
            size_t part = fl - at < LINK_PACKET_DATA ? fl - at : LINK_PACKET_DATA;
            rec.dir = dir;
            rec.len = (uint8_t)(part + 1);
            rec.data[0] = LINK_HDR(seq);
            seq++;
            memcpy(rec.data + 1, stream + at, part);
            memcpy(rec.sent, rec.data, rec.len);
            rec.t_ms += 5;
            if (radio_log_write(&w, &rec) != 0) abort();
        }
    }
    if (radio_log_finish(&w) != 0) abort();
    fclose(out);
    read_log((const uint8_t *)buf, len);
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    read_log(data, size);
    built_log(data, size);
    uint8_t *copy = malloc(size ? size : 1);
    if (copy == NULL) abort();
    memcpy(copy, data, size);
    repair(copy, size);
    if (size > 0 && memcmp(copy, data, size) != 0) read_log(copy, size);
    free(copy);
    return 0;
}
