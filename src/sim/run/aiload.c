/*
 * aiload.c - finding, building, loading and guarding the run's AI
 * (aiload.h).
 *
 * Finding.  A spec with a slash, or ending in .so or .c, is a path; a
 * folder is a folder of sources; anything else is a built-in's name,
 * looked up as NAME.so in the AI folder beside this program's lib/
 * (build/bin/botsim -> build/lib/navbot/ai; PREFIX/bin/botsim ->
 * PREFIX/lib/navbot/ai).
 *
 * Building.  Sources are compiled by the system's compiler, as a user
 * would by hand (the flags docs/your-ai.md gives), into
 * $NAVBOT_CACHE, else $XDG_CACHE_HOME/navbot/ai, else ~/.cache/navbot/ai,
 * as HASH.so: a 64-bit FNV-1a over the compiler's command, navbot's two
 * headers and every source and header of the AI, names and bytes.  The
 * object is written to a temporary beside it and renamed, so two runs
 * compiling the same AI at once both end with a whole object.  The
 * compiler's own messages go to stderr as it prints them.
 *
 * Guarding.  Each entry of the table handed out is a trampoline: it marks
 * that the AI runs, saves a jump point (sigsetjmp) and calls the AI's
 * entry.  SIGSEGV, SIGBUS, SIGFPE and SIGILL, on an alternate stack (a
 * runaway recursion overflows the normal one), jump back out when they
 * come from inside the AI, and fall through to the default action (a
 * crash of botsim's own) otherwise.  The jump point leaves the signal
 * mask out (saving it is a system call every step: 48,000 in a vansco
 * run, 3% of its CPU time): the handlers block nothing (SA_NODEFER, an
 * empty mask), so the mask after a jump is the one before, and fault_now
 * unblocks the signal all the same.  A watchdog thread looks every 50 ms
 * at the step counter; a step that has not ended within the hang limit
 * gets SIGUSR2, whose handler jumps out the same way.  After a fault the
 * AI is never called again (its state is whatever the fault left) and
 * aiload_fault() says what and where.  The step timer reads the vDSO's
 * monotonic clock, cheap enough for every step; instruction counting
 * costs two system calls a step, so only on request.
 */
#define _DEFAULT_SOURCE /* syscall(), for perf_event_open */
#include "sim/run/aiload.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <linux/perf_event.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdatomic.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define SOURCE_MAX (4u << 20) /* bytes of one source or header the hash reads */
#define MAX_FILES 256         /* sources and headers in an AI's folder */
#define ALT_STACK (64u * 1024u)

static const char *const cc_flags[] = { "-std=c99", "-O2", "-g", "-fPIC", "-shared", "-Wall", "-Wextra" };

/* ---- module state: one AI at a time ------------------------------------ */

typedef struct Guard {
    const RobotAi *real;
    RobotAi table;
    AiloadOptions opt;
    void *dl;
    sigjmp_buf jump;
    atomic_int inside;            /* an AI entry is running (the handlers and the watchdog read it) */
    volatile sig_atomic_t fault_sig;
    atomic_uint_fast64_t seq;     /* entries begun */
    const char *entry;            /* the entry running, for the message */
    char fault[256];
    bool dead;
    AiloadStats st;
    double sum_us, sum_instr;
    int perf_fd;
    uint64_t instr;               /* the last step's count */
    pthread_t watchdog, main_thread;
    bool watching;
    atomic_bool stop_watch;
    char *alt_stack;
} Guard;

static Guard g = { .perf_fd = -1 };

AiloadOptions aiload_options_default(void)
{
    return (AiloadOptions){ .hang_s = 10.0 };
}

/* ---- where things are -------------------------------------------------- */

static int exe_dir(char *out, size_t n)
{
    char exe[AILOAD_PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0) return -1;
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash == NULL) return -1;
    *slash = '\0';
    return snprintf(out, n, "%s", exe) < (int)n ? 0 : -1;
}

int aiload_builtin_dir(char *out, size_t n)
{
    const char *env = getenv("NAVBOT_AI_DIR");
    if (env && *env) return snprintf(out, n, "%s", env) < (int)n ? 0 : -1;
    char dir[AILOAD_PATH_MAX];
    if (exe_dir(dir, sizeof dir) != 0) return -1;
    return snprintf(out, n, "%s/../lib/navbot/ai", dir) < (int)n ? 0 : -1;
}

