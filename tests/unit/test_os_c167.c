/* The simulated C167 on its own (no firmware): the interrupt controller's
 * priority rules, CAPCOM compare and capture timing, GPT edge counting,
 * the A/D converter, ASC0 timing and overrun, SSC slave framing, PWM. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "os/port/os_port.h"
#include "os/port/host/c167/c167_host.h"

static int order[16];
static int norder;
static uint64_t at_clock[16];

static void isr_a(void) { order[norder] = 'a'; at_clock[norder++] = c167_host_clocks(); }
static void isr_b(void) { order[norder] = 'b'; at_clock[norder++] = c167_host_clocks(); }
static void isr_c(void) { order[norder] = 'c'; at_clock[norder++] = c167_host_clocks(); }

static void fresh(void)
{
    c167_host_reset();
    norder = 0;
    memset(order, 0, sizeof order);
    SFR(PSW) = C167_PSW_IEN;
}

static void test_priority_order(void **state)
{
    (void)state;
    fresh();
    c167_vector_set(C167_TRAP_CCN(5), isr_a);
    c167_vector_set(C167_TRAP_CCN(6), isr_b);
    c167_vector_set(C167_TRAP_ADC, isr_c);
    SFR_AT(C167_ADDR_CCNIC(5)) = (uint16_t)(C167_IC(7, 1) | C167_IC_IR);
    SFR_AT(C167_ADDR_CCNIC(6)) = (uint16_t)(C167_IC(7, 2) | C167_IC_IR); /* same ILVL, higher GLVL */
    SFR(ADCIC) = (uint16_t)(C167_IC(9, 0) | C167_IC_IR);
    c167_host_dispatch();
    assert_int_equal(norder, 3);
    assert_int_equal(order[0], 'c');
    assert_int_equal(order[1], 'b');
    assert_int_equal(order[2], 'a');
    assert_int_equal(SFR(ADCIC) & C167_IC_IR, 0); /* taking it clears IR */
    assert_int_equal(c167_host_errors(), 0);
}

static void test_masking(void **state)
{
    (void)state;
    fresh();
    c167_vector_set(C167_TRAP_ADC, isr_a);
    SFR(ADCIC) = (uint16_t)(C167_IC(3, 0) | C167_IC_IR);
    SFR(PSW) = 0; /* IEN clear */
    c167_host_dispatch();
    assert_int_equal(norder, 0);
    SFR(PSW) = (uint16_t)(C167_PSW_IEN | (3u << C167_PSW_ILVL_SHIFT)); /* CPU at level 3 */
    c167_host_dispatch();
    assert_int_equal(norder, 0);
    SFR(PSW) = (uint16_t)(C167_PSW_IEN | (2u << C167_PSW_ILVL_SHIFT));
    c167_host_dispatch();
    assert_int_equal(norder, 1);
    SFR(ADCIC) = (uint16_t)(C167_IC(3, 0) & ~C167_IC_IE) | C167_IC_IR; /* disabled source */
    c167_host_dispatch();
    assert_int_equal(norder, 1);
}

static void test_same_level_and_missing_vector_flagged(void **state)
{
    (void)state;
    fresh();
    SFR_AT(C167_ADDR_CCNIC(3)) = C167_IC(5, 1);
    SFR_AT(C167_ADDR_CCNIC(4)) = C167_IC(5, 1);
    c167_host_dispatch();
    assert_true(c167_host_errors() & C167_HOST_E_SAME_LEVEL);
    fresh();
    SFR_AT(C167_ADDR_CCNIC(3)) = (uint16_t)(C167_IC(5, 1) | C167_IC_IR);
    c167_host_dispatch();
    assert_true(c167_host_errors() & C167_HOST_E_NO_VECTOR);
}

