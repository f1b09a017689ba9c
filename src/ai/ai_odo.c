/*
 * ai_odo.c - dead reckoning along the heading the robot measures.
 *
 * The pose is a position (micrometres, kept whole so that nothing is lost
 * to rounding) and a heading (millidegrees, counter-clockwise, 0 = +x of
 * the robot's frame), integrated every step along the heading at the
 * middle of the step with the sine table of ai_trig.c.  Walls at any
 * angle, and curves, are followed and mapped where they are: nothing here
 * assumes the four axis directions.
 *
 * Heading.  The optical mouse sits ahead of the turning centre, so every
 * rotation moves it sideways (P_MOUSE_UDEG per count) whether or not the
 * tracks slip: while it tracks the floor it measures the heading, also
 * while the robot steers.  Whether it tracks is checked against the
 * encoders: over every 10 cm its forward count must see at least 60% of
 * what they counted.  When it does not (too fast, a shiny floor,
 * unplugged), and while a bump switch is pressed (the body slides along
 * what it touches, sideways under the mouse), the heading follows the
 * rotation the AI commands, and a turn on the spot what the encoders
 * counted.  A turn on the spot is
 * measured whole: the mouse's figure stands if it agrees with the
 * encoders' to within half (a mouse that lost the floor mid-turn sees far
 * less).
 *
 * Distance.  The mouse counts the floor itself (P_MOUSE_CPCM a cm), not
 * the tracks, so while it tracks its forward count is the distance,
 * whatever the tracks slip.  The encoders are the fallback, at a scale
 * learnt from the mouse: every 2 m of straight travel that both measured,
 * the encoders' millimetres a mouse millimetre, blended in by a quarter
 * (P_SCALE is only where that starts).  Turns on the spot teach the ticks
 * a 90-degree turn takes in the same way, so a robot whose tracks or
 * encoders differ from its model still turns by the angle asked.
 *
 * The reference heading.  The AI steers by a second heading, `ref`: the
 * direction it means to go - the wall's direction while following one
 * (the follower sets it from what the IR sees), the old one plus the turn
 * after a turn on the spot.  Its difference from the measured heading is
 * the yaw every blind move turns back to zero; the axis direction nearest
 * to it is the robot's direction in the graph (ai_odo_dir).
 *
 * The encoder counters are never reset, so that other users of them are
 * undisturbed; their wrap-around is handled by 16-bit differences.
 */
#include "ai_internal.h"

typedef struct Odo {
    int16_t last1, last2; /* encoder counters at the last update */
    int16_t mx, my;       /* mouse counters at the last update */
    int32_t x, y;         /* um */
    int32_t meter;        /* mm travelled, forwards or back */
    int32_t mfrac_m;      /* um of travel not yet a whole mm of the odometer */
    int32_t th;           /* measured heading, mdeg, normalised */
    int32_t ref;          /* reference heading, mdeg, normalised */
    int32_t rot;          /* signed rotation measured since the last ai_odo_rot_mark, mdeg */
    int8_t angle;         /* rotation factor in force */
    int32_t mfrac;        /* udeg of mouse turn not yet a whole mdeg */
    int32_t cfrac;        /* ninths of a mdeg of commanded turn not yet a whole one */
    int32_t xfrac;        /* mouse X counts x 10000 not yet a whole um */
    int32_t efrac;        /* encoder travel x scale not yet a whole um */
    int32_t win_enc, win_mouse; /* the tracking check: um by encoders, by mouse */
    bool mouse_ok;
    bool mouse_untried;   /* no stretch of travel has checked the mouse yet */
    int32_t cal_enc, cal_mouse; /* the encoder scale's stretch: um by each */
    int16_t enc_scale;    /* learnt: mm of floor per 1000 mm the encoders count */
    int32_t t90;          /* learnt: encoder ticks of a 90-degree turn, x100 */
    int32_t udeg;         /* mouse: udeg a Y count (P_MOUSE_UDEG, corrected by loop closings) */
    int16_t p_scale, p_t90, p_udeg; /* the parameters these were learnt from */
    bool turning;         /* a rotation on the spot is under way */
    int16_t turn_ticks;
    int16_t turn1, turn2; /* counters when it began */
    int32_t turn_rot;     /* mdeg the mouse saw during it */
    bool grid_set;        /* the building's grid has been seen */
    int32_t grid;         /* its direction, mdeg, 0..90000 */
    int32_t grid_run;     /* mm of straight wall seen along it (weighted) */
    int32_t alt, alt_run; /* a second candidate: walls not along the grid, and how much of them */
    bool grid_early;      /* the last grid sample came before the first turn */
    int32_t turns;        /* turns on the spot of 45 degrees or more made */
} Odo;

