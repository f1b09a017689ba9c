/*
 * map_scene.c - the scene tree of a map: groups as frames, edits, flatten.
 *
 * Groups are rigid frames; a primitive never stores world coordinates, so
 * an edit touches only the frame of the group it names.  Copies are deep
 * (the thesis's copy/paste): a copy owns its own primitives and subgroups
 * and later edits of the original leave it alone.  Nested names are global:
 * the children of a copy "b" of a group "a" are called "b.CHILD" so that
 * edits can address them.  Deletion and ungrouping only mark groups dead;
 * the parent-before-child index order (see map_scene.h) is never broken.
 */
#include "sim/world/map_scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)

static int grow(void **buf, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) return 0;
    size_t ncap = *cap ? *cap : 16;
    while (ncap < need) ncap *= 2;
    void *nb = realloc(*buf, ncap * elem);
    if (nb == NULL) return -1;
    *buf = nb;
    *cap = ncap;
    return 0;
}

ScFrame sc_compose(ScFrame outer, ScFrame inner)
{
    ScFrame r;
    sc_apply(outer, inner.x, inner.y, &r.x, &r.y);
    r.rot = outer.rot + inner.rot;
    return r;
}

ScFrame sc_inverse(ScFrame f)
{
    double c = cos(-f.rot * DEG), s = sin(-f.rot * DEG);
    ScFrame r = { -(c * f.x - s * f.y), -(s * f.x + c * f.y), -f.rot };
    return r;
}

void sc_apply(ScFrame f, double x, double y, double *ox, double *oy)
{
    if (f.rot == 0.0) {
        *ox = f.x + x;
        *oy = f.y + y;
        return;
    }
    double c = cos(f.rot * DEG), s = sin(f.rot * DEG);
    *ox = f.x + c * x - s * y;
    *oy = f.y + s * x + c * y;
}

static MapSurface default_surface(void)
{
    MapSurface d = { "default", 1.0, 1.0, 100.0, 0x404040 };
    return d;
}

int sc_init(Scene *s)
{
    memset(s, 0, sizeof *s);
    MapSurface d = default_surface();
    if (grow((void **)&s->surfaces, &s->capsurf, 1, sizeof *s->surfaces) != 0) return -1;
    s->surfaces[s->nsurf++] = d;
    s->model.drive = map_drive_default();
    ScFrame zero = { 0, 0, 0 };
    char err[8];
    return sc_group_new(s, "", SC_GROUP, -1, zero, 0, err, sizeof err) == 0 ? 0 : -1;
}

void sc_free(Scene *s)
{
    free(s->groups);
    free(s->items);
    free(s->surfaces);
    memset(s, 0, sizeof *s);
}

int sc_surface_find(const Scene *s, const char *name)
{
    for (size_t i = 0; i < s->nsurf; i++) {
        if (strcmp(s->surfaces[i].name, name) == 0) return (int)i;
    }
    return -1;
}

int sc_surface_set(Scene *s, const MapSurface *surf)
{
    int i = sc_surface_find(s, surf->name);
    if (i == 0 && strcmp(surf->name, "default") == 0) {
        s->surfaces[0] = *surf; /* redefining the default is allowed */
        return 0;
    }
    if (i >= 0) return -1;
    if (s->nsurf >= UINT16_MAX) return -1;
    if (grow((void **)&s->surfaces, &s->capsurf, s->nsurf + 1, sizeof *s->surfaces) != 0) return -1;
    s->surfaces[s->nsurf] = *surf;
    return (int)s->nsurf++;
}

int sc_group_find(const Scene *s, const char *name)
{
    if (name[0] == '\0') return -1;
    for (size_t i = s->ngroup; i-- > 0;) {
        if (!s->groups[i].dead && strcmp(s->groups[i].name, name) == 0) return (int)i;
    }
    return -1;
}

