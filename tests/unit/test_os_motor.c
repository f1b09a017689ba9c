/* The H-bridge truth table on the PWM pins, the forward ramp, MVTurn's
 * 85% start, blocking moves ending on encoder counts or timing out, the
 * shaft-encoder counters, and the bridges' status flags. */
#include "os_test.h"

#include "robot_api.h"
#include "os/os_enc.h"
#include "os/os_hbridge.h"
#include "os/os_monitor.h"
#include "os/os_move.h"
#include "os/port/os_port.h"

static const OsBoardOut *out(void) { return board_out(); }

static void boot(void)
{
    os_test_boot(NULL);
    robot_platform_set(board_platform());
}

static void test_truth_table(void **state)
{
    static const struct {
        uint8_t mode;
        uint16_t duty;
        uint16_t pw_fwd, pw_rev; /* PWx written: high for (PP+1-PW) counts */
        uint8_t pin_mode;
        uint16_t pin_duty;
    } rows[] = {
        {OS_HB_FORWARD, 600, 400, 1000, OS_HB_FORWARD, 600},
        {OS_HB_REVERSE, 250, 1000, 750, OS_HB_REVERSE, 250},
        {OS_HB_FREEWHEEL, 700, 1000, 1000, OS_HB_FREEWHEEL, 0},
        {OS_HB_BRAKE, 0, 0, 0, OS_HB_BRAKE, 1000},
    };
    size_t i;
    (void)state;
    boot();
    for (i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        os_hb_set(OS_HB_LEFT, rows[i].mode, rows[i].duty);
        os_hb_set(OS_HB_RIGHT, rows[i].mode, rows[i].duty);
        board_tick();
        assert_int_equal(SFR_AT(C167_ADDR_PWN(0)), rows[i].pw_fwd);
        assert_int_equal(SFR_AT(C167_ADDR_PWN(1)), rows[i].pw_rev);
        assert_int_equal(SFR_AT(C167_ADDR_PWN(2)), rows[i].pw_fwd);
        assert_int_equal(SFR_AT(C167_ADDR_PWN(3)), rows[i].pw_rev);
        assert_int_equal(out()->motor_mode[0], rows[i].pin_mode);
        assert_int_equal(out()->motor_duty[0], rows[i].pin_duty);
        assert_int_equal(out()->motor_mode[1], rows[i].pin_mode);
    }
    assert_int_equal(SFR(PWMCON0) & 0xF, 0xF); /* all four timers run */
    assert_int_equal(SFR(PWMCON1) & 0xF, 0xF); /* all four outputs on */
}

static void test_forward_ramps_up(void **state)
{
    int t;
    uint16_t last = 0;
    int reached = -1;
    (void)state;
    boot();
    MVGoFoward(9);
    for (t = 1; t <= 1000; t++) {
        uint16_t d;
        board_tick();
        d = out()->motor_duty[0];
        assert_int_equal(out()->motor_duty[1], d);
        assert_true(d >= last);
        /* never a jump: the first step starts from the floor */
        assert_true((unsigned)(d - last) <= (last == 0 ? OS_MV_RAMP_FLOOR : 0u) + OS_MV_RAMP_STEP);
        if (d == 1000 && reached < 0) reached = t;
        last = d;
    }
    assert_int_equal(out()->motor_mode[0], OS_HB_FORWARD);
    /* from 100 to 1000 permille in steps of 24 every 20 ms: 38 steps */
    assert_in_range(reached, 37 * 20, 38 * 20 + 1);
    MVGoFoward(2); /* slowing down is immediate */
    board_run_ms(OS_MV_RAMP_MS);
    assert_int_equal(out()->motor_duty[0], os_mv_duty_for(2));
    MVGoFoward(-4); /* reversing starts from standstill */
    board_run_ms(OS_MV_RAMP_MS);
    assert_int_equal(out()->motor_mode[0], OS_HB_REVERSE);
    assert_int_equal(out()->motor_duty[0], OS_MV_RAMP_FLOOR + OS_MV_RAMP_STEP);
    board_run_ms(400);
    assert_int_equal(out()->motor_duty[0], os_mv_duty_for(4));
}

