/* IR logging (src/ai/ai_ir.c): the change log - an entry of (time,
 * filtered distance) each time the filtered value changes, stamped with
 * KRNLGetTicksL(), in a ring of IR_LOG_N per side - and the drift rate,
 * a least-squares slope against those time stamps: a step that comes late
 * does not bend it, and with steps exactly 35 ms apart it is, to the last
 * digit, the fit over step numbers it replaced. */
#include "ai_test.h"

static int setup(void **state)
{
    (void)state;
    ai_test_reset();
    return 0;
}

/* One IR sample with the right sensor reading `cm` at time `t` ms (the
 * clock is scripted: KRNLGetTicksL() returns t). */
static void sample_at(uint32_t t, uint8_t cm)
{
    mock.script |= MOCK_SCRIPT_TICKS;
    mock.ir[MOCK_IR_RIGHT] = cm;
    will_return(KRNLGetTicksL, t);
    ai_ir_update();
}

static IrChange change(uint8_t back)
{
    IrChange e = { 0, 0 };
    assert_true(ai_ir_change(ROBOT_SIDE_RIGHT, back, &e));
    return e;
}

/* Contact gained, a step, steady readings, contact lost: one entry each
 * time the filtered value changes, with the clock's time of that sample. */
static void test_log_entries(void **state)
{
    (void)state;
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_RIGHT), 0);
    uint32_t t = 1000;
    /* contact after P_GAIN_N readings: the first entry is at the 4th */
    for (int i = 0; i < 4; i++, t += 35) sample_at(t, 40);
    assert_true(ai_ir_wall(ROBOT_SIDE_RIGHT));
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_RIGHT), 1);
    assert_int_equal(change(0).t, 1105);
    assert_int_equal(change(0).d, 40);
    /* steady: nothing new */
    for (int i = 0; i < 10; i++, t += 35) sample_at(t, 40);
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_RIGHT), 1);
    /* a step to 50: the median moves on the third new reading */
    uint32_t first = t;
    for (int i = 0; i < 5; i++, t += 35) sample_at(t, 50);
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_RIGHT), 2);
    assert_int_equal(change(0).t, first + 2 * 35);
    assert_int_equal(change(0).d, 50);
    assert_int_equal(change(1).d, 40);
    /* lost after P_LOSS_N readings of nothing: an entry of IR_NONE */
    uint32_t gap = t;
    for (int i = 0; i < 6; i++, t += 35) sample_at(t, IR_NONE);
    assert_false(ai_ir_wall(ROBOT_SIDE_RIGHT));
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_RIGHT), 3);
    assert_int_equal(change(0).t, gap + 5 * 35);
    assert_int_equal(change(0).d, IR_NONE);
    /* the other side saw nothing, so logged nothing */
    IrChange e;
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_LEFT), 0);
    assert_false(ai_ir_change(ROBOT_SIDE_LEFT, 0, &e));
    assert_false(ai_ir_change(ROBOT_SIDE_RIGHT, 3, &e));
}

/* More changes than the ring holds: the newest IR_LOG_N are kept, newest
 * first, each with its own time stamp, and the oldest are gone. */
static void test_log_wraps(void **state)
{
    (void)state;
    uint32_t t = 50;
    for (int i = 0; i < 4; i++, t += 35) sample_at(t, 30);
    /* 40 changes of 1 cm: with a steady ramp the median follows one a
     * sample; the samples are 7 ms to 90 ms apart */
    uint32_t stamp[64];
    int n = 0;
    uint32_t seed = 7;
    for (uint8_t cm = 31; cm <= 70; cm++) {
        t += 7 + ai_test_rand(&seed) % 84;
        sample_at(t, cm);
        stamp[n++] = t;
    }
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_RIGHT), IR_LOG_N);
    /* the median of a ramp lags it by two readings: the sample at 70
     * cm filtered to 68 */
    for (uint8_t back = 0; back < IR_LOG_N; back++) {
        IrChange e = change(back);
        assert_int_equal(e.t, stamp[n - 1 - back]);
        assert_int_equal(e.d, 68 - back);
    }
    IrChange e;
    assert_false(ai_ir_change(ROBOT_SIDE_RIGHT, IR_LOG_N, &e));
    /* a new change pushes out the oldest: 53 goes, 69 arrives */
    t += 35;
    sample_at(t, 71);
    assert_int_equal(ai_ir_changes(ROBOT_SIDE_RIGHT), IR_LOG_N);
    assert_int_equal(change(0).d, 69);
    assert_int_equal(change(0).t, t);
    assert_int_equal(change(IR_LOG_N - 1).d, 54);
}

