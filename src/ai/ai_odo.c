/*
 * ai_odo.c - dead reckoning from the shaft encoders.
 *
 * The robot only ever travels along walls that meet at right angles, so,
 * as in the thesis, position is kept along the four axis directions: the
 * distance the tracks report (their mean) is added along the heading the
 * AI's own 90-degree turns have set.  Small steering corrections do not
 * change that heading; they only make the robot weave a little, which
 * shows up as a slight over-count of distance that a closed loop removes.
 * The heading off the axis (yaw) is kept from the optical mouse while it
 * tracks the floor: it sits ahead of the turning centre, so every turn
 * moves it sideways (P_MOUSE_UDEG per count) whether or not the tracks
 * slip.  Whether it tracks is checked against the encoders, whose travel
 * its forward counts must match to within 40% over every 10 cm; when it
 * does not (too fast, a shiny floor, unplugged), the yaw falls back to the
 * rotation the AI asks for, and a turn on the spot to the turn the
 * encoders counted.  The wall follower also corrects the yaw from what the
 * IR sees.
 * Sideways, the wall follower keeps the position honest: while it follows
 * a wall, the robot's distance from that wall is its lateral position
 * (ai_odo_set_along), so drifting towards or away from a wall is not lost.
 * The encoder counters are never reset, so that other users of them are
 * undisturbed; their wrap-around is handled by 16-bit differences.
 */
#include "ai_internal.h"

typedef struct Odo {
    int16_t last1, last2;
    int32_t x, y;     /* mm */
    int32_t meter;    /* mm */
    int32_t frac;     /* um not yet a whole mm */
    uint8_t dir;
    int16_t turn1, turn2; /* counters at the last turn mark */
    int8_t angle;     /* rotation factor in force */
    int32_t yaw;      /* heading off the axis, millidegrees, counter-clockwise */
    int16_t mx, my;   /* mouse counters at the last update */
    int32_t mfrac;    /* udeg of mouse turn not yet a whole mdeg */
    int32_t cfrac;    /* ninths of a mdeg of commanded turn not yet a whole one */
    int32_t win_enc, win_mouse; /* the tracking check: um by encoders, by mouse */
    bool mouse_ok;
    bool turning;     /* a rotation on the spot is under way */
    int16_t turn_ticks;
    int32_t turn_axis, turn_rot; /* mdeg */
} Odo;

#define TRUST_WINDOW_UM 100000L /* the tracking check's stretch */
#define TRUST_PERMILLE 600      /* the share of it the mouse must see */

static Odo odo;

static void odo_mark_turn(void);
static int16_t odo_turned(void);

uint8_t ai_odo_dir_add(uint8_t dir, int8_t quarters) { return (uint8_t)((dir + 4 + (quarters % 4)) % 4); }

uint8_t ai_odo_dir_side(uint8_t heading, uint8_t side)
{
    return ai_odo_dir_add(heading, side == ROBOT_SIDE_LEFT ? 1 : -1);
}

void ai_odo_init(void)
{
    odo.last1 = SEGetTick1();
    odo.last2 = SEGetTick2();
    odo.x = odo.y = 0;
    odo.meter = 0;
    odo.frac = 0;
    odo.dir = ROBOT_DIR_E;
    odo.angle = 0;
    odo.yaw = 0;
    odo.mx = MSGetX();
    odo.my = MSGetY();
    odo.mfrac = 0;
    odo.cfrac = 0;
    odo.win_enc = odo.win_mouse = 0;
    odo.mouse_ok = false;
    odo.turning = false;
    odo_mark_turn();
}

bool ai_odo_mouse_ok(void) { return odo.mouse_ok; }

static int16_t diff16(int16_t now, int16_t before)
{
    return (int16_t)(uint16_t)((uint16_t)now - (uint16_t)before);
}

/* The turn the mouse saw, mdeg, keeping the remainder. */
static int32_t mouse_turn(int16_t dy)
{
    odo.mfrac += (int32_t)dy * ai_param(P_MOUSE_UDEG);
    int32_t mdeg = odo.mfrac / 1000;
    odo.mfrac -= mdeg * 1000;
    return mdeg;
}

/* Over every stretch of straight travel the mouse must have seen most of
 * what the encoders counted. */
static void mouse_check(int32_t enc_um, int16_t dx)
{
    odo.win_enc += enc_um < 0 ? -enc_um : enc_um;
    odo.win_mouse += (int32_t)((int32_t)(dx < 0 ? -dx : dx) * 10000L / ai_param(P_MOUSE_CPCM));
    if (odo.win_enc < TRUST_WINDOW_UM) return;
    odo.mouse_ok = ai_param(P_MOUSE_UDEG) != 0 && odo.win_mouse / 100 * 1000 >= odo.win_enc / 100 * TRUST_PERMILLE;
    odo.win_enc = odo.win_mouse = 0;
}

static void turn_end(void);

void ai_odo_turn_begin(int16_t ticks, int32_t axis)
{
    if (odo.turning) turn_end();
    odo_mark_turn();
    odo.turning = ticks != 0;
    odo.turn_ticks = ticks;
    odo.turn_axis = axis;
    odo.turn_rot = 0;
    if (!odo.turning) odo.yaw -= axis;
}

