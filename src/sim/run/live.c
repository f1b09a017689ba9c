/*
 * live.c - botsim's side of the live view (live.h says what it does).
 *
 * Everything here runs on the run thread, inside the session's loop; the
 * view's HTTP threads only ever meet it through the view's exchange.  The
 * session calls tick every 10 simulated ms (and at a step's end to the
 * millisecond), a comparison in its loop the other nine: tick looks at
 * the request queue (a relaxed atomic load) and, only while a page
 * watches, reads the wall clock and makes events; a tick event goes out
 * at most every 33 ms of wall time, however fast the run.
 */
#include "sim/run/live.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api/host/num.h"
#include "sim/sim_internal.h"
#include "sim/run/plugin.h"

#define LOOK_EVERY_MS 10      /* simulated ms between ticks: requests and, while watched, looks */
#define TICK_WALL_S (1.0 / 30) /* at most this many tick events a wall second */
#define RT_WINDOW_S 0.5       /* the real-time factor over at least this long */
#define PAUSED_WAIT_MS 250    /* a paused run looks at its queue this often */

struct Live {
    const ViewPlugin *vp; /* the live view, loaded for it (plugin.h) */
    View *view;
    SessionWatch watch;
    const MapWorld *world;
    const SimRobot *robot;
    uint32_t step_ms;
    bool started;
    bool paused;
    bool stepping;
    uint32_t step_end;
    double last_tick_wall;
    double rt, rt_wall;       /* the measured factor, and when it was measured */
    uint32_t rt_ms;
    double pose[3];           /* the reported pose last published */
    bool have_pose;
    char buf[2048];
};

static double wall_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static void publish(Live *lv, const char *key, int n)
{
    if (n > 0 && (size_t)n < sizeof lv->buf) lv->vp->event(lv->view, key, lv->buf, (size_t)n);
}

/* ---- events from the session ---------------------------------------------------- */

/* The value of "name": (a string's bytes without its quotes, or a number)
 * within json[0..len): its first byte and length. */
static const char *field(const char *json, size_t len, const char *name, size_t *n)
{
    size_t k = strlen(name);
    for (size_t i = 0; i + k < len; i++) {
        if (memcmp(json + i, name, k) != 0) continue;
        const char *v = json + i + k, *end = json + len;
        bool quoted = *v == '"';
        if (quoted) v++;
        const char *e = v;
        while (e < end && (quoted ? *e != '"' : *e != ',' && *e != '}')) e++;
        if (e == end) return NULL;
        *n = (size_t)(e - v);
        return v;
    }
    return NULL;
}

/* Every log event into the stream; a node kept under its id and the
 * status under "status", so a page that comes late has the graph. */
static void on_event(void *ctx, const char *json, size_t len)
{
    Live *lv = ctx;
    size_t n = 0, m = 0;
    const char *ev = field(json, len, "\"event\":", &n);
    char key[32];
    const char *k = NULL;
    if (ev && n == 4 && memcmp(ev, "node", 4) == 0) {
        const char *id = field(json, len, "\"id\":", &m);
        if (id && m < 8) snprintf(key, sizeof key, "node:%.*s", (int)m, id), k = key;
    } else if (ev && n == 6 && memcmp(ev, "status", 6) == 0) {
        k = "status";
    }
    lv->vp->event(lv->view, k, json, len);
}

/* ---- what a watching page sees ---------------------------------------------------- */

static int world_json(Live *lv, Session *s, char **out, size_t *len)
{
    FILE *f = open_memstream(out, len);
    if (f == NULL) return -1;
    SimPose fr = session_frame(s);
    fputc('{', f);
    map_json_world(f, lv->world);
    fputs(",\"model\":", f);
    map_json_model(f, sim_robot_map(lv->robot));
    fputs(",\"beam\":[", f);
    for (size_t i = 0; i < lv->robot->nbeam; i++) fprintf(f, "%s%.6g,%.6g", i ? "," : "", lv->robot->beam[2 * i], lv->robot->beam[2 * i + 1]);
    fprintf(f, "],\"frame\":[%.6g,%.6g,%.6g],\"program\":\"botsim\"}", fr.x, fr.y, fr.heading);
    return fclose(f) == 0 ? 0 : -1;
}

