/* Queues between interrupt level and the main loop: overflow, flush on
 * request, the serial path through ASC0, and the system monitor (queue
 * flushing, deadlines and remedies, the periodic status record). */
#include "os_test.h"

#include "os/os_adc.h"
#include "os/os_krnl.h"
#include "os/os_monitor.h"
#include "os/port/os_port.h"
#include "os/os_queue.h"
#include "os/os_link.h"
#include "os/os_serial.h"

static void test_ring_overflow(void **state)
{
    uint8_t buf[8];
    OsQueue q;
    uint8_t b;
    int i;
    const uint8_t five[5] = {1, 2, 3, 4, 5};
    (void)state;
    os_queue_init(&q, buf, sizeof buf);
    for (i = 0; i < 7; i++) assert_true(os_queue_put(&q, (uint8_t)i));
    assert_false(os_queue_put(&q, 99)); /* one slot always stays free */
    assert_int_equal(q.dropped, 1);
    assert_int_equal(os_queue_count(&q), 7);
    assert_false(os_queue_write(&q, five, 1)); /* all or nothing */
    for (i = 0; i < 3; i++) {
        assert_true(os_queue_get(&q, &b));
        assert_int_equal(b, i);
    }
    assert_false(os_queue_write(&q, five, 4));
    assert_true(os_queue_write(&q, five, 3));
    assert_true(os_queue_peek(&q, 4, &b));
    assert_int_equal(b, 1);
    assert_false(os_queue_peek(&q, 7, &b));
    assert_int_equal(q.dropped, 1 + 1 + 4);
}

static void test_flush_is_done_by_the_consumer(void **state)
{
    uint8_t buf[16];
    OsQueue q;
    uint8_t b;
    (void)state;
    os_queue_init(&q, buf, sizeof buf);
    assert_true(os_queue_put(&q, 1));
    assert_true(os_queue_put(&q, 2));
    os_queue_request_flush(&q);
    assert_int_equal(os_queue_count(&q), 2); /* the producer side waits */
    assert_false(os_queue_get(&q, &b));
    assert_int_equal(q.flushes, 1);
    assert_true(os_queue_put(&q, 3));
    assert_true(os_queue_get(&q, &b));
    assert_int_equal(b, 3);
}

static void test_serial_both_ways(void **state)
{
    const uint8_t msg[10] = {0, 1, 2, 0x7E, 0x7D, 0xFF, 6, 7, 8, 9};
    uint8_t got[16];
    int n;
    (void)state;
    os_test_boot(NULL);
    /* in: ten bytes that are no radio frame reach the link's deframer,
     * which skips them */
    assert_int_equal(board_radio_send(msg, 10), 10);
    board_run_ms(12); /* 10 bytes at 9600 baud: 10.4 ms */
    assert_int_equal(os_link_uart_stats()->garbage + os_link_uart_stats()->errors, 10);
    assert_int_equal(os_ser_rx_level(), 0);
    /* out: queued bytes leave at the line's pace */
    assert_true(os_ser_write(msg, 10));
    board_run_ms(9);
    n = board_radio_recv(got, 16);
    assert_in_range(n, 7, 9);
    board_run_ms(3);
    n += board_radio_recv(got + n, (uint16_t)(16 - n));
    assert_int_equal(n, 10);
    assert_memory_equal(got, msg, 10);
}

static uint8_t watched_buf[64];
static OsQueue watched;

static void watch_one(void)
{
    os_queue_init(&watched, watched_buf, sizeof watched_buf);
    assert_true(os_mon_watch_queue(&watched, OS_MON_F_AUXQ_FLUSHED));
}

static const RobotAi watch_hooks = { .init = watch_one };

