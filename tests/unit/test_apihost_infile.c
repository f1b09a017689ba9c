/* The bounded input reader (src/api/host/infile.c): the limit holds for a
 * file, a device that never ends (/dev/zero) and a pipe alike, a budget
 * already spent counts, standard input is read once, a NUL byte in text
 * is named by line, and every input is recorded for the output writer. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/host/infile.h"
#include "api/host/outfile.h"

static const InfileKind small = { "a small thing", 100, true };

static void write_bytes(const char *p, const char *data, size_t n)
{
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    fclose(f);
}

static void test_limit(void **state)
{
    (void)state;
    infile_reset();
    char p[] = "/tmp/navbot-infile-XXXXXX", err[300], buf[101], *data;
    size_t len;
    close(mkstemp(p));
    memset(buf, 'a', sizeof buf);
    write_bytes(p, buf, 100);
    assert_int_equal(infile_read(p, "X", small, 0, &data, &len, err, sizeof err), 0);
    assert_int_equal(len, 100);
    assert_int_equal(data[100], '\0');
    free(data);
    write_bytes(p, buf, 101);
    assert_int_equal(infile_read(p, "X", small, 0, &data, &len, err, sizeof err), -1);
    assert_non_null(strstr(err, "larger than 100 bytes, the limit for a small thing"));
    assert_null(data);
    /* a budget spent by includes before */
    write_bytes(p, buf, 60);
    assert_int_equal(infile_read(p, "X", small, 50, &data, &len, err, sizeof err), -1);
    assert_int_equal(infile_read(p, "X", small, 40, &data, &len, err, sizeof err), 0);
    free(data);
    unlink(p);
    /* a device that never ends stops at the limit */
    assert_int_equal(infile_read("/dev/zero", "X", INFILE_MAP, 0, &data, &len, err, sizeof err), -1);
    assert_string_equal(err, "/dev/zero: larger than 16 MiB, the limit for map text (with all its includes)");
    /* and a directory or a missing file is one message */
    assert_int_equal(infile_read("/tmp", "X", small, 0, &data, &len, err, sizeof err), -1);
    assert_string_equal(err, "/tmp: is a directory");
    assert_int_equal(infile_read("/nonexistent/x", "X", small, 0, &data, &len, err, sizeof err), -1);
    assert_false(outfile_refused());
}

static void test_text(void **state)
{
    (void)state;
    infile_reset();
    char p[] = "/tmp/navbot-infile-XXXXXX", err[300], *data;
    size_t len;
    close(mkstemp(p));
    write_bytes(p, "one\ntwo\nend\0garbage\n", 20);
    assert_int_equal(infile_read(p, "X", small, 0, &data, &len, err, sizeof err), -1);
    char want[300];
    snprintf(want, sizeof want, "%s:3: a NUL byte: not a text file", p);
    assert_string_equal(err, want);
    InfileKind bin = small;
    bin.text = false;
    assert_int_equal(infile_read(p, "X", bin, 0, &data, &len, err, sizeof err), 0);
    assert_int_equal(len, 20);
    free(data);
    unlink(p);
}

static void test_stdin_once(void **state)
{
    (void)state;
    infile_reset();
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    assert_int_equal(write(fds[1], "piped\n", 6), 6);
    close(fds[1]);
    int saved = dup(STDIN_FILENO);
    dup2(fds[0], STDIN_FILENO);
    close(fds[0]);
    char err[300], *data;
    size_t len;
    assert_int_equal(infile_read("-", "MAP", small, 0, &data, &len, err, sizeof err), 0);
    assert_string_equal(data, "piped\n");
    free(data);
    assert_int_equal(infile_read("-", "--commands", small, 0, &data, &len, err, sizeof err), -1);
    assert_string_equal(err, "-: standard input is read once, and both MAP and --commands ask for it");
    assert_true(outfile_refused());
    assert_null(infile_open("-", "--truth", err, sizeof err));
    dup2(saved, STDIN_FILENO);
    close(saved);
    infile_reset();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_limit),
        cmocka_unit_test(test_text),
        cmocka_unit_test(test_stdin_once),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
