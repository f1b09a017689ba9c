/*
 * sim_test.h - shared by the test_sim_* suites that drive the simulator:
 * cmocka's includes, small worlds written as map text, the robot model
 * (maps/robot.map, optionally with some of its statements replaced), a
 * simulator with the API installed, and stepping helpers.  Everything
 * here is static inline so a suite may use any part of it.  Suites run
 * from the repository root (tests/run.sh).
 */
#ifndef SIM_TEST_H
#define SIM_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/host/robot_platform.h"
#include "robot_api.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "sim/sim.h"

#ifndef NAVBOT_MAPS
#define NAVBOT_MAPS "maps"
#endif

/* A world and its quad tree. */
typedef struct TWorld {
    MapWorld w;
    Qt *qt;
} TWorld;

static inline TWorld *tworld(const char *text)
{
    TWorld *t = calloc(1, sizeof *t);
    char err[MAP_ERR_MAX] = "";
    assert_non_null(t);
    if (map_parse_string(text, "test.map", &t->w, err, sizeof err) != 0) fail_msg("world: %s", err);
    t->qt = qt_build(&t->w, MAP_WORLD_CM, QT_DEFAULT_DEPTH, err, sizeof err);
    if (t->qt == NULL) fail_msg("tree: %s", err);
    return t;
}

static inline void tworld_free(TWorld *t)
{
    if (t == NULL) return;
    qt_free(t->qt);
    map_world_free(&t->w);
    free(t);
}

/* maps/robot.map with each line that starts with one of the `n` prefixes
 * in `repl` (pairs: prefix, replacement line) replaced, and the beam file
 * given by its absolute path, written to a temporary file and loaded. */
static inline SimRobot *trobot_edit(const char *const *repl, int n)
{
    char cwd[2048], path[] = "/tmp/simtest-robot.XXXXXX", line[1024], err[MAP_ERR_MAX] = "";
    assert_non_null(getcwd(cwd, sizeof cwd));
    FILE *in = fopen(NAVBOT_MAPS "/robot.map", "r");
    assert_non_null(in);
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *out = fdopen(fd, "w");
    assert_non_null(out);
    while (fgets(line, sizeof line, in)) {
        const char *use = line;
        for (int i = 0; i < n; i++) {
            if (strncmp(line, repl[2 * i], strlen(repl[2 * i])) == 0) use = repl[2 * i + 1];
        }
        char *beam = strstr(line, "beam=beam.map");
        if (use == line && beam) {
            fprintf(out, "%.*sbeam=%s/%s/beam.map%s", (int)(beam - line), line, cwd, NAVBOT_MAPS,
                    beam + strlen("beam=beam.map"));
        } else {
            fprintf(out, "%s%s", use, use == line ? "" : "\n");
        }
    }
    fclose(in);
    assert_int_equal(fclose(out), 0);
    SimRobot *r = sim_robot_load(path, err, sizeof err);
    unlink(path);
    if (r == NULL) fail_msg("robot: %s", err);
    return r;
}

static inline SimRobot *trobot(void) { return trobot_edit(NULL, 0); }

/* A suite whose fixture is the robot model alone. */
typedef struct TRobotFix {
    SimRobot *r;
} TRobotFix;

static inline int trobot_setup(void **state)
{
    TRobotFix *f = calloc(1, sizeof *f);
    if (f == NULL) return -1;
    f->r = trobot();
    *state = f;
    return 0;
}

static inline int trobot_teardown(void **state)
{
    TRobotFix *f = *state;
    sim_robot_free(f->r);
    free(f);
    return 0;
}

/* A small generator of the suites' own (Knuth's 64-bit LCG), so that what
 * they draw does not depend on the simulator's streams: the next state,
 * and a uniform double in [0, 1) from its top 53 bits. */
static inline uint64_t tlcg(uint64_t *x) { return *x = *x * 6364136223846793005u + 1442695040888963407u; }
static inline double tunit(uint64_t *x) { return (double)(tlcg(x) >> 11) / 9007199254740992.0; }

/* A simulator at `start` with the given noise level (the other knobs at
 * their defaults), installed as the body behind robot_api.h. */
static inline Sim *tsim_opt(const TWorld *t, const SimRobot *r, SimPose start, const SimOptions *o)
{
    char err[MAP_ERR_MAX] = "";
    Sim *s = sim_create(&t->w, t->qt, r, &start, o, err, sizeof err);
    if (s == NULL) fail_msg("sim: %s", err);
    robot_platform_set(sim_platform(s));
    return s;
}

static inline Sim *tsim(const TWorld *t, const SimRobot *r, SimPose start, double noise)
{
    SimOptions o = sim_options_default();
    o.noise = noise;
    return tsim_opt(t, r, start, &o);
}

static inline void tsim_free(Sim *s)
{
    robot_platform_set(NULL);
    sim_free(s);
}

static inline void run_ms(Sim *s, uint32_t ms)
{
    for (uint32_t i = 0; i < ms; i++) sim_step(s);
}

/* Step until MVIsBlocking() is false (at most max_ms); returns the ms taken. */
static inline uint32_t run_while_moving(Sim *s, uint32_t max_ms)
{
    uint32_t t = 0;
    while (MVIsBlocking() && t < max_ms) sim_step(s), t++;
    return t;
}

static inline uint32_t run_while_scanning(Sim *s, uint32_t max_ms)
{
    uint32_t t = 0;
    while (SNRIsBlocking() && t < max_ms) sim_step(s), t++;
    return t;
}

/* |a - b| <= eps, in doubles (cmocka's assert_float_equal works in float
 * and does not parenthesise its arguments). */
#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), #a, __FILE__, __LINE__)
static inline void assert_near_at(double a, double b, double eps, const char *what, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%s = %.9g, expected %.9g +- %.3g\n", what, a, b, eps);
        _fail(file, line);
    }
}

/* Heading difference b - a folded into (-180, 180]. */
static inline double dheading(double a, double b)
{
    double d = fmod(b - a, 360.0);
    if (d > 180) d -= 360;
    if (d <= -180) d += 360;
    return d;
}

#endif
