/* The PS/2 mouse: the bit-banged start sequence against a pin-level mouse,
 * then SSC reception and decoding of movement packets. */
#include "os_test.h"

#include "os/os_enc.h"
#include "os/os_monitor.h"
#include "os/os_mouse.h"
#include "os/os_move.h"
#include "os/os_hbridge.h"

static int streaming(void) { return os_mouse_streaming(); }

static void test_start_sequence(void **state)
{
    uint8_t cmds[16];
    uint8_t n;
    long t;
    (void)state;
    os_test_boot(NULL);
    t = os_test_run_until(streaming, 2000);
    assert_true(t > 0);
    /* 100 ms power-up wait + 50 ms self-test + frames: well under 300 ms */
    assert_in_range(t, 150, 300);
    n = board_mouse_commands(cmds, sizeof cmds);
    assert_int_equal(n, 3);
    assert_int_equal(cmds[0], 0xFF); /* reset */
    assert_int_equal(cmds[1], 0xEA); /* stream mode */
    assert_int_equal(cmds[2], 0xF4); /* enable reporting */
    assert_true(board_mouse_reporting());
    assert_int_equal(os_mon_history() & OS_MON_F_MOUSE_FAIL, 0);
    assert_int_equal(c167_host_errors(), 0);
}

static void test_no_mouse_fails_and_flags(void **state)
{
    (void)state;
    os_test_boot(NULL);
    board_in()->mouse_absent = true;
    board_run_ms(5000);
    assert_int_equal(os_mouse_state(), OS_MOUSE_FAILED);
    assert_true(os_mon_history() & OS_MON_F_MOUSE_FAIL);
    /* the polling timer is off again: no CC2 interrupts after failing */
    {
        uint32_t n = c167_host_isr_count(C167_TRAP_CC2);
        board_run_ms(100);
        assert_int_equal(c167_host_isr_count(C167_TRAP_CC2), n);
    }
}

static void test_retry_after_a_bad_reply(void **state)
{
    uint8_t cmds[16];
    uint8_t n;
    (void)state;
    os_test_boot(NULL);
    board_mouse_corrupt(1); /* the first ACK arrives with bad parity */
    assert_true(os_test_run_until(streaming, 3000) > 0);
    n = board_mouse_commands(cmds, sizeof cmds);
    assert_int_equal(n, 4);
    assert_int_equal(cmds[0], 0xFF);
    assert_int_equal(cmds[1], 0xFF); /* sent again */
    assert_int_equal(cmds[2], 0xEA);
    assert_int_equal(cmds[3], 0xF4);
}

static void test_decode_signs_and_overflow(void **state)
{
    OsMouseMotion m;
    const uint8_t right_up[3] = {0x08, 10, 20};
    const uint8_t left_down[3] = {0x38, 0xF6, 0xEC};  /* -10, -20 */
    const uint8_t extremes[3] = {0x18, 0x00, 0xFF};   /* -256, +255 */
    const uint8_t ovf[3] = {0x48 | 0x01, 0xFF, 0x00}; /* X overflow, left button */
    const uint8_t not_first[3] = {0x00, 1, 2};
    (void)state;
    assert_true(os_mouse_decode(right_up, &m));
    assert_int_equal(m.dx, 10);
    assert_int_equal(m.dy, 20);
    assert_false(m.overflow);
    assert_true(os_mouse_decode(left_down, &m));
    assert_int_equal(m.dx, -10);
    assert_int_equal(m.dy, -20);
    assert_true(os_mouse_decode(extremes, &m));
    assert_int_equal(m.dx, -256);
    assert_int_equal(m.dy, 255);
    assert_true(os_mouse_decode(ovf, &m));
    assert_true(m.overflow);
    assert_int_equal(m.buttons, 1);
    assert_false(os_mouse_decode(not_first, &m));
}