#define TRUST_WINDOW_UM 100000L /* the tracking check's stretch */
#define TRUST_PERMILLE 600      /* the share of it the mouse must see */
#define CAL_WINDOW_UM 2000000L  /* the encoder scale's stretch */

static Odo odo;

static int16_t diff16(int16_t now, int16_t before) { return (int16_t)(uint16_t)((uint16_t)now - (uint16_t)before); }

uint8_t ai_odo_dir_add(uint8_t dir, int8_t quarters) { return (uint8_t)((dir + 4 + (quarters % 4)) % 4); }

uint8_t ai_odo_dir_side(uint8_t heading, uint8_t side)
{
    return ai_odo_dir_add(heading, side == ROBOT_SIDE_LEFT ? 1 : -1);
}

uint8_t ai_odo_dir_of(int32_t mdeg)
{
    int32_t a = ai_norm(mdeg) + 405000L; /* 45 degrees past, kept positive */
    return (uint8_t)((a / 90000L) % 4);
}

/* What is learnt starts from the parameters, and starts again when one
 * of them is set. */
static void learnt_reset(void)
{
    if (odo.p_scale != ai_param(P_SCALE)) odo.enc_scale = odo.p_scale = ai_param(P_SCALE);
    if (odo.p_t90 != ai_param(P_TICKS90)) {
        odo.p_t90 = ai_param(P_TICKS90);
        odo.t90 = (int32_t)odo.p_t90 * 100;
    }
    if (odo.p_udeg != ai_param(P_MOUSE_UDEG)) odo.udeg = odo.p_udeg = ai_param(P_MOUSE_UDEG);
}

void ai_odo_init(void)
{
    odo.last1 = SEGetTick1();
    odo.last2 = SEGetTick2();
    odo.mx = MSGetX();
    odo.my = MSGetY();
    odo.x = odo.y = 0;
    odo.meter = odo.mfrac_m = 0;
    odo.th = odo.ref = odo.rot = 0;
    odo.angle = 0;
    odo.mfrac = odo.cfrac = odo.xfrac = odo.efrac = 0;
    odo.win_enc = odo.win_mouse = 0;
    odo.mouse_ok = false;
    odo.mouse_untried = true;
    odo.cal_enc = odo.cal_mouse = 0;
    odo.p_scale = odo.p_t90 = odo.p_udeg = -1;
    learnt_reset();
    odo.turning = false;
    odo.grid_set = false;
    odo.grid = odo.grid_run = 0;
    odo.alt = odo.alt_run = 0;
    odo.grid_early = false;
    odo.turns = 0;
}

bool ai_odo_mouse_ok(void) { return odo.mouse_ok; }
int16_t ai_odo_enc_scale(void) { return odo.enc_scale; }
int32_t ai_odo_t90(void) { return odo.t90; }
int32_t ai_odo_udeg(void) { return odo.udeg; }

void ai_odo_udeg_scale(int32_t num, int32_t den)
{
    if (den <= 0 || num <= 0) return;
    int32_t u = (int32_t)((int32_t)odo.udeg * (num / 16) / (den / 16));
    /* a loop closing may correct the mouse by a few per cent, no more */
    int32_t lo = (int32_t)ai_param(P_MOUSE_UDEG) * 95 / 100, hi = (int32_t)ai_param(P_MOUSE_UDEG) * 105 / 100;
    odo.udeg = u < lo ? lo : u > hi ? hi : u;
}

int16_t ai_odo_ticks_for(int32_t mdeg)
{
    learnt_reset();
    int32_t t = (mdeg / 10) * odo.t90 / 900000L; /* cdeg x ticks x 100 / (9000 x 100) */
    int32_t r = ((mdeg / 10) * odo.t90) % 900000L;
    if (r >= 450000L) t++;
    if (r <= -450000L) t--;
    return (int16_t)t;
}

/* The turn the mouse saw, mdeg, keeping the remainder. */
static int32_t mouse_turn(int16_t dy)
{
    odo.mfrac += (int32_t)dy * odo.udeg;
    int32_t mdeg = odo.mfrac / 1000;
    odo.mfrac -= mdeg * 1000;
    return mdeg;
}

/* Over every stretch of straight travel the mouse must have seen most of
 * what the encoders counted. */
