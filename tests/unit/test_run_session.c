/* Unit tests for botsim's session (src/sim/run/session.c, session_cmd.c) with
 * the topological AI (libai): two runs of maps/loop.map with the same seed
 * write byte-identical event logs and graphs, and reports that differ only
 * in the wall-clock fields; another seed differs; 2D and 3D frames are PNG
 * files cairo reads back at the expected sizes; a script of robot commands
 * (--ai none) moves the robot as the kinematics say, in order, with
 * @SECONDS, wait and idle; a failed run leaves none of its outputs
 * behind (event and radio logs, report, graph, picture), and a path that
 * cannot be written, a picture of unknown type or an AI command without
 * an AI is refused before the run; --realtime paces the settling tail too;
 * running out of memory for the collision cache fails the run; every
 * word of the script language parses, or is refused with its message;
 * each script line goes at the very ms it may; and a run whose quiet
 * milliseconds skip all but the tick writes what one looked at in full
 * every ms writes. */
#include "sim_test.h"

#include <cairo.h>
#include <dirent.h>
#include <sys/stat.h>

#include "ai/ai.h"
#include "sim/run/session.h"


typedef struct Fix {
    char dir[256];
    MapWorld world;
    Qt *tree;
    SimRobot *robot;
} Fix;

static int setup(void **state)
{
    Fix *f = calloc(1, sizeof *f);
    char err[MAP_ERR_MAX] = "";
    snprintf(f->dir, sizeof f->dir, "/tmp/simtest-session.XXXXXX");
    if (mkdtemp(f->dir) == NULL) return -1;
    if (map_load_tree(NAVBOT_MAPS "/loop.map", &f->world, &f->tree, err, sizeof err) != 0) return -1;
    f->robot = sim_robot_load(NAVBOT_MAPS "/robot.map", err, sizeof err);
    if (f->robot == NULL) return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    Fix *f = *state;
    DIR *d = opendir(f->dir);
    struct dirent *e;
    char path[600];
    while (d && (e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        snprintf(path, sizeof path, "%s/%s", f->dir, e->d_name);
        DIR *sub = opendir(path);
        if (sub) { /* a frames directory */
            struct dirent *g;
            char p2[900];
            while ((g = readdir(sub))) {
                if (g->d_name[0] == '.') continue;
                snprintf(p2, sizeof p2, "%s/%s", path, g->d_name);
                unlink(p2);
            }
            closedir(sub);
            rmdir(path);
        } else {
            unlink(path);
        }
    }
    if (d) closedir(d);
    rmdir(f->dir);
    sim_robot_free(f->robot);
    qt_free(f->tree);
    map_world_free(&f->world);
    free(f);
    return 0;
}

static char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (fp == NULL) fail_msg("%s: cannot open", path);
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n + 4096 > cap) buf = realloc(buf, cap = cap ? 2 * cap : 65536);
        size_t k = fread(buf + n, 1, 4096, fp);
        n += k;
        if (k == 0) break;
    }
    fclose(fp);
    buf[n] = '\0';
    *len = n;
    return buf;
}

/* The report without its wall-clock lines. */
static char *report_sans_wall(const char *path)
{
    size_t n;
    char *text = slurp(path, &n), *out = malloc(n + 1), *o = out;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        if (strstr(line, "\"wall_seconds\"") || strstr(line, "\"realtime_factor\"")) continue;
        o += sprintf(o, "%s\n", line);
    }
    free(text);
    return out;
}

typedef struct Run {
    double sim_s;
    uint32_t nodes;
    uint32_t loops;
} Run;

/* One session over loop.map with the AI's default "map right"; writes
 * TAG.log, TAG.graph and TAG.json in the fixture's directory. */
static Run run_loop(Fix *f, uint64_t seed, const char *tag, const char *script, bool use_ai)
{
    char log[512], graph[512], report[512], err[MAP_ERR_MAX] = "";
    snprintf(log, sizeof log, "%s/%s.log", f->dir, tag);
    snprintf(graph, sizeof graph, "%s/%s.graph", f->dir, tag);
    snprintf(report, sizeof report, "%s/%s.json", f->dir, tag);
    SimOptions so = sim_options_default();
    so.seed = seed;
    Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, &so, err, sizeof err);
    assert_non_null(sim);
    SessionOptions o = session_options_default();
    o.ai = use_ai ? &robot_ai : NULL;
    o.log_path = log;
    FILE *sc = script ? fmemopen((void *)script, strlen(script), "r") : NULL;
    Session *s = session_create(sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, sizeof err);
    if (sc) fclose(sc);
    if (s == NULL) fail_msg("%s", err);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    if (session_write_report(s, report, err, sizeof err) != 0) fail_msg("%s", err);
    if (session_write_graph(s, graph, err, sizeof err) != 0) fail_msg("%s", err);
    const SessionResult *r = session_result(s);
    Run out = { r->sim_s, r->nodes[1] + r->nodes[2] + r->nodes[3], r->loops_closed };
    session_free(s);
    sim_free(sim);
    return out;
}

