/* The sonar: echo capture (CC12) to distance, timeout (CC13), the 10 Hz
 * forward scan, and the 3-point scan's stepper plan, timing and
 * classification; a scan whose results overflow the ring (the main loop
 * stalled) still ends, and a scan whose sequencer stops times out. */
#define OS_TEST_RECORD_PW
#include "os_test.h"

#include "robot_api.h"
#include "os/os_monitor.h"
#include "os/port/os_port.h"
#include "os/os_sonar.h"

#define US_PER_CM 58.3

static void boot(void)
{
    os_test_boot(NULL);
    robot_platform_set(board_platform());
}

static void test_counts_to_cm(void **state)
{
    (void)state;
    /* one T1 count is 3.2 us */
    assert_int_equal(os_snr_counts_to_cm((uint16_t)(100 * US_PER_CM / 3.2 + 0.5)), 100);
    assert_int_equal(os_snr_counts_to_cm((uint16_t)(15 * US_PER_CM / 3.2 + 0.5)), 15);
    assert_int_equal(os_snr_counts_to_cm((uint16_t)(14 * US_PER_CM / 3.2)), 0);
    assert_int_equal(os_snr_counts_to_cm((uint16_t)(1000 * US_PER_CM / 3.2 + 0.5)), 1000);
    assert_int_equal(os_snr_counts_to_cm((uint16_t)(1010 * US_PER_CM / 3.2)), 0);
    assert_int_equal(os_snr_counts_to_cm(0xFFFF), 0);
}

static void test_forward_distance_from_capture(void **state)
{
    static const int cms[] = {20, 57, 143, 388, 999};
    int16_t d = -1;
    size_t i;
    (void)state;
    boot();
    assert_false(SNRGetFowardDistance(&d)); /* no reading yet */
    assert_int_equal(d, -1);
    for (i = 0; i < sizeof cms / sizeof cms[0]; i++) {
        board_in()->echo_us = (uint32_t)(cms[i] * US_PER_CM + 0.5);
        board_run_ms(250);
        assert_true(SNRGetFowardDistance(&d));
        assert_int_equal(d, cms[i]);
    }
    board_in()->echo_us = 0; /* nothing comes back: CC13 times out */
    board_run_ms(250);
    assert_false(SNRGetFowardDistance(&d));
    assert_int_equal(d, 999);
    board_in()->echo_us = 400; /* 7 cm: inside the blanking range */
    board_run_ms(250);
    assert_false(SNRGetFowardDistance(&d));
    /* 17 cm: inside the module's own blanking, heard only because the
     * firmware raised BINH after 0.9 ms */
    board_in()->echo_us = (uint32_t)(17 * US_PER_CM);
    board_run_ms(250);
    assert_true(SNRGetFowardDistance(&d));
    assert_int_equal(d, 17);
}

static void test_forward_scan_rate(void **state)
{
    uint32_t p0;
    int t;
    int last = -1;
    bool was = false;
    (void)state;
    boot();
    board_in()->echo_us = 5000;
    board_run_ms(50);
    p0 = board_out()->sonar_pings;
    for (t = 0; t < 2000; t++) {
        bool now;
        board_tick();
        now = board_out()->sonar_pinging;
        if (now && !was) {
            if (last >= 0) assert_int_equal(t - last, OS_SNR_PERIOD_MS);
            last = t;
        }
        was = now;
    }
    /* 10 a second, and never faster */
    assert_in_range(board_out()->sonar_pings - p0, 19, 20);
    assert_int_equal(board_out()->stepper_steps, 0);
}

/* The world for a 3-point scan: open to the right, a wall 51 cm ahead, an
 * enclosed area 206 cm to the left. */
static void scan_world(void)
{
    int16_t s = board_out()->stepper_steps;
    board_in()->echo_us = s < -12 ? 0u : (s > 12 ? 12000u : 3000u);
}

