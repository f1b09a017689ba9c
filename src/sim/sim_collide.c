/*
 * sim_collide.c - the body against the walls: swept collision with libccd.
 *
 * The thesis's simulator could not put the robot at its point of contact
 * (chapter 2.3.5).  Here every tick's motion is swept: a rotation is split
 * into pieces of at most one degree, each piece's swept area is the convex
 * hull of the body at its two ends (exact for the translation, and off by
 * under 0.004 cm for a degree of rotation), and libccd's GJK tests it
 * against the nearby segments, each thickened by a 0.001 cm skin.  On a hit,
 * bisection finds the last free fraction of the piece (the time of impact),
 * the body is put there - touching, never inside - and what is left of the
 * translation slides along the wall (its part into the wall removed), swept
 * the same way.  A robot can therefore never pass through a wall, however
 * fast or thin.
 *
 * Cost: the segments within reach are gathered once per 30 cm travelled
 * (the quad tree's rectangle query), with a lower bound on the body's
 * clearance that each tick's motion uses up; only when it runs out is the
 * clearance measured again, and only a body within a tick's motion of a
 * wall pays for GJK.  Following a wall 30 cm away, that is once in a few
 * hundred ticks.
 */
#include "sim/sim_internal.h"

#include <ccd/ccd.h>
#include <math.h>
#include <string.h>

#define CACHE_REACH 60.0  /* cm gathered beyond the body's radius */
#define CACHE_DRIFT 30.0  /* cm the centre may move before regathering */
#define PIECE_RAD (M_PI / 180.0)
#define BISECTIONS 16 /* 1/65536 of a tick's motion: far below the skin */
#define BUMP_REACH 0.1    /* cm: a switch this close to a wall is pressed */
#define TOUCH BUMP_REACH  /* cm: the body is in contact (and a switch pressed) */
#define BUMP_CONE_COS 0.5 /* cos 60 deg: how far off its normal a push still presses a switch */

/* ---- small geometry -------------------------------------------------------- */

static void closest_on_seg(double ax, double ay, double bx, double by, double px, double py, double *qx, double *qy)
{
    double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    *qx = ax + t * dx;
    *qy = ay + t * dy;
}

double sim_collide_seg_point_dist(double ax, double ay, double bx, double by, double px, double py)
{
    double qx, qy;
    closest_on_seg(ax, ay, bx, by, px, py, &qx, &qy);
    return sqrt((px - qx) * (px - qx) + (py - qy) * (py - qy));
}

static bool segs_cross(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy)
{
    double d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    double d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax);
    double d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx);
    double d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

/* Distance between segments AB and CD, with the closest points. */
static double seg_seg_closest(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy,
                              double *p, double *q)
{
    if (segs_cross(ax, ay, bx, by, cx, cy, dx, dy)) {
        p[0] = q[0] = ax, p[1] = q[1] = ay;
        return 0;
    }
    double best = INFINITY, x, y;
    const double cand[4][2] = { { ax, ay }, { bx, by }, { cx, cy }, { dx, dy } };
    for (int i = 0; i < 4; i++) {
        bool on_ab = i >= 2;
        if (on_ab) closest_on_seg(ax, ay, bx, by, cand[i][0], cand[i][1], &x, &y);
        else closest_on_seg(cx, cy, dx, dy, cand[i][0], cand[i][1], &x, &y);
        double d = sqrt((cand[i][0] - x) * (cand[i][0] - x) + (cand[i][1] - y) * (cand[i][1] - y));
        if (d < best) {
            best = d;
            if (on_ab) p[0] = x, p[1] = y, q[0] = cand[i][0], q[1] = cand[i][1];
            else p[0] = cand[i][0], p[1] = cand[i][1], q[0] = x, q[1] = y;
        }
    }
    return best;
}

double sim_collide_seg_seg_dist(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy)
{
    double p[2], q[2];
    return seg_seg_closest(ax, ay, bx, by, cx, cy, dx, dy, p, q);
}

static void body_points(const Sim *s, SimPose p, double *out)
{
    double c = cos(p.heading * SIM_RAD), sn = sin(p.heading * SIM_RAD);
    for (size_t i = 0; i < s->r->nhull; i++) {
        double x = s->r->hull[2 * i], y = s->r->hull[2 * i + 1];
        out[2 * i] = p.x + c * x - sn * y;
        out[2 * i + 1] = p.y + sn * x + c * y;
    }
}

/* ---- libccd shapes: 2D shapes extruded to z in [-1, 1] ---------------------- */

typedef struct CcdPoints {
    const double *xy;
    size_t n;
} CcdPoints;