static void mouse_check(int32_t enc_um, int32_t mouse_um)
{
    odo.win_enc += enc_um < 0 ? -enc_um : enc_um;
    odo.win_mouse += mouse_um < 0 ? -mouse_um : mouse_um;
    if (odo.win_enc < TRUST_WINDOW_UM) return;
    odo.mouse_ok = odo.udeg != 0 && ai_param(P_MOUSE_UDEG) != 0 &&
                   odo.win_mouse / 100 * 1000 >= odo.win_enc / 100 * TRUST_PERMILLE;
    odo.mouse_untried = false;
    odo.win_enc = odo.win_mouse = 0;
}

/* The encoders' scale, learnt from the mouse while it tracks. */
static void calibrate(int32_t enc_um, int32_t mouse_um)
{
    if (!odo.mouse_ok) {
        odo.cal_enc = odo.cal_mouse = 0;
        return;
    }
    odo.cal_enc += enc_um < 0 ? -enc_um : enc_um;
    odo.cal_mouse += mouse_um < 0 ? -mouse_um : mouse_um;
    if (odo.cal_enc < CAL_WINDOW_UM) return;
    int32_t seen = (odo.cal_mouse / 1000) * 1000 / (odo.cal_enc / 1000); /* per mille */
    int32_t s = odo.enc_scale + (seen - odo.enc_scale) / 4;
    odo.enc_scale = (int16_t)(s < 800 ? 800 : s > 1200 ? 1200 : s);
    odo.cal_enc = odo.cal_mouse = 0;
}

static void turn_end(void);

void ai_odo_turn_begin(int16_t ticks, int32_t axis)
{
    if (odo.turning) turn_end();
    odo.turn1 = SEGetTick1();
    odo.turn2 = SEGetTick2();
    odo.turning = ticks != 0;
    odo.turn_ticks = ticks;
    odo.turn_rot = 0;
    odo.ref = ai_norm(odo.ref + axis);
}

static int16_t odo_turned(void)
{
    int16_t d1 = diff16(SEGetTick1(), odo.turn1), d2 = diff16(SEGetTick2(), odo.turn2);
    if (d1 < 0) d1 = (int16_t)-d1;
    if (d2 < 0) d2 = (int16_t)-d2;
    return (int16_t)((d1 + d2) / 2);
}

/* The turn is over: keep how far it really went.  The encoders' figure
 * stands unless the mouse has been tracking (or has not been tried yet)
 * and agrees with it to within half; when it does, the mouse's figure
 * also teaches the ticks a quarter turn takes.  A robot whose first move
 * is a turn (put down at a node and sent somewhere) has travelled no
 * stretch to try the mouse on, and its encoders count that turn at the
 * untaught ticks a quarter turn takes, degrees out for the whole route:
 * the mouse's figure, if it agrees, is the better one then too. */
static void turn_end(void)
{
    int16_t ticks = odo_turned();
    int32_t enc = (int32_t)ticks * (int32_t)9000000 / odo.t90; /* mdeg */
    if (odo.turn_ticks < 0) enc = -enc;
    int32_t gap = odo.turn_rot - enc, half = (enc < 0 ? -enc : enc) / 2;
    bool agree = gap <= half && gap >= -half;
    bool by_mouse = (odo.mouse_ok || odo.mouse_untried) && agree && odo.udeg != 0 && ai_param(P_MOUSE_UDEG) != 0;
    int32_t turned = by_mouse ? odo.turn_rot : enc;
    AI_SAY3("turn", odo.turn_rot, enc, by_mouse ? odo.th : -odo.th);
    odo.th = ai_norm(odo.th + turned);
    odo.rot += turned;
    int32_t mag = odo.turn_rot < 0 ? -odo.turn_rot : odo.turn_rot;
    if (turned >= 45000 || turned <= -45000) odo.turns++;
    if (by_mouse && mag >= 30000L && ticks > 0) {
        int32_t t = (int32_t)ticks * (int32_t)9000000 / mag; /* x100 */
        int32_t lo = (int32_t)ai_param(P_TICKS90) * 80, hi = (int32_t)ai_param(P_TICKS90) * 120;
        t = odo.t90 + (t - odo.t90) / 4;
        odo.t90 = t < lo ? lo : t > hi ? hi : t;
    }
    odo.turning = false;
}

