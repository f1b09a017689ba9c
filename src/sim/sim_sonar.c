/*
 * sim_sonar.c - the Polaroid 6500 on its stepper: beam, echoes, scans.
 *
 * A ping is an exact test of the beam's whole outline (beam.map, a convex
 * polygon widening to about 15 degrees) against every segment along it:
 * each segment is clipped to the beam, and the part left can echo in two
 * ways.  Where the perpendicular from the transducer meets it, the wall
 * faces the sonar square-on and returns a strong echo from that distance.
 * Otherwise the wall is struck obliquely: its nearest point echoes with a
 * strength that falls off sharply beyond the critical incidence, so a
 * steep wall is a mirror and returns nothing - unless the beam's edge
 * grazes it (a wall running along the beam, met within GRAZE_DEG of
 * parallel), when it scatters a weak diffuse echo from where the cone
 * meets it: down a hallway the sonar reads where the widening beam meets
 * the side walls, as the thesis says.
 * A face narrower than SIZE_REF in the beam returns proportionally less.
 * Segment ends inside the beam (edges, corners) scatter a weak echo; and a
 * mirror-like wall on the beam's axis may send the sound on to a second
 * wall that faces it, which returns a late echo (the sum of both legs).
 * A point shadowed by a nearer wall on the line to it does not echo.
 * Strength is the surface's sonar echo strength, weakened towards the
 * beam's edge and with range; the nearest echo above the threshold is the
 * reading, with range noise.  The beam is searched in distance bands (1.5,
 * 4 m, then the rest) through the quad tree, stopping at the first band
 * holding an echo, since no farther segment can echo nearer; a band's
 * candidates are the segments of the leaves it crosses, gathered a row of
 * leaves at a time (not the leaves under its bounding box, two to four
 * times as many for a diagonal beam), each leaf once a ping.
 *
 * Cost: the reading is the nearest echo that is strong enough and in
 * sight, whatever order the echoes are met in.  So each segment first
 * gives only its echoes' ranges and points (cheap: clipping and a few
 * products) and is dropped if too weak whatever its angles; the rest are
 * taken nearest first, and only then are their strengths worked out (the
 * trigonometry of incidence and beam gain) and their sight tested (a ray
 * each), until one passes.  Most echoes of a band never get that far.
 *
 * The stepper moves 3.6 degrees a step; the forward scan pings straight
 * ahead at most `rate` times a second; the 3-point scan pings 11 times over
 * +-18 degrees around -90, 0 and +90, taking the time its steps and echoes
 * take, then classifies the three directions with the shared classifier
 * (src/api/pathway.c) and returns to forward scanning.
 */
#include "sim/sim_internal.h"
#include "api/pathway.h"

#include <math.h>
#include <string.h>

#define STEP_MS 10        /* stepper delay per step */
#define RECOVER_MS 10     /* after each ping */
#define TIMEOUT_MS 65     /* no echo: the ranging board gives up */
#define MS_PER_CM 0.0583  /* round trip at 343 m/s */
#define EDGE_GAIN 0.25    /* scattering of a segment end */
#define LATE_GAIN 0.8     /* what survives the extra bounce */
#define PLAN_PINGS 33
#define SIZE_REF 20.0     /* cm of face in the beam that return a full echo */
#define SHADOW_EPS 0.5    /* cm short of an echo point a shadowing wall must be */
#define SEAM 1.0          /* cm inside a face's end its sight is tested */
#define GRAZE_DEG 10.0    /* a wall met this near parallel by the beam is grazed */
#define GRAZE_GAIN 0.5    /* the diffuse echo of a grazed wall (before the beam's gain) */

/* A length in the world: sqrt, since coordinates in centimetres are far
 * from where hypot's care against overflow and underflow matters (that
 * care was about 2% of a vansco run). */
static double length(double dx, double dy) { return sqrt(dx * dx + dy * dy); }

static double beam_gain(const Sim *s, double off)
{
    double f = fabs(off) / s->r->beam_half;
    if (f > 1) f = 1;
    return 1 - 0.5 * f * f;
}

static double range_gain(const Sim *s, double r)
{
    double half = s->r->beam_range / 2;
    return r <= half ? 1 : 1 - 0.4 * (r - half) / half;
}

