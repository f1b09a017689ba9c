/*
 * mapedit - the map editor's command line: build, inspect, flatten, query,
 * cast rays through and render text line maps and .qt files.
 *
 * Each subcommand is a small function over the world library (src/sim/world/map.h,
 * qt.h, draw.h).  Output meant for shell tools (query, ray) is one record a
 * line with plain numbers; every error is one line on stderr and a non-zero
 * exit (2 for usage, docs/files.md).  Inputs go through the bounded reader
 * and outputs through the one output writer (src/api/host/infile.h,
 * outfile.h): an output that is an input is refused, a file is replaced
 * whole or not at all, and any of SIGINT, SIGTERM or SIGHUP abandons the
 * run leaving no temporary (mapedit has nothing half done worth keeping).
 *
 * mapedit view FILE.map --serve [ADDR:]PORT is the thesis's map editor
 * for any text editor: the live view (src/tools/view) draws the map and
 * draws it again each time FILE or a file it includes is saved (their
 * modification times, sizes and inodes looked at every 250 ms, which also
 * sees an editor that saves by renaming a new file over the old); a parse
 * error is shown on the page with its FILE:LINE over the map as last
 * loaded.  The includes to watch are found by reading the `include` lines
 * of each file, the same relative-to-the-including-file rule the parser
 * follows.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>
#include <sys/stat.h>

#include "api/host/infile.h"
#include "api/host/num.h"
#include "api/host/outfile.h"
#include "sim/draw/draw.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "tools/view/view.h"

static const char usage[] =
    "usage: mapedit build IN... -o OUT.qt [--extent CM] [--depth N]\n"
    "       mapedit info FILE\n"
    "       mapedit flatten IN... [-o OUT]\n"
    "       mapedit query FILE X0 Y0 X1 Y1\n"
    "       mapedit ray FILE X Y DEG [MAX]\n"
    "       mapedit render IN... -o OUT.png|.svg|.pdf [--view X0,Y0,X1,Y1] [--scale PX_PER_M]\n"
    "                      [--grid] [--robot ROBOT.map]\n"
    "       mapedit view FILE.map --serve [ADDR:]PORT [--robot ROBOT.map]\n"
    "                      the live view: the map in a browser, drawn again whenever FILE or\n"
    "                      a file it includes is saved; a parse error shown with its line\n"
    "IN and FILE are .map or .qt files; '-' reads a map from stdin.  Several IN\n"
    "are text maps read in order as one map: a base, then files of edits.\n";

/* A failure: one line; 2 if it was a refusal (an output that is an
 * input, stdin twice), else 1. */
static int die(const char *msg)
{
    fprintf(stderr, "mapedit: %s\n", msg);
    return outfile_refused() ? 2 : 1;
}

/* An input that does not load (it does not parse, is over its limit, or
 * cannot be read): an input error, exit 2. */
static int bad_input(const char *msg)
{
    fprintf(stderr, "mapedit: %s\n", msg);
    return 2;
}

/* A usage error: one line naming the problem (and the argument at fault),
 * so that scripts can show it; the usage itself is behind --help. */
static int bad_arg(const char *msg, const char *arg)
{
    fprintf(stderr, "mapedit: %s%s%s (see mapedit --help)\n", msg, arg ? ": " : "", arg ? arg : "");
    return 2;
}

static int bad_usage(const char *msg) { return bad_arg(msg, NULL); }

/* "WHAT: why the number is refused", as a usage error. */
static int bad_num(const char *what, const char *msg)
{
    char line[300];
    snprintf(line, sizeof line, "%s: %s", what, msg);
    return bad_usage(line);
}

/* An option's or argument's number by the one rule (num.h): 0, or the
 * usage error naming it. */
static int number(const char *what, const char *s, NumRange r, double *v)
{
    char msg[200];
    return num_parse(s, r, v, msg, sizeof msg) == 0 ? 0 : bad_num(what, msg);
}

#define WORLD_COORD ((NumRange){ -MAP_WORLD_CM, 2 * MAP_WORLD_CM, false, false })

/* The inputs of build, flatten and render: one .map or .qt, or several
 * text maps read as one (a base map, then files of edits). */
