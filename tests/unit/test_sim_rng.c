/* Unit tests for the simulator's random numbers (src/sim/sim_rng.c): the
 * same seed and stream give the same draws (the kept second normal value
 * included, and reseeding drops it), and the normal values have the
 * standard normal's mean, variance, kurtosis and tails. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>

#include "sim/sim_internal.h"

static void test_repeatable(void **state)
{
    (void)state;
    SimRng a, b;
    sim_rng_seed(&a, 7, 3);
    sim_rng_seed(&b, 7, 3);
    for (int i = 0; i < 1000; i++) {
        /* normal and uniform draws interleaved, as the IR's and sonar's */
        assert_true(sim_rng_gauss(&a) == sim_rng_gauss(&b));
        assert_true(sim_rng_uniform(&a) == sim_rng_uniform(&b));
    }
    sim_rng_gauss(&a); /* a keeps a second value ... */
    sim_rng_seed(&a, 7, 4);
    sim_rng_seed(&b, 7, 4);
    assert_true(sim_rng_gauss(&a) == sim_rng_gauss(&b)); /* ... which reseeding drops */
}

static void test_normal(void **state)
{
    (void)state;
    SimRng r;
    sim_rng_seed(&r, 1, 10);
    const int n = 1000000;
    double s1 = 0, s2 = 0, s4 = 0;
    int over2 = 0, over3 = 0;
    for (int i = 0; i < n; i++) {
        double x = sim_rng_gauss(&r);
        s1 += x, s2 += x * x, s4 += x * x * x * x;
        over2 += fabs(x) > 2, over3 += fabs(x) > 3;
    }
    /* bounds about four standard errors wide */
    assert_true(fabs(s1 / n) < 0.004);
    assert_true(fabs(s2 / n - 1) < 0.006);
    assert_true(fabs(s4 / n - 3) < 0.04);
    assert_true(fabs((double)over2 / n - 0.0455) < 0.0009);
    assert_true(fabs((double)over3 / n - 0.0027) < 0.0003);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_repeatable),
        cmocka_unit_test(test_normal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
