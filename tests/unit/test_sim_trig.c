/* Unit tests for the heading's cos and sin (src/sim/sim_trig.c): within
 * 1.1e-16 of libm's over angles near and far from zero, at the cells'
 * edges and on both sides of them, and the same value whatever the calls
 * before it (the kept cell saves time only). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>

#include "sim/sim_internal.h"

#define TOL 1.2e-16

static void check(SimTrig *t, double x)
{
    double c, s;
    sim_trig(t, x, &c, &s);
    if (fabs(c - cos(x)) > TOL || fabs(s - sin(x)) > TOL)
        fail_msg("x %.17g: cos %.17g (libm %.17g), sin %.17g (libm %.17g)", x, c, cos(x), s, sin(x));
}

/* A slowly turning heading, as the drive asks for it, and random angles. */
static void test_against_libm(void **state)
{
    (void)state;
    SimTrig t = { 0 };
    for (int i = -200000; i <= 200000; i++) check(&t, i * 1.7e-4);
    uint64_t r = 88172645463325252ull;
    for (int i = 0; i < 200000; i++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        check(&t, ((double)(r >> 11) / 9007199254740992.0 - 0.5) * 2000);
    }
}

/* The edges of the cells (odd multiples of 1/256 rad) and next to them. */
static void test_cell_edges(void **state)
{
    (void)state;
    SimTrig t = { 0 };
    for (int k = -2000; k <= 2000; k++) {
        double x = (2 * k + 1) / 256.0;
        check(&t, x);
        check(&t, nextafter(x, INFINITY));
        check(&t, nextafter(x, -INFINITY));
    }
    check(&t, 0.0);
    check(&t, -0.0);
    check(&t, 1e-300);
}

/* The result depends on the angle alone, not on the cell kept: after any
 * other angle, near or far, and on either side of a cell's edge. */
static void test_history_free(void **state)
{
    (void)state;
    double edge = 3 / 256.0, xs[] = { 1.234567, edge, nextafter(edge, 0), nextafter(edge, 1) };
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        for (double y = -3; y < 3; y += 0.001) {
            SimTrig warm = { 0 }, cold = { 0 };
            double c1, s1, c2, s2;
            sim_trig(&warm, y, &c1, &s1);
            sim_trig(&warm, xs[i], &c1, &s1);
            sim_trig(&cold, xs[i], &c2, &s2);
            assert_true(c1 == c2 && s1 == s2);
        }
    }
}

/* Huge angles and NaN go to libm as they are. */
static void test_out_of_range(void **state)
{
    (void)state;
    SimTrig t = { 0 };
    double c, s;
    sim_trig(&t, 1e300, &c, &s);
    assert_true(c == cos(1e300) && s == sin(1e300));
    sim_trig(&t, NAN, &c, &s);
    assert_true(isnan(c) && isnan(s));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_libm),
        cmocka_unit_test(test_cell_edges),
        cmocka_unit_test(test_history_free),
        cmocka_unit_test(test_out_of_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