int sc_group_new(Scene *s, const char *name, ScKind kind, int parent, ScFrame frame, int line,
                 char *err, size_t errlen)
{
    if (name[0] != '\0' && sc_group_find(s, name) >= 0) {
        snprintf(err, errlen, "the name '%s' is already in use", name);
        return -1;
    }
    if (strlen(name) >= MAP_NAME_MAX) {
        snprintf(err, errlen, "name too long (at most %d characters)", MAP_NAME_MAX - 1);
        return -1;
    }
    if (s->ngroup >= UINT16_MAX ||
        grow((void **)&s->groups, &s->capgroup, s->ngroup + 1, sizeof *s->groups) != 0) {
        snprintf(err, errlen, "too many groups");
        return -1;
    }
    ScGroup *g = &s->groups[s->ngroup];
    memset(g, 0, sizeof *g);
    snprintf(g->name, sizeof g->name, "%s", name);
    g->parent = parent;
    g->kind = kind;
    g->frame = frame;
    g->line = line;
    g->last = -1;
    return (int)s->ngroup++;
}

static int push_item(Scene *s, const ScItem *it)
{
    if (s->nitem >= SC_MAX_ITEMS) {
        s->why = "map too large (more than 1000000 lines and triangles)";
        return -1;
    }
    s->why = "out of memory";
    if (grow((void **)&s->items, &s->capitem, s->nitem + 1, sizeof *s->items) != 0) return -1;
    ScItem *n = &s->items[s->nitem];
    *n = *it;
    n->prev = s->groups[it->group].last;
    s->groups[it->group].last = (int)s->nitem++;
    return 0;
}

/* Rebuild every group's list of primitives after primitives changed group. */
static void relink(Scene *s)
{
    for (size_t i = 0; i < s->ngroup; i++) s->groups[i].last = -1;
    for (size_t i = 0; i < s->nitem; i++) {
        ScItem *it = &s->items[i];
        it->prev = s->groups[it->group].last;
        s->groups[it->group].last = (int)i;
    }
}

/* Endpoint snapping: move (x, y) onto the nearest live line endpoint of the
 * same group within the snap tolerance; of equally near ones, the newest
 * (the last end of the newest line).  Only the group's own primitives are
 * searched (its list from ScGroup.last), so a map with many groups of
 * snapped lines does not take quadratic time over all of them. */
static void snap_endpoint(const Scene *s, int g, double *x, double *y)
{
    double tol = s->snap_endpoint;
    if (tol <= 0) return;
    double best = tol * tol;
    double bx = *x, by = *y;
    bool found = false;
    for (int i = s->groups[g].last; i >= 0; i = s->items[i].prev) {
        const ScItem *it = &s->items[i];
        if (it->dead || it->tri) continue;
        for (int k = 1; k >= 0; k--) {
            double dx = it->x[k] - *x, dy = it->y[k] - *y;
            double d2 = dx * dx + dy * dy;
            if (d2 < best || (!found && d2 <= best)) {
                found = true;
                best = d2;
                bx = it->x[k];
                by = it->y[k];
            }
        }
    }
    *x = bx;
    *y = by;
}

int sc_line(Scene *s, int g, double x1, double y1, double x2, double y2, uint16_t surface,
            double height, int line)
{
    snap_endpoint(s, g, &x1, &y1);
    snap_endpoint(s, g, &x2, &y2);
    ScItem it = { false, { x1, x2, 0 }, { y1, y2, 0 }, height, surface, g, false, line, -1 };
    return push_item(s, &it);
}

int sc_tri(Scene *s, int g, const double x[3], const double y[3], uint16_t surface,
           double height, int line)
{
    ScItem it = { true, { x[0], x[1], x[2] }, { y[0], y[1], y[2] }, height, surface, g, false, line, -1 };
    return push_item(s, &it);
}

ScFrame sc_world_frame(const Scene *s, int g)
{
    ScFrame f = s->groups[g].frame;
    for (int p = s->groups[g].parent; p >= 0; p = s->groups[p].parent) {
        f = sc_compose(s->groups[p].frame, f);
    }
    return f;
}

static bool is_inside(const Scene *s, int g, int ancestor)
{
    for (; g >= 0; g = s->groups[g].parent) {
        if (g == ancestor) return true;
    }
    return false;
}

/* Name of a copied child: the copy's name, a dot, and the child's own name
 * without the source's prefix. */
