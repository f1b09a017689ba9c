/* The radio log container (src/api/host/radio_log.c): records round-trip
 * exactly; a file cut at ANY byte and a file with ANY single bit flipped
 * are refused with a message naming the file, never read as valid. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/radio_log.h"

#define NREC 40

static size_t make_log(uint8_t *buf, size_t cap, RadioLogRecord *recs)
{
    FILE *f = fmemopen(buf, cap, "wb");
    assert_non_null(f);
    RadioLogWriter w;
    assert_int_equal(radio_log_start(&w, f, "sim test note"), 0);
    for (int i = 0; i < NREC; i++) {
        RadioLogRecord *r = &recs[i];
        memset(r, 0, sizeof *r);
        r->t_ms = (uint32_t)(i * 37);
        r->dir = (uint8_t)(i & 1);
        r->flags = i % 5 == 0 ? RADIO_LOG_LOST : i % 7 == 0 ? RADIO_LOG_CORRUPTED : 0;
        r->len = (uint8_t)(1 + (i * 13) % LINK_PACKET_MAX);
        for (int j = 0; j < r->len; j++) r->data[j] = r->sent[j] = (uint8_t)(i * 31 + j);
        if (r->flags & RADIO_LOG_CORRUPTED) r->data[0] ^= 0x55;
        assert_int_equal(radio_log_write(&w, r), 0);
    }
    assert_int_equal(radio_log_finish(&w), 0);
    long n = ftell(f);
    fclose(f);
    return (size_t)n;
}

/* Read a whole log: 0 if it was valid, -1 with err if refused. */
static int read_all(const uint8_t *buf, size_t n, RadioLogRecord *out, int *count, char *err, size_t errlen)
{
    FILE *f = n ? fmemopen((void *)buf, n, "rb") : fopen("/dev/null", "rb");
    assert_non_null(f);
    RadioLogReader r;
    int rc = radio_log_open(&r, f, "t.rlog", err, errlen);
    *count = 0;
    if (rc == 0) {
        RadioLogRecord rec;
        while ((rc = radio_log_read(&r, &rec, err, errlen)) == 1)
            if (*count < NREC) out[(*count)++] = rec;
        if (rc == 0 && strcmp(r.note, "sim test note") != 0) rc = -2;
    }
    fclose(f);
    return rc;
}

static void test_round_trip(void **state)
{
    (void)state;
    static uint8_t buf[8192];
    RadioLogRecord recs[NREC], back[NREC];
    size_t n = make_log(buf, sizeof buf, recs);
    int count;
    char err[256];
    if (read_all(buf, n, back, &count, err, sizeof err) != 0) fail_msg("%s", err);
    assert_int_equal(count, NREC);
    for (int i = 0; i < NREC; i++) {
        assert_int_equal(back[i].t_ms, recs[i].t_ms);
        assert_int_equal(back[i].dir, recs[i].dir);
        assert_int_equal(back[i].flags, recs[i].flags);
        assert_int_equal(back[i].len, recs[i].len);
        assert_memory_equal(back[i].data, recs[i].data, recs[i].len);
        assert_memory_equal(back[i].sent, recs[i].sent, recs[i].len);
    }
}

static void test_writer_refuses_bad_records(void **state)
{
    (void)state;
    uint8_t buf[512];
    FILE *f = fmemopen(buf, sizeof buf, "wb");
    RadioLogWriter w;
    radio_log_start(&w, f, NULL);
    RadioLogRecord r;
    memset(&r, 0, sizeof r);
    r.len = 0;
    assert_int_equal(radio_log_write(&w, &r), -1);
    r.len = 33;
    assert_int_equal(radio_log_write(&w, &r), -1);
    r.len = 1;
    r.dir = 2;
    assert_int_equal(radio_log_write(&w, &r), -1);
    r.dir = 0;
    r.flags = RADIO_LOG_LOST | RADIO_LOG_CORRUPTED;
    assert_int_equal(radio_log_write(&w, &r), -1);
    r.flags = 0;
    r.t_ms = 100;
    assert_int_equal(radio_log_write(&w, &r), 0);
    r.t_ms = 99;
    assert_int_equal(radio_log_write(&w, &r), -1); /* time never goes backwards */
    fclose(f);
}

static void test_every_truncation_refused(void **state)
{
    (void)state;
    static uint8_t buf[8192];
    RadioLogRecord recs[NREC], back[NREC];
    size_t n = make_log(buf, sizeof buf, recs);
    int count;
    char err[256];
    for (size_t cut = 0; cut < n; cut++) {
        err[0] = '\0';
        int rc = read_all(buf, cut, back, &count, err, sizeof err);
        if (rc != -1) fail_msg("log cut at %zu of %zu bytes was accepted", cut, n);
        assert_non_null(strstr(err, "t.rlog: offset "));
    }
    /* and one extra byte after the end record */
    buf[n] = 0;
    assert_int_equal(read_all(buf, n + 1, back, &count, err, sizeof err), -1);
    assert_non_null(strstr(err, "data after the end record"));
}

/* The offset in an error is where the fault is, not how far the reader
 * had read (a text file once got "offset 12" for its missing magic). */
static void expect_offset(const uint8_t *buf, size_t n, const char *want)
{
    RadioLogRecord back[NREC];
    int count;
    char err[256] = "";
    assert_int_equal(read_all(buf, n, back, &count, err, sizeof err), -1);
    if (strstr(err, want) == NULL) fail_msg("'%s' does not say '%s'", err, want);
}

