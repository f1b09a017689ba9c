/* The one number parser (src/api/host/num.c): what is a decimal number,
 * ranges open and closed, whole numbers, overflow and subnormals, and the
 * messages' wording, which the tools' error lines are made of. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "api/host/num.h"

static const NumRange any = { -1e300, 1e300, false, false };

static void test_syntax(void **state)
{
    (void)state;
    const char *good[] = { "0", "-0", "+5", "12", "1.5", ".5", "5.", "1e3", "1E-3", "-2.5e+10", NULL };
    const char *bad[] = { "", " 1", "1 ", "0x10", "0X1p3", "inf", "-inf", "nan", "infinity", "1e", "e5",
                          ".", "-", "+", "1.2.3", "1,5", "1e+", "--1", "1d", "١", NULL };
    for (int i = 0; good[i]; i++) assert_true(num_is_decimal(good[i]));
    for (int i = 0; bad[i]; i++) {
        if (num_is_decimal(bad[i])) fail_msg("'%s' taken as decimal", bad[i]);
    }
}

static void test_ranges(void **state)
{
    (void)state;
    double v = -1;
    char msg[200];
    assert_int_equal(num_parse("12.5", any, &v, msg, sizeof msg), 0);
    assert_true(v == 12.5);
    NumRange world = { 0, 12800, true, false };
    assert_int_equal(num_parse("0", world, &v, msg, sizeof msg), 0);
    assert_int_equal(num_parse("12799.9", world, &v, msg, sizeof msg), 0);
    assert_int_equal(num_parse("12800", world, &v, msg, sizeof msg), -1);
    assert_string_equal(msg, "'12800' out of range [0, 12800)");
    assert_int_equal(num_parse("-1", world, &v, msg, sizeof msg), -1);
    NumRange closed = { 1, 10, false, false };
    assert_int_equal(num_parse("10", closed, &v, msg, sizeof msg), 0);
    assert_int_equal(num_parse("10.0001", closed, &v, msg, sizeof msg), -1);
    assert_string_equal(msg, "'10.0001' out of range [1, 10]");
    /* a value is left alone when it is refused */
    v = 7;
    assert_int_equal(num_parse("0x10", closed, &v, msg, sizeof msg), -1);
    assert_true(v == 7);
    assert_string_equal(msg, "'0x10' is not a decimal number");
}

static void test_whole(void **state)
{
    (void)state;
    NumRange seed = { 0, 1e15, false, true };
    double v;
    char msg[200];
    assert_int_equal(num_parse("42", seed, &v, msg, sizeof msg), 0);
    assert_int_equal(num_parse("4e2", seed, &v, msg, sizeof msg), 0);
    assert_true(v == 400);
    assert_int_equal(num_parse("1.5", seed, &v, msg, sizeof msg), -1);
    assert_string_equal(msg, "'1.5' is not a whole number");
}

static void test_extremes(void **state)
{
    (void)state;
    double v;
    char msg[200];
    /* too large for a double: out of range whatever the range */
    assert_int_equal(num_parse("1e400", NUM_ANY, &v, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "out of range"));
    assert_int_equal(num_parse("1e308", NUM_ANY, &v, msg, sizeof msg), 0);
    assert_int_equal(num_parse("1e308", any, &v, msg, sizeof msg), -1);
    /* subnormal: a number, then in or out of range like any other */
    assert_int_equal(num_parse("1e-320", any, &v, msg, sizeof msg), 0);
    assert_true(v > 0 && v < 1e-300);
    NumRange pos = { 0.001, 1e6, false, false };
    assert_int_equal(num_parse("1e-320", pos, &v, msg, sizeof msg), -1);
    assert_string_equal(msg, "'1e-320' out of range [0.001, 1000000]");
    assert_int_equal(num_parse("1e-400", any, &v, msg, sizeof msg), 0);
    assert_true(v == 0);
    /* a long text is cut in the message */
    char longs[500];
    memset(longs, '9', sizeof longs - 1);
    longs[sizeof longs - 1] = '\0';
    assert_int_equal(num_parse(longs, any, &v, msg, sizeof msg), -1);
    assert_true(strlen(msg) < 100);
}

static void test_token(void **state)
{
    (void)state;
    double v;
    char msg[200];
    const char *line = "12,34";
    assert_int_equal(num_parse_n(line, 2, any, &v, msg, sizeof msg), 0);
    assert_true(v == 12);
    assert_int_equal(num_parse_n(line + 3, 2, any, &v, msg, sizeof msg), 0);
    assert_true(v == 34);
    assert_int_equal(num_parse_n(line, 5, any, &v, msg, sizeof msg), -1);
}

static void test_list(void **state)
{
    (void)state;
    NumRange world = { 0, 12800, true, false };
    NumRange r[3] = { world, world, any };
    double v[3];
    char msg[200];
    assert_int_equal(num_list("650,1183,90", 3, r, v, msg, sizeof msg), 0);
    assert_true(v[0] == 650 && v[1] == 1183 && v[2] == 90);
    assert_int_equal(num_list("650,1183", 3, r, v, msg, sizeof msg), -1);
    assert_string_equal(msg, "'650,1183' is not 3 comma-separated numbers");
    assert_int_equal(num_list("1,2,3,4", 3, r, v, msg, sizeof msg), -1);
    assert_int_equal(num_list("1e308,1,0", 3, r, v, msg, sizeof msg), -1);
    assert_string_equal(msg, "'1e308' out of range [0, 12800)");
    assert_int_equal(num_list("1,,0", 3, r, v, msg, sizeof msg), -1);
    assert_string_equal(msg, "'' is not a decimal number");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_syntax), cmocka_unit_test(test_ranges), cmocka_unit_test(test_whole),
        cmocka_unit_test(test_extremes), cmocka_unit_test(test_token), cmocka_unit_test(test_list),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
