/*
 * session.c - one botsim run (see session.h).
 *
 * The loop is one simulated millisecond at a time: the simulator's tick,
 * then the AI's step when its period has come round, then the script, the
 * radio and the frames.  Everything the AI sends reaches the session as a
 * simulator event carrying the true pose of that moment: the session keeps
 * the graph as last sent and the truth of each node's first sending, which
 * is all the report needs to compare the robot's map with the world.  The
 * wall clock is read only for the report's wall-time fields, the progress
 * line and --realtime pacing, so every other output repeats exactly.
 * Most milliseconds only the tick has work: the AI's next step, the next
 * trail point, the radio's and the telemetry's next events and the next
 * ms the script can move are kept as times (radio_due,
 * radio_telemetry_due, script_wake), so that such a millisecond costs a
 * few comparisons.
 */
#include "sim/run/session.h"

#include "api/host/command.h"
#include "api/host/infile.h"
#include "api/host/num.h"
#include "api/host/outfile.h"
#include "sim/run/hil.h"
#include "sim/run/plugin.h"
#include "sim/run/radio.h"
#include "sim/sim_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

_Static_assert((long)GRAPH_IO_WORLD_CM == (long)MAP_WORLD_CM, "the graph reader's world is the map's");

#define FLUSH_S 30.0       /* at most this long after the end for the radio to deliver */
#define SETTLE_MS 3000     /* the AI keeps stepping this long after its last task */
#define TRAIL_EVERY_MS 200 /* one trail point per */
#define DEFAULT_UNTIL 3600.0

struct Session {
    Sim *sim;
    const SimRobot *robot;
    const MapWorld *world;
    SessionOptions opt;
    /* the script */
    SessionCmd *cmds;
    size_t ncmd, next;
    bool waiting_ai;       /* the last AI command is not finished */
    bool seen_busy;        /* ... and the AI has said it is working on it */
    uint32_t wait_until;
    bool waiting_idle;
    bool ended;
    uint32_t script_next;  /* the script has nothing to do before this ms (script_turn) */
    /* the AI */
    uint32_t next_ai;
    bool ai_called;        /* an AI entry ran since ai_faulted last looked */
    uint32_t quiet_until;  /* one_ms has only the tick to do before this ms (quiet_from) */
    /* the graph as sent, with truth */
    RobotNode *nodes;
    GraphTruth *truth;
    size_t nnodes, capnodes;
    int32_t *index;        /* node id -> position in nodes, or -1 */
    uint32_t closing_ms;   /* a loop closed at this time: measure the gap */
    bool closing;
    double gap;
    /* navigation */
    uint32_t nav_start;
    /* the firmware under the AI (--firmware), or NULL: the direct API */
    Hil *hil;
    const char *script_name;
    /* records */
    /* every output through the one writer (src/api/host/outfile.h): reserved
     * by session_create, filled, and committed together at the end of the run */
    OutFile *log_out;
    FILE *log;             /* log_out's stream */
    OutFile *out[4];       /* OUT_N: the report, graph, picture and LCD */
    /* the AI's refusals (ROBOT_STATUS_BAD_COMMAND) */
    int cmd_line;          /* script line of the last AI command issued (0: none or the radio) */
    RobotCommand cmd_last;
    uint32_t refused;
    int refused_line;
    RobotCommand refused_cmd;
    /* an interrupted run (SIGINT): the signal and the simulated time */
    int interrupted;
    uint32_t interrupted_ms;
    /* with a watch (opt.watch): each event is formatted once into evf, a
     * memory stream, then copied to the log and handed to the watch */
    FILE *evf;
    char *evmem;
    size_t evsize;
    /* --realtime's anchor: this wall time was this simulated time */
    double pace_wall;
    uint32_t pace_ms;
    uint32_t watch_next;   /* the simulated ms the watch wants its next tick at */
    bool after_on;         /* after_ms has something to do (after_wanted), kept as opt changes */
    /* the pose the internal monitor last received (robot frame) */
    bool have_reported;
    double reported[3];
    /* --video: the encoder, a frame every video_every ms, drawn into vbuf
     * (width vw; the 2D view vpart wide at the left, the 3D view beside it) */
    Video *video;
    uint32_t next_video, video_every;
    DrawView vview;
    int vw, vh, vpart;
    uint8_t *vbuf, *v3d;
    /* the plugins the run's outputs need (plugin.h), or NULL */
    const DrawPlugin *dp;
    const Render3dPlugin *r3d;
    const VideoPlugin *vp;
    /* the world as the frames and the video frames start: drawn once each
     * (draw.h's layers), or NULL */
    DrawLayer *frame_world, *video_world;
    DrawPngCache *frame_bands; /* the last 2D frame's PNG bands (draw_png.h), NULL before the first */
    Radio *radio;
    RobotNode *backlog;    /* nodes the radio's node table could not take yet */
    size_t nbacklog, capbacklog;
    SessionResult res;
    double wall0;
    double *trail;
    size_t ntrail, captrail;
    uint32_t next_trail;   /* the next multiple of TRAIL_EVERY_MS to look at */
    uint32_t next_frame;
    unsigned frame_no;
    /* ground truth to score against */
    double (*junction)[2], (*opening)[2];
    int njunction, nopening;
    char err[MAP_ERR_MAX];
    bool failed;
};

static double wall_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static int reserve_outputs(Session *s, char *err, size_t errlen);
static int finish_outputs(Session *s, char *err, size_t errlen);
static void drop_outputs(Session *s);

SessionOptions session_options_default(void)
{
    return (SessionOptions){ .ai_period_ms = ROBOT_STEP_MS, .frame_every_ms = 1000 };
}

static void set_err(Session *s, const char *msg)
{
    if (!s->failed) snprintf(s->err, sizeof s->err, "%s", msg);
    s->failed = true;
}

/* ---- the graph ---------------------------------------------------------------- */

static const char *type_name(uint8_t t)
{
    return t == ROBOT_NODE_LANDMARK ? "landmark" : t == ROBOT_NODE_DECISION ? "decision" : t == ROBOT_NODE_UNKNOWN ? "unknown" : "?";
}

/* The world pose of the robot's frame: a loaded graph's origin, else
 * where this run started. */
static SimPose frame_pose(const Session *s)
{
    if (s->opt.frame.valid) return (SimPose){ s->opt.frame.x, s->opt.frame.y, s->opt.frame.heading };
    return sim_start(s->sim);
}

/* The robot frame's point in the world. */
static void to_world(const Session *s, double x, double y, double *wx, double *wy)
{
    SimPose st = frame_pose(s);
    double c = cos(st.heading * M_PI / 180), sn = sin(st.heading * M_PI / 180);
    *wx = st.x + c * x - sn * y;
    *wy = st.y + sn * x + c * y;
}

static void store_node(Session *s, const RobotNode *n, SimPose pose)
{
    int32_t i = s->index[n->id];
    if (i < 0) {
        if (s->nnodes == s->capnodes) {
            size_t cap = s->capnodes ? s->capnodes * 2 : 256;
            RobotNode *nn = realloc(s->nodes, cap * sizeof *nn);
            GraphTruth *nt = nn ? realloc(s->truth, cap * sizeof *nt) : NULL;
            if (nn) s->nodes = nn;
            if (nt == NULL) {
                set_err(s, "out of memory");
                return;
            }
            s->truth = nt;
            s->capnodes = cap;
        }
        i = (int32_t)s->nnodes++;
        s->index[n->id] = i;
        s->truth[i] = (GraphTruth){ true, pose.x, pose.y, pose.heading };
    } else if (s->closing && sim_time_ms(s->sim) - s->closing_ms < 10000) {
        /* a node moved by the loop closing (the AI sends them over the next
         * few steps): how far */
        double d = hypot(n->x - s->nodes[i].x, n->y - s->nodes[i].y);
        if (d > s->gap) s->gap = d;
    }
    s->nodes[i] = *n;
}

/* ---- the log ---------------------------------------------------------------------- */

/* The length of the valid UTF-8 sequence at p (1..4), or 0 if it is not
 * one (a stray continuation, a truncated or overlong sequence, a
 * surrogate, or past U+10FFFF). */
static int utf8_len(const unsigned char *p)
{
    int n = p[0] >= 0xF0 && p[0] <= 0xF4 ? 4 : p[0] >= 0xE0 ? 3 : p[0] >= 0xC2 && p[0] < 0xE0 ? 2 : 0;
    if (n == 0 || (n == 3 && p[0] >= 0xF0)) return 0;
    for (int i = 1; i < n; i++) {
        if ((p[i] & 0xC0) != 0x80) return 0;
    }
    unsigned cp = n == 2 ? (p[0] & 0x1Fu) : n == 3 ? (p[0] & 0x0Fu) : (p[0] & 0x07u);
    for (int i = 1; i < n; i++) cp = cp << 6 | (p[i] & 0x3Fu);
    static const unsigned least[5] = { 0, 0, 0x80, 0x800, 0x10000 };
    if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
    return n;
}

/* A JSON string, always valid UTF-8: quotes, backslashes and control
 * characters escaped; valid UTF-8 kept as it is; a byte that is not part
 * of a valid sequence (a path in Latin-1, a binary file's name) written
 * as \u00XX, the byte's value, so no byte is lost (docs/files.md). */
static void json_string(FILE *f, const char *str)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)str; *p; p++) {
        int n = *p >= 0x80 ? utf8_len(p) : 1;
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p == '\n') fputs("\\n", f);
        else if (*p == '\t') fputs("\\t", f);
        else if (*p < 0x20 || *p == 0x7f || n == 0) fprintf(f, "\\u%04x", *p);
        else if (n > 1) fwrite(p, 1, (size_t)n, f), p += n - 1;
        else fputc(*p, f);
    }
    fputc('"', f);
}

/* Where the next event goes: the log itself, or (with a watch) the memory
 * stream it is formatted in once for both; NULL if nobody wants events. */
static FILE *ev_begin(Session *s)
{
    if (s->opt.watch == NULL) return s->log;
    fseeko(s->evf, 0, SEEK_SET);
    return s->evf;
}

