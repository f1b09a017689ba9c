/*
 * wallfollow.c - an example AI: keep a wall on the right and follow it
 * round the floor, for ever.
 *
 * The smallest whole AI: one table (robot_ai.h), a step that reads the
 * rangefinders and steers.  Each step (every ROBOT_STEP_MS) it looks
 * ahead first, then to the right:
 *   - something close ahead (the front IRs, or the sonar, which hears a
 *     black cabinet the IRs hardly see), or at either front corner: turn
 *     left on the spot, 45 degrees at a time (MVTurn blocks; the next
 *     steps wait);
 *   - a bump: back off a little, then the same;
 *   - no wall on the right: curve right until one is found (an outside
 *     corner, or the start in the open);
 *   - else steer to keep the right sensor at TARGET cm: the further off,
 *     the harder the turn, and harder still while the right front sensor
 *     sees the wall coming, up to MAX_ROT rotation steps.
 * It uses robot_api.h only, integers only, no library: it runs as it is
 * in botsim, on the simulated C167 (botsim --firmware) and on the robot.
 * Copy this folder anywhere and see docs/your-ai.md.
 */
#include "robot_ai.h"

#define TARGET 30    /* cm the right sensor keeps from the wall */
#define SPEED 4      /* speed factor (x5 cm/s) */
#define MAX_ROT 6    /* the sharpest steering, rotation steps */
#define NEAR_AHEAD 40 /* cm: turn away from a wall this close ahead */
#define NEAR_CORNER 28 /* cm: ... or this close at a front corner */
#define TICKS_45 10  /* encoder ticks of a 45-degree turn on the spot */
#define ANGLE_SEEN 100 /* cm: the right front sensor seeing the wall nearer than this */
#define BACK_TICKS 6 /* encoder ticks to back off after a bump */

static void wf_init(void)
{
    MVAllStop();
    SNRSetFowardScan();
}

static int16_t clamp(int16_t v, int16_t lim) { return v < -lim ? (int16_t)-lim : v > lim ? lim : v; }

static bool near(uint8_t cm, uint8_t limit) { return cm != IR_NONE && cm < limit; }

/* The sonar sees what the IRs may not: a black cabinet reflects too
 * little infrared, but echoes sound well. */
static bool sonar_near(int16_t limit)
{
    int16_t d;
    return SNRGetFowardDistance(&d) && d < limit;
}

static void wf_step(void)
{
    uint8_t right = IRGetRightD();
    if (MVIsBlocking()) return; /* a turn or a back-off under way */
    if (BMPGetByte() & (BMP_FRONTLEFT | BMP_FRONTRIGHT)) {
        MVGoFowardT(-3, BACK_TICKS);
        return;
    }
    if (near(IRGetFrontD(), NEAR_AHEAD) || near(IRGetLFrontD(), NEAR_CORNER) || near(IRGetRFrontD(), NEAR_CORNER) ||
        sonar_near(NEAR_AHEAD + 10)) {
        MVTurn(TICKS_45); /* counter-clockwise: away from the right wall */
        return;
    }
    if (right == IR_NONE) {
        MVGoFowardWA(3, -MAX_ROT); /* curve right to find the wall */
        return;
    }
    /* too far: turn right (clockwise, negative); too near: left.  The
     * right front sensor sees the wall only when the robot heads into it
     * (parallel, its ray meets the wall beyond its range): the nearer,
     * the more it turns away, before the side distance has even changed,
     * which damps the weaving a distance-only law would do. */
    int16_t rot = (int16_t)(((int16_t)TARGET - (int16_t)right) / 3);
    uint8_t rf = IRGetRFrontD();
    if (rf != IR_NONE && rf < ANGLE_SEEN) rot = (int16_t)(rot + (ANGLE_SEEN - rf) / 8);
    MVGoFowardWA(SPEED, (int8_t)clamp(rot, MAX_ROT));
}

ROBOT_AI("wallfollow", wf_init, wf_step, NULL, NULL);
