/* The A/D scheduler (rates, chaining from the conversion interrupt), the IR
 * pipeline (10-sample rings, per-sensor tables against the GP2D12 curve)
 * and the temperature regulation thresholds. */
#include "os_test.h"

#include "robot_api.h"
#include "os/os_adc.h"
#include "os/port/os_port.h"
#include "os/os_hbridge.h"
#include "os/os_ir.h"
#include "os/os_move.h"
#include "os/os_temp.h"

/* ---- A/D scheduling ---------------------------------------------------- */

static uint64_t done_at[2][64];
static int ndone[2];

static void sink9(uint8_t ch, uint16_t v)
{
    (void)v;
    assert_int_equal(ch, 9);
    if (ndone[0] < 64) done_at[0][ndone[0]] = c167_host_clocks();
    ndone[0]++;
}

static void sink10(uint8_t ch, uint16_t v)
{
    (void)v;
    assert_int_equal(ch, 10);
    if (ndone[1] < 64) done_at[1][ndone[1]] = c167_host_clocks();
    ndone[1]++;
}

static void add_two(void)
{
    ndone[0] = ndone[1] = 0;
    assert_true(os_adc_add(9, 3, sink9));
    assert_true(os_adc_add(10, 3, sink10));
}

static const RobotAi two_hooks = { .init = add_two };

static void test_channel_rates(void **state)
{
    uint8_t ch;
    (void)state;
    os_test_boot(NULL);
    board_run_ms(1000);
    /* IR: ticks 1, 8, ..., 995; temperature: ticks 1 and 501 */
    for (ch = 0; ch < 5; ch++) assert_int_equal(c167_adc_conversions(ch), 143);
    assert_int_equal(c167_adc_conversions(8), 2);
    assert_int_equal(c167_adc_conversions(5), 0);
    assert_int_equal(os_adc_conversions(), 5 * 143 + 2);
}

static void test_conversions_chain_from_the_interrupt(void **state)
{
    int i;
    (void)state;
    os_test_boot(&two_hooks);
    board_run_ms(30);
    assert_int_equal(ndone[0], 10); /* ticks 1, 4, ..., 28 */
    assert_int_equal(ndone[1], 10);
    for (i = 0; i < 10; i++) {
        /* the same tick, one conversion after the other: the second was
         * started by the ADC interrupt, not by a later kernel tick */
        assert_true(done_at[1][i] > done_at[0][i]);
        assert_in_range(done_at[1][i] - done_at[0][i], 1, 2 * C167_HOST_STEP_CLOCKS);
    }
}

static void test_restart_after_a_lost_interrupt(void **state)
{
    uint32_t before;
    (void)state;
    os_test_boot(NULL);
    board_run_ms(10);
    SFR(ADCIC) &= (uint16_t)~C167_IC_IE; /* the chain breaks */
    board_run_ms(50);
    before = os_adc_conversions();
    SFR(ADCIC) |= C167_IC_IE;
    SFR(ADCIC) &= (uint16_t)~C167_IC_IR;
    os_adc_restart();
    board_run_ms(50);
    assert_true(os_adc_conversions() > before + 30);
}

/* ---- IR --------------------------------------------------------------- */

/* The curve's points (mV, cm): the datasheet's to 80 cm, then the
 * simulator's. */
static const uint16_t sheet[][2] = {
    {2450, 10}, {2125, 12}, {1860, 14}, {1660, 16}, {1520, 18}, {1380, 20},
    {1140, 25}, {975, 30},  {850, 35},  {760, 40},  {680, 45},  {620, 50},
    {580, 55},  {540, 60},  {510, 65},  {480, 70},  {450, 75},  {420, 80},
    /* beyond the datasheet: the simulator's extension of the curve */
    {380, 90},  {350, 100}, {325, 110}, {305, 120},
};
#define NSHEET (sizeof sheet / sizeof sheet[0])