static void test_offsets_name_the_fault(void **state)
{
    (void)state;
    static uint8_t buf[8192], bad[8192];
    RadioLogRecord recs[NREC];
    size_t n = make_log(buf, sizeof buf, recs);
    size_t head = 12 + strlen("sim test note") + 2; /* the first record */
    const char *text = "this is not a radio log\n";
    expect_offset((const uint8_t *)text, strlen(text), "offset 0: not a radio log");
    expect_offset((const uint8_t *)"NAV", 3, "offset 0: not a radio log");
    memcpy(bad, buf, n);
    bad[8] = 9; /* version */
    expect_offset(bad, n, "offset 8: radio log version 9");
    memcpy(bad, buf, n);
    bad[13] ^= 1; /* in the note: the header's CRC fails */
    char want[64];
    snprintf(want, sizeof want, "offset %zu: header CRC error", head - 2);
    expect_offset(bad, n, want);
    memcpy(bad, buf, n);
    bad[head + 9] ^= 1; /* a data byte of record 1 */
    snprintf(want, sizeof want, "offset %zu: record 1: CRC error", head);
    expect_offset(bad, n, want);
    memcpy(bad, buf, n);
    bad[n] = 0;
    snprintf(want, sizeof want, "offset %zu: data after the end record", n);
    expect_offset(bad, n + 1, want);
    snprintf(want, sizeof want, "offset %zu: truncated", n - 3);
    expect_offset(buf, n - 3, want);
    /* a note with a NUL inside, CRCs right (found by fuzz_rlog: it was
     * accepted, and the note silently cut short) */
    static const uint8_t head_nul[12] = {'N', 'A', 'V', 'B', 'O', 'T', 'R', 'L', 1, 0, 5, 0};
    uint8_t nul[32];
    memcpy(nul, head_nul, 12);
    memcpy(nul + 12, "sim\0x", 5);
    uint16_t c = link_crc16(nul, 17);
    nul[17] = (uint8_t)(c >> 8);
    nul[18] = (uint8_t)c;
    nul[19] = 'E';
    memset(nul + 20, 0, 4);
    c = link_crc16(nul + 19, 5);
    nul[24] = (uint8_t)(c >> 8);
    nul[25] = (uint8_t)c;
    expect_offset(nul, 26, "offset 15: header note has a NUL byte");
}

static void test_every_bit_flip_refused(void **state)
{
    (void)state;
    static uint8_t buf[8192], bad[8192];
    RadioLogRecord recs[NREC], back[NREC];
    size_t n = make_log(buf, sizeof buf, recs);
    int count;
    char err[256];
    for (size_t bit = 0; bit < n * 8; bit++) {
        memcpy(bad, buf, n);
        bad[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        if (read_all(bad, n, back, &count, err, sizeof err) != -1)
            fail_msg("log with bit %zu flipped was accepted", bit);
    }
}

/* radio_log_create writes through the one output writer: two logs open
 * at once on one path never share a temporary (no fixed NAME.tmp), an
 * existing file is kept until the log is closed, and an abandoned log
 * leaves the old file and no temporary. */
static void test_create_unique_and_atomic(void **state)
{
    (void)state;
    char dir[] = "/tmp/navbot-rlogXXXXXX", path[300], tmp[300], err[300];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/x.rlog", dir);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    fputs("someone's file\n", f);
    fclose(f);
    f = fopen(path, "w");
    fputs("old\n", f);
    fclose(f);
    RadioLogWriter a, b;
    assert_int_equal(radio_log_create(&a, path, "a", err, sizeof err), 0);
    assert_int_equal(radio_log_create(&b, path, "b", err, sizeof err), -1); /* the same output twice */
    char buf[64] = "";
    f = fopen(path, "r");
    assert_non_null(fgets(buf, sizeof buf, f));
    fclose(f);
    assert_string_equal(buf, "old\n");
    assert_int_equal(radio_log_close(&a, err, sizeof err), 0);
    f = fopen(tmp, "r");
    assert_non_null(fgets(buf, sizeof buf, f));
    fclose(f);
    assert_string_equal(buf, "someone's file\n"); /* a file named NAME.tmp is not touched */
    f = fopen(path, "rb");
    RadioLogReader rd;
    assert_int_equal(radio_log_open(&rd, f, "x", err, sizeof err), 0);
    assert_string_equal(rd.note, "a");
    fclose(f);
    assert_int_equal(radio_log_create(&b, path, "b", err, sizeof err), 0);
    radio_log_abandon(&b);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "test $(ls -A %s | wc -l) -eq 2 && rm -r %s", dir, dir);
    assert_int_equal(system(cmd), 0);
}

static void test_messages(void **state)
{
    (void)state;
    char err[256];
    int count;
    RadioLogRecord back[NREC];
    const char *text = "hello, not a log";
    assert_int_equal(read_all((const uint8_t *)text, strlen(text), back, &count, err, sizeof err), -1);
    assert_non_null(strstr(err, "not a radio log"));
    assert_int_equal(read_all(NULL, 0, back, &count, err, sizeof err), -1);
    assert_non_null(strstr(err, "empty file"));
    uint8_t v2[] = {'N', 'A', 'V', 'B', 'O', 'T', 'R', 'L', 2, 0, 0, 0, 0, 0};
    assert_int_equal(read_all(v2, sizeof v2, back, &count, err, sizeof err), -1);
    assert_non_null(strstr(err, "version 2"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_writer_refuses_bad_records),
        cmocka_unit_test(test_every_truncation_refused),
        cmocka_unit_test(test_offsets_name_the_fault),
        cmocka_unit_test(test_every_bit_flip_refused),
        cmocka_unit_test(test_create_unique_and_atomic),
        cmocka_unit_test(test_messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
