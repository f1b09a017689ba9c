/*
 * bench_sim - the simulator's real-time factor on the thesis's floor.
 *
 * The full mapping job of `botsim maps/vansco.map --commands
 * maps/vansco.commands` (the topological AI, every sensor on at noise 1,
 * the radio carrying the graph, 1 ms ticks, no frames, no log), run
 * through the session API the way botsim runs it: simulated seconds, wall
 * and CPU seconds and their ratios, best and median of a few runs on one
 * core.  On a shared machine the wall clock includes waiting for the
 * processor; CPU time does not.
 *
 * Then where the time goes, by sampling.  The linker's --wrap
 * (WRAP_bench_sim in the Makefile) routes the simulator's own calls of
 * sim_drive_tick (tracks, encoders, mouse), sim_collide_move (the swept collision,
 * called inside sim_drive_tick), sim_ir_tick and sim_sonar_tick through wrappers here,
 * and the bench's AI hook wraps ai_step; each wrapper only notes which
 * subsystem is running (two stores a call).  A timer interrupts the
 * process every 100 us and counts a sample for the subsystem running at
 * that moment; what is in none of them (the script, the radio, the trail,
 * the loop) is "session".  Timing each call with clock_gettime instead
 * does not work here: a tick costs about 200 ns and its calls 10 to 70 ns
 * each, no more than reading the clock twice, so the timers would double
 * the run and their own cost would swamp the cheap calls.  Samples land
 * only while the process runs, so a busy machine does not skew the shares.
 * The interrupts themselves slow the sampled runs down (signals are dear in
 * a virtual machine), so the shares are turned into nanoseconds with the
 * plain runs' CPU time.  The library is neither changed nor slowed.
 *
 * Last, how the cost grows with the floor: vansco.map tiled 5 x 7 (the
 * floor and 34 copies of it, 33,320 segments, the robot in the first) is
 * parsed and built, and the same job run on it and on vansco.map in turns;
 * mostly the parse and the build should grow, since a tick looks at the
 * walls near the robot.
 * Figures only; nothing here passes or fails on time.
 *
 *   bench_sim [--untimed]   (--untimed: the plain runs only, for a profiler)
 */
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ai/ai.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "sim/run/session.h"
#include "sim/sim.h"
#include "bench_stat.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

/* ---- sampled subsystems -------------------------------------------------- */

enum { T_SESSION, T_DRIVE, T_COLLIDE, T_IR, T_SONAR, T_AI, T_N };
static const char *const names[T_N] = { "session, radio, script", "drive, encoders, mouse", "swept collision",
                                        "IR rangefinders", "sonar", "AI (ai_step)" };
static volatile sig_atomic_t running = T_SESSION; /* the subsystem running now */
static volatile unsigned long samples[T_N];
static unsigned long calls[T_N];

static void on_sample(int sig)
{
    (void)sig;
    samples[running]++;
}

void __real_sim_drive_tick(Sim *s);
void __real_sim_collide_move(Sim *s, double dx, double dy, double dth);
void __real_sim_ir_tick(Sim *s);
void __real_sim_sonar_tick(Sim *s);
void __wrap_sim_drive_tick(Sim *s);
void __wrap_sim_collide_move(Sim *s, double dx, double dy, double dth);
void __wrap_sim_ir_tick(Sim *s);
void __wrap_sim_sonar_tick(Sim *s);

#define IN(k, call)                                                                                                    \
    do {                                                                                                               \
        sig_atomic_t was = running;                                                                                    \
        running = (k);                                                                                                 \
        call;                                                                                                          \
        running = was;                                                                                                 \
        calls[k]++;                                                                                                    \
    } while (0)

void __wrap_sim_drive_tick(Sim *s) { IN(T_DRIVE, __real_sim_drive_tick(s)); }
void __wrap_sim_collide_move(Sim *s, double dx, double dy, double dth) { IN(T_COLLIDE, __real_sim_collide_move(s, dx, dy, dth)); }
void __wrap_sim_ir_tick(Sim *s) { IN(T_IR, __real_sim_ir_tick(s)); }
void __wrap_sim_sonar_tick(Sim *s) { IN(T_SONAR, __real_sim_sonar_tick(s)); }
static void step_ai(void) { IN(T_AI, ai_step()); }

static const RobotAi topo = { .abi = ROBOT_AI_ABI, .name = "topo", .init = ai_init, .step = step_ai, .command = ai_command, .load = ai_load };

/* ---- one run --------------------------------------------------------------- */

typedef struct Result {
    double sim_s, wall_s, cpu_s;
    uint32_t nodes, loops;
    uint32_t ir_readings, sonar_pings;
} Result;

