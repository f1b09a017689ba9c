/*
 * ai_wall.c - the follow-wall module (thesis chapter 4.3.4).
 *
 * Keeps the robot beside the wall on one side, P_TARGET cm from it (plus
 * the lane's offset, below), steering by what the side IR measures and
 * nothing else: its distance and the rate it changes (the IR log's
 * least-squares slope), the damped law of the thesis
 *     rotation = -(Krate * drift + Kdist * distance error)
 * so a wall at any angle, and a curved one, is followed as it runs.
 * Where the steering runs out (MVGoFowardWA turns at most 10 deg/s, and a
 * curve needs the robot to turn all the time) the robot slows down, so it
 * can follow a corner cut at 45 degrees or rounded at 1 m without losing
 * it.  A wall that falls away faster than that (a door frame, a square
 * corner) is a transition, below, not a curve.
 *
 * The wall's direction.  Every 2 cm the place where the side IR met the
 * wall goes into a ring, in odometry's frame; a least-squares line through
 * the last 56 cm of them is the wall's direction whatever the robot's own
 * heading did meanwhile.  It is odometry's reference heading
 * (ai_odo_set_ref): every blind move after the wall steers by it, how far
 * it has turned since the wall began (the bend) tells the mapper where a
 * corner is cut or rounded, and a straight one tells the building's grid
 * (ai_odo_grid_wall).  Where the readings scatter too much to steer by (a
 * black cabinet) the robot holds that heading instead.
 *
 * The lane.  A wall that steps back (a shelf set back, a recessed door)
 * is passed on the line the nearer face set, not weaved into: the lane's
 * offset grows by the step, and only after LANE_HOLD_MM does it ease back
 * to the wall.  A step closer moves the lane out with the new face.
 *
 * Something ahead.  Every step the three front IRs are read as points in
 * front of the robot.  One in the robot's path (its width and a margin)
 * and close is a blockage.  Seen by the front sensor too, it is a wall
 * across the way: the module stops for the decision level (MOVE_FRONT).
 * Seen on the followed side only, it is something standing out of the
 * wall - a cabinet, a bookshelf, a column - and the module passes it: it
 * turns away on the spot until the way ahead is clear and the angle will
 * clear what it saw before the nose gets there (pass_angle), drives out until
 * the robot will clear the furthest point of it seen by MARGIN_PASS, turns
 * back to the wall's direction and follows on, its lane moved out by as
 * much; the side IR then meets the obstacle's face as a step closer (a
 * landmark).  A light object is seen coming (the diagonal IR reaches 120
 * cm), and the robot slows down for it.
 *
 * A rapid change of the side distance (P_JUMP cm or more between two
 * filtered readings) puts the module in a transitory state: it drives
 * straight on until the readings settle, then compares the distances
 * before and after.  Nearly equal: it was noise.  Different by P_LM_MIN
 * or more: a discontinuity in the wall - a landmark - and the module stops
 * for the decision level, which resumes it with ai_wall_resume().  It also
 * stops when contact is lost, when the wall has bent by a corner's worth
 * (when asked to report bends), and on a bump.
 */
#include "ai_internal.h"

#include <string.h>

#define SETTLE_STEPS 4   /* readings within 1 cm of each other that end a transition */
#define TRANSIT_MAX 60   /* steps a transition may last */
#define SETTLE_NEW 12    /* steps after a new wall is found before its steps count */
#define YAW_BLEND 256    /* where no line fits, the IR's slope moves the reference heading by 1/256 a step */
#define SCATTER_MAX 16   /* readings scattering more (cm x 10) are too noisy to steer by */
#define LANE_HOLD_MM 1000L /* a lane pushed out by a step back is held this far */
#define LANE_EASE 3      /* ... then eased in 1 cm every 3 cm */
#define E_MAX 15         /* cm of distance error steered by, at most */
#define STEEP_N 6        /* readings over which the wall's recession is taken ... */
#define STEEP_RATIO 17   /* ... and it falling away by more than 1.7 cm a cm travelled is a corner */
#define TH_N 28          /* steps of measured heading kept (the slope's second) */
#define WP_N 28          /* wall points kept ... */
#define WP_MM 20         /* ... one every 2 cm: the last 56 cm of wall */
#define FIT_MIN 12       /* points a line is fitted to, at least */
#define FIT_SPAN 20      /* cm they span, at least */
#define FIT_RMS 30       /* mm: points scattering more about the line are no straight wall */
#define REF_TURN ((int32_t)1200) /* mdeg a cm: the fastest a followed wall turns */
#define GRID_RMS 10      /* mm: ... and less than this tells the building's grid */
#define LOCK_SAME 30     /* mm: a wall regained this near the line it locked is the same line */
#define BEND_FIRST ((int32_t)35000) /* mdeg: the first corner node of a bend */
#define BEND_STRAIGHT ((int32_t)5000) /* mdeg: a wall this near the straight's direction is still straight */
#define STEADY_DEG ((int32_t)2000)    /* mdeg: fits this near each other ... */
#define STEADY_MM 400                  /* ... this far: a straight wall (a curve of 3 m turns 8 degrees in that) */
#define BEND_NEXT ((int32_t)90000) /* ... then one a quarter turn further */

