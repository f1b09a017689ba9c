/* The bounded string appender (src/api/host/strbuf.c): it never writes
 * past the buffer, always terminates it, and counts what the whole text
 * would have needed. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "api/host/strbuf.h"

static void test_fits(void **state)
{
    (void)state;
    char buf[32];
    size_t at = 0;
    strbuf_add(buf, sizeof buf, &at, "id=%d", 12);
    strbuf_add(buf, sizeof buf, &at, " %s", "x");
    assert_string_equal(buf, "id=12 x");
    assert_int_equal(at, 7);
}

static void test_truncates_and_counts(void **state)
{
    (void)state;
    char buf[16];
    memset(buf, 'Z', sizeof buf);
    char guard[8];
    memset(guard, 'G', sizeof guard);
    size_t at = 0;
    for (int i = 0; i < 10; i++) strbuf_add(buf, 8, &at, "%d", 1234);
    assert_int_equal(at, 40);
    assert_int_equal(strlen(buf), 7);
    assert_string_equal(buf, "1234123");
    assert_int_equal(buf[8], 'Z'); /* nothing past len */
    for (int i = 0; i < 8; i++) assert_int_equal(guard[i], 'G');
    /* a zero-length buffer is only counted */
    size_t at0 = 0;
    strbuf_add(NULL, 0, &at0, "%s", "hello");
    assert_int_equal(at0, 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fits),
        cmocka_unit_test(test_truncates_and_counts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