/* Installed: PREFIX/include/navbot beside PREFIX/bin; in the tree, the
 * repository's include/ two (or, for build/san/bin, three) levels up. */
int aiload_include_dir(char *out, size_t n)
{
    static const char *const rel[] = { "../include/navbot", "../../include", "../../../include" };
    char dir[AILOAD_PATH_MAX], probe[AILOAD_PATH_MAX + 64];
    if (exe_dir(dir, sizeof dir) != 0) return -1;
    for (size_t i = 0; i < sizeof rel / sizeof rel[0]; i++) {
        snprintf(probe, sizeof probe, "%s/%s/robot_ai.h", dir, rel[i]);
        if (access(probe, R_OK) == 0) return snprintf(out, n, "%s/%s", dir, rel[i]) < (int)n ? 0 : -1;
    }
    return -1;
}

static int cache_dir(char *out, size_t n)
{
    const char *env = getenv("NAVBOT_CACHE"), *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int w;
    if (env && *env) w = snprintf(out, n, "%s", env);
    else if (xdg && *xdg) w = snprintf(out, n, "%s/navbot/ai", xdg);
    else if (home && *home) w = snprintf(out, n, "%s/.cache/navbot/ai", home);
    else w = snprintf(out, n, "/tmp/navbot-ai-%ld", (long)getuid());
    if (w < 0 || (size_t)w >= n) return -1;
    /* mkdir -p */
    for (char *p = out + 1; *p; p++) {
        if (*p != '/') continue;
        *p = '\0';
        if (mkdir(out, 0777) != 0 && errno != EEXIST) return -1;
        *p = '/';
    }
    return mkdir(out, 0777) == 0 || errno == EEXIST ? 0 : -1;
}

/* ---- the content hash -------------------------------------------------- */

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

static int hash_file(uint64_t *h, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    *h = fnv(*h, path, strlen(path) + 1);
    unsigned char buf[8192];
    size_t n, total = 0;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) {
        total += n;
        if (total > SOURCE_MAX) {
            fclose(f);
            snprintf(err, errlen, "%s: larger than %u bytes, too large for an AI source", path, SOURCE_MAX);
            return -1;
        }
        *h = fnv(*h, buf, n);
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) snprintf(err, errlen, "%s: read error", path);
    return bad ? -1 : 0;
}