typedef struct CcdWall {
    double x1, y1, x2, y2, skin;
} CcdWall;

static void support_points(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const CcdPoints *p = obj;
    double dx = ccdVec3X(dir), dy = ccdVec3Y(dir), best = -INFINITY;
    size_t bi = 0;
    for (size_t i = 0; i < p->n; i++) {
        double d = p->xy[2 * i] * dx + p->xy[2 * i + 1] * dy;
        if (d > best) best = d, bi = i;
    }
    ccdVec3Set(out, p->xy[2 * bi], p->xy[2 * bi + 1], ccdVec3Z(dir) > 0 ? 1 : -1);
}

static void support_wall(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const CcdWall *w = obj;
    double dx = ccdVec3X(dir), dy = ccdVec3Y(dir);
    bool first = w->x1 * dx + w->y1 * dy >= w->x2 * dx + w->y2 * dy;
    double x = first ? w->x1 : w->x2, y = first ? w->y1 : w->y2;
    double l = sqrt(dx * dx + dy * dy);
    if (l > 0) x += w->skin * dx / l, y += w->skin * dy / l;
    ccdVec3Set(out, x, y, ccdVec3Z(dir) > 0 ? 1 : -1);
}

static bool ccd_hit(const CcdPoints *body, const MapSeg *seg)
{
    CcdWall w = { .x1 = seg->x1, .y1 = seg->y1, .x2 = seg->x2, .y2 = seg->y2, .skin = SIM_SKIN };
    ccd_t ccd;
    CCD_INIT(&ccd);
    ccd.support1 = support_points;
    ccd.support2 = support_wall;
    ccd.max_iterations = 100;
    return ccdGJKIntersect(body, &w, &ccd) != 0;
}

/* ---- the cache of nearby segments ------------------------------------------ */

static int cache_gather(Sim *s)
{
    CollideCache *c = &s->cc;
    c->cand.n = 0;
    c->cx = s->pose.x;
    c->cy = s->pose.y;
    c->reach = s->r->radius + CACHE_REACH;
    if (qt_candidates(s->qt, c->cx - c->reach, c->cy - c->reach, c->cx + c->reach, c->cy + c->reach, &c->cand) != 0) {
        /* out of memory: an empty cache would let the body through walls,
         * so the run fails instead (sim_error) */
        c->cand.n = 0;
        c->valid = false;
        c->oom = true;
        return -1;
    }
    c->valid = true;
    return 0;
}

/* Clearance of the bounding circle at (x, y): a lower bound on the body's. */
static double clearance(const Sim *s, double x, double y)
{
    const CollideCache *c = &s->cc;
    double best = c->reach - fmax(fabs(x - c->cx), fabs(y - c->cy));
    for (size_t i = 0; i < c->cand.n; i++) {
        const MapSeg *g = &s->w->segs[c->cand.ids[i]];
        double d = sim_collide_seg_point_dist(g->x1, g->y1, g->x2, g->y2, x, y);
        if (d < best) best = d;
    }
    return best - s->r->radius;
}

/* ---- sweeping ------------------------------------------------------------------ */

/* Does the body swept from a to b (no rotation between them: the caller
 * keeps pieces small) touch a wall?  Returns the first such candidate's
 * index into the cache, or -1. */
static long swept_hit(const Sim *s, SimPose a, SimPose b)
{
    double pts[4 * SIM_HULL_MAX];
    size_t n = s->r->nhull;
    body_points(s, a, pts);
    body_points(s, b, pts + 2 * n);
    CcdPoints body = { .xy = pts, .n = 2 * n };
    double reach = s->r->radius + hypot(b.x - a.x, b.y - a.y) + 2 * SIM_SKIN;
    for (size_t i = 0; i < s->cc.cand.n; i++) {
        const MapSeg *g = &s->w->segs[s->cc.cand.ids[i]];
        if (sim_collide_seg_point_dist(g->x1, g->y1, g->x2, g->y2, a.x, a.y) > reach) continue;
        if (ccd_hit(&body, g)) return (long)i;
    }
    return -1;
}

static SimPose lerp(SimPose a, SimPose b, double f)
{
    return (SimPose){ a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f, a.heading + (b.heading - a.heading) * f };
}

/* Sweep from a towards b; returns how far (0..1) the body got, and the
 * candidate it struck in *hit (-1 if none). */
static double sweep(const Sim *s, SimPose a, SimPose b, long *hit)
{
    *hit = swept_hit(s, a, b);
    if (*hit < 0) return 1;
    double lo = 0, hi = 1;
    for (int k = 0; k < BISECTIONS; k++) {
        double mid = (lo + hi) / 2;
        long h = swept_hit(s, a, lerp(a, b, mid));
        if (h >= 0) {
            hi = mid;
            *hit = h;
        } else {
            lo = mid;
        }
    }
    return lo;
}

