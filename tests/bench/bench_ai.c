/*
 * bench_ai - what the AI costs on the target, in instructions.
 *
 * The C167 runs about 20 million instructions a second and the AI gets a
 * step every 35 ms, so a step has some 700,000 instructions of the
 * processor at most, shared with the firmware; the aim is a worst step
 * well under 100,000.  Counting them: valgrind's callgrind counts every
 * instruction executed, exactly and repeatably, but the simulator would
 * run a hundred times slower under it.  So the bench works in two passes:
 *
 *   1. Record (native): the thesis's mapping job - maps/vansco.map with
 *      maps/vansco.commands, noise 1, as botsim runs it - with a
 *      recording body installed around every AI call (init, each step,
 *      each command): it forwards to the simulator's body and logs every
 *      value the AI read and every command it gave.  The AI sees nothing
 *      of it.
 *   2. Replay (this program again, under callgrind): the same AI, fed the
 *      recorded values, no simulator.  Every API call the AI makes is
 *      checked against the record, so the replay is the same run, step for
 *      step (it stops if it is not).  Collection is on only inside
 *      ai_step(); after each step the replay asks callgrind for its running
 *      total (the monitor command "status internal", which prints it to
 *      the log; a dump per step would cost a hundred times more), and the
 *      differences are the steps' counts.  The API calls are counted up to
 *      the host's dispatch table (a call and a few loads, about what a
 *      firmware call costs) plus the replay's own few instructions a call;
 *      an empty measured region is subtracted.  Where the cost goes comes
 *      from one callgrind dump of all the steps.  Then a shortest-path
 *      search over a full pool - a 20 x 20 grid of 400 nodes, corner to
 *      corner, every node settled - with ai_path_start and each ai_path_step
 *      measured; and the same on the graph the run mapped.  Last, the
 *      dearest step the run's graph does not reach: a junction met with
 *      the pool all but full of other loops' junctions, every one a
 *      candidate clone (a small scripted body drives it).
 *
 * The counts are host (x86-64, gcc -O2) instructions, a proxy for the
 * C167's: the C167 is a 16-bit machine, so the AI's 32-bit arithmetic
 * (odometry, the IR slope, path costs) takes it two or more instructions
 * where the host takes one, and gcc vectorises a few loops (ai_path_start's
 * initialisation) that the C167 runs an element at a time; read the
 * figures as the right order of magnitude, with a factor of two or three
 * as the margin to keep.  Figures only: nothing passes or fails.  Without
 * valgrind the bench says so and prints the record's figures only.
 *
 *   bench_ai                   both passes, from the repository root
 *   bench_ai --record TRACE    pass 1 only, the record kept in TRACE
 *   bench_ai --replay TRACE [--per-step]
 *                              pass 2 (under callgrind; --per-step asks for
 *                              the running totals), e.g. by hand:
 *     valgrind --tool=callgrind --collect-atstart=no build/bench/bench_ai --replay TRACE
 *     callgrind_annotate callgrind.out.<pid>    (the cost of all steps by function)
 */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#include <valgrind/valgrind.h>
#define HAVE_CALLGRIND 1
#endif
#endif
#ifndef HAVE_CALLGRIND
#define CALLGRIND_TOGGLE_COLLECT
#define CALLGRIND_DUMP_STATS_AT(label) ((void)(label))
#define VALGRIND_MONITOR_COMMAND(command) ((void)(command))
#endif

#include "ai/ai.h"
#include "ai/ai_internal.h"
#include "api/host/robot_platform.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "sim/run/session.h"
#include "sim/sim.h"

/* ---- the trace: every value the AI read, every command it gave ------------ */

enum {
    T_INIT = 1, T_STEP, T_CMD, T_CMDDATA, T_TICKS, T_GO, T_GO_T, T_STOP, T_TURN, T_MVBLOCK, T_MVRESET, T_IR,
    T_BUMPS, T_SE, T_SERESET, T_SNRBLOCK, T_SNRRESET, T_SNRFWD, T_SNRDIST, T_SNR3, T_SNRKIND, T_BEEP, T_NODE,
    T_STATUS, T_TEXT, T_MOUSE,
};

typedef struct Entry {
    uint8_t tag, a;
    uint16_t b;
} Entry;

static Entry *trace;
static size_t ntrace, captrace;

static void put(uint8_t tag, uint8_t a, uint16_t b)
{
    if (ntrace == captrace) {
        captrace = captrace ? 2 * captrace : 1 << 20;
        trace = realloc(trace, captrace * sizeof *trace);
        if (trace == NULL) {
            fprintf(stderr, "bench_ai: out of memory\n");
            exit(1);
        }
    }
    trace[ntrace++] = (Entry){ tag, a, b };
}

/* ---- pass 1: the recording body --------------------------------------------- */

static const RobotPlatform *orig; /* the simulator's body */
#define FWD(fn, ...) (orig->fn ? orig->fn(orig->ctx, __VA_ARGS__) : 0)
#define FWD0(fn) (orig->fn ? orig->fn(orig->ctx) : 0)