static int by_name(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

typedef struct Sources {
    char *file[MAX_FILES]; /* malloc'd paths, sorted */
    size_t n, nc;          /* all; of them .c */
    char dir[AILOAD_PATH_MAX];
} Sources;

static void sources_free(Sources *s)
{
    for (size_t i = 0; i < s->n; i++) free(s->file[i]);
    s->n = s->nc = 0;
}

static bool ends_with(const char *s, const char *tail)
{
    size_t a = strlen(s), b = strlen(tail);
    return a >= b && strcmp(s + a - b, tail) == 0;
}

static int add_file(Sources *s, const char *dir, const char *name, char *err, size_t errlen)
{
    if (s->n == MAX_FILES) {
        snprintf(err, errlen, "%s: more than %d sources and headers", dir, MAX_FILES);
        return -1;
    }
    size_t len = strlen(dir) + strlen(name) + 2;
    s->file[s->n] = malloc(len);
    if (s->file[s->n] == NULL) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    snprintf(s->file[s->n], len, "%s/%s", dir, name);
    s->n++;
    return 0;
}

/* The AI's files: FILE.c alone (with the headers beside it), or every .c
 * and .h directly in DIR. */
static int gather(const char *spec, bool is_dir, Sources *s, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    if (is_dir) {
        snprintf(s->dir, sizeof s->dir, "%s", spec);
    } else {
        const char *slash = strrchr(spec, '/');
        if (slash) snprintf(s->dir, sizeof s->dir, "%.*s", (int)(slash - spec), spec);
        else snprintf(s->dir, sizeof s->dir, ".");
    }
    DIR *d = opendir(s->dir);
    if (d == NULL) {
        snprintf(err, errlen, "%s: cannot open the folder: %s", s->dir, strerror(errno));
        return -1;
    }
    const char *only = is_dir ? NULL : (strrchr(spec, '/') ? strrchr(spec, '/') + 1 : spec);
    struct dirent *e;
    int rc = 0;
    while (rc == 0 && (e = readdir(d)) != NULL) {
        bool c = ends_with(e->d_name, ".c"), h = ends_with(e->d_name, ".h");
        if (e->d_name[0] == '.' || (!c && !h)) continue;
        if (c && only && strcmp(e->d_name, only) != 0) continue;
        rc = add_file(s, s->dir, e->d_name, err, errlen);
        if (rc == 0 && c) s->nc++;
    }
    closedir(d);
    if (rc != 0) {
        sources_free(s);
        return -1;
    }
    if (s->nc == 0) {
        snprintf(err, errlen, "%s: no C sources (FILE.c or a folder of .c files)", spec);
        sources_free(s);
        return -1;
    }
    qsort(s->file, s->n, sizeof s->file[0], by_name);
    return 0;
}

/* ---- compiling --------------------------------------------------------- */

static const char *compiler(const AiloadOptions *opt)
{
    const char *env = getenv("CC");
    return opt->cc ? opt->cc : env && *env ? env : "cc";
}

static int hash_sources(const Sources *s, const char *inc, const AiloadOptions *opt, uint64_t *out, char *err,
                        size_t errlen)
{
    uint64_t h = 14695981039346656037ull;
    const char *cc = compiler(opt);
    h = fnv(h, cc, strlen(cc) + 1);
    for (size_t i = 0; i < sizeof cc_flags / sizeof cc_flags[0]; i++) h = fnv(h, cc_flags[i], strlen(cc_flags[i]) + 1);
    char hdr[AILOAD_PATH_MAX + 32];
    snprintf(hdr, sizeof hdr, "%s/robot_api.h", inc);
    if (hash_file(&h, hdr, err, errlen) != 0) return -1;
    snprintf(hdr, sizeof hdr, "%s/robot_ai.h", inc);
    if (hash_file(&h, hdr, err, errlen) != 0) return -1;
    for (size_t i = 0; i < s->n; i++) {
        if (hash_file(&h, s->file[i], err, errlen) != 0) return -1;
    }
    *out = h;
    return 0;
}

/* Run the compiler; its messages go straight to our stderr. */
static int run_cc(const Sources *s, const char *inc, const char *out, const AiloadOptions *opt, char *err,
                  size_t errlen)
{
    const size_t nflags = sizeof cc_flags / sizeof cc_flags[0];
    const char *argv[MAX_FILES + 16];
    char inc_opt[AILOAD_PATH_MAX + 4], dir_opt[AILOAD_PATH_MAX + 4];
    size_t k = 0;
    argv[k++] = compiler(opt);
    for (size_t i = 0; i < nflags; i++) argv[k++] = cc_flags[i];
    snprintf(inc_opt, sizeof inc_opt, "-I%s", inc);
    snprintf(dir_opt, sizeof dir_opt, "-I%s", s->dir);
    argv[k++] = inc_opt;
    argv[k++] = dir_opt;
    for (size_t i = 0; i < s->n; i++) {
        if (ends_with(s->file[i], ".c")) argv[k++] = s->file[i];
    }
    argv[k++] = "-o";
    argv[k++] = out;
    argv[k] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(err, errlen, "cannot start the compiler: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        dup2(2, 1); /* the compiler's own output with its messages */
        execvp(argv[0], (char *const *)argv);
        fprintf(stderr, "%s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    int status;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) {
            snprintf(err, errlen, "waiting for the compiler: %s", strerror(errno));
            return -1;
        }
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
        snprintf(err, errlen, "%s: cannot run the compiler '%s' (set CC)", s->dir, argv[0]);
    else
        snprintf(err, errlen, "%s: the compiler failed (its messages are above)", s->dir);
    return -1;
}

static int build(const char *spec, bool is_dir, const AiloadOptions *opt, AiloadInfo *info, char *err, size_t errlen)
{
    char inc[AILOAD_PATH_MAX], cache[AILOAD_PATH_MAX];
    if (aiload_include_dir(inc, sizeof inc) != 0) {
        snprintf(err, errlen, "cannot find navbot's headers (robot_api.h, robot_ai.h) beside this program");
        return -1;
    }
    if (cache_dir(cache, sizeof cache) != 0) {
        snprintf(err, errlen, "cannot make the AI cache folder (set NAVBOT_CACHE): %s", strerror(errno));
        return -1;
    }
    Sources s;
    if (gather(spec, is_dir, &s, err, errlen) != 0) return -1;
    uint64_t h;
    int rc = hash_sources(&s, inc, opt, &h, err, errlen);
    if (rc == 0) {
        snprintf(info->hash, sizeof info->hash, "%016llx", (unsigned long long)h);
        snprintf(info->path, sizeof info->path, "%s/%s.so", cache, info->hash);
        snprintf(info->source, sizeof info->source, "%s", is_dir ? spec : s.file[0]);
        info->cached = access(info->path, R_OK) == 0;
    }
    if (rc == 0 && !info->cached) {
        char tmp[AILOAD_PATH_MAX + 32];
        snprintf(tmp, sizeof tmp, "%s.tmp%ld", info->path, (long)getpid());
        if (!opt->quiet) fprintf(stderr, "botsim: compiling the AI %s\n", spec);
        rc = run_cc(&s, inc, tmp, opt, err, errlen);
        if (rc == 0 && rename(tmp, info->path) != 0) {
            snprintf(err, errlen, "%s: %s", info->path, strerror(errno));
            rc = -1;
        }
        if (rc != 0) unlink(tmp);
    }
    sources_free(&s);
    return rc;
}

/* ---- loading ----------------------------------------------------------- */

static int load_object(const char *path, char *err, size_t errlen)
{
    g.dl = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (g.dl == NULL) {
        snprintf(err, errlen, "%s: cannot load: %s", path, dlerror());
        return -1;
    }
    const RobotAi *ai = dlsym(g.dl, "robot_ai");
    if (ai == NULL) {
        snprintf(err, errlen, "%s: no robot_ai table (define it with ROBOT_AI(...), robot_ai.h)", path);
        return -1;
    }
    if (ai->abi != ROBOT_AI_ABI) {
        snprintf(err, errlen, "%s: built for robot_ai.h ABI %u, this botsim has ABI %u: rebuild it", path, ai->abi,
                 ROBOT_AI_ABI);
        return -1;
    }
    if (ai->init == NULL || ai->step == NULL) {
        snprintf(err, errlen, "%s: the robot_ai table has no %s entry", path, ai->init == NULL ? "init" : "step");
        return -1;
    }
    g.real = ai;
    return 0;
}

static int object_hash(const char *path, AiloadInfo *info, char *err, size_t errlen)
{
    uint64_t h = 14695981039346656037ull;
    if (hash_file(&h, path, err, errlen) != 0) return -1;
    snprintf(info->hash, sizeof info->hash, "%016llx", (unsigned long long)h);
    return 0;
}

static int resolve(const char *spec, const AiloadOptions *opt, AiloadInfo *info, char *err, size_t errlen)
{
    struct stat st;
    bool is_dir = stat(spec, &st) == 0 && S_ISDIR(st.st_mode);
    if (is_dir || ends_with(spec, ".c")) {
        if (!is_dir && stat(spec, &st) != 0) {
            snprintf(err, errlen, "%s: no such AI source: %s", spec, strerror(errno));
            return -1;
        }
        info->kind = AILOAD_SOURCE;
        return build(spec, is_dir, opt, info, err, errlen);
    }
    if (strchr(spec, '/') || ends_with(spec, ".so")) {
        info->kind = AILOAD_OBJECT;
        if (realpath(spec, info->path) == NULL) {
            snprintf(err, errlen, "%s: no such AI object: %s", spec, strerror(errno));
            return -1;
        }
        return object_hash(info->path, info, err, errlen);
    }
    char dir[AILOAD_PATH_MAX];
    info->kind = AILOAD_BUILTIN;
    if (aiload_builtin_dir(dir, sizeof dir) != 0 ||
        snprintf(info->path, sizeof info->path, "%s/%s.so", dir, spec) >= (int)sizeof info->path ||
        access(info->path, R_OK) != 0 || realpath(info->path, dir) == NULL) {
        snprintf(err, errlen, "%s: unknown AI (no %s.so among the built-in AIs; a path names your own: ./%s.c)", spec,
                 spec, spec);
        return -1;
    }
    snprintf(info->path, sizeof info->path, "%s", dir); /* the real path, as the report names it */
    return object_hash(info->path, info, err, errlen);
}

/* ---- the guard --------------------------------------------------------- */

static double now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec / 1e3;
}

static void on_fault(int sig, siginfo_t *si, void *uc)
{
    (void)si;
    (void)uc;
    if (!g.inside) {
        /* botsim's own: the default action, as if we had not been here */
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    g.fault_sig = sig;
    siglongjmp(g.jump, 1);
}

/* The watchdog naps on a condition, not in nanosleep, so that
 * aiload_close wakes it at once: a run that ends would otherwise wait up
 * to a whole nap for it (50 ms of wall time at the end of every botsim
 * run, more than a short run's simulating). */
static pthread_mutex_t watch_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t watch_cv;
static bool watch_cv_made;

static void make_watch_cv(void)
{
    if (watch_cv_made) return;
    pthread_condattr_t a;
    pthread_condattr_init(&a);
    pthread_condattr_setclock(&a, CLOCK_MONOTONIC);
    pthread_cond_init(&watch_cv, &a);
    pthread_condattr_destroy(&a);
    watch_cv_made = true;
}

/* 50 ms, or less if told to stop: true if told. */
static bool watch_nap(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    t.tv_nsec += 50 * 1000 * 1000;
    if (t.tv_nsec >= 1000000000) t.tv_sec++, t.tv_nsec -= 1000000000;
    pthread_mutex_lock(&watch_mu);
    while (!g.stop_watch && pthread_cond_timedwait(&watch_cv, &watch_mu, &t) != ETIMEDOUT) {
    }
    bool stop = g.stop_watch;
    pthread_mutex_unlock(&watch_mu);
    return stop;
}

static void *watch(void *arg)
{
    (void)arg;
    uint64_t last = 0;
    double since = 0;
    while (!watch_nap()) {
        uint64_t seq = g.seq;
        if (!g.inside || seq != last) {
            last = seq;
            since = now_us();
            continue;
        }
        if (now_us() - since > g.opt.hang_s * 1e6) {
            pthread_kill(g.main_thread, SIGUSR2);
            since = now_us();
        }
    }
    return NULL;
}

static int perf_open(void)
{
    struct perf_event_attr a;
    memset(&a, 0, sizeof a);
    a.type = PERF_TYPE_HARDWARE;
    a.size = sizeof a;
    a.config = PERF_COUNT_HW_INSTRUCTIONS;
    a.disabled = 1;
    a.exclude_kernel = 1;
    a.exclude_hv = 1;
    return (int)syscall(SYS_perf_event_open, &a, 0, -1, -1, 0);
}

static void install_handlers(void)
{
    stack_t ss = { .ss_sp = g.alt_stack, .ss_size = ALT_STACK };
    if (g.alt_stack) sigaltstack(&ss, NULL);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_fault;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK | SA_NODEFER;
    sigemptyset(&sa.sa_mask);
    int sigs[] = { SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGUSR2 };
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) sigaction(sigs[i], &sa, NULL);
}

static const char *sig_name(int sig)
{
    switch (sig) {
    case SIGSEGV: return "a bad memory access (SIGSEGV)";
    case SIGBUS: return "a bad memory access (SIGBUS)";
    case SIGFPE: return "an arithmetic fault (SIGFPE)";
    case SIGILL: return "an illegal instruction (SIGILL)";
    default: return "no return";
    }
}

/* Mark the AI as running an entry; false once it has faulted. */
static bool enter(const char *entry)
{
    if (g.dead) return false;
    g.entry = entry;
    g.seq++;
    g.inside = 1;
    return true;
}

static void leave(void) { g.inside = 0; }

static void fault_now(void)
{
    g.inside = 0;
    g.dead = true;
    if (g.fault_sig == SIGUSR2)
        snprintf(g.fault, sizeof g.fault, "the AI's %s did not return within %g s and was stopped", g.entry,
                 g.opt.hang_s);
    else
        snprintf(g.fault, sizeof g.fault, "the AI crashed in its %s: %s", g.entry, sig_name(g.fault_sig));
    /* a signal that came in the middle left it blocked only with SA_NODEFER off; make sure */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, (int)g.fault_sig);
    pthread_sigmask(SIG_UNBLOCK, &set, NULL);
}