/* The wall's normal at the contact, pointing from the wall to the body. */
static bool contact_normal(const Sim *s, SimPose p, const MapSeg *g, double *nx, double *ny)
{
    double pts[2 * SIM_HULL_MAX];
    size_t n = s->r->nhull;
    body_points(s, p, pts);
    double best = INFINITY, bp[2] = { 0, 0 }, bq[2] = { 0, 0 };
    for (size_t i = 0; i < n; i++) {
        size_t j = (i + 1) % n;
        double pp[2], qq[2];
        double d = seg_seg_closest(pts[2 * i], pts[2 * i + 1], pts[2 * j], pts[2 * j + 1], g->x1, g->y1, g->x2, g->y2, pp, qq);
        if (d < best) best = d, memcpy(bp, pp, sizeof bp), memcpy(bq, qq, sizeof bq);
    }
    double dx = bp[0] - bq[0], dy = bp[1] - bq[1], l = hypot(dx, dy);
    if (l < 1e-12) {
        /* degenerate: use the wall's normal on the body's side */
        dx = -(g->y2 - g->y1);
        dy = g->x2 - g->x1;
        l = hypot(dx, dy);
        if (l == 0) return false;
        if ((p.x - g->x1) * dx + (p.y - g->y1) * dy < 0) dx = -dx, dy = -dy;
    }
    *nx = dx / l;
    *ny = dy / l;
    return true;
}

/* A switch (its stretch a-b of the outline, in the world) is pressed by
 * wall g when the wall is within reach of it and pushes on it: the
 * direction from the switch's nearest point to the wall's lies within
 * BUMP_CONE of the switch's outward normal.  Along its stretch a flat wall
 * always does; at a corner, where two switches' stretches meet, a wall
 * square on one face pushes along that face's normal, across the other
 * switch's, and presses only the first, while a wall met obliquely at the
 * corner presses both. */
static bool switch_pressed(const Sim *s, double ax, double ay, double bx, double by, const MapSeg *g)
{
    double p[2], q[2];
    if (seg_seg_closest(ax, ay, bx, by, g->x1, g->y1, g->x2, g->y2, p, q) > BUMP_REACH) return false;
    /* the outward normal: perpendicular to the stretch, away from the centre */
    double ex = bx - ax, ey = by - ay, el = hypot(ex, ey);
    if (el == 0) return true;
    double nx = ey / el, ny = -ex / el;
    if (nx * ((ax + bx) / 2 - s->pose.x) + ny * ((ay + by) / 2 - s->pose.y) < 0) nx = -nx, ny = -ny;
    double wx = q[0] - p[0], wy = q[1] - p[1], wl = hypot(wx, wy);
    if (wl < 1e-9) {
        /* touching exactly: the wall's own normal, pointing away from the body */
        wx = -(g->y2 - g->y1), wy = g->x2 - g->x1, wl = hypot(wx, wy);
        if (wl == 0) return true;
        if (wx * (p[0] - s->pose.x) + wy * (p[1] - s->pose.y) < 0) wx = -wx, wy = -wy;
    }
    return (wx * nx + wy * ny) / wl >= BUMP_CONE_COS;
}

static void update_contact(Sim *s)
{
    s->touching = false;
    s->bumps = 0;
    if (s->cc.clear > BUMP_REACH + 1.0) return;
    double pts[2 * SIM_HULL_MAX];
    size_t n = s->r->nhull;
    body_points(s, s->pose, pts);
    double c = cos(s->pose.heading * SIM_RAD), sn = sin(s->pose.heading * SIM_RAD);
    for (size_t i = 0; i < s->cc.cand.n; i++) {
        const MapSeg *g = &s->w->segs[s->cc.cand.ids[i]];
        if (sim_collide_seg_point_dist(g->x1, g->y1, g->x2, g->y2, s->pose.x, s->pose.y) > s->r->radius + 1.0) continue;
        for (size_t e = 0; e < n && !s->touching; e++) {
            size_t f = (e + 1) % n;
            s->touching = sim_collide_seg_seg_dist(pts[2 * e], pts[2 * e + 1], pts[2 * f], pts[2 * f + 1], g->x1, g->y1, g->x2, g->y2) <= TOUCH;
        }
        for (int b = 0; b < s->r->nbump; b++) {
            const MapBump *sw = &s->r->bump[b];
            double ax = s->pose.x + c * sw->x1 - sn * sw->y1, ay = s->pose.y + sn * sw->x1 + c * sw->y1;
            double bx = s->pose.x + c * sw->x2 - sn * sw->y2, by = s->pose.y + sn * sw->x2 + c * sw->y2;
            if (switch_pressed(s, ax, ay, bx, by, g)) s->bumps |= sw->bit;
        }
    }
}