static uint32_t r_ticks(void *c)
{
    (void)c;
    uint32_t v = FWD0(ticks);
    put(T_TICKS, 0, (uint16_t)v);
    put(T_TICKS, 1, (uint16_t)(v >> 16));
    return v;
}
static void r_go(void *c, int8_t s, int8_t a)
{
    (void)c;
    put(T_GO, (uint8_t)s, (uint16_t)(uint8_t)a);
    if (orig->go) orig->go(orig->ctx, s, a);
}
static void r_go_ticks(void *c, int8_t s, int16_t t)
{
    (void)c;
    put(T_GO_T, (uint8_t)s, (uint16_t)t);
    if (orig->go_ticks) orig->go_ticks(orig->ctx, s, t);
}
static void r_all_stop(void *c)
{
    (void)c;
    put(T_STOP, 0, 0);
    if (orig->all_stop) orig->all_stop(orig->ctx);
}
static void r_turn(void *c, int16_t t)
{
    (void)c;
    put(T_TURN, 0, (uint16_t)t);
    if (orig->turn) orig->turn(orig->ctx, t);
}
static bool r_mv_blocking(void *c)
{
    (void)c;
    bool v = FWD0(mv_blocking);
    put(T_MVBLOCK, 0, v);
    return v;
}
static void r_mv_reset(void *c)
{
    (void)c;
    put(T_MVRESET, 0, 0);
    if (orig->mv_reset) orig->mv_reset(orig->ctx);
}
static uint8_t r_ir(void *c, int which)
{
    (void)c;
    uint8_t v = orig->ir ? orig->ir(orig->ctx, which) : IR_NONE;
    put(T_IR, (uint8_t)which, v);
    return v;
}
static uint8_t r_bumps(void *c)
{
    (void)c;
    uint8_t v = FWD0(bumps);
    put(T_BUMPS, 0, v);
    return v;
}
static int16_t r_se_get(void *c, int k)
{
    (void)c;
    int16_t v = FWD(se_get, k);
    put(T_SE, (uint8_t)k, (uint16_t)v);
    return v;
}
static void r_se_reset(void *c, int k)
{
    (void)c;
    put(T_SERESET, (uint8_t)k, 0);
    if (orig->se_reset) orig->se_reset(orig->ctx, k);
}
static bool r_snr_blocking(void *c)
{
    (void)c;
    bool v = FWD0(snr_blocking);
    put(T_SNRBLOCK, 0, v);
    return v;
}
static void r_snr_reset(void *c)
{
    (void)c;
    put(T_SNRRESET, 0, 0);
    if (orig->snr_reset) orig->snr_reset(orig->ctx);
}
static void r_snr_forward(void *c)
{
    (void)c;
    put(T_SNRFWD, 0, 0);
    if (orig->snr_forward) orig->snr_forward(orig->ctx);
}
static bool r_snr_distance(void *c, int16_t *d)
{
    (void)c;
    int16_t v = 0;
    bool ok = orig->snr_distance ? orig->snr_distance(orig->ctx, &v) : false;
    if (ok) *d = v;
    put(T_SNRDIST, ok, (uint16_t)v);
    return ok;
}
static void r_snr_3point(void *c)
{
    (void)c;
    put(T_SNR3, 0, 0);
    if (orig->snr_3point) orig->snr_3point(orig->ctx);
}
static void r_snr_kinds(void *c, int16_t k[3])
{
    (void)c;
    if (orig->snr_kinds) orig->snr_kinds(orig->ctx, k);
    else k[0] = k[1] = k[2] = SNR_NONE;
    for (int i = 0; i < 3; i++) put(T_SNRKIND, (uint8_t)i, (uint16_t)k[i]);
}
static void r_beep(void *c, int16_t n, int16_t d)
{
    (void)c;
    put(T_BEEP, 0, (uint16_t)n);
    if (orig->beep) orig->beep(orig->ctx, n, d);
}
static void r_send_node(void *c, const RobotNode *n)
{
    (void)c;
    put(T_NODE, n->type, n->id);
    if (orig->send_node) orig->send_node(orig->ctx, n);
}
static void r_send_status(void *c, uint8_t s, uint16_t arg)
{
    (void)c;
    put(T_STATUS, s, arg);
    if (orig->send_status) orig->send_status(orig->ctx, s, arg);
}
static void r_send_text(void *c, const char *t)
{
    (void)c;
    put(T_TEXT, 0, 0);
    if (orig->send_text) orig->send_text(orig->ctx, t);
}
static int16_t r_mouse(void *c, int axis)
{
    (void)c;
    int16_t v = FWD(mouse, axis);
    put(T_MOUSE, (uint8_t)axis, (uint16_t)v);
    return v;
}

static const RobotPlatform recorder = {
    .ticks = r_ticks,
    .go = r_go,
    .go_ticks = r_go_ticks,
    .all_stop = r_all_stop,
    .turn = r_turn,
    .mv_blocking = r_mv_blocking,
    .mv_reset = r_mv_reset,
    .ir = r_ir,
    .bumps = r_bumps,
    .se_get = r_se_get,
    .se_reset = r_se_reset,
    .snr_blocking = r_snr_blocking,
    .snr_reset = r_snr_reset,
    .snr_forward = r_snr_forward,
    .snr_distance = r_snr_distance,
    .snr_3point = r_snr_3point,
    .snr_kinds = r_snr_kinds,
    .beep = r_beep,
    .send_node = r_send_node,
    .send_status = r_send_status,
    .send_text = r_send_text,
    .mouse = r_mouse,
};

static uint32_t *step_ms; /* the simulated time of each step */
static size_t nsteps, capsteps;
static bool loaded;       /* the session loaded a graph: not replayable here */