typedef struct Inputs {
    const char *path[64];
    size_t n;
} Inputs;

/* argv[i] as an input, if it is one; 1 if taken, 0 if not, -1 if too many. */
static int take_input(Inputs *in, const char *arg)
{
    if (arg[0] == '-' && arg[1] != '\0') return 0;
    if (in->n == sizeof in->path / sizeof *in->path) return -1;
    in->path[in->n++] = arg;
    return 1;
}

/* An option that needs a value but is the last argument. */
static bool needs_value(int argc, char **argv, int i, const char *const *opts)
{
    if (i + 1 < argc) return false;
    for (size_t k = 0; opts[k]; k++) {
        if (strcmp(argv[i], opts[k]) == 0) return true;
    }
    return false;
}

static int cmd_build(int argc, char **argv)
{
    static const char *const valued[] = { "-o", "--extent", "--depth", NULL };
    Inputs in = { 0 };
    const char *out = NULL;
    double extent = MAP_WORLD_CM, depth = QT_DEFAULT_DEPTH;
    for (int i = 0; i < argc; i++) {
        if (needs_value(argc, argv, i, valued)) return bad_arg("missing value for", argv[i]);
        if (strcmp(argv[i], "-o") == 0) {
            out = argv[++i];
        } else if (strcmp(argv[i], "--extent") == 0) {
            if (number("--extent", argv[++i], (NumRange){ 1, 1e7, false, false }, &extent) != 0) return 2;
        } else if (strcmp(argv[i], "--depth") == 0) {
            if (number("--depth", argv[++i], (NumRange){ 0, QT_MAX_DEPTH, false, true }, &depth) != 0) return 2;
        } else if (take_input(&in, argv[i]) <= 0) {
            return bad_arg("build: unexpected argument", argv[i]);
        }
    }
    if (in.n == 0 || out == NULL) return bad_usage("build needs IN and -o OUT.qt");
    MapWorld w;
    char err[MAP_ERR_MAX];
    if (map_load_many(in.path, in.n, &w, err, sizeof err) != 0) return bad_input(err);
    Qt *qt = qt_build(&w, extent, (int)depth, err, sizeof err);
    int rc = 0;
    if (qt == NULL || qt_file_save(out, &w, qt, err, sizeof err) != 0) rc = die(err);
    qt_free(qt);
    map_world_free(&w);
    return rc;
}

static int cmd_info(int argc, char **argv)
{
    if (argc != 1) return bad_usage("info needs one FILE");
    MapWorld w;
    Qt *qt = NULL;
    char err[MAP_ERR_MAX], why[MAP_ERR_MAX] = "";
    if (map_load_tree(argv[0], &w, &qt, why, sizeof why) != 0) {
        /* a robot or beam map lives in its own frame, outside the world:
         * describe it without a tree */
        if (strcmp(argv[0], "-") == 0 || map_load(argv[0], &w, err, sizeof err) != 0) return bad_input(why);
    }
    printf("file: %s\n", argv[0]);
    printf("segments: %zu\n", w.nseg);
    for (size_t s = 0; s < w.nsurf; s++) {
        size_t n = 0;
        for (size_t i = 0; i < w.nseg; i++) n += w.segs[i].surface == s;
        printf("  surface %-16s %7zu  (ir=%g sonar=%g)\n", w.surfaces[s].name, n, w.surfaces[s].ir, w.surfaces[s].sonar);
    }
    printf("roof triangles: %zu\n", w.ntri);
    printf("groups: %zu\n", w.ngroup - 1);
    double x0, y0, x1, y1;
    if (map_bounds(&w, &x0, &y0, &x1, &y1)) printf("bounds: %g %g %g %g (%g x %g cm)\n", x0, y0, x1, y1, x1 - x0, y1 - y0);
    if (w.has_robot) printf("robot: %g %g heading %g\n", w.robot_x, w.robot_y, w.robot_heading);
    if (w.model.present) {
        const MapRobotModel *m = &w.model;
        printf("robot model: %d IR, %s, %d bump switches, %s\n", m->nir, m->sonar.present ? "sonar" : "no sonar",
               m->nbump, m->mouse.present ? "mouse" : "no mouse");
    }
    if (qt == NULL) {
        printf("tree: none (%s)\n", why);
        map_world_free(&w);
        return 0;
    }
    QtStats st;
    qt_stats(qt, &st);
    int depth = qt_depth(qt);
    printf("tree: extent %g cm, depth %d, leaf %g cm\n", qt_extent(qt), depth, qt_extent(qt) / (1 << depth));
    printf("  nodes %u (%u holding segments), links %u\n", st.nodes, st.nodes_used, st.links);
    double leaves = pow(4, depth);
    printf("  leaves used %u of %.0f (%.2f%%), leaf links %u, mean %.2f, max %u per used leaf\n", st.leaves_used,
           leaves, 100.0 * st.leaves_used / leaves, st.leaf_links,
           st.leaves_used ? (double)st.leaf_links / st.leaves_used : 0.0, st.max_leaf);
    for (int l = 0; l <= depth; l++) printf("  level %d: %u quadrants used\n", l, st.per_level[l]);
    qt_free(qt);
    map_world_free(&w);
    return 0;
}

