/*
 * depth.c - the thesis's "add depth": thicken connected lines into walls.
 *
 * The lines are joined into chains at shared endpoints (within 1e-6 cm);
 * a vertex where more or fewer than two lines meet ends a chain, and what
 * is left after that forms closed loops.  Each chain is offset by the wall
 * thickness to one side, with mitred corners (bevelled where a mitre would
 * reach further than four thicknesses, at very sharp corners), and the
 * result replaces the original: the original chain, the offset chain and,
 * for open chains, end caps, plus two roof triangles per line (and one per
 * bevel) for the 3D view.  Chains meeting at a junction are thickened
 * independently and may overlap there.
 */
#include "sim/world/scene.h"

#include "api/host/grow.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define JOIN_EPS 1e-6
#define MITER_LIMIT 4.0

typedef struct Pt {
    double x, y;
} Pt;

typedef struct Chain {
    size_t *edge;   /* edges in order */
    bool *fwd;      /* traversed from x1,y1 to x2,y2 */
    size_t n;
    bool closed;
} Chain;

typedef struct Builder {
    const DepthLine *in;
    DepthOut *out;
    size_t capline, captri;
    double thickness;
    double height;
} Builder;

static int add_line(Builder *b, Pt p, Pt q, const DepthLine *src)
{
    if (grow_to((void **)&b->out->lines, &b->capline, b->out->nline + 1, sizeof *b->out->lines) != 0) return -1;
    DepthLine *l = &b->out->lines[b->out->nline++];
    l->x1 = p.x;
    l->y1 = p.y;
    l->x2 = q.x;
    l->y2 = q.y;
    l->surface = src->surface;
    l->height = b->height > 0 ? b->height : src->height;
    return 0;
}

static int add_tri(Builder *b, Pt p, Pt q, Pt r, const DepthLine *src)
{
    if (grow_to((void **)&b->out->tris, &b->captri, b->out->ntri + 1, sizeof *b->out->tris) != 0) return -1;
    MapTri *t = &b->out->tris[b->out->ntri++];
    t->x[0] = p.x, t->y[0] = p.y;
    t->x[1] = q.x, t->y[1] = q.y;
    t->x[2] = r.x, t->y[2] = r.y;
    t->surface = src->surface;
    t->height = b->height > 0 ? b->height : src->height;
    return 0;
}

/* Vertex ids: endpoints within JOIN_EPS share an id. */
static size_t vertex_of(Pt *verts, size_t *nv, Pt p)
{
    for (size_t i = 0; i < *nv; i++) {
        if (fabs(verts[i].x - p.x) <= JOIN_EPS && fabs(verts[i].y - p.y) <= JOIN_EPS) return i;
    }
    verts[*nv] = p;
    return (*nv)++;
}

static Pt chain_point(const DepthLine *in, const Chain *c, size_t k)
{
    /* point k of the chain: start of edge k, or the end of the last edge */
    const DepthLine *l;
    bool fwd;
    if (k < c->n) {
        l = &in[c->edge[k]];
        fwd = c->fwd[k];
        return fwd ? (Pt){ l->x1, l->y1 } : (Pt){ l->x2, l->y2 };
    }
    l = &in[c->edge[c->n - 1]];
    fwd = c->fwd[c->n - 1];
    return fwd ? (Pt){ l->x2, l->y2 } : (Pt){ l->x1, l->y1 };
}

/* Left normal of the chain's edge k, scaled by the signed offset. */
static Pt edge_offset(const DepthLine *in, const Chain *c, size_t k, double off)
{
    Pt a = chain_point(in, c, k), b = chain_point(in, c, k + 1 < c->n || !c->closed ? k + 1 : 0);
    double dx = b.x - a.x, dy = b.y - a.y, len = hypot(dx, dy);
    if (len == 0) return (Pt){ 0, 0 };
    return (Pt){ -dy / len * off, dx / len * off };
}

/* Where the offset lines of edges k-1 and k meet at chain point k.  Sets
 * *bevel when the mitre is too long; then a and b are the two ends. */