static void move_mouse(int16_t dx, int16_t dy, int ms)
{
    int t;
    for (t = 0; t < ms; t++) {
        board_in()->mouse_dx = dx;
        board_in()->mouse_dy = dy;
        board_tick();
    }
    board_in()->mouse_dx = 0;
    board_in()->mouse_dy = 0;
    board_run_ms(30); /* the last report and its decoding */
}

static void test_stream_accumulates(void **state)
{
    (void)state;
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    move_mouse(3, -2, 200);
    assert_int_equal(os_mouse_x(), 600);
    assert_int_equal(os_mouse_y(), -400);
    assert_true(os_mouse_packets() >= 20);
    assert_int_equal(os_mouse_frame_errors(), 0);
    assert_int_equal(os_mouse_overflows(), 0);
}

static void test_stream_overflow_is_dropped(void **state)
{
    (void)state;
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    move_mouse(0, 400, 1); /* 400 counts in one report: overflow */
    assert_int_equal(os_mouse_overflows(), 1);
    assert_int_equal(os_mouse_y(), 0);
    move_mouse(0, -300, 1);
    assert_int_equal(os_mouse_overflows(), 2);
    assert_int_equal(os_mouse_y(), 0);
    move_mouse(0, 50, 1); /* and the next packet is fine again */
    assert_int_equal(os_mouse_y(), 50);
}

static void test_stream_bad_parity_is_rejected(void **state)
{
    (void)state;
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    board_mouse_corrupt(1); /* first byte of the next packet */
    move_mouse(70, 0, 1);
    assert_int_equal(os_mouse_frame_errors(), 1);
    assert_int_equal(os_mouse_x(), 0); /* the whole packet is dropped */
    move_mouse(-70, 0, 1);
    assert_int_equal(os_mouse_x(), -70);
}

static void test_stream_resynchronises_after_a_lost_clock_edge(void **state)
{
    int i;
    (void)state;
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    move_mouse(70, 0, 1);
    assert_int_equal(os_mouse_x(), 70);
    /* one falling clock edge is lost mid-packet: the SSC's word count is
     * one bit out from there on, for every later frame unless realigned */
    board_ps2_drop_edge(1);
    move_mouse(70, 0, 1);
    assert_true(os_mouse_frame_errors() >= 1);
    assert_int_equal(os_mouse_x(), 70); /* that packet is lost */
    assert_int_equal(os_mouse_resyncs(), 1);
    /* realigned in the gap: the following packets arrive whole */
    for (i = 0; i < 10; i++) move_mouse((int16_t)(i % 2 ? -33 : 51), 5, 1);
    assert_int_equal(os_mouse_x(), 70 + 5 * 51 - 5 * 33);
    assert_int_equal(os_mouse_y(), 50);
    assert_int_equal(os_mouse_packets(), 12 - 1);
    assert_int_equal(os_mouse_resyncs(), 1);
    /* a parity error alone realigns too, harmlessly */
    board_mouse_corrupt(1);
    move_mouse(70, 0, 1);
    move_mouse(1, 0, 1);
    assert_int_equal(os_mouse_x(), 70 + 5 * 51 - 5 * 33 + 1);
    assert_int_equal(os_mouse_resyncs(), 2);
}

static void test_mouse_ends_a_slipping_turn(void **state)
{
    long t;
    int16_t deg10;
    (void)state;
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    os_mv_turn(19); /* 19 ticks each way over 22 cm of track, less 30 % scrub: 91.3 degrees */
    /* the tracks slip: no encoder edges at all; the mouse sees the turn,
     * 10 counts a ms */
    for (t = 0; t < 2000 && os_mv_blocking(); t++) {
        board_in()->mouse_dy = 10;
        board_tick();
    }
    assert_false(os_mv_blocking());
    deg10 = os_mouse_turn_deg10();
    /* 91.3 degrees at 140 mm is a 223 mm arc, 3503 counts at 157 a cm:
     * 350 ms, plus up to one 10 ms report */
    assert_in_range(t, 345, 375);
    assert_in_range(deg10, 913, 940);
    assert_int_equal(board_out()->motor_mode[0], OS_HB_BRAKE);
    assert_int_equal(os_mv_timeouts(), 0);
}