void sim_collide_init(Sim *s)
{
    memset(&s->cc, 0, sizeof s->cc);
    if (cache_gather(s) != 0) return; /* sim_create fails */
    s->cc.clear = clearance(s, s->pose.x, s->pose.y);
    update_contact(s);
}

void sim_collide_free(Sim *s) { qt_list_free(&s->cc.cand); }

void sim_collide_move(Sim *s, double dx, double dy, double dth)
{
    CollideCache *c = &s->cc;
    /* how far any point of the body may move: a bound that decides only
     * when the clearance is measured again and whether the move is swept
     * (which, with nothing in reach, ends where the plain move does), so
     * plain sqrt will do; hypot's care for huge and tiny components cost
     * a tenth of a tick */
    double m = sqrt(dx * dx + dy * dy) + fabs(dth) * SIM_RAD * s->r->radius;
    if (m == 0 && !s->touching) return;
    if (!c->valid || fabs(s->pose.x - c->cx) > CACHE_DRIFT || fabs(s->pose.y - c->cy) > CACHE_DRIFT) {
        if (cache_gather(s) != 0) return; /* stand still: the run fails (sim_error) */
        c->clear = clearance(s, s->pose.x, s->pose.y);
    }
    double margin = m + 4 * SIM_SKIN + BUMP_REACH + 1.0;
    if (c->clear <= margin) c->clear = clearance(s, s->pose.x, s->pose.y);
    if (c->clear > margin) {
        /* nothing within reach: the fast path taken almost always */
        s->pose.x += dx;
        s->pose.y += dy;
        s->pose.heading += dth;
        c->clear -= m;
        s->touching = false;
        s->bumps = 0;
        return;
    }
    SimPose goal = { s->pose.x + dx, s->pose.y + dy, s->pose.heading + dth };
    int pieces = (int)ceil(fabs(dth) * SIM_RAD / PIECE_RAD);
    if (pieces < 1) pieces = 1;
    SimPose a = s->pose;
    for (int k = 1; k <= pieces; k++) {
        SimPose b = lerp(s->pose, goal, (double)k / pieces);
        long hit;
        double f = sweep(s, a, b, &hit);
        a = lerp(a, b, f);
        if (hit < 0) continue;
        /* slide: what is left of the translation, less its part into the wall */
        double rx = goal.x - a.x, ry = goal.y - a.y, nx, ny;
        if (contact_normal(s, a, &s->w->segs[c->cand.ids[hit]], &nx, &ny)) {
            double into = rx * nx + ry * ny;
            if (into < 0) rx -= into * nx, ry -= into * ny;
            SimPose slid = { a.x + rx, a.y + ry, a.heading };
            long h2;
            double f2 = sweep(s, a, slid, &h2);
            a = lerp(a, slid, f2);
        }
        break;
    }
    s->pose = a;
    c->clear = clearance(s, s->pose.x, s->pose.y);
    update_contact(s);
}

bool sim_collide_intersects(const Sim *s, SimPose p)
{
    double pts[2 * SIM_HULL_MAX];
    size_t n = s->r->nhull;
    body_points(s, p, pts);
    QtList l = { 0 };
    double r = s->r->radius + 1;
    bool hit = false;
    if (qt_candidates(s->qt, p.x - r, p.y - r, p.x + r, p.y + r, &l) != 0) return true;
    for (size_t i = 0; i < l.n && !hit; i++) {
        const MapSeg *g = &s->w->segs[l.ids[i]];
        /* an end point inside the body, or an edge crossing */
        for (int e = 0; e < 2 && !hit; e++) {
            double x = e ? g->x2 : g->x1, y = e ? g->y2 : g->y1;
            bool inside = true;
            for (size_t k = 0; k < n && inside; k++) {
                size_t j = (k + 1) % n;
                inside = (pts[2 * j] - pts[2 * k]) * (y - pts[2 * k + 1]) - (pts[2 * j + 1] - pts[2 * k + 1]) * (x - pts[2 * k]) > 0;
            }
            hit = inside;
        }
        for (size_t k = 0; k < n && !hit; k++) {
            size_t j = (k + 1) % n;
            hit = segs_cross(pts[2 * k], pts[2 * k + 1], pts[2 * j], pts[2 * j + 1], g->x1, g->y1, g->x2, g->y2);
        }
    }
    qt_list_free(&l);
    return hit;
}