/* The turn is over: keep how far it really went.  The encoders' figure
 * stands unless the mouse has been tracking and agrees with it to within
 * half (a mouse that lost the floor mid-turn sees far less). */
static void turn_end(void)
{
    int32_t enc = (int32_t)((int32_t)odo_turned() * 90000L / ai_param(P_TICKS90));
    if (odo.turn_ticks < 0) enc = -enc;
    int32_t gap = odo.turn_rot - enc, half = (enc < 0 ? -enc : enc) / 2;
    bool agree = gap <= half && gap >= -half;
    int32_t turned = odo.mouse_ok && agree ? odo.turn_rot : enc;
    odo.yaw += turned - odo.turn_axis;
    odo.turning = false;
}

void ai_odo_command(int8_t angle) { odo.angle = angle; }
int32_t ai_odo_yaw(void) { return odo.yaw; }
void ai_odo_yaw_set(int32_t mdeg) { odo.yaw = mdeg; }
void ai_odo_yaw_add(int32_t mdeg) { odo.yaw += mdeg; }

void ai_odo_update(void)
{
    int16_t t1 = SEGetTick1(), t2 = SEGetTick2();
    int16_t d1 = (int16_t)(uint16_t)((uint16_t)t1 - (uint16_t)odo.last1);
    int16_t d2 = (int16_t)(uint16_t)((uint16_t)t2 - (uint16_t)odo.last2);
    odo.last1 = t1;
    odo.last2 = t2;
    int16_t mx = MSGetX(), my = MSGetY();
    int16_t mdx = diff16(mx, odo.mx), mdy = diff16(my, odo.my);
    odo.mx = mx;
    odo.my = my;
    int32_t seen = mouse_turn(mdy);
    if (odo.turning) {
        odo.turn_rot += seen;
        if (!MVIsBlocking()) turn_end();
        return; /* a turn on the spot goes nowhere */
    }
    if (odo.mouse_ok) {
        odo.yaw += seen;
    } else {
        /* the rotation asked for: 10/9 deg/s a step, for one AI step, in
         * ninths of a mdeg so that nothing is lost to rounding */
        odo.cfrac += (int32_t)odo.angle * 10 * ROBOT_STEP_MS;
        int32_t mdeg = odo.cfrac / 9;
        odo.cfrac -= mdeg * 9;
        odo.yaw += mdeg;
    }
    mouse_check(((int32_t)d1 + d2) * (SE_TICK_MM / 2) * 1000L, mdx);
    /* mean of the two tracks, in mm: (d1 + d2) / 2 * SE_TICK_MM, less the
     * tracks' calibrated slip (P_SCALE per mille); the remainder is kept so
     * that no distance is lost to rounding */
    odo.frac += ((int32_t)d1 + d2) * (SE_TICK_MM / 2) * (int32_t)ai_param(P_SCALE);
    int32_t mm = odo.frac / 1000;
    odo.frac -= mm * 1000;
    odo.meter += mm < 0 ? -mm : mm;
    switch (odo.dir) {
    case ROBOT_DIR_E: odo.x += mm; break;
    case ROBOT_DIR_N: odo.y += mm; break;
    case ROBOT_DIR_W: odo.x -= mm; break;
    default: odo.y -= mm; break;
    }
}

int32_t ai_odo_x(void) { return odo.x; }
int32_t ai_odo_y(void) { return odo.y; }
uint8_t ai_odo_dir(void) { return odo.dir; }
void ai_odo_set_dir(uint8_t dir) { odo.dir = (uint8_t)(dir & 3); }
void ai_odo_set_pos(int32_t x_mm, int32_t y_mm)
{
    odo.x = x_mm;
    odo.y = y_mm;
}
int32_t ai_odo_meter(void) { return odo.meter; }

int32_t ai_odo_along(uint8_t dir)
{
    switch (dir & 3) {
    case ROBOT_DIR_E: return odo.x;
    case ROBOT_DIR_N: return odo.y;
    case ROBOT_DIR_W: return -odo.x;
    default: return -odo.y;
    }
}

void ai_odo_set_along(uint8_t dir, int32_t v)
{
    switch (dir & 3) {
    case ROBOT_DIR_E: odo.x = v; break;
    case ROBOT_DIR_N: odo.y = v; break;
    case ROBOT_DIR_W: odo.x = -v; break;
    default: odo.y = -v; break;
    }
}

static void odo_mark_turn(void)
{
    odo.turn1 = SEGetTick1();
    odo.turn2 = SEGetTick2();
}

static int16_t odo_turned(void)
{
    int16_t d1 = (int16_t)(uint16_t)((uint16_t)SEGetTick1() - (uint16_t)odo.turn1);
    int16_t d2 = (int16_t)(uint16_t)((uint16_t)SEGetTick2() - (uint16_t)odo.turn2);
    if (d1 < 0) d1 = (int16_t)-d1;
    if (d2 < 0) d2 = (int16_t)-d2;
    return (int16_t)((d1 + d2) / 2);
}
