/*
 * ai_turn.c - turns, seeking a wall, and blind moves (thesis 4.3.5).
 *
 * A blind turn is MVTurn by a multiple of the calibrated ticks for 90
 * degrees (P_TICKS90); the axis heading of odometry changes with it.  The
 * thesis's "programmed turn" is a blind turn followed by seek: straight on
 * until the side sensor gains a wall.  A blind move is MVGoFowardT by a
 * distance.  Each is polled; each stops on a bump, and moves forward stop
 * when something is close ahead.
 */
#include "ai/ai_internal.h"

typedef struct Motion {
    uint8_t side;
    int32_t start;
    int32_t limit;
    bool forward;
} Motion;

static Motion m;

void motion_stop(void) { MVAllStop(); }

bool motion_bumped(void)
{
    if (BMPGetByte() == 0) return false;
    MVReset();
    MVAllStop();
    return true;
}

void turn_start(int8_t quarters)
{
    if (quarters == 0) return;
    MVTurn((int16_t)(quarters * param(P_TICKS90)));
    odo_set_dir(dir_add(odo_dir(), quarters));
    odo_mark_turn();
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
    MVGoFoward((int8_t)param(P_SPEED));
}

MoveResult seek_step(void)
{
    if (motion_bumped()) return MOVE_BUMP;
    if (irlog_front_blocked()) {
        MVAllStop();
        return MOVE_FRONT;
    }
    if (irlog_wall(m.side)) return MOVE_DONE;
    if (odo_meter() - m.start >= m.limit) {
        MVAllStop();
        return MOVE_LIMIT;
    }
    MVGoFoward((int8_t)param(P_SPEED));
    return MOVE_RUNNING;
}

void move_start(int16_t cm)
{
    m.forward = cm >= 0;
    irlog_front_clear();
    int32_t ticks = ((int32_t)(cm < 0 ? -cm : cm) * 10 + SE_TICK_MM / 2) / SE_TICK_MM;
    int8_t speed = (int8_t)param(P_SPEED);
    if (ticks == 0) {
        MVAllStop();
        return;
    }
    MVGoFowardT(m.forward ? speed : (int8_t)-speed, (int16_t)ticks);
}

/* About 22 degrees away from the side that bumped; the heading of
 * odometry stays, since the wall follower will square the robot up. */
void nudge_start(int8_t away_side)
{
    int16_t t = (int16_t)(param(P_TICKS90) / 4);
    MVTurn(away_side == ROBOT_SIDE_RIGHT ? t : (int16_t)-t);
}

MoveResult move_step(void)
{
    if (motion_bumped()) return MOVE_BUMP;
    if (m.forward && irlog_front_blocked()) {
        MVReset();
        MVAllStop();
        return MOVE_FRONT;
    }
    return MVIsBlocking() ? MOVE_RUNNING : MOVE_DONE;
}