static void step_stats(double us, uint64_t instr, bool counted)
{
    g.st.steps++;
    g.sum_us += us;
    if (us > g.st.max_us) g.st.max_us = us;
    if (us > (double)ROBOT_STEP_MS * 1000.0) {
        g.st.overruns++;
        if (g.opt.strict && !g.dead) {
            g.dead = true;
            snprintf(g.fault, sizeof g.fault, "the AI's step took %.1f ms, over the robot's %d ms step (--ai-strict)",
                     us / 1000.0, ROBOT_STEP_MS);
        }
    }
    if (counted) {
        g.st.instr_counted = true;
        g.sum_instr += (double)instr;
        if ((double)instr > g.st.max_instr) g.st.max_instr = (double)instr;
    }
}

static void t_init(void)
{
    if (!enter("init")) return;
    if (sigsetjmp(g.jump, 0) == 0) g.real->init();
    else fault_now();
    leave();
}

/* One step, timed.  Not inlined: its locals must not live in the frame
 * that holds the guard's jump point (a jump back would clobber them). */
__attribute__((noinline)) static void timed_step(void)
{
    if (g.perf_fd >= 0) {
        ioctl(g.perf_fd, PERF_EVENT_IOC_RESET, 0);
        ioctl(g.perf_fd, PERF_EVENT_IOC_ENABLE, 0);
    }
    double t0 = now_us();
    g.real->step();
    double us = now_us() - t0;
    bool counted = false;
    if (g.perf_fd >= 0) {
        ioctl(g.perf_fd, PERF_EVENT_IOC_DISABLE, 0);
        counted = read(g.perf_fd, &g.instr, sizeof g.instr) == (ssize_t)sizeof g.instr;
    }
    step_stats(us, g.instr, counted);
}