static bool same_file(Fix *f, const char *a, const char *b)
{
    char pa[512], pb[512];
    snprintf(pa, sizeof pa, "%s/%s", f->dir, a);
    snprintf(pb, sizeof pb, "%s/%s", f->dir, b);
    size_t na, nb;
    char *x = slurp(pa, &na), *y = slurp(pb, &nb);
    bool same = na == nb && memcmp(x, y, na) == 0;
    free(x);
    free(y);
    return same;
}

/* The same seed repeats the run exactly; another does not. */
static void test_determinism(void **state)
{
    Fix *f = *state;
    Run a = run_loop(f, 5, "a", NULL, true), b = run_loop(f, 5, "b", NULL, true), c = run_loop(f, 6, "c", NULL, true);
    assert_true(c.nodes > 0);
    /* a real mapping run: the loop closed with a graph of some size */
    assert_int_equal(a.loops, 1);
    assert_true(a.nodes >= 20);
    assert_true(a.sim_s > 100);
    assert_near(a.sim_s, b.sim_s, 0);
    assert_true(same_file(f, "a.log", "b.log"));
    assert_true(same_file(f, "a.graph", "b.graph"));
    char pa[512], pb[512], pc[512];
    snprintf(pa, sizeof pa, "%s/a.json", f->dir);
    snprintf(pb, sizeof pb, "%s/b.json", f->dir);
    snprintf(pc, sizeof pc, "%s/c.json", f->dir);
    char *ra = report_sans_wall(pa), *rb = report_sans_wall(pb), *rc = report_sans_wall(pc);
    assert_string_equal(ra, rb);
    assert_string_not_equal(ra, rc);
    assert_false(same_file(f, "a.log", "c.log"));
    assert_false(same_file(f, "a.graph", "c.graph"));
    /* the report's seed line is the only difference it must have to say */
    assert_non_null(strstr(ra, "\"seed\": 5,"));
    assert_non_null(strstr(rc, "\"seed\": 6,"));
    free(ra);
    free(rb);
    free(rc);
}

/* Frames: frameNNNNN.png every frame_every_ms (from the first tick, on
 * through the settling after the end), the world's bounds plus 50 cm at
 * 40 pixels a metre; with frames_3d also frameNNNNN-3d.png at 800 x 600. */
static void test_frames(void **state)
{
    Fix *f = *state;
    char frames[512], err[MAP_ERR_MAX] = "";
    snprintf(frames, sizeof frames, "%s/frames", f->dir);
    Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, NULL, err, sizeof err);
    assert_non_null(sim);
    SessionOptions o = session_options_default();
    o.ai = &robot_ai;
    o.until_s = 6;
    o.frames_dir = frames;
    o.frame_every_ms = 4000;
    o.frames_3d = true;
    Session *s = session_create(sim, f->robot, &f->world, &o, NULL, "", NULL, 0, NULL, err, sizeof err);
    assert_non_null(s);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    uint32_t end = sim_time_ms(sim);
    session_free(s);
    sim_free(sim);
    /* frames at t = 1, 4001, 8001 ... ms */
    unsigned want = (end - 1) / 4000 + 1;
    assert_true(want >= 3);
    /* the expected 2D size, from the segments themselves */
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (size_t i = 0; i < f->world.nseg; i++) {
        const MapSeg *g = &f->world.segs[i];
        x0 = fmin(x0, fmin(g->x1, g->x2)), x1 = fmax(x1, fmax(g->x1, g->x2));
        y0 = fmin(y0, fmin(g->y1, g->y2)), y1 = fmax(y1, fmax(g->y1, g->y2));
    }
    int w = (int)ceil((x1 - x0 + 100) * 0.4), h = (int)ceil((y1 - y0 + 100) * 0.4);
    unsigned char *first = NULL;
    size_t bytes = 0;
    for (unsigned k = 0; k <= want; k++) {
        char p2[600], p3[600];
        snprintf(p2, sizeof p2, "%s/frame%05u.png", frames, k);
        snprintf(p3, sizeof p3, "%s/frame%05u-3d.png", frames, k);
        if (k == want) { /* and no more than that */
            assert_int_not_equal(access(p2, F_OK), 0);
            assert_int_not_equal(access(p3, F_OK), 0);
            break;
        }
        cairo_surface_t *img = cairo_image_surface_create_from_png(p2);
        if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) fail_msg("%s: %s", p2, cairo_status_to_string(cairo_surface_status(img)));
        assert_int_equal(cairo_image_surface_get_width(img), w);
        assert_int_equal(cairo_image_surface_get_height(img), h);
        cairo_surface_flush(img);
        size_t n = (size_t)cairo_image_surface_get_stride(img) * (size_t)h;
        if (k == 0) {
            first = malloc(n);
            memcpy(first, cairo_image_surface_get_data(img), n);
            bytes = n;
        } else {
            /* the robot moved: the picture changed */
            assert_true(bytes == n && memcmp(first, cairo_image_surface_get_data(img), n) != 0);
        }
        cairo_surface_destroy(img);
        img = cairo_image_surface_create_from_png(p3);
        if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) fail_msg("%s: %s", p3, cairo_status_to_string(cairo_surface_status(img)));
        assert_int_equal(cairo_image_surface_get_width(img), 800);
        assert_int_equal(cairo_image_surface_get_height(img), 600);
        cairo_surface_destroy(img);
    }
    free(first);
}