/* An echo waiting for its turn: a face's (square-on, or the clipped end
 * nearest to square-on: slant) or a segment end's, from segment seg at
 * range r; (qx, qy) is the echo point, (sx, sy) where its sight is
 * tested, size the face's share of SIZE_REF. */
typedef enum { ECHO_SQUARE, ECHO_SLANT, ECHO_END } EchoKind;
typedef struct Echo {
    double r, qx, qy, sx, sy, size;
    uint32_t seg;
    EchoKind kind;
} Echo;

/* Echoes are decided ECHO_CHUNK at a time (a band rarely holds more):
 * the nearest of all is the nearest of the chunks' nearest. */
#define ECHO_CHUNK 128

typedef struct Ping {
    double ox, oy, c, sn;  /* transducer, axis */
    double poly[2 * SIM_BEAM_MAX];
    double edge[2 * SIM_BEAM_MAX]; /* poly's edges, vertex i to i + 1: worked out once a ping */
    size_t n;
    double best;           /* nearest echo so far */
    double min;            /* blanking */
    double threshold;
    bool plain;            /* the reference: each strength as one product (sim_sonar_nearest) */
    Sim *s;
    Echo wait[ECHO_CHUNK]; /* echoes not yet decided */
    size_t nwait;
} Ping;

/* An echo point counts only if the sound reaches it: a nearer wall on the
 * line from the transducer to (x, y) shadows it.  Tested last, since it
 * costs a ray. */
static bool in_sight(const Ping *p, double x, double y, uint32_t self)
{
    QtHit h;
    double r = length(x - p->ox, y - p->oy);
    if (r <= SHADOW_EPS) return true;
    if (!qt_ray(p->s->qt, p->ox, p->oy, (x - p->ox) / r, (y - p->oy) / r, r - SHADOW_EPS, &h)) return true;
    return h.seg == self;
}

static double off_axis(const Ping *p, double x, double y)
{
    double dx = x - p->ox, dy = y - p->oy;
    return atan2(-p->sn * dx + p->c * dy, p->c * dx + p->sn * dy);
}

/* Whether an echo is strong enough.  The beam's gain (an arctangent) is
 * worked out last: it is at most 1, so with it left out the product, a
 * (non-negative) times the range gain, rounded the same way (rounding is
 * monotonic), is an upper bound on the strength, and an echo under the
 * threshold even so (most, struck too steeply) is too weak. */
static bool strong_enough(const Ping *p, const Echo *e)
{
    const Sim *s = p->s;
    const MapSeg *g = &s->w->segs[e->seg];
    double S = s->w->surfaces[g->surface].sonar;
    if (e->kind == ECHO_END) return S * EDGE_GAIN * beam_gain(s, off_axis(p, e->qx, e->qy)) * range_gain(s, e->r) >= p->threshold;
    double crit = s->r->sonar.critical * SIM_RAD;
    double dx = g->x2 - g->x1, dy = g->y2 - g->y1, l2 = dx * dx + dy * dy;
    double inc = 0;
    if (e->kind == ECHO_SLANT) {
        double nl = sqrt(l2), cosi = fabs(((e->qx - p->ox) * -dy + (e->qy - p->oy) * dx) / nl) / e->r;
        inc = acos(cosi > 1 ? 1 : cosi);
    }
    double fall = exp(-pow(inc / crit, 4));
    /* grazed: a wall running along the beam, met by its edge within
     * GRAZE_DEG of parallel.  Its face is not a mirror to the whole
     * beam there: the edge lies along it for metres, and the wall's
     * small features in that long footprint (seams, frames, skirting)
     * scatter a weak diffuse echo back from where the cone meets it -
     * the reading down a hallway.  A wall struck more steeply crosses
     * the beam in a short footprint and stays a mirror. */
    if (M_PI / 2 - inc <= GRAZE_DEG * SIM_RAD && fall < GRAZE_GAIN) fall = GRAZE_GAIN;
    double a = S * fall * e->size;
    if (!p->plain && !(a * range_gain(s, e->r) >= p->threshold)) return false;
    return a * beam_gain(s, off_axis(p, e->qx, e->qy)) * range_gain(s, e->r) >= p->threshold;
}

/* The incidence's fall and the beam's gain are at most 1 (and the range
 * gain positive within the beam), so with them left out the strength's
 * product, rounded the same way (rounding is monotonic), is an upper
 * bound on it: an echo under the threshold even so is too weak, with no
 * trigonometry. */