static void t_step(void)
{
    if (!enter("step")) return;
    if (sigsetjmp(g.jump, 0) == 0) timed_step();
    else fault_now();
    leave();
}

static void t_command(const RobotCommand *cmd)
{
    if (!enter("command")) return;
    if (sigsetjmp(g.jump, 0) == 0) g.real->command(cmd);
    else fault_now();
    leave();
}

static bool t_load(const RobotNode *nodes, uint16_t count)
{
    static volatile bool ok; /* set inside the guard, read after it */
    ok = false;
    if (!enter("graph load")) return false;
    if (sigsetjmp(g.jump, 0) == 0) ok = g.real->load(nodes, count);
    else fault_now();
    leave();
    return ok;
}

const RobotAi *aiload_guard(const RobotAi *ai, const AiloadOptions *opt)
{
    g.real = ai;
    g.opt = opt ? *opt : aiload_options_default();
    if (g.opt.hang_s <= 0) g.opt.hang_s = 10.0;
    g.dead = false;
    g.fault[0] = '\0';
    g.fault_sig = 0;
    memset(&g.st, 0, sizeof g.st);
    g.sum_us = g.sum_instr = 0;
    g.table = (RobotAi){
        .abi = ai->abi,
        .name = ai->name,
        .init = t_init,
        .step = t_step,
        .command = ai->command ? t_command : NULL,
        .load = ai->load ? t_load : NULL,
    };
    if (g.alt_stack == NULL) g.alt_stack = malloc(ALT_STACK);
    install_handlers();
    g.main_thread = pthread_self();
    if (!g.watching) {
        make_watch_cv();
        g.stop_watch = false;
        g.watching = pthread_create(&g.watchdog, NULL, watch, NULL) == 0;
    }
    if (g.opt.count_instr && g.perf_fd < 0) g.perf_fd = perf_open();
    return &g.table;
}

