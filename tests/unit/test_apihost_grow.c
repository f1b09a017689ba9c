/* The growable-array helper (src/api/host/grow.c): it doubles, keeps the
 * contents, leaves a big enough array alone, and refuses a size that
 * would overflow without touching the array. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdlib.h>

#include "api/host/grow.h"

static void test_doubles_and_keeps(void **state)
{
    (void)state;
    int *a = NULL;
    size_t cap = 0;
    for (size_t i = 0; i < 1000; i++) {
        assert_int_equal(grow_to((void **)&a, &cap, i + 1, sizeof *a), 0);
        assert_true(cap >= i + 1);
        a[i] = (int)i;
    }
    assert_int_equal(cap, 1024); /* 16, doubled */
    for (size_t i = 0; i < 1000; i++) assert_int_equal(a[i], (int)i);
    int *before = a;
    assert_int_equal(grow_to((void **)&a, &cap, 10, sizeof *a), 0);
    assert_ptr_equal(a, before);
    assert_int_equal(cap, 1024);
    free(a);
}

static void test_overflow_refused(void **state)
{
    (void)state;
    int *a = NULL;
    size_t cap = 0;
    assert_int_equal(grow_to((void **)&a, &cap, 4, sizeof *a), 0);
    a[3] = 7;
    int *before = a;
    assert_int_equal(grow_to((void **)&a, &cap, SIZE_MAX / 2, sizeof *a), -1);
    assert_ptr_equal(a, before);
    assert_int_equal(cap, 16);
    assert_int_equal(a[3], 7);
    free(a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_doubles_and_keeps),
        cmocka_unit_test(test_overflow_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
