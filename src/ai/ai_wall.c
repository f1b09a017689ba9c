/*
 * ai_wall.c - the follow-wall module (thesis chapter 4.3.4).
 *
 * Keeps the robot parallel to the wall on one side, in a lane P_TARGET cm
 * from it.  The steering command is a damped law
 *     rotation = -(Kyaw * heading_error + Kdist * lane_error)
 * where the heading error is odometry's estimate of the angle to the wall:
 * the rotation the AI has asked for, blended with what the IR sees (the
 * rate the side distance changes, from the IR log's least-squares slope,
 * over the robot's speed).  The blend keeps the estimate smooth where the
 * readings are noisy (a black cabinet) and honest over time; steering on
 * it turns the robot back to parallel before an error grows, so the
 * weaving the thesis fought dies out in a few seconds.  The lane error is
 * where the robot is across the hallway against where it should be.  Lateral position comes from the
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
 * for the decision level, which resumes it with ai_wall_resume().  It also
 * stops when contact is lost, when something blocks the way ahead, and on
 * a bump.
 */
#include "ai_internal.h"

#include <string.h>

#define SETTLE_STEPS 4   /* readings within 1 cm of each other that end a transition */
#define TRANSIT_MAX 60   /* steps a transition may last */
#define BAND_IN 10       /* cm nearer than the target before the lane moves */
#define BAND_OUT 25      /* ... farther */
#define SETTLE_NEW 12    /* steps after a new wall is found before its lane is set */
#define BAND_RUN 8       /* steps outside the band before the lane moves */
#define REGAIN_MM 100    /* a wall regained this near its old face is that face */
#define YAW_BLEND 16     /* the IR's heading corrects the estimate by 1/16 a step */
#define YAW_BLEND_MOUSE 256 /* ... by 1/256 while the mouse keeps the heading */
#define SCATTER_MAX 16   /* readings scattering more (cm x 10) do not correct it */

typedef struct Wall {
    uint8_t side;
    uint8_t towards;    /* axis direction from the robot to the wall */
    int32_t wall_at;    /* where the wall is along `towards`, mm */
    int32_t near_at;    /* the nearest face of it seen since it was found */
    int32_t lane;       /* where the robot should be along `towards`, mm */
    bool transit;
    bool lane_set;      /* a new wall's lane waits for its readings to settle */
    uint8_t age;        /* steps since the wall was found */
    int32_t seen[SETTLE_NEW]; /* where the settling wall was seen, mm */
    uint8_t out_run;    /* steps in a row outside the band */
    int16_t before;
    int16_t last;
    uint8_t settle, steps;
    bool closer;
    int16_t size;
} Wall;

static Wall w;

void ai_wall_init(void) { memset(&w, 0, sizeof w); }

static void anchor(uint8_t side)
{
    w.side = side;
    w.transit = false;
    w.last = ai_ir_dist(side);
    w.settle = w.steps = 0;
    w.towards = ai_odo_dir_side(ai_odo_dir(), side);
    w.wall_at = ai_odo_along(w.towards) + (int32_t)w.last * 10;
    ai_ir_front_clear();
}

/* A newly found wall: the first readings come off its edge at an angle,
 * so its lane is set only once they have settled (SETTLE_NEW steps). */
void ai_wall_start(uint8_t side)
{
    anchor(side);
    w.near_at = w.wall_at;
    w.lane = w.wall_at - (int32_t)ai_param(P_TARGET) * 10;
    w.lane_set = false;
    w.age = 0;
    w.out_run = 0;
}

/* The lane keeps P_TARGET from the nearest face of the wall, so a shelf
 * set back is passed on the line the cabinets beside it set. */
static void near_face(int32_t at)
{
    if (at < w.near_at) w.near_at = at;
    w.lane = w.near_at - (int32_t)ai_param(P_TARGET) * 10;
}

/* A new wall's face: the median of where it was seen while settling, so
 * neither an edge seen at an angle nor a wild reading sets the lane. */