#define AROUND(call)                                                                                                   \
    do {                                                                                                               \
        orig = robot_platform_get();                                                                                   \
        robot_platform_set(&recorder);                                                                                 \
        call;                                                                                                          \
        robot_platform_set(orig);                                                                                      \
    } while (0)

static void rec_init(void)
{
    put(T_INIT, 0, 0);
    AROUND(ai_init());
}

static void rec_step(void)
{
    if (nsteps == capsteps) {
        capsteps = capsteps ? 2 * capsteps : 65536;
        step_ms = realloc(step_ms, capsteps * sizeof *step_ms);
        if (step_ms == NULL) exit(1);
    }
    const RobotPlatform *p = robot_platform_get();
    step_ms[nsteps++] = p && p->ticks ? p->ticks(p->ctx) : 0;
    put(T_STEP, 0, 0);
    AROUND(ai_step());
}

static void rec_command(const RobotCommand *c)
{
    put(T_CMD, c->op, c->node);
    put(T_CMDDATA, c->dir, (uint16_t)(c->side << 8 | c->param));
    put(T_CMDDATA, 0, (uint16_t)c->value);
    AROUND(ai_command(c));
}

static bool rec_load(const RobotNode *nodes, uint16_t count)
{
    loaded = true;
    bool ok;
    AROUND(ok = ai_load(nodes, count));
    return ok;
}

static const RobotAi recorded_ai = { .abi = ROBOT_AI_ABI, .name = "topo", .init = rec_init, .step = rec_step, .command = rec_command, .load = rec_load };

typedef struct Run {
    double sim_s, cpu_s;
    uint32_t nodes, loops;
} Run;

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static int record(Run *out)
{
    char err[MAP_ERR_MAX];
    MapWorld w;
    Qt *qt;
    if (map_load_tree("maps/vansco.map", &w, &qt, err, sizeof err) != 0) {
        fprintf(stderr, "bench_ai: %s (run from the repository root)\n", err);
        return -1;
    }
    SimRobot *r = sim_robot_load("maps/robot.map", err, sizeof err);
    Sim *sim = r ? sim_create(&w, qt, r, NULL, NULL, err, sizeof err) : NULL;
    FILE *script = fopen("maps/vansco.commands", "r");
    if (sim == NULL || script == NULL) {
        fprintf(stderr, "bench_ai: %s\n", sim == NULL ? err : "maps/vansco.commands: cannot open");
        return -1;
    }
    SessionOptions o = session_options_default();
    o.ai = &recorded_ai;
    double c0 = cpu_now();
    Session *s = session_create(sim, r, &w, &o, script, "maps/vansco.commands", NULL, 0, NULL, err, sizeof err);
    fclose(script);
    int rc = s && session_run(s, err, sizeof err) == 0 ? 0 : -1;
    out->cpu_s = cpu_now() - c0;
    if (rc != 0) {
        fprintf(stderr, "bench_ai: %s\n", err);
    } else {
        const SessionResult *res = session_result(s);
        out->sim_s = res->sim_s;
        out->nodes = res->nodes[1] + res->nodes[2] + res->nodes[3];
        out->loops = res->loops_closed;
    }
    session_free(s);
    sim_free(sim);
    sim_robot_free(r);
    qt_free(qt);
    map_world_free(&w);
    return rc;
}

/* ---- pass 2: the replaying body (under callgrind) --------------------------- */

static size_t cursor;

static _Noreturn void diverged(uint8_t tag, uint8_t a, uint16_t b)
{
    const Entry *e = cursor < ntrace ? &trace[cursor] : NULL;
    fprintf(stderr, "bench_ai: the replay left the record at entry %zu: the AI did %u/%u/%u, the record has %d/%d/%d\n",
            cursor, tag, a, b, e ? e->tag : -1, e ? e->a : -1, e ? e->b : -1);
    exit(3);
}

/* The next entry must be this getter's: its value. */
static uint16_t get(uint8_t tag, uint8_t a)
{
    if (cursor >= ntrace || trace[cursor].tag != tag || trace[cursor].a != a) diverged(tag, a, 0);
    return trace[cursor++].b;
}

/* The next entry must be this very command. */
static void did(uint8_t tag, uint8_t a, uint16_t b)
{
    if (cursor >= ntrace || trace[cursor].tag != tag || trace[cursor].a != a || trace[cursor].b != b)
        diverged(tag, a, b);
    cursor++;
}

