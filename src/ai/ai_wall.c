/*
 * ai_wall.c - the follow-wall module (thesis chapter 4.3.4).
 *
 * Keeps the robot parallel to the wall on one side, in a lane P_TARGET cm
 * from it.  The steering command is a damped law
 *     rotation = -(Krate * drift + Kdist * lane_error)        (right side)
 * where the drift is the rate the side distance changes (the IR log's
 * least-squares slope over the last second): it turns the robot back to
 * parallel before an error grows, so the weaving the thesis fought dies
 * out in a few seconds.  The lane error is where the robot is across the
 * hallway against where it should be.  Lateral position comes from the
 * side distance (odometry's sideways half, kept here), but the lane is set
 * when the wall is first found, not after every step in it: passing a
 * shelf set back or a cabinet standing forward, the robot keeps its line
 * instead of weaving in and out (the thesis's reason for a range rather
 * than a fixed distance).  Only when the wall really runs somewhere else -
 * the side distance leaves the band around the target - does the lane
 * move with it.
 *
 * A rapid change of the side distance (P_JUMP cm or more between two
 * filtered readings) puts the module in a transitory state: it drives
 * straight on until the readings settle, then compares the distances
 * before and after.  Nearly equal: it was noise.  Different by P_LM_MIN
 * or more: a discontinuity in the wall - a landmark - and the module stops
 * for the decision level, which resumes it with wall_resume().  It also
 * stops when contact is lost, when something blocks the way ahead, and on
 * a bump.
 */
#include "ai/ai_internal.h"

#define SETTLE_STEPS 4   /* readings within 1 cm of each other that end a transition */
#define TRANSIT_MAX 60   /* steps a transition may last */
#define BAND_IN 10       /* cm nearer than the target before the lane moves */
#define BAND_OUT 25      /* ... farther */

typedef struct Wall {
    uint8_t side;
    uint8_t towards;    /* axis direction from the robot to the wall */
    int32_t wall_at;    /* where the wall is along `towards`, mm */
    int32_t lane;       /* where the robot should be along `towards`, mm */
    bool transit;
    int16_t before;
    int16_t last;
    uint8_t settle, steps;
    bool closer;
    int16_t size;
} Wall;

static Wall w;

static void anchor(uint8_t side)
{
    w.side = side;
    w.transit = false;
    w.last = irlog_dist(side);
    w.settle = w.steps = 0;
    w.towards = dir_side(odo_dir(), side);
    w.wall_at = odo_along(w.towards) + (int32_t)w.last * 10;
    irlog_front_clear();
}

void wall_start(uint8_t side)
{
    anchor(side);
    w.lane = w.wall_at - (int32_t)param(P_TARGET) * 10;
}

void wall_resume(uint8_t side)
{
    int32_t lane = w.lane;
    uint8_t towards = w.towards;
    anchor(side);
    if (towards == w.towards) w.lane = lane;
    else w.lane = w.wall_at - (int32_t)param(P_TARGET) * 10;
}

void wall_last_step(bool *closer, int16_t *size)
{
    *closer = w.closer;
    *size = w.size;
}

static int8_t clamp9(int32_t v) { return (int8_t)(v > 9 ? 9 : v < -9 ? -9 : v); }

/* Lateral dead reckoning: the wall stays put, so the side distance tells
 * where the robot is across the hallway.  Smoothed, since a reading is
 * noisy and the robot is never exactly square to the wall. */
static void track_lateral(int16_t d)
{
    int32_t want = w.wall_at - (int32_t)d * 10, now = odo_along(w.towards);
    odo_set_along(w.towards, now + (want - now) / 4);
}

static void steer(int16_t d)
{
    /* the wall has moved for good: the lane follows it into the band */
    int16_t lo = (int16_t)(param(P_TARGET) - BAND_IN), hi = (int16_t)(param(P_TARGET) + BAND_OUT);
    if (d < lo) w.lane = w.wall_at - (int32_t)lo * 10;
    if (d > hi) w.lane = w.wall_at - (int32_t)hi * 10;
    int16_t drift = 0; /* cm/s x 10 */
    irlog_slope(w.side, &drift);
    /* how far the robot is from its lane, away from the wall positive (cm) */
    int32_t off = (w.lane - odo_along(w.towards)) / 10;
    /* units of MVGoFowardWA: Krate/100 per cm/s, Kdist/100 per cm */
    int32_t u = ((int32_t)param(P_KRATE) * drift / 10 + (int32_t)param(P_KDIST) * off) / 100;
    if (w.side == ROBOT_SIDE_RIGHT) u = -u; /* towards a wall on the right is clockwise */
    MVGoFowardWA((int8_t)param(P_SPEED), clamp9(u));
}

MoveResult wall_step(void)
{
    if (motion_bumped()) return MOVE_BUMP;
    if (irlog_front_blocked()) {
        MVAllStop();
        return MOVE_FRONT;
    }
    if (!irlog_wall(w.side)) return MOVE_LOST;
    int16_t d = irlog_dist(w.side);
    int16_t jump = (int16_t)(d - w.last);
    if (jump < 0) jump = (int16_t)-jump;
    if (!w.transit && jump >= param(P_JUMP)) {
        w.transit = true;
        w.before = w.last;
        w.settle = w.steps = 0;
    }
    if (!w.transit) {
        track_lateral(d);
        steer(d);
        w.last = d;
        return MOVE_RUNNING;
    }
    /* transitory: straight on until the readings settle */
    MVGoFoward((int8_t)param(P_SPEED));
    w.steps++;
    w.settle = jump <= 1 ? (uint8_t)(w.settle + 1) : 0;
    w.last = d;
    if (w.settle < SETTLE_STEPS && w.steps < TRANSIT_MAX) return MOVE_RUNNING;
    w.transit = false;
    int16_t delta = (int16_t)(d - w.before);
    int16_t mag = delta < 0 ? (int16_t)-delta : delta;
    irlog_forget(w.side);
    w.wall_at = odo_along(w.towards) + (int32_t)d * 10; /* the wall moved, the robot did not */
    if (mag < param(P_LM_MIN)) {
        /* noise: the wall is where it was, the lane with it */
        w.lane = w.wall_at - (int32_t)param(P_TARGET) * 10;
        return MOVE_RUNNING;
    }
    w.closer = delta < 0;
    w.size = mag;
    return MOVE_STEP;
}