#define MARGIN_PASS 8    /* cm the side passes an obstacle by */
#define AHEAD_SLOW 45    /* cm ahead of the bumper: something in the path slows the robot */
#define CLEAR_AHEAD 40   /* cm ahead of the bumper that must be clear to drive out */
#define AVOID_STEP ((int32_t)15000) /* mdeg a turn-away step */
#define AVOID_MAX ((int32_t)75000) /* ... and at most this far: past it, a wall across */
#define PASS_MAX ((int32_t)60000)  /* the angle a close thing is passed at, at most */
#define AVOID_SETTLE 2    /* steps for fresh readings after a turn step */
#define AVOID_MORE_MM 100 /* driving out again when turning back finds the thing ahead */

typedef enum { AV_NONE, AV_TURN, AV_SETTLE, AV_OUT, AV_BACK, AV_LOOK, AV_UNDO } Avoid;
enum { LOCK_OFF, LOCK_ON, LOCK_AGAIN };

typedef struct Wall {
    uint8_t side;
    bool transit;
    uint8_t age;        /* steps since the wall was found (up to SETTLE_NEW) */
    int16_t before;
    int16_t last;       /* the last filtered distance followed */
    uint8_t settle, steps;
    bool closer;
    int16_t size;
    int16_t off;        /* cm the lane stands out from P_TARGET off the present face */
    int32_t hold_from;  /* odometer when the lane was last pushed out */
    int32_t ease_at;    /* odometer at the last cm eased in */
    int32_t d_avg;      /* the distance followed, smoothed, cm x 16 */
    int16_t ths[TH_N];  /* the measured heading over the last TH_N steps, cdeg, a ring */
    uint8_t nth, hth;
    int16_t wpx[WP_N], wpy[WP_N]; /* where the side IR met the wall, cm, odometry frame: a ring */
    uint8_t nwp, hwp;
    int16_t dbg_rms;
    uint8_t lock;       /* LOCK_OFF, LOCK_ON, LOCK_AGAIN (a gap: the same line?) */
    int32_t lock_axis;  /* the grid direction the locked wall runs along, mdeg */
    int32_t lock_c;     /* where its line lies across it, mm */
    int32_t wp_at;      /* odometer at the last wall point */
    int32_t ref_at;     /* odometer when the reference heading was last set from a line */
    int16_t sd[STEEP_N];  /* the last readings followed ... */
    int32_t sm[STEEP_N];  /* ... and the odometer then, a ring */
    uint8_t nsd, hsd;
    int8_t speed;
    uint8_t ramp;       /* steps towards speeding up again */
    bool bends;         /* report bends (MOVE_BEND) */
    int32_t bend;       /* mdeg the wall's direction has turned from bend_base, counter-clockwise */
    int32_t bend_base;  /* the direction of the straight wall before the bend (advanced by each report) */
    int8_t bend_sign;   /* the way the reported bend turns (0: none reported yet) */
    int32_t steady_dir; /* the wall's direction while it stays steady ... */
    int32_t steady_mm;  /* ... and for how far, mm */
    int32_t steady_at;  /* odometer at the last steadiness check */
    int32_t line_x, line_y, line_dir; /* where the robot last was on the straight before a bend, mm, mdeg */
    /* passing something ahead */
    Avoid avoid;
    uint8_t wait;
    int32_t av_wall;    /* the wall's direction when it began */
    int32_t av_turned;  /* mdeg turned away */
    int32_t av_x, av_y; /* where it began, mm */
    int32_t av_far;     /* the furthest point out seen, mm from there across the wall */
    int32_t av_near;    /* the nearest point in the path seen, mm from there along the wall */
    int16_t av_side;    /* the wall's side reading then, cm (IR_NONE: none) */
    int32_t av_start;   /* driving out: odometer at the start */
} Wall;

static Wall w;

void ai_wall_init(void) { memset(&w, 0, sizeof w); }

/* +1 when the wall is on the left (counter-clockwise is towards it). */
static int32_t towards(void) { return w.side == ROBOT_SIDE_LEFT ? 1 : -1; }

static void anchor(uint8_t side)
{
    w.side = side;
    w.transit = false;
    w.last = ai_ir_dist(side);
    w.d_avg = (int32_t)w.last * 16;
    w.settle = w.steps = 0;
    w.avoid = AV_NONE;
    w.nth = w.hth = 0;
    w.nwp = w.hwp = 0;
    w.nsd = w.hsd = 0;
    w.lock = LOCK_OFF;
    if (w.speed <= 0) w.speed = (int8_t)ai_param(P_SPEED);
    ai_ir_front_clear();
}

