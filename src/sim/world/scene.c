/*
 * scene.c - the scene tree of a map: groups as frames, edits, flatten.
 *
 * Groups are rigid frames; a primitive never stores world coordinates, so
 * an edit touches only the frame of the group it names.  Copies are deep
 * (the thesis's copy/paste): a copy owns its own primitives and subgroups
 * and later edits of the original leave it alone.  Nested names are global:
 * the children of a copy "b" of a group "a" are called "b.CHILD" so that
 * edits can address them.  Deletion and ungrouping only mark groups dead;
 * the parent-before-child index order (see scene.h) is never broken.
 */
#include "sim/world/scene.h"

#include "api/host/grow.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)

SceneFrame scene_compose(SceneFrame outer, SceneFrame inner)
{
    SceneFrame r;
    scene_apply(outer, inner.x, inner.y, &r.x, &r.y);
    r.rot = outer.rot + inner.rot;
    return r;
}

SceneFrame scene_inverse(SceneFrame f)
{
    double c = cos(-f.rot * DEG), s = sin(-f.rot * DEG);
    SceneFrame r = { -(c * f.x - s * f.y), -(s * f.x + c * f.y), -f.rot };
    return r;
}

void scene_apply(SceneFrame f, double x, double y, double *ox, double *oy)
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
    MapSurface d = { .name = "default", .ir = 1.0, .sonar = 1.0, .height = 100.0, .color = 0x404040 };
    return d;
}

int scene_init(Scene *s)
{
    memset(s, 0, sizeof *s);
    MapSurface d = default_surface();
    if (grow_to((void **)&s->surfaces, &s->capsurf, 1, sizeof *s->surfaces) != 0) return -1;
    s->surfaces[s->nsurf++] = d;
    s->model.drive = map_drive_default();
    SceneFrame zero = { 0, 0, 0 };
    char err[8];
    return scene_group_new(s, "", SCENE_GROUP, -1, zero, 0, err, sizeof err) == 0 ? 0 : -1;
}

void scene_free(Scene *s)
{
    free(s->groups);
    free(s->items);
    free(s->surfaces);
    memset(s, 0, sizeof *s);
}

int scene_surface_find(const Scene *s, const char *name)
{
    for (size_t i = 0; i < s->nsurf; i++) {
        if (strcmp(s->surfaces[i].name, name) == 0) return (int)i;
    }
    return -1;
}

int scene_surface_set(Scene *s, const MapSurface *surf)
{
    int i = scene_surface_find(s, surf->name);
    if (i == 0 && strcmp(surf->name, "default") == 0) {
        s->surfaces[0] = *surf; /* redefining the default is allowed */
        return 0;
    }
    if (i >= 0) return -1;
    if (s->nsurf >= UINT16_MAX) return -1;
    if (grow_to((void **)&s->surfaces, &s->capsurf, s->nsurf + 1, sizeof *s->surfaces) != 0) return -1;
    s->surfaces[s->nsurf] = *surf;
    return (int)s->nsurf++;
}

int scene_group_find(const Scene *s, const char *name)
{
    if (name[0] == '\0') return -1;
    for (size_t i = s->ngroup; i-- > 0;) {
        if (!s->groups[i].dead && strcmp(s->groups[i].name, name) == 0) return (int)i;
    }
    return -1;
}

int scene_group_new(Scene *s, const char *name, SceneKind kind, int parent, SceneFrame frame, int line,
                 char *err, size_t errlen)
{
    if (name[0] != '\0' && scene_group_find(s, name) >= 0) {
        snprintf(err, errlen, "the name '%s' is already in use", name);
        return -1;
    }
    if (strlen(name) >= MAP_NAME_MAX) {
        snprintf(err, errlen, "name too long (at most %d characters)", MAP_NAME_MAX - 1);
        return -1;
    }
    if (s->ngroup >= UINT16_MAX ||
        grow_to((void **)&s->groups, &s->capgroup, s->ngroup + 1, sizeof *s->groups) != 0) {
        snprintf(err, errlen, "too many groups");
        return -1;
    }
    SceneGroup *g = &s->groups[s->ngroup];
    memset(g, 0, sizeof *g);
    snprintf(g->name, sizeof g->name, "%s", name);
    g->parent = parent;
    g->kind = kind;
    g->frame = frame;
    g->line = line;
    g->last = -1;
    return (int)s->ngroup++;
}

static int push_item(Scene *s, const SceneItem *it)
{
    if (s->nitem >= SCENE_MAX_ITEMS) {
        s->why = "map too large (more than 1000000 lines and triangles)";
        return -1;
    }
    s->why = "out of memory";
    if (grow_to((void **)&s->items, &s->capitem, s->nitem + 1, sizeof *s->items) != 0) return -1;
    SceneItem *n = &s->items[s->nitem];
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
        SceneItem *it = &s->items[i];
        it->prev = s->groups[it->group].last;
        s->groups[it->group].last = (int)i;
    }
}