static uint32_t p_ticks(void *c)
{
    (void)c;
    uint32_t lo = get(T_TICKS, 0);
    return lo | (uint32_t)get(T_TICKS, 1) << 16;
}
static void p_go(void *c, int8_t s, int8_t a) { (void)c, did(T_GO, (uint8_t)s, (uint16_t)(uint8_t)a); }
static void p_go_ticks(void *c, int8_t s, int16_t t) { (void)c, did(T_GO_T, (uint8_t)s, (uint16_t)t); }
static void p_all_stop(void *c) { (void)c, did(T_STOP, 0, 0); }
static void p_turn(void *c, int16_t t) { (void)c, did(T_TURN, 0, (uint16_t)t); }
static bool p_mv_blocking(void *c) { return (void)c, get(T_MVBLOCK, 0) != 0; }
static void p_mv_reset(void *c) { (void)c, did(T_MVRESET, 0, 0); }
static uint8_t p_ir(void *c, int which) { return (void)c, (uint8_t)get(T_IR, (uint8_t)which); }
static uint8_t p_bumps(void *c) { return (void)c, (uint8_t)get(T_BUMPS, 0); }
static int16_t p_se_get(void *c, int k) { return (void)c, (int16_t)get(T_SE, (uint8_t)k); }
static void p_se_reset(void *c, int k) { (void)c, did(T_SERESET, (uint8_t)k, 0); }
static bool p_snr_blocking(void *c) { return (void)c, get(T_SNRBLOCK, 0) != 0; }
static void p_snr_reset(void *c) { (void)c, did(T_SNRRESET, 0, 0); }
static void p_snr_forward(void *c) { (void)c, did(T_SNRFWD, 0, 0); }
static bool p_snr_distance(void *c, int16_t *d)
{
    (void)c;
    if (cursor >= ntrace || trace[cursor].tag != T_SNRDIST) diverged(T_SNRDIST, 0, 0);
    const Entry *e = &trace[cursor++];
    if (e->a) *d = (int16_t)e->b;
    return e->a != 0;
}
static void p_snr_3point(void *c) { (void)c, did(T_SNR3, 0, 0); }
static void p_snr_kinds(void *c, int16_t k[3])
{
    (void)c;
    for (int i = 0; i < 3; i++) k[i] = (int16_t)get(T_SNRKIND, (uint8_t)i);
}
static void p_beep(void *c, int16_t n, int16_t d) { (void)c, (void)d, did(T_BEEP, 0, (uint16_t)n); }
static void p_send_node(void *c, const RobotNode *n) { (void)c, did(T_NODE, n->type, n->id); }
static void p_send_status(void *c, uint8_t s, uint16_t arg) { (void)c, did(T_STATUS, s, arg); }
static void p_send_text(void *c, const char *t) { (void)c, (void)t, did(T_TEXT, 0, 0); }
static int16_t p_mouse(void *c, int axis) { return (void)c, (int16_t)get(T_MOUSE, (uint8_t)axis); }

static const RobotPlatform player = {
    .ticks = p_ticks,
    .go = p_go,
    .go_ticks = p_go_ticks,
    .all_stop = p_all_stop,
    .turn = p_turn,
    .mv_blocking = p_mv_blocking,
    .mv_reset = p_mv_reset,
    .ir = p_ir,
    .bumps = p_bumps,
    .se_get = p_se_get,
    .se_reset = p_se_reset,
    .snr_blocking = p_snr_blocking,
    .snr_reset = p_snr_reset,
    .snr_forward = p_snr_forward,
    .snr_distance = p_snr_distance,
    .snr_3point = p_snr_3point,
    .snr_kinds = p_snr_kinds,
    .beep = p_beep,
    .send_node = p_send_node,
    .send_status = p_send_status,
    .send_text = p_send_text,
    .mouse = p_mouse,
};

static bool per_step; /* ask callgrind for its running total after each measured region */

/* The end of a measured region: callgrind's running total to the log. */
static void mark(void)
{
    if (per_step) VALGRIND_MONITOR_COMMAND("status internal");
}

/* Shortest path from `from` to `to`: ai_path_start, then each ai_path_step. */
static void measure_search(uint16_t from, uint16_t to)
{
    if (per_step) fprintf(stderr, "bench_ai: search\n");
    CALLGRIND_TOGGLE_COLLECT;
    ai_path_start(from, to);
    CALLGRIND_TOGGLE_COLLECT;
    mark();
    bool done = false;
    while (!done) {
        CALLGRIND_TOGGLE_COLLECT;
        done = ai_path_step();
        CALLGRIND_TOGGLE_COLLECT;
        mark();
    }
}

static int read_trace(const char *path)
{
    FILE *f = fopen(path, "rb");
    long size = -1;
    if (f && fseek(f, 0, SEEK_END) == 0) size = ftell(f);
    if (f == NULL || size < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fprintf(stderr, "bench_ai: %s: cannot read\n", path);
        return -1;
    }
    ntrace = (size_t)size / sizeof *trace;
    trace = malloc(ntrace * sizeof *trace + 1);
    if (trace == NULL || fread(trace, sizeof *trace, ntrace, f) != ntrace) {
        fprintf(stderr, "bench_ai: %s: cannot read\n", path);
        return -1;
    }
    fclose(f);
    return 0;
}

static int write_trace(const char *path)
{
    FILE *f = fopen(path, "wb");
    if (f == NULL || fwrite(trace, sizeof *trace, ntrace, f) != ntrace || fclose(f) != 0) {
        fprintf(stderr, "bench_ai: %s: cannot write\n", path);
        return -1;
    }
    return 0;
}

/* A junction met with the pool all but full of other loops' junctions
 * along the way: the mapper's decision then looks at every one of them
 * for a clone to link (the dearest step there is).  A small scripted
 * body: a wall on the right that ends, a scan that finds hallways all
 * round, encoders that count what the AI drives. */
typedef struct Synth {
    int8_t speed;
    int32_t um;     /* travel not yet a whole tick */
    int16_t ticks;
    uint8_t right;
    int scan_left;
} Synth;