static void test_speed_table_and_correction(void **state)
{
    (void)state;
    boot();
    assert_int_equal(os_mv_duty_for(0), 0);
    assert_int_equal(os_mv_duty_for(1), 200);
    assert_int_equal(os_mv_duty_for(9), 1000);
    assert_int_equal(os_mv_duty_for(-5), 600);
    assert_int_equal(os_mv_duty_for(40), 1000); /* clamped */
    assert_int_equal(os_mv_wa_offset(9), 50);  /* 9 * 5.546 */
    assert_int_equal(os_mv_wa_offset(-3), -17);
    assert_int_equal(os_mv_wa_offset(20), 50); /* clamped */
    MVGoFowardWA(5, 9); /* counter-clockwise: the right track faster */
    board_run_ms(700);
    assert_int_equal(out()->motor_duty[0], 600 - 50);
    assert_int_equal(out()->motor_duty[1], 600 + 50);
    MVAllStop(); /* dead stop, no ramp down */
    board_tick();
    assert_int_equal(out()->motor_mode[0], OS_HB_BRAKE);
    assert_int_equal(out()->motor_mode[1], OS_HB_BRAKE);
    board_run_ms(100);
    assert_int_equal(out()->motor_mode[0], OS_HB_BRAKE);
}

static void test_turn_starts_at_85_percent(void **state)
{
    int t;
    (void)state;
    boot();
    MVTurn(20);
    board_tick();
    assert_true(MVIsBlocking());
    assert_int_equal(out()->motor_mode[0], OS_HB_REVERSE); /* CCW: left back */
    assert_int_equal(out()->motor_mode[1], OS_HB_FORWARD);
    assert_int_equal(out()->motor_duty[0], 850);
    assert_int_equal(out()->motor_duty[1], 850);
    /* the right track turns twice as fast: it stops first */
    for (t = 0; t < 10; t++) {
        board_in()->enc_edges[0] = 1;
        board_in()->enc_edges[1] = 2;
        board_tick();
    }
    assert_int_equal(out()->motor_mode[1], OS_HB_BRAKE);
    assert_int_equal(out()->motor_mode[0], OS_HB_REVERSE);
    assert_true(MVIsBlocking());
    for (t = 0; t < 10; t++) {
        board_in()->enc_edges[0] = 1;
        board_in()->enc_edges[1] = 0;
        board_tick();
    }
    assert_false(MVIsBlocking());
    assert_int_equal(out()->motor_mode[0], OS_HB_BRAKE);
    /* the encoders counted each track's own way */
    assert_int_equal(SEGetTick1(), -20);
    assert_int_equal(SEGetTick2(), 20);
    MVTurn(-5);
    board_tick();
    assert_int_equal(out()->motor_mode[0], OS_HB_FORWARD);
    assert_int_equal(out()->motor_mode[1], OS_HB_REVERSE);
}

/* A crude world: each track moves one encoder edge per ms for every
 * 250 permille of duty above a 10% dead band. */
static uint32_t world_edges;
static void world_tick(void)
{
    int m;
    for (m = 0; m < 2; m++) {
        uint16_t d = out()->motor_duty[m];
        uint8_t mode = out()->motor_mode[m];
        uint16_t e = 0;
        if ((mode == OS_HB_FORWARD || mode == OS_HB_REVERSE) && d > 100) e = (uint16_t)((d - 100) / 250);
        board_in()->enc_edges[m] = e;
        if (m == 0) world_edges += e;
    }
    board_tick();
}

static void test_go_ticks_stops_on_the_count(void **state)
{
    int t;
    (void)state;
    boot();
    world_edges = 0;
    SEResetTick1();
    MVGoFowardT(9, 100);
    for (t = 0; t < 3000 && MVIsBlocking(); t++) world_tick();
    world_tick(); /* the braked robot stands still */
    assert_false(MVIsBlocking());
    /* stopped within a tick of the count: at most 3 edges a tick */
    assert_in_range(world_edges, 100, 103);
    assert_int_equal(out()->motor_mode[0], OS_HB_BRAKE);
    assert_int_equal(out()->motor_mode[1], OS_HB_BRAKE);
    board_run_ms(100);
    assert_int_equal(SEGetTick1(), (int16_t)world_edges);
    assert_int_equal(os_mv_timeouts(), 0);
}