/* A script of robot commands with no AI: lines follow each other at once
 * unless told to wait (idle, wait) or timed (@SECONDS). */
static void test_robot_script(void **state)
{
    Fix *f = *state;
    char err[MAP_ERR_MAX] = "";
    SimOptions so = sim_options_default();
    so.noise = 0;
    const char *script = "# drive 50 ticks, turn 30 ticks, then a timed beep and the end\n"
                         "forward 5 50\n"
                         "idle\n"
                         "turn 30\n"
                         "idle\n"
                         "wait 1.5\n"
                         "sonar scan\n"
                         "idle\n"
                         "@40 beep 2 100\n"
                         "@41 end\n";
    Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, &so, err, sizeof err);
    SessionOptions o = session_options_default();
    FILE *sc = fmemopen((void *)script, strlen(script), "r");
    Session *s = session_create(sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, sizeof err);
    fclose(sc);
    if (s == NULL) fail_msg("%s", err);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    SimPose p = sim_pose(sim), st = sim_start(sim);
    /* exactly 50 ticks of 1.2 cm east (noise 0: no slip), then 144.2
     * degrees ccw (the scrub is geometry) */
    assert_near(p.x - st.x, 50 * 1.2, 0.03);
    assert_near(p.y, st.y, 1e-9);
    assert_near(p.heading, 2 * 30 * 1.2 / (22 * 1.3) * 180 / M_PI, 0.1);
    assert_int_equal(sim_time_ms(sim), 41000);
    int16_t k[3];
    SNRGet3PointDistance(k);
    assert_int_not_equal(k[1], SNR_NONE);
    session_free(s);
    sim_free(sim);

    /* without idle the next line follows at once: the turn replaces the
     * forward move before it has gone anywhere */
    sim = sim_create(&f->world, f->tree, f->robot, NULL, &so, err, sizeof err);
    const char *rushed = "forward 5 50\nturn 30\nidle\n";
    sc = fmemopen((void *)rushed, strlen(rushed), "r");
    s = session_create(sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, sizeof err);
    fclose(sc);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    assert_near(sim_pose(sim).x, st.x, 1e-9);
    session_free(s);
    sim_free(sim);
}

/* The script's lines in the event log: time (ms) and text of each
 * "command" event, and of each status (text "status N"). */
typedef struct Line {
    uint32_t ms;
    char text[64];
} Line;

static size_t log_lines(const char *path, Line *out, size_t max)
{
    FILE *in = fopen(path, "r");
    assert_non_null(in);
    char buf[4096];
    size_t n = 0;
    while (fgets(buf, sizeof buf, in) && n < max) {
        double t;
        int st;
        const char *text = strstr(buf, "\"text\":\"");
        if (sscanf(buf, "{\"t\":%lf", &t) != 1) continue;
        if (strstr(buf, "\"event\":\"command\"") && text) {
            out[n].ms = (uint32_t)lround(t * 1000);
            snprintf(out[n].text, sizeof out[n].text, "%.*s", (int)strcspn(text + 8, "\""), text + 8);
            n++;
        } else if (strstr(buf, "\"event\":\"status\"") && sscanf(strstr(buf, "\"status\":"), "\"status\":%d", &st) == 1) {
            out[n].ms = (uint32_t)lround(t * 1000);
            snprintf(out[n].text, sizeof out[n].text, "status %d", st);
            n++;
        }
    }
    fclose(in);
    return n;
}