static Synth syn;
static uint8_t s_ir(void *c, int which) { return which == RP_IR_RIGHT ? ((Synth *)c)->right : IR_NONE; }
static int16_t s_se_get(void *c, int k) { return (void)k, ((Synth *)c)->ticks; }
static void s_go(void *c, int8_t speed, int8_t angle) { (void)angle, ((Synth *)c)->speed = speed; }
static void s_all_stop(void *c) { ((Synth *)c)->speed = 0; }
static void s_snr_3point(void *c) { ((Synth *)c)->scan_left = 3; }
static bool s_snr_blocking(void *c) { return ((Synth *)c)->scan_left > 0; }
static void s_snr_kinds(void *c, int16_t k[3])
{
    (void)c;
    k[0] = k[1] = k[2] = SNR_HALLWAY;
}

static const RobotPlatform synth = {
    .ctx = &syn, .ir = s_ir, .se_get = s_se_get, .go = s_go, .all_stop = s_all_stop,
    .snr_3point = s_snr_3point, .snr_blocking = s_snr_blocking, .snr_kinds = s_snr_kinds,
};

static void measure_full_pool_decision(void)
{
    memset(&syn, 0, sizeof syn);
    syn.right = 35;
    robot_platform_set(&synth);
    ai_init();
    for (int i = 0; i < AI_POOL - 2; i++) {
        uint16_t id = ai_graph_new(ROBOT_NODE_DECISION);
        AiNode *n = ai_graph_node(id);
        n->loop = 99;
        n->x = (int16_t)(100 + i % 40 * 5); /* ahead and to the left, all within reach */
        n->y = (int16_t)(i / 40 * 3);
        n->dirty = false;
    }
    RobotCommand map = { .op = ROBOT_CMD_MAP, .side = ROBOT_SIDE_RIGHT };
    ai_command(&map);
    if (per_step) fprintf(stderr, "bench_ai: full\n");
    for (int k = 0; k < 400; k++) {
        if (k == 60) syn.right = IR_NONE; /* the wall ends */
        CALLGRIND_TOGGLE_COLLECT;
        ai_step();
        CALLGRIND_TOGGLE_COLLECT;
        mark();
        syn.um += (int32_t)syn.speed * MV_SPEED_CM_S * 10 * ROBOT_STEP_MS; /* um a step */
        syn.ticks = (int16_t)(syn.ticks + syn.um / (SE_TICK_MM * 1000));
        syn.um %= SE_TICK_MM * 1000;
        if (syn.scan_left > 0) syn.scan_left--;
    }
    /* it met the junction: the decision node took one of the last two */
    if (per_step && ai_graph_used() >= AI_POOL - 1) fprintf(stderr, "bench_ai: full decided\n");
    robot_platform_set(NULL);
}

static int replay(const char *path)
{
    if (read_trace(path) != 0) return 1;
    robot_platform_set(&player);
    /* what an empty measured region costs */
    for (int i = 0; i < 3; i++) {
        CALLGRIND_TOGGLE_COLLECT;
        CALLGRIND_TOGGLE_COLLECT;
        mark();
    }
    while (cursor < ntrace) {
        const Entry e = trace[cursor++];
        switch (e.tag) {
        case T_INIT:
            ai_init();
            break;
        case T_CMD: {
            RobotCommand c = { .op = e.a, .node = e.b };
            if (cursor + 2 > ntrace || trace[cursor].tag != T_CMDDATA) diverged(T_CMDDATA, 0, 0);
            c.dir = trace[cursor].a;
            c.side = (uint8_t)(trace[cursor].b >> 8);
            c.param = (uint8_t)trace[cursor].b;
            c.value = (int16_t)trace[cursor + 1].b;
            cursor += 2;
            ai_command(&c);
            break;
        }
        case T_STEP:
            CALLGRIND_TOGGLE_COLLECT;
            ai_step();
            CALLGRIND_TOGGLE_COLLECT;
            mark();
            break;
        default:
            cursor--;
            diverged(0, 0, 0);
        }
    }
    /* one dump of all the steps, for the split by function; it zeroes the
     * running total */
    CALLGRIND_DUMP_STATS_AT("steps");
    if (per_step) fprintf(stderr, "bench_ai: zeroed\n");
    /* the graph the run mapped: from its first node to its last */
    uint16_t last = 0;
    for (uint16_t i = 0; i < AI_POOL; i++) {
        if (ai_graph_node(i)) last = i;
    }
    measure_search(0, last);
    /* a full pool: a 20 x 20 grid, 2 m apart, every link there, corner to corner */
    robot_platform_set(NULL);
    ai_init();
    for (int i = 0; i < AI_POOL; i++) {
        uint16_t id = ai_graph_new(ROBOT_NODE_DECISION);
        AiNode *n = ai_graph_node(id);
        n->x = (int16_t)(i % 20 * 200);
        n->y = (int16_t)(i / 20 * 200);
        if (i % 20) ai_graph_link((uint16_t)(id - 1), ROBOT_DIR_E, id);
        if (i >= 20) ai_graph_link((uint16_t)(id - 20), ROBOT_DIR_N, id);
    }
    measure_search(0, AI_POOL - 1);
    measure_full_pool_decision();
    fprintf(stderr, "bench_ai: replayed %zu entries\n", ntrace);
    return 0;
}

/* ---- running the replay and reading its counts ------------------------------- */

typedef struct Counts {
    uint64_t *v;
    size_t n, cap;
} Counts;

