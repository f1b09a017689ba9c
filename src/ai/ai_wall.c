/*
 * ai_wall.c - the follow-wall module (thesis chapter 4.3.4).
 *
 * Keeps the robot parallel to the wall on one side at about P_TARGET cm.
 * The steering command is a damped law on the side distance d:
 *     rotation = -(Krate * drift + Kdist * (d - target))      (right side)
 * with the drift (the rate d changes, from the IR log's least-squares
 * slope over the last second) as the damping term: it turns the robot
 * back towards parallel before the distance error grows, so the weaving
 * the thesis fought dies out within a few seconds rather than building up,
 * and the distance term pulls the robot back into its band.
 *
 * A rapid change of d (a step of P_JUMP cm or more between two filtered
 * readings) puts the module in a transitory state: it drives straight on
 * until the readings settle, then compares the distances before and after.
 * Nearly equal: it was noise, and following resumes.  Different by
 * P_LM_MIN cm or more: a discontinuity in the wall - a landmark - and the
 * module stops for the decision level.  It also stops when contact is
 * lost, when something blocks the way ahead, and on a bump.
 */
#include "ai/ai_internal.h"

#define SETTLE_STEPS 4   /* readings within 1 cm of each other that end a transition */
#define TRANSIT_MAX 60   /* steps a transition may last */

typedef struct Wall {
    uint8_t side;
    bool transit;
    int16_t before;
    int16_t last;
    uint8_t settle, steps;
    bool closer;
    int16_t size;
} Wall;

static Wall w;

void wall_start(uint8_t side)
{
    w.side = side;
    w.transit = false;
    w.last = irlog_dist(side);
    w.settle = w.steps = 0;
}

void wall_last_step(bool *closer, int16_t *size)
{
    *closer = w.closer;
    *size = w.size;
}

static int8_t clamp9(int32_t v) { return (int8_t)(v > 9 ? 9 : v < -9 ? -9 : v); }

static void steer(int16_t d)
{
    int16_t drift = 0; /* cm/s x 10 */
    irlog_slope(w.side, &drift);
    /* units of MVGoFowardWA: Krate/100 per cm/s, Kdist/100 per cm */
    int32_t u = ((int32_t)param(P_KRATE) * drift / 10 + (int32_t)param(P_KDIST) * (d - param(P_TARGET))) / 100;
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
    if (mag < param(P_LM_MIN)) return MOVE_RUNNING; /* noise */
    w.closer = delta < 0;
    w.size = mag;
    return MOVE_STEP;
}
