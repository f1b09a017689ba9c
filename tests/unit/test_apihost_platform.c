/* Unit tests for the host dispatch of robot_api.h (src/api/host/robot_platform.c):
 * calls reach the installed body with its context, and a missing body or
 * entry gives the API's "nothing" values instead of a crash. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "api/host/robot_platform.h"

static int ctx_token;

static uint8_t fake_ir(void *ctx, int which)
{
    assert_ptr_equal(ctx, &ctx_token);
    return (uint8_t)(20 + which);
}

static uint32_t fake_ticks(void *ctx)
{
    (void)ctx;
    return 12345u;
}

static void fake_go(void *ctx, int8_t speed, int8_t angle)
{
    (void)ctx;
    check_expected(speed);
    check_expected(angle);
}

static void test_forwarding(void **state)
{
    (void)state;
    RobotPlatform p = {0};
    p.ctx = &ctx_token;
    p.ir = fake_ir;
    p.ticks = fake_ticks;
    p.go = fake_go;
    robot_platform_set(&p);
    assert_int_equal(IRGetFrontD(), 20 + RP_IR_FRONT);
    assert_int_equal(IRGetRightD(), 20 + RP_IR_RIGHT);
    assert_int_equal(IRGetLeftD(), 20 + RP_IR_LEFT);
    assert_int_equal(KRNLGetTicksL(), 12345u);
    assert_int_equal(KRNLGetTicks(), 345);
    expect_value(fake_go, speed, 4);
    expect_value(fake_go, angle, 0);
    MVGoFoward(4);
    expect_value(fake_go, speed, -3);
    expect_value(fake_go, angle, 2);
    MVGoFowardWA(-3, 2);
    robot_platform_set(NULL);
}

static void test_missing_body(void **state)
{
    (void)state;
    robot_platform_set(NULL);
    assert_int_equal(IRGetFrontD(), IR_NONE);
    assert_false(MVIsBlocking());
    int16_t d = 77;
    assert_false(SNRGetFowardDistance(&d));
    assert_int_equal(d, 77);
    int16_t k[3] = {9, 9, 9};
    SNRGet3PointDistance(k);
    assert_int_equal(k[0], SNR_NONE);
    assert_int_equal(k[2], SNR_NONE);
    MVGoFoward(3); /* must not crash */
    RobotPlatform empty = {0};
    robot_platform_set(&empty);
    assert_int_equal(BMPGetByte(), 0);
    assert_int_equal(SEGetTick1(), 0);
    robot_platform_set(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_forwarding),
        cmocka_unit_test(test_missing_body),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