static int cmd_flatten(int argc, char **argv)
{
    static const char *const valued[] = { "-o", NULL };
    Inputs in = { 0 };
    const char *out = NULL;
    for (int i = 0; i < argc; i++) {
        if (needs_value(argc, argv, i, valued)) return bad_arg("missing value for", argv[i]);
        if (strcmp(argv[i], "-o") == 0) out = argv[++i];
        else if (take_input(&in, argv[i]) <= 0) return bad_arg("flatten: unexpected argument", argv[i]);
    }
    if (in.n == 0) return bad_usage("flatten needs IN");
    MapWorld w;
    char err[MAP_ERR_MAX];
    if (map_load_many(in.path, in.n, &w, err, sizeof err) != 0) return bad_input(err);
    int rc = 0;
    if (out == NULL) {
        if (map_write_flat(stdout, &w) != 0 || fflush(stdout) != 0) rc = die("cannot write to stdout");
    } else {
        OutFile *o = outfile_open(out, err, sizeof err);
        if (o == NULL) {
            rc = die(err);
        } else if (map_write_flat(outfile_stream(o), &w) != 0) {
            outfile_discard(o);
            fprintf(stderr, "mapedit: %s: cannot write\n", out);
            rc = 1;
        } else if (outfile_close(o, err, sizeof err) != 0) {
            rc = die(err);
        }
    }
    map_world_free(&w);
    return rc;
}

static int load_tree(const char *path, MapWorld *w, Qt **qt)
{
    char err[MAP_ERR_MAX];
    if (map_load_tree(path, w, qt, err, sizeof err) != 0) return bad_input(err);
    return 0;
}

static int cmd_query(int argc, char **argv)
{
    double r[4];
    if (argc != 5) return bad_usage("query needs FILE X0 Y0 X1 Y1");
    static const char *const names[] = { "X0", "Y0", "X1", "Y1" };
    for (int i = 0; i < 4; i++) {
        if (number(names[i], argv[i + 1], WORLD_COORD, &r[i]) != 0) return 2;
    }
    double x0 = fmin(r[0], r[2]), x1 = fmax(r[0], r[2]), y0 = fmin(r[1], r[3]), y1 = fmax(r[1], r[3]);
    MapWorld w;
    Qt *qt;
    if (load_tree(argv[0], &w, &qt) != 0) return 2;
    QtList l = { 0 };
    int rc = 0;
    if (qt_query(qt, x0, y0, x1, y1, &l) != 0) {
        rc = die("out of memory");
    } else {
        char a[40], b[40], c[40], d[40];
        for (size_t i = 0; i < l.n; i++) {
            const MapSeg *s = &w.segs[l.ids[i]];
            printf("%s %s %s %s %s\n", map_format_num(a, 40, s->x1), map_format_num(b, 40, s->y1),
                   map_format_num(c, 40, s->x2), map_format_num(d, 40, s->y2), w.surfaces[s->surface].name);
        }
    }
    qt_list_free(&l);
    qt_free(qt);
    map_world_free(&w);
    return rc;
}