static void test_compare_timing(void **state)
{
    int i;
    (void)state;
    fresh();
    c167_vector_set(C167_TRAP_CCN(1), isr_a);
    /* T0 at fCPU/8 (400 ns), CC1 compare mode 0 at 2500 counts = 1 ms */
    SFR(T01CON) = (uint16_t)(C167_T01CON_T0I(0) | C167_T01CON_T0R);
    SFR(CCM0) = C167_CCM_FIELD(1, C167_CCMOD_CMP0);
    SFR(CC1) = 2500;
    SFR(CC1IC) = C167_IC(8, 0);
    for (i = 0; i < 200; i++) c167_host_step(C167_HOST_STEP_CLOCKS);
    assert_int_equal(norder, 1);
    assert_int_equal(at_clock[0], 20000); /* 1 ms at 20 MHz: the step that reached it */
    assert_int_equal(SFR(T0), 5000);
}

static void test_timer_reload_and_prescaler(void **state)
{
    int i;
    (void)state;
    fresh();
    c167_vector_set(C167_TRAP_T1, isr_b);
    /* T1 at fCPU/64 (3.2 us) from 0xFF00 with reload 0xFF00: 256 counts a period */
    SFR(T01CON) = (uint16_t)(C167_T01CON_T1I(3) | C167_T01CON_T1R);
    SFR(T1) = 0xFF00u;
    SFR(T1REL) = 0xFF00u;
    SFR(T1IC) = C167_IC(4, 0);
    for (i = 0; i < 164; i++) c167_host_step(C167_HOST_STEP_CLOCKS); /* 32800 clocks = 512.5 counts */
    assert_int_equal(norder, 2);
    assert_int_equal(SFR(T1), 0xFF00u + 0u);
}

static void test_capture_is_exact(void **state)
{
    (void)state;
    fresh();
    c167_vector_set(C167_TRAP_CCN(12), isr_c);
    SFR(T01CON) = (uint16_t)(C167_T01CON_T1I(3) | C167_T01CON_T1R);
    SFR(CCM3) = C167_CCM_FIELD(12, C167_CCMOD_CAP_RISE | C167_CCM_ACC);
    SFR(CC12IC) = C167_IC(10, 0);
    c167_host_step(64 * 10); /* T1 = 10 */
    c167_capcom_edge(12, false, 0); /* wrong edge: ignored */
    c167_host_dispatch();
    assert_int_equal(norder, 0);
    c167_capcom_edge(12, true, 64 * 2 + 5); /* 2 counts into the step */
    c167_host_step(C167_HOST_STEP_CLOCKS);
    assert_int_equal(norder, 1);
    assert_int_equal(SFR(CC12), 12);
}

static void test_gpt_counts_edges(void **state)
{
    (void)state;
    fresh();
    SFR(T5CON) = (uint16_t)(C167_TCON_TM(C167_TM_COUNTER) | C167_TCON_TI(C167_TI_EDGE_BOTH) | C167_TCON_TR);
    SFR(T6CON) = (uint16_t)(C167_TCON_TM(C167_TM_COUNTER) | C167_TCON_TI(C167_TI_EDGE_RISE) | C167_TCON_TR);
    c167_gpt_edges(5, 37);
    c167_gpt_edges(6, 37);
    assert_int_equal(SFR(T5), 37);
    assert_int_equal(SFR(T6), 19); /* rising edges only: 1st, 3rd, ... 37th */
    SFR(T5CON) &= (uint16_t)~C167_TCON_TR;
    c167_gpt_edges(5, 10);
    assert_int_equal(SFR(T5), 37); /* stopped */
}

static void test_adc_conversion(void **state)
{
    int steps = 0;
    (void)state;
    fresh();
    c167_vector_set(C167_TRAP_ADC, isr_a);
    SFR(ADCIC) = C167_IC(9, 0);
    c167_adc_set_mv(3, 2500);
    SFR(ADCON) = (uint16_t)(3u | C167_ADCON_ADST);
    while (norder == 0 && steps < 10) {
        c167_host_step(20); /* 1 us */
        steps++;
    }
    assert_int_equal(norder, 1);
    assert_in_range(steps, 9, 10); /* ~9.7 us */
    assert_int_equal(SFR(ADDAT), (3u << 12) | 512u);
    assert_int_equal(SFR(ADCON) & (C167_ADCON_ADST | C167_ADCON_ADBSY), 0);
    assert_int_equal(C167_ADC_COUNTS(5000), 1023); /* full scale clips */
}

