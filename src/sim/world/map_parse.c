/*
 * map_parse.c - the text line map language (docs/mapformat.md).
 *
 * One statement a line; tokens are separated by blanks, and '#' at the
 * start of a token comments out the rest of the line (so color=#RRGGBB is
 * not a comment).  Each statement is a handler that checks its arguments
 * and calls into the scene (scene.c); the first problem stops the parse
 * with "FILE:LINE: message".  Blocks ({ ... }) are tracked on a stack whose
 * top is the group new geometry goes into.
 */
#include "sim/world/map.h"
#include "sim/world/scene.h"

#include "api/host/infile.h"
#include "api/host/num.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define MAX_TOKENS 512
#define MAX_DEPTH 64

typedef struct Parser {
    Scene sc;
    const char *name;
    int line;
    int includes;         /* nesting depth of include */
    size_t text_used;     /* bytes of map text read so far, includes too (one limit for all) */
    char *err;
    size_t errlen;
    int stack[MAX_DEPTH]; /* open blocks; stack[0] is the top level */
    int open_line[MAX_DEPTH];
    int depth;
    char *tok[MAX_TOKENS];
    int ntok;
} Parser;

static int fail(Parser *p, const char *fmt, ...)
{
    char msg[MAP_ERR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* the message quotes the file's words: a binary file given as a map
     * must not put raw bytes on the user's terminal, so they become \xNN */
    char safe[MAP_ERR_MAX];
    size_t k = 0;
    for (const unsigned char *c = (const unsigned char *)msg; *c && k + 5 < sizeof safe; c++) {
        if (*c >= 0x20 && *c < 0x7f) safe[k++] = (char)*c;
        else k += (size_t)snprintf(safe + k, sizeof safe - k, "\\x%02x", *c);
    }
    safe[k] = '\0';
    snprintf(p->err, p->errlen, "%s:%d: %s", p->name, p->line, safe);
    return -1;
}

/* A number by the one rule (src/api/host/num.h); ranges are the
 * statements' own. */
static bool parse_num(const char *s, double *v)
{
    char msg[160];
    return num_parse(s, NUM_ANY, v, msg, sizeof msg) == 0;
}

/* Positional numeric argument i within r (a move's offset, a centre: a
 * number so far out that adding and taking it away again loses the
 * geometry is refused, not rounded to 0). */
static int arg_range(Parser *p, int i, const char *what, NumRange r, double *v)
{
    char msg[200];
    if (i >= p->ntok) return fail(p, "%s: missing %s", p->tok[0], what);
    if (num_parse(p->tok[i], r, v, msg, sizeof msg) != 0) return fail(p, "%s: %s %s", p->tok[0], what, msg);
    return 0;
}

#define MOVE_RANGE ((NumRange){ -MAP_WORLD_CM, MAP_WORLD_CM, false, false })
#define POINT_RANGE ((NumRange){ -MAP_WORLD_CM, 2 * MAP_WORLD_CM, false, false })

/* Positional numeric argument i (1-based after the keyword). */
static int arg_num(Parser *p, int i, const char *what, double *v)
{
    if (i >= p->ntok) return fail(p, "%s: missing %s", p->tok[0], what);
    if (!parse_num(p->tok[i], v)) return fail(p, "%s: %s '%s' is not a number", p->tok[0], what, p->tok[i]);
    return 0;
}

static double snap(const Parser *p, double v)
{
    double g = p->sc.snap_grid;
    return g > 0 ? round(v / g) * g : v;
}

static int container(const Parser *p) { return p->stack[p->depth]; }

/* ---- options: key=value words after the positional arguments ------------ */

typedef struct Opts {
    int surface;     /* -1: not given */
    double height;   /* NAN: not given */
    bool closed;
    double segments; /* NAN: not given */
} Opts;

/* Parse the words from `first` on.  `allow` lists the accepted keys,
 * e.g. "surface height closed". */
static int parse_opts(Parser *p, int first, const char *allow, Opts *o)
{
    o->surface = -1;
    o->height = NAN;
    o->closed = false;
    o->segments = NAN;
    for (int i = first; i < p->ntok; i++) {
        const char *t = p->tok[i];
        const char *eq = strchr(t, '=');
        size_t klen = eq ? (size_t)(eq - t) : strlen(t);
        char key[32];
        if (klen == 0 || klen >= sizeof key) return fail(p, "%s: unexpected '%s'", p->tok[0], t);
        memcpy(key, t, klen);
        key[klen] = '\0';
        const char *hit = strstr(allow, key);
        bool known = hit && (hit == allow || hit[-1] == ' ') && (hit[klen] == '\0' || hit[klen] == ' ');
        if (!known) return fail(p, "%s: unknown option '%s'", p->tok[0], t);
        const char *val = eq ? eq + 1 : NULL;
        if (strcmp(key, "closed") == 0) {
            if (val) return fail(p, "%s: 'closed' takes no value", p->tok[0]);
            o->closed = true;
            continue;
        }
        if (val == NULL || *val == '\0') return fail(p, "%s: option '%s' needs a value", p->tok[0], key);
        if (strcmp(key, "surface") == 0) {
            o->surface = scene_surface_find(&p->sc, val);
            if (o->surface < 0) return fail(p, "unknown surface '%s'", val);
        } else if (strcmp(key, "height") == 0) {
            if (!parse_num(val, &o->height) || o->height <= 0) return fail(p, "height must be a positive number");
        } else if (strcmp(key, "segments") == 0) {
            if (!parse_num(val, &o->segments) || o->segments < 1 || o->segments > 10000 ||
                o->segments != floor(o->segments))
                return fail(p, "arc: segments must be a whole number 1..10000");
        }
    }
    return 0;
}

static uint16_t opt_surface(const Opts *o) { return (uint16_t)(o->surface < 0 ? 0 : o->surface); }

static double opt_height(const Parser *p, const Opts *o)
{
    return isnan(o->height) ? p->sc.surfaces[opt_surface(o)].height : o->height;
}

static int add_line(Parser *p, int g, double x1, double y1, double x2, double y2, const Opts *o)
{
    if (scene_line(&p->sc, g, x1, y1, x2, y2, opt_surface(o), opt_height(p, o), p->line) != 0)
        return fail(p, "%s", p->sc.why);
    return 0;
}

/* ---- geometry statements -------------------------------------------------- */

static int st_line(Parser *p)
{
    double v[4];
    static const char *what[4] = { "X1", "Y1", "X2", "Y2" };
    for (int i = 0; i < 4; i++) {
        if (arg_num(p, i + 1, what[i], &v[i]) != 0) return -1;
        v[i] = snap(p, v[i]);
    }
    Opts o;
    if (parse_opts(p, 5, "surface height", &o) != 0) return -1;
    return add_line(p, container(p), v[0], v[1], v[2], v[3], &o);
}

static int st_poly(Parser *p)
{
    int n = 1;
    while (n < p->ntok && strchr(p->tok[n], '=') == NULL && strcmp(p->tok[n], "closed") != 0) n++;
    int ncoord = n - 1;
    if (ncoord % 2 != 0) return fail(p, "poly: coordinates must come in X Y pairs");
    int npt = ncoord / 2;
    Opts o;
    if (parse_opts(p, n, "surface height closed", &o) != 0) return -1;
    if (npt < 2) return fail(p, "poly: needs at least two points");
    if (o.closed && npt < 3) return fail(p, "poly: a closed poly needs at least three points");
    double fx = 0, fy = 0, px = 0, py = 0;
    for (int i = 0; i < npt; i++) {
        double x, y;
        if (arg_num(p, 1 + 2 * i, "X", &x) != 0 || arg_num(p, 2 + 2 * i, "Y", &y) != 0) return -1;
        x = snap(p, x);
        y = snap(p, y);
        if (i == 0) {
            fx = x, fy = y;
        } else if (add_line(p, container(p), px, py, x, y, &o) != 0) {
            return -1;
        }
        px = x, py = y;
    }
    return o.closed ? add_line(p, container(p), px, py, fx, fy, &o) : 0;
}

static int st_rect(Parser *p)
{
    double x, y, w, h;
    if (arg_num(p, 1, "X", &x) || arg_num(p, 2, "Y", &y) || arg_num(p, 3, "W", &w) || arg_num(p, 4, "H", &h))
        return -1;
    if (w == 0 || h == 0) return fail(p, "rect: width and height must not be zero");
    Opts o;
    if (parse_opts(p, 5, "surface height", &o) != 0) return -1;
    double x0 = snap(p, x), y0 = snap(p, y), x1 = snap(p, x + w), y1 = snap(p, y + h);
    int g = container(p);
    if (add_line(p, g, x0, y0, x1, y0, &o) || add_line(p, g, x1, y0, x1, y1, &o) ||
        add_line(p, g, x1, y1, x0, y1, &o) || add_line(p, g, x0, y1, x0, y0, &o))
        return -1;
    return 0;
}

static int st_arc(Parser *p)
{
    double cx, cy, r, a0, a1;
    if (arg_num(p, 1, "CX", &cx) || arg_num(p, 2, "CY", &cy) || arg_num(p, 3, "R", &r) ||
        arg_num(p, 4, "A0", &a0) || arg_num(p, 5, "A1", &a1))
        return -1;
    if (r <= 0) return fail(p, "arc: radius must be positive");
    Opts o;
    if (parse_opts(p, 6, "surface height segments", &o) != 0) return -1;
    double sweep = fmod(a1 - a0, 360.0);
    if (sweep <= 0) sweep += 360.0; /* counter-clockwise; equal angles: a circle */
    int n = isnan(o.segments) ? (int)ceil(sweep / 10.0) : (int)o.segments;
    if (n < 1) n = 1;
    cx = snap(p, cx);
    cy = snap(p, cy);
    char err[MAP_ERR_MAX];
    SceneFrame zero = { 0, 0, 0 };
    int g = scene_group_new(&p->sc, "", SCENE_ARC, container(p), zero, p->line, err, sizeof err);
    if (g < 0) return fail(p, "%s", err);
    double px = cx + r * cos(a0 * M_PI / 180), py = cy + r * sin(a0 * M_PI / 180);
    for (int i = 1; i <= n; i++) {
        double a = (a0 + sweep * i / n) * M_PI / 180;
        double x = cx + r * cos(a), y = cy + r * sin(a);
        if (add_line(p, g, px, py, x, y, &o) != 0) return -1;
        px = x, py = y;
    }
    return 0;
}

static int st_tri(Parser *p)
{
    double x[3], y[3];
    for (int i = 0; i < 3; i++) {
        if (arg_num(p, 1 + 2 * i, "X", &x[i]) || arg_num(p, 2 + 2 * i, "Y", &y[i])) return -1;
        x[i] = snap(p, x[i]);
        y[i] = snap(p, y[i]);
    }
    Opts o;
    if (parse_opts(p, 7, "surface height", &o) != 0) return -1;
    if (scene_tri(&p->sc, container(p), x, y, opt_surface(&o), opt_height(p, &o), p->line) != 0)
        return fail(p, "%s", p->sc.why);
    return 0;
}

/* ---- surfaces ------------------------------------------------------------- */

/* "#RRGGBB": exactly six hex digits (strtoul alone would also take a
 * sign or a 0x, and "#-51515" would become a colour no file can hold). */
static bool parse_color(const char *s, uint32_t *c)
{
    if (s[0] != '#' || strlen(s) != 7) return false;
    for (int i = 1; i < 7; i++) {
        if (!isxdigit((unsigned char)s[i])) return false;
    }
    *c = (uint32_t)strtoul(s + 1, NULL, 16);
    return true;
}

static int st_surface(Parser *p)
{
    if (p->ntok < 2) return fail(p, "surface: missing NAME");
    if (strlen(p->tok[1]) >= MAP_NAME_MAX) return fail(p, "surface: name too long");
    if (strchr(p->tok[1], '=') != NULL) return fail(p, "surface: bad name '%s'", p->tok[1]);
    int old = scene_surface_find(&p->sc, p->tok[1]);
    MapSurface s = old >= 0 ? p->sc.surfaces[old] : p->sc.surfaces[0];
    snprintf(s.name, sizeof s.name, "%s", p->tok[1]);
    for (int i = 2; i < p->ntok; i++) {
        const char *t = p->tok[i];
        if (strncmp(t, "ir=", 3) == 0) {
            if (!parse_num(t + 3, &s.ir) || s.ir < 0 || s.ir > 10) return fail(p, "surface: ir must be 0..10");
        } else if (strncmp(t, "sonar=", 6) == 0) {
            if (!parse_num(t + 6, &s.sonar) || s.sonar < 0 || s.sonar > 1) return fail(p, "surface: sonar must be 0..1");
        } else if (strncmp(t, "color=", 6) == 0) {
            if (!parse_color(t + 6, &s.color)) return fail(p, "surface: color must be #RRGGBB");
        } else if (strncmp(t, "height=", 7) == 0) {
            if (!parse_num(t + 7, &s.height) || s.height <= 0) return fail(p, "surface: height must be positive");
        } else {
            return fail(p, "surface: unknown option '%s'", t);
        }
    }
    if (scene_surface_set(&p->sc, &s) < 0) return fail(p, "surface '%s' is already defined", s.name);
    return 0;
}

/* ---- groups, templates, copies, edits -------------------------------------- */

/* "at X Y" and "rotate DEG" words from index i on; returns the index after
 * them.  Other words are an error unless `stop` names them ("as", "{"). */
static int parse_place(Parser *p, int i, SceneFrame *f, bool *has_at, bool *has_rot, const char *stop)
{
    *has_at = *has_rot = false;
    while (i < p->ntok) {
        const char *t = p->tok[i];
        if (strcmp(t, "at") == 0) {
            if (arg_num(p, i + 1, "X", &f->x) != 0 || arg_num(p, i + 2, "Y", &f->y) != 0) return -1;
            *has_at = true;
            i += 3;
        } else if (strcmp(t, "rotate") == 0) {
            if (arg_num(p, i + 1, "DEG", &f->rot) != 0) return -1;
            *has_rot = true;
            i += 2;
        } else if (stop && strstr(stop, t) != NULL) {
            return i;
        } else {
            return fail(p, "%s: unexpected '%s'", p->tok[0], t);
        }
    }
    return i;
}

static int open_block(Parser *p, int g)
{
    if (p->depth + 1 >= MAX_DEPTH) return fail(p, "groups nested too deeply");
    p->stack[++p->depth] = g;
    p->open_line[p->depth] = p->line;
    return 0;
}

static int check_name(Parser *p, const char *name)
{
    if (strlen(name) >= MAP_NAME_MAX) return fail(p, "name too long (at most %d characters)", MAP_NAME_MAX - 1);
    if (strchr(name, '#') || strchr(name, '=') || strcmp(name, "{") == 0)
        return fail(p, "bad name '%s'", name);
    return 0;
}

static int st_define(Parser *p)
{
    if (p->ntok != 3 || strcmp(p->tok[2], "{") != 0) return fail(p, "define: expected 'define NAME {'");
    if (p->depth != 0) return fail(p, "define must be at the top level");
    if (check_name(p, p->tok[1]) != 0) return -1;
    char err[MAP_ERR_MAX];
    SceneFrame zero = { 0, 0, 0 };
    int g = scene_group_new(&p->sc, p->tok[1], SCENE_TEMPLATE, -1, zero, p->line, err, sizeof err);
    if (g < 0) return fail(p, "%s", err);
    return open_block(p, g);
}

static int st_group(Parser *p)
{
    if (p->ntok < 3 || strcmp(p->tok[p->ntok - 1], "{") != 0)
        return fail(p, "group: expected 'group NAME [at X Y] [rotate DEG] {'");
    if (check_name(p, p->tok[1]) != 0) return -1;
    SceneFrame f = { 0, 0, 0 };
    bool at, rot;
    int i = parse_place(p, 2, &f, &at, &rot, "{");
    if (i < 0) return -1;
    if (i != p->ntok - 1) return fail(p, "group: unexpected '%s'", p->tok[i]);
    char err[MAP_ERR_MAX];
    int g = scene_group_new(&p->sc, p->tok[1], SCENE_GROUP, container(p), f, p->line, err, sizeof err);
    if (g < 0) return fail(p, "%s", err);
    return open_block(p, g);
}

static int st_close(Parser *p)
{
    if (p->ntok != 1) return fail(p, "'}' must stand alone");
    if (p->depth == 0) return fail(p, "'}' without an open group");
    p->depth--;
    return 0;
}

static int find_group(Parser *p, int i, int *g)
{
    if (i >= p->ntok) return fail(p, "%s: missing NAME", p->tok[0]);
    *g = scene_group_find(&p->sc, p->tok[i]);
    if (*g < 0) return fail(p, "%s: no group or template called '%s'", p->tok[0], p->tok[i]);
    return 0;
}

static int st_use(Parser *p)
{
    int src;
    if (find_group(p, 1, &src) != 0) return -1;
    const char *as = NULL;
    int i = 2;
    if (i < p->ntok && strcmp(p->tok[i], "as") == 0) {
        if (i + 1 >= p->ntok) return fail(p, "use: 'as' needs a NAME");
        as = p->tok[i + 1];
        if (check_name(p, as) != 0) return -1;
        i += 2;
    }
    const SceneGroup *s = &p->sc.groups[src];
    SceneFrame f = s->kind == SCENE_TEMPLATE ? (SceneFrame){ 0, 0, 0 } : s->frame;
    bool at, rot;
    i = parse_place(p, i, &f, &at, &rot, NULL);
    if (i < 0) return -1;
    char err[MAP_ERR_MAX];
    if (scene_copy(&p->sc, src, as, container(p), &f, p->line, err, sizeof err) != 0) return fail(p, "%s", err);
    return 0;
}

static int st_move(Parser *p)
{
    int g;
    double dx, dy;
    if (find_group(p, 1, &g) || arg_range(p, 2, "DX", MOVE_RANGE, &dx) || arg_range(p, 3, "DY", MOVE_RANGE, &dy))
        return -1;
    if (p->ntok > 4) return fail(p, "move: unexpected '%s'", p->tok[4]);
    char err[MAP_ERR_MAX];
    return scene_move(&p->sc, g, dx, dy, err, sizeof err) == 0 ? 0 : fail(p, "%s", err);
}

static int st_rotate(Parser *p)
{
    int g;
    double deg, about[2];
    if (find_group(p, 1, &g) || arg_num(p, 2, "DEG", &deg)) return -1;
    bool has_about = false;
    if (p->ntok > 3) {
        if (strcmp(p->tok[3], "about") != 0) return fail(p, "rotate: unexpected '%s'", p->tok[3]);
        if (arg_range(p, 4, "X", POINT_RANGE, &about[0]) || arg_range(p, 5, "Y", POINT_RANGE, &about[1])) return -1;
        if (p->ntok > 6) return fail(p, "rotate: unexpected '%s'", p->tok[6]);
        has_about = true;
    }
    char err[MAP_ERR_MAX];
    if (scene_rotate(&p->sc, g, deg, has_about ? about : NULL, err, sizeof err) != 0) return fail(p, "%s", err);
    return 0;
}

static int st_ungroup(Parser *p)
{
    int g;
    if (find_group(p, 1, &g) != 0) return -1;
    if (p->ntok > 2) return fail(p, "ungroup: unexpected '%s'", p->tok[2]);
    for (int i = 1; i <= p->depth; i++) {
        if (p->stack[i] == g) return fail(p, "ungroup: '%s' is still open", p->tok[1]);
    }
    char err[MAP_ERR_MAX];
    return scene_ungroup(&p->sc, g, err, sizeof err) == 0 ? 0 : fail(p, "%s", err);
}

static int st_delete(Parser *p)
{
    int g;
    if (find_group(p, 1, &g) != 0) return -1;
    if (p->ntok > 2) return fail(p, "delete: unexpected '%s'", p->tok[2]);
    for (int i = 1; i <= p->depth; i++) {
        if (p->stack[i] == g) return fail(p, "delete: '%s' is still open", p->tok[1]);
    }
    char err[MAP_ERR_MAX];
    return scene_delete(&p->sc, g, err, sizeof err) == 0 ? 0 : fail(p, "%s", err);
}

static int st_depth(Parser *p)
{
    int g;
    double t;
    if (find_group(p, 1, &g) || arg_num(p, 2, "T", &t)) return -1;
    if (t <= 0) return fail(p, "depth: thickness must be positive");
    bool inward = false;
    double height = 0;
    for (int i = 3; i < p->ntok; i++) {
        if (strcmp(p->tok[i], "in") == 0) {
            inward = true;
        } else if (strcmp(p->tok[i], "out") == 0) {
            inward = false;
        } else if (strncmp(p->tok[i], "height=", 7) == 0) {
            if (!parse_num(p->tok[i] + 7, &height) || height <= 0) return fail(p, "depth: height must be positive");
        } else {
            return fail(p, "depth: unexpected '%s'", p->tok[i]);
        }
    }
    for (int i = 1; i <= p->depth; i++) {
        if (p->stack[i] == g) return fail(p, "depth: '%s' is still open", p->tok[1]);
    }
    char err[MAP_ERR_MAX];
    if (scene_depth(&p->sc, g, t, inward, height, p->line, err, sizeof err) != 0) return fail(p, "%s", err);
    return 0;
}

static int st_snap(Parser *p)
{
    if (p->ntok == 2 && strcmp(p->tok[1], "off") == 0) {
        p->sc.snap_grid = p->sc.snap_endpoint = 0;
        return 0;
    }
    double v;
    if (p->ntok != 3) return fail(p, "snap: expected 'snap grid S', 'snap endpoint TOL' or 'snap off'");
    if (arg_num(p, 2, "size", &v) != 0) return -1;
    if (v < 0) return fail(p, "snap: size must not be negative");
    if (strcmp(p->tok[1], "grid") == 0) {
        p->sc.snap_grid = v;
    } else if (strcmp(p->tok[1], "endpoint") == 0) {
        p->sc.snap_endpoint = v;
    } else {
        return fail(p, "snap: unknown kind '%s'", p->tok[1]);
    }
    return 0;
}

/* ---- the robot: placement and model ---------------------------------------- */

static int top_level_only(Parser *p)
{
    return p->depth == 0 ? 0 : fail(p, "%s must be at the top level", p->tok[0]);
}

static int st_robot(Parser *p)
{
    double x, y, h;
    if (top_level_only(p) || arg_num(p, 1, "X", &x) || arg_num(p, 2, "Y", &y) || arg_num(p, 3, "HEADING", &h))
        return -1;
    if (p->ntok > 4) return fail(p, "robot: unexpected '%s'", p->tok[4]);
    if (p->sc.has_robot) return fail(p, "robot: the robot is already placed");
    if (!(x >= 0 && x < MAP_WORLD_CM && y >= 0 && y < MAP_WORLD_CM))
        return fail(p, "robot: %g %g lies outside the world [0, %g)", x, y, MAP_WORLD_CM);
    p->sc.has_robot = true;
    p->sc.robot_x = x;
    p->sc.robot_y = y;
    p->sc.robot_heading = h;
    return 0;
}

/* key=number options into fields: keys[i] sets *vals[i] within [lo, hi]. */
typedef struct NumOpt {
    const char *key;
    double *val;
    double lo, hi;
} NumOpt;

static int parse_numopts(Parser *p, int first, const NumOpt *opts, int nopts)
{
    for (int i = first; i < p->ntok; i++) {
        const char *t = p->tok[i];
        const char *eq = strchr(t, '=');
        int k = 0;
        for (; k < nopts; k++) {
            size_t kl = strlen(opts[k].key);
            if (eq && (size_t)(eq - t) == kl && strncmp(t, opts[k].key, kl) == 0) break;
        }
        if (k == nopts) return fail(p, "%s: unknown option '%s'", p->tok[0], t);
        double v;
        if (!parse_num(eq + 1, &v) || v < opts[k].lo || v > opts[k].hi)
            return fail(p, "%s: %s must be a number in %g..%g", p->tok[0], opts[k].key, opts[k].lo, opts[k].hi);
        *opts[k].val = v;
    }
    return 0;
}

static int st_drive(Parser *p)
{
    if (top_level_only(p) != 0) return -1;
    MapDrive *d = &p->sc.model.drive;
    const NumOpt o[] = {
        { "track", &d->track, 1, 500 },      { "tick", &d->tick, 0.01, 100 },
        { "speed", &d->speed_step, 0, 100 }, { "rate", &d->rate_step, 0, 90 },
        { "accel", &d->accel, 1, 10000 },    { "turn", &d->turn_speed, 0.1, 200 },
        { "slip", &d->slip, 0, 0.5 },        { "turnslip", &d->turn_slip, 0, 5 },
        { "timeout", &d->timeout, 0.1, 3600 },
    };
    p->sc.model.present = true;
    return parse_numopts(p, 1, o, (int)(sizeof o / sizeof o[0]));
}

static int st_ir(Parser *p)
{
    static const char *kinds[MAP_IR_KINDS] = { "front", "rfront", "lfront", "left", "right" };
    if (top_level_only(p) != 0) return -1;
    if (p->ntok < 2) return fail(p, "ir: missing NAME (front, rfront, lfront, left or right)");
    int kind = -1;
    for (int k = 0; k < MAP_IR_KINDS; k++) {
        if (strcmp(p->tok[1], kinds[k]) == 0) kind = k;
    }
    if (kind < 0) return fail(p, "ir: unknown sensor '%s' (front, rfront, lfront, left or right)", p->tok[1]);
    MapRobotModel *m = &p->sc.model;
    for (int i = 0; i < m->nir; i++) {
        if (m->ir[i].kind == kind) return fail(p, "ir: sensor '%s' is already defined", p->tok[1]);
    }
    if (m->nir >= MAP_IR_MAX) return fail(p, "ir: too many sensors");
    MapIr ir = { .kind = kind, .min = 10, .max = 120, .period = 35, .width = 1, .noise = 10 };
    if (arg_num(p, 2, "X", &ir.x) || arg_num(p, 3, "Y", &ir.y) || arg_num(p, 4, "DEG", &ir.angle)) return -1;
    const NumOpt o[] = {
        { "min", &ir.min, 0, 1000 }, { "max", &ir.max, 1, 1000 }, { "period", &ir.period, 1, 10000 },
        { "width", &ir.width, 0, 20 }, { "noise", &ir.noise, 0, 1000 },
    };
    if (parse_numopts(p, 5, o, (int)(sizeof o / sizeof o[0])) != 0) return -1;
    if (ir.min >= ir.max) return fail(p, "ir: min must be below max");
    m->ir[m->nir++] = ir;
    m->present = true;
    return 0;
}

static int st_sonar(Parser *p)
{
    if (top_level_only(p) != 0) return -1;
    MapSonar *s = &p->sc.model.sonar;
    if (s->present) return fail(p, "sonar: already defined");
    MapSonar n = { .present = true, .min = 15, .max = 1000, .rate = 10, .step = 3.6, .noise = 1, .critical = 20, .threshold = 0.2 };
    if (arg_num(p, 1, "X", &n.x) || arg_num(p, 2, "Y", &n.y) || arg_num(p, 3, "DEG", &n.angle)) return -1;
    for (int i = 4; i < p->ntok; i++) {
        if (strncmp(p->tok[i], "beam=", 5) == 0) {
            if (strlen(p->tok[i] + 5) >= sizeof n.beam || p->tok[i][5] == '\0') return fail(p, "sonar: bad beam file name");
            snprintf(n.beam, sizeof n.beam, "%s", p->tok[i] + 5);
            p->tok[i][0] = '\0'; /* consumed */
        }
    }
    const NumOpt o[] = {
        { "min", &n.min, 0, 100000 },     { "max", &n.max, 1, 100000 },  { "rate", &n.rate, 0.1, 100 },
        { "step", &n.step, 0.1, 90 },     { "noise", &n.noise, 0, 100 }, { "critical", &n.critical, 0, 90 },
        { "threshold", &n.threshold, 0, 1 },
    };
    /* drop consumed words before the generic option pass */
    int w = 4;
    for (int i = 4; i < p->ntok; i++) {
        if (p->tok[i][0] != '\0') p->tok[w++] = p->tok[i];
    }
    p->ntok = w;
    if (parse_numopts(p, 4, o, (int)(sizeof o / sizeof o[0])) != 0) return -1;
    if (n.min >= n.max) return fail(p, "sonar: min must be below max");
    *s = n;
    p->sc.model.present = true;
    return 0;
}

static int st_bump(Parser *p)
{
    static const struct { const char *name; uint8_t bit; } names[] = {
        { "rightfront", 0x01 }, { "rightback", 0x02 }, { "rearright", 0x04 }, { "rearleft", 0x08 },
        { "leftfront", 0x10 },  { "leftback", 0x20 },  { "frontright", 0x40 }, { "frontleft", 0x80 },
    };
    if (top_level_only(p) != 0) return -1;
    if (p->ntok < 2) return fail(p, "bump: missing NAME");
    MapBump b = { .bit = 0 };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        if (strcmp(p->tok[1], names[i].name) == 0) b.bit = names[i].bit;
    }
    if (b.bit == 0) return fail(p, "bump: unknown switch '%s' (the names of table 2-2, e.g. frontleft)", p->tok[1]);
    if (arg_num(p, 2, "X1", &b.x1) || arg_num(p, 3, "Y1", &b.y1) || arg_num(p, 4, "X2", &b.x2) ||
        arg_num(p, 5, "Y2", &b.y2))
        return -1;
    if (p->ntok > 6) return fail(p, "bump: unexpected '%s'", p->tok[6]);
    MapRobotModel *m = &p->sc.model;
    for (int i = 0; i < m->nbump; i++) {
        if (m->bump[i].bit == b.bit) return fail(p, "bump: switch '%s' is already defined", p->tok[1]);
    }
    m->bump[m->nbump++] = b;
    m->present = true;
    return 0;
}