/* Close the event's object and deliver it. */
static void ev_end(Session *s)
{
    if (s->opt.watch == NULL) {
        fputs("}\n", s->log);
        return;
    }
    fputc('}', s->evf);
    long n = ftell(s->evf);
    if (fflush(s->evf) != 0 || n <= 0) {
        set_err(s, "out of memory");
        return;
    }
    if (s->log) {
        fwrite(s->evmem, 1, (size_t)n, s->log);
        fputc('\n', s->log);
    }
    s->opt.watch->event(s->opt.watch->ctx, s->evmem, (size_t)n);
}

static void log_head(FILE *f, uint32_t time_ms, SimPose pose, const char *what)
{
    fprintf(f, "{\"t\":%.3f,\"event\":\"%s\",\"true\":[%.2f,%.2f,%.2f]", time_ms / 1000.0, what, pose.x, pose.y,
            pose.heading);
}

/* A node's links and paths, so that the graph can be drawn from the log. */
static void log_node(FILE *f, const RobotNode *n)
{
    fprintf(f, ",\"id\":%u,\"type\":\"%s\",\"x\":%d,\"y\":%d,\"loop\":%u,\"heading\":%u,\"side\":%u,\"lm\":%u,\"size\":%d",
            n->id, type_name(n->type), n->x, n->y, n->loop, n->heading, n->side, n->event, n->size);
    fputs(",\"links\":[", f);
    for (int d = 0; d < ROBOT_DIRS; d++) {
        if (n->link[d] == ROBOT_NODE_NONE) fprintf(f, d ? ",null" : "null");
        else fprintf(f, d ? ",%u" : "%u", n->link[d]);
    }
    fputs("],\"path\":[", f);
    for (int d = 0; d < ROBOT_DIRS; d++) fprintf(f, d ? ",%u" : "%u", n->path[d]);
    fputc(']', f);
}

static void log_event(Session *s, const SimEvent *ev)
{
    FILE *f = ev_begin(s);
    if (f == NULL) return;
    switch (ev->kind) {
    case SIM_EV_COLLISION:
        log_head(f, ev->time_ms, ev->pose, "collision");
        fprintf(f, ",\"bumps\":%d", ev->arg);
        break;
    case SIM_EV_BEEP:
        log_head(f, ev->time_ms, ev->pose, "beep");
        fprintf(f, ",\"count\":%d,\"ms\":%d", ev->arg, ev->arg2);
        break;
    case SIM_EV_NODE: {
        log_head(f, ev->time_ms, ev->pose, "node");
        log_node(f, ev->node);
        break;
    }
    case SIM_EV_STATUS:
        log_head(f, ev->time_ms, ev->pose, "status");
        fprintf(f, ",\"status\":%d,\"arg\":%d", ev->arg, ev->arg2);
        break;
    case SIM_EV_TEXT: {
        log_head(f, ev->time_ms, ev->pose, "text");
        fputs(",\"text\":", f);
        json_string(f, ev->text);
        break;
    }
    case SIM_EV_VALUE: {
        log_head(f, ev->time_ms, ev->pose, "value");
        fputs(",\"key\":", f);
        json_string(f, ev->text);
        fprintf(f, ",\"value\":%ld", (long)ev->arg);
        break;
    }
    case SIM_EV_SCAN: {
        log_head(f, ev->time_ms, ev->pose, "scan");
        fprintf(f, ",\"right\":%d,\"forward\":%d,\"left\":%d", ev->arg & 15, (ev->arg >> 4) & 15, (ev->arg >> 8) & 15);
        int16_t rd[3][11];
        if (sim_sonar_scan(s->sim, rd)) {
            fputs(",\"readings\":[", f);
            for (int d = 0; d < 3; d++) {
                fputs(d ? ",[" : "[", f);
                for (int i = 0; i < 11; i++) fprintf(f, i ? ",%d" : "%d", rd[d][i]);
                fputc(']', f);
            }
            fputc(']', f);
        }
        break;
    }
    case SIM_EV_TIMEOUT:
        log_head(f, ev->time_ms, ev->pose, "timeout");
        fprintf(f, ",\"goal\":%d,\"done\":%d", ev->arg, ev->arg2);
        break;
    }
    ev_end(s);
}

/* A command the run issued: the script's or a live one (`from`). */
static void log_command(Session *s, const char *text, const char *from)
{
    FILE *f = ev_begin(s);
    if (f == NULL) return;
    log_head(f, sim_time_ms(s->sim), sim_pose(s->sim), "command");
    fputs(",\"text\":", f);
    json_string(f, text);
    fprintf(f, ",\"from\":\"%s\"", from);
    ev_end(s);
}

/* ---- status: what the AI says it is doing ----------------------------------------- */

/* A command is over when the AI says it is idle again.  Lost, a full
 * pool or a loop given up end a part of the work, not always the
 * command: explore all maps on from where it stands after a loop it had
 * to give up, and says idle only when it is done. */
static bool finishing_status(uint8_t st)
{
    return st == ROBOT_STATUS_IDLE || st == ROBOT_STATUS_BAD_COMMAND;
}

static void on_status(Session *s, const SimEvent *ev)
{
    uint8_t st = (uint8_t)ev->arg;
    s->res.last_status = st;
    if (st == ROBOT_STATUS_LOOP_CLOSED) {
        s->res.loops_closed++;
        s->closing = true;
        s->closing_ms = ev->time_ms;
        s->gap = 0;
    }
    if (st == ROBOT_STATUS_NAVIGATING) {
        s->res.goal = ev->arg2;
        s->res.goal_reached = false;
        s->nav_start = ev->time_ms;
        s->res.navigations++;
    }
    if (st == ROBOT_STATUS_GOAL_REACHED) {
        s->res.goal = ev->arg2;
        s->res.goal_reached = true;
        int32_t i = s->index[(uint16_t)ev->arg2];
        s->res.goal_err_cm = i >= 0 ? hypot(ev->pose.x - s->truth[i].x, ev->pose.y - s->truth[i].y) : -1;
        if (s->res.goal_err_cm >= 0 && s->res.goal_err_cm <= 50) s->res.navigations_ok++;
    }
    if (st == ROBOT_STATUS_BAD_COMMAND) {
        /* the first refusal is the one the summary names */
        if (s->refused++ == 0) s->refused_line = s->cmd_line, s->refused_cmd = s->cmd_last;
    }
    if (st == ROBOT_STATUS_MAPPING || st == ROBOT_STATUS_NAVIGATING) s->seen_busy = true;
    if (st == ROBOT_STATUS_BAD_COMMAND || (finishing_status(st) && s->seen_busy)) s->waiting_ai = false;
    s->script_next = 0; /* the script waits on the AI: look again at once */
    if (s->radio && s->hil == NULL) /* the firmware reports the AI's status itself */
        radio_telemetry_status(radio_telemetry(s->radio), radio_robot(s->radio), st, (uint16_t)ev->arg2, ev->time_ms);
}

/* The direct robot's status, pose and sensors on the firmware's timers
 * (radio.h); with --firmware, the firmware sends its own. */
static void radio_robot_telemetry(Session *s, uint32_t now)
{
    int32_t left, right;
    sim_encoders(s->sim, &left, &right);
    radio_telemetry_step(radio_telemetry(s->radio), radio_robot(s->radio), sim_platform(s->sim), left, right, now);
}

/* SendNode is reliable: a node the radio's table cannot take now waits
 * here (a newer version replacing an older one) until a slot frees. */
static void radio_send_node(Session *s, const RobotNode *n)
{
    for (size_t i = 0; i < s->nbacklog; i++) {
        if (s->backlog[i].id == n->id) {
            s->backlog[i] = *n;
            return;
        }
    }
    if (s->nbacklog == 0 && link_robot_send_node(radio_robot(s->radio), n) == 0) return;
    if (s->nbacklog == s->capbacklog) {
        size_t cap = s->capbacklog ? s->capbacklog * 2 : 64;
        RobotNode *nb = realloc(s->backlog, cap * sizeof *nb);
        if (nb == NULL) {
            set_err(s, "out of memory");
            return;
        }
        s->backlog = nb;
        s->capbacklog = cap;
    }
    s->backlog[s->nbacklog++] = *n;
}

static void radio_drain(Session *s)
{
    size_t k = 0;
    while (k < s->nbacklog && link_robot_send_node(radio_robot(s->radio), &s->backlog[k]) == 0) k++;
    if (k == 0) return;
    memmove(s->backlog, s->backlog + k, (s->nbacklog - k) * sizeof *s->backlog);
    s->nbacklog -= k;
}

static bool radio_quiet(const Session *s)
{
    return s->radio == NULL || (s->nbacklog == 0 && radio_idle(s->radio) && (s->hil == NULL || hil_idle(s->hil)));
}

static void listener(void *ctx, const SimEvent *ev)
{
    Session *s = ctx;
    s->quiet_until = 0; /* an event may give the radio work: one_ms looks at all */
    log_event(s, ev);
    switch (ev->kind) {
    case SIM_EV_NODE:
        store_node(s, ev->node, ev->pose);
        if (s->radio && s->hil == NULL) radio_send_node(s, ev->node);
        break;
    case SIM_EV_STATUS:
        on_status(s, ev);
        break;
    case SIM_EV_TEXT:
        if (s->radio && s->hil == NULL) link_robot_send_text(radio_robot(s->radio), ev->text);
        break;
    case SIM_EV_VALUE:
        if (s->radio && s->hil == NULL) link_robot_send_value(radio_robot(s->radio), ev->text, ev->arg);
        break;
    default:
        break;
    }
}

/* ---- the script ---------------------------------------------------------------------- */

