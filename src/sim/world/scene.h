/*
 * scene.h - the editable scene behind a map file (private to src/sim).
 *
 * The parser (map_parse.c) turns statements into calls on a Scene; the
 * scene keeps groups as rigid frames (x, y, rotation) inside their parent's
 * frame, and primitives (lines, roof triangles) in their group's frame, so
 * that moving or rotating a group moves everything in it, copies are deep,
 * and edits later in the file (or piped after it) act on what came before.
 * scene_flatten() resolves the frames into a MapWorld.
 *
 * Invariant: a group's parent always has a smaller index than the group,
 * so frames resolve in one pass in index order.
 */
#ifndef MAP_SCENE_H
#define MAP_SCENE_H

#include "sim/world/map.h"

typedef enum { SCENE_GROUP, SCENE_TEMPLATE, SCENE_ARC } SceneKind;

typedef struct SceneFrame {
    double x, y, rot; /* rot in degrees, counter-clockwise */
} SceneFrame;

typedef struct SceneGroup {
    char name[MAP_NAME_MAX]; /* "" for the top level and arcs */
    int parent;              /* -1 for the top level and templates */
    SceneKind kind;
    SceneFrame frame;           /* in the parent's frame */
    bool dead;               /* deleted or ungrouped */
    int line;                /* where it was made */
    int last;                /* its newest primitive, or -1 (SceneItem.prev links the rest) */
} SceneGroup;

typedef struct SceneItem {
    bool tri;           /* roof triangle, else a line (x[0..1], y[0..1]) */
    double x[3], y[3];  /* in the group's frame */
    double height;
    uint16_t surface;
    int group;
    bool dead;
    int line;
    int prev;           /* the group's primitive made before this one, or -1 */
} SceneItem;

/* At most this many primitives (lines and roof triangles, deleted ones
 * included) in a scene: a few lines of copies can double a scene again and
 * again, and a map must not be able to eat the machine's memory.  The
 * largest worlds in use have about 10^5 segments. */
#define SCENE_MAX_ITEMS 1000000

typedef struct Scene {
    SceneGroup *groups;
    size_t ngroup, capgroup;
    SceneItem *items;
    size_t nitem, capitem;
    MapSurface *surfaces;
    size_t nsurf, capsurf;
    double snap_grid;     /* 0: off */
    double snap_endpoint; /* 0: off */
    bool has_robot;
    double robot_x, robot_y, robot_heading;
    MapRobotModel model;
    unsigned copies;      /* counter for automatic copy names */
    const char *why;      /* why the last primitive could not be added */
} Scene;

int scene_init(Scene *s);
void scene_free(Scene *s);

/* Surfaces.  scene_surface_set adds or (for "default" and only once per
 * name otherwise) defines a surface; returns its index or -1 if taken. */
int scene_surface_find(const Scene *s, const char *name);
int scene_surface_set(Scene *s, const MapSurface *surf);

/* Groups.  Returns the new index, or -1 when the name is already in use
 * (err says so) or memory ran out. */
int scene_group_new(Scene *s, const char *name, SceneKind kind, int parent, SceneFrame frame, int line,
                 char *err, size_t errlen);
/* The live group or template called `name`, or -1. */
int scene_group_find(const Scene *s, const char *name);

/* Primitives in group `g`'s frame.  Grid snapping happens in the parser;
 * endpoint snapping here, against the live lines of the same group.  They
 * return -1 with s->why set when memory or SCENE_MAX_ITEMS runs out. */
int scene_line(Scene *s, int g, double x1, double y1, double x2, double y2, uint16_t surface,
            double height, int line);
int scene_tri(Scene *s, int g, const double x[3], const double y[3], uint16_t surface,
           double height, int line);

/* Edits.  Each returns 0, or -1 with a message (no file:line) in err. */
int scene_copy(Scene *s, int src, const char *new_name, int parent, const SceneFrame *at, int line,
            char *err, size_t errlen);
int scene_move(Scene *s, int g, double dx, double dy, char *err, size_t errlen);
int scene_rotate(Scene *s, int g, double deg, const double *about_xy, char *err, size_t errlen);
int scene_ungroup(Scene *s, int g, char *err, size_t errlen);
int scene_delete(Scene *s, int g, char *err, size_t errlen);
int scene_depth(Scene *s, int g, double thickness, bool inward, double height, int line,
             char *err, size_t errlen);

/* The world frame of group g (composition of its parents' frames). */
SceneFrame scene_world_frame(const Scene *s, int g);

/* Resolve the scene into a flat world.  Returns 0 or -1 (out of memory). */
int scene_flatten(const Scene *s, MapWorld *out, char *err, size_t errlen);

/* Frames as rigid transforms. */
SceneFrame scene_compose(SceneFrame outer, SceneFrame inner);
SceneFrame scene_inverse(SceneFrame f);
void scene_apply(SceneFrame f, double x, double y, double *ox, double *oy);

/* ---- add-depth geometry (depth.c) ------------------------------------ */

typedef struct DepthLine {
    double x1, y1, x2, y2;
    uint16_t surface;
    double height;
} DepthLine;

typedef struct DepthOut {
    DepthLine *lines;
    size_t nline;
    MapTri *tris;
    size_t ntri;
} DepthOut;

/* Thicken the connected chains of `in` by `thickness` towards the inside
 * (closed chains: their interior; open chains: the left of the drawing
 * direction) or the outside, producing wall outlines and roof triangles.
 * `height` <= 0 keeps each line's own height.  Returns 0 or -1 (memory). */
int depth_build(const DepthLine *in, size_t n, double thickness, bool inward, double height,
                DepthOut *out);
void depth_out_free(DepthOut *out);

#endif