static void test_three_point_scan(void **state)
{
    int16_t kinds[3] = {9, 9, 9};
    int16_t where[40];
    int nping = 0;
    int t;
    bool was = false;
    int i;
    (void)state;
    boot();
    scan_world();
    board_run_ms(300); /* forward scanning */
    SNRGet3PointDistance(kinds);
    assert_int_equal(kinds[0], SNR_NONE);
    SNRSet3PointScan();
    assert_true(SNRIsBlocking());
    for (t = 0; t < 10000 && SNRIsBlocking(); t++) {
        bool now;
        scan_world();
        board_tick();
        now = board_out()->sonar_pinging;
        if (now && !was && nping < 40) where[nping++] = board_out()->stepper_steps;
        was = now;
    }
    assert_false(SNRIsBlocking());
    /* a forward ping may have been in flight when the scan started */
    if (nping == 34 && where[0] == 0) {
        memmove(where, where + 1, 33 * sizeof where[0]);
        nping--;
    }
    assert_int_equal(nping, 33);
    for (i = 0; i < 11; i++) {
        assert_int_equal(where[i], -30 + i);     /* -108 .. -72 degrees */
        assert_int_equal(where[11 + i], -5 + i); /* -18 .. +18 */
        assert_int_equal(where[22 + i], 20 + i); /* +72 .. +108 */
    }
    /* real time: 600 ms of moves between sweeps, 300 ms of single steps,
     * 33 settles of 30 ms and 33 pings of 3, 60 or 12 ms */
    {
        int min = 600 + 300 + 33 * 30 + 11 * (3 + 60 + 12);
        assert_in_range(t, min, min + 200);
    }
    assert_int_equal(pw_calls, 1);
    for (i = 0; i < PATHWAY_STEPS; i++) {
        assert_int_equal(pw_seen[PATHWAY_RIGHT][i], PATHWAY_NO_ECHO);
        assert_int_equal(pw_seen[PATHWAY_FORWARD][i], 51);
        assert_int_equal(pw_seen[PATHWAY_LEFT][i], 206);
    }
    SNRGet3PointDistance(kinds);
    assert_int_equal(kinds[SNR_RIGHT], SNR_HALLWAY);
    assert_int_equal(kinds[SNR_FORWARD], SNR_WALL);
    assert_int_equal(kinds[SNR_LEFT], SNR_UNKNOWN);
    /* then home and forward scanning again */
    for (t = 0; t < 1000; t++) {
        scan_world();
        board_tick();
    }
    assert_int_equal(board_out()->stepper_steps, 0);
    {
        int16_t d;
        assert_true(SNRGetFowardDistance(&d));
        assert_int_equal(d, 51);
    }
}

static void test_scan_restarted_mid_ping(void **state)
{
    int16_t where[40];
    int nping = 0;
    int t;
    bool was = false;
    (void)state;
    boot();
    scan_world();
    SNRSet3PointScan();
    /* wait for the 6th scan ping to be listening, then start again */
    for (t = 0; t < 5000; t++) {
        bool now;
        scan_world();
        board_tick();
        now = board_out()->sonar_pinging;
        if (now && !was && ++nping == 6) break;
        was = now;
    }
    assert_true(board_out()->sonar_pinging);
    SNRSet3PointScan();
    nping = 0;
    was = true;
    for (t = 0; t < 10000 && SNRIsBlocking(); t++) {
        bool now;
        scan_world();
        board_tick();
        now = board_out()->sonar_pinging;
        if (now && !was && nping < 40) where[nping++] = board_out()->stepper_steps;
        was = now;
    }
    assert_false(SNRIsBlocking());
    assert_int_equal(nping, 33); /* the whole new plan, from its start */
    assert_int_equal(where[0], -30);
    assert_int_equal(where[32], 30);
    assert_int_equal(pw_calls, 1);
    for (t = 0; t < PATHWAY_STEPS; t++) assert_int_equal(pw_seen[PATHWAY_FORWARD][t], 51);
}

static void test_reset_during_a_scan(void **state)
{
    int16_t kinds[3];
    int16_t d;
    (void)state;
    boot();
    board_in()->echo_us = 3000;
    SNRSet3PointScan();
    board_run_ms(700);
    assert_true(SNRIsBlocking());
    assert_true(board_out()->stepper_steps < 0);
    SNRReset();
    assert_false(SNRIsBlocking());
    assert_false(SNRGetFowardDistance(&d)); /* results cleared */
    SNRGet3PointDistance(kinds);
    assert_int_equal(kinds[1], SNR_NONE);
    board_run_ms(800);
    assert_int_equal(board_out()->stepper_steps, 0);
    assert_true(SNRGetFowardDistance(&d));
    assert_int_equal(pw_calls, 0);
    /* a scan can be abandoned for the forward scan too */
    SNRSet3PointScan();
    board_run_ms(200);
    SNRSetFowardScan();
    assert_false(SNRIsBlocking());
    board_run_ms(800);
    assert_int_equal(board_out()->stepper_steps, 0);
}