/* The curve's voltage at `cm` (10..120 cm), linear between its points. */
static uint16_t curve_mv(double cm)
{
    size_t i;
    for (i = 1; i < NSHEET; i++) {
        if (cm <= sheet[i][1]) {
            double f = (cm - sheet[i - 1][1]) / (double)(sheet[i][1] - sheet[i - 1][1]);
            return (uint16_t)(sheet[i - 1][0] + f * ((double)sheet[i][0] - sheet[i - 1][0]) + 0.5);
        }
    }
    return sheet[NSHEET - 1][0];
}

static void test_table_points_exact(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < NSHEET; i++) {
        uint8_t cm = os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(sheet[i][0]));
        assert_int_equal(cm, sheet[i][1]);
    }
}

/* The GP2D12's output from sources other than the table's points
 * (/work/shared/notes, sensors 2.1):
 *  - the datasheet's typical figures: 0.4 V at 80 cm, and 2.0 V more at
 *    10 cm;
 *  - the inverse fit hobbyists use for the typical part on a 10-bit A/D
 *    converter at 5 V, range_mm = 67870 / (adc - 3) - 40.
 * Between the table's points the firmware interpolates straight lines;
 * the true curve bends between them.  The readings must follow the fit
 * within 5 % of the distance plus 1 cm (one A/D step is about 1.3 cm at
 * 80 cm); the "28 cm" the source table has at 1140 mV would miss by 11 %.
 * Past 80 cm the fit is not the datasheet's, so only the order is checked. */
static uint16_t fit_mv(double cm)
{
    double adc = 6787.0 / (cm + 4.0) + 3.0; /* the fit solved for the counts, cm */
    return (uint16_t)(adc * 5000.0 / 1024.0 + 0.5);
}

static void test_table_follows_the_datasheet_curve(void **state)
{
    double cm;
    uint8_t last = 0;
    (void)state;
    for (cm = 10.0; cm <= 80.0; cm += 0.5) {
        uint8_t got = os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(fit_mv(cm)));
        double tol = 0.05 * cm + 1.0;
        if (got < cm - tol || got > cm + tol) fail_msg("%.1f cm (%u mV) reads %u cm", cm, fit_mv(cm), got);
    }
    /* the datasheet's typical output at its two ends, within 10 % */
    assert_in_range(os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(400)), 72, 88);
    assert_in_range(os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(2400)), 9, 11);
    /* further never reads nearer, to the end of the table */
    for (cm = 10.0; cm <= 120.0; cm += 0.5) {
        uint8_t got = os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(curve_mv(cm)));
        assert_true(got >= last);
        last = got;
    }
}

static void test_out_of_range(void **state)
{
    (void)state;
    /* closer than 10 cm the curve folds back; the mounting prevents it */
    assert_int_equal(os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(2700)), 10);
    assert_int_equal(os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(305)), 120);
    assert_int_equal(os_ir_lookup(os_ir_typical, os_ir_typical_len, C167_ADC_COUNTS(290)), IR_NONE);
    assert_int_equal(os_ir_lookup(os_ir_typical, os_ir_typical_len, 0), IR_NONE);
}

static void test_readings_through_the_converter(void **state)
{
    static const uint8_t want[5] = {20, 45, 60, 75, 30};
    uint8_t s;
    (void)state;
    os_test_boot(NULL);
    assert_int_equal(os_ir_cm(0), IR_NONE); /* nothing yet */
    for (s = 0; s < 5; s++) board_in()->ir_mv[s] = curve_mv(want[s]);
    board_run_ms(100);
    for (s = 0; s < 5; s++) assert_int_equal(os_ir_cm(s), want[s]);
    for (s = 0; s < 5; s++) board_in()->ir_mv[s] = 100; /* nothing there */
    board_run_ms(100);
    for (s = 0; s < 5; s++) assert_int_equal(os_ir_cm(s), IR_NONE);
}