static void test_monitor_flushes_a_full_queue(void **state)
{
    uint8_t junk[60];
    OsMonStatus st;
    uint8_t b;
    (void)state;
    os_test_boot(&watch_hooks);
    memset(junk, 0x55, sizeof junk);
    /* 47 bytes: three quarters of 64 is the limit, not yet over it */
    assert_true(os_queue_write(&watched, junk, 47));
    os_test_chip_ms(110);
    assert_int_equal(os_mon_history() & OS_MON_F_AUXQ_FLUSHED, 0);
    assert_true(os_queue_write(&watched, junk, 2));
    os_test_chip_ms(100);
    assert_true(os_mon_flags() & OS_MON_F_AUXQ_FLUSHED);
    assert_int_equal(os_queue_count(&watched), 49); /* the consumer flushes ... */
    assert_false(os_queue_get(&watched, &b));       /* ... at its next get */
    assert_int_equal(watched.flushes, 1);
    os_test_chip_ms(1000);
    assert_true(os_mon_status_due());
    os_mon_status_take(&st);
    assert_true(st.flags & OS_MON_F_AUXQ_FLUSHED); /* the PC hears of it */
    assert_false(os_mon_status_due());
    assert_int_equal(os_mon_flags() & OS_MON_F_AUXQ_FLUSHED, 0); /* reported once */
    assert_true(os_mon_history() & OS_MON_F_AUXQ_FLUSHED);
}

static void test_monitor_flushes_a_full_tx_queue(void **state)
{
    uint8_t big[450];
    uint8_t out[512];
    uint16_t n;
    (void)state;
    os_test_boot(NULL);
    memset(big, 0xA5, sizeof big);
    board_run_ms(99);
    assert_true(os_ser_write(big, sizeof big));
    board_run_ms(1000);
    n = board_radio_recv(out, sizeof out);
    assert_true(os_mon_history() & OS_MON_F_TXQ_FLUSHED);
    assert_true(n < 20); /* the rest was dropped, not sent */
    assert_int_equal(os_ser_tx_level(), 0);
}

static void test_deadlines_and_remedies(void **state)
{
    uint32_t before;
    (void)state;
    os_test_boot(NULL);
    board_run_ms(20);
    /* break the A/D chain: the completion interrupt is lost */
    SFR(ADCIC) &= (uint16_t)~C167_IC_IE;
    board_run_ms(20);
    SFR(ADCIC) &= (uint16_t)~C167_IC_IR;
    SFR(ADCIC) |= C167_IC_IE;
    before = os_adc_conversions();
    board_run_ms(50);
    assert_int_equal(os_adc_conversions(), before); /* stuck "busy" */
    board_run_ms(200);
    assert_true(os_mon_history() & OS_MON_F_ADC_STALL);
    assert_true(os_adc_conversions() > before + 10); /* restarted */
    /* the main loop stops (the chip runs on, the loop is not called) */
    assert_int_equal(os_mon_history() & OS_MON_F_MAIN_STALL, 0);
    os_test_chip_ms(400);
    assert_true(os_mon_history() & OS_MON_F_MAIN_STALL);
}

static void test_status_record(void **state)
{
    OsMonStatus st;
    (void)state;
    os_test_boot(NULL);
    c167_adc_set_mv(8, 450);
    os_mon_set_ai_status(ROBOT_STATUS_MAPPING, 7);
    os_test_chip_ms(999); /* no main loop: nobody takes the record */
    assert_false(os_mon_status_due());
    os_test_chip_ms(1);
    assert_true(os_mon_status_due()); /* once a second */
    os_mon_status_take(&st);
    assert_int_equal(st.ticks, 1000);
    assert_in_range(st.temp_dc, 445, 455);
    assert_true(st.flags & OS_MON_F_FAN_ON);
    assert_int_equal(st.ai_status, ROBOT_STATUS_MAPPING);
    assert_int_equal(st.ai_arg, 7);
    assert_int_equal(st.hb_faults, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ring_overflow),
        cmocka_unit_test(test_flush_is_done_by_the_consumer),
        cmocka_unit_test(test_serial_both_ways),
        cmocka_unit_test(test_monitor_flushes_a_full_queue),
        cmocka_unit_test(test_monitor_flushes_a_full_tx_queue),
        cmocka_unit_test(test_deadlines_and_remedies),
        cmocka_unit_test(test_status_record),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