static void test_monitor_restarts_a_stalled_sonar(void **state)
{
    uint32_t p;
    int t;
    (void)state;
    boot();
    board_in()->echo_us = 0;
    for (t = 0; t < 300 && !board_out()->sonar_pinging; t++) board_tick();
    assert_true(board_out()->sonar_pinging);
    /* the timeout compare is lost while listening for an echo that will
     * never come: nothing in the sequencer would ever move again */
    SFR(CCM3) &= (uint16_t)~C167_CCM_FIELD(13, 0xFu);
    p = os_snr_pings();
    board_run_ms(400);
    assert_int_equal(os_snr_pings(), p);
    assert_int_equal(os_mon_history() & OS_MON_F_SONAR_STALL, 0);
    board_run_ms(400);
    assert_true(os_mon_history() & OS_MON_F_SONAR_STALL);
    board_run_ms(300);
    assert_true(os_snr_pings() > p + 2);
}

static void test_scan_ends_when_its_results_are_dropped(void **state)
{
    int t;
    int i;
    (void)state;
    boot();
    scan_world();
    board_run_ms(300);
    SNRSet3PointScan();
    pw_calls = 0;
    /* the main loop is stuck (a long AI step) for the whole scan: the
     * ring holds 7 results and the rest, the last point among them, are
     * dropped */
    for (t = 0; t < 4000; t++) {
        scan_world();
        board_tick_chip();
    }
    assert_true(os_snr_dropped() >= 33 - 7);
    assert_int_equal(pw_calls, 0);
    /* the main loop comes back: the scan ends at once with what it has */
    board_tick();
    assert_false(SNRIsBlocking());
    assert_int_equal(pw_calls, 1);
    assert_true(os_mon_history() & OS_MON_F_AUXQ_FLUSHED);
    /* the forward sweep (51 cm) came after the ring was full: no echo */
    for (i = 0; i < PATHWAY_STEPS; i++) assert_int_equal(pw_seen[PATHWAY_FORWARD][i], PATHWAY_NO_ECHO);
    assert_int_equal(os_snr_scan_timeouts(), 0);
    /* and the next scan, with the main loop running, is whole */
    SNRSet3PointScan();
    for (t = 0; t < 10000 && SNRIsBlocking(); t++) {
        scan_world();
        board_tick();
    }
    assert_false(SNRIsBlocking());
    assert_int_equal(pw_calls, 2);
    for (i = 0; i < PATHWAY_STEPS; i++) assert_int_equal(pw_seen[PATHWAY_FORWARD][i], 51);
}

static void test_scan_times_out(void **state)
{
    int t;
    (void)state;
    boot();
    scan_world();
    board_run_ms(300);
    pw_calls = 0;
    SNRSet3PointScan();
    board_run_ms(50);
    /* the stepper's compare interrupt is lost for good (the monitor's
     * remedy re-arms the compare, not the interrupt enable) */
    SFR(CC4IC) &= (uint16_t)~C167_IC_IE;
    for (t = 0; t < 10000 && SNRIsBlocking(); t++) board_tick();
    assert_false(SNRIsBlocking());
    assert_in_range(t + 50, OS_SNR_SCAN_TIMEOUT_MS - 1, OS_SNR_SCAN_TIMEOUT_MS + 1);
    assert_int_equal(os_snr_scan_timeouts(), 1);
    assert_int_equal(pw_calls, 1);
    assert_true(os_mon_history() & OS_MON_F_AUXQ_FLUSHED);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts_to_cm),
        cmocka_unit_test(test_forward_distance_from_capture),
        cmocka_unit_test(test_forward_scan_rate),
        cmocka_unit_test(test_three_point_scan),
        cmocka_unit_test(test_scan_restarted_mid_ping),
        cmocka_unit_test(test_reset_during_a_scan),
        cmocka_unit_test(test_monitor_restarts_a_stalled_sonar),
        cmocka_unit_test(test_scan_ends_when_its_results_are_dropped),
        cmocka_unit_test(test_scan_times_out),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