static int cmd_ray(int argc, char **argv)
{
    if (argc != 4 && argc != 5) return bad_usage("ray needs FILE X Y DEG [MAX]");
    double x, y, deg, max = 2 * MAP_WORLD_CM;
    if (number("X", argv[1], WORLD_COORD, &x) != 0 || number("Y", argv[2], WORLD_COORD, &y) != 0 ||
        number("DEG", argv[3], (NumRange){ -3600, 3600, false, false }, &deg) != 0 ||
        (argc == 5 && number("MAX", argv[4], (NumRange){ 0, 4 * MAP_WORLD_CM, false, false }, &max) != 0))
        return 2;
    MapWorld w;
    Qt *qt;
    if (load_tree(argv[0], &w, &qt) != 0) return 2;
    QtHit h;
    double a = deg * M_PI / 180;
    if (qt_ray(qt, x, y, cos(a), sin(a), max, &h)) {
        char t[40];
        printf("%s %s\n", map_format_num(t, 40, round(h.t * 1e6) / 1e6), w.surfaces[w.segs[h.seg].surface].name);
    } else {
        printf("none\n");
    }
    qt_free(qt);
    map_world_free(&w);
    return 0;
}

static int cmd_render(int argc, char **argv)
{
    static const char *const valued[] = { "-o", "--scale", "--view", "--robot", NULL };
    Inputs in = { 0 };
    const char *out = NULL, *robot = NULL;
    double scale = 50;
    bool grid = false, have_view = false;
    DrawView view = { 0 };
    for (int i = 0; i < argc; i++) {
        if (needs_value(argc, argv, i, valued)) return bad_arg("missing value for", argv[i]);
        if (strcmp(argv[i], "-o") == 0) {
            out = argv[++i];
        } else if (strcmp(argv[i], "--scale") == 0) {
            if (number("--scale", argv[++i], (NumRange){ 0.001, 100000, false, false }, &scale) != 0) return 2;
        } else if (strcmp(argv[i], "--view") == 0) {
            const NumRange r[4] = { WORLD_COORD, WORLD_COORD, WORLD_COORD, WORLD_COORD };
            double v[4];
            char msg[200];
            if (num_list(argv[++i], 4, r, v, msg, sizeof msg) != 0) return bad_num("--view", msg);
            view = (DrawView){ v[0], v[1], v[2], v[3], 0 };
            if (!(view.x1 > view.x0) || !(view.y1 > view.y0))
                return bad_usage("--view needs X0,Y0,X1,Y1 with X1 > X0 and Y1 > Y0");
            have_view = true;
        } else if (strcmp(argv[i], "--grid") == 0) {
            grid = true;
        } else if (strcmp(argv[i], "--robot") == 0) {
            robot = argv[++i];
        } else if (take_input(&in, argv[i]) <= 0) {
            return bad_arg("render: unexpected argument", argv[i]);
        }
    }
    if (in.n == 0 || out == NULL) return bad_usage("render needs IN and -o OUT");
    MapWorld w, model = { 0 };
    char err[MAP_ERR_MAX];
    if (map_load_many(in.path, in.n, &w, err, sizeof err) != 0) return bad_input(err);
    if (robot && map_load(robot, &model, err, sizeof err) != 0) {
        map_world_free(&w);
        return bad_input(err);
    }
    if (!have_view) view = draw_view_fit(&w, scale, 50);
    view.scale = scale;
    int rc = 0;
    Draw *d = draw_begin(out, view, err, sizeof err);
    if (d == NULL) {
        rc = die(err);
    } else {
        if (grid) draw_grid(d, 100);
        draw_world(d, &w);
        if (w.has_robot) {
            if (robot) draw_robot(d, &model, w.robot_x, w.robot_y, w.robot_heading, 0xd02020);
            else draw_pose(d, w.robot_x, w.robot_y, w.robot_heading, 0xd02020);
        }
        if (draw_end(d, err, sizeof err) != 0) rc = die(err);
    }
    map_world_free(&w);
    map_world_free(&model);
    return rc;
}

/* ---- view: the map in the live view, reloaded when saved ---------------------------- */

#define WATCH_MAX 64
#define WATCH_MS 250

typedef struct Watched {
    char path[4096];
    bool exists;
    struct timespec mtime;
    off_t size;
    ino_t ino;
} Watched;

typedef struct Watch {
    Watched f[WATCH_MAX];
    size_t n;
} Watch;