static void add(Counts *c, uint64_t v)
{
    if (c->n == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 1024;
        c->v = realloc(c->v, c->cap * sizeof *c->v);
        if (c->v == NULL) exit(1);
    }
    c->v[c->n++] = v;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static char tmpdir[256];
static bool full_decided; /* the full-pool scenario reached its junction */

static void cleanup(void)
{
    static const char *const files[] = { "trace", "callgrind.out" };
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char p[300];
        snprintf(p, sizeof p, "%s/%s", tmpdir, files[i]);
        unlink(p);
    }
    rmdir(tmpdir);
}

/* valgrind --tool=callgrind ... this program --replay TRACE --per-step,
 * reading the running totals from its log as it goes: the empty regions
 * into cal, the steps into steps, each search's calls into search[].
 * Returns 0, 1 when valgrind is not there, -1 when it failed. */
static int run_valgrind(const char *self, Counts *cal, Counts *steps, Counts search[2], Counts *full)
{
    char trace_path[300], opt_out[330];
    snprintf(trace_path, sizeof trace_path, "%s/trace", tmpdir);
    snprintf(opt_out, sizeof opt_out, "--callgrind-out-file=%s/callgrind.out", tmpdir);
    int fds[2];
    if (pipe(fds) != 0) return -1;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        close(fds[0]);
        dup2(fds[1], 1);
        dup2(fds[1], 2);
        close(fds[1]);
        char *argv[] = { "valgrind", "-q", "--tool=callgrind", "--vgdb=yes", "--collect-atstart=no", "--dump-instr=no",
                         "--combine-dumps=yes", opt_out, (char *)self, "--replay", trace_path, "--per-step", NULL };
        execvp(argv[0], argv);
        _exit(127);
    }
    close(fds[1]);
    FILE *log = fdopen(fds[0], "r");
    char line[1024], last[8][256];
    int nlast = 0, searches = 0;
    bool in_full = false;
    full_decided = false;
    uint64_t before = 0;
    size_t marks = 0;
    bool done = false;
    while (log && fgets(line, sizeof line, log)) {
        if (strncmp(line, "events-1: ", 10) == 0) {
            /* a running total: the region just measured is the difference */
            uint64_t now = strtoull(line + 10, NULL, 10), v = now - before;
            before = now;
            Counts *to = marks < 3 ? cal : in_full ? full : searches == 0 ? steps : &search[searches - 1];
            add(to, v);
            marks++;
        } else if (strcmp(line, "bench_ai: zeroed\n") == 0) {
            before = 0;
        } else if (strcmp(line, "bench_ai: full decided\n") == 0) {
            full_decided = true;
        } else if (strcmp(line, "bench_ai: full\n") == 0) {
            in_full = true;
        } else if (strcmp(line, "bench_ai: search\n") == 0) {
            searches = searches < 2 ? searches + 1 : 2;
        } else if (strncmp(line, "bench_ai: replayed", 18) == 0) {
            done = true;
        } else if (strncmp(line, "bench_ai: ", 10) == 0 || strncmp(line, "==", 2) == 0) {
            snprintf(last[nlast++ % 8], sizeof last[0], "%s", line); /* for the report if it fails */
        }
    }
    if (log) fclose(log);
    int st;
    if (waitpid(pid, &st, 0) != pid) return -1;
    if (WIFEXITED(st) && WEXITSTATUS(st) == 127) return 1;
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0 || !done) {
        fprintf(stderr, "bench_ai: the replay under valgrind failed; the end of its output:\n");
        for (int i = nlast > 8 ? nlast - 8 : 0; i < nlast; i++) fprintf(stderr, "  %s", last[i % 8]);
        return -1;
    }
    return 0;
}

/* Self cost by function in the first part of a callgrind dump (the steps). */
typedef struct FnCost {
    char name[80];
    uint64_t self;
} FnCost;

static int cmp_fn(const void *a, const void *b)
{
    uint64_t x = ((const FnCost *)a)->self, y = ((const FnCost *)b)->self;
    return x > y ? -1 : x < y;
}

static size_t read_split(FnCost *fn, size_t cap)
{
    char path[300], line[1024];
    snprintf(path, sizeof path, "%s/callgrind.out", tmpdir);
    FILE *f = fopen(path, "r");
    if (f == NULL) return 0;
    char **names = NULL; /* callgrind's compressed names: "(id) name" the first time, "(id)" after */
    long nnames = 0, cur = -1;
    bool skip_next = false;
    int parts = 0;
    size_t n = 0;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "part:", 5) == 0 && ++parts > 1) break;
        bool is_fn = strncmp(line, "fn=(", 4) == 0, is_cfn = strncmp(line, "cfn=(", 5) == 0;
        if (is_fn || is_cfn) {
            char *p = line + (is_fn ? 4 : 5);
            long id = strtol(p, &p, 10);
            if (id < 0 || id > 10000000) continue;
            if (id >= nnames) {
                long more = id + 1024;
                char **grown = realloc(names, (size_t)more * sizeof *names);
                if (grown == NULL) break;
                memset(grown + nnames, 0, (size_t)(more - nnames) * sizeof *names);
                names = grown;
                nnames = more;
            }
            if (*p == ')' && p[1] == ' ' && names[id] == NULL) {
                p[2 + strcspn(p + 2, "\n")] = '\0';
                names[id] = malloc(strlen(p + 2) + 1);
                if (names[id]) strcpy(names[id], p + 2);
            }
            if (is_fn) cur = names[id] ? id : -1;
            continue;
        }
        if (strncmp(line, "calls=", 6) == 0) {
            skip_next = true; /* the next line is the call's inclusive cost */
            continue;
        }
        if (cur < 0 || !(line[0] == '+' || line[0] == '-' || line[0] == '*' || (line[0] >= '0' && line[0] <= '9')))
            continue;
        if (skip_next) {
            skip_next = false;
            continue;
        }
        char *p = strchr(line, ' ');
        if (p == NULL) continue;
        uint64_t v = strtoull(p + 1, NULL, 10);
        size_t i = 0;
        while (i < n && strcmp(fn[i].name, names[cur]) != 0) i++;
        if (i == n) {
            if (n == cap) continue;
            snprintf(fn[n].name, sizeof fn[n].name, "%s", names[cur]);
            fn[n++].self = 0;
        }
        fn[i].self += v;
    }
    fclose(f);
    for (long i = 0; i < nnames; i++) free(names[i]);
    free(names);
    qsort(fn, n, sizeof *fn, cmp_fn);
    return n;
}