/* Encoder edges on both tracks this tick, as the turn drives them. */
static void turn_tick(uint16_t edges, int16_t mouse_dy)
{
    board_in()->enc_edges[0] = edges;
    board_in()->enc_edges[1] = edges;
    board_in()->mouse_dy = mouse_dy;
    board_tick();
}

static void test_mouse_carries_a_turn_past_the_encoders(void **state)
{
    long t;
    (void)state;
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    os_mv_turn(19);
    /* the tracks slip more than usual: the encoders reach 19 ticks when the
     * body has turned only 3/4 of the way (an edge every 10 ms, and the
     * mouse sees 14.5 counts a ms: 67 degrees at 180 ms) */
    for (t = 0; t < 3000 && os_mv_blocking(); t++) turn_tick(t % 10 == 0 ? 1 : 0, (int16_t)(t % 2 ? 14 : 15));
    assert_false(os_mv_blocking());
    assert_true(os_enc_travel(0) > 19); /* past the count ... */
    assert_true(os_enc_travel(0) < 19 + 19 / 2 + 1); /* ... but not half as much again */
    /* on the mouse's 91.3 degrees, plus up to one report (145 counts, 3.8) */
    assert_in_range(os_mouse_turn_deg10(), 913, 955);
    assert_int_equal(os_mv_timeouts(), 0);
}

static void test_turn_falls_back_to_the_encoders(void **state)
{
    long t;
    (void)state;
    /* a mouse that streams but cannot keep up (the thesis's carpet): it
     * reports nothing, and the encoders end the turn on their count */
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    os_mv_turn(19);
    for (t = 0; t < 3000 && os_mv_blocking(); t++) turn_tick(t % 10 == 0 ? 1 : 0, 0);
    assert_false(os_mv_blocking());
    assert_int_equal(os_enc_travel(0), 19);
    assert_in_range(t, 181, 192);
    /* no mouse at all: the same */
    os_test_boot(NULL);
    board_in()->mouse_absent = true;
    board_run_ms(2000);
    assert_false(os_mouse_streaming());
    os_mv_turn(19);
    for (t = 0; t < 3000 && os_mv_blocking(); t++) turn_tick(t % 10 == 0 ? 1 : 0, 0);
    assert_false(os_mv_blocking());
    assert_int_equal(os_enc_travel(0), 19);
    /* switched off, the encoders end a turn even when the mouse lags */
    os_test_boot(NULL);
    assert_true(os_test_run_until(streaming, 2000) > 0);
    os_mv_set_mouse_turns(false);
    os_mv_turn(19);
    for (t = 0; t < 3000 && os_mv_blocking(); t++) turn_tick(t % 10 == 0 ? 1 : 0, 7);
    assert_false(os_mv_blocking());
    assert_int_equal(os_enc_travel(0), 19);
    board_in()->mouse_absent = false;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_start_sequence),
        cmocka_unit_test(test_no_mouse_fails_and_flags),
        cmocka_unit_test(test_retry_after_a_bad_reply),
        cmocka_unit_test(test_decode_signs_and_overflow),
        cmocka_unit_test(test_stream_accumulates),
        cmocka_unit_test(test_stream_overflow_is_dropped),
        cmocka_unit_test(test_stream_bad_parity_is_rejected),
        cmocka_unit_test(test_stream_resynchronises_after_a_lost_clock_edge),
        cmocka_unit_test(test_mouse_ends_a_slipping_turn),
        cmocka_unit_test(test_mouse_carries_a_turn_past_the_encoders),
        cmocka_unit_test(test_turn_falls_back_to_the_encoders),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