static int st_mouse(Parser *p)
{
    if (top_level_only(p) != 0) return -1;
    MapMouse *m = &p->sc.model.mouse;
    if (m->present) return fail(p, "mouse: already defined");
    MapMouse n = { .present = true, .max_speed = 12, .counts_per_cm = 157 };
    if (arg_num(p, 1, "X", &n.x) || arg_num(p, 2, "Y", &n.y)) return -1;
    const NumOpt o[] = { { "maxspeed", &n.max_speed, 0.1, 10000 }, { "cpcm", &n.counts_per_cm, 1, 100000 } };
    if (parse_numopts(p, 3, o, 2) != 0) return -1;
    *m = n;
    p->sc.model.present = true;
    return 0;
}

MapDrive map_drive_default(void)
{
    MapDrive d = {
        .track = 20,
        .tick = 1.2,
        .speed_step = 5,
        .rate_step = 10.0 / 9.0,
        .accel = 60,
        .turn_speed = 15,
        .slip = 0.01,
        .turn_slip = 0.25,
        .timeout = 20,
    };
    return d;
}

/* ---- include ---------------------------------------------------------------- */

static int parse_stream(Parser *p, FILE *f);

/* "include FILE": FILE is relative to the directory of the including file
 * (or the working directory for stdin).  Its statements go into the
 * current block, as if written here. */