/* The fit the time-stamped slope replaced, over step numbers. */
static void slope_by_count(const int16_t *y, int32_t n, int16_t *rate, int16_t *scatter)
{
    int32_t sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (int32_t i = 0; i < n; i++) {
        sx += i;
        sy += y[i];
        sxx += i * i;
        sxy += i * y[i];
        syy += y[i] * y[i];
    }
    int32_t den = n * sxx - sx * sx, num = n * sxy - sx * sy;
    int32_t p = num * 100 / den;
    *rate = (int16_t)(p * 20 / 7);
    int32_t sse = n * syy - sy * sy - num * p / 100;
    if (sse < 0) sse = 0;
    *scatter = (int16_t)((int32_t)floor(sqrt((double)sse * 100.0)) / n);
}

/* With every step 35 ms, the rate and the scatter are those of the old
 * count-based fit, on random walls, with now and then a reading or two
 * of nothing that the gap filter passes over (they add no sample and no
 * time); and a body whose clock never moves (KRNLGetTicksL 0) gets the
 * same, each sample a nominal step on. */
static void test_slope_same_at_35ms(void **state)
{
    (void)state;
    uint32_t seed = 99;
    for (int trial = 0; trial < 200; trial++) {
        bool still = trial % 2 == 1;
        ai_test_reset();
        int16_t filt[64];
        int32_t nf = 0;
        int32_t d10 = 300 + (int32_t)(ai_test_rand(&seed) % 200); /* stays 6 to 74 cm: always seen */
        int32_t v = (int32_t)(ai_test_rand(&seed) % 13) - 6; /* mm a step */
        for (int i = 0; i < 40; i++) {
            d10 += v;
            uint8_t cm = (uint8_t)(d10 / 10 + (int32_t)(ai_test_rand(&seed) % 5) - 2);
            bool dropped = i > 10 && ai_test_rand(&seed) % 8 == 0;
            sample_at(still ? 0 : (uint32_t)(5000 + 35 * i), dropped ? IR_NONE : cm);
            assert_true(i < 4 || ai_ir_wall(ROBOT_SIDE_RIGHT));
            if (ai_ir_wall(ROBOT_SIDE_RIGHT) && !dropped) filt[nf++] = ai_ir_dist(ROBOT_SIDE_RIGHT);
        }
        int16_t rate, scatter, want_rate, want_scatter;
        assert_true(ai_ir_slope(ROBOT_SIDE_RIGHT, &rate, &scatter));
        int32_t n = nf < 28 ? nf : 28;
        slope_by_count(filt + nf - n, n, &want_rate, &want_scatter);
        assert_int_equal(rate, want_rate);
        assert_int_equal(scatter, want_scatter);
    }
}

/* A wall receding at 10 cm/s (100 in cm/s x 10), sampled with every
 * fourth step 105 ms late: the time stamps give about 100; counting
 * samples as 35 ms each would give about 150. */