static bool may_be_strong(const Ping *p, const Echo *e)
{
    const Sim *s = p->s;
    double S = s->w->surfaces[s->w->segs[e->seg].surface].sonar;
    double bound = e->kind == ECHO_END ? S * EDGE_GAIN * range_gain(s, e->r) : S * e->size * range_gain(s, e->r);
    return bound >= p->threshold;
}

static int echo_cmp(const Echo *a, const Echo *b) { return a->r < b->r ? -1 : a->r > b->r; }

/* Decide the waiting echoes: nearest first, the first strong enough and
 * in sight is the nearest echo among them.  The nearest is picked out
 * one at a time (usually the first or second is the one). */
static void decide(Ping *p)
{
    Echo *w = p->wait;
    size_t n = p->nwait;
    while (n > 0) {
        size_t k = 0;
        for (size_t i = 1; i < n; i++) k = echo_cmp(&w[i], &w[k]) < 0 ? i : k;
        if (!(w[k].r < p->best)) break;
        if (strong_enough(p, &w[k]) && in_sight(p, w[k].sx, w[k].sy, w[k].seg)) {
            p->best = w[k].r;
            break;
        }
        w[k] = w[--n];
    }
    p->nwait = 0;
}

/* An echo at range r, to be decided; blanked ones, ones no nearer than
 * an echo already found and ones too weak whatever their angles are
 * dropped at once. */
static void consider(Ping *p, Echo e)
{
    if (!(e.r >= p->min && e.r < p->best) || !may_be_strong(p, &e)) return;
    if (p->nwait == ECHO_CHUNK) decide(p);
    p->wait[p->nwait++] = e;
}

static bool inside_beam(const Ping *p, double x, double y)
{
    for (size_t i = 0; i < p->n; i++) {
        double ex = p->edge[2 * i], ey = p->edge[2 * i + 1];
        if (ex * (y - p->poly[2 * i + 1]) - ey * (x - p->poly[2 * i]) < 0) return false;
    }
    return true;
}

/* Cyrus-Beck: the part [t0, t1] of segment a + t (b - a) inside the beam. */
static bool clip(const Ping *p, double ax, double ay, double dx, double dy, double *t0, double *t1)
{
    double lo = 0, hi = 1;
    for (size_t i = 0; i < p->n; i++) {
        double ex = p->edge[2 * i], ey = p->edge[2 * i + 1];
        /* inside: ex * (y - vy) - ey * (x - vx) >= 0 */
        double num = ex * (ay - p->poly[2 * i + 1]) - ey * (ax - p->poly[2 * i]);
        double den = ex * dy - ey * dx;
        if (den == 0) {
            if (num < 0) return false;
        } else {
            double t = -num / den;
            if (den > 0) lo = t > lo ? t : lo;
            else hi = t < hi ? t : hi;
        }
        if (lo > hi) return false;
    }
    *t0 = lo;
    *t1 = hi;
    return true;
}

/* Segment id's echoes: its face's and its ends' inside the beam. */
static void echo_segment(Ping *p, uint32_t id)
{
    const MapSeg *g = &p->s->w->segs[id];
    double dx = g->x2 - g->x1, dy = g->y2 - g->y1, l2 = dx * dx + dy * dy;
    double t0, t1;
    if (l2 == 0 || !clip(p, g->x1, g->y1, dx, dy, &t0, &t1)) return;
    /* the square-on point, or else the clipped end nearest to it */
    double uf = ((p->ox - g->x1) * dx + (p->oy - g->y1) * dy) / l2;
    double u = uf < t0 ? t0 : uf > t1 ? t1 : uf;
    double qx = g->x1 + u * dx, qy = g->y1 + u * dy;
    double r = length(qx - p->ox, qy - p->oy);
    /* a small face returns little: the echo grows with the face's width
     * in the beam, up to SIZE_REF */
    double size = (t1 - t0) * sqrt(l2) / SIZE_REF;
    if (size > 1) size = 1;
    if (r > 0) {
        /* sight is tested a little inside the face: where two solids abut,
         * a face's end lies in the seam and only its inside is hidden */
        double half = (t1 - t0) * sqrt(l2) / 2, in = (half < SEAM ? half : SEAM) / sqrt(l2);
        double us = u == t0 ? u + in : u == t1 ? u - in : u;
        consider(p, (Echo){ r, qx, qy, g->x1 + us * dx, g->y1 + us * dy, size, id, u != uf ? ECHO_SLANT : ECHO_SQUARE });
    }
    /* segment ends inside the beam scatter weakly */
    for (int e = 0; e < 2; e++) {
        double ex = e ? g->x2 : g->x1, ey = e ? g->y2 : g->y1;
        if (!inside_beam(p, ex, ey)) continue;
        double re = length(ex - p->ox, ey - p->oy);
        if (re > 0) consider(p, (Echo){ re, ex, ey, ex, ey, 0, id, ECHO_END });
    }
}

