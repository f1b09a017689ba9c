/* Unit tests for the shared integer odometry (src/api/odo.c): the sine
 * table against libm at every degree, straight runs and turns on the spot
 * exactly, and, as a property, random drives of the two tracks against the
 * same mid-step integration done in double: within a centimetre and a
 * tenth of a degree after 20 m.  That the firmware and botsim's telemetry
 * use it alike is test_os_link's test_pose_matches_the_simulators_telemetry. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>

#include "api/odo.h"
#include "robot_api.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void test_sine_table(void **state)
{
    (void)state;
    for (int d = -720; d <= 720; d++) {
        double want = sin(d * M_PI / 180) * 16384;
        assert_true(fabs(odo_sin((int16_t)d) - want) <= 1.0);
    }
}

static void test_straight_and_on_the_spot(void **state)
{
    (void)state;
    Odo o = odo_start();
    odo_update(&o, 100, 100); /* 100 ticks of 12 mm */
    assert_int_equal(odo_x_cm(&o), 120);
    assert_int_equal(odo_y_cm(&o), 0);
    assert_int_equal(odo_heading10(&o), 0);
    /* 14 ticks each way: 336 mm of difference over 220 mm, 87.5 degrees */
    odo_update(&o, 86, 114);
    assert_int_equal(odo_x_cm(&o), 120);
    assert_int_equal(odo_y_cm(&o), 0);
    assert_in_range(odo_heading10(&o), 872, 878);
    odo_update(&o, 186, 214); /* now along +y */
    assert_in_range(odo_x_cm(&o), 124, 126);
    assert_in_range(odo_y_cm(&o), 119, 120);
}

/* The reference: the same integration in double. */
typedef struct Ref {
    double x, y, h;
    int32_t last[2];
} Ref;

static void ref_update(Ref *r, int32_t l, int32_t rr)
{
    int32_t dl = l - r->last[0], dr = rr - r->last[1];
    r->last[0] = l;
    r->last[1] = rr;
    double turn = (double)(dr - dl) * SE_TICK_MM / ODO_TRACK_MM;
    double d = (double)(dl + dr) * SE_TICK_MM / 2;
    r->x += d * cos(r->h + turn / 2);
    r->y += d * sin(r->h + turn / 2);
    r->h += turn;
}

static void test_random_drives_against_double(void **state)
{
    (void)state;
    uint32_t seed = 12345;
    for (int trial = 0; trial < 50; trial++) {
        Odo o = odo_start();
        Ref r = { 0, 0, 0, { 0, 0 } };
        int32_t l = 0, rr = 0;
        double travelled = 0;
        while (travelled < 20000) { /* mm */
            seed = seed * 1103515245u + 12345u;
            int32_t a = (int32_t)(seed >> 16) % 5, b = (int32_t)(seed >> 8) % 5; /* ticks in 50 ms */
            l += a;
            rr += b;
            travelled += (a + b) * SE_TICK_MM / 2.0;
            odo_update(&o, l, rr);
            ref_update(&r, l, rr);
        }
        double h = fmod(r.h * 1800 / M_PI, 3600);
        if (h < 0) h += 3600;
        double dh = fabs(odo_heading10(&o) - h);
        if (dh > 1800) dh = 3600 - dh;
        assert_true(fabs(odo_x_cm(&o) - r.x / 10) <= 1.5);
        assert_true(fabs(odo_y_cm(&o) - r.y / 10) <= 1.5);
        assert_true(dh <= 1.5);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sine_table),
        cmocka_unit_test(test_straight_and_on_the_spot),
        cmocka_unit_test(test_random_drives_against_double),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