/* Endpoint snapping: move (x, y) onto the nearest live line endpoint of the
 * same group within the snap tolerance; of equally near ones, the newest
 * (the last end of the newest line).  Only the group's own primitives are
 * searched (its list from SceneGroup.last), so a map with many groups of
 * snapped lines does not take quadratic time over all of them. */
static void snap_endpoint(const Scene *s, int g, double *x, double *y)
{
    double tol = s->snap_endpoint;
    if (tol <= 0) return;
    double best = tol * tol;
    double bx = *x, by = *y;
    bool found = false;
    for (int i = s->groups[g].last; i >= 0; i = s->items[i].prev) {
        const SceneItem *it = &s->items[i];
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

int scene_line(Scene *s, int g, double x1, double y1, double x2, double y2, uint16_t surface,
            double height, int line)
{
    snap_endpoint(s, g, &x1, &y1);
    snap_endpoint(s, g, &x2, &y2);
    SceneItem it = { .tri = false, .x = { x1, x2, 0 }, .y = { y1, y2, 0 }, .height = height, .surface = surface, .group = g, .line = line, .prev = -1 };
    return push_item(s, &it);
}

int scene_tri(Scene *s, int g, const double x[3], const double y[3], uint16_t surface,
           double height, int line)
{
    SceneItem it = { .tri = true, .x = { x[0], x[1], x[2] }, .y = { y[0], y[1], y[2] }, .height = height, .surface = surface, .group = g, .line = line, .prev = -1 };
    return push_item(s, &it);
}

SceneFrame scene_world_frame(const Scene *s, int g)
{
    SceneFrame f = s->groups[g].frame;
    for (int p = s->groups[g].parent; p >= 0; p = s->groups[p].parent) {
        f = scene_compose(s->groups[p].frame, f);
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

int scene_copy(Scene *s, int src, const char *new_name, int parent, const SceneFrame *at, int line,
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
        } while (scene_group_find(s, name) >= 0);
    }
    SceneFrame frame = at ? *at : s->groups[src].frame;
    if (s->groups[src].kind == SCENE_TEMPLATE && at == NULL) frame = (SceneFrame){ 0, 0, 0 };
    size_t first = s->ngroup; /* groups made from here on belong to the copy */
    int top = scene_group_new(s, name, SCENE_GROUP, parent, frame, line, err, errlen);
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
        const SceneGroup *g = &s->groups[i];
        if (g->dead || g->parent < 0 || map[g->parent] < 0) continue;
        char cname[MAP_NAME_MAX];
        if (!child_name(cname, sizeof cname, s->groups[src].name, name, g->name)) {
            snprintf(err, errlen, "the copy's name for '%s' would be too long", g->name);
            free(map);
            return -1;
        }
        SceneKind kind = g->kind == SCENE_TEMPLATE ? SCENE_GROUP : g->kind;
        int c = scene_group_new(s, cname, kind, map[g->parent], g->frame, line, err, errlen);
        if (c < 0) {
            free(map);
            return -1;
        }
        map[i] = c;
    }
    size_t nitems = s->nitem;
    for (size_t i = 0; i < nitems; i++) {
        SceneItem it = s->items[i];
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
    if (s->groups[g].kind == SCENE_TEMPLATE) {
        snprintf(err, errlen, "cannot %s the template '%s' (use a copy of it)", what, s->groups[g].name);
        return -1;
    }
    return 0;
}

int scene_move(Scene *s, int g, double dx, double dy, char *err, size_t errlen)
{
    if (check_editable(s, g, "move", err, errlen) != 0) return -1;
    /* dx, dy are in world directions; the frame lives in its parent's. */
    int p = s->groups[g].parent;
    double lx = dx, ly = dy;
    if (p >= 0) {
        double r = -scene_world_frame(s, p).rot * DEG;
        lx = cos(r) * dx - sin(r) * dy;
        ly = sin(r) * dx + cos(r) * dy;
    }
    s->groups[g].frame.x += lx;
    s->groups[g].frame.y += ly;
    return 0;
}

int scene_rotate(Scene *s, int g, double deg, const double *about_xy, char *err, size_t errlen)
{
    if (check_editable(s, g, "rotate", err, errlen) != 0) return -1;
    SceneFrame world = scene_world_frame(s, g);
    double ax = about_xy ? about_xy[0] : world.x;
    double ay = about_xy ? about_xy[1] : world.y;
    /* R = translate(a) . rotate(deg) . translate(-a), applied on the left */
    SceneFrame to = { ax, ay, deg };
    SceneFrame from = { -ax, -ay, 0 };
    SceneFrame nw = scene_compose(scene_compose(to, from), world);
    int p = s->groups[g].parent;
    s->groups[g].frame = p >= 0 ? scene_compose(scene_inverse(scene_world_frame(s, p)), nw) : nw;
    return 0;
}

int scene_ungroup(Scene *s, int g, char *err, size_t errlen)
{
    SceneGroup *grp = &s->groups[g];
    if (check_editable(s, g, "ungroup", err, errlen) != 0) return -1;
    if (g == 0) {
        snprintf(err, errlen, "cannot ungroup the top level");
        return -1;
    }
    SceneFrame f = grp->frame;
    int p = grp->parent;
    for (size_t i = 0; i < s->nitem; i++) {
        SceneItem *it = &s->items[i];
        if (it->dead || it->group != g) continue;
        for (int k = 0; k < 3; k++) scene_apply(f, it->x[k], it->y[k], &it->x[k], &it->y[k]);
        it->group = p;
    }
    relink(s);
    for (size_t i = (size_t)g + 1; i < s->ngroup; i++) {
        SceneGroup *c = &s->groups[i];
        if (!c->dead && c->parent == g) {
            c->frame = scene_compose(f, c->frame);
            c->parent = p;
        }
    }
    grp->dead = true;
    return 0;
}

int scene_delete(Scene *s, int g, char *err, size_t errlen)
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

int scene_depth(Scene *s, int g, double thickness, bool inward, double height, int line,
             char *err, size_t errlen)
{
    if (check_editable(s, g, "add depth to", err, errlen) != 0) return -1;
    /* Gather every line inside g, in g's frame, and retire the originals. */
    DepthLine *in = NULL;
    size_t n = 0, cap = 0;
    SceneFrame inv = scene_inverse(scene_world_frame(s, g));
    for (size_t i = 0; i < s->nitem; i++) {
        SceneItem *it = &s->items[i];
        if (it->dead || it->tri || !is_inside(s, it->group, g)) continue;
        const SceneGroup *owner = &s->groups[it->group];
        if (owner->dead && it->group != g) continue;
        SceneFrame to_g = scene_compose(inv, scene_world_frame(s, it->group));
        if (grow_to((void **)&in, &cap, n + 1, sizeof *in) != 0) goto oom;
        DepthLine *d = &in[n++];
        scene_apply(to_g, it->x[0], it->y[0], &d->x1, &d->y1);
        scene_apply(to_g, it->x[1], it->y[1], &d->x2, &d->y2);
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
        SceneItem it = { .tri = false, .x = { d->x1, d->x2, 0 }, .y = { d->y1, d->y2, 0 }, .height = d->height, .surface = d->surface, .group = g, .line = line, .prev = -1 };
        if (push_item(s, &it) != 0) goto oom_out;
    }
    for (size_t i = 0; i < out.ntri; i++) {
        const MapTri *t = &out.tris[i];
        if (scene_tri(s, g, t->x, t->y, t->surface, t->height, line) != 0) goto oom_out;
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
    while (g > 0 && (s->groups[g].kind == SCENE_ARC || s->groups[g].name[0] == '\0')) g = s->groups[g].parent;
    return g < 0 ? 0 : g;
}

int scene_flatten(const Scene *s, MapWorld *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    size_t ng = s->ngroup;
    SceneFrame *wf = malloc(ng * sizeof *wf);
    bool *placed = malloc(ng * sizeof *placed);
    int *gindex = malloc(ng * sizeof *gindex);
    if (wf == NULL || placed == NULL || gindex == NULL) goto oom;
    for (size_t i = 0; i < ng; i++) {
        const SceneGroup *g = &s->groups[i];
        int p = g->parent;
        placed[i] = !g->dead && g->kind != SCENE_TEMPLATE && (i == 0 || (p >= 0 && placed[p]));
        wf[i] = (i == 0 || p < 0) ? g->frame : scene_compose(wf[p], g->frame);
        gindex[i] = -1;
    }
    /* group names: index 0 is the top level */
    size_t capg = 0;
    if (grow_to((void **)&out->groups, &capg, 1, sizeof *out->groups) != 0) goto oom;
    out->groups[out->ngroup++][0] = '\0';
    gindex[0] = 0;
    for (size_t i = 1; i < ng; i++) {
        if (!placed[i] || s->groups[i].kind == SCENE_ARC || s->groups[i].name[0] == '\0') continue;
        if (grow_to((void **)&out->groups, &capg, out->ngroup + 1, sizeof *out->groups) != 0) goto oom;
        snprintf(out->groups[out->ngroup], MAP_NAME_MAX, "%s", s->groups[i].name);
        gindex[i] = (int)out->ngroup++;
    }
    size_t capseg = 0, captri = 0;
    for (size_t i = 0; i < s->nitem; i++) {
        const SceneItem *it = &s->items[i];
        if (it->dead || !placed[it->group]) continue;
        SceneFrame f = wf[it->group];
        if (it->tri) {
            if (grow_to((void **)&out->tris, &captri, out->ntri + 1, sizeof *out->tris) != 0) goto oom;
            MapTri *t = &out->tris[out->ntri++];
            for (int k = 0; k < 3; k++) scene_apply(f, it->x[k], it->y[k], &t->x[k], &t->y[k]);
            t->height = it->height;
            t->surface = it->surface;
        } else {
            if (grow_to((void **)&out->segs, &capseg, out->nseg + 1, sizeof *out->segs) != 0) goto oom;
            MapSeg *sg = &out->segs[out->nseg++];
            scene_apply(f, it->x[0], it->y[0], &sg->x1, &sg->y1);
            scene_apply(f, it->x[1], it->y[1], &sg->x2, &sg->y2);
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