/* Run `script` over loop.map (noise 0) with the AI or none, its event log
 * read back into `lines`; returns their count, and the end's time. */
static size_t script_run(Fix *f, const RobotAi *ai, const char *script, Line *lines, size_t max, uint32_t *end_ms)
{
    char err[MAP_ERR_MAX] = "", path[512];
    snprintf(path, sizeof path, "%s/turns.log", f->dir);
    SimOptions so = sim_options_default();
    so.noise = 0;
    Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, &so, err, sizeof err);
    assert_non_null(sim);
    SessionOptions o = session_options_default();
    o.ai = ai;
    o.log_path = path;
    o.until_s = 60;
    FILE *sc = fmemopen((void *)script, strlen(script), "r");
    Session *s = session_create(sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, sizeof err);
    fclose(sc);
    if (s == NULL) fail_msg("%s", err);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    *end_ms = sim_time_ms(sim);
    session_free(s);
    sim_free(sim);
    return log_lines(path, lines, max);
}

/* Step sim until the robot is idle (as the script's idle sees it). */
static void until_idle(Sim *sim)
{
    while (MVIsBlocking() || SNRIsBlocking()) sim_step(sim);
}

/* Each line at the very ms the script may go on: the script is looked at
 * only when something it waits on can have changed (session.c's
 * script_wake), so a wake missed or a ms late shows here.  Without an
 * AI: the end of a script whose last move has to finish, and a wait after
 * an idle (against the same moves stepped directly).  With the AI: a
 * timed line while a command runs, a wait, the line after a goto when the
 * AI refuses it, and the end after a last wait. */
static void test_script_turns(void **state)
{
    Fix *f = *state;
    Line l[64];
    uint32_t end;
    /* two moves stepped directly, idle at ms moved[i]: an odd and an even
     * count of ms, so that looking every other ms would miss one */
    const int speed[2] = { 5, 3 }, ticks[2] = { 50, 47 };
    char script[128];
    for (int i = 0; i < 2; i++) {
        SimOptions so = sim_options_default();
        so.noise = 0;
        char err[MAP_ERR_MAX] = "";
        Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, &so, err, sizeof err);
        assert_non_null(sim);
        robot_platform_set(sim_platform(sim));
        MVGoFowardT((int8_t)speed[i], (int16_t)ticks[i]);
        until_idle(sim);
        uint32_t moved = sim_time_ms(sim);
        robot_platform_set(NULL);
        sim_free(sim);
        assert_true(moved > 1000);
        assert_int_equal(moved % 2, (uint32_t)i); /* as it is: one odd, one even */
        /* the end (then the settling) when the last move is done; after an
         * idle, a wait from there */
        snprintf(script, sizeof script, "forward %d %d\n", speed[i], ticks[i]);
        script_run(f, NULL, script, l, 64, &end);
        assert_int_equal(end, moved + 3000);
        snprintf(script, sizeof script, "forward %d %d\nidle\nwait 0.003\n", speed[i], ticks[i]);
        script_run(f, NULL, script, l, 64, &end);
        assert_int_equal(end, moved + 3 + 3000);
    }

    size_t n = script_run(f, &robot_ai, "map right\n@2 stop\nwait 0.05\ngoto 999\nstop\nwait 0.1\n", l, 64, &end);
    uint32_t refused = 0;
    const char *want[] = { "map right", "stop", "goto 999", "stop" };
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (strcmp(l[i].text, "status 7") == 0 && refused == 0) refused = l[i].ms;
        if (strncmp(l[i].text, "status", 6) == 0) continue;
        assert_true(k < 4);
        assert_string_equal(l[i].text, want[k]);
        const uint32_t at[] = { 0, 2000, 2050, refused };
        if (l[i].ms != at[k]) fail_msg("'%s' (command %zu) at %u ms, not %u", l[i].text, k + 1, l[i].ms, at[k]);
        k++;
    }
    assert_int_equal(k, 4);
    assert_true(refused > 2050);
    assert_int_equal(end, refused + 100 + 3000);
}

/* A watch that does nothing, every ms. */
static void quiet_event(void *ctx, const char *json, size_t len)
{
    (void)ctx, (void)json, (void)len;
}

static uint32_t quiet_tick(void *ctx, Session *s)
{
    (void)ctx;
    return sim_time_ms(session_sim(s)) + 1;
}

/* The AI mapping loop.map for `until` s, writing TAG.log, .rlog, .json,
 * .graph, .png and frames in TAG-frames, with or without a watch. */