/* The bend starts from the wall as it is now. */
static void bend_reset(void)
{
    w.bend = 0;
    w.bend_base = w.steady_dir = ai_odo_ref();
    w.bend_sign = 0;
    w.steady_mm = 0;
    w.steady_at = ai_odo_meter();
    w.line_x = ai_odo_x();
    w.line_y = ai_odo_y();
    w.line_dir = ai_odo_ref();
}

/* A newly found wall: its first readings come off an edge at an angle,
 * so for SETTLE_NEW steps a jump in them is no landmark. */
void ai_wall_start(uint8_t side)
{
    w.speed = (int8_t)ai_param(P_SPEED);
    anchor(side);
    w.age = 0;
    w.off = 0;
    bend_reset();
}

/* The same wall after a step: the lane and the bend are kept. */
void ai_wall_resume(uint8_t side)
{
    bool same = side == w.side;
    anchor(side);
    if (!same) {
        w.off = 0;
        bend_reset();
    }
}

/* The same wall again after a gap (a room's doorway, or a black cabinet
 * the IR could not see): the bend is kept; the lane is P_TARGET from
 * whatever face is there now. */
void ai_wall_regain(uint8_t side)
{
    uint8_t lock = w.lock;
    ai_wall_resume(side);
    w.age = 0;
    w.off = 0;
    if (lock != LOCK_OFF) w.lock = LOCK_AGAIN;
    /* ... unless the way has turned by more than a quarter since the
     * straight the bend counts from (the robot turned at a junction and
     * sought on, at a slant, to a wall it calls the same): a bend that
     * big, all at once, is no corner the wall made */
    int32_t turned = ai_norm(ai_odo_ref() - w.bend_base);
    if (turned > BEND_NEXT || turned < -BEND_NEXT) bend_reset();
}

static void avoid_begin(void);

/* The same wall past something standing out of it in the robot's path,
 * which the decision level stopped for (the side IR lost the wall at a
 * black cabinet, then the front ones saw its corner): pass it now. */
void ai_wall_pass(uint8_t side)
{
    ai_wall_regain(side);
    avoid_begin();
}

void ai_wall_bends(bool on) { w.bends = on; }

int32_t ai_wall_bend(void) { return w.bend * towards(); }

void ai_wall_bend_done(void)
{
    w.bend_sign = (int8_t)(w.bend > 0 ? 1 : -1);
    w.bend_base = ai_norm(w.bend_base + w.bend_sign * BEND_NEXT);
    w.bend = ai_norm(w.bend - w.bend_sign * BEND_NEXT);
}

int32_t ai_wall_bend_line(void) { return w.bend_base; }

int16_t ai_wall_bend_offset(void)
{
    int32_t dx = ai_odo_x() - w.line_x, dy = ai_odo_y() - w.line_y;
    return (int16_t)((-ai_mul_sin(dx, w.line_dir) + ai_mul_cos(dy, w.line_dir)) / 10);
}

void ai_wall_last_step(bool *closer, int16_t *size)
{
    *closer = w.closer;
    *size = w.size;
}

int16_t ai_wall_lane_distance(void) { return (int16_t)(w.d_avg / 16); }

/* The heading the IR sees: drifting away from a wall on the right at
 * v cm/s means the robot points asin(v / speed) to the left of it.  The
 * wall's direction, the measured heading less that, moves the reference
 * heading.  Returns the drift (cm/s x 10), or false when the wall reads
 * too noisily (a black cabinet) to say anything. */
static bool see_heading(int16_t *drift)
{
    int16_t scatter = 0;
    if (!ai_ir_slope(w.side, drift, &scatter) || scatter > SCATTER_MAX) return false;
    int32_t v = (int32_t)w.speed * MV_SPEED_CM_S;
    if (v <= 0) return true;
    int32_t seen = (int32_t)*drift * 5730 / v; /* mdeg: x10 cm/s / v * 180/pi * 1000 / 10 */
    if (seen > 60000L) seen = 60000L;
    if (seen < -60000L) seen = -60000L;
    if (w.side == ROBOT_SIDE_LEFT) seen = -seen;
    /* the slope is a fit over the last second: it says how the robot
     * pointed in the middle of that second, so it is set against the
     * heading measured then, not now (else the robot's own turning would
     * pass for the wall's) */
    uint8_t back = (uint8_t)(ai_ir_slope_n() / 2);
    if (back >= w.nth) back = w.nth ? (uint8_t)(w.nth - 1) : 0;
    int32_t then = w.nth ? (int32_t)w.ths[(uint8_t)((w.hth + TH_N - 1 - back) % TH_N)] * 10 : ai_odo_heading();
    int32_t wall = ai_norm(then - seen);
    int32_t ref = ai_odo_ref();
    ai_odo_set_ref(ref + ai_norm(wall - ref) / YAW_BLEND);
    return true;
}

/* ---- something ahead ------------------------------------------------------------- */

typedef struct Pt {
    int16_t x, y; /* cm, robot frame: ahead, left */
} Pt;

