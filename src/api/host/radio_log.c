/*
 * radio_log.c - write and strictly read the radio log container
 * (radio_log.h has the layout and the reasons for it).
 *
 * The reader is written for hostile input: it reads each field through
 * one helper that knows how many bytes it wanted and how many came, checks
 * every CRC before it believes a record, and reports the byte offset of
 * whatever it refuses.  The CRC is the link's own CRC-16, so there is one
 * checksum in the project, with one set of test vectors.
 */

#include "api/host/radio_log.h"

#include <errno.h>
#include <stdarg.h>
#include <string.h>

static const char MAGIC[8] = {'N', 'A', 'V', 'B', 'O', 'T', 'R', 'L'};

/* ------------------------------------------------------------------------ */
/* Writing                                                                   */

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *p, uint32_t v)
{
    put16(p, (uint16_t)v);
    put16(p + 2, (uint16_t)(v >> 16));
}

/* Write buf and its CRC. */
static int emit(RadioLogWriter *w, const uint8_t *buf, size_t n)
{
    uint16_t crc = link_crc16(buf, n);
    uint8_t c[2] = {(uint8_t)(crc >> 8), (uint8_t)crc};
    if (w->failed || fwrite(buf, 1, n, w->f) != n || fwrite(c, 1, 2, w->f) != 2) {
        w->failed = true;
        return -1;
    }
    return 0;
}

int radio_log_start(RadioLogWriter *w, FILE *f, const char *note)
{
    memset(w, 0, sizeof *w);
    w->f = f;
    size_t n = note ? strlen(note) : 0;
    if (n > RADIO_LOG_NOTE_MAX) n = RADIO_LOG_NOTE_MAX;
    uint8_t buf[12 + RADIO_LOG_NOTE_MAX];
    memcpy(buf, MAGIC, 8);
    put16(buf + 8, RADIO_LOG_VERSION);
    put16(buf + 10, (uint16_t)n);
    if (n) memcpy(buf + 12, note, n);
    return emit(w, buf, 12 + n);
}

int radio_log_create(RadioLogWriter *w, const char *path, const char *note, char *err, size_t errlen)
{
    OutFile *out = outfile_open(path, err, errlen);
    if (out == NULL) return -1;
    int rc = radio_log_start(w, outfile_stream(out), note);
    w->out = out;
    if (rc != 0) {
        snprintf(err, errlen, "%s: write failed", path);
        radio_log_abandon(w);
    }
    return rc;
}

int radio_log_write(RadioLogWriter *w, const RadioLogRecord *rec)
{
    if (rec->len < 1 || rec->len > LINK_PACKET_MAX || rec->dir > RADIO_LOG_TO_PC ||
        (rec->flags & ~(RADIO_LOG_LOST | RADIO_LOG_CORRUPTED)) ||
        (rec->flags & (RADIO_LOG_LOST | RADIO_LOG_CORRUPTED)) == (RADIO_LOG_LOST | RADIO_LOG_CORRUPTED) ||
        (w->count > 0 && rec->t_ms < w->last_t))
        return -1;
    uint8_t buf[8 + 2 * LINK_PACKET_MAX];
    buf[0] = 'P';
    put32(buf + 1, rec->t_ms);
    buf[5] = rec->dir;
    buf[6] = rec->flags;
    buf[7] = rec->len;
    memcpy(buf + 8, rec->data, rec->len);
    size_t n = 8u + rec->len;
    if (rec->flags & RADIO_LOG_CORRUPTED) {
        memcpy(buf + n, rec->sent, rec->len);
        n += rec->len;
    }
    if (emit(w, buf, n) != 0) return -1;
    w->count++;
    w->last_t = rec->t_ms;
    return 0;
}

int radio_log_finish(RadioLogWriter *w)
{
    uint8_t buf[5];
    buf[0] = 'E';
    put32(buf + 1, w->count);
    if (emit(w, buf, 5) != 0 || fflush(w->f) != 0) {
        w->failed = true;
        return -1;
    }
    return 0;
}

OutFile *radio_log_end(RadioLogWriter *w, char *err, size_t errlen)
{
    OutFile *out = w->out;
    w->out = NULL;
    int rc = out ? radio_log_finish(w) : 0;
    w->f = NULL;
    if (rc != 0) {
        snprintf(err, errlen, "%s: write failed", outfile_name(out));
        outfile_discard(out);
        return NULL;
    }
    return out;
}

int radio_log_close(RadioLogWriter *w, char *err, size_t errlen)
{
    if (w->out == NULL) return radio_log_finish(w);
    OutFile *out = radio_log_end(w, err, errlen);
    return out ? outfile_close(out, err, errlen) : -1;
}

void radio_log_abandon(RadioLogWriter *w)
{
    outfile_discard(w->out);
    w->out = NULL;
    w->f = NULL;
}

/* ------------------------------------------------------------------------ */
/* Reading                                                                   */

/* The offset named is where the fault is: the field or record that is
 * wrong, or for a truncation the end of what there was.  (Not merely how
 * far the reader got: it reads a whole header before it checks the
 * magic.) */