static int read_script(Session *s, FILE *f, const char *name, char *err, size_t errlen)
{
    char *line = NULL;
    size_t cap = 0, capc = 0;
    int no = 0;
    while (getline(&line, &cap, f) >= 0) {
        no++;
        SessionCmd c;
        char msg[256];
        int rc = session_cmd_parse(line, &c, msg, sizeof msg);
        if (rc < 0) {
            snprintf(err, errlen, "%s:%d: %s", name, no, msg);
            free(line);
            return -1;
        }
        if (rc == 0) continue;
        c.line = no;
        if (s->ncmd == capc) {
            capc = capc ? capc * 2 : 16;
            SessionCmd *nc = realloc(s->cmds, capc * sizeof *nc);
            if (nc == NULL) {
                free(line);
                snprintf(err, errlen, "out of memory");
                return -1;
            }
            s->cmds = nc;
        }
        s->cmds[s->ncmd++] = c;
    }
    free(line);
    if (ferror(f)) {
        snprintf(err, errlen, "%s: read error", name);
        return -1;
    }
    return 0;
}

/* The decision node of the graph nearest to (x, y) in the robot frame. */
static int nearest_decision(const Session *s, double x, double y)
{
    int best = -1;
    double bd = INFINITY;
    for (size_t i = 0; i < s->nnodes; i++) {
        const RobotNode *n = &s->nodes[i];
        double d = hypot(n->x - x, n->y - y);
        if (n->type == ROBOT_NODE_DECISION && d < bd) bd = d, best = n->id;
    }
    return best;
}

/* Through the API, as the script's author thinks of it. */
static bool robot_idle(void) { return !MVIsBlocking() && !SNRIsBlocking(); }

static void issue(Session *s, SessionCmd *c, const char *from)
{
    s->script_next = 0; /* a live command may change what the script waits on */
    s->quiet_until = 0; /* and give the AI or the radio work */
    switch (c->kind) {
    case SESSION_AI: {
        if (s->opt.ai == NULL || s->opt.ai->command == NULL) return; /* session_create refuses such a script */
        RobotCommand cmd = c->ai;
        if (c->near) {
            int id = nearest_decision(s, c->x, c->y);
            if (id < 0) {
                char msg[128];
                snprintf(msg, sizeof msg, "script line %d: no decision node near %g %g yet", c->line, c->x, c->y);
                set_err(s, msg);
                return;
            }
            cmd.node = (uint16_t)id;
        }
        char words[96];
        command_format(&cmd, words, sizeof words);
        log_command(s, words, from);
        s->cmd_line = c->line;
        s->cmd_last = cmd;
        if (s->hil) hil_command(s->hil, &cmd);
        else s->opt.ai->command(&cmd);
        s->ai_called = true;
        s->waiting_ai = cmd.op == ROBOT_CMD_MAP || cmd.op == ROBOT_CMD_EXPLORE || cmd.op == ROBOT_CMD_GOTO;
        s->seen_busy = false;
        break;
    }
    case SESSION_GO: MVGoFowardWA((int8_t)c->a, (int8_t)c->b); break;
    case SESSION_FORWARD: MVGoFowardT((int8_t)c->a, (int16_t)c->b); break;
    case SESSION_TURN: MVTurn((int16_t)c->a); break;
    case SESSION_HALT: MVAllStop(); break;
    case SESSION_RESET: MVReset(); break;
    case SESSION_SONAR:
        if (c->a == 0) SNRSetFowardScan();
        else if (c->a == 1) SNRSet3PointScan();
        else SNRReset();
        break;
    case SESSION_BEEP: Beep((int16_t)c->a, (int16_t)c->b); break;
    case SESSION_WAIT: s->wait_until = sim_time_ms(s->sim) + (uint32_t)(c->seconds * 1000); break;
    case SESSION_IDLE: s->waiting_idle = true; break;
    case SESSION_END: s->ended = true; break;
    }
}

/* Issue what is due: timed lines at their time, the others in turn once the
 * previous one is done. */
static void run_script(Session *s)
{
    uint32_t now = sim_time_ms(s->sim);
    if (s->waiting_idle && robot_idle()) s->waiting_idle = false;
    while (s->next < s->ncmd && !s->failed && !s->ended) {
        SessionCmd *c = &s->cmds[s->next];
        if (c->at >= 0) {
            if (now < (uint32_t)(c->at * 1000)) return;
        } else if (s->waiting_ai || s->waiting_idle || now < s->wait_until) {
            return;
        }
        s->next++;
        issue(s, c, "script");
    }
}

static bool script_done(const Session *s)
{
    return !s->opt.hold && s->next >= s->ncmd && !s->waiting_ai && !s->waiting_idle && sim_time_ms(s->sim) >= s->wait_until &&
           (s->opt.ai != NULL || robot_idle());
}

/* After run_script and a script_done that was false at `now`: the first
 * ms at which either could find otherwise, as things stand.  What the
 * robot does moves idle (looked at every ms while the script waits on
 * it); the time moves a timed line's turn and a wait's end; only a status
 * (on_status) or a command (issue) moves the rest, and they set
 * script_next to 0. */
static uint32_t script_wake(const Session *s, uint32_t now)
{
    if (s->waiting_idle) return now + 1;
    if (s->next < s->ncmd) {
        const SessionCmd *c = &s->cmds[s->next];
        if (c->at >= 0) return (uint32_t)(c->at * 1000);
        return s->waiting_ai ? UINT32_MAX : s->wait_until;
    }
    if (s->opt.hold || s->waiting_ai) return UINT32_MAX;
    return now < s->wait_until ? s->wait_until : now + 1; /* then (no AI) until the robot is idle */
}

/* The script's part of a ms: issue what is due; true if it is done.  Most
 * milliseconds nothing can have changed for it (script_wake), and it costs
 * a comparison. */
static bool script_turn(Session *s)
{
    uint32_t now = sim_time_ms(s->sim);
    if (now < s->script_next) return false;
    run_script(s);
    bool done = script_done(s);
    s->script_next = done ? now + 1 : script_wake(s, now);
    return done;
}

/* ---- frames ------------------------------------------------------------------------- */

static void trail_add(Session *s)
{
    if (s->ntrail == s->captrail) {
        size_t cap = s->captrail ? s->captrail * 2 : 1024;
        double *nt = realloc(s->trail, cap * 2 * sizeof *nt);
        if (nt == NULL) return;
        s->trail = nt;
        s->captrail = cap;
    }
    SimPose p = sim_pose(s->sim);
    s->trail[2 * s->ntrail] = p.x;
    s->trail[2 * s->ntrail + 1] = p.y;
    s->ntrail++;
}

/* The world into d: from the layer *kept if there is one, else drawn (and,
 * with `kept`, kept for the next frame). */
static void draw_world_layer(Session *s, Draw *d, DrawLayer **kept)
{
    if (kept && *kept && s->dp->layer_restore(d, *kept) == 0) return;
    s->dp->world(d, s->world);
    if (kept && *kept == NULL) *kept = s->dp->layer_save(d);
}

/* What moves over the world: the trail and the graph so far. */
static void draw_scene(Session *s, Draw *d, bool labels)
{
    s->dp->polyline(d, s->trail, s->ntrail, 0x9fb8e0, 1.5);
    SimPose st = frame_pose(s);
    DrawFrame f = { st.x, st.y, st.heading };
    s->dp->graph(d, s->nodes, s->nnodes, f, labels);
}

static void draw_sensors(Session *s, Draw *d)
{
    for (int k = 0; k < RP_IR_COUNT; k++) {
        double x0, y0, x1, y1;
        bool hit = sim_ir_ray(s->sim, k, &x0, &y0, &x1, &y1);
        if (hit && sim_ir_value(s->sim, k) != IR_NONE) {
            s->dp->segment(d, x0, y0, x1, y1, 0xe03030, 1);
            s->dp->dot(d, x1, y1, 2, 0xe03030);
        }
    }
    double x, y, dir, range;
    if (sim_sonar_last(s->sim, &x, &y, &dir, &range)) {
        /* the beam, cut where it echoed (or at its reach) */
        double cut = range > 0 ? range : s->robot->beam_range;
        double pts[2 * (SIM_BEAM_MAX + 2)];
        size_t n = 0;
        const double *b = s->robot->beam;
        double c = cos(dir * M_PI / 180), sn = sin(dir * M_PI / 180);
        for (size_t i = 0; i < s->robot->nbeam; i++) {
            size_t j = (i + 1) % s->robot->nbeam;
            double ax = b[2 * i], ay = b[2 * i + 1], bx = b[2 * j], by = b[2 * j + 1];
            if (ax <= cut) pts[2 * n] = x + c * ax - sn * ay, pts[2 * n + 1] = y + sn * ax + c * ay, n++;
            if ((ax - cut) * (bx - cut) < 0) {
                double f = (cut - ax) / (bx - ax), py = ay + f * (by - ay);
                pts[2 * n] = x + c * cut - sn * py, pts[2 * n + 1] = y + sn * cut + c * py, n++;
            }
        }
        s->dp->polygon(d, pts, n, 0x30a030, 0.18);
    }
    SimPose p = sim_pose(s->sim);
    s->dp->robot(d, sim_robot_map(s->robot), p.x, p.y, p.heading, 0xc02020);
}

/* Under --firmware, the robot's LCD at 2x (1x if the frame is too small
 * for that), in whichever corner but the captioned top left is furthest
 * from the robot, so it never hides the robot. */
static void draw_lcd_inset(Session *s, Draw *d, DrawView v)
{
    int w, h, k = HIL_LCD_SCALE;
    s->dp->size_of(d, &w, &h);
    if (w < DRAW_LCD_W * k + 40 || h < DRAW_LCD_H * k + 40) k = 1;
    SimPose p = sim_pose(s->sim);
    double rx = (p.x - v.x0) * v.scale / 100, ry = (v.y1 - p.y) * v.scale / 100;
    int right = w - DRAW_LCD_W * k - 12, bottom = h - DRAW_LCD_H * k - 12;
    int cx[3] = { right, right, 12 }, cy[3] = { 12, bottom, bottom };
    int best = 0;
    double far = -1;
    for (int i = 0; i < 3; i++) {
        double dx = cx[i] + DRAW_LCD_W * k / 2.0 - rx, dy = cy[i] + DRAW_LCD_H * k / 2.0 - ry;
        if (dx * dx + dy * dy > far) {
            far = dx * dx + dy * dy;
            best = i;
        }
    }
    s->dp->lcd(d, hil_lcd(s->hil), cx[best], cy[best], k);
}

