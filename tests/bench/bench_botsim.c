/*
 * bench_botsim - botsim as a process: what a run that does nothing costs
 * to start, and what a 2D and a 3D frame cost, by CPU time.
 *
 * Every figure is the CPU time (user and system, every thread) the kernel
 * accounts to a finished botsim child (wait4's rusage), so the machine's
 * other load does not count, and runs of the things compared take turns
 * (A B A B ...) so that a drift of the machine's speed hits them alike.
 * botsim is $NAVBOT_BIN/botsim (make bench sets it), run from the
 * repository root.
 *
 * The vansco job (maps/vansco.commands: the whole mapping job bench_sim
 * runs through the session API), as botsim itself runs it: its real-time
 * factor by CPU time, the simulated seconds from its report.  botsim is
 * built with link-time optimization and bench_sim is not (its wrappers
 * need the calls LTO would resolve away), so this is the figure of the
 * program a user runs.
 *
 * Start-up: `botsim maps/loop.map --ai none --commands /dev/null --quiet`
 * (no AI, an empty script: the world loaded, the run set up, three
 * simulated seconds of settling, the outputs none) and the same with the
 * default AI for a simulated millisecond (`--until 0.001`), each beside
 * /bin/true (the floor any process pays to start and end).
 *
 * Frames: the same short run (loop.map and vansco.map, 20 simulated s)
 * without frames, with 2D frames every 100 ms, and with 2D and 3D frames;
 * a 2D frame's cost is the difference of the first two over the frames
 * written, a 3D frame's the difference of the last two, each at the
 * default sizes (the map's bounds and 50 cm at 40 px/m; 800 x 600), PNG
 * files written to a scratch folder, everything included.  Medians of the
 * rounds' differences.  Figures only, never pass or fail.
 */
#define _DEFAULT_SOURCE /* wait4 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>
#include "bench_stat.h"

static const char *botsim;

/* Run argv (stdout and stderr to /dev/null); its CPU seconds, or -1. */
static double cpu_of(char *const argv[])
{
    fflush(NULL); /* nothing of ours left in a buffer the child would write out */
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        if (freopen("/dev/null", "w", stdout) == NULL || freopen("/dev/null", "w", stderr) == NULL) _exit(127);
        execv(argv[0], argv);
        _exit(127);
    }
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
    return ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
}

/* ---- start-up ------------------------------------------------------------ */

static int startup(void)
{
    enum { RUNS = 41 };
    char *none[] = { (char *)botsim, "maps/loop.map", "--ai", "none", "--commands", "/dev/null", "--quiet", NULL };
    char *topo[] = { (char *)botsim, "maps/loop.map", "--until", "0.001", "--quiet", NULL };
    char *floor_[] = { "/bin/true", NULL };
    char *const *cmds[3] = { none, topo, floor_ };
    static const char *const what[3] = { "--ai none --commands /dev/null", "the topo AI, --until 0.001", "/bin/true, the floor" };
    double t[3][RUNS];
    for (int r = 0; r < RUNS; r++) {
        for (int k = 0; k < 3; k++) {
            if ((t[k][r] = cpu_of(cmds[k])) < 0) {
                fprintf(stderr, "botsim: start-up: '%s %s' failed\n", cmds[k][0], cmds[k][1] ? cmds[k][1] : "");
                return 1;
            }
        }
    }
    for (int k = 0; k < 3; k++) {
        double m = bench_median(t[k], RUNS);
        printf("botsim: start-up, %-32s %6.2f ms of CPU median, %6.2f best (%d runs in turns)\n", what[k], m * 1e3,
               t[k][0] * 1e3, RUNS);
    }
    return 0;
}

/* ---- the vansco job ---------------------------------------------------------- */