static bool child_name(char *out, size_t n, const char *src_root, const char *copy_root,
                       const char *child)
{
    size_t k = strlen(src_root);
    const char *rest = child;
    if (k > 0 && strncmp(child, src_root, k) == 0 && child[k] == '.') rest = child + k + 1;
    out[0] = '\0';
    if (child[0] == '\0') return true;
    size_t a = strlen(copy_root), b = strlen(rest);
    if (a + 1 + b >= n) return false;
    memcpy(out, copy_root, a);
    out[a] = '.';
    memcpy(out + a + 1, rest, b + 1);
    return true;
}

int sc_copy(Scene *s, int src, const char *new_name, int parent, const ScFrame *at, int line,
            char *err, size_t errlen)
{
    if (is_inside(s, parent, src)) {
        snprintf(err, errlen, "cannot copy '%s' into itself", s->groups[src].name);
        return -1;
    }
    char name[MAP_NAME_MAX];
    if (new_name != NULL) {
        snprintf(name, sizeof name, "%s", new_name);
    } else {
        do {
            snprintf(name, sizeof name, "%.40s#%u", s->groups[src].name, ++s->copies);
        } while (sc_group_find(s, name) >= 0);
    }
    ScFrame frame = at ? *at : s->groups[src].frame;
    if (s->groups[src].kind == SC_TEMPLATE && at == NULL) frame = (ScFrame){ 0, 0, 0 };
    size_t first = s->ngroup; /* groups made from here on belong to the copy */
    int top = sc_group_new(s, name, SC_GROUP, parent, frame, line, err, errlen);
    if (top < 0) return -1;
    /* map[i] = index of the copy of source group i, for groups inside src */
    size_t nsrc = first;
    int *map = malloc(nsrc * sizeof *map);
    if (map == NULL) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < nsrc; i++) map[i] = -1;
    map[src] = top;
    for (size_t i = (size_t)src + 1; i < nsrc; i++) {
        const ScGroup *g = &s->groups[i];
        if (g->dead || g->parent < 0 || map[g->parent] < 0) continue;
        char cname[MAP_NAME_MAX];
        if (!child_name(cname, sizeof cname, s->groups[src].name, name, g->name)) {
            snprintf(err, errlen, "the copy's name for '%s' would be too long", g->name);
            free(map);
            return -1;
        }
        ScKind kind = g->kind == SC_TEMPLATE ? SC_GROUP : g->kind;
        int c = sc_group_new(s, cname, kind, map[g->parent], g->frame, line, err, errlen);
        if (c < 0) {
            free(map);
            return -1;
        }
        map[i] = c;
    }
    size_t nitems = s->nitem;
    for (size_t i = 0; i < nitems; i++) {
        ScItem it = s->items[i];
        if (it.dead || it.group >= (int)nsrc || map[it.group] < 0) continue;
        it.group = map[it.group];
        if (push_item(s, &it) != 0) {
            free(map);
            snprintf(err, errlen, "%s", s->why);
            return -1;
        }
    }
    free(map);
    return 0;
}

static int check_editable(const Scene *s, int g, const char *what, char *err, size_t errlen)
{
    if (s->groups[g].kind == SC_TEMPLATE) {
        snprintf(err, errlen, "cannot %s the template '%s' (use a copy of it)", what, s->groups[g].name);
        return -1;
    }
    return 0;
}

int sc_move(Scene *s, int g, double dx, double dy, char *err, size_t errlen)
{
    if (check_editable(s, g, "move", err, errlen) != 0) return -1;
    /* dx, dy are in world directions; the frame lives in its parent's. */
    int p = s->groups[g].parent;
    double lx = dx, ly = dy;
    if (p >= 0) {
        double r = -sc_world_frame(s, p).rot * DEG;
        lx = cos(r) * dx - sin(r) * dy;
        ly = sin(r) * dx + cos(r) * dy;
    }
    s->groups[g].frame.x += lx;
    s->groups[g].frame.y += ly;
    return 0;
}