static int st_include(Parser *p)
{
    if (p->ntok != 2) return fail(p, "include: expected 'include FILE'");
    if (p->includes >= 8) return fail(p, "include: nested too deeply (a loop?)");
    char path[4096];
    const char *slash = strrchr(p->name, '/');
    if (p->tok[1][0] != '/' && slash != NULL && strcmp(p->name, "-") != 0) {
        snprintf(path, sizeof path, "%.*s/%s", (int)(slash - p->name), p->name, p->tok[1]);
    } else {
        snprintf(path, sizeof path, "%s", p->tok[1]);
    }
    char *text, msg[MAP_ERR_MAX];
    size_t len;
    if (infile_read(path, "include", INFILE_MAP, p->text_used, &text, &len, msg, sizeof msg) != 0)
        return fail(p, "include: %s", msg);
    p->text_used += len;
    FILE *f = len ? fmemopen(text, len, "r") : fmemopen((char[]){ '\n' }, 1, "r");
    if (f == NULL) {
        free(text);
        return fail(p, "include: cannot read '%s'", path);
    }
    const char *name = p->name;
    int line = p->line;
    p->name = path;
    p->line = 0;
    p->includes++;
    int rc = parse_stream(p, f);
    p->includes--;
    fclose(f);
    free(text);
    if (rc != 0) return -1; /* the message names the included file */
    p->name = name;
    p->line = line;
    return 0;
}