int aiload_open(const char *spec, const AiloadOptions *opt, AiloadInfo *info, char *err, size_t errlen)
{
    AiloadOptions o = opt ? *opt : aiload_options_default();
    aiload_close();
    memset(info, 0, sizeof *info);
    snprintf(info->spec, sizeof info->spec, "%s", spec);
    if (strcmp(spec, "none") == 0) {
        info->kind = AILOAD_NONE;
        return 0;
    }
    if (resolve(spec, &o, info, err, errlen) != 0 || load_object(info->path, err, errlen) != 0) {
        aiload_close();
        return -1;
    }
    aiload_guard(g.real, &o);
    return 0;
}

const RobotAi *aiload_table(void) { return g.real ? &g.table : NULL; }

const char *aiload_fault(void) { return g.dead ? g.fault : NULL; }

AiloadStats aiload_stats(void)
{
    AiloadStats s = g.st;
    if (s.steps) {
        s.mean_us = g.sum_us / (double)s.steps;
        if (s.instr_counted) s.mean_instr = g.sum_instr / (double)s.steps;
    }
    return s;
}

void aiload_close(void)
{
    if (g.watching) {
        pthread_mutex_lock(&watch_mu);
        g.stop_watch = true;
        pthread_cond_signal(&watch_cv);
        pthread_mutex_unlock(&watch_mu);
        pthread_join(g.watchdog, NULL);
        g.watching = false;
    }
    if (g.perf_fd >= 0) close(g.perf_fd);
    g.perf_fd = -1;
    if (g.dl) dlclose(g.dl);
    g.dl = NULL;
    g.real = NULL;
    g.dead = false;
}