static void quiet_run(Fix *f, const char *tag, bool watched, double until)
{
    char p[6][512], err[MAP_ERR_MAX] = "";
    const char *ext[6] = { "log", "rlog", "json", "graph", "png", "frames" };
    for (int i = 0; i < 6; i++) snprintf(p[i], sizeof p[i], "%s/%s.%s", f->dir, tag, ext[i]);
    SimOptions so = sim_options_default();
    so.seed = 3;
    Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, &so, err, sizeof err);
    assert_non_null(sim);
    const SessionWatch w = { NULL, quiet_event, quiet_tick };
    SessionOptions o = session_options_default();
    o.ai = &robot_ai;
    o.until_s = until;
    o.log_path = p[0];
    o.radio_log = p[1];
    o.report_path = p[2];
    o.graph_path = p[3];
    o.graph_png_path = p[4];
    o.frames_dir = p[5];
    o.frame_every_ms = 7001;
    o.watch = watched ? &w : NULL;
    o.radio_opts[0] = "loss=0.5"; /* retries: the node table fills, and nodes wait in the backlog */
    o.nradio_opts = 1;
    Session *s = session_create(sim, f->robot, &f->world, &o, NULL, "", NULL, 0, NULL, err, sizeof err);
    if (s == NULL) fail_msg("%s", err);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    session_free(s);
    sim_free(sim);
}

/* Most ms one_ms does only the tick (session.c's quiet_from: the AI's,
 * the trail's, the frames', the radio's and the telemetry's next times);
 * with a watch it looks at everything every ms.  Both runs must write
 * the same event log, radio log, graph, picture (the trail), frames and
 * report: a due time missed or late changes some of them. */
static void test_quiet_ms(void **state)
{
    Fix *f = *state;
    quiet_run(f, "quiet", false, 120);
    quiet_run(f, "watched", true, 120);
    const char *ext[5] = { "log", "rlog", "graph", "png", "frames/frame00003.png" };
    for (int i = 0; i < 5; i++) {
        char a[64], b[64];
        snprintf(a, sizeof a, "quiet.%s", ext[i]);
        snprintf(b, sizeof b, "watched.%s", ext[i]);
        if (!same_file(f, a, b)) fail_msg("%s and %s differ", a, b);
    }
    char pa[512], pb[512];
    snprintf(pa, sizeof pa, "%s/quiet.json", f->dir);
    snprintf(pb, sizeof pb, "%s/watched.json", f->dir);
    char *ra = report_sans_wall(pa), *rb = report_sans_wall(pb);
    assert_string_equal(ra, rb);
    free(ra);
    free(rb);
}

/* No temporary of any kind in the fixture's directory. */
static void assert_no_tmp(Fix *f)
{
    DIR *d = opendir(f->dir);
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strstr(e->d_name, "tmp")) fail_msg("left behind: %s", e->d_name);
    }
    closedir(d);
}

/* A session over loop.map writing every output into the fixture's
 * directory as NAME.log, .rlog, .json, .graph and PNG (a .png, unless
 * png_name says otherwise).  Returns session_create's session (NULL with err). */
static Session *outputs_session(Fix *f, Sim **sim, const char *name, const char *png_name, const RobotAi *ai,
                                const char *script, char paths[5][512], char *err, size_t errlen)
{
    snprintf(paths[0], 512, "%s/%s.log", f->dir, name);
    snprintf(paths[1], 512, "%s/%s.rlog", f->dir, name);
    snprintf(paths[2], 512, "%s/%s.json", f->dir, name);
    snprintf(paths[3], 512, "%s/%s.graph", f->dir, name);
    snprintf(paths[4], 512, "%s/%s", f->dir, png_name ? png_name : "g.png");
    *sim = sim_create(&f->world, f->tree, f->robot, NULL, NULL, err, errlen);
    assert_non_null(*sim);
    SessionOptions o = session_options_default();
    o.ai = ai;
    o.log_path = paths[0];
    o.radio_log = paths[1];
    o.report_path = paths[2];
    o.graph_path = paths[3];
    o.graph_png_path = paths[4];
    FILE *sc = fmemopen((void *)script, strlen(script), "r");
    Session *s = session_create(*sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, errlen);
    fclose(sc);
    return s;
}

/* A run that fails part way (a node asked for before there is one) leaves
 * none of its outputs behind, not even a temporary; one that succeeds
 * writes them all. */