static void joint(const DepthLine *in, const Chain *c, size_t km1, size_t k, double off, Pt *a,
                  Pt *b, bool *bevel)
{
    Pt p = chain_point(in, c, k);
    Pt n0 = edge_offset(in, c, km1, off), n1 = edge_offset(in, c, k, off);
    Pt p0 = chain_point(in, c, km1);
    Pt d0 = { p.x - p0.x, p.y - p0.y };
    Pt e = chain_point(in, c, k + 1 < c->n || !c->closed ? k + 1 : 0);
    Pt d1 = { e.x - p.x, e.y - p.y };
    double cr = d0.x * d1.y - d0.y * d1.x;
    *bevel = false;
    *a = *b = (Pt){ p.x + n1.x, p.y + n1.y };
    if (fabs(cr) < 1e-12 * hypot(d0.x, d0.y) * hypot(d1.x, d1.y)) return; /* straight on */
    /* solve (p + n0) + s d0 = (p + n1) + u d1 for the mitre point */
    Pt w = { n1.x - n0.x, n1.y - n0.y };
    double s = (w.x * d1.y - w.y * d1.x) / cr;
    Pt m = { p.x + n0.x + s * d0.x, p.y + n0.y + s * d0.y };
    if (hypot(m.x - p.x, m.y - p.y) > MITER_LIMIT * fabs(off)) {
        *bevel = true;
        *a = (Pt){ p.x + n0.x, p.y + n0.y };
        *b = (Pt){ p.x + n1.x, p.y + n1.y };
        return;
    }
    *a = *b = m;
}

static double chain_area(const DepthLine *in, const Chain *c)
{
    double a = 0;
    for (size_t k = 0; k < c->n; k++) {
        Pt p = chain_point(in, c, k), q = chain_point(in, c, k + 1 < c->n ? k + 1 : 0);
        a += p.x * q.y - q.x * p.y;
    }
    return a / 2;
}

static int thicken(Builder *b, const Chain *c, bool inward)
{
    const DepthLine *in = b->in;
    double side = inward ? 1.0 : -1.0; /* open chains: inward is the left */
    if (c->closed && chain_area(in, c) < 0) side = -side;
    double off = side * b->thickness;
    size_t n = c->n;
    /* qa[k], qb[k]: the offset chain's points at chain point k, before and
     * after a bevel (equal for a mitre) */
    Pt *qa = malloc((n + 1) * sizeof *qa), *qb = malloc((n + 1) * sizeof *qb);
    bool *bev = malloc((n + 1) * sizeof *bev);
    if (qa == NULL || qb == NULL || bev == NULL) goto oom;
    for (size_t k = 0; k <= n; k++) {
        bev[k] = false;
        if (!c->closed && (k == 0 || k == n)) {
            Pt p = chain_point(in, c, k), o = edge_offset(in, c, k == 0 ? 0 : n - 1, off);
            qa[k] = qb[k] = (Pt){ p.x + o.x, p.y + o.y };
        } else if (k < n) {
            joint(in, c, k == 0 ? n - 1 : k - 1, k, off, &qa[k], &qb[k], &bev[k]);
        }
    }
    if (c->closed) {
        qa[n] = qa[0];
        qb[n] = qb[0];
        bev[n] = bev[0];
    }
    for (size_t k = 0; k < n; k++) {
        const DepthLine *src = &in[c->edge[k]];
        Pt p = chain_point(in, c, k), q = chain_point(in, c, k + 1 <= n ? k + 1 : 0);
        if (c->closed && k + 1 == n) q = chain_point(in, c, 0);
        if (add_line(b, p, q, src) != 0) goto oom;
        if (add_line(b, qb[k], qa[k + 1], src) != 0) goto oom;
        if (add_tri(b, p, q, qa[k + 1], src) != 0 || add_tri(b, p, qa[k + 1], qb[k], src) != 0) goto oom;
        if (bev[k + 1] && (k + 1 < n || c->closed)) {
            if (add_line(b, qa[k + 1], qb[k + 1], src) != 0) goto oom;
            if (add_tri(b, q, qb[k + 1], qa[k + 1], src) != 0) goto oom;
        }
    }
    if (!c->closed) {
        if (add_line(b, chain_point(in, c, 0), qa[0], &in[c->edge[0]]) != 0) goto oom;
        if (add_line(b, chain_point(in, c, n), qa[n], &in[c->edge[n - 1]]) != 0) goto oom;
    }
    free(qa);
    free(qb);
    free(bev);
    return 0;
oom:
    free(qa);
    free(qb);
    free(bev);
    return -1;
}

