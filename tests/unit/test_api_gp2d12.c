/* Unit tests for the shared GP2D12 curve (src/api/gp2d12.c): the table's
 * shape (the fold below 10 cm, a falling range part 10..120 cm, the far
 * points), the integer interpolation both ways, and that the firmware's
 * default lookup table is built from the same points, so the simulator's
 * sensor model and the firmware read one curve. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "api/gp2d12.h"
#include "os/port/c167_regs.h"
#include "os/os_ir.h"

static void test_table_shape(void **state)
{
    (void)state;
    assert_int_equal(gp2d12_curve_len, 29);
    assert_int_equal(gp2d12_curve[gp2d12_range_first].cm, 10);
    assert_int_equal(gp2d12_curve[gp2d12_range_first].mv, 2450);
    assert_int_equal(gp2d12_curve[gp2d12_range_last].cm, 120);
    assert_int_equal(gp2d12_curve[gp2d12_range_last].mv, 305);
    for (uint8_t i = 1; i < gp2d12_curve_len; i++) assert_true(gp2d12_curve[i].cm > gp2d12_curve[i - 1].cm);
    /* the range part falls monotonically; the fold rises towards it */
    for (uint8_t i = (uint8_t)(gp2d12_range_first + 1); i < gp2d12_curve_len; i++)
        assert_true(gp2d12_curve[i].mv < gp2d12_curve[i - 1].mv);
    for (uint8_t i = 1; i < gp2d12_range_first; i++) assert_true(gp2d12_curve[i].mv > gp2d12_curve[i - 1].mv);
}

static void test_voltage_at_distance(void **state)
{
    (void)state;
    for (uint8_t i = 0; i < gp2d12_curve_len; i++)
        assert_int_equal(gp2d12_mv((uint16_t)(gp2d12_curve[i].cm * 10)), gp2d12_curve[i].mv);
    assert_int_equal(gp2d12_mv(225), 1260); /* half way between 20 and 25 cm */
    assert_int_equal(gp2d12_mv(950), 365);  /* between 90 and 100 cm */
    assert_int_equal(gp2d12_mv(10), 500);   /* 1 cm: on the fold, between 0 and 2 cm */
    assert_int_equal(gp2d12_mv(5000), 220); /* far away: the last point */
}

static void test_distance_at_voltage(void **state)
{
    (void)state;
    for (uint8_t i = gp2d12_range_first; i <= gp2d12_range_last; i++)
        assert_int_equal(gp2d12_mm(gp2d12_curve[i].mv), gp2d12_curve[i].cm * 10);
    assert_int_equal(gp2d12_mm(1260), 225);
    assert_int_equal(gp2d12_mm(3000), 100);         /* above the 10 cm point */
    assert_int_equal(gp2d12_mm(304), GP2D12_NONE);  /* below the 120 cm point */
    /* both ways round, within a millimetre or two across the range */
    for (uint16_t mm = 100; mm <= 1200; mm += 7) {
        uint16_t back = gp2d12_mm(gp2d12_mv(mm));
        assert_in_range(back, mm - 2, mm + 2);
    }
}

static void test_firmware_table_is_the_curve(void **state)
{
    (void)state;
    assert_int_equal(os_ir_typical_len, gp2d12_range_last - gp2d12_range_first + 1);
    for (uint8_t i = 0; i < os_ir_typical_len; i++) {
        const Gp2d12Point *p = &gp2d12_curve[gp2d12_range_first + i];
        assert_int_equal(os_ir_typical[i].cm, p->cm);
        assert_int_equal(os_ir_typical[i].counts, C167_ADC_COUNTS(p->mv));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_shape),
        cmocka_unit_test(test_voltage_at_distance),
        cmocka_unit_test(test_distance_at_voltage),
        cmocka_unit_test(test_firmware_table_is_the_curve),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
