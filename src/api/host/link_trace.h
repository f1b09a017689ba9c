/*
 * link_trace.h - follow a radio conversation from its packets, as botmon
 * does for a recorded log or for its own live session.
 *
 * A trace is fed radio log records in time order.  It applies the same
 * rules the endpoints apply (link.h): the robot reads a PC packet whose
 * sequence number differs from the last one it answered, the master reads
 * the robot packet that answers its outstanding sequence number, and each
 * side's bytes go through a stream decoder.  So the messages a trace hands
 * out are exactly the ones the live endpoints acted on, and the graph it
 * rebuilds from node messages (latest version of each id wins) is the
 * master's.
 *
 * When the log says what was sent as well as what was received (logs of
 * the simulated radio), the trace also decodes the sent bytes alongside
 * and counts every accepted message that was never sent: a corrupted
 * message that got past the CRC.  That count must be zero.
 */
#ifndef LINK_TRACE_H
#define LINK_TRACE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "api/host/radio_log.h"
#include "api/link/link.h"

typedef struct LinkTraceDirStats {
    uint32_t packets;       /* records */
    uint32_t bytes;         /* data bytes of packets not lost */
    uint32_t lost;
    uint32_t corrupted;     /* records marked corrupted by the channel */
    uint32_t read;          /* packets whose data the receiver read */
    uint32_t ignored;       /* not read: repeats (PC side) or stale answers */
    uint32_t bad_headers;
    uint32_t messages;      /* good messages */
    uint32_t bad_messages;  /* good CRC, but bad type/length/range */
    uint32_t by_type[8];    /* messages per type, index LINK_MSG_* & 7 */
    LinkDecStats dec;       /* the decoder's counters (CRC errors, resyncs) */
} LinkTraceDirStats;

typedef struct LinkTraceStats {
    LinkTraceDirStats to_robot, to_pc;
    uint32_t retransmissions;   /* PC packets repeating the previous sequence */
    uint32_t node_repeats;      /* node versions received again (robot resends) */
    uint32_t corrupt_accepted;  /* accepted messages never sent (needs truth) */
    bool truth;                 /* the log carried sent bytes for corruption */
    uint64_t goodput_bytes;     /* message bytes robot->PC, node repeats excluded */
    uint32_t first_t, last_t;
    uint32_t records;
} LinkTraceStats;

/* dir is RADIO_LOG_TO_ROBOT for messages the PC sent, RADIO_LOG_TO_PC for the robot's. */
typedef void (*LinkTraceFn)(void *user, uint32_t t_ms, int dir, const LinkMsg *msg);

typedef struct LinkTrace LinkTrace;

/* `truth`: the records' sent bytes are the truth (simulated radio logs). */
LinkTrace *link_trace_new(bool truth, LinkTraceFn fn, void *user);
void link_trace_free(LinkTrace *t);

void link_trace_record(LinkTrace *t, const RadioLogRecord *rec);

const LinkTraceStats *link_trace_stats(const LinkTrace *t);

/* The rebuilt graph, sorted by id, into `out` (room for `cap`); returns
 * the number of nodes (which may exceed cap: then only cap are written). */
size_t link_trace_graph(const LinkTrace *t, RobotNode *out, size_t cap);

#endif