/* A front IR's reading as a point ahead of the robot; false if none. */
static bool front_point(uint8_t which, Pt *p)
{
    uint8_t r = which == 0 ? IRGetFrontD() : which == 1 ? IRGetLFrontD() : IRGetRFrontD();
    if (r == IR_NONE) return false;
    if (which == 0) {
        p->x = (int16_t)(8 + r);
        p->y = 0;
    } else {
        p->x = (int16_t)(8 + (int32_t)r * 15826 / 16384);
        int16_t lat = (int16_t)(3 + (int32_t)r * 4240 / 16384);
        p->y = which == 1 ? lat : (int16_t)-lat;
    }
    return true;
}

static int16_t path_ahead(uint8_t *who) { return ai_ir_ahead(who); }

/* A point of the thing to pass (odometry's frame, mm) into the furthest
 * out and the nearest in the path. */
static void note_point(int32_t px, int32_t py)
{
    int32_t across = w.av_wall + towards() * (int32_t)-90000; /* away from the wall */
    int32_t out = ai_along(px - w.av_x, py - w.av_y, across);
    if (out > w.av_far) w.av_far = out;
    /* in the body's path (not the wall beside it, seen ahead at a slant) */
    int32_t along = ai_along(px - w.av_x, py - w.av_y, w.av_wall);
    if (out >= -(int32_t)(AI_HALF_W + MARGIN_PASS) * 10 && along < w.av_near) w.av_near = along;
}

/* The furthest out (away from the wall) any front reading in the path
 * reaches, as mm across the wall's direction from where passing began;
 * and the points kept from readings before (ai_near), ahead of the
 * centre and as near as the readings count: a corner whose beam has gone
 * by its side is still there. */
static void note_points(void)
{
    int32_t th = ai_odo_heading();
    for (uint8_t k = 0; k < 3; k++) {
        Pt p;
        if (!front_point(k, &p)) continue;
        if (p.x - AI_NOSE > CLEAR_AHEAD + 30) continue; /* far: not the obstacle */
        /* the point in the odometry frame, mm */
        note_point(ai_odo_x() + ai_mul_cos((int32_t)p.x * 10, th) - ai_mul_sin((int32_t)p.y * 10, th),
                   ai_odo_y() + ai_mul_sin((int32_t)p.x * 10, th) + ai_mul_cos((int32_t)p.y * 10, th));
    }
    int32_t x, y;
    for (uint8_t i = 0; i < ai_near_n(); i++) {
        if (!ai_near_front(i, &x, &y)) continue;
        int32_t bx = ai_along(x - ai_odo_x(), y - ai_odo_y(), th);
        if (bx <= 0 || bx > (int32_t)(AI_NOSE + CLEAR_AHEAD + 30) * 10) continue;
        note_point(x, y);
    }
}

/* The least angle to drive out at: the body's near side must be clear
 * of the furthest point out seen (and MARGIN_PASS) by the time the nose
 * reaches the nearest one in the path.  The way looking clear after a
 * turn is not enough: a black cabinet's corner is seen late or not at
 * all, and driving out at 15 degrees from 20 cm short of it meets it
 * with the front corner.  At most PASS_MAX (beyond, it is left to the
 * way ahead: a wall across, if that stays blocked). */
static int32_t pass_angle(void)
{
    if (w.av_near >= 100000L || w.av_far <= -100000L) return 0;
    /* turning away, the rear corner on the wall's side swings towards the
     * wall: without the room for it, no more than one step */
    if (w.av_side < AI_ROOM_STEP) return AVOID_STEP;
    int32_t out = w.av_far + (int32_t)(AI_HALF_W + MARGIN_PASS) * 10;
    int32_t room = w.av_near - (int32_t)AI_NOSE * 10;
    if (out <= 0) return 0;
    if (room < 10) return PASS_MAX;
    int32_t a = ai_atan2(out, room);
    return a > PASS_MAX ? PASS_MAX : a;
}

static void avoid_begin(void)
{
    w.avoid = AV_TURN;
    w.av_wall = ai_odo_ref();
    w.av_turned = 0;
    w.av_x = ai_odo_x();
    w.av_y = ai_odo_y();
    w.av_far = -100000L;
    w.av_near = 100000L;
    w.av_side = ai_ir_raw(w.side);
    ai_motion_motor_stop();
    note_points();
    w.av_turned += AVOID_STEP;
    ai_motion_turn_mdeg(-towards() * AVOID_STEP);
}

/* Passing: turning away a step at a time until the way is clear, then
 * out, then back to the wall's direction. */
static void avoid_end(void)
{
    w.avoid = AV_NONE;
    ai_ir_forget(w.side);
    ai_ir_front_clear();
    w.last = ai_ir_dist(w.side);
    w.transit = false;
    w.nwp = 0;
    w.lock = LOCK_OFF;
    w.age = 0; /* the side sensor swept: its next jumps are no landmark */
}

/* Back towards the wall's direction, a step at a time. */
static void avoid_back_step(void)
{
    int32_t step = w.av_turned < AVOID_STEP ? w.av_turned : AVOID_STEP;
    w.av_turned -= step;
    ai_motion_turn_mdeg(towards() * step);
    w.avoid = AV_BACK;
}