int sc_rotate(Scene *s, int g, double deg, const double *about_xy, char *err, size_t errlen)
{
    if (check_editable(s, g, "rotate", err, errlen) != 0) return -1;
    ScFrame world = sc_world_frame(s, g);
    double ax = about_xy ? about_xy[0] : world.x;
    double ay = about_xy ? about_xy[1] : world.y;
    /* R = translate(a) . rotate(deg) . translate(-a), applied on the left */
    ScFrame to = { ax, ay, deg };
    ScFrame from = { -ax, -ay, 0 };
    ScFrame nw = sc_compose(sc_compose(to, from), world);
    int p = s->groups[g].parent;
    s->groups[g].frame = p >= 0 ? sc_compose(sc_inverse(sc_world_frame(s, p)), nw) : nw;
    return 0;
}

int sc_ungroup(Scene *s, int g, char *err, size_t errlen)
{
    ScGroup *grp = &s->groups[g];
    if (check_editable(s, g, "ungroup", err, errlen) != 0) return -1;
    if (g == 0) {
        snprintf(err, errlen, "cannot ungroup the top level");
        return -1;
    }
    ScFrame f = grp->frame;
    int p = grp->parent;
    for (size_t i = 0; i < s->nitem; i++) {
        ScItem *it = &s->items[i];
        if (it->dead || it->group != g) continue;
        for (int k = 0; k < 3; k++) sc_apply(f, it->x[k], it->y[k], &it->x[k], &it->y[k]);
        it->group = p;
    }
    relink(s);
    for (size_t i = (size_t)g + 1; i < s->ngroup; i++) {
        ScGroup *c = &s->groups[i];
        if (!c->dead && c->parent == g) {
            c->frame = sc_compose(f, c->frame);
            c->parent = p;
        }
    }
    grp->dead = true;
    return 0;
}

int sc_delete(Scene *s, int g, char *err, size_t errlen)
{
    if (g == 0) {
        snprintf(err, errlen, "cannot delete the top level");
        return -1;
    }
    for (size_t i = (size_t)g; i < s->ngroup; i++) {
        if (is_inside(s, (int)i, g)) s->groups[i].dead = true;
    }
    return 0;
}

int sc_depth(Scene *s, int g, double thickness, bool inward, double height, int line,
             char *err, size_t errlen)
{
    if (check_editable(s, g, "add depth to", err, errlen) != 0) return -1;
    /* Gather every line inside g, in g's frame, and retire the originals. */
    DepthLine *in = NULL;
    size_t n = 0, cap = 0;
    ScFrame inv = sc_inverse(sc_world_frame(s, g));
    for (size_t i = 0; i < s->nitem; i++) {
        ScItem *it = &s->items[i];
        if (it->dead || it->tri || !is_inside(s, it->group, g)) continue;
        const ScGroup *owner = &s->groups[it->group];
        if (owner->dead && it->group != g) continue;
        ScFrame to_g = sc_compose(inv, sc_world_frame(s, it->group));
        if (grow((void **)&in, &cap, n + 1, sizeof *in) != 0) goto oom;
        DepthLine *d = &in[n++];
        sc_apply(to_g, it->x[0], it->y[0], &d->x1, &d->y1);
        sc_apply(to_g, it->x[1], it->y[1], &d->x2, &d->y2);
        d->surface = it->surface;
        d->height = it->height;
        it->dead = true;
    }
    if (n == 0) {
        snprintf(err, errlen, "'%s' has no lines to add depth to", s->groups[g].name);
        free(in);
        return -1;
    }
    for (size_t i = (size_t)g + 1; i < s->ngroup; i++) {
        if (is_inside(s, (int)i, g)) s->groups[i].dead = true;
    }
    DepthOut out;
    if (depth_build(in, n, thickness, inward, height, &out) != 0) goto oom;
    free(in);
    in = NULL;
    for (size_t i = 0; i < out.nline; i++) {
        const DepthLine *d = &out.lines[i];
        ScItem it = { false, { d->x1, d->x2, 0 }, { d->y1, d->y2, 0 }, d->height, d->surface, g, false, line, -1 };
        if (push_item(s, &it) != 0) goto oom_out;
    }
    for (size_t i = 0; i < out.ntri; i++) {
        const MapTri *t = &out.tris[i];
        if (sc_tri(s, g, t->x, t->y, t->surface, t->height, line) != 0) goto oom_out;
    }
    depth_out_free(&out);
    return 0;
oom_out:
    depth_out_free(&out);
    free(in);
    snprintf(err, errlen, "%s", s->why);
    return -1;
oom:
    free(in);
    snprintf(err, errlen, "out of memory");
    return -1;
}