void ai_odo_command(int8_t angle) { odo.angle = angle; }
int32_t ai_odo_heading(void) { return odo.th; }
int32_t ai_odo_ref(void) { return odo.ref; }
void ai_odo_set_ref(int32_t mdeg) { odo.ref = ai_norm(mdeg); }
int32_t ai_odo_yaw(void) { return ai_norm(odo.th - odo.ref); }
void ai_odo_yaw_set(int32_t mdeg) { odo.ref = ai_norm(odo.th - mdeg); }
void ai_odo_yaw_add(int32_t mdeg) { odo.ref = ai_norm(odo.ref - mdeg); }
void ai_odo_set_heading(int32_t mdeg)
{
    int32_t yaw = ai_odo_yaw();
    odo.th = ai_norm(mdeg);
    odo.ref = ai_norm(odo.th - yaw);
}
int32_t ai_odo_rot(void) { return odo.rot; }

/* The building's grid.  Offices are built with their walls at right
 * angles: the first straight wall followed for GRID_FIRST_MM sets the
 * grid's direction (the mean of every such wall after, by length); after
 * that, a straight wall within GRID_NEAR of one of its four directions is
 * taken to run along it, and the heading is corrected towards it by
 * 1/GRID_GAIN a step (the reference heading with it, so the yaw is kept):
 * slowly, since a wall of surfaces a few cm apart reads a few degrees off.  That takes out the mouse's slow error in
 * measuring turns, which would otherwise bend a long loop.  A wall at
 * another angle (a chamfer, a slanted wing) corrects nothing. */
#define GRID_FIRST_MM 1500L
#define GRID_EARLY_MM 3000L
#define GRID_NEAR 5000L
#define GRID_GAIN 64
#define GRID_TURNS 8      /* a wall seen after 8 turns counts half as much as one before any */

/* A wall not along the grid: a candidate of its own.  The first straight
 * wall seen sets the grid, and one that read a few degrees out (a line
 * through staggered cubicle faces, a door leaf) would hold it there for
 * good, every true wall being too far off it to count: so the walls off
 * the grid are gathered too, the most of them by length in one second
 * candidate (each that fits neither takes from it, the majority vote of
 * a stream), and when that candidate has more wall behind it than the
 * grid, it is the grid, and the old one keeps half its weight (so that
 * one more wall of it does not swap them back). */
static void grid_other(int32_t m, int32_t wt)
{
    int32_t gap = m - odo.alt;
    if (gap > 45000) gap -= 90000;
    if (gap < -45000) gap += 90000;
    if (odo.alt_run > 0 && gap < GRID_NEAR && gap > -GRID_NEAR) {
        odo.alt_run += wt;
        odo.alt = (odo.alt + gap * wt / odo.alt_run + 90000) % 90000;
    } else if (odo.alt_run <= wt) {
        odo.alt = m;
        odo.alt_run = wt;
    } else {
        odo.alt_run -= wt;
    }
    if (odo.alt_run <= odo.grid_run) return;
    int32_t g = odo.grid, r = odo.grid_run;
    odo.grid = odo.alt;
    odo.grid_run = odo.alt_run;
    odo.alt = g;
    odo.alt_run = r / 2; /* outvoted: it must win more than its share back */
}

bool ai_odo_grid_wall(int32_t wall, int32_t mm, int32_t *axis)
{
    int32_t m = ai_norm(wall) % 90000;
    if (m < 0) m += 90000;
    /* the grid's direction: the mean over every straight wall seen
     * along it, by length; the walls before the robot first turned
     * (its heading then is what it started with) count from the start,
     * and the mean moves less the more wall it has seen, so the heading,
     * pulled towards it, cannot take it along */
    int32_t gap = m - odo.grid;
    if (gap > 45000) gap -= 90000;
    if (gap < -45000) gap += 90000;
    /* a wall's weight falls with the turns made before it was seen: each
     * turn the mouse measured adds its error to the heading */
    int32_t wt = mm * GRID_TURNS / (GRID_TURNS + odo.turns);
    if (wt < 1) wt = 1;
    if (odo.grid_run == 0) {
        odo.grid = m;
        odo.grid_run = wt;
    } else if (gap < GRID_NEAR && gap > -GRID_NEAR) {
        odo.grid_run += wt;
        odo.grid = (odo.grid + gap * wt / odo.grid_run + 90000) % 90000;
    } else {
        grid_other(m, wt);
    }
    if (!odo.grid_set) {
        bool early = odo.rot < 45000 && odo.rot > -45000;
        if (odo.grid_run >= (early ? GRID_EARLY_MM : GRID_FIRST_MM * GRID_TURNS / (GRID_TURNS + odo.turns)) ||
            (!early && odo.grid_early))
            odo.grid_set = true;
        odo.grid_early = early;
        return false;
    }
    int32_t off = m - odo.grid; /* -90000..90000 */
    if (off > 45000) off -= 90000;
    if (off < -45000) off += 90000;
    if (off >= GRID_NEAR || off <= -GRID_NEAR) return false;
    int32_t fix = -off / GRID_GAIN;
    odo.th = ai_norm(odo.th + fix);
    odo.ref = ai_norm(odo.ref + fix);
    *axis = ai_norm(wall - off);
    return true;
}