static void publish_run(Live *lv, Session *s)
{
    int n = snprintf(lv->buf, sizeof lv->buf,
                     "{\"t\":%.3f,\"event\":\"run\",\"paused\":%s,\"speed\":%g,\"rt\":%.1f,\"loops\":%u}",
                     sim_time_ms(session_sim(s)) / 1000.0, lv->paused ? "true" : "false", session_realtime(s),
                     lv->paused ? 0.0 : lv->rt, session_loops(s));
    publish(lv, "run", n);
}

static int put_pose(char *p, size_t cap, SimPose q)
{
    return snprintf(p, cap, "[%.2f,%.2f,%.2f]", q.x, q.y, q.heading);
}

/* The robot as it is now: true pose, IR rays that hit, the sonar's last
 * ping, the bumps. */
static void publish_tick(Live *lv, Session *s)
{
    const Sim *sim = session_sim(s);
    size_t cap = sizeof lv->buf;
    int n = snprintf(lv->buf, cap, "{\"t\":%.3f,\"event\":\"tick\",\"true\":", sim_time_ms(sim) / 1000.0);
    n += put_pose(lv->buf + n, cap - (size_t)n, sim_pose(sim));
    n += snprintf(lv->buf + n, cap - (size_t)n, ",\"ir\":[");
    for (int k = 0; k < RP_IR_COUNT; k++) {
        double x0, y0, x1, y1;
        bool hit = sim_ir_ray(sim, k, &x0, &y0, &x1, &y1) && sim_ir_value(sim, k) != IR_NONE;
        if (hit) n += snprintf(lv->buf + n, cap - (size_t)n, "%s[%.1f,%.1f,%.1f,%.1f]", k ? "," : "", x0, y0, x1, y1);
        else n += snprintf(lv->buf + n, cap - (size_t)n, "%snull", k ? "," : "");
    }
    double x, y, dir, range;
    if (sim_sonar_last(sim, &x, &y, &dir, &range))
        n += snprintf(lv->buf + n, cap - (size_t)n, "],\"sonar\":[%.1f,%.1f,%.1f,%.1f]", x, y, dir, range);
    else
        n += snprintf(lv->buf + n, cap - (size_t)n, "],\"sonar\":null");
    n += snprintf(lv->buf + n, cap - (size_t)n, ",\"bumps\":%u,\"rt\":%.1f}", sim_bumps(sim), lv->paused ? 0.0 : lv->rt);
    publish(lv, "tick", n);
    double p[3];
    if (session_reported_pose(s, p) && (!lv->have_pose || memcmp(p, lv->pose, sizeof p) != 0)) {
        memcpy(lv->pose, p, sizeof p);
        lv->have_pose = true;
        n = snprintf(lv->buf, cap, "{\"t\":%.3f,\"event\":\"pose\",\"x\":%.1f,\"y\":%.1f,\"heading\":%.1f}",
                     sim_time_ms(sim) / 1000.0, p[0], p[1], p[2]);
        publish(lv, "pose", n);
    }
}

/* Every LOOK_EVERY_MS while watched: the real-time factor, and a tick
 * event if the last one is old enough. */
static void look(Live *lv, Session *s, uint32_t now)
{
    double w = wall_now();
    if (w - lv->rt_wall >= RT_WINDOW_S) {
        if (lv->rt_wall > 0 && now > lv->rt_ms) lv->rt = (now - lv->rt_ms) / 1000.0 / (w - lv->rt_wall);
        lv->rt_wall = w;
        lv->rt_ms = now;
        publish_run(lv, s);
    }
    if (w - lv->last_tick_wall < TICK_WALL_S) return;
    lv->last_tick_wall = w;
    publish_tick(lv, s);
}

/* ---- what the page asks ------------------------------------------------------------- */