static volatile sig_atomic_t view_stop_asked;
static void on_stop(int sig)
{
    (void)sig;
    view_stop_asked = 1;
}

static void watch_add(Watch *w, const char *path);

/* The files a map includes: its `include FILE` statements, FILE relative
 * to the including file's directory (as map_parse.c resolves it). */
static void watch_includes(Watch *w, const char *path)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) return;
    const char *slash = strrchr(path, '/');
    int dirlen = slash ? (int)(slash - path + 1) : 0;
    char line[4096];
    while (fgets(line, sizeof line, f)) {
        char *save = NULL, *prev = NULL;
        for (char *t = strtok_r(line, " \t\r\n{}", &save); t; prev = t, t = strtok_r(NULL, " \t\r\n{}", &save)) {
            if (t[0] == '#') break;
            if (prev && strcmp(prev, "include") == 0) {
                char inc[4096];
                if (t[0] == '/') snprintf(inc, sizeof inc, "%s", t);
                else snprintf(inc, sizeof inc, "%.*s%s", dirlen, path, t);
                watch_add(w, inc);
            }
        }
    }
    fclose(f);
}

static void look_at(Watched *f)
{
    struct stat st;
    f->exists = stat(f->path, &st) == 0;
    f->mtime = f->exists ? st.st_mtim : (struct timespec){ 0, 0 };
    f->size = f->exists ? st.st_size : 0;
    f->ino = f->exists ? st.st_ino : 0;
}

static void watch_add(Watch *w, const char *path)
{
    for (size_t i = 0; i < w->n; i++) {
        if (strcmp(w->f[i].path, path) == 0) return; /* seen (an include loop stops here too) */
    }
    if (w->n == WATCH_MAX) return;
    Watched *f = &w->f[w->n++];
    snprintf(f->path, sizeof f->path, "%s", path);
    look_at(f);
    watch_includes(w, path);
}

/* True if any watched file is not as it was. */
static bool watch_changed(Watch *w)
{
    for (size_t i = 0; i < w->n; i++) {
        Watched now = w->f[i];
        look_at(&now);
        if (now.exists != w->f[i].exists || now.size != w->f[i].size || now.ino != w->f[i].ino ||
            now.mtime.tv_sec != w->f[i].mtime.tv_sec || now.mtime.tv_nsec != w->f[i].mtime.tv_nsec)
            return true;
    }
    return false;
}

/* "FILE:LINE: message" as an error event (the page shows it over the map).
 * FILE is what comes before the first ":DIGITS:" (a path may hold colons). */
static void publish_error(View *v, const char *err)
{
    char file[1024] = "", b[2048];
    long line = 0;
    const char *msg = err;
    for (const char *c = strchr(err, ':'); c; c = strchr(c + 1, ':')) {
        char *end;
        long n = strtol(c + 1, &end, 10);
        if (end == c + 1 || *end != ':' || c[1] < '0' || c[1] > '9' || (size_t)(c - err) >= sizeof file) continue;
        snprintf(file, sizeof file, "%.*s", (int)(c - err), err);
        line = n;
        msg = end + 1 + (end[1] == ' ');
        break;
    }
    FILE *f = fmemopen(b, sizeof b, "w");
    if (f == NULL) return;
    fputs("{\"event\":\"error\",\"file\":\"", f);
    for (const char *p = file; *p; p++) fprintf(f, *p == '"' || *p == '\\' ? "\\%c" : (unsigned char)*p < 0x20 ? "?" : "%c", *p);
    fprintf(f, "\",\"line\":%ld,\"message\":\"", line);
    for (const char *p = msg; *p; p++) fprintf(f, *p == '"' || *p == '\\' ? "\\%c" : (unsigned char)*p < 0x20 ? "?" : "%c", *p);
    fputs("\"}", f);
    long n = ftell(f);
    fclose(f);
    if (n > 0 && (size_t)n < sizeof b) view_event(v, "error", b, (size_t)n);
}