/* ---- the statement table and the driver ------------------------------------ */

typedef struct Statement {
    const char *word;
    int (*fn)(Parser *);
} Statement;

static const Statement statements[] = {
    { "surface", st_surface }, { "line", st_line },     { "poly", st_poly },       { "rect", st_rect },
    { "arc", st_arc },         { "tri", st_tri },       { "define", st_define }, { "group", st_group },     { "}", st_close },
    { "use", st_use },         { "move", st_move },     { "rotate", st_rotate },   { "ungroup", st_ungroup },
    { "delete", st_delete },   { "depth", st_depth },   { "snap", st_snap },       { "robot", st_robot },
    { "drive", st_drive },     { "ir", st_ir },         { "sonar", st_sonar },     { "bump", st_bump },
    { "mouse", st_mouse },     { "include", st_include },
};

/* Split a line into tokens in place; braces are words of their own. */
static int tokenize(Parser *p, char *s)
{
    static char braces[2][2] = { "{", "}" };
    p->ntok = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') s++;
        if (*s == '\0' || *s == '#') return 0;
        if (p->ntok >= MAX_TOKENS - 2) return fail(p, "line has too many words");
        if (*s == '{' || *s == '}') {
            p->tok[p->ntok++] = braces[*s++ == '}'];
            continue;
        }
        p->tok[p->ntok++] = s;
        while (*s && *s != ' ' && *s != '\t' && *s != '\r' && *s != '\n' && *s != '{' && *s != '}') s++;
        char end = *s;
        if (end == '\0') return 0;
        *s++ = '\0';
        if (end == '{' || end == '}') p->tok[p->ntok++] = braces[end == '}'];
    }
}

