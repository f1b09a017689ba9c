/*
 * ai_near.c - points seen near: a short memory of where the rangefinders
 * met something, for turns on the spot.
 *
 * A turn on the spot swings the body's corners out to 22 cm from the
 * centre, all round.  The side sensors look out from the middle of the
 * sides only, so a desk's corner or a post beside the front half (or the
 * rear half) is not in any beam when the robot stops beside it - but the
 * diagonal sensors saw it on the way in, half a metre back.  So each step
 * every reading within NEAR_CM becomes a point in odometry's frame (one
 * a sensor for every NEAR_APART mm of the robot's travel or turn, into a
 * ring of NEAR_N), forgotten after NEAR_TRAVEL_MM of travel; before a big
 * turn, a point within NEAR_SAFE_MM of the centre (and outside the body:
 * one inside is a reading gone stale or wrong) asks for a straight move
 * first, back when the points are beside the front half, on when beside
 * the rear, until they are all clear of the corners' circle.  Driving on,
 * a point a front sensor saw in the body's path stops the robot as the
 * sensor itself would have, after its beam has gone by the corner
 * (ai_near_path).
 */
#include "ai_internal.h"

#include <string.h>

#define NEAR_N 32            /* points kept */
#define NEAR_CM 50           /* readings this near become points */
#define NEAR_APART 40        /* mm: a sensor's next point at least this far from its last */
#define NEAR_TRAVEL_MM 1500L /* points older than this much travel are forgotten */
#define NEAR_SAFE_MM 245L    /* the corners' circle (222 mm) and a margin */
#define NEAR_MOVE_MM 150L    /* the straight move a turn is put off for, at most */
#define BODY_X_MM 180L       /* the body: 36 x 26 cm about the centre of rotation */
#define BODY_Y_MM 130L

typedef struct NearPoint {
    int32_t x, y;  /* mm, odometry's frame */
    int32_t meter; /* odometer when seen */
    int16_t th;    /* heading when seen, degrees */
    uint8_t k;     /* the sensor (AI_IR_*) */
} NearPoint;

typedef struct Near {
    NearPoint pt[NEAR_N];
    uint8_t n, head;
    int32_t last_x[AI_IR_N], last_y[AI_IR_N]; /* each sensor's last point */
    bool have_last[AI_IR_N];
} Near;

static Near nr;

/* The five sensors in AI_IR_* order (maps/robot.map): place on the body
 * (cm) and facing. */
static const int8_t SENSOR_X[AI_IR_N] = { IR_FRONT_X, IR_FRONT_X, IR_FRONT_X, 0, 0 };
static const int8_t SENSOR_Y[AI_IR_N] = { 0, IR_DIAG_Y, -IR_DIAG_Y, IR_DIAG_Y, -IR_DIAG_Y };
static const int32_t SENSOR_A[AI_IR_N] = { 0, 15000L, -15000L, 90000L, -90000L };

void ai_near_init(void) { memset(&nr, 0, sizeof nr); }

static void add(uint8_t k, int32_t x, int32_t y)
{
    if (nr.have_last[k]) {
        int32_t dx = x - nr.last_x[k], dy = y - nr.last_y[k];
        if ((dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) < NEAR_APART) return;
    }
    nr.have_last[k] = true;
    nr.last_x[k] = x;
    nr.last_y[k] = y;
    NearPoint *p = &nr.pt[nr.head];
    p->x = x;
    p->y = y;
    p->meter = ai_odo_meter();
    p->th = (int16_t)(ai_odo_heading() / 1000);
    p->k = k;
    nr.head = (uint8_t)((nr.head + 1) % NEAR_N);
    if (nr.n < NEAR_N) nr.n++;
}

void ai_near_update(void)
{
    int32_t th = ai_odo_heading(), ox = ai_odo_x(), oy = ai_odo_y();
    for (uint8_t k = 0; k < AI_IR_N; k++) {
        uint8_t d = ai_ir_reading(k); /* ai_ir_update's, this step */
        if (d == IR_NONE || d > NEAR_CM) continue;
        int32_t sx = (int32_t)SENSOR_X[k] * 10, sy = (int32_t)SENSOR_Y[k] * 10, a = th + SENSOR_A[k];
        int32_t x = ox + ai_mul_cos(sx, th) - ai_mul_sin(sy, th) + ai_mul_cos((int32_t)d * 10, a);
        int32_t y = oy + ai_mul_sin(sx, th) + ai_mul_cos(sy, th) + ai_mul_sin((int32_t)d * 10, a);
        add(k, x, y);
    }
}