/* Driving out at the angle turned, by mm, counting the way across the
 * wall's direction into the lane's offset. */
static void avoid_out(int32_t mm)
{
    if (mm > 1500) mm = 1500;
    if (mm < 50) mm = 50;
    w.av_start = ai_odo_meter();
    w.avoid = AV_OUT;
    ai_motion_move_start((int16_t)(mm / 10));
}

/* Passing: turning away a step at a time until the way is clear, then
 * out until the body will clear the furthest point seen, then back to
 * the wall's direction a step at a time, driving out a little more
 * whenever a step brings the thing back into the robot's path. */
static MoveResult avoid_step(void)
{
    uint8_t who;
#ifdef AI_DEBUG
    static uint8_t said = AV_NONE;
    if (w.avoid != said) AI_SAY3("av", w.avoid, said, 0); /* passing's state as it changes */
    said = (uint8_t)w.avoid;
#endif
    switch (w.avoid) {
    case AV_TURN:
        if (ai_motion_turn_step() != MOVE_DONE) return MOVE_RUNNING;
        w.avoid = AV_SETTLE;
        w.wait = AVOID_SETTLE;
        return MOVE_RUNNING;
    case AV_SETTLE:
        if (w.wait > 0) {
            w.wait--;
            return MOVE_RUNNING;
        }
        note_points();
        if (path_ahead(&who) > CLEAR_AHEAD && w.av_turned >= pass_angle()) {
            int32_t need = w.av_far + (int32_t)(AI_HALF_W + MARGIN_PASS) * 10;
            int32_t s = ai_sin(w.av_turned);
            avoid_out(need <= 0 ? 0 : need * 16384 / (s > 1000 ? s : 1000));
            return MOVE_RUNNING;
        }
        if (w.av_turned >= AVOID_MAX) {
            /* a wall across after all: face the wall's way again and say so */
            ai_motion_turn_mdeg(towards() * w.av_turned);
            w.av_turned = 0;
            w.avoid = AV_UNDO;
            return MOVE_RUNNING;
        }
        w.av_turned += AVOID_STEP;
        ai_motion_turn_mdeg(-towards() * AVOID_STEP);
        w.avoid = AV_TURN;
        return MOVE_RUNNING;
    case AV_OUT: {
        MoveResult r = ai_motion_move_step();
        if (r == MOVE_RUNNING) return MOVE_RUNNING;
        if (r == MOVE_BUMP) {
            w.avoid = AV_NONE;
            return MOVE_BUMP;
        }
        int32_t gone = ai_odo_meter() - w.av_start;
        int32_t lateral = (int32_t)((int32_t)gone * ai_sin(w.av_turned) / 16384);
        w.off = (int16_t)(w.off + lateral / 10);
        if (w.off > 80) w.off = 80;
        w.hold_from = ai_odo_meter();
        if (w.av_turned <= 0) {
            avoid_end();
            return MOVE_RUNNING;
        }
        avoid_back_step();
        return MOVE_RUNNING;
    }
    case AV_BACK:
        if (ai_motion_turn_step() != MOVE_DONE) return MOVE_RUNNING;
        w.avoid = AV_LOOK;
        w.wait = AVOID_SETTLE;
        return MOVE_RUNNING;
    case AV_LOOK:
        if (w.wait > 0) {
            w.wait--;
            return MOVE_RUNNING;
        }
        /* the thing in the path again this near: out a little more first */
        if (path_ahead(&who) < CLEAR_AHEAD && (who & (w.side == ROBOT_SIDE_RIGHT ? AI_WHO_RFRONT : AI_WHO_LFRONT))) {
            if (w.av_turned > 0) {
                avoid_out(AVOID_MORE_MM);
                return MOVE_RUNNING;
            }
            /* square to the wall again and still blocked: turn away again */
            w.av_turned += AVOID_STEP;
            ai_motion_turn_mdeg(-towards() * AVOID_STEP);
            w.avoid = AV_TURN;
            return MOVE_RUNNING;
        }
        if (w.av_turned > 0) {
            avoid_back_step();
            return MOVE_RUNNING;
        }
        avoid_end();
        return MOVE_RUNNING;
    default: /* AV_UNDO */
        if (ai_motion_turn_step() != MOVE_DONE) return MOVE_RUNNING;
        avoid_end();
        return MOVE_FRONT;
    }
}

/* ---- the wall as a line -------------------------------------------------------- */

/* Where the side IR meets the wall, in odometry's frame: the robot's
 * place, and the reading (from the sensor, IR_DIAG_Y off the centre line)
 * out to the side. */