static int run(Parser *p)
{
    if (p->ntok == 0) return 0;
    for (size_t i = 0; i < sizeof statements / sizeof statements[0]; i++) {
        if (strcmp(p->tok[0], statements[i].word) == 0) return statements[i].fn(p);
    }
    return fail(p, "unknown statement '%s'", p->tok[0]);
}

/* A line may hold a whole block: "group a { line 0 0 1 0 }".  It is run as
 * the statements "group a {", "line 0 0 1 0" and "}". */
static int statement(Parser *p, char *text)
{
    if (tokenize(p, text) != 0) return -1;
    char *all[MAX_TOKENS];
    int n = p->ntok;
    memcpy(all, p->tok, (size_t)n * sizeof *all);
    int start = 0;
    for (int i = 0; i <= n; i++) {
        bool open = i < n && strcmp(all[i], "{") == 0;
        bool close = i < n && strcmp(all[i], "}") == 0;
        if (i < n && !open && !close) continue;
        int end = open ? i + 1 : i; /* "{" belongs to its statement */
        if (end > start) {
            p->ntok = end - start;
            memcpy(p->tok, all + start, (size_t)p->ntok * sizeof *all);
            if (run(p) != 0) return -1;
        }
        if (close) {
            p->ntok = 1;
            p->tok[0] = all[i];
            if (run(p) != 0) return -1;
        }
        start = i + 1;
    }
    return 0;
}