static void print_search(const char *what, const Counts *c, uint64_t overhead)
{
    if (c->n < 2) {
        printf("ai: shortest path, %s: not measured\n", what);
        return;
    }
    uint64_t total = 0, worst = 0, start = c->v[0] - overhead;
    for (size_t i = 0; i < c->n; i++) {
        uint64_t v = c->v[i] > overhead ? c->v[i] - overhead : 0;
        total += v;
        if (i > 0 && v > worst) worst = v;
    }
    printf("ai: shortest path, %s: %llu instructions in all (%.1f ms at 20 MIPS), spread over %zu ai_path_step "
           "calls: ai_path_start %llu, ai_path_step worst %llu, mean %.0f\n",
           what, (unsigned long long)total, total / 20e3, c->n - 1, (unsigned long long)start,
           (unsigned long long)worst, (double)(total - start) / (c->n - 1));
}

/* What the AI did in step k, from the record: statuses, nodes, moves. */
static void describe_step(size_t k, char *out, size_t len)
{
    size_t s = 0, i = 0;
    while (i < ntrace && !(trace[i].tag == T_STEP && s++ == k)) i++;
    int nodes = 0, turn = 0, scan = 0, cmd = 0;
    char status[64] = "";
    /* a command acted on in this step was queued just before it */
    for (size_t j = i; j > 0 && trace[j - 1].tag != T_STEP; j--) cmd |= trace[j - 1].tag == T_CMD;
    for (i++; i < ntrace && trace[i].tag != T_STEP && trace[i].tag != T_CMD; i++) {
        const Entry *e = &trace[i];
        if (e->tag == T_NODE) nodes++;
        if (e->tag == T_TURN) turn = 1;
        if (e->tag == T_SNR3) scan = 1;
        if (e->tag == T_SNRKIND) scan = 2;
        if (e->tag == T_STATUS) {
            static const char *const names[] = { "idle", "mapping", "loop closed", "navigating", "goal reached",
                                                 "pool full", "lost", "bad command", "collision",
                                                 "gave up", "stuck", "explored" };
            size_t l = strlen(status);
            snprintf(status + l, sizeof status - l, "%s%s", l ? ", " : "", e->a < sizeof names / sizeof names[0] ? names[e->a] : "?");
        }
    }
    snprintf(out, len, "%s%s%s%s%s%d node%s sent", cmd ? "a command; " : "", status, status[0] ? "; " : "",
             scan == 2 ? "the scan read, a decision; " : scan == 1 ? "a scan started; " : "",
             turn ? "a turn; " : "", nodes, nodes == 1 ? "" : "s");
}