static void test_slope_late_steps(void **state)
{
    (void)state;
    uint32_t t = 2000;
    for (int i = 0; i < 60; i++) {
        t += i % 4 == 3 ? 105 : 35;
        sample_at(t, (uint8_t)(30 + (t - 2000) / 100));
    }
    int16_t rate = 0, scatter = 0;
    assert_true(ai_ir_slope(ROBOT_SIDE_RIGHT, &rate, &scatter));
    assert_in_range(rate, 90, 110);
    /* and a wall standing still reads no drift however late the steps */
    ai_test_reset();
    t = 0;
    for (int i = 0; i < 60; i++) {
        t += i % 3 == 0 ? 140 : 35;
        sample_at(t, 45);
    }
    assert_true(ai_ir_slope(ROBOT_SIDE_RIGHT, &rate, &scatter));
    assert_int_equal(rate, 0);
    assert_int_equal(scatter, 0);
}

/* Only the last second counts: after a long pause the samples before it
 * drop out of the fit, and too few left means no slope yet. */
static void test_slope_window(void **state)
{
    (void)state;
    uint32_t t = 0;
    for (int i = 0; i < 30; i++, t += 35) sample_at(t, 40);
    int16_t rate, scatter;
    assert_true(ai_ir_slope(ROBOT_SIDE_RIGHT, &rate, &scatter));
    t += 2000; /* the AI was not stepped for two seconds */
    for (int i = 0; i < 5; i++, t += 35) sample_at(t, 40);
    assert_false(ai_ir_slope(ROBOT_SIDE_RIGHT, &rate, &scatter));
    for (int i = 0; i < 5; i++, t += 35) sample_at(t, 40);
    assert_true(ai_ir_slope(ROBOT_SIDE_RIGHT, &rate, &scatter));
}

/* A wall beyond following contact (P_CONTACT_MAX, 80 cm) is still seen
 * out to the sensor's reach, through the same gap filter: after P_GAIN_N
 * readings, as the median of the last ones; a reading that sees nothing
 * now and then does not lose it, P_LOSS_N in a row do. */
static void test_seen_beyond_contact(void **state)
{
    (void)state;
    const uint8_t far[] = { 92, 88, 95, 90 };
    uint32_t t = 1000;
    for (int i = 0; i < 3; i++) sample_at(t += 35, far[i]);
    assert_int_equal(ai_ir_seen(ROBOT_SIDE_RIGHT), IR_NONE); /* three: not yet */
    sample_at(t += 35, far[3]);
    assert_false(ai_ir_wall(ROBOT_SIDE_RIGHT));
    assert_int_equal(ai_ir_seen(ROBOT_SIDE_RIGHT), 92); /* the median of 88 90 92 95 (the upper middle) */
    sample_at(t += 35, IR_NONE);
    sample_at(t += 35, 91);
    assert_int_equal(ai_ir_seen(ROBOT_SIDE_RIGHT), 91);
    sample_at(t += 35, 93);
    sample_at(t += 35, 95);
    for (int i = 0; i < 5; i++) sample_at(t += 35, IR_NONE);
    assert_int_not_equal(ai_ir_seen(ROBOT_SIDE_RIGHT), IR_NONE);
    sample_at(t += 35, IR_NONE);
    assert_int_equal(ai_ir_seen(ROBOT_SIDE_RIGHT), IR_NONE);
    /* near again: seen only after the gain filter, by the new readings
     * alone (none of the lost wall's, whatever the ring's place) */
    const uint8_t again[] = { 40, 41, 42, 43 };
    for (int i = 0; i < 3; i++) sample_at(t += 35, again[i]);
    assert_int_equal(ai_ir_seen(ROBOT_SIDE_RIGHT), IR_NONE);
    sample_at(t += 35, again[3]);
    assert_int_equal(ai_ir_seen(ROBOT_SIDE_RIGHT), 42);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_log_entries, setup),
        cmocka_unit_test_setup(test_log_wraps, setup),
        cmocka_unit_test_setup(test_slope_same_at_35ms, setup),
        cmocka_unit_test_setup(test_slope_late_steps, setup),
        cmocka_unit_test_setup(test_slope_window, setup),
        cmocka_unit_test_setup(test_seen_beyond_contact, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