/* Follow unused edges from vertex v until a vertex of degree != 2 (or back
 * to the start).  ends[2*e+side] is the vertex at each end of edge e. */
static void walk(const size_t *ends, const size_t *deg, bool *used, size_t ne, size_t v,
                 Chain *c)
{
    size_t start = v;
    c->n = 0;
    for (;;) {
        size_t e = ne;
        for (size_t i = 0; i < ne; i++) {
            if (!used[i] && (ends[2 * i] == v || ends[2 * i + 1] == v)) {
                e = i;
                break;
            }
        }
        if (e == ne) break;
        used[e] = true;
        bool fwd = ends[2 * e] == v;
        c->edge[c->n] = e;
        c->fwd[c->n] = fwd;
        c->n++;
        v = fwd ? ends[2 * e + 1] : ends[2 * e];
        if (v == start || deg[v] != 2) break;
    }
    c->closed = c->n > 1 && v == start && deg[start] == 2;
}

int depth_build(const DepthLine *in, size_t n, double thickness, bool inward, double height,
                DepthOut *out)
{
    memset(out, 0, sizeof *out);
    Builder b = { .in = in, .out = out, .thickness = thickness, .height = height };
    Pt *verts = malloc(2 * n * sizeof *verts);
    size_t *ends = malloc(2 * n * sizeof *ends), *deg = calloc(2 * n, sizeof *deg);
    bool *used = calloc(n, sizeof *used);
    Chain c = { .edge = malloc(n * sizeof(size_t)), .fwd = malloc(n * sizeof(bool)) };
    if (verts == NULL || ends == NULL || deg == NULL || used == NULL || c.edge == NULL || c.fwd == NULL) goto oom;
    size_t nv = 0;
    for (size_t i = 0; i < n; i++) {
        if (in[i].x1 == in[i].x2 && in[i].y1 == in[i].y2) {
            used[i] = true; /* a point has no direction to thicken */
            continue;
        }
        ends[2 * i] = vertex_of(verts, &nv, (Pt){ in[i].x1, in[i].y1 });
        ends[2 * i + 1] = vertex_of(verts, &nv, (Pt){ in[i].x2, in[i].y2 });
        deg[ends[2 * i]]++;
        deg[ends[2 * i + 1]]++;
    }
    /* open chains start at vertices of degree other than two ... */
    for (size_t v = 0; v < nv; v++) {
        if (deg[v] == 2) continue;
        for (;;) {
            walk(ends, deg, used, n, v, &c);
            if (c.n == 0) break;
            if (thicken(&b, &c, inward) != 0) goto oom;
        }
    }
    /* ... and what remains are loops */
    for (size_t i = 0; i < n; i++) {
        if (used[i]) continue;
        walk(ends, deg, used, n, ends[2 * i], &c);
        if (thicken(&b, &c, inward) != 0) goto oom;
    }
    free(verts);
    free(ends);
    free(deg);
    free(used);
    free(c.edge);
    free(c.fwd);
    return 0;
oom:
    free(verts);
    free(ends);
    free(deg);
    free(used);
    free(c.edge);
    free(c.fwd);
    depth_out_free(out);
    return -1;
}

void depth_out_free(DepthOut *out)
{
    free(out->lines);
    free(out->tris);
    memset(out, 0, sizeof *out);
}
