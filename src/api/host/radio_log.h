/*
 * radio_log.h - the radio log: every packet on the air, both directions,
 * with time stamps, in a small checked binary container.
 *
 * botsim --radio-log writes it (src/sim/run/radio.c), botmon reads it, a live
 * botmon can record one.  Each record is one packet transmission:
 *
 *   a time in ms, stamped as the master experienced the packet: a PC
 *   packet when the PC sent it, a robot packet when it reached the PC (a
 *   lost robot packet when the robot sent it).  Records are therefore in
 *   the order of the master's own events, and a reader that applies the
 *   master's rules to them in order reaches the master's decisions;
 *   its direction; whether the channel lost or corrupted it;
 *   its bytes AS RECEIVED by the other side's radio module, because that
 *   is what the receiving endpoint acted on: feeding these bytes to the
 *   same decoder reproduces exactly what the live master saw.  A lost
 *   packet was received by nobody, so it carries its bytes as sent.  A
 *   corrupted packet carries both: as received, then as sent, so that a
 *   reader can count corrupted messages and check that none was accepted.
 *
 * Layout (docs/protocol.md has the table), all integers little-endian
 * except the CRCs, which are sent high byte first as on the link:
 *
 *   header  "NAVBOTRL"  version(2)=1  note_len(2)  note[note_len]  crc16(2)
 *   record  'P' t_ms(4) dir(1) flags(1) len(1) data[len] [sent[len]] crc16(2)
 *   end     'E' count(4) crc16(2)                 (nothing may follow)
 *
 * Every CRC-16 (link_crc16) covers its header or record from its first
 * byte.  A reader refuses a file whose magic, version, CRC or field values
 * are wrong, whose time stamps go backwards, or which ends without the end
 * record (a truncated file), naming the file and the byte offset.
 */
#ifndef RADIO_LOG_H
#define RADIO_LOG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "api/host/outfile.h"
#include "api/link/link.h"

#define RADIO_LOG_VERSION 1
#define RADIO_LOG_NOTE_MAX 1024

#define RADIO_LOG_TO_ROBOT 0 /* sent by the PC's module */
#define RADIO_LOG_TO_PC 1    /* sent by the robot's module */

#define RADIO_LOG_LOST 0x01u      /* nobody received it: data is as sent */
#define RADIO_LOG_CORRUPTED 0x02u /* data as received, then the bytes as sent */

typedef struct RadioLogRecord {
    uint32_t t_ms;
    uint8_t dir;   /* RADIO_LOG_TO_* */
    uint8_t flags; /* RLOG_* */
    uint8_t len;   /* 1..LINK_PACKET_MAX */
    uint8_t data[LINK_PACKET_MAX];
    uint8_t sent[LINK_PACKET_MAX]; /* valid when RADIO_LOG_CORRUPTED; else equal to data */
} RadioLogRecord;

typedef struct RadioLogWriter {
    FILE *f;
    OutFile *out;       /* radio_log_create's output (outfile.h), or NULL */
    uint32_t count;
    uint32_t last_t;
    bool failed;
} RadioLogWriter;

/* Start a log on an open stream (not closed by radio_log_finish). */
int radio_log_start(RadioLogWriter *w, FILE *f, const char *note);

/* Start a log in file `path` through the one output writer (outfile.h:
 * "-" is stdout; a file is written into a unique temporary renamed at
 * radio_log_close, so a reader never sees half a log under the real name). */
int radio_log_create(RadioLogWriter *w, const char *path, const char *note, char *err, size_t errlen);

/* Append a record.  Time stamps must not go backwards. */
int radio_log_write(RadioLogWriter *w, const RadioLogRecord *rec);

/* Write the end record and flush (radio_log_start streams). */
int radio_log_finish(RadioLogWriter *w);

/* radio_log_finish, close and rename (radio_log_create files).  Returns 0, or -1
 * with a message (the temporary file is then removed). */
int radio_log_close(RadioLogWriter *w, char *err, size_t errlen);

/* Give up: close and remove the temporary file. */
void radio_log_abandon(RadioLogWriter *w);

/* radio_log_finish, then hand over the output uncommitted (NULL if it
 * failed: then it is discarded, with a message), for the caller to commit
 * with its other outputs (outfile_commit). */
OutFile *radio_log_end(RadioLogWriter *w, char *err, size_t errlen);

typedef struct RadioLogReader {
    FILE *f;
    char name[256];
    uint64_t offset;   /* bytes consumed so far */
    uint32_t count;    /* records read */
    uint32_t last_t;
    bool ended;
    char note[RADIO_LOG_NOTE_MAX + 1];
} RadioLogReader;

/* Read and check the header.  Returns 0, or -1 with "NAME: message". */
int radio_log_open(RadioLogReader *r, FILE *f, const char *name, char *err, size_t errlen);

/* The next record: 1, 0 after a valid end record (with nothing after it),
 * or -1 with "NAME: offset N: message". */
int radio_log_read(RadioLogReader *r, RadioLogRecord *rec, char *err, size_t errlen);

#endif