static int run(const MapWorld *w, Qt *qt, const SimRobot *r, Result *out)
{
    char err[MAP_ERR_MAX];
    Sim *sim = sim_create(w, qt, r, NULL, NULL, err, sizeof err);
    if (sim == NULL) {
        fprintf(stderr, "bench_sim: %s\n", err);
        return -1;
    }
    FILE *script = fopen("maps/vansco.commands", "r");
    if (script == NULL) {
        fprintf(stderr, "bench_sim: maps/vansco.commands: cannot open\n");
        sim_free(sim);
        return -1;
    }
    SessionOptions o = session_options_default();
    o.ai = &topo;
    Session *s = session_create(sim, r, w, &o, script, "maps/vansco.commands", NULL, 0, NULL, err, sizeof err);
    fclose(script);
    double c0 = cpu_now();
    int rc = s && session_run(s, err, sizeof err) == 0 ? 0 : -1;
    out->cpu_s = cpu_now() - c0;
    if (rc != 0) {
        fprintf(stderr, "bench_sim: %s\n", err);
    } else {
        const SessionResult *res = session_result(s);
        out->sim_s = res->sim_s;
        out->wall_s = res->wall_s;
        out->nodes = res->nodes[1] + res->nodes[2] + res->nodes[3];
        out->loops = res->loops_closed;
        out->ir_readings = sim_stats(sim)->ir_readings;
        out->sonar_pings = sim_stats(sim)->sonar_pings;
    }
    session_free(s);
    sim_free(sim);
    return rc;
}

/* ---- scale: the floor tiled -------------------------------------------------- */

#define TILE_X 2450
#define TILE_Y 1700

/* vansco.map and 34 copies of its floor, 5 x 7 (12,230 x 11,830 cm). */
static char *tiled_text(void)
{
    size_t cap = 4096, n = 0;
    char *t = malloc(cap);
    if (t == NULL) return NULL;
    n += (size_t)snprintf(t + n, cap - n, "include vansco.map\n");
    for (int i = 0; i < 5; i++) {
        for (int j = 0; j < 7; j++) {
            if (i == 0 && j == 0) continue;
            n += (size_t)snprintf(t + n, cap - n, "use floor as tile%d%d at %d %d\n", i, j, 400 + TILE_X * i, 400 + TILE_Y * j);
        }
    }
    return t;
}

/* Parse and build a world (text NULL: maps/vansco.map); its CPU time. */
static double load_world(const char *text, MapWorld *w, Qt **qt)
{
    char err[MAP_ERR_MAX];
    double c0 = cpu_now();
    int rc = text ? map_parse_string(text, "maps/vansco-tiled.map", w, err, sizeof err)
                  : map_load("maps/vansco.map", w, err, sizeof err);
    *qt = rc == 0 ? qt_build(w, MAP_WORLD_CM, QT_DEFAULT_DEPTH, err, sizeof err) : NULL;
    if (*qt == NULL) {
        fprintf(stderr, "bench_sim: %s\n", err);
        exit(1);
    }
    return cpu_now() - c0;
}

/* The job on vansco.map and on it tiled, in turns (so that both see the
 * same machine load), after their parse and build. */
static int scale(const SimRobot *r)
{
    enum { TIMES = 5, TURNS = 3 };
    char *text = tiled_text();
    if (text == NULL) return -1;
    double load[2][TIMES], cpu[2][TURNS];
    MapWorld w[2];
    Qt *qt[2];
    Result res[2];
    memset(res, 0, sizeof res);
    for (int k = 0; k < 2; k++) {
        for (int i = 0; i < TIMES; i++) {
            load[k][i] = load_world(k ? text : NULL, &w[k], &qt[k]);
            if (i + 1 == TIMES) break; /* the last one is kept for the runs */
            qt_free(qt[k]);
            map_world_free(&w[k]);
        }
        qsort(load[k], TIMES, sizeof *load[k], bench_cmp_double);
    }
    for (int i = 0; i < TURNS; i++) {
        for (int k = 0; k < 2; k++) {
            if (run(&w[k], qt[k], r, &res[k]) != 0) return -1;
            cpu[k][i] = res[k].cpu_s;
        }
    }
    for (int k = 0; k < 2; k++) qsort(cpu[k], TURNS, sizeof *cpu[k], bench_cmp_double);
    printf("sim: scale: vansco.map %zu segments parsed and built in %.1f ms; tiled 5 x 7, %zu segments, in %.1f ms (CPU, median of %d)\n",
           w[0].nseg, load[0][TIMES / 2] * 1e3, w[1].nseg, load[1][TIMES / 2] * 1e3, TIMES);
    printf("sim: scale: the job, in turns: real-time factor by CPU time %.0fx on the tiled floor, %.0fx on vansco.map (medians of %d); %s\n",
           res[1].sim_s / cpu[1][TURNS / 2], res[0].sim_s / cpu[0][TURNS / 2], TURNS,
           res[1].nodes == res[0].nodes && res[1].loops == res[0].loops && res[1].sim_s == res[0].sim_s ? "the same run"
                                                                                                      : "NOT the same run");
    for (int k = 0; k < 2; k++) {
        qt_free(qt[k]);
        map_world_free(&w[k]);
    }
    free(text);
    return 0;
}