static int job(const char *dir)
{
    enum { RUNS = 5 };
    char rep[4200];
    snprintf(rep, sizeof rep, "%s/vansco.json", dir);
    char *argv[] = { (char *)botsim, "maps/vansco.map", "--commands", "maps/vansco.commands", "--quiet", "--report", rep, NULL };
    double t[RUNS], sim_s = 0;
    for (int r = 0; r < RUNS; r++) {
        if ((t[r] = cpu_of(argv)) < 0) {
            fprintf(stderr, "botsim: the vansco job failed\n");
            return 1;
        }
    }
    FILE *f = fopen(rep, "r");
    char line[256];
    while (f && fgets(line, sizeof line, f)) {
        const char *p = strstr(line, "\"sim_seconds\": ");
        if (p) sim_s = atof(p + 15);
    }
    if (f) fclose(f);
    unlink(rep);
    double m = bench_median(t, RUNS);
    printf("botsim: the vansco job, %.1f s simulated: real-time factor by CPU time %.0fx median, %.0fx best (%d runs; %.0f ns a simulated ms)\n",
           sim_s, sim_s / m, sim_s / t[0], RUNS, m / (sim_s * 1000) * 1e9);
    return 0;
}

/* ---- frames -------------------------------------------------------------- */

static int count_frames(const char *dir, int *n2, int *n3)
{
    DIR *d = opendir(dir);
    if (d == NULL) return -1;
    *n2 = *n3 = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        if (strstr(e->d_name, "-3d.png")) (*n3)++;
        else if (strstr(e->d_name, ".png")) (*n2)++;
    }
    closedir(d);
    return 0;
}

static void clear_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (d == NULL) return;
    char path[4200];
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        if (e->d_name[0] == '.') continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        unlink(path);
    }
    closedir(d);
}

static int frames(const char *map, const char *dir)
{
    enum { ROUNDS = 5 };
    char m[256];
    snprintf(m, sizeof m, "maps/%s", map);
    char *plain[] = { (char *)botsim, m, "--until", "20", "--quiet", NULL };
    char *two[] = { (char *)botsim, m, "--until", "20", "--quiet", "--frames", (char *)dir, "--every", "100", NULL };
    char *three[] = { (char *)botsim, m, "--until", "20", "--quiet", "--frames", (char *)dir, "--every", "100", "--3d", NULL };
    double d2[ROUNDS], d3[ROUNDS];
    int n2 = 0, n3 = 0;
    for (int r = 0; r < ROUNDS; r++) {
        clear_dir(dir);
        double a = cpu_of(plain), b = cpu_of(two);
        clear_dir(dir);
        double c = cpu_of(three);
        if (a < 0 || b < 0 || c < 0 || count_frames(dir, &n2, &n3) != 0 || n2 == 0 || n3 != n2) {
            fprintf(stderr, "botsim: frames of %s failed\n", map);
            return 1;
        }
        d2[r] = (b - a) / n2;
        d3[r] = (c - b) / n3;
    }
    printf("botsim: frames, %-10s 2D %6.2f ms of CPU a frame, 3D (800 x 600) %6.2f ms (medians of %d rounds of %d frames)\n",
           map, bench_median(d2, ROUNDS) * 1e3, bench_median(d3, ROUNDS) * 1e3, ROUNDS, n2);
    return 0;
}

int main(void)
{
    const char *bin = getenv("NAVBOT_BIN");
    static char path[4096];
    snprintf(path, sizeof path, "%s/botsim", bin && *bin ? bin : "build/bin");
    botsim = path;
    if (access(botsim, X_OK) != 0) {
        fprintf(stderr, "bench_botsim: no %s (make, or set NAVBOT_BIN)\n", botsim);
        return 1;
    }
    char dir[] = "/tmp/bench_botsim.XXXXXX";
    if (mkdtemp(dir) == NULL) return 1;
    int rc = startup();
    if (rc == 0) rc = job(dir);
    if (rc == 0) rc = frames("loop.map", dir);
    if (rc == 0) rc = frames("vansco.map", dir);
    clear_dir(dir);
    rmdir(dir);
    return rc;
}