/* A mirror-like wall on the axis may bounce the sound to one that faces
 * it: a late echo.  The axis ray looks for the first wall within reach
 * (at most the beam's range): it finds the same one within any reach
 * holding it. */
static void late_echo(Ping *p, double reach)
{
    Sim *s = p->s;
    double crit = s->r->sonar.critical * SIM_RAD, range = s->r->beam_range;
    QtHit h1, h2;
    if (!qt_ray(s->qt, p->ox, p->oy, p->c, p->sn, reach, &h1)) return;
    const MapSeg *g = &s->w->segs[h1.seg];
    double nx = -(g->y2 - g->y1), ny = g->x2 - g->x1, nl = length(nx, ny);
    nx /= nl, ny /= nl;
    double dn = p->c * nx + p->sn * ny;
    if (acos(fmin(fabs(dn), 1.0)) <= crit) return; /* square enough: the direct echo covers it */
    double rx = p->c - 2 * dn * nx, ry = p->sn - 2 * dn * ny;
    double sx = h1.x + rx * 0.01, sy = h1.y + ry * 0.01;
    if (!qt_ray(s->qt, sx, sy, rx, ry, range - h1.t, &h2)) return;
    const MapSeg *g2 = &s->w->segs[h2.seg];
    double mx = -(g2->y2 - g2->y1), my = g2->x2 - g2->x1, ml = length(mx, my);
    double inc2 = acos(fmin(fabs((rx * mx + ry * my) / ml), 1.0));
    if (inc2 > crit) return;
    double S1 = s->w->surfaces[g->surface].sonar, S2 = s->w->surfaces[g2->surface].sonar;
    double r = h1.t + h2.t;
    if (r >= p->min && r < p->best && S1 * S2 * LATE_GAIN * range_gain(s, r) >= p->threshold) p->best = r;
}

/* The beam cut at x <= xe (transducer frame), in the world: out gets its
 * vertices in order (at most one more than the beam's), the count is
 * returned. */
static size_t band_poly(const Ping *p, const Sim *s, double xe, double *out)
{
    const double *b = s->r->beam;
    size_t n = s->r->nbeam, m = 0;
    for (size_t i = 0; i < n; i++) {
        size_t j = (i + 1) % n;
        double ax = b[2 * i], ay = b[2 * i + 1], bx = b[2 * j], by = b[2 * j + 1];
        double pts[4];
        int k = 0;
        if (ax <= xe) pts[k++] = ax, pts[k++] = ay;
        if ((ax - xe) * (bx - xe) < 0) {
            double f = (xe - ax) / (bx - ax);
            pts[k++] = xe, pts[k++] = ay + f * (by - ay);
        }
        for (int q = 0; q < k; q += 2, m++) {
            out[2 * m] = p->ox + p->c * pts[q] - p->sn * pts[q + 1];
            out[2 * m + 1] = p->oy + p->sn * pts[q] + p->c * pts[q + 1];
        }
    }
    return m;
}

/* ---- the candidates: the leaves under the beam, row by row ------------------ */

/* A band's candidates are the segments of the leaves its part of the beam
 * crosses.  The bounding box of that part held two to four times as many
 * leaves as the thin beam crosses when it runs diagonally, each leaf's
 * segments gathered and each segment marked seen again in every wider
 * band.  So the beam is covered a row of leaves at a time: in each row,
 * the columns from the band's leftmost point in that row to its rightmost
 * (its vertices there and its edges' crossings of the row's sides, with
 * COVER_MARGIN, far beyond any rounding of those points, so a leaf the
 * beam touches is never missed), and of those only the columns no
 * narrower band of the same ping took already.  A beam over more than
 * COVER_ROWS rows (a tree of small leaves) takes the band's box instead. */