static void publish_map(View *v, const char *path, const MapWorld *model)
{
    MapWorld w;
    char err[MAP_ERR_MAX];
    infile_reset(); /* view writes nothing: the inputs need not be remembered, reload after reload */
    if (map_load(path, &w, err, sizeof err) != 0) {
        publish_error(v, err);
        return;
    }
    char *json = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&json, &len);
    if (f != NULL) {
        fputc('{', f);
        map_json_world(f, &w);
        fputs(",\"model\":", f);
        map_json_model(f, model);
        fputs(",\"beam\":[],\"frame\":null,\"program\":\"mapedit\"}", f);
        if (fclose(f) == 0) view_set_world(v, json, len);
        free(json);
    }
    static const char ok[] = "{\"event\":\"error\",\"message\":null}";
    view_event(v, "error", ok, sizeof ok - 1);
    map_world_free(&w);
}

static int cmd_view(int argc, char **argv)
{
    static const char *const valued[] = { "--serve", "--robot", NULL };
    const char *file = NULL, *serve = NULL, *robot = NULL;
    for (int i = 0; i < argc; i++) {
        if (needs_value(argc, argv, i, valued)) return bad_arg("missing value for", argv[i]);
        if (strcmp(argv[i], "--serve") == 0) serve = argv[++i];
        else if (strcmp(argv[i], "--robot") == 0) robot = argv[++i];
        else if (argv[i][0] != '-' && file == NULL) file = argv[i];
        else return bad_arg("view: unexpected argument", argv[i]);
    }
    if (file == NULL || serve == NULL) return bad_usage("view needs FILE.map and --serve [ADDR:]PORT");
    char err[MAP_ERR_MAX];
    uint32_t addr;
    uint16_t port;
    if (view_parse_listen(serve, &addr, &port, err, sizeof err) != 0) return bad_arg("--serve", err);
    MapWorld model = { 0 };
    if (robot && map_load(robot, &model, err, sizeof err) != 0) return die(err);
    ViewConfig cfg = { .listen = serve, .program = "mapedit" };
    View *v = view_start(&cfg, err, sizeof err);
    if (v == NULL) {
        map_world_free(&model);
        return die(err);
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    static const char hello[] = "{\"event\":\"hello\",\"program\":\"mapedit\",\"replay\":false}";
    view_event(v, "hello", hello, sizeof hello - 1);
    fprintf(stderr, "mapedit: view: %s (watching %s; Ctrl-C ends)\n", view_url(v), file);
    static Watch w;
    w.n = 0;
    watch_add(&w, file);
    publish_map(v, file, &model);
    while (!view_stop_asked) {
        struct timespec t = { 0, WATCH_MS * 1000000L };
        nanosleep(&t, NULL);
        ViewRequest q;
        while (view_take(v, &q)) view_reply(v, q.id, false, "mapedit takes no commands: edit the file");
        if (!watch_changed(&w)) continue;
        w.n = 0; /* the includes may have changed too */
        watch_add(&w, file);
        publish_map(v, file, &model);
    }
    view_stop(v);
    map_world_free(&model);
    return 0;
}

int main(int argc, char **argv)
{
    outfile_signals("mapedit", OUTFILE_SIGINT_ABANDONS);
    if (argc < 2) return bad_usage("missing command");
    const char *c = argv[1];
    int n = argc - 2;
    char **a = argv + 2;
    int rc = -1;
    if (strcmp(c, "build") == 0) rc = cmd_build(n, a);
    else if (strcmp(c, "info") == 0) rc = cmd_info(n, a);
    else if (strcmp(c, "flatten") == 0) rc = cmd_flatten(n, a);
    else if (strcmp(c, "query") == 0) rc = cmd_query(n, a);
    else if (strcmp(c, "ray") == 0) rc = cmd_ray(n, a);
    else if (strcmp(c, "render") == 0) rc = cmd_render(n, a);
    else if (strcmp(c, "view") == 0) rc = cmd_view(n, a);
    if (rc >= 0) {
        /* a full disk or a closed pipe must not pass for success */
        if (fflush(stdout) != 0 || ferror(stdout)) return rc ? rc : die("cannot write to standard output");
        return rc;
    }
    if (strcmp(c, "-h") == 0 || strcmp(c, "--help") == 0 || strcmp(c, "help") == 0) {
        fputs(usage, stdout);
        return 0;
    }
    return bad_arg("unknown command", c);
}
