/*
 * sim_robot.c - the simulated robot's model, from its map file.
 *
 * The robot map's lines draw the robot; their convex hull is the body that
 * collides.  Its sensor statements place the IR rangefinders, the sonar,
 * the bump switches and the mouse, and its `drive` statement sets the
 * tracks.  The sonar beam's outline comes from its own map (beam.map),
 * which must be convex.  Everything is checked here, once, so the
 * simulator can trust the model.
 */
#include "sim/sim_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_pt(const void *a, const void *b)
{
    const double *p = a, *q = b;
    if (p[0] != q[0]) return p[0] < q[0] ? -1 : 1;
    if (p[1] != q[1]) return p[1] < q[1] ? -1 : 1;
    return 0;
}

static double cross(const double *o, const double *a, const double *b)
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

/* Andrew's monotone chain: the convex hull of n points (x, y pairs, sorted
 * in place), counter-clockwise without collinear points, into out (room
 * for `cap` points).  Returns the hull's size, or 0 if it exceeds cap. */
static size_t convex_hull(double *pts, size_t n, double *out, size_t cap)
{
    qsort(pts, n, 2 * sizeof *pts, cmp_pt);
    size_t k = 0;
    double *h = malloc((2 * n + 2) * 2 * sizeof *h);
    if (h == NULL) return 0;
    for (size_t i = 0; i < n; i++) {
        while (k >= 2 && cross(&h[2 * (k - 2)], &h[2 * (k - 1)], &pts[2 * i]) <= 0) k--;
        h[2 * k] = pts[2 * i], h[2 * k + 1] = pts[2 * i + 1], k++;
    }
    for (size_t i = n - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(&h[2 * (k - 2)], &h[2 * (k - 1)], &pts[2 * i]) <= 0) k--;
        h[2 * k] = pts[2 * i], h[2 * k + 1] = pts[2 * i + 1], k++;
    }
    if (k > 1) k--; /* the last point repeats the first */
    size_t m = k <= cap ? k : 0;
    if (m) memcpy(out, h, m * 2 * sizeof *out);
    free(h);
    return m;
}

/* Distinct segment end points of a map, as x, y pairs. */
static double *endpoints(const MapWorld *w, size_t *n)
{
    double *p = malloc((2 * w->nseg + 1) * 2 * sizeof *p);
    if (p == NULL) return NULL;
    size_t k = 0;
    for (size_t i = 0; i < w->nseg; i++) {
        const double e[4] = { w->segs[i].x1, w->segs[i].y1, w->segs[i].x2, w->segs[i].y2 };
        for (int j = 0; j < 2; j++) {
            bool seen = false;
            for (size_t q = 0; q < k && !seen; q++) seen = p[2 * q] == e[2 * j] && p[2 * q + 1] == e[2 * j + 1];
            if (!seen) p[2 * k] = e[2 * j], p[2 * k + 1] = e[2 * j + 1], k++;
        }
    }
    *n = k;
    return p;
}

static int load_beam(SimRobot *r, const char *robot_path, char *err, size_t errlen)
{
    char path[4096];
    const char *slash = strrchr(robot_path, '/');
    if (r->sonar.beam[0] == '/' || slash == NULL) {
        snprintf(path, sizeof path, "%s", r->sonar.beam);
    } else {
        snprintf(path, sizeof path, "%.*s/%s", (int)(slash - robot_path), robot_path, r->sonar.beam);
    }
    MapWorld b;
    if (map_load(path, &b, err, errlen) != 0) return -1;
    size_t n;
    double *pts = endpoints(&b, &n);
    map_world_free(&b);
    if (pts == NULL || n < 3) {
        free(pts);
        snprintf(err, errlen, "%s: the beam needs a closed polygon", path);
        return -1;
    }
    r->nbeam = convex_hull(pts, n, r->beam, SIM_BEAM_MAX);
    free(pts);
    if (r->nbeam != n) {
        snprintf(err, errlen, "%s: the beam must be one convex polygon of at most %d points", path, SIM_BEAM_MAX);
        return -1;
    }
    r->beam_range = 0;
    r->beam_half = 0;
    for (size_t i = 0; i < r->nbeam; i++) {
        double x = r->beam[2 * i], y = r->beam[2 * i + 1];
        if (x > r->beam_range) r->beam_range = x;
        if (x > 0 && fabs(atan2(y, x)) > r->beam_half) r->beam_half = fabs(atan2(y, x));
    }
    if (r->beam_range <= 0 || r->beam_half <= 0) {
        snprintf(err, errlen, "%s: the beam must point along +x", path);
        return -1;
    }
    return 0;
}

SimRobot *sim_robot_load(const char *path, char *err, size_t errlen)
{
    SimRobot *r = calloc(1, sizeof *r);
    if (r == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    if (map_load(path, &r->map, err, errlen) != 0) goto fail;
    const MapRobotModel *m = &r->map.model;
    size_t n;
    double *pts = endpoints(&r->map, &n);
    r->nhull = pts && n >= 3 ? convex_hull(pts, n, r->hull, SIM_HULL_MAX) : 0;
    free(pts);
    if (r->nhull < 3) {
        snprintf(err, errlen, "%s: the robot needs a body outline (at most %d hull points)", path, SIM_HULL_MAX);
        goto fail;
    }
    for (size_t i = 0; i < r->nhull; i++) {
        double d = hypot(r->hull[2 * i], r->hull[2 * i + 1]);
        if (d > r->radius) r->radius = d;
    }
    r->drive = m->drive;
    static const char *names[RP_IR_COUNT] = { "front", "rfront", "lfront", "left", "right" };
    for (int k = 0; k < RP_IR_COUNT; k++) {
        int found = -1;
        for (int i = 0; i < m->nir; i++) {
            if (m->ir[i].kind == k) found = i;
        }
        if (found < 0) {
            snprintf(err, errlen, "%s: the robot has no '%s' IR rangefinder (robot_api.h needs all five)", path, names[k]);
            goto fail;
        }
        r->ir[k] = m->ir[found];
    }
    if (!m->sonar.present || m->sonar.beam[0] == '\0') {
        snprintf(err, errlen, "%s: the robot needs a sonar with a beam=FILE", path);
        goto fail;
    }
    r->sonar = m->sonar;
    char msg[MAP_ERR_MAX];
    if (load_beam(r, path, msg, sizeof msg) != 0) {
        snprintf(err, errlen, "%s", msg);
        goto fail;
    }
    r->nbump = m->nbump;
    memcpy(r->bump, m->bump, sizeof r->bump);
    r->mouse = m->mouse;
    return r;
fail:
    sim_robot_free(r);
    return NULL;
}

void sim_robot_free(SimRobot *r)
{
    if (r == NULL) return;
    map_world_free(&r->map);
    free(r);
}

const MapWorld *sim_robot_map(const SimRobot *r) { return &r->map; }

const double *sim_robot_hull(const SimRobot *r, size_t *n)
{
    *n = r->nhull;
    return r->hull;
}

double sim_robot_radius(const SimRobot *r) { return r->radius; }