static void test_failed_run_leaves_no_log(void **state)
{
    Fix *f = *state;
    char paths[5][512], err[MAP_ERR_MAX] = "";
    Sim *sim;
    Session *s = outputs_session(f, &sim, "failed", NULL, &robot_ai, "beep 1 10\nwait 1\ngoto near 0 0\n", paths, err,
                                 sizeof err);
    assert_non_null(s);
    assert_int_equal(session_run(s, err, sizeof err), -1);
    assert_non_null(strstr(err, "script line 3: no decision node near 0 0 yet"));
    session_free(s);
    sim_free(sim);
    for (int k = 0; k < 5; k++)
        if (access(paths[k], F_OK) == 0) fail_msg("a failed run left %s", paths[k]);
    assert_no_tmp(f);
    /* a run that succeeds writes them all */
    s = outputs_session(f, &sim, "fine", NULL, NULL, "beep 1 10\nwait 1\n", paths, err, sizeof err);
    if (s == NULL) fail_msg("%s", err);
    assert_int_equal(session_run(s, err, sizeof err), 0);
    session_free(s);
    sim_free(sim);
    for (int k = 0; k < 5; k++) {
        size_t n;
        char *text = slurp(paths[k], &n);
        if (n < 16) fail_msg("%s: only %zu bytes", paths[k], n);
        free(text);
    }
    assert_no_tmp(f);
    size_t n;
    char *text = slurp(paths[2], &n);
    assert_non_null(strstr(text, "\"ai\": \"none\""));
    free(text);
    run_loop(f, 1, "ok", "beep 1 10\nend\n", false);
    char ok[512];
    snprintf(ok, sizeof ok, "%s/ok.log", f->dir);
    text = slurp(ok, &n);
    assert_non_null(strstr(text, "\"event\":\"beep\",\"true\":[650.00,1183.00,0.00],\"count\":1,\"ms\":10}"));
    free(text);
}

/* What cannot work is refused by session_create, before the run, and leaves
 * nothing: an output in a directory that does not exist, a picture of an
 * unknown type, an AI command when there is no AI. */
static void test_outputs_checked_first(void **state)
{
    Fix *f = *state;
    char paths[5][512], err[MAP_ERR_MAX] = "";
    Sim *sim;
    Session *s = outputs_session(f, &sim, "early", "nodir/g.png", &robot_ai, "map right\n", paths, err, sizeof err);
    assert_null(s);
    assert_non_null(strstr(err, "nodir/g.png: cannot create"));
    sim_free(sim);
    s = outputs_session(f, &sim, "early", "g.bmp", &robot_ai, "map right\n", paths, err, sizeof err);
    assert_null(s);
    assert_non_null(strstr(err, "g.bmp: unknown picture type"));
    sim_free(sim);
    s = outputs_session(f, &sim, "early", "early.png", NULL, "beep 1 10\nwait 1\nmap right\n", paths, err, sizeof err);
    assert_null(s);
    assert_string_equal(err, "script:3: an AI command, but the run has no AI (--ai none)");
    sim_free(sim);
    for (int k = 0; k < 5; k++)
        if (access(paths[k], F_OK) == 0) fail_msg("a refused run left %s", paths[k]);
    assert_no_tmp(f);
}

/* --realtime paces the settling after the script as well: a run of 0.2 s
 * of script and 3 s of settling, at 20 times real time, takes at least
 * 3.2 / 20 s of wall clock (unpaced, the settling takes milliseconds);
 * and so does a pace set by session_set_realtime. */
static void test_realtime_paces_the_tail(void **state)
{
    Fix *f = *state;
    char err[MAP_ERR_MAX] = "";
    Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, NULL, err, sizeof err);
    SessionOptions o = session_options_default();
    o.realtime = 20;
    const char *script = "wait 0.2\n";
    FILE *sc = fmemopen((void *)script, strlen(script), "r");
    Session *s = session_create(sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, sizeof err);
    fclose(sc);
    if (s == NULL) fail_msg("%s", err);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    const SessionResult *r = session_result(s);
    assert_true(r->sim_s >= 3.2);
    if (r->wall_s < 0.97 * r->sim_s / 20) fail_msg("%.3f s simulated in %.3f s: the tail was not paced", r->sim_s, r->wall_s);
    session_free(s);
    sim_free(sim);
    /* the pace set after the session is made (as the live view does) */
    sim = sim_create(&f->world, f->tree, f->robot, NULL, NULL, err, sizeof err);
    o.realtime = 0;
    sc = fmemopen((void *)script, strlen(script), "r");
    s = session_create(sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, sizeof err);
    fclose(sc);
    if (s == NULL) fail_msg("%s", err);
    session_set_realtime(s, 20);
    if (session_run(s, err, sizeof err) != 0) fail_msg("%s", err);
    r = session_result(s);
    if (r->wall_s < 0.97 * r->sim_s / 20) fail_msg("%.3f s simulated in %.3f s: session_set_realtime did not pace", r->sim_s, r->wall_s);
    session_free(s);
    sim_free(sim);
}

