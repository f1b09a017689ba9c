/* The kernel scheduler on the simulated C167: the 1 ms CC1 interrupt,
 * scheduling blocks at their periods, the two tick counters, the blink. */
#include "os_test.h"

#include "os/os_krnl.h"

#define NTASK 4
static const uint16_t periods[NTASK] = {1, 7, 35, 250};
static uint32_t runs[NTASK][40];
static int nruns[NTASK];

static void rec(int i)
{
    if (nruns[i] < 40) runs[i][nruns[i]] = os_krnl_ticks();
    nruns[i]++;
}
static void t0(void) { rec(0); }
static void t1(void) { rec(1); }
static void t2(void) { rec(2); }
static void t3(void) { rec(3); }

static void add_tasks(void)
{
    static const OsTaskFn fns[NTASK] = {t0, t1, t2, t3};
    int i;
    memset(nruns, 0, sizeof nruns);
    for (i = 0; i < NTASK; i++) assert_true(os_krnl_add(fns[i], periods[i], periods[i]));
}

static const RobotAi task_hooks = { .init = add_tasks };

static void test_one_interrupt_per_ms(void **state)
{
    (void)state;
    os_test_boot(NULL);
    board_run_ms(1000);
    /* T0 at fCPU/8 with CC1 stepping 2500 counts: exactly one a tick */
    assert_int_equal(os_krnl_isr_count(), 1000);
    assert_int_equal(os_krnl_ticks(), 1000);
    assert_int_equal(c167_host_errors(), 0);
}

static void test_blocks_run_at_their_periods(void **state)
{
    int i;
    int k;
    (void)state;
    os_test_boot(&task_hooks);
    board_run_ms(1000);
    for (i = 0; i < NTASK; i++) {
        assert_int_equal(nruns[i], 1000 / periods[i]);
        assert_int_equal(runs[i][0], periods[i]);
        for (k = 1; k < nruns[i] && k < 40; k++) {
            /* the kernel is exact: not merely within one tick */
            assert_int_equal(runs[i][k] - runs[i][k - 1], periods[i]);
        }
    }
}

static void test_table_full(void **state)
{
    int added = 0;
    (void)state;
    os_test_boot(NULL);
    while (os_krnl_add(t0, 1000, 1000)) added++;
    assert_true(added > 0);
    assert_false(os_krnl_add(t0, 10, 10));
    assert_false(os_krnl_add(NULL, 10, 10));
}

static void test_tick_counters(void **state)
{
    const RobotPlatform *p;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    board_run_ms(999);
    assert_int_equal(KRNLGetTicks(), 999);
    board_tick();
    assert_int_equal(KRNLGetTicks(), 0); /* wraps at 1000 */
    assert_int_equal(KRNLGetTicksL(), 1000);
    board_run_ms(2345);
    assert_int_equal(KRNLGetTicks(), 345);
    assert_int_equal(KRNLGetTicksL(), 3345);
    p = robot_platform_set(NULL);
    assert_ptr_equal(p, board_platform());
}

static void test_led_blinks_twice_a_second(void **state)
{
    int toggles = 0;
    bool last;
    int t;
    int first = -1;
    (void)state;
    os_test_boot(NULL);
    last = board_out()->led;
    for (t = 1; t <= 2000; t++) {
        board_tick();
        if (board_out()->led != last) {
            last = board_out()->led;
            toggles++;
            if (first < 0) first = t;
            assert_int_equal(t % 250, 0);
        }
    }
    assert_int_equal(first, 250);
    assert_int_equal(toggles, 8); /* on and off twice a second for 2 s */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_interrupt_per_ms),
        cmocka_unit_test(test_blocks_run_at_their_periods),
        cmocka_unit_test(test_table_full),
        cmocka_unit_test(test_tick_counters),
        cmocka_unit_test(test_led_blinks_twice_a_second),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