static void wall_point(int16_t d)
{
    if (w.nwp > 0 && ai_odo_meter() - w.wp_at < WP_MM) return;
    w.wp_at = ai_odo_meter();
    int32_t side = ai_odo_heading() + towards() * 90000;
    int32_t r = ((int32_t)d + IR_DIAG_Y) * 10;
    int32_t x = (ai_odo_x() + ai_mul_cos(r, side)) / 10, y = (ai_odo_y() + ai_mul_sin(r, side)) / 10;
    w.wpx[w.hwp] = (int16_t)x;
    w.wpy[w.hwp] = (int16_t)y;
    w.hwp = (uint8_t)((w.hwp + 1) % WP_N);
    if (w.nwp < WP_N) w.nwp++;
}

/* The wall's direction from the points (a least-squares line: the
 * principal axis of their scatter), oriented the way the robot goes, and
 * how far they scatter about it (mm, rms).  The points are where the wall
 * is, whatever the robot's heading did meanwhile, so the line lags
 * nothing but the half-second it spans.  False when too few or too close
 * together. */
static bool wall_fit(int32_t *dir, int16_t *rms_mm, int32_t *mx, int32_t *my)
{
    if (w.nwp < FIT_MIN) return false;
    uint8_t newest = (uint8_t)((w.hwp + WP_N - 1) % WP_N), oldest = (uint8_t)((w.hwp + WP_N - w.nwp) % WP_N);
    int32_t x0 = w.wpx[newest], y0 = w.wpy[newest];
    int32_t span = w.wpx[oldest] - x0, spy = w.wpy[oldest] - y0;
    if ((span < 0 ? -span : span) + (spy < 0 ? -spy : spy) < FIT_SPAN) return false;
    int32_t sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, n = w.nwp;
    for (uint8_t k = 0; k < w.nwp; k++) {
        uint8_t i = (uint8_t)((oldest + k) % WP_N);
        int32_t x = w.wpx[i] - x0, y = w.wpy[i] - y0;
        if (x > 100 || x < -100 || y > 100 || y < -100) return false; /* not one face */
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    /* n times the covariances, cm^2 */
    int32_t cxx = sxx - sx * sx / n, cyy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
    int32_t a = ai_atan2(2 * cxy, cxx - cyy) / 2;
    if (ai_norm(a - ai_odo_heading()) > 90000 || ai_norm(a - ai_odo_heading()) < -90000) a = ai_norm(a + 180000);
    *dir = a;
    /* the smaller eigenvalue: n times the variance across the line */
    int32_t dd = cxx - cyy;
    uint32_t root = ai_isqrt32((uint32_t)(dd < 0 ? -dd : dd) * (uint32_t)(dd < 0 ? -dd : dd) + 4u * (uint32_t)(cxy < 0 ? -cxy : cxy) * (uint32_t)(cxy < 0 ? -cxy : cxy));
    int32_t minor = (cxx + cyy - (int32_t)root) / 2;
    if (minor < 0) minor = 0;
    *rms_mm = (int16_t)ai_isqrt32((uint32_t)(minor * 100 / n));
    *mx = (x0 * 10 + sx * 10 / n); /* the points' mean, mm */
    *my = (y0 * 10 + sy * 10 / n);
    return true;
}

/* A straight wall along the grid stays put: where its line lies across
 * the grid direction is taken when it is first seen so, and any later
 * difference is odometry's sideways drift (a heading a degree out adds
 * 17 cm over 10 m), taken out of the robot's place and the points alike,
 * in whole cm.  A step in the wall, a new wall or a turn ends the lock; a
 * wall regained after a gap keeps it if it lies on the same line (within
 * LOCK_SAME), the next face of a row of cubicles. */
static void wall_lock(int32_t axis, int32_t mx, int32_t my)
{
    int32_t nrm = axis + 90000;
    int32_t c = ai_along(mx, my, nrm);
    bool same_axis = ai_norm(axis - w.lock_axis) < 1000 && ai_norm(axis - w.lock_axis) > -1000;
    bool near = c - w.lock_c <= LOCK_SAME && w.lock_c - c <= LOCK_SAME;
    if (w.lock != LOCK_ON || !same_axis) {
        bool keep = w.lock == LOCK_AGAIN && same_axis && near;
        w.lock = LOCK_ON;
        if (!keep) {
            w.lock_axis = axis;
            w.lock_c = c;
            return;
        }
    }
    int32_t dcm = (w.lock_c - c) / 10;
    if (dcm == 0) return;
    if (dcm > 5 || dcm < -5) { /* not the line it was: start again */
        w.lock_c = c;
        return;
    }
    int32_t dx = ai_mul_cos(dcm * 10, nrm), dy = ai_mul_sin(dcm * 10, nrm);
    ai_odo_set_pos(ai_odo_x() + dx, ai_odo_y() + dy);
    int16_t px = (int16_t)(dx / 10), py = (int16_t)(dy / 10);
    for (uint8_t k = 0; k < WP_N; k++) {
        w.wpx[k] = (int16_t)(w.wpx[k] + px);
        w.wpy[k] = (int16_t)(w.wpy[k] + py);
    }
}

/* The bend, from the lines fitted to the wall alone: how far the wall's
 * direction has turned from the straight wall before it.  A wall that
 * keeps its direction within STEADY_DEG for STEADY_MM is straight: the
 * bend is measured from it, and where the robot is on it is the lane a
 * bend node is measured against; one that stays steady so at a
 * direction is straight, and the bend counts from it: along a wall, or
 * after a corner rounded, or along a slanted stretch.  So the scatter of the fits, a few degrees from face
 * to face of a row of cabinets, never adds up to a corner. */
static void bend_update(int32_t dir)
{
    int32_t gone = ai_odo_meter() - w.steady_at;
    w.steady_at = ai_odo_meter();
    if (ai_norm(dir - w.steady_dir) < STEADY_DEG && ai_norm(dir - w.steady_dir) > -STEADY_DEG) {
        w.steady_mm += gone;
    } else {
        w.steady_dir = dir;
        w.steady_mm = 0;
    }
    w.bend = ai_norm(dir - w.bend_base);
    if (w.steady_mm >= STEADY_MM) {
        if (w.bend >= BEND_STRAIGHT || w.bend <= -BEND_STRAIGHT) w.bend_sign = 0; /* a new straight */
        w.bend_base = w.steady_dir;
        w.bend = 0;
        w.line_x = ai_odo_x();
        w.line_y = ai_odo_y();
        w.line_dir = dir;
    }
}

/* ---- steering ---------------------------------------------------------------------- */

static void steer(int16_t d)
{
    w.ths[w.hth] = (int16_t)(ai_odo_heading() / 10);
    w.hth = (uint8_t)((w.hth + 1) % TH_N);
    if (w.nth < TH_N) w.nth++;
    /* a lane pushed out by a step back eases in again past LANE_HOLD_MM */
    if (w.off > 0 && ai_odo_meter() - w.hold_from > LANE_HOLD_MM &&
        ai_odo_meter() - w.ease_at >= (int32_t)LANE_EASE * 10) {
        w.off--;
        w.ease_at = ai_odo_meter();
    }
    int32_t e = (int32_t)d - (ai_param(P_TARGET) + w.off); /* cm, away from the wall positive */
    /* far off the lane the robot closes in at a steady angle, not at
     * full steering (a wall found 70 cm off would have it turn square
     * to it before the drift could say it is coming) */
    if (e > E_MAX) e = E_MAX;
    if (e < -E_MAX) e = -E_MAX;
    w.d_avg = w.d_avg + ((int32_t)d * 16 - w.d_avg) / 8; /* x16 */
    int16_t drift = 0;
    int32_t u; /* thousandths of a rotation step, towards the wall positive */
    int32_t dir;
    int16_t rms;
    wall_point(d);
    if (w.nwp <= 1) w.ref_at = ai_odo_meter();
    bool seen;
    seen = see_heading(&drift);
    w.dbg_rms = 999;
    int32_t mx, my, axis;
    bool fitted = false;
    if (wall_fit(&dir, &rms, &mx, &my) && rms <= FIT_RMS) {
        fitted = true;
        /* the wall as a line through where the IR met it: its direction is
         * the reference heading, and a straight one tells the grid.  No
         * wall the robot can follow turns faster than REF_TURN a cm (a
         * curve of half a metre): a faster change is a line through
         * something else - a door leaf ajar, a jamb's end - and the
         * reference turns only as fast as a wall could */
        int32_t step = ai_odo_meter() - w.ref_at, lim = REF_TURN * (step / 10 + 1);
        int32_t turn = ai_norm(dir - ai_odo_ref());
        if (turn > lim) turn = lim;
        if (turn < -lim) turn = -lim;
        dir = ai_norm(ai_odo_ref() + turn);
        ai_odo_set_ref(dir);
        w.dbg_rms = rms;
        if (rms <= GRID_RMS && ai_odo_grid_wall(dir, (int32_t)w.speed * MV_SPEED_CM_S * ROBOT_STEP_MS / 100, &axis))
            wall_lock(axis, mx, my);
    }
    if (seen) {
        u = ((int32_t)ai_param(P_KRATE) * drift / 10 + (int32_t)ai_param(P_KDIST) * e) * 10;
    } else {
        /* a wall too noisy to steer by: hold the heading the wall had */
        u = (int32_t)ai_param(P_KDIST) * e * 10 - towards() * ai_motion_heading_hold_x1000();
    }
    int32_t total = u;
    if (fitted) bend_update(dir);
    w.ref_at = ai_odo_meter();
    AI_SAY3("wall", d * 1000 + e, ai_wall_bend(), (int32_t)w.dbg_rms * 1000000 + ai_odo_ref());
    /* out of steering, or the wall running off fast: slow down */
    int8_t want = (int8_t)ai_param(P_SPEED);
    int16_t ad = drift < 0 ? (int16_t)-drift : drift;
    if (total > 8500 || total < -8500 || ad > 80 || e > 15 || e < -15) want = 2;
    if (ad > 150) want = 1;
    uint8_t who;
    if (path_ahead(&who) < AHEAD_SLOW && want > 2) want = 2;
    if (want < w.speed) w.speed = want;
    else if (want > w.speed && (++w.ramp & 7) == 0) w.speed++;
    ai_motion_motor_go(w.speed, ai_motion_steer_fine(towards() * total, 9));
}

/* Is what blocks the way a wall across it (a corner, a dead end), or
 * something in it that ends short of the far side (a column, a
 * protrusion's corner)?  A wall across, even at a slant, meets the far
 * diagonal sensor not much further off than the front one (a square one
 * 1/cos 15 as far); a thing that ends is gone from its beam, or far
 * beyond. */
static bool across(void)
{
    uint8_t f = IRGetFrontD(), o = w.side == ROBOT_SIDE_RIGHT ? IRGetLFrontD() : IRGetRFrontD();
    if (f == IR_NONE) return true; /* the diagonals alone: leave it to them */
    return o != IR_NONE && (int16_t)o <= (int16_t)f + f / 28 + 12;
}

MoveResult ai_wall_step(void)
{
    if (ai_motion_bumped()) {
        w.avoid = AV_NONE;
        return MOVE_BUMP;
    }
    if (w.avoid != AV_NONE) return avoid_step();
    if (ai_ir_diag_blocked(w.side) && !ai_ir_front_blocked()) {
        /* standing out of the wall ahead, seen early: pass it */
        avoid_begin();
        return MOVE_RUNNING;
    }
    if (ai_ir_front_blocked()) {
        /* in the path and close: a wall across (the front sensor sees it,
         * or the far side too), or something standing out of the wall */
        uint8_t who = ai_ir_blocked_who();
        uint8_t mine = w.side == ROBOT_SIDE_RIGHT ? AI_WHO_RFRONT : AI_WHO_LFRONT;
        if (((who & ~mine) == 0 && who != 0) || !across()) {
            avoid_begin();
            return MOVE_RUNNING;
        }
        ai_motion_motor_stop();
        return MOVE_FRONT;
    }
    if (!ai_ir_wall(w.side)) return MOVE_LOST;
    int16_t d = ai_ir_dist(w.side);
    int16_t jump = (int16_t)(d - w.last);
    if (jump < 0) jump = (int16_t)-jump;
    if (w.age < SETTLE_NEW) w.age++;
    /* the wall falling away steeply, faster than the robot could follow
     * it round (a door frame, a leaf ajar, a square corner seen through
     * the median's lag): a transition too, straight on */
    bool steep = false;
    if (!w.transit) {
        if (w.nsd == STEEP_N) {
            int16_t d0 = w.sd[w.hsd];
            int32_t mm = ai_odo_meter() - w.sm[w.hsd];
            steep = mm >= 30 && ((int32_t)d - d0) * 100 > STEEP_RATIO * mm;
        }
        w.sd[w.hsd] = d;
        w.sm[w.hsd] = ai_odo_meter();
        w.hsd = (uint8_t)((w.hsd + 1) % STEEP_N);
        if (w.nsd < STEEP_N) w.nsd++;
    }
    if (!w.transit && (jump >= ai_param(P_JUMP) || steep)) {
        if (steep && jump < ai_param(P_JUMP)) {
            jump = 0;
            w.last = w.sd[w.hsd]; /* the reading before it began to fall away */
        }
        w.nsd = 0;
        w.transit = true;
        w.nwp = 0; /* a new face: its points start again */
        if (w.lock == LOCK_ON) w.lock = LOCK_AGAIN;
        w.before = w.last;
        w.settle = w.steps = 0;
    }
    if (!w.transit) {
        steer(d);
        w.last = d;
        if (w.bends && (w.bend >= BEND_FIRST || w.bend <= -BEND_FIRST) &&
            (w.bend_sign == 0 || (w.bend > 0) == (w.bend_sign > 0)))
            return MOVE_BEND;
        return MOVE_RUNNING;
    }
    /* transitory: straight on, holding the heading, until the readings settle */
    ai_motion_motor_go(w.speed, ai_motion_heading_hold(4));
    w.steps++;
    w.settle = jump <= 1 ? (uint8_t)(w.settle + 1) : 0;
    w.last = d;
    if (w.settle < SETTLE_STEPS && w.steps < TRANSIT_MAX) return MOVE_RUNNING;
    w.transit = false;
    int16_t delta = (int16_t)(d - w.before);
    int16_t mag = delta < 0 ? (int16_t)-delta : delta;
    ai_ir_forget(w.side);
    if (w.age < SETTLE_NEW) return MOVE_RUNNING; /* a new wall still settling: no landmark */
    if (mag < ai_param(P_LM_MIN)) return MOVE_RUNNING; /* noise */
    w.closer = delta < 0;
    w.size = mag;
    /* the lane keeps to the nearer face: out with a step closer, held
     * where it was past a step back */
    if (w.closer) {
        w.off = (int16_t)(w.off - mag);
        if (w.off < 0) w.off = 0;
    } else {
        w.off = (int16_t)(w.off + mag);
        if (w.off > 60) w.off = 60;
        w.hold_from = ai_odo_meter();
    }
    return MOVE_STEP;
}
