/*
 * ai_motion.c - motor commands, turns, seeking a wall, blind moves
 * (thesis chapter 4.3.5).
 *
 * Every drive command goes through motor_go(), so odometry knows the
 * rotation rate it asked for and can keep the robot's heading relative to
 * the wall (odo_yaw): the API promises the rate (10/9 deg/s a step), the
 * follow-wall module corrects the estimate from the IR while it has a
 * wall, and every move without one - the approach to a scan, seeking the
 * next wall, the way into a room - steers to hold that heading, so a robot
 * that was a few degrees off when it lost its wall does not carry the
 * error into the next one.
 *
 * A blind turn is MVTurn by a multiple of the calibrated ticks for 90
 * degrees (P_TICKS90); odometry's axis heading changes with it.  The
 * thesis's "programmed turn" is a blind turn then seek: straight on until
 * the side sensor gains a wall.  A blind move is straight on by a
 * distance, measured by odometry.  Each is polled and stops on a bump;
 * moves forward stop when something is close ahead.
 */
#include "ai_internal.h"

#include <string.h>

#define HOLD_MAX 4 /* steering steps used to hold a heading */

typedef struct Motion {
    uint8_t side;
    int32_t start;
    int32_t limit;
    int8_t speed;
    bool active;
} Motion;

static Motion m;

void motor_go(int8_t speed, int8_t angle)
{
    MVGoFowardWA(speed, angle);
    odo_command(angle);
}

void motor_stop(void)
{
    MVAllStop();
    /* a dead stop clears nothing else: a blocking move must be reset too */
    if (MVIsBlocking()) MVReset();
    odo_command(0);
}

void motion_stop(void) { motor_stop(); }

/* MVGoFowardWA's rotation comes in steps of 10/9 deg/s, too coarse for
 * a small correction: rounded away, a heading error under two degrees
 * would never be turned back, and the robot would drift a hand's width
 * over a few metres.  So the fine command is dithered: what each step's
 * whole number leaves is carried to the next, and on average the robot
 * turns at the fine rate. */
static int32_t steer_carry;

void motion_init(void)
{
    memset(&m, 0, sizeof m);
    steer_carry = 0;
}

int8_t steer_fine(int32_t u_x1000, int8_t limit)
{
    int32_t want = u_x1000 + steer_carry;
    int32_t u = (want >= 0 ? want + 500 : want - 500) / 1000;
    if (u > limit || u < -limit) {
        u = u > limit ? limit : -limit;
        steer_carry = 0; /* saturated: nothing to carry */
    } else {
        steer_carry = want - u * 1000;
    }
    return (int8_t)u;
}

/* The steering (thousandths of a rotation step) that turns back the
 * estimated heading error. */
int32_t heading_hold_x1000(void) { return -(int32_t)param(P_KYAW) * odo_yaw() / 111; }

int8_t heading_hold(int8_t limit) { return steer_fine(heading_hold_x1000(), limit); }

bool motion_bumped(void)
{
    if (BMPGetByte() == 0) return false;
    MVReset();
    motor_stop();
    return true;
}

void turn_start(int8_t quarters)
{
    odo_command(0);
    if (quarters == 0) return;
    int16_t ticks = (int16_t)(quarters * param(P_TICKS90));
    MVTurn(ticks);
    odo_set_dir(dir_add(odo_dir(), quarters));
    odo_turn_begin(ticks, (int32_t)quarters * 90000L);
}

MoveResult turn_step(void)
{
    if (MVIsBlocking()) return MOVE_RUNNING;
    return MOVE_DONE;
}

void seek_start(uint8_t side, int16_t max_cm)
{
    m.side = side;
    m.start = odo_meter();
    m.limit = (int32_t)max_cm * 10;
    irlog_front_clear();
    motor_go((int8_t)param(P_SPEED), heading_hold(HOLD_MAX));
}

MoveResult seek_step(void)
{
    if (motion_bumped()) return MOVE_BUMP;
    if (irlog_front_blocked()) {
        motor_stop();
        return MOVE_FRONT;
    }
    if (irlog_wall(m.side)) return MOVE_DONE;
    if (odo_meter() - m.start >= m.limit) {
        motor_stop();
        return MOVE_LIMIT;
    }
    motor_go((int8_t)param(P_SPEED), heading_hold(HOLD_MAX));
    return MOVE_RUNNING;
}

#define BACK_BUMPS (BMP_REARRIGHT | BMP_REARLEFT | BMP_RIGHTBACK | BMP_LEFTBACK)

void move_start(int16_t cm)
{
    m.speed = (int8_t)(cm < 0 ? -param(P_SPEED) : param(P_SPEED));
    m.start = odo_meter();
    m.limit = (int32_t)(cm < 0 ? -cm : cm) * 10;
    m.active = m.limit > 0;
    irlog_front_clear();
    if (m.active) motor_go(m.speed, heading_hold(HOLD_MAX));
    else motor_stop();
}

MoveResult move_step(void)
{
    if (!m.active) return MOVE_DONE;
    /* Backing off is what a bump calls for: the switch that fired is
     * usually still pressed as the robot starts back, so going back only
     * the switches behind stop it (else the back-off ends before it
     * begins, and the robot stays wedged where it hit). */
    if (m.speed < 0 ? (BMPGetByte() & BACK_BUMPS) != 0 && motion_bumped() : motion_bumped()) {
        m.active = false;
        return MOVE_BUMP;
    }
    if (m.speed > 0 && irlog_front_blocked()) {
        motor_stop();
        m.active = false;
        return MOVE_FRONT;
    }
    /* stop a step short when the next step would overshoot by more than half */
    int32_t left = m.limit - (odo_meter() - m.start);
    int32_t per_step = (int32_t)(m.speed < 0 ? -m.speed : m.speed) * MV_SPEED_CM_S * AI_STEP_MS_I / 100;
    if (left <= per_step / 2) {
        motor_stop();
        m.active = false;
        return MOVE_DONE;
    }
    /* backing out holds the heading too; the rotation factor turns the
     * robot counter-clockwise whichever way it drives */
    motor_go(m.speed, heading_hold(HOLD_MAX));
    return MOVE_RUNNING;
}

/* About 20 degrees away from the side that bumped. */
void nudge_start(int8_t away_side)
{
    int16_t t = (int16_t)(param(P_TICKS90) / 4);
    odo_command(0);
    if (away_side != ROBOT_SIDE_RIGHT) t = (int16_t)-t;
    MVTurn(t);
    odo_turn_begin(t, 0);
}
