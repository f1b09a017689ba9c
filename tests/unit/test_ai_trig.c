/* Integer trigonometry (src/ai/ai_trig.c) against the C library's: the
 * sine and cosine of every tenth of a degree round the circle (and past
 * it either way) within 1/8000, the arc tangent of points all round and
 * at every distance within 30 millidegrees, headings folded into
 * (-180, 180] degrees, products with a sine rounded and free of overflow
 * up to a kilometre in micrometres, and the integer square root. */
#include "ai_test.h"

static void test_sin_cos(void **state)
{
    (void)state;
    double worst = 0;
    for (int32_t a = -400000; a <= 400000; a += 100) {
        double r = a / 1000.0 * 3.14159265358979323846 / 180;
        double es = fabs(ai_sin(a) / 16384.0 - sin(r)), ec = fabs(ai_cos(a) / 16384.0 - cos(r));
        if (es > worst) worst = es;
        if (ec > worst) worst = ec;
    }
    assert_true(worst < 1.0 / 8000);
    assert_int_equal(ai_sin(0), 0);
    assert_int_equal(ai_sin(90000), 16384);
    assert_int_equal(ai_sin(-90000), -16384);
    assert_int_equal(ai_cos(180000), -16384);
    assert_int_equal(ai_sin(30000), 8192);
}

static void test_atan2(void **state)
{
    (void)state;
    uint32_t seed = 3;
    double worst = 0;
    for (int k = 0; k < 20000; k++) {
        int32_t x = (int32_t)(ai_test_rand(&seed) % 2000001) - 1000000;
        int32_t y = (int32_t)(ai_test_rand(&seed) % 2000001) - 1000000;
        if (k % 4 == 1) x /= 1000; /* short and long ones */
        if (k % 4 == 2) y /= 1000;
        if (x == 0 && y == 0) continue;
        double want = atan2((double)y, (double)x) * 180000 / 3.14159265358979323846;
        double e = fabs(ai_atan2(y, x) - want);
        if (e > 180000) e = 360000 - e;
        if (e > worst) worst = e;
    }
    assert_true(worst < 30);
    assert_int_equal(ai_atan2(0, 5), 0);
    assert_int_equal(ai_atan2(5, 0), 90000);
    assert_int_equal(ai_atan2(0, -5), 180000);
    assert_int_equal(ai_atan2(-5, 0), -90000);
    assert_int_equal(ai_atan2(7, 7), 45000);
    assert_int_equal(ai_atan2(0, 0), 0);
}

static void test_norm_and_products(void **state)
{
    (void)state;
    assert_int_equal(ai_norm(180000), 180000);
    assert_int_equal(ai_norm(-180000), 180000);
    assert_int_equal(ai_norm(190000), -170000);
    assert_int_equal(ai_norm(-1090000), -10000);
    assert_int_equal(ai_norm(720001), 1);
    /* v sin: rounded, and a kilometre in um does not overflow */
    assert_int_equal(ai_mul_sin(1000, 30000), 500);
    assert_int_equal(ai_mul_cos(-1000, 60000), -500);
    assert_int_equal(ai_mul_sin(1000000000, 30000), 500000000);
    assert_int_equal(ai_mul_cos(1000000000, 0), 1000000000);
    assert_int_equal(ai_mul_sin(-999999999, -90000), 999999999);
    assert_int_equal(ai_isqrt32(0), 0);
    assert_int_equal(ai_isqrt32(99), 9);
    assert_int_equal(ai_isqrt32(100), 10);
    assert_int_equal(ai_isqrt32(4294967295u), 65535);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sin_cos),
        cmocka_unit_test(test_atan2),
        cmocka_unit_test(test_norm_and_products),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