/* Out of memory while gathering the walls near the robot fails the run
 * (it used to leave the cache empty: the body could pass through walls).
 * The tree's candidate query is wrapped (-Wl,--wrap=qt_candidates) to fail
 * from a chosen call on. */
static long qt_calls, qt_fail_from = -1;
int __real_qt_candidates(Qt *qt, double x0, double y0, double x1, double y1, QtList *out);
int __wrap_qt_candidates(Qt *qt, double x0, double y0, double x1, double y1, QtList *out);
int __wrap_qt_candidates(Qt *qt, double x0, double y0, double x1, double y1, QtList *out)
{
    if (qt_fail_from >= 0 && ++qt_calls > qt_fail_from) return -1;
    return __real_qt_candidates(qt, x0, y0, x1, y1, out);
}

static void test_collision_cache_out_of_memory(void **state)
{
    Fix *f = *state;
    char err[MAP_ERR_MAX] = "";
    /* at the start: sim_create fails (its last query is the cache's; the
     * ones before check the start pose) */
    qt_calls = 0;
    qt_fail_from = 1L << 30;
    sim_free(sim_create(&f->world, f->tree, f->robot, NULL, NULL, err, sizeof err));
    assert_true(qt_calls >= 1);
    qt_fail_from = qt_calls - 1;
    qt_calls = 0;
    Sim *sim = sim_create(&f->world, f->tree, f->robot, NULL, NULL, err, sizeof err);
    qt_fail_from = -1;
    assert_null(sim);
    assert_string_equal(err, "out of memory for the collision cache");
    /* part way: the run fails with that message, the robot no further than
     * where the cache was last gathered (30 cm on) */
    sim = sim_create(&f->world, f->tree, f->robot, NULL, NULL, err, sizeof err);
    assert_non_null(sim);
    SessionOptions o = session_options_default();
    const char *script = "forward 5 100\nidle\n";
    FILE *sc = fmemopen((void *)script, strlen(script), "r");
    Session *s = session_create(sim, f->robot, &f->world, &o, sc, "script", NULL, 0, NULL, err, sizeof err);
    fclose(sc);
    assert_non_null(s);
    qt_calls = 0;
    qt_fail_from = 0;
    int rc = session_run(s, err, sizeof err);
    qt_fail_from = -1;
    assert_int_equal(rc, -1);
    assert_string_equal(err, "out of memory for the collision cache");
    SimPose p = sim_pose(sim), st = sim_start(sim);
    assert_true(hypot(p.x - st.x, p.y - st.y) <= 31);
    assert_true(sim_time_ms(sim) < 5000);
    session_free(s);
    sim_free(sim);
}

/* ---- the script language ------------------------------------------------------- */

static SessionCmd parse_ok(const char *line)
{
    SessionCmd c;
    char err[256] = "";
    int rc = session_cmd_parse(line, &c, err, sizeof err);
    if (rc != 1) fail_msg("'%s': %d %s", line, rc, err);
    return c;
}

static void parse_bad(const char *line, const char *want)
{
    SessionCmd c;
    char err[256] = "";
    if (session_cmd_parse(line, &c, err, sizeof err) != -1) fail_msg("'%s' accepted", line);
    if (strstr(err, want) == NULL) fail_msg("'%s': '%s' does not say '%s'", line, err, want);
}

