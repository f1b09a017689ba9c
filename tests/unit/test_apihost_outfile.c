/* The output writer (src/api/host/outfile.c): a regular file is replaced
 * whole through a hidden temporary, a failure or a discard leaves the old
 * file, an output that is an input or another output is refused (by
 * inode, not name), a symlink is followed, a FIFO is written straight
 * through, and a group commits all or none. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "api/host/infile.h"
#include "api/host/outfile.h"

static char dir[64];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/navbot-outfile.XXXXXX");
    assert_non_null(mkdtemp(dir));
    infile_reset();
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
    infile_reset();
    return 0;
}

static void path(char *buf, const char *name) { snprintf(buf, 128, "%s/%s", dir, name); }

static void write_text(const char *p, const char *text)
{
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void assert_text(const char *p, const char *text)
{
    char buf[256] = "";
    FILE *f = fopen(p, "r");
    assert_non_null(f);
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    assert_string_equal(buf, text);
}

/* Files in dir (temporaries are hidden: counted too). */
static int entries(void)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) n += strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
    closedir(d);
    return n;
}

static void test_replace_and_discard(void **state)
{
    (void)state;
    char a[128], err[300];
    path(a, "a.txt");
    write_text(a, "old\n");
    OutFile *o = outfile_open(a, err, sizeof err);
    assert_non_null(o);
    assert_false(outfile_direct(o));
    fputs("new\n", outfile_stream(o));
    assert_text(a, "old\n"); /* not yet */
    assert_int_equal(entries(), 2);
    outfile_discard(o);
    assert_text(a, "old\n");
    assert_int_equal(entries(), 1);
    o = outfile_open(a, err, sizeof err);
    fputs("new\n", outfile_stream(o));
    assert_int_equal(outfile_close(o, err, sizeof err), 0);
    assert_text(a, "new\n");
    assert_int_equal(entries(), 1);
}

static void test_same_file_refused(void **state)
{
    (void)state;
    char a[128], b[128], err[300];
    path(a, "in.map");
    write_text(a, "x\n");
    char *data;
    size_t len;
    assert_int_equal(infile_read(a, "MAP", INFILE_MAP, 0, &data, &len, err, sizeof err), 0);
    free(data);
    /* the input under another name */
    snprintf(b, sizeof b, "%s/./in.map", dir);
    assert_null(outfile_open(b, err, sizeof err));
    assert_true(outfile_refused());
    assert_non_null(strstr(err, "the same file as the input"));
    /* two outputs, one not existing yet, named differently */
    path(a, "new.json");
    snprintf(b, sizeof b, "%s/../%s/new.json", dir, strrchr(dir, '/') + 1);
    OutFile *o = outfile_open(a, err, sizeof err);
    assert_non_null(o);
    assert_null(outfile_open(b, err, sizeof err));
    assert_true(outfile_refused());
    /* an input read after the output was reserved */
    write_text(a, "y\n");
    outfile_discard(o);
    o = outfile_open(a, err, sizeof err);
    assert_non_null(o);
    assert_int_equal(infile_read(a, "--truth", INFILE_TRUTH, 0, &data, &len, err, sizeof err), -1);
    assert_true(outfile_refused());
    outfile_discard(o);
    /* /dev/null twice is fine */
    OutFile *n1 = outfile_open("/dev/null", err, sizeof err), *n2 = outfile_open("/dev/null", err, sizeof err);
    assert_non_null(n1);
    assert_non_null(n2);
    assert_true(outfile_direct(n1));
    outfile_discard(n1);
    outfile_discard(n2);
}

static void test_symlink_followed(void **state)
{
    (void)state;
    char t[128], l[128], err[300];
    path(t, "target.txt");
    path(l, "link.txt");
    write_text(t, "old\n");
    assert_int_equal(symlink("target.txt", l), 0);
    OutFile *o = outfile_open(l, err, sizeof err);
    assert_non_null(o);
    fputs("new\n", outfile_stream(o));
    assert_int_equal(outfile_close(o, err, sizeof err), 0);
    struct stat sb;
    assert_int_equal(lstat(l, &sb), 0);
    assert_true(S_ISLNK(sb.st_mode));
    assert_text(t, "new\n");
    /* a dangling link: the target is made */
    unlink(t);
    o = outfile_open(l, err, sizeof err);
    assert_non_null(o);
    fputs("made\n", outfile_stream(o));
    assert_int_equal(outfile_close(o, err, sizeof err), 0);
    assert_text(t, "made\n");
}

static void test_fifo_direct(void **state)
{
    (void)state;
    char f[128], err[300];
    path(f, "fifo");
    assert_int_equal(mkfifo(f, 0600), 0);
    int rd = open(f, O_RDONLY | O_NONBLOCK);
    assert_true(rd >= 0);
    OutFile *o = outfile_open(f, err, sizeof err);
    assert_non_null(o);
    assert_true(outfile_direct(o));
    fputs("through\n", outfile_stream(o));
    assert_int_equal(outfile_close(o, err, sizeof err), 0);
    char buf[32] = "";
    assert_int_equal(read(rd, buf, sizeof buf), 8);
    close(rd);
    struct stat sb;
    assert_int_equal(stat(f, &sb), 0);
    assert_true(S_ISFIFO(sb.st_mode)); /* still the FIFO */
    /* a directory is no output */
    assert_null(outfile_open(dir, err, sizeof err));
    assert_false(outfile_refused());
}

static void test_group_all_or_none(void **state)
{
    (void)state;
    char a[128], b[128], err[300];
    path(a, "a");
    path(b, "b");
    write_text(a, "A\n");
    write_text(b, "B\n");
    OutFile *v[3] = { outfile_open(a, err, sizeof err), NULL, outfile_open(b, err, sizeof err) };
    assert_non_null(v[0]);
    assert_non_null(v[2]);
    fputs("a2\n", outfile_stream(v[0]));
    fputs("b2\n", outfile_stream(v[2]));
    assert_int_equal(outfile_commit(v, 3, err, sizeof err), 0);
    assert_text(a, "a2\n");
    assert_text(b, "b2\n");
    /* one write fails (/dev/full, written straight through): the other
     * is not replaced and leaves no temporary */
    v[0] = outfile_open(a, err, sizeof err);
    v[2] = outfile_open("/dev/full", err, sizeof err);
    assert_non_null(v[2]);
    fputs("a3\n", outfile_stream(v[0]));
    fputs("lost\n", outfile_stream(v[2]));
    assert_int_equal(outfile_commit(v, 3, err, sizeof err), -1);
    assert_non_null(strstr(err, "/dev/full: cannot write"));
    assert_text(a, "a2\n");
    assert_int_equal(entries(), 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_replace_and_discard, setup, teardown),
        cmocka_unit_test_setup_teardown(test_same_file_refused, setup, teardown),
        cmocka_unit_test_setup_teardown(test_symlink_followed, setup, teardown),
        cmocka_unit_test_setup_teardown(test_fifo_direct, setup, teardown),
        cmocka_unit_test_setup_teardown(test_group_all_or_none, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