static int32_t settled_face(void)
{
    int32_t v[SETTLE_NEW];
    for (uint8_t i = 0; i < SETTLE_NEW; i++) {
        int32_t x = w.seen[i];
        uint8_t j = i;
        while (j > 0 && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
    return v[SETTLE_NEW / 2];
}

void ai_wall_resume(uint8_t side)
{
    int32_t near = w.near_at;
    uint8_t towards = w.towards;
    anchor(side);
    w.near_at = towards == w.towards ? near : w.wall_at;
    near_face(w.wall_at);
    w.lane_set = true;
}

int16_t ai_wall_lane_distance(void)
{
    return (int16_t)((w.lane + (int32_t)ai_param(P_TARGET) * 10 - ai_odo_along(w.towards)) / 10);
}

/* The same wall again after a gap (a room's doorway, or a black cabinet
 * the IR could not see): the lane is kept.  If the wall now seen stands
 * where its near face was, the robot's place across the hallway is taken
 * from it again (what it drifted while blind is corrected); a surface
 * set back or forward is just a different surface of the same wall. */
void ai_wall_regain(uint8_t side)
{
    int32_t near = w.near_at, lane = w.lane;
    uint8_t towards = ai_odo_dir_side(ai_odo_dir(), side);
    bool same = towards == w.towards && w.lane_set;
    ai_wall_start(side);
    if (!same) return;
    int32_t d = (int32_t)ai_ir_dist(side) * 10;
    int32_t expected = near - ai_odo_along(towards);
    w.near_at = near;
    w.lane = lane;
    w.lane_set = true;
    if (d - expected <= REGAIN_MM && expected - d <= REGAIN_MM) {
        ai_odo_set_along(towards, near - d);
        w.wall_at = near;
    } else if (w.wall_at < w.near_at) {
        near_face(w.wall_at);
    }
}

void ai_wall_last_step(bool *closer, int16_t *size)
{
    *closer = w.closer;
    *size = w.size;
}

/* Lateral dead reckoning: the wall stays put, so the side distance tells
 * where the robot is across the hallway.  Smoothed, since a reading is
 * noisy and the robot is never exactly square to the wall. */
static void track_lateral(int16_t d)
{
    int32_t want = w.wall_at - (int32_t)d * 10, now = ai_odo_along(w.towards);
    ai_odo_set_along(w.towards, now + (want - now) / 4);
}

/* The heading the IR sees: drifting away from a wall on the right at
 * v cm/s means the robot points v/speed radians to the left of it.  It
 * corrects odometry's estimate, which the blind moves steer by.  Returns
 * the drift (cm/s x 10), or false when the wall reads too noisily (a black
 * cabinet) to say anything. */
static bool see_heading(int16_t *drift)
{
    int16_t scatter = 0;
    if (!ai_ir_slope(w.side, drift, &scatter) || scatter > SCATTER_MAX) return false;
    int32_t v = (int32_t)ai_param(P_SPEED) * MV_SPEED_CM_S;
    int32_t seen = (int32_t)*drift * 5730 / v; /* mdeg: x10 cm/s / v * 180/pi * 1000 / 10 */
    if (w.side == ROBOT_SIDE_LEFT) seen = -seen;
    int32_t yaw = ai_odo_yaw();
    /* the mouse measures turns; the IR's view of a wall, which any
     * furniture along it bends, only takes out its slow drift */
    ai_odo_yaw_set(yaw + (seen - yaw) / (ai_odo_mouse_ok() ? YAW_BLEND_MOUSE : YAW_BLEND));
    return true;
}

static void steer(int16_t d)
{
    /* the wall has moved for good: the lane follows it into the band */
    int16_t lo = (int16_t)(ai_param(P_TARGET) - BAND_IN), hi = (int16_t)(ai_param(P_TARGET) + BAND_OUT);
    bool out = w.lane_set && (d < lo || d > hi);
    w.out_run = out ? (uint8_t)(w.out_run + 1) : 0;
    if (w.out_run >= BAND_RUN) {
        w.near_at = d < lo ? w.wall_at + (int32_t)(ai_param(P_TARGET) - lo) * 10
                           : w.wall_at - (int32_t)(hi - ai_param(P_TARGET)) * 10;
        w.lane = w.near_at - (int32_t)ai_param(P_TARGET) * 10;
        w.out_run = 0;
    }
    /* how far the robot is from its lane, away from the wall positive (cm) */
    int32_t off = w.lane_set ? (w.lane - ai_odo_along(w.towards)) / 10 : 0;
    int16_t drift = 0;
    AI_SAY3("wall", d, off, (int32_t)w.lane_set * 1000 + w.age);
    int32_t u; /* thousandths of a rotation step */
    if (see_heading(&drift)) {
        /* units of MVGoFowardWA: Krate/100 per cm/s, Kdist/100 per cm */
        u = ((int32_t)ai_param(P_KRATE) * drift / 10 + (int32_t)ai_param(P_KDIST) * off) * 10;
        if (w.side == ROBOT_SIDE_RIGHT) u = -u; /* towards a wall on the right is clockwise */
    } else {
        /* a wall too noisy to steer by: hold the heading odometry keeps */
        u = (int32_t)ai_param(P_KDIST) * off * 10;
        if (w.side == ROBOT_SIDE_RIGHT) u = -u;
        u += ai_motion_heading_hold_x1000();
    }
    ai_motion_motor_go((int8_t)ai_param(P_SPEED), ai_motion_steer_fine(u, 9));
}

MoveResult ai_wall_step(void)
{
    if (ai_motion_bumped()) return MOVE_BUMP;
    if (ai_ir_front_blocked()) {
        ai_motion_motor_stop();
        return MOVE_FRONT;
    }
    if (!ai_ir_wall(w.side)) return MOVE_LOST;
    int16_t d = ai_ir_dist(w.side);
    int16_t jump = (int16_t)(d - w.last);
    if (jump < 0) jump = (int16_t)-jump;
    if (!w.transit && jump >= ai_param(P_JUMP)) {
        w.transit = true;
        w.before = w.last;
        w.settle = w.steps = 0;
    }
    if (!w.transit) {
        track_lateral(d);
        if (!w.lane_set) {
            w.seen[w.age++] = ai_odo_along(w.towards) + (int32_t)d * 10;
            if (w.age >= SETTLE_NEW) {
                w.near_at = settled_face();
                w.lane = w.near_at - (int32_t)ai_param(P_TARGET) * 10;
                w.lane_set = true;
            }
        }
        steer(d);
        w.last = d;
        return MOVE_RUNNING;
    }
    /* transitory: straight on, holding the heading, until the readings settle */
    ai_motion_motor_go((int8_t)ai_param(P_SPEED), ai_motion_heading_hold(4));
    w.steps++;
    w.settle = jump <= 1 ? (uint8_t)(w.settle + 1) : 0;
    w.last = d;
    if (w.settle < SETTLE_STEPS && w.steps < TRANSIT_MAX) return MOVE_RUNNING;
    w.transit = false;
    int16_t delta = (int16_t)(d - w.before);
    int16_t mag = delta < 0 ? (int16_t)-delta : delta;
    ai_ir_forget(w.side);
    w.wall_at = ai_odo_along(w.towards) + (int32_t)d * 10; /* the wall moved, the robot did not */
    if (!w.lane_set) {
        /* a new wall still settling: no landmark; its lane waits for
         * steady readings again */
        w.age = 0;
        return MOVE_RUNNING;
    }
    if (mag < ai_param(P_LM_MIN)) return MOVE_RUNNING; /* noise */
    w.closer = delta < 0;
    w.size = mag;
    return MOVE_STEP;
}