static void test_ten_sample_average(void **state)
{
    int t;
    int changes = 0;
    int at[8];
    int reached = -1;
    uint8_t prev;
    uint8_t mid = 0;
    (void)state;
    os_test_boot(NULL);
    board_in()->ir_mv[0] = curve_mv(80);
    board_run_ms(200);
    assert_int_equal(os_ir_cm(0), 80);
    board_in()->ir_mv[0] = curve_mv(20);
    prev = os_ir_cm(0);
    for (t = 1; t <= 120; t++) {
        board_tick();
        if (os_ir_cm(0) != prev) {
            prev = os_ir_cm(0);
            if (changes < 8) at[changes] = t;
            changes++;
            if (prev > 20 && prev < 80) mid = prev;
            if (prev == 20 && reached < 0) reached = t;
        }
    }
    /* new readings come 35 ms apart (every fifth 7 ms sample) ... */
    assert_in_range(changes, 2, 3);
    for (t = 1; t < changes; t++) assert_int_equal(at[t] - at[t - 1], 35);
    /* ... and average the last ten: the step shows half way first, and
     * the new distance alone only once ten new samples (63 ms) are in */
    assert_true(mid > 20 && mid < 80);
    assert_in_range(reached, 63, 105);
    assert_int_equal(os_ir_cm(0), 20);
}

static const OsIrPoint shifted[] = {
    {C167_ADC_COUNTS(2450), 15}, {C167_ADC_COUNTS(420), 85}, {C167_ADC_COUNTS(305), 125},
};

static void test_per_sensor_tables(void **state)
{
    uint8_t s;
    (void)state;
    os_test_boot(NULL);
    os_ir_set_table(2, shifted, 3);
    for (s = 0; s < 5; s++) board_in()->ir_mv[s] = 420;
    board_run_ms(100);
    assert_int_equal(os_ir_cm(1), 80);
    assert_int_equal(os_ir_cm(2), 85);
    assert_int_equal(os_ir_cm(3), 80);
}

/* ---- temperature -------------------------------------------------------- */

static void settle(uint16_t mv)
{
    board_in()->temp_mv = mv;
    board_run_ms(700); /* a sample every 500 ms, checked every 100 ms */
}

static void test_fan_threshold(void **state)
{
    (void)state;
    os_test_boot(NULL);
    settle(395);
    assert_false(board_out()->fan);
    assert_in_range(os_temp_dc(), 390, 400);
    settle(420);
    assert_true(board_out()->fan);
    settle(385); /* inside the hysteresis */
    assert_true(board_out()->fan);
    settle(370);
    assert_false(board_out()->fan);
}

static void test_motors_off_when_hot(void **state)
{
    (void)state;
    os_test_boot(NULL);
    settle(300);
    os_mv_go(5, 0);
    board_run_ms(500);
    assert_int_equal(board_out()->motor_mode[0], OS_HB_FORWARD);
    settle(1020);
    assert_true(os_hb_inhibited());
    assert_int_equal(board_out()->motor_mode[0], OS_HB_FREEWHEEL);
    assert_int_equal(board_out()->motor_mode[1], OS_HB_FREEWHEEL);
    assert_true(board_out()->fan);
    os_mv_go(9, 0); /* asked again: still off */
    board_run_ms(500);
    assert_int_equal(board_out()->motor_duty[0], 0);
    settle(970);
    assert_true(os_hb_inhibited());
    settle(900);
    assert_false(os_hb_inhibited());
    os_mv_go(5, 0);
    board_run_ms(500);
    assert_int_equal(board_out()->motor_mode[1], OS_HB_FORWARD);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_channel_rates),
        cmocka_unit_test(test_conversions_chain_from_the_interrupt),
        cmocka_unit_test(test_restart_after_a_lost_interrupt),
        cmocka_unit_test(test_table_points_exact),
        cmocka_unit_test(test_table_follows_the_datasheet_curve),
        cmocka_unit_test(test_out_of_range),
        cmocka_unit_test(test_readings_through_the_converter),
        cmocka_unit_test(test_ten_sample_average),
        cmocka_unit_test(test_per_sensor_tables),
        cmocka_unit_test(test_fan_threshold),
        cmocka_unit_test(test_motors_off_when_hot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