/* The 3D scene as it is now, for a frame or the video. */
static void scene3d(Session *s, Render3dScene *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->world = s->world;
    sc->robot = sim_robot_map(s->robot);
    sc->pose = sim_pose(s->sim);
    sc->beam = s->robot->beam;
    sc->nbeam = s->robot->nbeam;
    sc->camera = s->opt.overview_3d ? RENDER3D_OVERVIEW : RENDER3D_FOLLOW;
    if (!s->opt.overview_3d) {
        /* a wall behind the robot would hide it: the camera comes in
         * front of that wall */
        double clear = sim_clear_distance(s->sim, sc->pose.x, sc->pose.y, sc->pose.heading + 180, 250);
        sc->follow_back = clear < 250 ? (clear > 60 ? clear - 20 : 40) : 0;
    }
    if (sim_sonar_last(s->sim, &sc->sonar_x, &sc->sonar_y, &sc->sonar_dir, &sc->sonar_range)) sc->have_sonar = true;
    for (int k = 0; k < RP_IR_COUNT; k++) {
        sc->ir_hit[k] = sim_ir_ray(s->sim, k, &sc->ir[k][0], &sc->ir[k][1], &sc->ir[k][2], &sc->ir[k][3]) &&
                        sim_ir_value(s->sim, k) != IR_NONE;
    }
}

/* What a 2D frame shows: the world (from the layer *kept), the scene, the
 * sensors, the time, the LCD. */
static void frame2d(Session *s, Draw *d, DrawView v, DrawLayer **kept)
{
    draw_world_layer(s, d, kept);
    draw_scene(s, d, false);
    draw_sensors(s, d);
    char text[128];
    snprintf(text, sizeof text, "t = %.1f s   nodes %zu", sim_time_ms(s->sim) / 1000.0, s->nnodes);
    s->dp->text(d, 10, 20, 14, text);
    if (s->hil) draw_lcd_inset(s, d, v);
}

static int write_frame(Session *s)
{
    char path[4096], err[MAP_ERR_MAX];
    DrawView v = s->dp->view_fit(s->world, 40, 50);
    snprintf(path, sizeof path, "%s/frame%05u.png", s->opt.frames_dir, s->frame_no);
    Draw *d = s->dp->begin(path, v, err, sizeof err);
    if (d == NULL) {
        set_err(s, err);
        return -1;
    }
    frame2d(s, d, v, &s->frame_world);
    if (s->frame_bands == NULL) s->frame_bands = s->dp->png_cache_new(); /* NULL: compressed whole */
    s->dp->png_bands(d, s->frame_bands);
    if (s->dp->end(d, err, sizeof err) != 0) {
        set_err(s, err);
        return -1;
    }
    if (s->opt.frames_3d) {
        snprintf(path, sizeof path, "%s/frame%05u-3d.png", s->opt.frames_dir, s->frame_no);
        Render3dScene sc;
        scene3d(s, &sc);
        if (s->r3d->png(&sc, 800, 600, path, err, sizeof err) != 0) {
            set_err(s, err);
            return -1;
        }
    }
    s->frame_no++;
    return 0;
}

/* ---- the video ---------------------------------------------------------------------- */

#define VIDEO_FPS 25

/* The 2D view for a box of w x h pixels: the frames' view (the map's
 * bounds and 50 cm) scaled to fit and centred, exactly that size. */
static DrawView video_view(const Session *s, int w, int h)
{
    DrawView v = s->dp->view_fit(s->world, 40, 50);
    double sc = fmin(w / (v.x1 - v.x0), h / (v.y1 - v.y0)); /* px per cm */
    double cx = (v.x0 + v.x1) / 2, cy = (v.y0 + v.y1) / 2;
    /* a hair inside, so that rounding up never makes it a pixel larger */
    double hw = (w - 0.01) / sc / 2, hh = (h - 0.01) / sc / 2;
    return (DrawView){ cx - hw, cy - hh, cx + hw, cy + hh, sc * 100 };
}

static int video_setup(Session *s, char *err, size_t errlen)
{
    const SessionOptions *o = &s->opt;
    int parts = o->frames_3d ? 2 : 1;
    if (o->video_width > 0) {
        s->vw = o->video_width;
        s->vh = o->video_height;
        s->vpart = s->vw / parts;
    } else {
        DrawView v = s->dp->view_fit(s->world, 40, 50);
        s->vpart = ((int)ceil((v.x1 - v.x0) * 0.4) + 1) & ~1;
        s->vh = ((int)ceil((v.y1 - v.y0) * 0.4) + 1) & ~1;
        s->vw = s->vpart * parts;
    }
    if (s->vpart < 8 || s->vh < 8) {
        snprintf(err, errlen, "%s: a video of %d x %d is too small", o->video_path, s->vw, s->vh);
        return -1;
    }
    s->vview = video_view(s, s->vpart, s->vh);
    s->vbuf = calloc((size_t)s->vw * (size_t)s->vh, 4);
    s->v3d = o->frames_3d ? malloc((size_t)s->vpart * (size_t)s->vh * 4) : NULL;
    if (s->vbuf == NULL || (o->frames_3d && s->v3d == NULL)) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    double rate = o->video_rate > 0 ? o->video_rate : 10;
    s->video_every = (uint32_t)fmax(1, round(rate * 1000 / VIDEO_FPS));
    s->video = s->vp->open(o->video_path, s->vw, s->vh, VIDEO_FPS, err, errlen);
    return s->video ? 0 : -1;
}

/* GL's bottom-up R, G, B, A rows into the frame's native words, at x0. */
static void paste_3d(Session *s, int x0)
{
    for (int y = 0; y < s->vh; y++) {
        const uint8_t *src = s->v3d + (size_t)(s->vh - 1 - y) * (size_t)s->vpart * 4;
        uint32_t *dst = (uint32_t *)(void *)(s->vbuf + ((size_t)y * (size_t)s->vw + (size_t)x0) * 4);
        for (int x = 0; x < s->vpart; x++, src += 4) dst[x] = 0xff000000u | (uint32_t)src[0] << 16 | (uint32_t)src[1] << 8 | src[2];
    }
}

static int video_add(Session *s)
{
    char err[MAP_ERR_MAX];
    Draw *d = s->dp->begin_image(s->vview, err, sizeof err);
    if (d == NULL) {
        set_err(s, err);
        return -1;
    }
    frame2d(s, d, s->vview, &s->video_world);
    int stride, w, h;
    const uint8_t *px = s->dp->pixels(d, &stride);
    s->dp->size_of(d, &w, &h);
    for (int y = 0; y < s->vh && y < h; y++)
        memcpy(s->vbuf + (size_t)y * (size_t)s->vw * 4, px + (size_t)y * (size_t)stride, (size_t)(w < s->vpart ? w : s->vpart) * 4);
    s->dp->abort(d);
    if (s->v3d) {
        Render3dScene sc;
        scene3d(s, &sc);
        if (s->r3d->rgba(&sc, s->vpart, s->vh, s->v3d, err, sizeof err) != 0) {
            set_err(s, err);
            return -1;
        }
        paste_3d(s, s->vw - s->vpart);
    }
    if (s->vp->frame(s->video, s->vbuf, s->vw * 4, err, sizeof err) != 0) {
        set_err(s, err);
        return -1;
    }
    return 0;
}

/* ---- life cycle ----------------------------------------------------------------------- */

/* What the internal monitor receives: the robot's reported pose, which is
 * what it believes (dead reckoning), to show apart from the truth. */
static void on_monitor(void *user, int event, const LinkMsg *m, uint32_t now_ms)
{
    (void)now_ms;
    Session *s = user;
    if (event != LINK_EV_MESSAGE || m->type != LINK_MSG_POSE) return;
    s->have_reported = true;
    s->reported[0] = m->u.pose.x;
    s->reported[1] = m->u.pose.y;
    s->reported[2] = m->u.pose.heading / 10.0;
}

static int radio_setup(Session *s, char *err, size_t errlen)
{
    RadioConfig rc = radio_config_default();
    rc.seed = s->sim->opt.seed ^ 0x5ad10ull;
    if (s->opt.firmware) rc.uart_baud = HIL_UART_BAUD; /* the C167's ASC0 sits between the module and the AI */
    for (int i = 0; i < s->opt.nradio_opts; i++) {
        char name[64];
        const char *eq = strchr(s->opt.radio_opts[i], '=');
        if (eq == NULL || (size_t)(eq - s->opt.radio_opts[i]) >= sizeof name) {
            snprintf(err, errlen, "radio option '%s': expected NAME=VALUE", s->opt.radio_opts[i]);
            return -1;
        }
        snprintf(name, sizeof name, "%.*s", (int)(eq - s->opt.radio_opts[i]), s->opt.radio_opts[i]);
        if (radio_config_set(&rc, name, eq + 1, err, errlen) != 0) return -1;
    }
    s->radio = radio_new(&rc, err, errlen);
    if (s->radio == NULL) return -1;
    radio_set_monitor(s->radio, on_monitor, s);
    if (s->opt.radio_log && radio_record_open(s->radio, s->opt.radio_log, err, errlen) != 0) return -1;
    if (s->opt.radio_pty) {
        char path[256];
        if (radio_open_pty(s->radio, path, sizeof path, err, errlen) != 0) return -1;
        fprintf(stderr, "botsim: radio on %s (connect botmon there)\n", path);
    }
    return 0;
}

/* The plugins the outputs asked for need (plugin.h), loaded now, so that
 * a run that cannot draw or encode what it should never starts. */