static void test_script_words(void **state)
{
    (void)state;
    SessionCmd c;
    char err[256];
    assert_int_equal(session_cmd_parse("   # only a comment", &c, err, sizeof err), 0);
    assert_int_equal(session_cmd_parse("", &c, err, sizeof err), 0);
    c = parse_ok("go 4 -2");
    assert_int_equal(c.kind, SESSION_GO);
    assert_int_equal(c.a, 4);
    assert_int_equal(c.b, -2);
    assert_true(c.at < 0);
    c = parse_ok("go -9");
    assert_int_equal(c.b, 0);
    c = parse_ok("forward -3 250");
    assert_int_equal(c.kind, SESSION_FORWARD);
    assert_int_equal(c.b, 250);
    c = parse_ok("turn -75 # clockwise");
    assert_int_equal(c.kind, SESSION_TURN);
    assert_int_equal(c.a, -75);
    assert_int_equal(parse_ok("halt").kind, SESSION_HALT);
    assert_int_equal(parse_ok("reset").kind, SESSION_RESET);
    assert_int_equal(parse_ok("idle").kind, SESSION_IDLE);
    assert_int_equal(parse_ok("end").kind, SESSION_END);
    assert_int_equal(parse_ok("sonar forward").a, 0);
    assert_int_equal(parse_ok("sonar scan").a, 1);
    assert_int_equal(parse_ok("sonar reset").a, 2);
    c = parse_ok("beep 3 250");
    assert_int_equal(c.kind, SESSION_BEEP);
    c = parse_ok("wait 2.5");
    assert_near(c.seconds, 2.5, 0);
    c = parse_ok("@12.5 go 1");
    assert_near(c.at, 12.5, 0);
    /* AI commands, and "near X Y" for a node */
    c = parse_ok("map left");
    assert_int_equal(c.kind, SESSION_AI);
    assert_int_equal(c.ai.op, ROBOT_CMD_MAP);
    assert_int_equal(c.ai.side, ROBOT_SIDE_LEFT);
    c = parse_ok("explore near 933 -4.5 east right");
    assert_int_equal(c.ai.op, ROBOT_CMD_EXPLORE);
    assert_true(c.near);
    assert_near(c.x, 933, 0);
    assert_near(c.y, -4.5, 0);
    assert_int_equal(c.ai.dir, ROBOT_DIR_E);
    c = parse_ok("@100 goto near 0 0");
    assert_int_equal(c.ai.op, ROBOT_CMD_GOTO);
    assert_true(c.near && c.at == 100);
    c = parse_ok("goto 17");
    assert_false(c.near);
    assert_int_equal(c.ai.node, 17);
    c = parse_ok("at near 10 20 north");
    assert_int_equal(c.ai.op, ROBOT_CMD_AT);
    assert_int_equal(parse_ok("stop").ai.op, ROBOT_CMD_STOP);
    assert_int_equal(parse_ok("set 3 40").ai.op, ROBOT_CMD_SET);
    /* refusals */
    parse_bad("go 10", "go needs SPEED [ANGLE], each -9..9");
    parse_bad("go 1 2 3", "go needs");
    parse_bad("go 1.5", "go needs");
    parse_bad("forward 5", "forward needs SPEED (-9..9) and TICKS (1..32767)");
    parse_bad("forward 5 0", "forward needs");
    parse_bad("turn", "turn needs TICKS");
    parse_bad("turn 40000", "turn needs TICKS");
    parse_bad("halt now", "halt takes no arguments");
    parse_bad("sonar sideways", "sonar needs forward, scan or reset");
    parse_bad("beep 0 10", "beep needs COUNT (1..100) and MS (1..10000)");
    parse_bad("wait -1", "wait needs SECONDS");
    parse_bad("wait soon", "wait needs SECONDS");
    /* times beyond 10^6 s would overflow the milliseconds' uint32_t */
    parse_bad("wait 1e300", "wait needs SECONDS, 0..1e+06");
    parse_bad("wait 1000000.5", "wait needs SECONDS, 0..1e+06");
    parse_bad("@1e300 go 1", "'@1e300': the time must be @SECONDS, 0..1e+06");
    assert_near(parse_ok("wait 1e6").seconds, 1e6, 0);
    assert_near(parse_ok("@1e6 end").at, 1e6, 0);
    parse_bad("@x go 1", "the time must be @SECONDS");
    parse_bad("@-2 go 1", "the time must be @SECONDS");
    parse_bad("@5", "a time but no command");
    parse_bad("explore near 1 east right", "near needs X Y");
    parse_bad("set near 1 2 5", "near only stands for the node of explore, goto or at");
    parse_bad("frobnicate", "unknown command 'frobnicate' (AI: map, explore, goto, at, stop, set; robot: go, forward, "
                            "turn, halt, reset, sonar, beep, wait, idle, end)");
    char longline[700];
    memset(longline, 'x', sizeof longline - 1);
    longline[sizeof longline - 1] = '\0';
    parse_bad(longline, "line too long");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_determinism),  cmocka_unit_test(test_frames),
        cmocka_unit_test(test_robot_script), cmocka_unit_test(test_failed_run_leaves_no_log),
        cmocka_unit_test(test_script_words), cmocka_unit_test(test_outputs_checked_first),
        cmocka_unit_test(test_realtime_paces_the_tail), cmocka_unit_test(test_collision_cache_out_of_memory),
        cmocka_unit_test(test_script_turns),        cmocka_unit_test(test_quiet_ms),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