#define COVER_ROWS 64
#define COVER_MARGIN 1e-3

typedef struct Cover {
    double leaf, inv;           /* the leaves' side, cm, and its inverse */
    int32_t cells;              /* leaves along a side */
    int32_t r0, nrow;           /* the whole beam's rows (nrow 0: boxes instead) */
    int32_t lo[COVER_ROWS], hi[COVER_ROWS]; /* each row's columns taken so far (lo > hi: none) */
} Cover;

/* The leaf column (row) of coordinate v, clamped to the grid.  Rounding
 * may put v a cell off at a cell's side: callers ask for v - COVER_MARGIN
 * and v + COVER_MARGIN. */
static int32_t cover_cell(const Cover *c, double v)
{
    double q = v * c->inv;
    if (!(q >= 0)) return 0;
    return q >= c->cells ? c->cells - 1 : (int32_t)q;
}

static double min2(double a, double b) { return b < a ? b : a; }
static double max2(double a, double b) { return b > a ? b : a; }

/* The rows the beam (its world outline) spans. */
static void cover_init(Cover *c, const Sim *s, const Ping *p)
{
    c->cells = (int32_t)1 << qt_depth(s->qt);
    c->leaf = qt_extent(s->qt) / c->cells;
    c->inv = c->cells / qt_extent(s->qt);
    double y0 = INFINITY, y1 = -INFINITY;
    for (size_t i = 0; i < p->n; i++) y0 = min2(y0, p->poly[2 * i + 1]), y1 = max2(y1, p->poly[2 * i + 1]);
    c->r0 = cover_cell(c, y0 - COVER_MARGIN);
    int32_t r1 = cover_cell(c, y1 + COVER_MARGIN);
    c->nrow = r1 - c->r0 + 1 <= COVER_ROWS ? r1 - c->r0 + 1 : 0;
    for (int32_t r = 0; r < c->nrow; r++) c->lo[r] = 1, c->hi[r] = 0;
}

/* A band's x extent in each row, rows ra .. ra + n - 1 (rounding may
 * take a band's cut a row beyond the whole beam's). */
#define BAND_ROWS (COVER_ROWS + 2)
typedef struct Rows {
    int32_t ra, n;
    double lo[BAND_ROWS], hi[BAND_ROWS];
} Rows;

static void rows_add(Rows *w, int32_t r, double x)
{
    int32_t k = r - w->ra;
    w->lo[k] = min2(w->lo[k], x), w->hi[k] = max2(w->hi[k], x);
}

/* Convex polygon v's (m vertices) x extent in each row it reaches: a
 * vertex counts in its row (both, within COVER_MARGIN of a side), an
 * edge's crossing of a side in the rows on either side of it.  False if
 * it spans more than BAND_ROWS rows. */
static bool band_rows(const Cover *c, const double *v, size_t m, Rows *w)
{
    double y0 = INFINITY, y1 = -INFINITY;
    for (size_t i = 0; i < m; i++) y0 = min2(y0, v[2 * i + 1]), y1 = max2(y1, v[2 * i + 1]);
    w->ra = cover_cell(c, y0 - COVER_MARGIN);
    w->n = cover_cell(c, y1 + COVER_MARGIN) - w->ra + 1;
    if (w->n > BAND_ROWS) return false;
    for (int32_t k = 0; k < w->n; k++) w->lo[k] = INFINITY, w->hi[k] = -INFINITY;
    for (size_t i = 0; i < m; i++) {
        size_t j = i + 1 == m ? 0 : i + 1;
        double px = v[2 * i], py = v[2 * i + 1], qx = v[2 * j], qy = v[2 * j + 1];
        int32_t a = cover_cell(c, py - COVER_MARGIN), b = cover_cell(c, py + COVER_MARGIN);
        for (int32_t r = a; r <= b; r++) rows_add(w, r, px);
        double ylo = min2(py, qy), yhi = max2(py, qy);
        for (int32_t r = cover_cell(c, ylo) + 1; r <= cover_cell(c, yhi); r++) {
            double y = r * c->leaf;
            if (!(y > ylo && y < yhi)) continue;
            double x = px + (y - py) / (qy - py) * (qx - px);
            rows_add(w, r - 1, x), rows_add(w, r, x);
        }
    }
    return true;
}