int main(int argc, char **argv)
{
    if (argc >= 3 && strcmp(argv[1], "--replay") == 0) {
        per_step = argc >= 4 && strcmp(argv[3], "--per-step") == 0;
        return replay(argv[2]);
    }
    Run run = { 0 };
    if (record(&run) != 0) return 1;
    printf("ai: vansco.map, vansco.commands, noise 1: %zu AI steps (%.1f s simulated), %u nodes, %u loops closed; "
           "recorded in %.2f s of CPU\n",
           nsteps, run.sim_s, run.nodes, run.loops, run.cpu_s);
    if (argc >= 3 && strcmp(argv[1], "--record") == 0) return write_trace(argv[2]) == 0 ? 0 : 1;
    if (loaded) {
        printf("ai: the session loaded a graph: no replay\n");
        return 0;
    }
#ifndef HAVE_CALLGRIND
    printf("ai: note: built without valgrind/callgrind.h: no instruction counts (make deps installs valgrind)\n");
    return 0;
#else
    const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    snprintf(tmpdir, sizeof tmpdir, "%s/bench_ai.XXXXXX", base);
    if (mkdtemp(tmpdir) == NULL) {
        fprintf(stderr, "bench_ai: %s: %s\n", tmpdir, strerror(errno));
        return 1;
    }
    atexit(cleanup);
    char path[300];
    snprintf(path, sizeof path, "%s/trace", tmpdir);
    if (write_trace(path) != 0) return 1;
    char self[1024];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) self[n] = '\0';
    else snprintf(self, sizeof self, "%s", argv[0]);
    time_t w0 = time(NULL);
    Counts cal = { 0 }, steps = { 0 }, search[2] = { { 0 }, { 0 } }, full = { 0 };
    int rc = run_valgrind(self, &cal, &steps, search, &full);
    if (rc == 1) {
        printf("ai: note: valgrind is not installed: no instruction counts (make deps installs it)\n");
        return 0;
    }
    if (rc != 0 || steps.n != nsteps || cal.n == 0) {
        printf("ai: note: no instruction counts (the replay under callgrind failed: %zu of %zu steps counted)\n",
               steps.n, nsteps);
        return 0;
    }
    uint64_t overhead = cal.v[cal.n - 1];
    uint64_t *sorted = malloc(steps.n * sizeof *sorted);
    if (sorted == NULL) return 1;
    uint64_t total = 0, active_total = 0;
    size_t worst = 0, active = 0;
    /* "active": mapping or navigating, from the statuses the AI sent */
    bool busy = false;
    size_t s = 0;
    for (size_t i = 0; i < ntrace && s < steps.n; i++) {
        if (trace[i].tag == T_STATUS) {
            uint8_t st = trace[i].a;
            if (st == ROBOT_STATUS_MAPPING || st == ROBOT_STATUS_NAVIGATING) busy = true;
            else if (st != ROBOT_STATUS_COLLISION && st != ROBOT_STATUS_BAD_COMMAND) busy = false;
        }
        if (trace[i].tag != T_STEP) continue;
        bool was = busy; /* or it starts in this step */
        for (size_t j = i + 1; j < ntrace && trace[j].tag != T_STEP; j++) {
            if (trace[j].tag == T_STATUS && (trace[j].a == ROBOT_STATUS_MAPPING || trace[j].a == ROBOT_STATUS_NAVIGATING))
                was = true;
        }
        uint64_t v = steps.v[s] > overhead ? steps.v[s] - overhead : 0;
        steps.v[s] = v;
        sorted[s] = v;
        total += v;
        if (was) {
            active_total += v;
            active++;
        }
        if (v > steps.v[worst]) worst = s;
        s++;
    }
    qsort(sorted, steps.n, sizeof *sorted, cmp_u64);
    size_t over50 = 0, over100 = 0;
    for (size_t i = 0; i < steps.n; i++) {
        over50 += steps.v[i] > 50000;
        over100 += steps.v[i] > 100000;
    }
    uint64_t w = steps.v[worst];
    printf("ai: instructions per ai_step (host x86-64 instructions counted by callgrind, a proxy for the C167's):\n");
    printf("ai:   mean %.0f over all %zu steps (%.0f over the %zu mapping or navigating); median %llu, 99th percentile "
           "%llu, 99.9th %llu\n",
           (double)total / steps.n, steps.n, active ? (double)active_total / active : 0.0, active,
           (unsigned long long)sorted[steps.n / 2], (unsigned long long)sorted[steps.n * 99 / 100],
           (unsigned long long)sorted[steps.n * 999 / 1000]);
    printf("ai:   worst %llu: %.2f ms at 20 MIPS, %.1f%% of the 35 ms step (the aim: well under 100000); "
           "steps over 50000: %zu, over 100000: %zu\n",
           (unsigned long long)w, w / 20e3, w / 20e3 / 35 * 100, over50, over100);
    printf("ai:   the dearest steps:\n");
    size_t top[5];
    int ntop = 0;
    for (size_t i = 0; i < steps.n; i++) {
        /* keep the five dearest, dearest first */
        int at = ntop;
        while (at > 0 && steps.v[top[at - 1]] < steps.v[i]) at--;
        if (at >= 5) continue;
        if (ntop < 5) ntop++;
        memmove(top + at + 1, top + at, (size_t)(ntop - 1 - at) * sizeof top[0]);
        top[at] = i;
    }
    for (int k = 0; k < ntop; k++) {
        char what[256];
        describe_step(top[k], what, sizeof what);
        printf("ai:     %7llu at %7.1f s: %s\n", (unsigned long long)steps.v[top[k]], step_ms[top[k]] / 1000.0, what);
    }
    static FnCost fn[512];
    size_t nfn = read_split(fn, sizeof fn / sizeof fn[0]);
    uint64_t all = 0;
    for (size_t i = 0; i < nfn; i++) all += fn[i].self;
    if (all) {
        printf("ai:   where a mean step goes (own instructions of each function, all steps):");
        for (size_t i = 0; i < nfn && i < 6; i++)
            printf("%s %s %.0f%%", i ? "," : "", fn[i].name, 100.0 * fn[i].self / all);
        printf("\n");
    }
    print_search("the mapped vansco graph, node 0 to the last", &search[0], overhead);
    print_search("a full pool (400 nodes, a 20 x 20 grid, 760 links), corner to corner", &search[1], overhead);
    uint64_t fw = 0, fsum = 0;
    for (size_t i = 0; i < full.n; i++) {
        uint64_t v = full.v[i] > overhead ? full.v[i] - overhead : 0;
        fsum += v;
        if (v > fw) fw = v;
    }
    if (full.n && full_decided)
        printf("ai: a junction with the pool all but full of other loops' junctions (every one a clone candidate): "
               "worst step %llu (%.2f ms at 20 MIPS), mean %.0f over %zu steps\n",
               (unsigned long long)fw, fw / 20e3, (double)fsum / full.n, full.n);
    printf("ai: (the replay under callgrind took %.0f s; an empty measured region, %llu instructions, is subtracted "
           "from each figure)\n",
           difftime(time(NULL), w0), (unsigned long long)overhead);
    free(sorted);
    return 0;
#endif
}