/* Kept point i (odometry's frame, mm), if it is still recent. */
static bool near_get(uint8_t i, int32_t *x, int32_t *y)
{
    if (i >= nr.n || ai_odo_meter() - nr.pt[i].meter > NEAR_TRAVEL_MM) return false;
    *x = nr.pt[i].x;
    *y = nr.pt[i].y;
    return true;
}

/* The straight move (mm, + forward) that clears every recent point near
 * the body out of the corners' circle before a turn on the spot: 0 when
 * none is in it, or when points ahead and behind both are (no move
 * helps).  Up to NEAR_MOVE_MM. */
int32_t ai_near_turn_room(void)
{
    int32_t th = ai_odo_heading(), back = 0, on = 0;
    for (uint8_t i = 0; i < nr.n; i++) {
        int32_t x, y;
        if (!near_get(i, &x, &y)) continue;
        int32_t dx = x - ai_odo_x(), dy = y - ai_odo_y();
        int32_t bx = ai_along(dx, dy, th), by = ai_across(dx, dy, th);
        if (by >= NEAR_SAFE_MM || by <= -NEAR_SAFE_MM || bx >= NEAR_SAFE_MM || bx <= -NEAR_SAFE_MM) continue;
        int32_t r2 = bx * bx + by * by;
        if (r2 >= NEAR_SAFE_MM * NEAR_SAFE_MM) continue;
        if (bx < BODY_X_MM && bx > -BODY_X_MM && by < BODY_Y_MM && by > -BODY_Y_MM) continue; /* inside: stale */
        /* level with the point, the circle's edge stands this far along */
        int32_t edge = (int32_t)ai_isqrt32((uint32_t)(NEAR_SAFE_MM * NEAR_SAFE_MM - by * by));
        if (bx >= 0) {
            if (edge - bx > back) back = edge - bx;
        } else if (edge + bx > on) {
            on = edge + bx;
        }
    }
    if (back > 0 && on > 0) return 0;
    int32_t mv = back > 0 ? -back : on;
    if (mv > NEAR_MOVE_MM) mv = NEAR_MOVE_MM;
    if (mv < -NEAR_MOVE_MM) mv = -NEAR_MOVE_MM;
    return mv;
}

#define PATH_TURNED 30         /* degrees: a point seen facing further round is no guide to the path */
#define PATH_HALF_MM 150L      /* mm either side of the centre line: the body's half width and 2 cm */

uint8_t ai_near_n(void) { return nr.n; }

bool ai_near_front(uint8_t i, int32_t *x, int32_t *y)
{
    if (!near_get(i, x, y) || nr.pt[i].k > AI_IR_RFRONT) return false;
    int32_t turned = ai_norm(ai_odo_heading() - (int32_t)nr.pt[i].th * 1000);
    return turned <= PATH_TURNED * 1000L && turned >= -PATH_TURNED * 1000L;
}

/* A diagonal sensor's beam meets a corner standing in the path only from
 * some way off: nearer, it runs past the corner's side.  The robot driving
 * on must still stop for it, and a point kept is what it stops for: the
 * nearest one a front sensor saw, facing about the way the robot faces
 * now (odometry's error in a turn would move it), in the body's path
 * ahead (its half width and 2 cm, beyond the nose), as mm beyond the
 * nose, with the side it lies on. */
int32_t ai_near_path(uint8_t *side)
{
    int32_t th = ai_odo_heading(), best = INT32_MAX;
    for (uint8_t i = 0; i < nr.n; i++) {
        int32_t x, y;
        if (!ai_near_front(i, &x, &y)) continue;
        int32_t dx = x - ai_odo_x(), dy = y - ai_odo_y();
        int32_t bx = ai_along(dx, dy, th), by = ai_across(dx, dy, th);
        if (bx < BODY_X_MM || by >= PATH_HALF_MM || by <= -PATH_HALF_MM) continue;
        if (bx - BODY_X_MM < best) {
            best = bx - BODY_X_MM;
            if (side) *side = by < 0 ? ROBOT_SIDE_RIGHT : ROBOT_SIDE_LEFT;
        }
    }
    return best;
}