/* The segments of leaves a..b of row r.  The rectangle lies inside those
 * leaves, a quarter leaf from their sides, so the leaf index takes exactly
 * them; the quadrant descent of a tree without one stops at quadrants
 * holding them, linked with every segment touching them. */
static int cover_push(const Cover *c, Qt *qt, int32_t r, int32_t a, int32_t b, QtList *out)
{
    double L = c->leaf;
    return qt_leaf_segments(qt, (a + 0.25) * L, (r + 0.25) * L, (b + 0.75) * L, (r + 0.75) * L, out);
}

static int box_band(Qt *qt, const double *v, size_t m, QtList *out);

/* Gather into out the segments of the leaves band polygon v (m vertices)
 * crosses that no narrower band took.  0, or -1 out of memory. */
static int cover_band(Cover *c, Qt *qt, const double *v, size_t m, QtList *out)
{
    Rows w;
    if (!band_rows(c, v, m, &w)) return box_band(qt, v, m, out);
    for (int32_t i = 0; i < w.n; i++) {
        int32_t r = w.ra + i, k = r - c->r0;
        if (!(w.lo[i] <= w.hi[i])) continue;
        int32_t a = cover_cell(c, w.lo[i] - COVER_MARGIN), b = cover_cell(c, w.hi[i] + COVER_MARGIN);
        if (k < 0 || k >= c->nrow) { /* a row beyond the whole beam's, by rounding: taken, not kept */
            if (cover_push(c, qt, r, a, b, out) != 0) return -1;
            continue;
        }
        if (c->lo[k] > c->hi[k]) {
            if (cover_push(c, qt, r, a, b, out) != 0) return -1;
            c->lo[k] = a, c->hi[k] = b;
            continue;
        }
        if (a < c->lo[k] && cover_push(c, qt, r, a, c->lo[k] - 1, out) != 0) return -1;
        if (b > c->hi[k] && cover_push(c, qt, r, c->hi[k] + 1, b, out) != 0) return -1;
        c->lo[k] = a < c->lo[k] ? a : c->lo[k];
        c->hi[k] = b > c->hi[k] ? b : c->hi[k];
    }
    return 0;
}