/* The world-group index a segment is reported under: its nearest named,
 * placed ancestor (arcs are anonymous and inseparable). */
static int named_owner(const Scene *s, int g)
{
    while (g > 0 && (s->groups[g].kind == SC_ARC || s->groups[g].name[0] == '\0')) g = s->groups[g].parent;
    return g < 0 ? 0 : g;
}

int sc_flatten(const Scene *s, MapWorld *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    size_t ng = s->ngroup;
    ScFrame *wf = malloc(ng * sizeof *wf);
    bool *placed = malloc(ng * sizeof *placed);
    int *gindex = malloc(ng * sizeof *gindex);
    if (wf == NULL || placed == NULL || gindex == NULL) goto oom;
    for (size_t i = 0; i < ng; i++) {
        const ScGroup *g = &s->groups[i];
        int p = g->parent;
        placed[i] = !g->dead && g->kind != SC_TEMPLATE && (i == 0 || (p >= 0 && placed[p]));
        wf[i] = (i == 0 || p < 0) ? g->frame : sc_compose(wf[p], g->frame);
        gindex[i] = -1;
    }
    /* group names: index 0 is the top level */
    size_t capg = 0;
    if (grow((void **)&out->groups, &capg, 1, sizeof *out->groups) != 0) goto oom;
    out->groups[out->ngroup++][0] = '\0';
    gindex[0] = 0;
    for (size_t i = 1; i < ng; i++) {
        if (!placed[i] || s->groups[i].kind == SC_ARC || s->groups[i].name[0] == '\0') continue;
        if (grow((void **)&out->groups, &capg, out->ngroup + 1, sizeof *out->groups) != 0) goto oom;
        snprintf(out->groups[out->ngroup], MAP_NAME_MAX, "%s", s->groups[i].name);
        gindex[i] = (int)out->ngroup++;
    }
    size_t capseg = 0, captri = 0;
    for (size_t i = 0; i < s->nitem; i++) {
        const ScItem *it = &s->items[i];
        if (it->dead || !placed[it->group]) continue;
        ScFrame f = wf[it->group];
        if (it->tri) {
            if (grow((void **)&out->tris, &captri, out->ntri + 1, sizeof *out->tris) != 0) goto oom;
            MapTri *t = &out->tris[out->ntri++];
            for (int k = 0; k < 3; k++) sc_apply(f, it->x[k], it->y[k], &t->x[k], &t->y[k]);
            t->height = it->height;
            t->surface = it->surface;
        } else {
            if (grow((void **)&out->segs, &capseg, out->nseg + 1, sizeof *out->segs) != 0) goto oom;
            MapSeg *sg = &out->segs[out->nseg++];
            sc_apply(f, it->x[0], it->y[0], &sg->x1, &sg->y1);
            sc_apply(f, it->x[1], it->y[1], &sg->x2, &sg->y2);
            sg->height = it->height;
            sg->surface = it->surface;
            sg->group = (uint16_t)gindex[named_owner(s, it->group)];
            sg->line = (uint32_t)it->line;
        }
    }
    out->surfaces = malloc((s->nsurf ? s->nsurf : 1) * sizeof *out->surfaces);
    if (out->surfaces == NULL) goto oom;
    memcpy(out->surfaces, s->surfaces, s->nsurf * sizeof *out->surfaces);
    out->nsurf = s->nsurf;
    out->has_robot = s->has_robot;
    out->robot_x = s->robot_x;
    out->robot_y = s->robot_y;
    out->robot_heading = s->robot_heading;
    out->model = s->model;
    free(wf);
    free(placed);
    free(gindex);
    return 0;
oom:
    free(wf);
    free(placed);
    free(gindex);
    map_world_free(out);
    snprintf(err, errlen, "out of memory");
    return -1;
}