void ai_odo_grid_reset(void)
{
    odo.grid_set = false;
    odo.grid_run = 0;
    odo.alt_run = 0;
    odo.rot = 0; /* "early" again: the heading is as good as at the start */
    odo.grid_early = true;
}

bool ai_odo_grid(int32_t *grid)
{
    *grid = odo.grid;
    return odo.grid_set;
}
void ai_odo_rot_mark(void) { odo.rot = 0; }

void ai_odo_update(void)
{
    learnt_reset();
    int16_t t1 = SEGetTick1(), t2 = SEGetTick2();
    int16_t d1 = diff16(t1, odo.last1), d2 = diff16(t2, odo.last2);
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
    int32_t dth;
    /* pressed against something, the body slides sideways under the
     * mouse, which counts that as turning: then the rotation asked for */
    bool pressed = BMPGetByte() != 0;
    if (odo.mouse_ok && !pressed) {
        dth = seen;
    } else {
        /* the rotation asked for: 10/9 deg/s a step, for one AI step, in
         * ninths of a mdeg so that nothing is lost to rounding */
        odo.cfrac += (int32_t)odo.angle * 10 * ROBOT_STEP_MS;
        dth = odo.cfrac / 9;
        odo.cfrac -= dth * 9;
    }
    /* the travel: the encoders' mean, um (12 mm a tick, 6000 um a tick
     * of each track's half), and the mouse's forward count */
    int32_t enc_um = ((int32_t)d1 + d2) * (SE_TICK_MM / 2) * 1000L;
    odo.xfrac += (int32_t)mdx * (int32_t)10000;
    int32_t mouse_um = odo.xfrac / ai_param(P_MOUSE_CPCM);
    odo.xfrac -= mouse_um * ai_param(P_MOUSE_CPCM);
    mouse_check(enc_um, mouse_um);
    calibrate(enc_um, mouse_um);
    int32_t um;
    if (odo.mouse_ok) {
        um = mouse_um;
    } else {
        /* um x scale per mille: the whole mm exactly, the rest kept */
        odo.efrac += (enc_um % 1000) * odo.enc_scale; /* um x 1000 */
        um = enc_um / 1000 * odo.enc_scale + odo.efrac / 1000;
        odo.efrac %= 1000;
    }
    int32_t mid = odo.th + dth / 2;
    odo.x += ai_mul_cos(um, mid);
    odo.y += ai_mul_sin(um, mid);
    odo.th = ai_norm(odo.th + dth);
    odo.rot += dth;
    odo.mfrac_m += um < 0 ? -um : um;
    odo.meter += odo.mfrac_m / 1000;
    odo.mfrac_m %= 1000;
}

int32_t ai_odo_x(void) { return odo.x / 1000; }
int32_t ai_odo_y(void) { return odo.y / 1000; }
uint8_t ai_odo_dir(void) { return ai_odo_dir_of(odo.ref); }
void ai_odo_set_dir(uint8_t dir)
{
    odo.th = odo.ref = ai_norm((int32_t)(dir & 3) * 90000L);
}
void ai_odo_set_pos(int32_t x_mm, int32_t y_mm)
{
    odo.x = x_mm * 1000;
    odo.y = y_mm * 1000;
}
int32_t ai_odo_meter(void) { return odo.meter; }

int32_t ai_odo_along(uint8_t dir)
{
    switch (dir & 3) {
    case ROBOT_DIR_E: return odo.x / 1000;
    case ROBOT_DIR_N: return odo.y / 1000;
    case ROBOT_DIR_W: return -odo.x / 1000;
    default: return -odo.y / 1000;
    }
}

void ai_odo_set_along(uint8_t dir, int32_t v)
{
    switch (dir & 3) {
    case ROBOT_DIR_E: odo.x = v * 1000; break;
    case ROBOT_DIR_N: odo.y = v * 1000; break;
    case ROBOT_DIR_W: odo.x = -v * 1000; break;
    default: odo.y = -v * 1000; break;
    }
}
