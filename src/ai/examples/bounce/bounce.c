/*
 * bounce.c - an example AI: wander the floor at random, never touching
 * anything.
 *
 * It drives straight on until a rangefinder or the sonar sees something
 * close (ahead, at a front corner, or at a side while driving past it),
 * stops, and turns
 * on the spot by a random angle, away from the nearer side, then drives on.
 * A bump (which should not happen) backs it off first.  The randomness is
 * a small linear congruential generator stirred by the sensors' readings,
 * so a run is repeatable for the same world and seed, and two bodies
 * (botsim direct, the firmware) wander alike without being identical.
 *
 * robot_api.h only, integers only, no library: it runs as it is in
 * botsim, on the simulated C167 (botsim --firmware) and on the robot.
 * Copy this folder anywhere and see docs/your-ai.md.
 */
#include "robot_ai.h"

#define SPEED 5       /* speed factor (x5 cm/s) */
#define NEAR_AHEAD 45 /* cm ahead that stops it */
#define NEAR_CORNER 32 /* cm at a front corner */
#define NEAR_SIDE 24  /* cm at a side: turning on the spot swings the corners out 22 cm from the centre */
#define TICKS_MIN 10  /* a turn is 45 to about 170 degrees: 10 to 36 ticks */
#define TICKS_SPAN 27

static uint32_t rng;

static uint16_t rand16(void)
{
    rng = rng * 1103515245u + 12345u;
    return (uint16_t)(rng >> 16);
}

static void bounce_init(void)
{
    rng = 20021u; /* the thesis's year, as good a seed as any */
    MVAllStop();
    SNRSetFowardScan();
}

static bool near(uint8_t cm, uint8_t limit) { return cm != IR_NONE && cm < limit; }

/* The sonar sees what the IRs may not: a black cabinet reflects too
 * little infrared, but echoes sound well. */
static bool sonar_near(int16_t limit)
{
    int16_t d;
    return SNRGetFowardDistance(&d) && d < limit;
}

/* The nearer of two readings, IR_NONE counting as far. */
static uint8_t nearer(uint8_t a, uint8_t b) { return a < b ? a : b; }

/* Turn away from the side that sees nearer, at the front corner or the
 * side. */
static void turn_away(uint8_t lf, uint8_t rf)
{
    int16_t ticks = (int16_t)(TICKS_MIN + rand16() % TICKS_SPAN);
    bool left_nearer = nearer(lf, IRGetLeftD()) < nearer(rf, IRGetRightD());
    MVAllStop();
    MVTurn(left_nearer ? (int16_t)-ticks : ticks); /* negative: clockwise, to the right */
}

static void bounce_step(void)
{
    uint8_t front = IRGetFrontD(), lf = IRGetLFrontD(), rf = IRGetRFrontD();
    rng ^= (uint32_t)front << 8 ^ lf ^ (uint32_t)rf << 16;
    if (MVIsBlocking()) return; /* turning, or backing off */
    if (BMPGetByte() & (BMP_FRONTLEFT | BMP_FRONTRIGHT)) {
        MVGoFowardT(-3, 6);
        return;
    }
    if (near(front, NEAR_AHEAD) || near(lf, NEAR_CORNER) || near(rf, NEAR_CORNER) || sonar_near(NEAR_AHEAD + 10) ||
        near(IRGetLeftD(), NEAR_SIDE) || near(IRGetRightD(), NEAR_SIDE)) {
        turn_away(lf, rf);
        return;
    }
    MVGoFoward(SPEED);
}

ROBOT_AI("bounce", bounce_init, bounce_step, NULL, NULL);
