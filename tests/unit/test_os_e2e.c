/* End to end: the firmware boots on the host board under a small scripted
 * "AI" that uses only robot_api.h (through the host dispatcher and the
 * board_api.c table), while a toy world plays the robot's surroundings for
 * a few simulated seconds: IR voltages from wall distances, encoder edges
 * from the PWM the firmware drives, sonar echoes from the stepper angle. */
#define OS_TEST_RECORD_PW
#include "os_test.h"

#include <math.h>

#include "api/gp2d12.h"
#include "robot_api.h"

/* ---- the world ------------------------------------------------------- */

static struct {
    double x_cm;        /* along a corridor, from the start */
    double edge_acc[2]; /* fractional encoder edges */
    uint32_t edges[2];
} world;

#define FRONT_WALL_CM 300.0
#define LEFT_WALL_CM 30.0
#define RIGHT_WALL_CM 55.0

/* GP2D12 output for a distance: the shared curve (src/api/gp2d12.h). */
static uint16_t ir_mv_at(double cm)
{
    return gp2d12_mv((uint16_t)(cm > 2000.0 ? 20000.0 : cm * 10.0 + 0.5));
}

/* Track speed for a bridge output: a 10% dead band, 45 cm/s at full. */
static double track_cm_s(int m)
{
    const OsBoardOut *o = board_out();
    double v;
    if (o->motor_mode[m] != OS_HB_FORWARD && o->motor_mode[m] != OS_HB_REVERSE) return 0.0;
    v = o->motor_duty[m] <= 100 ? 0.0 : 45.0 * (o->motor_duty[m] - 100) / 900.0;
    return o->motor_mode[m] == OS_HB_REVERSE ? -v : v;
}

static void world_tick(void)
{
    OsBoardIn *in = board_in();
    int16_t steps = board_out()->stepper_steps;
    double ahead = FRONT_WALL_CM - world.x_cm;
    int m;
    for (m = 0; m < 2; m++) {
        double v = track_cm_s(m);
        world.edge_acc[m] += fabs(v) / 1000.0 / (SE_TICK_MM / 10.0);
        in->enc_edges[m] = (uint16_t)world.edge_acc[m];
        world.edge_acc[m] -= in->enc_edges[m];
        world.edges[m] += in->enc_edges[m];
    }
    world.x_cm += (track_cm_s(0) + track_cm_s(1)) / 2.0 / 1000.0;
    in->ir_mv[RP_IR_FRONT] = ir_mv_at(ahead);
    in->ir_mv[RP_IR_RFRONT] = ir_mv_at(ahead / cos(15.0 * 3.14159265358979 / 180.0));
    in->ir_mv[RP_IR_LFRONT] = ir_mv_at(ahead / cos(15.0 * 3.14159265358979 / 180.0));
    in->ir_mv[RP_IR_LEFT] = ir_mv_at(LEFT_WALL_CM);
    in->ir_mv[RP_IR_RIGHT] = ir_mv_at(RIGHT_WALL_CM);
    in->temp_mv = 250;
    /* sonar: the side walls to the left and right, the end wall ahead */
    if (steps > 12) {
        in->echo_us = (uint32_t)(LEFT_WALL_CM * 58.3);
    } else if (steps < -12) {
        in->echo_us = (uint32_t)(RIGHT_WALL_CM * 58.3);
    } else {
        in->echo_us = (uint32_t)(ahead * 58.3);
    }
    board_tick();
}

/* ---- the scripted AI --------------------------------------------------- */

static struct {
    int phase;
    uint32_t steps;
    uint8_t ir[5];
    int16_t fwd;
    bool fwd_ok;
    uint32_t go_start, go_end;
    uint32_t scan_start, scan_end;
    bool scan_blocking_seen;
    int16_t kinds[3];
    bool commanded;
} ai;

static void ai_fake_init(void)
{
    memset(&ai, 0, sizeof ai);
}