/* Without a cover: the segments of the leaves under the band's box. */
static int box_band(Qt *qt, const double *v, size_t m, QtList *out)
{
    double box[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
    for (size_t i = 0; i < m; i++) {
        box[0] = fmin(box[0], v[2 * i]), box[1] = fmin(box[1], v[2 * i + 1]);
        box[2] = fmax(box[2], v[2 * i]), box[3] = fmax(box[3], v[2 * i + 1]);
    }
    return qt_leaf_segments(qt, box[0], box[1], box[2], box[3], out);
}

/* A new mark for the segments one ping's band search meets. */
static uint32_t sonar_search(Sim *s)
{
    if (++s->sonar_search == 0) {
        memset(s->sonar_seen, 0, (s->w->nseg + 1) * sizeof *s->sonar_seen);
        s->sonar_search = 1;
    }
    return s->sonar_search;
}

/* The transducer at (x, y) facing dir_deg, with the echo threshold. */
static void ping_init(Ping *p, Sim *s, double x, double y, double dir_deg, double threshold)
{
    p->nwait = 0;
    p->s = s;
    p->ox = x, p->oy = y;
    p->c = cos(dir_deg * SIM_RAD), p->sn = sin(dir_deg * SIM_RAD);
    p->n = s->r->nbeam;
    for (size_t i = 0; i < p->n; i++) {
        double bx = s->r->beam[2 * i], by = s->r->beam[2 * i + 1];
        p->poly[2 * i] = x + p->c * bx - p->sn * by;
        p->poly[2 * i + 1] = y + p->sn * bx + p->c * by;
    }
    /* the edges, for every segment's clip and every end's test (a
     * modulo each, a 64-bit division, when they were worked out there) */
    for (size_t i = 0; i < p->n; i++) {
        size_t j = (i + 1) % p->n;
        p->edge[2 * i] = p->poly[2 * j] - p->poly[2 * i];
        p->edge[2 * i + 1] = p->poly[2 * j + 1] - p->poly[2 * i + 1];
    }
    p->best = INFINITY;
    p->min = s->r->sonar.min;
    p->threshold = threshold;
    p->plain = false;
}

/* The nearest echo by bands: once an echo lies within a band, nothing
 * outside it can be nearer; otherwise widen and look again.  The
 * candidates are the segments of leaves the band crosses: any superset of
 * those touching it gives the same reading (a segment outside it can only
 * echo from beyond the band, and the last band holds all).  A wider
 * band's hold the narrower's, whose echoes are decided already: only the
 * new ones are looked at, and only for an echo nearer than the one
 * found. */
static void search_bands(Ping *p, Sim *s)
{
    const double bands[3] = { 150, 400, s->r->beam_range };
    uint32_t search = sonar_search(s);
    Cover cover;
    cover_init(&cover, s, p);
    for (int k = 0; k < 3; k++) {
        double v[2 * (SIM_BEAM_MAX + 1)];
        size_t m = band_poly(p, s, bands[k], v);
        s->scratch.n = 0;
        int rc = cover.nrow > 0 ? cover_band(&cover, s->qt, v, m, &s->scratch) : box_band(s->qt, v, m, &s->scratch);
        if (rc != 0) break;
        for (size_t i = 0; i < s->scratch.n; i++) {
            uint32_t id = s->scratch.ids[i];
            if (s->sonar_seen[id] == search) continue;
            s->sonar_seen[id] = search;
            echo_segment(p, id);
        }
        decide(p);
        if (p->best <= bands[k]) break;
    }
}

/* The reference: every segment of the world in one pass (with each
 * strength as one product: p->plain), and the late echo's axis ray to
 * the beam's range. */
static void search_all(Ping *p, const Sim *s)
{
    for (uint32_t id = 0; id < s->w->nseg; id++) echo_segment(p, id);
    decide(p);
    late_echo(p, s->r->beam_range);
}

/* The late echo after the direct ones: its range is at least its first
 * leg's (rounding the sum of that and a length cannot make it smaller),
 * so a first wall no nearer than the echo found cannot make a nearer one,
 * and the axis ray need look only that far. */
static void late_after(Ping *p, const Sim *s)
{
    double range = s->r->beam_range;
    late_echo(p, p->best < range ? p->best : range);
}

double sim_sonar_nearest(Sim *s, double x, double y, double dir_deg, bool every)
{
    Ping p;
    ping_init(&p, s, x, y, dir_deg, s->r->sonar.threshold);
    p.plain = every;
    if (every) {
        search_all(&p, s);
    } else {
        search_bands(&p, s);
        late_after(&p, s);
    }
    return p.best;
}

double sim_sonar_ping(Sim *s, double x, double y, double dir_deg, bool noisy)
{
    Ping p;
    double threshold = s->r->sonar.threshold;
    s->stats.sonar_pings++;
    if (noisy && s->opt.noise > 0) threshold *= 1 + 0.1 * s->opt.noise * sim_rng_gauss(&s->rng_sonar);
    ping_init(&p, s, x, y, dir_deg, threshold);
    search_bands(&p, s);
    late_after(&p, s);
    if (p.best == INFINITY || p.best > s->r->sonar.max) return 0;
    if (noisy && s->opt.sonar_loss > 0 && sim_rng_uniform(&s->rng_sonar) < s->opt.sonar_loss) return 0;
    double r = p.best;
    if (noisy && s->opt.noise > 0) r *= 1 + s->r->sonar.noise / 100 * s->opt.noise * sim_rng_gauss(&s->rng_sonar);
    r = round(r);
    return r < s->r->sonar.min ? s->r->sonar.min : r;
}

/* ---- the stepper and the scans ------------------------------------------------ */

/* Scan plan step k: 11 pings around each of right, forward, left, then home. */
static bool plan(int k, double *angle, int *dir, int *idx)
{
    if (k < PLAN_PINGS) {
        static const double centre[3] = { -90, 0, 90 };
        *dir = k / PATHWAY_STEPS;
        *idx = k % PATHWAY_STEPS;
        *angle = centre[*dir] + (*idx - PATHWAY_HALF_SPAN) * PATHWAY_STEP_DEG_X10 / 10.0;
        return true;
    }
    *dir = -1;
    *angle = 0;
    return k == PLAN_PINGS;
}

static uint32_t ping_ms(double range)
{
    return (uint32_t)(range > 0 ? range * MS_PER_CM + 1 : TIMEOUT_MS) + RECOVER_MS;
}

/* Step the transducer to `angle`; true if it is already there. */
static bool step_to(Sim *s, double angle)
{
    SonarState *so = &s->sonar;
    double d = fabs(angle - so->angle);
    if (d < 1e-9) return true;
    int steps = (int)ceil(d / s->r->sonar.step - 1e-9);
    so->busy_until = s->t + (uint32_t)(steps * STEP_MS);
    so->angle = angle;
    return false;
}

static void ping_now(Sim *s, int dir, int idx)
{
    SonarState *so = &s->sonar;
    const MapSonar *m = &s->r->sonar;
    double c, sn;
    sim_trig(&s->trig, s->pose.heading * SIM_RAD, &c, &sn);
    double x = s->pose.x + c * m->x - sn * m->y, y = s->pose.y + sn * m->x + c * m->y;
    double a = s->pose.heading + m->angle + so->angle;
    double r = sim_sonar_ping(s, x, y, a, true);
    so->pending = r;
    so->pending_dir = dir;
    so->pending_idx = idx;
    so->busy_until = s->t + ping_ms(r);
    so->last_x = x, so->last_y = y, so->last_dir = a, so->last_range = r;
    so->have_last = true;
}

static void ping_done(Sim *s)
{
    SonarState *so = &s->sonar;
    if (so->pending < 0) return;
    if (so->pending_dir < 0) {
        so->fwd_valid = so->pending > 0;
        if (so->fwd_valid) so->fwd = (int16_t)so->pending;
    } else {
        so->readings[so->pending_dir][so->pending_idx] = (int16_t)so->pending;
    }
    so->pending = -1;
}

void sim_sonar_init(Sim *s)
{
    memset(&s->sonar, 0, sizeof s->sonar);
    s->sonar.pending = -1;
}

void sim_sonar_set_forward(Sim *s)
{
    if (s->sonar.mode == SONAR_SCAN) s->sonar.mode = SONAR_FORWARD;
}

void sim_sonar_start_scan(Sim *s)
{
    SonarState *so = &s->sonar;
    so->mode = SONAR_SCAN;
    so->step = 0;
    memset(so->readings, 0, sizeof so->readings);
}

void sim_sonar_reset(Sim *s)
{
    SonarState *so = &s->sonar;
    so->mode = SONAR_FORWARD;
    so->have_scan = false;
    so->fwd_valid = false;
    so->kinds[0] = so->kinds[1] = so->kinds[2] = SNR_NONE;
    so->pending = -1;
}

double sim_sonar_ping_at(Sim *s, double angle_deg)
{
    SonarState *so = &s->sonar;
    const MapSonar *m = &s->r->sonar;
    double c, sn;
    sim_trig(&s->trig, s->pose.heading * SIM_RAD, &c, &sn);
    double x = s->pose.x + c * m->x - sn * m->y, y = s->pose.y + sn * m->x + c * m->y;
    double a = s->pose.heading + m->angle + angle_deg;
    double r = sim_sonar_ping(s, x, y, a, true);
    so->angle = angle_deg;
    so->last_x = x, so->last_y = y, so->last_dir = a, so->last_range = r;
    so->have_last = true;
    return r;
}

void sim_sonar_tick(Sim *s)
{
    SonarState *so = &s->sonar;
    if (s->external) return; /* the firmware steps and pings (sim_sonar_ping_at) */
    if (s->t < so->busy_until) return;
    ping_done(s);
    if (so->mode == SONAR_SCAN) {
        double angle;
        int dir, idx;
        if (!plan(so->step, &angle, &dir, &idx)) {
            pathway_classify((const int16_t(*)[PATHWAY_STEPS])so->readings, so->kinds);
            so->have_scan = true;
            so->mode = SONAR_FORWARD;
            sim_emit(s, SIM_EV_SCAN, so->kinds[0] | so->kinds[1] << 4 | so->kinds[2] << 8, 0, NULL, NULL);
            return;
        }
        if (!step_to(s, angle)) return;
        if (dir >= 0) ping_now(s, dir, idx);
        so->step++;
        return;
    }
    if (!step_to(s, 0)) return;
    if (s->t >= so->next_fwd) {
        ping_now(s, -1, 0);
        so->next_fwd = s->t + (uint32_t)(1000.0 / s->r->sonar.rate);
    }
}