static int rfail_at(RadioLogReader *r, uint64_t at, char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
static int rfail_at(RadioLogReader *r, uint64_t at, char *err, size_t errlen, const char *fmt, ...)
{
    char msg[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(err, errlen, "%s: offset %llu: %s", r->name, (unsigned long long)at, msg);
    return -1;
}
#define rfail(r, err, errlen, ...) rfail_at((r), (r)->offset, (err), (errlen), __VA_ARGS__)

/* Read exactly n bytes; 1 if all came, 0 if none (clean end), -1 short. */
static int take(RadioLogReader *r, uint8_t *buf, size_t n)
{
    size_t got = fread(buf, 1, n, r->f);
    r->offset += got;
    if (got == n) return 1;
    return got == 0 ? 0 : -1;
}

static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static uint32_t get32(const uint8_t *p) { return get16(p) | ((uint32_t)get16(p + 2) << 16); }

static bool crc_ok(const uint8_t *buf, size_t n, const uint8_t *c)
{
    uint16_t crc = link_crc16(buf, n);
    return c[0] == (uint8_t)(crc >> 8) && c[1] == (uint8_t)crc;
}

int radio_log_open(RadioLogReader *r, FILE *f, const char *name, char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    r->f = f;
    snprintf(r->name, sizeof r->name, "%s", name);
    uint8_t buf[12 + RADIO_LOG_NOTE_MAX + 2];
    int rc = take(r, buf, 12);
    if (rc == 0) return rfail(r, err, errlen, "empty file, not a radio log");
    if (r->offset < 8 || memcmp(buf, MAGIC, 8) != 0)
        return rfail_at(r, 0, err, errlen, "not a radio log (no NAVBOTRL header)");
    if (rc < 0) return rfail(r, err, errlen, "truncated header");
    if (get16(buf + 8) != RADIO_LOG_VERSION)
        return rfail_at(r, 8, err, errlen, "radio log version %u, this reader knows %d", get16(buf + 8),
                        RADIO_LOG_VERSION);
    size_t n = get16(buf + 10);
    if (n > RADIO_LOG_NOTE_MAX) return rfail_at(r, 10, err, errlen, "header note of %zu bytes is too long", n);
    if (take(r, buf + 12, n + 2) != 1) return rfail(r, err, errlen, "truncated header");
    if (!crc_ok(buf, 12 + n, buf + 12 + n)) return rfail_at(r, 12 + n, err, errlen, "header CRC error");
    /* the note is text (the writer takes a C string): a NUL in it would
     * cut it short unseen, and a "sim ..." note decides how it is read */
    const uint8_t *nul = memchr(buf + 12, 0, n);
    if (nul != NULL) return rfail_at(r, (uint64_t)(nul - buf), err, errlen, "header note has a NUL byte");
    memcpy(r->note, buf + 12, n);
    r->note[n] = '\0';
    return 0;
}

static int read_packet(RadioLogReader *r, RadioLogRecord *rec, uint8_t *buf, char *err, size_t errlen)
{
    uint64_t at = r->offset - 1;
    if (take(r, buf + 1, 7) != 1) return rfail(r, err, errlen, "truncated record %u", r->count + 1);
    rec->t_ms = get32(buf + 1);
    rec->dir = buf[5];
    rec->flags = buf[6];
    rec->len = buf[7];
    if (rec->len < 1 || rec->len > LINK_PACKET_MAX)
        return rfail_at(r, at + 7, err, errlen, "record %u: packet length %u (1..%d)", r->count + 1, rec->len,
                     LINK_PACKET_MAX);
    size_t n = rec->len, body = (rec->flags & RADIO_LOG_CORRUPTED) ? 2 * n : n;
    if (take(r, buf + 8, body + 2) != 1) return rfail(r, err, errlen, "truncated record %u", r->count + 1);
    if (!crc_ok(buf, 8 + body, buf + 8 + body))
        return rfail_at(r, at, err, errlen, "record %u: CRC error (corrupt file)", r->count + 1);
    if (rec->dir > RADIO_LOG_TO_PC)
        return rfail_at(r, at + 5, err, errlen, "record %u: bad direction %u", r->count + 1, rec->dir);
    if ((rec->flags & ~(RADIO_LOG_LOST | RADIO_LOG_CORRUPTED)) ||
        rec->flags == (RADIO_LOG_LOST | RADIO_LOG_CORRUPTED))
        return rfail_at(r, at + 6, err, errlen, "record %u: bad flags 0x%02x", r->count + 1, rec->flags);
    if (r->count > 0 && rec->t_ms < r->last_t)
        return rfail_at(r, at + 1, err, errlen, "record %u: time goes backwards (%lu after %lu)", r->count + 1,
                        (unsigned long)rec->t_ms, (unsigned long)r->last_t);
    memcpy(rec->data, buf + 8, n);
    memcpy(rec->sent, (rec->flags & RADIO_LOG_CORRUPTED) ? buf + 8 + n : buf + 8, n);
    r->count++;
    r->last_t = rec->t_ms;
    return 1;
}

int radio_log_read(RadioLogReader *r, RadioLogRecord *rec, char *err, size_t errlen)
{
    uint8_t buf[8 + 2 * LINK_PACKET_MAX + 2];
    if (r->ended) return 0;
    int rc = take(r, buf, 1);
    if (rc == 0)
        return rfail(r, err, errlen, "truncated: no end record after %u records", r->count);
    uint64_t at = r->offset - 1;
    if (buf[0] == 'P') return read_packet(r, rec, buf, err, errlen);
    if (buf[0] != 'E') return rfail_at(r, at, err, errlen, "bad record kind 0x%02x (corrupt file)", buf[0]);
    if (take(r, buf + 1, 6) != 1) return rfail(r, err, errlen, "truncated end record");
    if (!crc_ok(buf, 5, buf + 5)) return rfail_at(r, at, err, errlen, "end record CRC error");
    if (get32(buf + 1) != r->count)
        return rfail_at(r, at + 1, err, errlen, "end record counts %lu records, file has %u",
                        (unsigned long)get32(buf + 1), r->count);
    uint8_t extra;
    if (take(r, &extra, 1) != 0) return rfail_at(r, at + 7, err, errlen, "data after the end record");
    if (ferror(r->f)) return rfail(r, err, errlen, "read error");
    r->ended = true;
    return 0;
}