static int load_plugins(Session *s, char *err, size_t errlen)
{
    const SessionOptions *o = &s->opt;
    bool draws = o->frames_dir || o->graph_png_path || o->lcd_path || o->video_path;
    if (draws && (s->dp = plugin_draw(err, errlen)) == NULL) return -1;
    if (o->frames_3d && (o->frames_dir || o->video_path) && (s->r3d = plugin_render3d(err, errlen)) == NULL) return -1;
    if (o->video_path && (s->vp = plugin_video(err, errlen)) == NULL) return -1;
    return 0;
}

/* Whether after_ms has anything to do: the progress line, a watch, or
 * pacing asked for (--realtime, or the live view's session_set_realtime).
 * Kept in after_on (a double's comparison every ms was 9 instructions). */
static bool after_wanted(const Session *s) { return s->opt.progress || s->opt.watch || s->opt.realtime > 0; }

Session *session_create(Sim *sim, const SimRobot *robot, const MapWorld *world, const SessionOptions *opt,
                    FILE *script, const char *script_name, const RobotNode *graph_in, size_t ngraph_in,
                    const GraphTruth *truth_in, char *err, size_t errlen)
{
    Session *s = calloc(1, sizeof *s);
    if (s == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    s->sim = sim;
    s->robot = robot;
    s->world = world;
    s->opt = *opt;
    s->after_on = after_wanted(s);
    if (s->opt.ai_period_ms == 0) s->opt.ai_period_ms = ROBOT_STEP_MS;
    if (s->opt.until_s <= 0) s->opt.until_s = DEFAULT_UNTIL;
    if (s->opt.frame_every_ms == 0) s->opt.frame_every_ms = 1000;
    s->res.goal = -1;
    s->ai_called = true; /* the AI's init and load come before the first ms */
    s->index = malloc(65536 * sizeof *s->index);
    if (s->index == NULL) goto oom;
    for (int i = 0; i < 65536; i++) s->index[i] = -1;
    s->script_name = script_name ? script_name : "";
    if (script && read_script(s, script, s->script_name, err, errlen) != 0) goto fail;
    if (s->opt.ai && s->opt.ai->abi != ROBOT_AI_ABI) {
        snprintf(err, errlen, "the AI '%s' was built for robot_ai.h ABI %u, this botsim has ABI %u: rebuild it",
                 s->opt.ai->name ? s->opt.ai->name : "?", s->opt.ai->abi, ROBOT_AI_ABI);
        goto fail;
    }
    if (s->opt.ai && (s->opt.ai->init == NULL || s->opt.ai->step == NULL)) {
        snprintf(err, errlen, "the AI '%s' has no %s entry", s->opt.ai->name ? s->opt.ai->name : "?",
                 s->opt.ai->init == NULL ? "init" : "step");
        goto fail;
    }
    if (s->opt.ai == NULL || s->opt.ai->command == NULL) {
        /* the whole script is known: refuse it now, not when the line comes */
        for (size_t i = 0; i < s->ncmd; i++) {
            if (s->cmds[i].kind != SESSION_AI) continue;
            snprintf(err, errlen, "%s:%d: an AI command, but %s", s->script_name, s->cmds[i].line,
                     s->opt.ai ? "the AI takes no commands (its command entry is NULL)" : "the run has no AI (--ai none)");
            goto fail;
        }
    }
    if (graph_in && (s->opt.ai == NULL || s->opt.ai->load == NULL)) {
        snprintf(err, errlen, "a graph to load, but %s", s->opt.ai ? "the AI takes no graph (its load entry is NULL)" : "the run has no AI");
        goto fail;
    }
    if (load_plugins(s, err, errlen) != 0 || reserve_outputs(s, err, errlen) != 0) goto fail;
    if (script == NULL && s->opt.ai) {
        /* no script: an AI that takes commands is told to map, as the
         * thesis's robot was; one that takes none runs to --until */
        s->cmds = calloc(1, sizeof *s->cmds);
        if (s->cmds == NULL) goto oom;
        if (s->opt.ai->command)
            s->cmds[0] = (SessionCmd){ .kind = SESSION_AI, .at = -1, .ai = { .op = ROBOT_CMD_MAP, .side = ROBOT_SIDE_RIGHT } };
        else
            s->cmds[0] = (SessionCmd){ .kind = SESSION_WAIT, .at = -1, .seconds = s->opt.until_s };
        s->ncmd = 1;
    }
    if (s->opt.log_path) {
        s->log_out = outfile_open(s->opt.log_path, err, errlen);
        if (s->log_out == NULL) goto fail;
        s->log = outfile_stream(s->log_out);
    }
    if (s->opt.watch && (s->evf = open_memstream(&s->evmem, &s->evsize)) == NULL) goto oom;
    if (s->opt.video_path && video_setup(s, err, errlen) != 0) goto fail;
    if (s->opt.frames_dir && mkdir(s->opt.frames_dir, 0777) != 0 && errno != EEXIST) {
        snprintf(err, errlen, "%s: cannot create the frames directory: %s", s->opt.frames_dir, strerror(errno));
        goto fail;
    }
    if (radio_setup(s, err, errlen) != 0) goto fail;
    sim_set_listener(sim, listener, s);
    if (s->opt.firmware) {
        /* the firmware boots, calls the AI's init and from then on steps it */
        s->hil = hil_new(sim, s->radio, s->opt.ai, err, errlen);
        if (s->hil == NULL) goto fail;
    } else {
        robot_platform_set(sim_platform(sim));
        if (s->opt.ai) s->opt.ai->init();
    }
    if (s->opt.ai) {
        if (graph_in) {
            if (!s->opt.ai->load(graph_in, (uint16_t)ngraph_in)) {
                snprintf(err, errlen, "the graph does not fit the AI's pool or is inconsistent");
                goto fail;
            }
            /* the loaded graph is the robot's from the start, with its truth if given */
            for (size_t i = 0; i < ngraph_in; i++) {
                SimPose p = { 0, 0, 0 };
                store_node(s, &graph_in[i], p);
                int32_t k = s->index[graph_in[i].id];
                s->truth[k] = truth_in ? truth_in[i] : (GraphTruth){ false, 0, 0, 0 };
            }
        }
    }
    return s;
oom:
    snprintf(err, errlen, "out of memory");
fail:
    session_free(s);
    return NULL;
}

void session_free(Session *s)
{
    if (s == NULL) return;
    /* the run failed or never ran: no output is left, whole or half-written */
    drop_outputs(s);
    if (s->radio) {
        char err[MAP_ERR_MAX];
        radio_record_abandon(s->radio); /* a radio log still open: the run failed */
        radio_close(s->radio, err, sizeof err);
    }
    hil_free(s->hil);
    robot_platform_set(NULL);
    if (s->evf) fclose(s->evf);
    free(s->evmem);
    if (s->video) s->vp->free(s->video); /* not finished: its temporary goes */
    if (s->dp) {
        s->dp->layer_free(s->frame_world);
        s->dp->layer_free(s->video_world);
        s->dp->png_cache_free(s->frame_bands);
    }
    free(s->vbuf);
    free(s->v3d);
    free(s->cmds);
    free(s->backlog);
    free(s->nodes);
    free(s->truth);
    free(s->index);
    free(s->trail);
    free(s->junction);
    free(s->opening);
    free(s);
}

static void progress(Session *s, double *last)
{
    double now = wall_now();
    if (now - *last < 0.5) return;
    *last = now;
    double sim = sim_time_ms(s->sim) / 1000.0;
    fprintf(stderr, "\rbotsim: %7.1f s simulated, %6.0fx real time, %zu nodes  ", sim, sim / (now - s->wall0), s->nnodes);
}

static void pace(Session *s)
{
    if (s->opt.realtime <= 0 || sim_time_ms(s->sim) % 10) return;
    double want = (sim_time_ms(s->sim) - s->pace_ms) / 1000.0 / s->opt.realtime;
    double ahead = want - (wall_now() - s->pace_wall);
    if (ahead > 0) {
        struct timespec t = { (time_t)ahead, (long)((ahead - floor(ahead)) * 1e9) };
        nanosleep(&t, NULL);
    }
}

/* The loaded AI crashed or hung (aiload's guard caught it): the run ends
 * here, but as a run, with its outputs. */
static bool ai_faulted(Session *s)
{
    const char *f = s->opt.ai_info ? aiload_fault() : NULL;
    if (f == NULL) return false;
    if (s->res.ai_fault[0] == '\0') {
        snprintf(s->res.ai_fault, sizeof s->res.ai_fault, "%s", f);
        s->res.ai_fault_s = sim_time_ms(s->sim) / 1000.0;
    }
    s->ended = true;
    return true;
}

/* Whether the radio's side of this ms has anything to do: the node
 * backlog, a timer of the direct robot's telemetry, the channel.  The
 * robot's commands come only out of a channel step (a packet delivered
 * to it), and are taken at once, so they wait on nothing else. */
static bool radio_wanted(const Session *s, uint32_t now)
{
    return s->nbacklog || radio_due(s->radio, now) || (s->hil == NULL && radio_telemetry_due(radio_telemetry(s->radio), now));
}

/* The radio's side of a millisecond, when radio_wanted: the backlog, the
 * telemetry, the channel, and the commands the robot took from it. */
static int radio_ms(Session *s, uint32_t now)
{
    char err[MAP_ERR_MAX];
    if (s->nbacklog) radio_drain(s);
    if (s->hil == NULL && radio_telemetry_due(radio_telemetry(s->radio), now)) radio_robot_telemetry(s, now);
    if (radio_step(s->radio, now, err, sizeof err) != 0) {
        set_err(s, err);
        return -1;
    }
    RobotCommand c;
    while (s->hil == NULL && s->opt.ai && s->opt.ai->command && link_robot_command(radio_robot(s->radio), &c)) {
        s->cmd_line = 0; /* from the radio */
        s->cmd_last = c;
        char words[96];
        command_format(&c, words, sizeof words);
        log_command(s, words, "radio"); /* a live botmon's, say: the log says where it came from */
        s->opt.ai->command(&c);
        s->ai_called = true;
    }
    return 0;
}

/* The first ms of a wrapping due time (radio_due_at) from now on, as a
 * plain time: runs end long before 2^31 ms. */
static uint32_t from_due(uint32_t due, uint32_t now)
{
    int32_t d = (int32_t)(due - now);
    return d > 0 ? now + (uint32_t)d : now;
}

static uint32_t earliest(uint32_t a, uint32_t b) { return b < a ? b : a; }

/* After one_ms's full part at `now`: the first ms at which it could have
 * more than the tick to do, as things stand: the AI's step, the trail,
 * the video's and the frames' next, the radio's and the telemetry's due
 * times.  Nothing else moves them but an event (listener), a command
 * (issue) and a watch (after_ms), which set quiet_until to 0; under the
 * firmware, with AI faults to look at or a node backlog, every ms. */
static uint32_t quiet_from(const Session *s, uint32_t now)
{
    if (s->hil || s->ai_called || s->nbacklog) return 0;
    uint32_t t = s->next_trail;
    if (s->opt.ai) t = earliest(t, s->next_ai);
    if (s->video) t = earliest(t, s->next_video);
    if (s->opt.frames_dir) t = earliest(t, s->next_frame);
    if (s->radio) {
        t = earliest(t, from_due(radio_due_at(s->radio), now));
        t = earliest(t, from_due(radio_telemetry_due_at(radio_telemetry(s->radio)), now));
    }
    return t;
}

/* A trail point every TRAIL_EVERY_MS of simulated time: the next one's
 * time kept, so that the other ms cost a comparison, not a division. */
static void trail_ms(Session *s, uint32_t now)
{
    if (now < s->next_trail) return;
    if (now % TRAIL_EVERY_MS == 0) trail_add(s);
    s->next_trail = now - now % TRAIL_EVERY_MS + TRAIL_EVERY_MS;
}

static int busy_ms(Session *s, uint32_t now, bool ai_on);

/* A simulated ms: the tick, then what else is due. */
static inline int one_ms(Session *s, bool ai_on)
{
    if (s->hil) {
        /* a millisecond of firmware (the AI steps inside it) against the
         * world as it stands, then the world's millisecond */
        hil_tick(s->hil);
        sim_step(s->sim);
    } else {
        sim_step(s->sim);
    }
    if (sim_error(s->sim)) {
        set_err(s, sim_error(s->sim));
        return -1;
    }
    uint32_t now = sim_time_ms(s->sim);
    if (now < s->quiet_until) return s->failed ? -1 : 0; /* most ms */
    return busy_ms(s, now, ai_on);
}

/* The rest of a ms that is not quiet: the AI's step, its faults, the
 * radio, the trail, video and frames. */
static int busy_ms(Session *s, uint32_t now, bool ai_on)
{
    if (s->hil == NULL && ai_on && s->opt.ai && now >= s->next_ai) {
        s->opt.ai->step();
        s->next_ai = now + s->opt.ai_period_ms;
        s->ai_called = true;
    }
    /* an AI can fault only inside one of its entries: under the firmware
     * any ms (it steps the AI), else only after the session called one */
    if (s->hil || s->ai_called) {
        s->ai_called = false;
        if (ai_faulted(s)) return -1;
    }
    if (s->radio && radio_wanted(s, now) && radio_ms(s, now) != 0) return -1;
    trail_ms(s, now);
    if (s->video && now >= s->next_video) {
        if (video_add(s) != 0) return -1;
        s->next_video = now + s->video_every;
    }
    if (s->opt.frames_dir && now >= s->next_frame) {
        if (write_frame(s) != 0) return -1;
        s->next_frame = now + s->opt.frame_every_ms;
    }
    s->quiet_until = quiet_from(s, now);
    return s->failed ? -1 : 0;
}

void session_set_realtime(Session *s, double factor)
{
    s->opt.realtime = factor > 0 ? factor : 0;
    s->after_on = after_wanted(s);
    s->pace_wall = wall_now();
    s->pace_ms = sim_time_ms(s->sim);
}

double session_realtime(const Session *s) { return s->opt.realtime; }


/* After each simulated millisecond: the watch's turn, then the pace. */
static void after_ms(Session *s, double *last)
{
    s->quiet_until = 0; /* a watch may change anything */
    if (s->opt.progress && sim_time_ms(s->sim) % 1000 == 0) progress(s, last);
    if (s->opt.watch && sim_time_ms(s->sim) >= s->watch_next) s->watch_next = s->opt.watch->tick(s->opt.watch->ctx, s);
    pace(s);
}

/* A SIGINT (outfile.h) ends the run at this step, a safe point: the
 * outputs are still written, whole, and say so. */
static bool stop_asked(Session *s)
{
    if (s->interrupted == 0 && outfile_interrupted() != 0) {
        s->interrupted = outfile_interrupted();
        s->interrupted_ms = sim_time_ms(s->sim);
    }
    return s->interrupted != 0;
}

int session_run(Session *s, char *err, size_t errlen)
{
    s->wall0 = wall_now();
    s->pace_wall = s->wall0;
    s->pace_ms = sim_time_ms(s->sim);
    double last = s->wall0;
    uint32_t until = (uint32_t)(s->opt.until_s * 1000);
    int rc = 0;
    while (sim_time_ms(s->sim) < until && !stop_asked(s)) {
        bool done = script_turn(s);
        if (s->failed || s->ended || (done && sim_time_ms(s->sim) > 0)) break;
        if (one_ms(s, true) != 0) break;
        if (s->after_on) after_ms(s, &last);
    }
    ai_faulted(s); /* a fault in the AI's init or a command ends the run too */
    /* the AI, now idle, still sends the nodes it has changed a few a step,
     * and the radio delivers what is on its way: give both time (paced
     * like the rest, since a live botmon is still listening) */
    uint32_t t_end = sim_time_ms(s->sim);
    uint32_t settle_end = t_end + SETTLE_MS, flush_end = t_end + (uint32_t)(FLUSH_S * 1000);
    while (!s->failed && !s->ended && !stop_asked(s) && sim_time_ms(s->sim) < flush_end &&
           (sim_time_ms(s->sim) < settle_end || !radio_quiet(s))) {
        if (one_ms(s, true) != 0) break;
        if (s->after_on) after_ms(s, &last);
    }
    if (s->opt.progress) fputc('\n', stderr);
    s->res.sim_s = sim_time_ms(s->sim) / 1000.0;
    s->res.wall_s = wall_now() - s->wall0;
    if (!s->failed) {
        char msg[MAP_ERR_MAX];
        if (finish_outputs(s, msg, sizeof msg) != 0) set_err(s, msg);
    }
    if (s->failed) {
        snprintf(err, errlen, "%s", s->err);
        rc = -1;
    }
    return rc;
}

/* ---- results --------------------------------------------------------------------------- */

#define JUNCTION_TOL 100.0
#define OPENING_TOL 120.0

/* How many of the points have a node of `type` (its map position, in the
 * world) within tol. */
static int covered(const Session *s, double (*pts)[2], int n, uint8_t type, double tol)
{
    int found = 0;
    for (int k = 0; k < n; k++) {
        for (size_t i = 0; i < s->nnodes; i++) {
            double wx, wy;
            if (s->nodes[i].type != type) continue;
            to_world(s, s->nodes[i].x, s->nodes[i].y, &wx, &wy);
            if (hypot(wx - pts[k][0], wy - pts[k][1]) <= tol) {
                found++;
                break;
            }
        }
    }
    return found;
}

static void compute_results(Session *s)
{
    SessionResult *r = &s->res;
    memset(r->nodes, 0, sizeof r->nodes);
    double sum = 0, max = 0, dsum = 0, dmax = 0;
    size_t n = 0, dn = 0;
    for (size_t i = 0; i < s->nnodes; i++) {
        const RobotNode *nd = &s->nodes[i];
        if (nd->type < 4) r->nodes[nd->type]++;
        if (!s->truth[i].valid) continue;
        double wx, wy;
        to_world(s, nd->x, nd->y, &wx, &wy);
        double e = hypot(wx - s->truth[i].x, wy - s->truth[i].y);
        sum += e;
        if (e > max) max = e;
        n++;
        if (nd->type == ROBOT_NODE_DECISION) {
            dsum += e;
            if (e > dmax) dmax = e;
            dn++;
        }
    }
    r->node_err_mean = n ? sum / n : 0;
    r->node_err_max = max;
    r->decision_err_mean = dn ? dsum / dn : 0;
    r->decision_err_max = dmax;
    r->junctions = s->njunction;
    r->openings = s->nopening;
    r->junctions_found = covered(s, s->junction, s->njunction, ROBOT_NODE_DECISION, JUNCTION_TOL);
    r->openings_found = covered(s, s->opening, s->nopening, ROBOT_NODE_UNKNOWN, OPENING_TOL);
    r->loop_gap_cm = s->gap;
    r->collisions = sim_stats(s->sim)->collisions;
    r->refused = s->refused;
    r->refused_line = s->refused_line;
    r->interrupted = s->interrupted;
    r->interrupted_s = s->interrupted_ms / 1000.0;
}

static int add_point(double (**pts)[2], int *n, double x, double y)
{
    double(*np)[2] = realloc(*pts, (size_t)(*n + 1) * sizeof **pts);
    if (np == NULL) return -1;
    np[*n][0] = x;
    np[*n][1] = y;
    *pts = np;
    (*n)++;
    return 0;
}

/* The words of one truth line (comment cut, at most n). */
static int truth_words(char *line, char **w, int n)
{
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    int k = 0;
    for (char *save = NULL, *t = strtok_r(line, " \t\r", &save); t && k < n; t = strtok_r(NULL, " \t\r", &save))
        w[k++] = t;
    return k;
}

/* One truth line: 0, or -1 with the message (no FILE:LINE). */
static int truth_line(Session *s, char *line, char *msg, size_t msglen)
{
    char *w[6];
    int n = truth_words(line, w, 6);
    /* loop and start describe the floor to the scenario tests, and class
     * (rectilinear or angled) to tests/floors.sh: nothing to score here */
    if (n == 0 || strcmp(w[0], "loop") == 0 || strcmp(w[0], "start") == 0 || strcmp(w[0], "class") == 0) return 0;
    bool junction = strcmp(w[0], "junction") == 0, opening = strcmp(w[0], "opening") == 0;
    int first = junction ? 2 : 3; /* junction NAME X Y; opening BLOCK FACE X Y */
    if ((!junction && !opening) || n != first + 2) {
        snprintf(msg, msglen, "expected junction NAME X Y, opening BLOCK FACE X Y, loop, start or class");
        return -1;
    }
    const NumRange world = { 0, MAP_WORLD_CM, true, false };
    double x, y;
    char why[160];
    if (num_parse(w[first], world, &x, why, sizeof why) != 0 || num_parse(w[first + 1], world, &y, why, sizeof why) != 0) {
        snprintf(msg, msglen, "%s: %s", w[0], why);
        return -1;
    }
    int rc = junction ? add_point(&s->junction, &s->njunction, x, y) : add_point(&s->opening, &s->nopening, x, y);
    if (rc != 0) snprintf(msg, msglen, "out of memory");
    return rc;
}

int session_load_truth(Session *s, const char *path, char *err, size_t errlen)
{
    char *text;
    size_t len;
    if (infile_read(path, "--truth", INFILE_TRUTH, 0, &text, &len, err, errlen) != 0) return -1;
    int no = 0, rc = 0;
    for (char *save = NULL, *line = text; rc == 0 && line && *line; line = save) {
        char *nl = strchr(line, '\n');
        save = nl ? nl + 1 : NULL;
        if (nl) *nl = '\0';
        no++;
        char msg[300];
        if (truth_line(s, line, msg, sizeof msg) != 0) {
            snprintf(err, errlen, "%s:%d: %s", path, no, msg);
            rc = -1;
        }
    }
    free(text);
    return rc;
}

const SessionResult *session_result(Session *s)
{
    compute_results(s);
    return &s->res;
}

int session_command(Session *s, const char *line, const char *from, char *err, size_t errlen)
{
    SessionCmd c;
    char msg[256];
    int rc = session_cmd_parse(line, &c, msg, sizeof msg);
    const char *why = rc < 0 ? msg : rc == 0 ? "nothing to do (a blank line or a comment)" : NULL;
    if (why == NULL && c.at >= 0) why = "a live command is issued when it comes: no @SECONDS";
    if (why == NULL && (c.kind == SESSION_WAIT || c.kind == SESSION_IDLE))
        why = "wait and idle order the lines of a script; live, pause instead";
    if (why == NULL && c.kind == SESSION_AI && (s->opt.ai == NULL || s->opt.ai->command == NULL))
        why = s->opt.ai ? "the AI takes no commands" : "an AI command, but the run has no AI (--ai none)";
    if (why == NULL && c.kind == SESSION_AI && c.near && nearest_decision(s, c.x, c.y) < 0) {
        snprintf(msg, sizeof msg, "no decision node near %g %g yet", c.x, c.y);
        why = msg;
    }
    if (why) {
        snprintf(err, errlen, "%s", why);
        return -1;
    }
    if (c.kind != SESSION_AI) {
        char text[128];
        size_t n = strcspn(line, "#\r\n");
        snprintf(text, sizeof text, "%.*s", (int)(n < 120 ? n : 120), line);
        log_command(s, text, from);
    }
    c.line = 0;
    issue(s, &c, from);
    return 0;
}

Sim *session_sim(Session *s) { return s->sim; }
SimPose session_frame(const Session *s) { return frame_pose(s); }
uint32_t session_loops(const Session *s) { return s->res.loops_closed; }
bool session_ending(const Session *s) { return s->ended || s->failed || outfile_interrupted() != 0; }

bool session_reported_pose(const Session *s, double pose[3])
{
    if (!s->have_reported) return false;
    memcpy(pose, s->reported, sizeof s->reported);
    return true;
}

size_t session_graph(const Session *s, const RobotNode **nodes, const GraphTruth **truth)
{
    *nodes = s->nodes;
    *truth = s->truth;
    return s->nnodes;
}


/* Where the AI came from and what its steps cost (aiload.h), for the
 * report: the kind, the shared object and the content hash that name it
 * exactly, host time a step against ROBOT_STEP_MS, and its fault. */
static void report_ai(const Session *s, FILE *f)
{
    static const char *const kinds[] = { "none", "builtin", "object", "source" };
    const AiloadInfo *in = s->opt.ai_info;
    if (in && in->kind != AILOAD_NONE) {
        fprintf(f, "  \"ai_source\": {\"kind\": \"%s\", \"path\": ", kinds[in->kind]);
        json_string(f, in->kind == AILOAD_SOURCE ? in->source : in->path);
        fputs(", \"object\": ", f);
        json_string(f, in->path);
        fprintf(f, ", \"hash\": \"%s\"},\n", in->hash);
        AiloadStats st = aiload_stats();
        fprintf(f, "  \"ai_cost\": {\"steps\": %llu, \"step_us_mean\": %.1f, \"step_us_max\": %.1f, "
                   "\"budget_us\": %d, \"overruns\": %llu",
                (unsigned long long)st.steps, st.mean_us, st.max_us, ROBOT_STEP_MS * 1000, (unsigned long long)st.overruns);
        if (st.instr_counted) fprintf(f, ", \"instructions_mean\": %.0f, \"instructions_max\": %.0f", st.mean_instr, st.max_instr);
        fputs("},\n", f);
    }
    if (s->res.ai_fault[0]) {
        fputs("  \"ai_fault\": {\"message\": ", f);
        json_string(f, s->res.ai_fault);
        fprintf(f, ", \"sim_seconds\": %.3f},\n", s->res.ai_fault_s);
    }
}

static void report_to(Session *s, FILE *f)
{
    const SessionResult *r = session_result(s);
    const SimStats *st = sim_stats(s->sim);
    SimPose end = sim_pose(s->sim);
    fprintf(f, "{\n");
    fputs("  \"map\": ", f);
    json_string(f, s->world->source);
    fputs(",\n", f);
    fprintf(f, "  \"seed\": %llu,\n  \"noise\": %g,\n", (unsigned long long)s->sim->opt.seed, s->sim->opt.noise);
    const SimOptions *o = &s->sim->opt;
    SimPose sp = sim_start(s->sim);
    fprintf(f, "  \"faults\": {\"ir_noise\": %g, \"dark\": %g, \"slip\": %g, \"sonar_loss\": %g, \"gaps\": %g, "
               "\"gap_cm\": %g, \"start_jitter\": [%g, %g]",
            o->ir_noise, o->dark, o->slip, o->sonar_loss, o->gaps, o->gap_cm, o->jitter_cm, o->jitter_deg);
    if (o->robot_scale != 1.0) fprintf(f, ", \"robot_scale\": %g", o->robot_scale); /* only when set: --robot-scale */
    fputs("},\n", f);
    fprintf(f, "  \"start_pose\": [%.1f, %.1f, %.1f],\n", sp.x, sp.y, sp.heading);
    fputs("  \"ai\": ", f);
    json_string(f, s->opt.ai ? s->opt.ai->name : "none");
    fputs(",\n", f);
    report_ai(s, f);
    fprintf(f, "  \"body\": \"%s\",\n", s->hil ? "firmware" : "direct");
    if (s->hil) {
        HilStats hs;
        hil_stats(s->hil, &hs);
        fprintf(f, "  \"firmware\": {\"ai_steps\": %u, \"pings\": %u, \"echoes\": %u, \"mouse_packets\": %u, "
                   "\"mouse_overflows\": %u, \"mouse_frame_errors\": %u, \"mouse_counts\": [%ld, %ld], \"move_timeouts\": %u, \"monitor_flags\": %u, "
                   "\"nodes_sent\": %u, \"node_resends\": %u, \"nodes_refused\": %u, \"chip_errors\": %u},\n",
                hs.ai_steps, hs.pings, hs.echoes, hs.mouse_packets, hs.mouse_overflows, hs.mouse_frame_errors, (long)hs.mouse_x,
                (long)hs.mouse_y, hs.mv_timeouts,
                hs.monitor, hs.nodes_sent, hs.node_resends, hs.nodes_refused, hs.chip_errors);
    }
    fprintf(f, "  \"sim_seconds\": %.3f,\n  \"wall_seconds\": %.3f,\n  \"realtime_factor\": %.1f,\n", r->sim_s, r->wall_s,
            r->wall_s > 0 ? r->sim_s / r->wall_s : 0.0);
    fprintf(f, "  \"ticks\": %u,\n  \"distance_cm\": %.1f,\n  \"collisions\": %u,\n  \"contact_ms\": %u,\n",
            sim_time_ms(s->sim), st->distance_cm, st->collisions, st->contact_ms);
    fprintf(f, "  \"nodes\": {\"total\": %zu, \"landmark\": %u, \"decision\": %u, \"unknown\": %u},\n", s->nnodes,
            r->nodes[ROBOT_NODE_LANDMARK], r->nodes[ROBOT_NODE_DECISION], r->nodes[ROBOT_NODE_UNKNOWN]);
    fprintf(f, "  \"loops_closed\": %u,\n  \"loop_gap_cm\": %.1f,\n", r->loops_closed, r->loop_gap_cm);
    fprintf(f, "  \"node_error_cm\": {\"mean\": %.1f, \"max\": %.1f},\n", r->node_err_mean, r->node_err_max);
    fprintf(f, "  \"decision_error_cm\": {\"mean\": %.1f, \"max\": %.1f},\n", r->decision_err_mean,
            r->decision_err_max);
    if (s->njunction || s->nopening) {
        fprintf(f, "  \"truth\": {\"junctions\": %d, \"junctions_found\": %d, \"openings\": %d, \"openings_found\": %d},\n",
                r->junctions, r->junctions_found, r->openings, r->openings_found);
    }
    fprintf(f, "  \"navigations\": %u,\n  \"navigations_ok\": %u,\n", r->navigations, r->navigations_ok);
    fprintf(f, "  \"goal\": %d,\n  \"goal_reached\": %s,\n  \"goal_error_cm\": %.1f,\n", r->goal,
            r->goal_reached ? "true" : "false", r->goal_reached ? r->goal_err_cm : -1.0);
    fprintf(f, "  \"last_status\": %u,\n", r->last_status);
    fprintf(f, "  \"end_pose\": [%.1f, %.1f, %.1f],\n", end.x, end.y, end.heading);
    fprintf(f, "  \"sensors\": {\"ir_readings\": %u, \"sonar_pings\": %u, \"mouse_counts\": [%lld, %lld], \"mouse_lost_ms\": %u},\n",
            st->ir_readings, st->sonar_pings, (long long)st->mouse_x, (long long)st->mouse_y, st->mouse_lost_ms);
    if (s->refused) {
        char words[96];
        command_format(&s->refused_cmd, words, sizeof words);
        fprintf(f, "  \"refused\": {\"count\": %u, \"line\": %d, \"command\": ", s->refused, s->refused_line);
        json_string(f, words);
        fputs("},\n", f);
    }
    if (s->interrupted) {
        fprintf(f, "  \"interrupted\": {\"signal\": \"%s\", \"sim_seconds\": %.3f},\n",
                outfile_signal_name(s->interrupted), s->interrupted_ms / 1000.0);
    }
    if (s->radio) {
        const RadioStats *rs = radio_stats(s->radio);
        fprintf(f, "  \"radio\": {\"to_pc\": {\"packets\": %u, \"lost\": %u, \"corrupted\": %u}, "
                   "\"to_robot\": {\"packets\": %u, \"lost\": %u, \"corrupted\": %u}, \"delivered\": %s}\n",
                rs->to_pc.packets, rs->to_pc.lost, rs->to_pc.corrupted, rs->to_robot.packets, rs->to_robot.lost,
                rs->to_robot.corrupted, radio_quiet(s) ? "true" : "false");
    } else {
        fprintf(f, "  \"radio\": null\n");
    }
    fprintf(f, "}\n");
}

/* One output alone: opened, filled by fill(), committed (or discarded). */
static int write_one(Session *s, const char *path, int (*fill)(Session *, FILE *), char *err, size_t errlen)
{
    OutFile *o = outfile_open(path, err, errlen);
    if (o == NULL) return -1;
    if (fill(s, outfile_stream(o)) != 0) {
        snprintf(err, errlen, "%s: cannot write", path);
        outfile_discard(o);
        return -1;
    }
    return outfile_close(o, err, errlen);
}

static int report_fill(Session *s, FILE *f)
{
    report_to(s, f);
    return 0;
}

static int graph_to(Session *s, FILE *f)
{
    SimPose st = frame_pose(s);
    GraphTruth origin = { .valid = true, .x = st.x, .y = st.y, .heading = st.heading };
    return graph_io_write(f, s->nodes, s->nnodes, s->truth, &origin);
}

int session_write_report(Session *s, const char *path, char *err, size_t errlen)
{
    return write_one(s, path, report_fill, err, errlen);
}

int session_write_graph(Session *s, const char *path, char *err, size_t errlen)
{
    return write_one(s, path, graph_to, err, errlen);
}

static DrawView graph_view(const Session *s) { return s->dp->view_fit(s->world, 100, 80); }

static void graph_picture(Session *s, Draw *d)
{
    s->dp->grid(d, 100);
    draw_world_layer(s, d, NULL);
    draw_scene(s, d, true);
}

int session_write_graph_png(Session *s, const char *path, char *err, size_t errlen)
{
    if (s->dp == NULL && (s->dp = plugin_draw(err, errlen)) == NULL) return -1;
    Draw *d = s->dp->begin(path, graph_view(s), err, errlen);
    if (d == NULL) return -1;
    graph_picture(s, d);
    return s->dp->end(d, err, errlen);
}

/* ---- session_run's outputs: all or nothing ---------------------------------------------- */

enum { OUT_REPORT, OUT_GRAPH, OUT_PNG, OUT_LCD, OUT_N };

/* Reserve every output now, so that a path that cannot be written, one
 * that is an input or another output, or a --graph-png x.bmp fails before
 * the run, not after it (the picture's type and size checked by the
 * drawing code itself). */
static int reserve_outputs(Session *s, char *err, size_t errlen)
{
    const char *paths[OUT_N] = { s->opt.report_path, s->opt.graph_path, s->opt.graph_png_path, s->opt.lcd_path };
    if (paths[OUT_LCD] && !s->opt.firmware) {
        snprintf(err, errlen, "%s: there is an LCD only with --firmware", paths[OUT_LCD]);
        return -1;
    }
    if (paths[OUT_PNG] && s->dp->check(paths[OUT_PNG], graph_view(s), err, errlen) != 0) return -1;
    for (int k = 0; k < OUT_N; k++) {
        if (paths[k] == NULL) continue;
        s->out[k] = outfile_open(paths[k], err, errlen);
        if (s->out[k] == NULL) return -1;
    }
    return 0;
}

static void drop_outputs(Session *s)
{
    outfile_discard(s->log_out);
    s->log_out = NULL;
    s->log = NULL;
    for (int k = 0; k < OUT_N; k++) {
        outfile_discard(s->out[k]);
        s->out[k] = NULL;
    }
}

/* Write output k into its reserved file. */
static int fill_output(Session *s, int k, char *err, size_t errlen)
{
    OutFile *o = s->out[k];
    if (k == OUT_PNG) {
        Draw *d = s->dp->begin_into(o, outfile_name(o), graph_view(s), err, errlen);
        if (d == NULL) return -1;
        graph_picture(s, d);
        return s->dp->end(d, err, errlen);
    }
    if (k == OUT_LCD) return s->dp->lcd_png_into(o, hil_lcd(s->hil), HIL_LCD_SCALE, err, errlen);
    int rc = k == OUT_REPORT ? report_fill(s, outfile_stream(o)) : graph_to(s, outfile_stream(o));
    if (rc != 0) snprintf(err, errlen, "%s: cannot write", outfile_name(o));
    return rc;
}

/* Fill the outputs, then commit them all together with the logs
 * (outfile_commit: all renamed with the signals blocked, or none). */
static int finish_outputs(Session *s, char *err, size_t errlen)
{
    for (int k = 0; k < OUT_N; k++) {
        if (s->out[k] && fill_output(s, k, err, errlen) != 0) return -1;
    }
    OutFile *all[OUT_N + 3] = { s->log_out };
    if (s->radio && radio_record_end(s->radio, &all[1], err, errlen) != 0) return -1;
    if (s->video && s->vp->finish(s->video, err, errlen) != 0) {
        outfile_discard(all[1]); /* the radio log, ended: nobody else holds it now */
        return -1;
    }
    for (int k = 0; k < OUT_N; k++) all[2 + k] = s->out[k];
    all[OUT_N + 2] = s->video ? s->vp->output(s->video) : NULL; /* finished: video_free leaves it alone */
    s->log_out = NULL;
    s->log = NULL;
    memset(s->out, 0, sizeof s->out);
    return outfile_commit(all, OUT_N + 3, err, errlen);
}

int session_write_lcd_png(Session *s, const char *path, char *err, size_t errlen)
{
    if (s->hil == NULL) {
        snprintf(err, errlen, "%s: there is an LCD only with --firmware", path);
        return -1;
    }
    return hil_write_lcd_png(s->hil, path, err, errlen);
}

void session_print_summary(Session *s, FILE *f)
{
    const SessionResult *r = session_result(s);
    if (r->ai_fault[0]) fprintf(f, "botsim: %s at %.3f s simulated; the run ended there\n", r->ai_fault, r->ai_fault_s);
    fprintf(f, "botsim: %.1f s simulated in %.2f s (%.0fx real time), %.1f m travelled, %u collisions\n", r->sim_s,
            r->wall_s, r->wall_s > 0 ? r->sim_s / r->wall_s : 0.0, sim_stats(s->sim)->distance_cm / 100, r->collisions);
    fprintf(f, "botsim: %zu nodes (%u decision, %u landmark, %u unknown), %u loops closed", s->nnodes,
            r->nodes[ROBOT_NODE_DECISION], r->nodes[ROBOT_NODE_LANDMARK], r->nodes[ROBOT_NODE_UNKNOWN], r->loops_closed);
    if (r->loops_closed > 0) fprintf(f, " (last gap %.1f cm)", r->loop_gap_cm);
    fputc('\n', f);
    /* an error over no nodes would be a made-up 0 */
    if (s->nnodes > 0)
        fprintf(f, "botsim: node error against the truth: mean %.1f cm, max %.1f cm\n", r->node_err_mean, r->node_err_max);
    if (s->hil) {
        HilStats hs;
        hil_stats(s->hil, &hs);
        fprintf(f, "botsim: firmware: %u AI steps, %u pings (%u echoes), %u mouse packets, %u move timeouts, %u nodes refused\n",
                hs.ai_steps, hs.pings, hs.echoes, hs.mouse_packets, hs.mv_timeouts, hs.nodes_refused);
    }
    if (r->refused) {
        char words[96], where[300] = "its default command";
        command_format(&s->refused_cmd, words, sizeof words);
        if (r->refused_line > 0) snprintf(where, sizeof where, "%s:%d", s->script_name, r->refused_line);
        else if (s->opt.radio_pty) snprintf(where, sizeof where, "the radio or its default command");
        fprintf(f, "botsim: the AI refused %u command%s, first '%s' (%s)\n", r->refused, r->refused == 1 ? "" : "s",
                words, where);
    }
    if (r->interrupted) {
        fprintf(f, "botsim: interrupted by %s at %.3f s simulated: the outputs hold the run up to then\n",
                outfile_signal_name(r->interrupted), r->interrupted_s);
    }
    if (r->navigations) {
        fprintf(f, "botsim: %u navigations, %u reached within 50 cm; last goal %d %s (%.1f cm)\n", r->navigations,
                r->navigations_ok, r->goal, r->goal_reached ? "reached" : "not reached",
                r->goal_reached ? r->goal_err_cm : -1.0);
    }
}