static bool control(Live *lv, Session *s, const char *text, char *msg, size_t msglen)
{
    char word[16] = "", arg[64] = "";
    double v = 0;
    uint32_t now = sim_time_ms(session_sim(s));
    int n = sscanf(text, "%15s %63s", word, arg);
    if (strcmp(word, "pause") == 0 && n == 1) {
        lv->paused = true;
        lv->stepping = false;
        snprintf(msg, msglen, "paused at %.3f s", now / 1000.0);
    } else if (strcmp(word, "resume") == 0 && n == 1) {
        lv->paused = lv->stepping = false;
        snprintf(msg, msglen, "running");
    } else if (strcmp(word, "step") == 0 && (n == 1 || num_parse(arg, (NumRange){ 1, 3.6e6, false, true }, &v, msg, msglen) == 0)) {
        uint32_t ms = n == 1 ? lv->step_ms : (uint32_t)v;
        lv->paused = false;
        lv->stepping = true;
        lv->step_end = now + ms;
        snprintf(msg, msglen, "stepping %u ms, to %.3f s", ms, lv->step_end / 1000.0);
    } else if (strcmp(word, "speed") == 0 && n == 2 && (strcmp(arg, "max") == 0 || num_parse(arg, (NumRange){ 1e-3, 1e6, false, false }, &v, msg, msglen) == 0)) {
        session_set_realtime(s, v);
        snprintf(msg, msglen, v > 0 ? "speed %gx real time" : "as fast as possible", v);
    } else {
        snprintf(msg, msglen, "unknown control '%.60s' (pause, resume, step [MS], speed FACTOR|max)", text);
        return false;
    }
    publish_run(lv, s);
    return true;
}

static void serve(Live *lv, Session *s)
{
    ViewRequest q;
    while (lv->vp->take(lv->view, &q)) {
        char msg[VIEW_TEXT_MAX];
        bool ok;
        if (q.kind == VIEW_CONTROL) {
            ok = control(lv, s, q.text, msg, sizeof msg);
        } else {
            ok = session_command(s, q.text, "view", msg, sizeof msg) == 0;
            if (ok) snprintf(msg, sizeof msg, "issued at %.3f s: %.200s", sim_time_ms(session_sim(s)) / 1000.0, q.text);
        }
        lv->vp->reply(lv->view, q.id, ok, msg);
    }
}

/* A paused run waits here, serving the page, until resumed or stepped. */
static void hold(Live *lv, Session *s)
{
    lv->rt = 0;
    publish_run(lv, s);
    publish_tick(lv, s);
    while (lv->paused && !session_ending(s)) {
        if (lv->vp->wait(lv->view, PAUSED_WAIT_MS)) serve(lv, s);
    }
    session_set_realtime(s, session_realtime(s)); /* the pause is not made up for */
    lv->rt_wall = 0;
}

static void start(Live *lv, Session *s)
{
    char *json = NULL;
    size_t len = 0;
    if (world_json(lv, s, &json, &len) == 0) lv->vp->set_world(lv->view, json, len);
    free(json);
    lv->started = true;
    publish_run(lv, s);
}

/* Every LOOK_EVERY_MS (and at a step's end, to the millisecond): the
 * page's requests, a pause, and while watched a look. */
static uint32_t tick(void *ctx, Session *s)
{
    Live *lv = ctx;
    uint32_t now = sim_time_ms(session_sim(s));
    if (!lv->started) start(lv, s);
    if (lv->stepping && now >= lv->step_end) lv->stepping = false, lv->paused = true;
    if (lv->vp->pending(lv->view)) serve(lv, s);
    if (lv->paused) hold(lv, s);
    now = sim_time_ms(session_sim(s));
    if (lv->vp->watched(lv->view)) look(lv, s, now);
    uint32_t next = now + LOOK_EVERY_MS;
    return lv->stepping && lv->step_end < next ? lv->step_end : next;
}

/* ---- life cycle ------------------------------------------------------------------- */

Live *live_new(const LiveOptions *o, const MapWorld *world, const SimRobot *robot, char *err, size_t errlen)
{
    Live *lv = calloc(1, sizeof *lv);
    if (lv == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    ViewConfig cfg = { .listen = o->listen, .program = "botsim" };
    lv->vp = plugin_view(err, errlen);
    lv->view = lv->vp ? lv->vp->start(&cfg, err, errlen) : NULL;
    if (lv->view == NULL) {
        free(lv);
        return NULL;
    }
    lv->world = world;
    lv->robot = robot;
    lv->step_ms = o->step_ms ? o->step_ms : 35;
    lv->paused = o->paused;
    lv->watch = (SessionWatch){ lv, on_event, tick };
    int n = snprintf(lv->buf, sizeof lv->buf, "{\"event\":\"hello\",\"program\":\"botsim\",\"replay\":false}");
    publish(lv, "hello", n);
    return lv;
}

const SessionWatch *live_watch(Live *lv) { return &lv->watch; }
const char *live_url(const Live *lv) { return lv->vp->url(lv->view); }

void live_free(Live *lv)
{
    if (lv == NULL) return;
    lv->vp->stop(lv->view);
    free(lv);
}