static void ai_fake_step(void)
{
    ai.steps++;
    switch (ai.phase) {
    case 0: /* look around for a while first */
        if (KRNLGetTicksL() < 500) break;
        ai.ir[0] = IRGetFrontD();
        ai.ir[1] = IRGetRFrontD();
        ai.ir[2] = IRGetLFrontD();
        ai.ir[3] = IRGetLeftD();
        ai.ir[4] = IRGetRightD();
        ai.fwd_ok = SNRGetFowardDistance(&ai.fwd);
        SEResetTick1();
        SEResetTick2();
        MVGoFowardT(6, 80);
        ai.go_start = KRNLGetTicksL();
        ai.phase = 1;
        break;
    case 1:
        if (MVIsBlocking()) break;
        ai.go_end = KRNLGetTicksL();
        SNRSet3PointScan();
        ai.scan_start = KRNLGetTicksL();
        ai.phase = 2;
        break;
    case 2:
        if (SNRIsBlocking()) {
            ai.scan_blocking_seen = true;
            if (MVIsBlocking()) ai.phase = 99;
            break;
        }
        ai.scan_end = KRNLGetTicksL();
        SNRGet3PointDistance(ai.kinds);
        ai.phase = 3;
        break;
    default:
        break;
    }
}

static const RobotAi ai_hooks = { .init = ai_fake_init, .step = ai_fake_step };

static void test_mission(void **state)
{
    int t;
    uint32_t ticks_traveled;
    (void)state;
    memset(&world, 0, sizeof world);
    os_test_boot(&ai_hooks);
    assert_null(robot_platform_set(board_platform()));
    for (t = 0; t < 8000 && ai.phase != 3 && ai.phase != 99; t++) world_tick();
    assert_int_equal(ai.phase, 3);

    /* the AI ran every 35 ms */
    assert_in_range(ai.steps, (uint32_t)t / ROBOT_STEP_MS - 1u, (uint32_t)t / ROBOT_STEP_MS + 1u);

    /* IR distances from the voltages: 300 cm ahead is out of range */
    assert_int_equal(ai.ir[0], IR_NONE);
    assert_int_equal(ai.ir[1], IR_NONE);
    assert_in_range(ai.ir[3], LEFT_WALL_CM - 1, LEFT_WALL_CM + 1);
    assert_in_range(ai.ir[4], RIGHT_WALL_CM - 1, RIGHT_WALL_CM + 1);
    /* the sonar sees the end wall */
    assert_true(ai.fwd_ok);
    assert_in_range(ai.fwd, 299, 301);

    /* MVGoFowardT(6, 80): stopped after 80 edges of each track */
    assert_in_range(world.edges[0], 80, 81);
    assert_in_range(world.edges[1], 80, 81);
    assert_in_range(SEGetTick1(), 80, 81);
    ticks_traveled = ai.go_end - ai.go_start;
    /* 80 ticks of 1.2 cm at up to 35 cm/s, after the ramp: at least 2.7 s */
    assert_true(ticks_traveled >= 2700);
    assert_in_range(world.x_cm, 95.0, 98.0);
    assert_int_equal(board_out()->motor_mode[0], OS_HB_BRAKE);

    /* the 3-point scan took its real time and blocked all along */
    assert_true(ai.scan_blocking_seen);
    assert_true(ai.scan_end - ai.scan_start >= 600 + 300 + 33 * 30);
    assert_true(ai.scan_end - ai.scan_start <= 4000);
    assert_int_equal(pw_calls, 1);
    assert_int_equal(ai.kinds[SNR_RIGHT], SNR_WALL);      /* 55 cm */
    assert_int_equal(ai.kinds[SNR_FORWARD], SNR_UNKNOWN); /* ~200 cm: a room */
    assert_int_equal(ai.kinds[SNR_LEFT], SNR_WALL);
    assert_int_equal(pw_seen[PATHWAY_LEFT][PATHWAY_HALF_SPAN], LEFT_WALL_CM);
    assert_int_equal(pw_seen[PATHWAY_RIGHT][0], RIGHT_WALL_CM);

    assert_int_equal(c167_host_errors(), 0);
    robot_platform_set(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mission),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