/* Sample every `us` microseconds (0: stop). */
static int sampling(timer_t t, long us)
{
    struct itimerspec it = { { 0, us * 1000 }, { 0, us * 1000 } };
    return timer_settime(t, 0, &it, NULL);
}

int main(int argc, char **argv)
{
    bool untimed = argc > 1 && strcmp(argv[1], "--untimed") == 0;
    char err[MAP_ERR_MAX];
    MapWorld w;
    Qt *qt;
    if (map_load_tree("maps/vansco.map", &w, &qt, err, sizeof err) != 0) {
        fprintf(stderr, "bench_sim: %s (run from the repository root)\n", err);
        return 1;
    }
    SimRobot *r = sim_robot_load("maps/robot.map", err, sizeof err);
    if (r == NULL) {
        fprintf(stderr, "bench_sim: %s\n", err);
        return 1;
    }
    enum { RUNS = 5 };
    double wall[RUNS], cpu[RUNS];
    Result res = { 0 };
    for (int i = 0; i < RUNS; i++) {
        if (run(&w, qt, r, &res) != 0) return 1;
        wall[i] = res.wall_s;
        cpu[i] = res.cpu_s;
    }
    qsort(wall, RUNS, sizeof *wall, bench_cmp_double);
    qsort(cpu, RUNS, sizeof *cpu, bench_cmp_double);
    printf("sim: vansco.map, vansco.commands, topo AI, noise 1, 1 ms ticks, no frames: %u nodes, %u loops closed\n",
           res.nodes, res.loops);
    printf("sim: %.1f s simulated (%.0f ticks), %d runs: wall %.3f s best, %.3f s median; CPU %.3f s best, %.3f s median\n",
           res.sim_s, res.sim_s * 1000, RUNS, wall[0], wall[RUNS / 2], cpu[0], cpu[RUNS / 2]);
    printf("sim: real-time factor by the wall clock %.0fx best, %.0fx median; by CPU time %.0fx best, %.0fx median\n",
           res.sim_s / wall[0], res.sim_s / wall[RUNS / 2], res.sim_s / cpu[0], res.sim_s / cpu[RUNS / 2]);
    printf("sim: (target: 2000x on one core)  %.0f ns of CPU a simulated millisecond, everything included\n",
           cpu[RUNS / 2] / (res.sim_s * 1000) * 1e9);
    if (untimed) return 0;
    if (scale(r) != 0) return 1;

    /* the sampled runs */
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sample;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    struct sigevent ev;
    memset(&ev, 0, sizeof ev);
    ev.sigev_notify = SIGEV_SIGNAL;
    ev.sigev_signo = SIGPROF;
    timer_t timer;
    if (sigaction(SIGPROF, &sa, NULL) != 0 || timer_create(CLOCK_MONOTONIC, &ev, &timer) != 0) {
        printf("sim: no sampling timer here: no split\n");
        return 0;
    }
    memset(calls, 0, sizeof calls);
    enum { SAMPLED = 3 };
    sampling(timer, 100);
    for (int i = 0; i < SAMPLED; i++) {
        if (run(&w, qt, r, &res) != 0) return 1;
    }
    sampling(timer, 0);
    timer_delete(timer);
    unsigned long n = 0;
    for (int k = 0; k < T_N; k++) n += samples[k];
    double per_ms = cpu[RUNS / 2] / (res.sim_s * 1000) * 1e9; /* the plain runs' */
    printf("sim: where the time goes (%d runs sampled every 100 us, %lu samples; ns of the plain runs' CPU):\n", SAMPLED, n);
    for (int k = 0; k < T_N; k++) {
        double share = n ? (double)samples[k] / n : 0, run_s = share * cpu[RUNS / 2];
        printf("sim:   %-24s %5.1f%%  %4.0f ns a simulated ms", names[k], 100 * share, share * per_ms);
        /* per unit of work: an IR reading (two rays), a sonar ping, a
         * collision call (every tick the robot moves), an AI step */
        if (k == T_IR) printf("  %7u readings a run, %6.0f ns each", res.ir_readings, run_s / res.ir_readings * 1e9);
        if (k == T_SONAR) printf("  %7u pings a run,    %6.0f ns each", res.sonar_pings, run_s / res.sonar_pings * 1e9);
        if ((k == T_COLLIDE || k == T_AI || k == T_DRIVE) && calls[k])
            printf("  %7lu calls a run,    %6.0f ns each", calls[k] / SAMPLED, run_s / (calls[k] / SAMPLED) * 1e9);
        printf("\n");
    }
    sim_robot_free(r);
    qt_free(qt);
    map_world_free(&w);
    return 0;
}