static int finish(Parser *p, MapWorld *out)
{
    if (p->depth > 0) {
        p->line = p->open_line[p->depth];
        const SceneGroup *g = &p->sc.groups[p->stack[p->depth]];
        return fail(p, "'%s' is never closed", g->name);
    }
    char err[MAP_ERR_MAX];
    if (scene_flatten(&p->sc, out, err, sizeof err) != 0) return fail(p, "%s", err);
    snprintf(out->source, sizeof out->source, "%s", p->name);
    return 0;
}

static void parser_init(Parser *p, const char *name, char *err, size_t errlen)
{
    memset(p, 0, sizeof *p);
    p->name = name;
    p->err = err;
    p->errlen = errlen;
}

static int parse_stream(Parser *p, FILE *f)
{
    char *buf = NULL;
    size_t cap = 0;
    ssize_t len;
    int rc = 0;
    while (rc == 0 && (len = getline(&buf, &cap, f)) >= 0) {
        p->line++;
        if (strlen(buf) != (size_t)len) {
            rc = fail(p, "line contains a NUL byte");
            break;
        }
        rc = statement(p, buf);
    }
    if (rc == 0 && ferror(f)) rc = fail(p, "read error");
    free(buf);
    return rc;
}

/* The bytes a seekable stream holds (0 if it cannot tell). */
static size_t stream_size(FILE *f)
{
    long at = ftell(f);
    if (at < 0 || fseek(f, 0, SEEK_END) != 0) return 0;
    long end = ftell(f);
    fseek(f, at, SEEK_SET);
    return end > at ? (size_t)(end - at) : 0;
}