static void test_asc0_timing_and_overrun(void **state)
{
    uint8_t in[2] = {0x55, 0xAA};
    uint8_t out[4];
    uint32_t t;
    (void)state;
    fresh();
    SFR(S0BG) = C167_S0BG_FOR(9600);
    SFR(S0CON) = (uint16_t)(C167_S0CON_S0M_8N1 | C167_S0CON_S0REN | C167_S0CON_S0R);
    assert_int_equal(c167_asc_byte_clocks(), 10u * 32u * 65u); /* 9615 baud */
    SFR(S0TBUF) = 0x41;
    c167_host_step(C167_HOST_STEP_CLOCKS);
    assert_true(SFR(S0TIC) & C167_IC_IR); /* buffer free at once */
    assert_int_equal(SFR(S0TBUF), C167_HOST_TBUF_EMPTY);
    for (t = 0; t < 20800u; t += C167_HOST_STEP_CLOCKS) c167_host_step(C167_HOST_STEP_CLOCKS);
    assert_int_equal(c167_asc_tx_pop(out, sizeof out), 1);
    assert_int_equal(out[0], 0x41);
    /* two bytes in with nobody taking the first: an overrun */
    assert_int_equal(c167_asc_rx_push(in, 2), 2);
    for (t = 0; t < 2u * 20800u + 400u; t += C167_HOST_STEP_CLOCKS) c167_host_step(C167_HOST_STEP_CLOCKS);
    assert_true(SFR(S0CON) & C167_S0CON_S0OE);
    assert_true(SFR(S0EIC) & C167_IC_IR);
    assert_int_equal(SFR(S0RBUF), 0xAA);
}

static void test_ssc_slave_frames(void **state)
{
    /* an 11-bit PS/2 frame of 0x5A: start 0, data LSB first, odd parity 1, stop 1 */
    const uint16_t frame = (uint16_t)((0x5Au << 1) | (1u << 9) | (1u << 10));
    int b;
    (void)state;
    fresh();
    SFR(SSCCON) = (uint16_t)(C167_SSCCON_BM(11) | C167_SSCCON_PO | C167_SSCCON_PH | C167_SSCCON_EN);
    for (b = 0; b < 11; b++) {
        bool d = ((frame >> b) & 1u) != 0u;
        c167_ssc_clock(false, d); /* falling: latched */
        c167_ssc_clock(true, !d);  /* rising: ignored, data may change */
    }
    assert_int_equal(SFR(SSCRB), frame);
    assert_true(SFR(SSCRIC) & C167_IC_IR);
    assert_int_equal(c167_ssc_words(), 1);
}

static void test_pwm_duty(void **state)
{
    (void)state;
    fresh();
    SFR_AT(C167_ADDR_PPN(2)) = 999;
    SFR_AT(C167_ADDR_PWN(2)) = 250; /* high from 250 to 999: 75 % */
    assert_int_equal(c167_pwm_permille(2), 0); /* timer not running */
    SFR(PWMCON0) = C167_PWMCON0_PTR(2);
    SFR(PWMCON1) = C167_PWMCON1_PEN(2);
    assert_int_equal(c167_pwm_permille(2), 750);
    SFR(P7) = 0x4; /* the port latch inverts the output */
    assert_int_equal(c167_pwm_permille(2), 250);
    SFR(P7) = 0;
    SFR_AT(C167_ADDR_PWN(2)) = 1000;
    assert_int_equal(c167_pwm_permille(2), 0);
    SFR_AT(C167_ADDR_PWN(2)) = 0;
    assert_int_equal(c167_pwm_permille(2), 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_priority_order),
        cmocka_unit_test(test_masking),
        cmocka_unit_test(test_same_level_and_missing_vector_flagged),
        cmocka_unit_test(test_compare_timing),
        cmocka_unit_test(test_timer_reload_and_prescaler),
        cmocka_unit_test(test_capture_is_exact),
        cmocka_unit_test(test_gpt_counts_edges),
        cmocka_unit_test(test_adc_conversion),
        cmocka_unit_test(test_asc0_timing_and_overrun),
        cmocka_unit_test(test_ssc_slave_frames),
        cmocka_unit_test(test_pwm_duty),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