static void test_blocking_move_times_out(void **state)
{
    int t;
    (void)state;
    boot();
    MVGoFowardT(5, 50); /* expected 2.4 s; a stalled robot never gets there */
    for (t = 0; t < 20000 && MVIsBlocking(); t++) board_tick();
    /* twice the expected time plus three seconds */
    assert_in_range(t, 2 * 2400 + 3000 - 2, 2 * 2400 + 3000 + 2);
    assert_int_equal(os_mv_timeouts(), 1);
    assert_true(os_mon_history() & OS_MON_F_MV_TIMEOUT);
    assert_int_equal(out()->motor_mode[0], OS_HB_BRAKE);
}

static void test_reset_clears_blocking(void **state)
{
    (void)state;
    boot();
    MVTurn(100);
    board_run_ms(10);
    assert_true(MVIsBlocking());
    MVAllStop(); /* stops the motors, clears nothing else */
    board_run_ms(10);
    assert_true(MVIsBlocking());
    assert_int_equal(out()->motor_mode[0], OS_HB_BRAKE);
    MVReset();
    assert_false(MVIsBlocking());
    board_run_ms(10);
    assert_int_equal(os_mv_timeouts(), 0);
}

static void test_encoder_counters(void **state)
{
    int t;
    (void)state;
    boot();
    MVGoFoward(3);
    board_in()->enc_edges[0] = 37;
    board_in()->enc_edges[1] = 12;
    board_tick();
    board_in()->enc_edges[0] = 0;
    board_in()->enc_edges[1] = 0;
    board_tick();
    assert_int_equal(SEGetTick1(), 37);
    assert_int_equal(SEGetTick2(), 12);
    SEResetTick1(); /* the counters are independent */
    assert_int_equal(SEGetTick1(), 0);
    assert_int_equal(SEGetTick2(), 12);
    MVGoFoward(-3);
    board_tick(); /* edges of that tick still belong to the old direction */
    board_in()->enc_edges[0] = 5;
    board_in()->enc_edges[1] = 20;
    board_tick();
    board_in()->enc_edges[0] = 0;
    board_in()->enc_edges[1] = 0;
    board_tick();
    assert_int_equal(SEGetTick1(), -5);
    assert_int_equal(SEGetTick2(), -8);
    MVAllStop(); /* a braked track keeps the sign it was driven with */
    board_in()->enc_edges[1] = 2;
    board_tick();
    board_in()->enc_edges[1] = 0;
    board_tick();
    assert_int_equal(SEGetTick2(), -10);
    /* 40000 edges: the GPT timer and the int16 counter both wrap */
    MVGoFoward(3);
    board_tick();
    SEResetTick2();
    for (t = 0; t < 400; t++) {
        board_in()->enc_edges[1] = 100;
        board_tick();
    }
    board_in()->enc_edges[1] = 0;
    board_tick();
    assert_int_equal(SEGetTick2(), (int16_t)40000);
}

static void test_bridge_status_flags(void **state)
{
    (void)state;
    boot();
    board_run_ms(200);
    assert_int_equal(os_hb_faults(), 0);
    assert_int_equal(os_mon_history() & OS_MON_F_HB_FAULT, 0);
    board_in()->hb_fault[1] = true;
    board_run_ms(200);
    assert_int_equal(os_hb_faults(), 2);
    assert_true(os_mon_history() & OS_MON_F_HB_FAULT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_truth_table),
        cmocka_unit_test(test_forward_ramps_up),
        cmocka_unit_test(test_speed_table_and_correction),
        cmocka_unit_test(test_turn_starts_at_85_percent),
        cmocka_unit_test(test_go_ticks_stops_on_the_count),
        cmocka_unit_test(test_blocking_move_times_out),
        cmocka_unit_test(test_reset_clears_blocking),
        cmocka_unit_test(test_encoder_counters),
        cmocka_unit_test(test_bridge_status_flags),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