int map_parse_files(FILE *const *fs, const char *const *names, size_t n, MapWorld *out, char *err, size_t errlen)
{
    Parser *p = malloc(sizeof *p);
    memset(out, 0, sizeof *out);
    if (p == NULL || n == 0) {
        snprintf(err, errlen, "%s: %s", n ? names[0] : "map", n ? "out of memory" : "no input");
        free(p);
        return -1;
    }
    parser_init(p, names[0], err, errlen);
    int rc = scene_init(&p->sc);
    if (rc != 0) snprintf(err, errlen, "%s: out of memory", names[0]);
    /* one scene for all the files: a later one edits what an earlier one
     * drew; their text and every include's share one limit */
    for (size_t i = 0; i < n; i++) p->text_used += stream_size(fs[i]);
    for (size_t i = 0; rc == 0 && i < n; i++) {
        p->name = names[i];
        p->line = 0;
        rc = parse_stream(p, fs[i]);
    }
    if (rc == 0) rc = finish(p, out);
    if (rc == 0 && n > 1)
        snprintf(out->source, sizeof out->source, "%s + %u more", names[0], (unsigned)(n - 1));
    scene_free(&p->sc);
    free(p);
    return rc;
}

int map_parse_file(FILE *f, const char *name, MapWorld *out, char *err, size_t errlen)
{
    return map_parse_files(&f, &name, 1, out, err, errlen);
}

int map_parse_string(const char *text, const char *name, MapWorld *out, char *err, size_t errlen)
{
    static const char empty[] = "\n";
    size_t len = strlen(text);
    FILE *f = len ? fmemopen((void *)text, len, "r") : fmemopen((void *)empty, 1, "r");
    if (f == NULL) {
        memset(out, 0, sizeof *out);
        snprintf(err, errlen, "%s: cannot read text", name);
        return -1;
    }
    int rc = map_parse_file(f, name, out, err, errlen);
    fclose(f);
    return rc;
}
